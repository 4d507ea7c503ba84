//! The decisions of the bridge's one command entry point (`submit` in [`super::node`]),
//! pure: whether a request may be forwarded, how the link's answer reads as a
//! [`Submitted`], and how a submission is recorded in the audit trail.
//!
//! The order the node applies them in (each refusal changes nothing further):
//! 1. [`check_client_name`] - a topic client's name is bounded;
//! 2. [`check_request`] - the live limits, then the fence (not for the bridge's own park
//!    request, see [`fenced`]), then the conversion to IMC;
//! 3. the link must be connected ([`not_connected`]);
//! 4. an IMC request id from the vehicle's id space ([`super::requests`], [`refused`]);
//! 5. the request goes out; [`from_link`] reads the answer; [`Submitted::audit`] completes
//!    the record.

use std::time::Duration;

use crate::geo::Wgs84;
use crate::imc;
use crate::link::{LinkError, RequestOutcome};
use crate::ros::imc_mirror::RequestError;
use crate::ros::msg;

use super::audit::{AuditRecord, Disposition, ForwardOutcome};
use super::config::Limits;
use super::fence::{self, Fence};
use super::requests::{Client, Refusal, Source};
use super::validate;

/// Longest `client` name of a topic request, characters.
pub const MAX_CLIENT_NAME: usize = 64;

/// How a submitted request ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Submitted {
    /// The vehicle gave a final reply (SUCCESS or FAILURE).
    Replied(RequestOutcome<imc::PlanControl>),
    /// Not sent: invalid, over the in-flight limit, or a duplicate of the client's own id.
    Rejected(String),
    /// Sent under `request_id` (IMC), no final reply in time.
    TimedOut {
        /// IMC request id.
        request_id: u16,
        /// Transmissions.
        attempts: u32,
        /// Why.
        info: String,
    },
    /// The link to the vehicle is down (not sent, or lost).
    Link(String),
}

impl Submitted {
    /// The text for the caller: the vehicle's `info`, or why the bridge gave up.
    pub fn info(&self) -> String {
        match self {
            Submitted::Replied(o) => o.final_reply.info.to_string_lossy().into_owned(),
            Submitted::Rejected(i) | Submitted::Link(i) | Submitted::TimedOut { info: i, .. } => {
                i.clone()
            }
        }
    }

    /// Completes `record` (made when the request arrived) with how it ended; `imc_id` is
    /// the IMC request id if one was allocated (then the request was sent).
    pub fn audit(&self, record: &mut AuditRecord, imc_id: Option<u16>) {
        record.imc_request_id = imc_id;
        match self {
            Submitted::Replied(o) => {
                record.action = Disposition::Forwarded;
                record.outcome = Some(if o.final_reply.r#type == imc::PlanControlType::SUCCESS {
                    ForwardOutcome::Success
                } else {
                    ForwardOutcome::Failure
                });
                record.info = o.final_reply.info.to_string_lossy().into_owned();
            }
            Submitted::Rejected(why) => record.reason = why.clone(),
            Submitted::TimedOut { info, .. } => {
                record.action = Disposition::Forwarded;
                record.outcome = Some(ForwardOutcome::Timeout);
                record.info = info.clone();
            }
            Submitted::Link(why) if imc_id.is_some() => {
                record.action = Disposition::Forwarded;
                record.outcome = Some(ForwardOutcome::Link);
                record.info = why.clone();
            }
            Submitted::Link(why) => record.reason = why.clone(),
        }
    }
}

/// A topic client's name is at most [`MAX_CLIENT_NAME`] characters (it is echoed in every
/// reply and audit line).
pub fn check_client_name(client: &Client) -> Result<(), Submitted> {
    if client.name.chars().count() > MAX_CLIENT_NAME {
        return Err(Submitted::Rejected(format!(
            "rejected by imc_bridge: client: longer than {MAX_CLIENT_NAME} characters"
        )));
    }
    Ok(())
}

/// Whether the fence applies to a request from `source`. The bridge's own park request
/// (watchdog, geofence breach) holds the vehicle where it is - which after a breach is
/// outside the area: the fence must not refuse the safe state. Every other check (limits,
/// well-formedness) still applies to it.
pub fn fenced(source: Source) -> bool {
    source != Source::Watchdog
}

