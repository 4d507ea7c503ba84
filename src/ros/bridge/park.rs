//! The park decision, pure: what the bridge sends its vehicle when it must hold it on its
//! own (the coordinator watchdog fired, or the vehicle left its operating area), and what
//! it says about it.
//!
//! The node only carries the decision out: it logs [`Park::text`], publishes it as a
//! `/formation/events` event of kind [`Park::event_kind`], and submits [`Park::request`]
//! through its one command entry point as the bridge's own client.

use crate::geo::Wgs84;
use crate::ros::msg;
use crate::ros::std_types::Header;

use super::config::{ParkAction, WatchdogConfig};
use super::fence::Breach;

/// Plan id of the StationKeeping plan the bridge starts to park its vehicle.
pub const PARK_PLAN_ID: &str = "imc_bridge_park";

/// Why the vehicle is parked.
#[derive(Debug, Clone, PartialEq)]
pub enum Reason {
    /// The coordinator's status topic was silent during its mission.
    CoordinatorLost {
        /// The status topic.
        status_topic: String,
        /// How long it was silent, s.
        silent_for_s: f64,
    },
    /// The vehicle is outside its operating area while executing a plan.
    GeofenceBreach(Breach),
}

impl Reason {
    /// The operator's sentence for the reason.
    pub fn text(&self) -> String {
        match self {
            Reason::CoordinatorLost {
                status_topic,
                silent_for_s,
            } => format!(
                "coordinator status {status_topic} silent for {silent_for_s:.1} s during its mission"
            ),
            Reason::GeofenceBreach(b) => format!(
                "vehicle at {:.6}, {:.6} is {:.0} m outside its operating area while executing",
                b.position.lat_deg(),
                b.position.lon_deg(),
                b.outside_by_m
            ),
        }
    }

    /// The `FormationEvent` kind that reports it.
    pub fn event_kind(&self) -> u8 {
        match self {
            Reason::CoordinatorLost { .. } => msg::FormationEvent::COORDINATOR_LOST,
            Reason::GeofenceBreach(_) => msg::FormationEvent::GEOFENCE_BREACH,
        }
    }
}

/// A decided park: the request to submit and what to say.
#[derive(Debug, Clone, PartialEq)]
pub struct Park {
    /// The PlanControl REQUEST (StationKeeping START, or STOP).
    pub request: msg::PlanControl,
    /// `"<reason>: <what>"`, for the log, rosout, the event and the diagnostics.
    pub text: String,
    /// `FormationEvent` kind.
    pub event_kind: u8,
}

/// Decides how to park: StationKeeping at `position` when the configured action is
/// [`ParkAction::StationKeeping`] and the position is known; a plan STOP otherwise (the
/// vehicle cannot be held at a position the bridge does not know). `header` stamps the
/// request.
pub fn decide(
    reason: &Reason,
    watchdog: &WatchdogConfig,
    position: Option<Wgs84>,
    header: Header,
) -> Park {
    let (request, what) = match (watchdog.action, position) {
        (ParkAction::StationKeeping, Some(p)) => (
            msg::PlanControl {
                r#type: msg::PlanControl::TYPE_REQUEST,
                op: msg::PlanControl::OP_START,
                plan_id: PARK_PLAN_ID.into(),
                maneuver: vec![msg::Maneuver::station_keeping(msg::StationKeeping {
                    lat: p.lat,
                    lon: p.lon,
                    z: 0.0,
                    z_units: msg::StationKeeping::Z_UNITS_DEPTH,
                    radius: watchdog.radius_m,
                    duration: 0,
                    speed: watchdog.speed_mps,
                    speed_units: msg::StationKeeping::SPEED_UNITS_METERS_PS,
                    custom: String::new(),
                })],
                header,
                ..Default::default()
            },
            format!("station keeping at {:.6}, {:.6}", p.lat_deg(), p.lon_deg()),
        ),
        _ => (
            msg::PlanControl {
                r#type: msg::PlanControl::TYPE_REQUEST,
                op: msg::PlanControl::OP_STOP,
                header,
                ..Default::default()
            },
            "plan stopped".to_string(),
        ),
    };
    Park {
        request,
        text: format!("{}: {what}", reason.text()),
        event_kind: reason.event_kind(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lost() -> Reason {
        Reason::CoordinatorLost {
            status_topic: "/formation/status".into(),
            silent_for_s: 5.25,
        }
    }

    #[test]
    fn station_keeping_at_the_known_position() {
        let p = Wgs84::from_degrees(41.18, -8.70, 0.0);
        let w = WatchdogConfig::default();
        let park = decide(&lost(), &w, Some(p), Header::default());
        let r = &park.request;
        assert_eq!(r.r#type, msg::PlanControl::TYPE_REQUEST);
        assert_eq!(r.op, msg::PlanControl::OP_START);
        assert_eq!(r.plan_id, PARK_PLAN_ID);
        assert_eq!(r.maneuver.len(), 1);
        let sk = &r.maneuver[0].station_keeping;
        assert_eq!(r.maneuver[0].maneuver_type, msg::Maneuver::STATION_KEEPING);
        assert_eq!((sk.lat, sk.lon), (p.lat, p.lon));
        assert_eq!(sk.radius, w.radius_m);
        assert_eq!(sk.speed, w.speed_mps);
        assert_eq!(park.event_kind, msg::FormationEvent::COORDINATOR_LOST);
        assert_eq!(
            park.text,
            "coordinator status /formation/status silent for 5.2 s during its mission: \
             station keeping at 41.180000, -8.700000"
        );
    }

    #[test]
    fn stop_without_a_position_or_when_configured() {
        let p = Wgs84::from_degrees(41.18, -8.70, 0.0);
        let sk = WatchdogConfig::default();
        let stop = WatchdogConfig {
            action: ParkAction::Stop,
            ..WatchdogConfig::default()
        };
        for (w, pos) in [(&sk, None), (&stop, Some(p)), (&stop, None)] {
            let park = decide(&lost(), w, pos, Header::default());
            assert_eq!(park.request.op, msg::PlanControl::OP_STOP);
            assert!(park.request.maneuver.is_empty());
            assert!(park.request.plan_id.is_empty());
            assert!(park.text.ends_with(": plan stopped"), "{}", park.text);
        }
    }

    #[test]
    fn a_breach_says_where_and_how_far() {
        let p = Wgs84::from_degrees(41.0, -8.5, 0.0);
        let reason = Reason::GeofenceBreach(Breach {
            position: p,
            outside_by_m: 123.4,
        });
        let park = decide(
            &reason,
            &WatchdogConfig::default(),
            Some(p),
            Header::default(),
        );
        assert_eq!(park.event_kind, msg::FormationEvent::GEOFENCE_BREACH);
        assert!(
            park.text.starts_with(
                "vehicle at 41.000000, -8.500000 is 123 m outside its operating area while executing: station keeping"
            ),
            "{}",
            park.text
        );
    }
}
