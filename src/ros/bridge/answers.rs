//! What each of the bridge's interfaces answers, pure: a [`Submitted`] turned into a
//! `plan_control` service response, a FAILURE reply on `imc/plan_control_reply`
//! addressed to its client, or a `Trigger` response; the checks an interface makes before
//! it submits; who a request or a packet is from. Stamps (`Header`) are passed in.

use crate::imc;
use crate::link::RequestOutcome;
use crate::ros::msg;
use crate::ros::std_types::{Header, TriggerResponse};

use super::requests::Client;
use super::submission::Submitted;

/// Longest `timeout` of a `plan_control` service call, s.
pub const MAX_SERVICE_TIMEOUT_S: f64 = 3600.0;

/// A FAILURE reply the bridge publishes itself for a request it could not deliver,
/// addressed to `client` (its own id and identity; `request_id` for the others).
pub fn bridge_failure(
    req: &msg::PlanControl,
    client: &Client,
    request_id: u16,
    info: String,
    header: Header,
) -> msg::PlanControl {
    msg::PlanControl {
        header,
        r#type: msg::PlanControl::TYPE_FAILURE,
        op: req.op,
        request_id: client.own_request_id.unwrap_or(request_id),
        plan_id: req.plan_id.clone(),
        flags: req.flags,
        plan_specification: Vec::new(),
        maneuver: Vec::new(),
        arg_name: String::new(),
        info,
        client: client.name.clone(),
        client_guid: client.guid.clone(),
    }
}

/// A failed `plan_control` service response.
pub fn response_failure(
    error: u8,
    info: String,
    request_id: u16,
    attempts: u32,
) -> msg::PlanControlResponse {
    msg::PlanControlResponse {
        success: false,
        error,
        r#type: msg::PlanControl::TYPE_FAILURE,
        info,
        request_id,
        attempts,
        replies: Vec::new(),
    }
}

/// The `plan_control` response for the vehicle's final reply (every reply stamped
/// `header`).
pub fn response_from(
    outcome: &RequestOutcome<imc::PlanControl>,
    header: &Header,
) -> msg::PlanControlResponse {
    let last = &outcome.final_reply;
    msg::PlanControlResponse {
        success: last.r#type == imc::PlanControlType::SUCCESS,
        error: msg::PlanControlResponse::ERROR_NONE,
        r#type: last.r#type.into(),
        info: last.info.to_string_lossy().into_owned(),
        request_id: outcome.request_id,
        attempts: outcome.attempts,
        replies: outcome
            .replies
            .iter()
            .map(|r| msg::PlanControl {
                header: header.clone(),
                ..msg::PlanControl::from(r)
            })
            .collect(),
    }
}

/// A service's answer to a submission: the response, and the FAILURE reply to publish on
/// `imc/plan_control_reply` as well (a timeout: the vehicle may still answer later, and
/// the reply topic tells the caller's other readers).
pub fn service_answer(
    pc: &msg::PlanControl,
    client: &Client,
    s: &Submitted,
    header: Header,
) -> (msg::PlanControlResponse, Option<msg::PlanControl>) {
    match s {
        Submitted::Replied(outcome) => (response_from(outcome, &header), None),
        Submitted::Rejected(info) => (
            response_failure(msg::PlanControlResponse::ERROR_REJECTED, info.clone(), 0, 0),
            None,
        ),
        Submitted::TimedOut {
            request_id,
            attempts,
            info,
        } => (
            response_failure(
                msg::PlanControlResponse::ERROR_TIMEOUT,
                info.clone(),
                *request_id,
                *attempts,
            ),
            Some(bridge_failure(
                pc,
                client,
                *request_id,
                info.clone(),
                header,
            )),
        ),
        Submitted::Link(info) => (
            response_failure(msg::PlanControlResponse::ERROR_LINK, info.clone(), 0, 0),
            None,
        ),
    }
}

/// The topic channel's FAILURE reply to a submission, if any: the vehicle's own replies
/// were already published (routed to the client) by the telemetry loop.
pub fn topic_answer(
    pc: &msg::PlanControl,
    client: &Client,
    s: &Submitted,
    header: Header,
) -> Option<msg::PlanControl> {
    match s {
        Submitted::Replied(_) => None,
        Submitted::TimedOut {
            request_id, info, ..
        } => Some(bridge_failure(
            pc,
            client,
            *request_id,
            info.clone(),
            header,
        )),
        other => Some(bridge_failure(pc, client, 0, other.info(), header)),
    }
}