/// Validates a request against the live `limits`, then (when `fenced`) against `fence`
/// given the vehicle's last `position`, and converts it to IMC. Nothing that fails here
/// may reach the vehicle.
pub fn check_request(
    pc: &msg::PlanControl,
    limits: &Limits,
    fence: &Fence,
    position: Option<Wgs84>,
    fenced: bool,
) -> Result<imc::PlanControl, RequestError> {
    validate::check_plan_control(pc, limits)?;
    if fenced {
        fence::check_plan_fence(pc, fence, position)?;
    }
    imc::PlanControl::try_from(pc)
}

/// The refusal of a request that failed [`check_request`].
pub fn invalid(e: &RequestError) -> Submitted {
    Submitted::Rejected(format!("rejected by imc_bridge: {e}"))
}

/// The answer when the link to the vehicle is not connected (nothing was sent).
pub fn not_connected() -> Submitted {
    Submitted::Link("imc_bridge: the link to the vehicle is not connected".into())
}

/// The refusal of a request that got no IMC request id.
pub fn refused(refusal: &Refusal) -> Submitted {
    Submitted::Rejected(format!("rejected by imc_bridge: {refusal}"))
}

/// Reads the link's answer to a request sent under `imc_id`: `None` when the bridge's own
/// `wait` ran out first.
pub fn from_link(
    answer: Option<Result<RequestOutcome<imc::PlanControl>, LinkError>>,
    imc_id: u16,
    wait: Duration,
) -> Submitted {
    match answer {
        Some(Ok(outcome)) => Submitted::Replied(outcome),
        Some(Err(LinkError::Timeout {
            request_id,
            attempts,
        })) => Submitted::TimedOut {
            request_id,
            attempts,
            info: format!("imc_bridge: no reply from the vehicle after {attempts} attempts"),
        },
        Some(Err(e)) => Submitted::Link(format!("imc_bridge: {e}")),
        None => Submitted::TimedOut {
            request_id: imc_id,
            attempts: 0,
            info: format!(
                "imc_bridge: no final reply within {:.1} s",
                wait.as_secs_f64()
            ),
        },
    }
}

