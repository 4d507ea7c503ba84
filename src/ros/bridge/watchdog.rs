//! The coordinator watchdog, a pure state machine (time is an argument).
//!
//! # Rule
//!
//! The watchdog is **armed** while both hold:
//! 1. a request arrived on this vehicle's `imc/plan_control_request` topic (the
//!    coordinator's channel) since the watchdog last fired or disarmed, and
//! 2. the latest accepted `/formation/status` says `PHASE_RUNNING`, lists this
//!    vehicle among its members, and came from a DDS participant that sent such
//!    a request (the coordinator of the mission).
//!
//! A status that says the mission is over (idle, loaded, done, aborted) or that
//! does not list this vehicle disarms it and forgets the requests. A preparing or
//! prepared status only pauses it: the coordinator sends its START requests while
//! the last prepared status may still be in flight (status and requests travel on
//! different topics, unordered), so forgetting the request there would leave a
//! running mission unguarded. While armed, if no status arrives for longer
//! than `timeout`, [`Watchdog::poll`] returns [`Trip`] once and the watchdog
//! disarms: the bridge parks the vehicle and says so. Only a new coordinator
//! request (after which a running status arrives again) re-arms it, so a
//! coordinator that comes back takes over again.
//!
//! Service calls (`plan_control`, `stop_plan`, `abort`) are an operator's, not the
//! coordinator's, and do not arm the watchdog.
//!
//! # Whose status counts
//!
//! Participants are told apart by the GUID prefix of the DDS writer (the bridge
//! passes it in). While armed, only statuses of the participant whose running
//! status armed it count (they keep it quiet, pause or disarm it); while a
//! request is pending, only statuses of participants that sent one count. Any
//! other status is ignored (`on_status` returns false): a second, stale or
//! spoofed coordinator's status that omits this vehicle cannot disarm the
//! watchdog of a running mission, nor keep it quiet. Likewise a request of
//! another client (an operator's GET on the topic) does not reset the silence
//! of the coordinator. A participant that both sends a request and a status is
//! indistinguishable from a coordinator without DDS Security (`docs/security.md`).

use std::collections::BTreeSet;
use std::time::Duration;

use crate::clock::{self, Time};

use crate::ros::msg::FormationStatus;

/// Most distinct requesting participants remembered until the next disarm.
const MAX_REQUESTERS: usize = 16;

/// The watchdog fired: the coordinator went silent during its mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trip {
    /// Seconds since the last status.
    pub silent_for_s: f64,
}

/// State of the watchdog of one vehicle.
#[derive(Debug, Clone)]
pub struct Watchdog {
    vehicle: String,
    timeout: Duration,
    /// Participants that sent a request since the last disarm.
    requesters: BTreeSet<String>,
    running: bool,
    last_status: Option<Time>,
    /// Participant of the latest accepted status.
    status_from: Option<String>,
}

impl Watchdog {
    /// A disarmed watchdog for `vehicle`.
    pub fn new(vehicle: impl Into<String>, timeout: Duration) -> Self {
        Watchdog {
            vehicle: vehicle.into(),
            timeout,
            requesters: BTreeSet::new(),
            running: false,
            last_status: None,
            status_from: None,
        }
    }

    /// Changes the timeout (a `set_parameters` of `watchdog.timeout_s`); the
    /// next poll judges the silence against it.
    pub fn set_timeout(&mut self, timeout: Duration) {
        self.timeout = timeout;
    }

    /// A request arrived on `imc/plan_control_request` from DDS participant `from`.
    pub fn on_coordinator_request(&mut self, now: Time, from: &str) {
        if self.requesters.len() < MAX_REQUESTERS {
            self.requesters.insert(from.to_string());
        }
        // The coordinator's request proves it alive: the silence counts from here. Another
        // client's request proves nothing about the coordinator.
        if self.status_from.as_deref().is_none_or(|s| s == from) {
            self.last_status = Some(now);
        }
    }