/// The PlanControl REQUEST a `plan_control` service call stands for.
pub fn plan_control_of(req: msg::PlanControlRequest, header: Header) -> msg::PlanControl {
    msg::PlanControl {
        header,
        r#type: msg::PlanControl::TYPE_REQUEST,
        op: req.op,
        request_id: 0,
        plan_id: req.plan_id,
        flags: req.flags,
        plan_specification: req.plan_specification,
        maneuver: req.maneuver,
        arg_name: String::new(),
        info: String::new(),
        client: String::new(),
        client_guid: String::new(),
    }
}

/// A service call's `timeout` is finite and within [0, [`MAX_SERVICE_TIMEOUT_S`]];
/// `Err` is the refusal.
pub fn check_service_timeout(timeout_s: f64) -> Result<(), msg::PlanControlResponse> {
    if timeout_s.is_finite() && (0.0..=MAX_SERVICE_TIMEOUT_S).contains(&timeout_s) {
        return Ok(());
    }
    Err(response_failure(
        msg::PlanControlResponse::ERROR_REJECTED,
        format!(
            "rejected by imc_bridge: timeout: {timeout_s} s outside [0, {MAX_SERVICE_TIMEOUT_S}]"
        ),
        0,
        0,
    ))
}

/// An IMC Abort may be handed to the link only when it is connected and the vehicle's IMC
/// address is known (Abort has no reply: success means it was handed over); `Err` is the
/// refusal.
pub fn check_abort(connected: bool, vehicle_known: bool) -> Result<(), TriggerResponse> {
    if connected && vehicle_known {
        return Ok(());
    }
    Err(TriggerResponse {
        success: false,
        message: "imc_bridge: vehicle not connected or its IMC address unknown".into(),
    })
}