/// How long a submission waits for its final reply: the caller's `timeout_s` when
/// positive, else the bridge's live default `default_s` (15 s if neither is a duration).
pub fn wait_for(timeout_s: f64, default_s: f64) -> Duration {
    let wait = if timeout_s > 0.0 {
        timeout_s
    } else {
        default_s
    };
    Duration::try_from_secs_f64(wait).unwrap_or(Duration::from_secs(15))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::ros::bridge::fence::{AreaConfig, CircleConfig, FenceConfig};

    fn client(source: Source, name: &str) -> Client {
        Client {
            source,
            guid: "0".repeat(32),
            name: name.into(),
            own_request_id: Some(7),
        }
    }

    fn record() -> AuditRecord {
        AuditRecord {
            time: 0.0,
            received: 0.0,
            vehicle: "v".into(),
            source: Source::Topic,
            client_guid: String::new(),
            participant: String::new(),
            nodes: Vec::new(),
            client: String::new(),
            client_request_id: None,
            imc_request_id: None,
            op: "START".into(),
            plan_id: String::new(),
            action: Disposition::Rejected,
            reason: String::new(),
            outcome: None,
            info: String::new(),
        }
    }

    fn reply(t: imc::PlanControlType, info: &str) -> RequestOutcome<imc::PlanControl> {
        let final_reply = imc::PlanControl {
            r#type: t,
            info: info.into(),
            ..Default::default()
        };
        RequestOutcome {
            request_id: 3,
            replies: vec![final_reply.clone()],
            final_reply,
            attempts: 1,
        }
    }

    /// A small circle around a point, and a START of a station keeping at `p`.
    fn fence_and_start(p: Wgs84) -> (Fence, msg::PlanControl) {
        let fence = FenceConfig {
            area: Some(AreaConfig {
                circle: Some(CircleConfig {
                    lat_deg: 41.185,
                    lon_deg: -8.706,
                    radius_m: 100.0,
                }),
                polygon: None,
            }),
            ..Default::default()
        }
        .resolve()
        .unwrap();
        let pc = msg::PlanControl {
            r#type: msg::PlanControl::TYPE_REQUEST,
            op: msg::PlanControl::OP_START,
            plan_id: "park".into(),
            maneuver: vec![msg::Maneuver::station_keeping(msg::StationKeeping {
                lat: p.lat,
                lon: p.lon,
                z: 0.0,
                z_units: msg::StationKeeping::Z_UNITS_DEPTH,
                radius: 20.0,
                duration: 0,
                speed: 1.0,
                speed_units: msg::StationKeeping::SPEED_UNITS_METERS_PS,
                custom: String::new(),
            })],
            ..Default::default()
        };
        (fence, pc)
    }

    #[test]
    fn client_names_are_bounded() {
        assert!(check_client_name(&client(Source::Topic, &"x".repeat(64))).is_ok());
        // Characters, not bytes.
        assert!(check_client_name(&client(Source::Topic, &"é".repeat(64))).is_ok());
        let long = check_client_name(&client(Source::Topic, &"x".repeat(65))).unwrap_err();
        assert!(long.info().contains("longer than 64"), "{}", long.info());
    }

    #[test]
    fn the_fence_spares_only_the_bridges_own_park() {
        assert!(!fenced(Source::Watchdog));
        for s in [
            Source::Topic,
            Source::Service,
            Source::StopPlan,
            Source::Abort,
            Source::Action,
        ] {
            assert!(fenced(s), "{s:?}");
        }
        // Outside the area: refused when fenced, forwarded (converted) when not.
        let far = Wgs84::from_degrees(41.20, -8.706, 0.0);
        let (fence, pc) = fence_and_start(far);
        let limits = Limits::default();
        let e = check_request(&pc, &limits, &fence, Some(far), true).unwrap_err();
        assert!(invalid(&e).info().starts_with("rejected by imc_bridge: "));
        let imc_pc = check_request(&pc, &limits, &fence, Some(far), false).unwrap();
        assert_eq!(imc_pc.plan_id.to_string_lossy(), "park");
        // The limits apply to the park request too.
        let slow = Limits {
            max_speed_mps: 0.5,
            ..Limits::default()
        };
        assert!(check_request(&pc, &slow, &fence, Some(far), false).is_err());
    }

    #[test]
    fn the_links_answers_read_as_submissions() {
        let wait = Duration::from_millis(2500);
        let ok = from_link(
            Some(Ok(reply(imc::PlanControlType::SUCCESS, "done"))),
            3,
            wait,
        );
        assert_eq!(ok.info(), "done");
        let lost = from_link(
            Some(Err(LinkError::Timeout {
                request_id: 3,
                attempts: 4,
            })),
            3,
            wait,
        );
        assert_eq!(
            lost,
            Submitted::TimedOut {
                request_id: 3,
                attempts: 4,
                info: "imc_bridge: no reply from the vehicle after 4 attempts".into()
            }
        );
        let waited = from_link(None, 9, wait);
        assert_eq!(
            waited,
            Submitted::TimedOut {
                request_id: 9,
                attempts: 0,
                info: "imc_bridge: no final reply within 2.5 s".into()
            }
        );
        let down = from_link(Some(Err(LinkError::NotConnected)), 3, wait);
        assert!(matches!(down, Submitted::Link(_)), "{down:?}");
    }

    #[test]
    fn each_ending_has_its_audit_record() {
        let mut r = record();
        Submitted::Replied(reply(imc::PlanControlType::FAILURE, "no")).audit(&mut r, Some(3));
        assert_eq!(
            (r.action, r.outcome, r.info.as_str(), r.imc_request_id),
            (
                Disposition::Forwarded,
                Some(ForwardOutcome::Failure),
                "no",
                Some(3)
            )
        );
        let mut r = record();
        Submitted::Rejected("why".into()).audit(&mut r, None);
        assert_eq!(
            (r.action, r.outcome, r.reason.as_str()),
            (Disposition::Rejected, None, "why")
        );
        // A link failure is a forward only when something was sent.
        let mut r = record();
        not_connected().audit(&mut r, None);
        assert_eq!((r.action, r.outcome), (Disposition::Rejected, None));
        assert!(r.reason.contains("not connected"));
        let mut r = record();
        Submitted::Link("lost".into()).audit(&mut r, Some(5));
        assert_eq!(
            (r.action, r.outcome, r.info.as_str()),
            (Disposition::Forwarded, Some(ForwardOutcome::Link), "lost")
        );
        let mut r = record();
        from_link(None, 5, Duration::from_secs(1)).audit(&mut r, Some(5));
        assert_eq!(
            (r.action, r.outcome),
            (Disposition::Forwarded, Some(ForwardOutcome::Timeout))
        );
    }

    #[test]
    fn waits_fall_back_to_the_live_default() {
        assert_eq!(wait_for(2.0, 9.0), Duration::from_secs(2));
        assert_eq!(wait_for(0.0, 9.0), Duration::from_secs(9));
        assert_eq!(wait_for(-1.0, 9.0), Duration::from_secs(9));
        assert_eq!(wait_for(0.0, f64::NAN), Duration::from_secs(15));
    }
}