    fn forget(&mut self) {
        self.requesters.clear();
        self.running = false;
    }

    /// A `/formation/status` arrived from DDS participant `from`. Returns false if it was
    /// ignored (see [whose status counts](self#whose-status-counts)).
    pub fn on_status(&mut self, status: &FormationStatus, now: Time, from: &str) -> bool {
        if self.armed() && self.status_from.as_deref() != Some(from) {
            return false;
        }
        if !self.requesters.is_empty() && !self.requesters.contains(from) {
            return false;
        }
        self.last_status = Some(now);
        self.status_from = Some(from.to_string());
        let member = status.members.iter().any(|m| m.name == self.vehicle);
        let in_mission = matches!(
            status.phase,
            FormationStatus::PHASE_PREPARING
                | FormationStatus::PHASE_PREPARED
                | FormationStatus::PHASE_RUNNING
        );
        self.running = member && status.phase == FormationStatus::PHASE_RUNNING;
        if !(member && in_mission) {
            self.forget();
        }
        true
    }

    /// Armed (see the module rule).
    pub fn armed(&self) -> bool {
        self.running
            && self
                .status_from
                .as_ref()
                .is_some_and(|s| self.requesters.contains(s))
    }

    /// When [`poll`](Self::poll) may next fire, if armed.
    pub fn deadline(&self) -> Option<Time> {
        if self.armed() {
            self.last_status.map(|t| t + clock::secs(self.timeout))
        } else {
            None
        }
    }