/// The packet is addressed to the bridge (IMC id `own`), or to anyone from the vehicle
/// itself (the link's rule for replies).
pub fn addressed_to_bridge(h: &imc::Header, own: u16, vehicle: Option<u16>) -> bool {
    h.dst == own
        || ((h.dst == imc::addr::NULL || h.dst == imc::addr::BROADCAST) && vehicle == Some(h.src))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::ros::bridge::requests::Source;

    fn topic_client() -> Client {
        Client {
            source: Source::Topic,
            guid: "0123456789abcdef01234567".to_string() + "89abcdef",
            name: "coordinator".into(),
            own_request_id: Some(41),
        }
    }

    fn service_client() -> Client {
        Client {
            source: Source::Service,
            guid: "ab".repeat(16),
            name: String::new(),
            own_request_id: None,
        }
    }

    fn start() -> msg::PlanControl {
        msg::PlanControl {
            op: msg::PlanControl::OP_START,
            plan_id: "p".into(),
            flags: 2,
            request_id: 41,
            ..Default::default()
        }
    }

    fn replied(t: imc::PlanControlType) -> Submitted {
        let final_reply = imc::PlanControl {
            r#type: t,
            info: "plan started".into(),
            ..Default::default()
        };
        Submitted::Replied(RequestOutcome {
            request_id: 12,
            replies: vec![final_reply.clone(), final_reply.clone()],
            final_reply,
            attempts: 2,
        })
    }

    #[test]
    fn failures_go_to_their_client() {
        let f = bridge_failure(&start(), &topic_client(), 12, "x".into(), Header::default());
        // A topic client gets its own id back, with its name and GUID.
        assert_eq!(
            (
                f.r#type,
                f.request_id,
                f.client.as_str(),
                f.plan_id.as_str()
            ),
            (msg::PlanControl::TYPE_FAILURE, 41, "coordinator", "p")
        );
        assert_eq!(f.client_guid, topic_client().guid);
        assert_eq!((f.op, f.flags, f.info.as_str()), (start().op, 2, "x"));
        // A service client has no own id: the IMC id.
        let f = bridge_failure(
            &start(),
            &service_client(),
            12,
            "x".into(),
            Header::default(),
        );
        assert_eq!(f.request_id, 12);
    }

    #[test]
    fn service_answers_per_ending() {
        let (pc, c, h) = (start(), service_client(), Header::default());
        let (r, reply) =
            service_answer(&pc, &c, &replied(imc::PlanControlType::SUCCESS), h.clone());
        assert!(r.success && reply.is_none());
        assert_eq!((r.request_id, r.attempts, r.replies.len()), (12, 2, 2));
        assert_eq!(r.info, "plan started");
        let (r, _) = service_answer(&pc, &c, &replied(imc::PlanControlType::FAILURE), h.clone());
        assert!(!r.success);
        assert_eq!(r.error, msg::PlanControlResponse::ERROR_NONE);
        let (r, reply) = service_answer(&pc, &c, &Submitted::Rejected("no".into()), h.clone());
        assert_eq!(
            (r.error, r.success),
            (msg::PlanControlResponse::ERROR_REJECTED, false)
        );
        assert!(reply.is_none());
        let (r, _) = service_answer(&pc, &c, &Submitted::Link("down".into()), h.clone());
        assert_eq!(r.error, msg::PlanControlResponse::ERROR_LINK);
        // A timeout is also published on the reply topic, for the caller.
        let timed_out = Submitted::TimedOut {
            request_id: 12,
            attempts: 3,
            info: "late".into(),
        };
        let (r, reply) = service_answer(&pc, &c, &timed_out, h);
        assert_eq!(
            (r.error, r.request_id, r.attempts),
            (msg::PlanControlResponse::ERROR_TIMEOUT, 12, 3)
        );
        let reply = reply.expect("a timeout is published");
        assert_eq!((reply.request_id, reply.client_guid), (12, c.guid));
    }

    #[test]
    fn topic_answers_only_what_the_vehicle_did_not() {
        let (pc, c, h) = (start(), topic_client(), Header::default());
        assert!(
            topic_answer(&pc, &c, &replied(imc::PlanControlType::FAILURE), h.clone()).is_none()
        );
        for s in [
            Submitted::Rejected("no".into()),
            Submitted::Link("down".into()),
            Submitted::TimedOut {
                request_id: 12,
                attempts: 3,
                info: "late".into(),
            },
        ] {
            let f = topic_answer(&pc, &c, &s, h.clone()).expect("a FAILURE");
            assert_eq!((f.request_id, f.info), (41, s.info()));
        }
    }

    #[test]
    fn service_requests_and_their_timeouts() {
        let req = msg::PlanControlRequest {
            op: msg::PlanControl::OP_LOAD,
            plan_id: "q".into(),
            flags: 1,
            timeout: 5.0,
            ..Default::default()
        };
        let pc = plan_control_of(req, Header::default());
        assert_eq!(
            (
                pc.r#type,
                pc.op,
                pc.plan_id.as_str(),
                pc.flags,
                pc.request_id
            ),
            (
                msg::PlanControl::TYPE_REQUEST,
                msg::PlanControl::OP_LOAD,
                "q",
                1,
                0
            )
        );
        assert!(check_service_timeout(0.0).is_ok());
        assert!(check_service_timeout(3600.0).is_ok());
        for bad in [-0.1, 3600.5, f64::NAN, f64::INFINITY] {
            let r = check_service_timeout(bad).unwrap_err();
            assert_eq!(r.error, msg::PlanControlResponse::ERROR_REJECTED);
            assert!(r.info.contains("outside [0, 3600]"), "{}", r.info);
        }
    }

    #[test]
    fn abort_needs_a_connected_known_vehicle() {
        assert!(check_abort(true, true).is_ok());
        for (c, k) in [(false, true), (true, false), (false, false)] {
            assert!(!check_abort(c, k).unwrap_err().success);
        }
    }

    #[test]
    fn who_a_packet_is_for() {
        let h = |src, dst| imc::Header {
            src,
            dst,
            ..Default::default()
        };
        assert!(addressed_to_bridge(&h(0x1f, 0x4001), 0x4001, None));
        assert!(addressed_to_bridge(
            &h(0x1f, imc::addr::BROADCAST),
            0x4001,
            Some(0x1f)
        ));
        assert!(addressed_to_bridge(
            &h(0x1f, imc::addr::NULL),
            0x4001,
            Some(0x1f)
        ));
        // Broadcast by another system, or before the vehicle is known.
        assert!(!addressed_to_bridge(
            &h(0x22, imc::addr::BROADCAST),
            0x4001,
            Some(0x1f)
        ));
        assert!(!addressed_to_bridge(
            &h(0x1f, imc::addr::BROADCAST),
            0x4001,
            None
        ));
        assert!(!addressed_to_bridge(&h(0x1f, 0x4002), 0x4001, Some(0x1f)));
    }
}