    /// `Some(Trip)` once when the coordinator has been silent too long while armed.
    pub fn poll(&mut self, now: Time) -> Option<Trip> {
        let last = self.last_status?;
        if !self.armed() {
            return None;
        }
        let silent_for_s = (now - last).max(0.0);
        if silent_for_s > clock::secs(self.timeout) {
            self.forget();
            return Some(Trip { silent_for_s });
        }
        None
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::ros::msg::FormationMember;

    fn status(phase: u8, names: &[&str]) -> FormationStatus {
        FormationStatus {
            phase,
            members: names
                .iter()
                .map(|n| FormationMember {
                    name: n.to_string(),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        }
    }

    const T: Duration = Duration::from_secs(5);
    /// The coordinator's participant.
    const C: &str = "0102030405060708090a0b0c";

    #[test]
    fn fires_once_after_silence_in_a_running_mission() {
        let t0 = 1000.0;
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        w.on_status(
            &status(FormationStatus::PHASE_RUNNING, &["lauv_1", "lauv_2"]),
            t0,
            C,
        );
        assert!(w.armed());
        assert_eq!(w.deadline(), Some(t0 + clock::secs(T)));
        assert_eq!(w.poll(t0 + 5.0), None);
        let trip = w.poll(t0 + 5.1).unwrap();
        assert!((trip.silent_for_s - 5.1).abs() < 1e-9);
        assert_eq!(w.poll(t0 + 60.0), None, "fires once");
        // A running status alone does not re-arm: the coordinator must send a request.
        w.on_status(
            &status(FormationStatus::PHASE_RUNNING, &["lauv_1"]),
            t0 + 61.0,
            C,
        );
        assert!(!w.armed());
        w.on_coordinator_request(t0 + 62.0, C);
        assert!(w.armed());
    }

    #[test]
    fn a_start_request_overtaking_the_last_prepared_status_still_arms() {
        // START request arrives, then a stale PREPARED status, then RUNNING.
        let t0 = 1000.0;
        let mut w = Watchdog::new("lauv_2", T);
        w.on_status(
            &status(FormationStatus::PHASE_PREPARING, &["lauv_2"]),
            t0,
            C,
        );
        w.on_coordinator_request(t0, C);
        w.on_status(&status(FormationStatus::PHASE_PREPARED, &["lauv_2"]), t0, C);
        assert!(!w.armed(), "not armed before running");
        w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_2"]), t0, C);
        assert!(w.armed());
        assert!(w.poll(t0 + 6.0).is_some());
    }

    #[test]
    fn statuses_keep_it_quiet() {
        let t0 = 1000.0;
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        for s in 0..20 {
            let t = t0 + s as f64;
            w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_1"]), t, C);
            assert_eq!(w.poll(t + 0.9), None);
        }
    }

    #[test]
    fn not_armed_without_request_or_outside_the_mission() {
        let t0 = 1000.0;
        let far = t0 + 100.0;
        // Running status but no coordinator request (operator-driven vehicle).
        let mut w = Watchdog::new("lauv_1", T);
        w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_1"]), t0, C);
        assert_eq!(w.poll(far), None);
        // Request, but the mission does not include this vehicle.
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_2"]), t0, C);
        assert_eq!(w.poll(far), None);
        // Request, but the phase is not running (preparing) - then done disarms.
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        w.on_status(
            &status(FormationStatus::PHASE_PREPARING, &["lauv_1"]),
            t0,
            C,
        );
        assert_eq!(w.poll(far), None);
        // Request without any status: nothing says a mission runs.
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        assert_eq!(w.poll(far), None);
        // Running, then DONE: disarmed.
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_1"]), t0, C);
        w.on_status(&status(FormationStatus::PHASE_DONE, &["lauv_1"]), t0, C);
        assert_eq!(w.poll(far), None);
        // Done forgets the request: a later running status alone does not arm it.
        w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_1"]), t0, C);
        assert!(!w.armed());
        // Running, then DONE: disarmed (fresh).
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_1"]), t0, C);
        w.on_status(&status(FormationStatus::PHASE_DONE, &["lauv_1"]), t0, C);
        assert_eq!(w.poll(far), None);
    }

    #[test]
    fn a_status_from_another_participant_neither_disarms_nor_feeds_it() {
        let t0 = 1000.0;
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        assert!(w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_1"]), t0, C));
        assert!(w.armed());
        // A spoofed status omitting this vehicle (or saying DONE) from another participant.
        let other = "ffffffffffffffffffffffff";
        assert!(!w.on_status(
            &status(FormationStatus::PHASE_RUNNING, &["lauv_2"]),
            t0,
            other
        ));
        assert!(!w.on_status(&status(FormationStatus::PHASE_DONE, &[]), t0, other));
        assert!(w.armed(), "still armed");
        // Nor does it keep the watchdog quiet: silence of the coordinator still trips it.
        let later = t0 + 4.0;
        assert!(!w.on_status(
            &status(FormationStatus::PHASE_RUNNING, &["lauv_1"]),
            later,
            other
        ));
        assert!(w.poll(t0 + 6.0).is_some());
        // The coordinator's own DONE disarms as before.
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_1"]), t0, C);
        assert!(w.on_status(&status(FormationStatus::PHASE_DONE, &["lauv_1"]), t0, C));
        assert!(!w.armed());
        // A request from another participant takes over (a restarted coordinator).
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        w.on_coordinator_request(t0, other);
        assert!(w.on_status(
            &status(FormationStatus::PHASE_RUNNING, &["lauv_1"]),
            t0,
            other
        ));
        assert!(w.armed());
    }

    #[test]
    fn another_clients_request_neither_takes_over_nor_keeps_it_quiet() {
        let t0 = 1000.0;
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_1"]), t0, C);
        // An operator's GET on the topic every second, while the coordinator is silent.
        let op = "eeeeeeeeeeeeeeeeeeeeeeee";
        for s in 1..5 {
            w.on_coordinator_request(t0 + s as f64, op);
        }
        assert!(w.armed());
        // The operator sends no status; the coordinator's silence trips the watchdog.
        assert!(w.poll(t0 + 5.1).is_some());
        // A status of a participant that sent no request while one is pending: ignored.
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        assert!(!w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_1"]), t0, op));
        assert!(!w.armed());
    }
}
