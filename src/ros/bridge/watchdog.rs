//! The coordinator watchdog, a pure state machine (time is an argument).
//!
//! # Rule
//!
//! The watchdog is **armed** while both hold:
//! 1. a request arrived on this vehicle's `imc/plan_control_request` topic (the
//!    coordinator's channel) since the watchdog last fired or disarmed, and
//! 2. the latest `/formation/status` says `PHASE_RUNNING` and lists this vehicle
//!    among its members.
//!
//! A status that says the mission is over (idle, loaded, done, aborted) or that
//! does not list this vehicle disarms it and forgets the request. A preparing or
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
//! **Whose status counts.** The request that arms the watchdog names its sender's
//! DDS participant (the GUID prefix of its writer); while armed, only statuses from
//! that participant count (they keep it alive, pause or disarm it). A status from
//! any other participant is ignored: a second (stale or spoofed) coordinator's
//! status that omits this vehicle cannot disarm the watchdog of a running
//! mission. A later request from another participant takes over (a coordinator
//! restarted in a new process).

use std::time::{Duration, Instant};

use crate::ros::msg::FormationStatus;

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
    request_seen: bool,
    running: bool,
    last_status: Option<Instant>,
    /// Participant of the request that armed it.
    owner: Option<String>,
}

impl Watchdog {
    /// A disarmed watchdog for `vehicle`.
    pub fn new(vehicle: impl Into<String>, timeout: Duration) -> Self {
        Watchdog {
            vehicle: vehicle.into(),
            timeout,
            request_seen: false,
            running: false,
            last_status: None,
            owner: None,
        }
    }

    /// A request arrived on `imc/plan_control_request` from DDS participant `from`.
    pub fn on_coordinator_request(&mut self, now: Instant, from: &str) {
        self.request_seen = true;
        self.owner = Some(from.to_string());
        // The request itself proves the coordinator alive: the silence counts from here.
        self.last_status = Some(now);
    }

    /// A `/formation/status` arrived from DDS participant `from`. Returns false if it was
    /// ignored (not the participant that armed the watchdog, see the module docs).
    pub fn on_status(&mut self, status: &FormationStatus, now: Instant, from: &str) -> bool {
        if self.request_seen && self.owner.as_deref().is_some_and(|o| o != from) {
            return false;
        }
        self.last_status = Some(now);
        let member = status.members.iter().any(|m| m.name == self.vehicle);
        let in_mission = matches!(
            status.phase,
            FormationStatus::PHASE_PREPARING
                | FormationStatus::PHASE_PREPARED
                | FormationStatus::PHASE_RUNNING
        );
        self.running = member && status.phase == FormationStatus::PHASE_RUNNING;
        if !(member && in_mission) {
            self.request_seen = false;
            self.owner = None;
        }
        true
    }

    /// Armed (see the module rule).
    pub fn armed(&self) -> bool {
        self.request_seen && self.running
    }

    /// When [`poll`](Self::poll) may next fire, if armed.
    pub fn deadline(&self) -> Option<Instant> {
        if self.armed() {
            self.last_status.map(|t| t + self.timeout)
        } else {
            None
        }
    }

    /// `Some(Trip)` once when the coordinator has been silent too long while armed.
    pub fn poll(&mut self, now: Instant) -> Option<Trip> {
        let last = self.last_status?;
        if !self.armed() {
            return None;
        }
        let silent = now.saturating_duration_since(last);
        if silent > self.timeout {
            self.request_seen = false;
            self.running = false;
            return Some(Trip {
                silent_for_s: silent.as_secs_f64(),
            });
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
        let t0 = Instant::now();
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        w.on_status(
            &status(FormationStatus::PHASE_RUNNING, &["lauv_1", "lauv_2"]),
            t0,
            C,
        );
        assert!(w.armed());
        assert_eq!(w.deadline(), Some(t0 + T));
        assert_eq!(w.poll(t0 + Duration::from_secs(5)), None);
        let trip = w.poll(t0 + Duration::from_millis(5100)).unwrap();
        assert!((trip.silent_for_s - 5.1).abs() < 1e-9);
        assert_eq!(w.poll(t0 + Duration::from_secs(60)), None, "fires once");
        // A running status alone does not re-arm: the coordinator must send a request.
        w.on_status(
            &status(FormationStatus::PHASE_RUNNING, &["lauv_1"]),
            t0 + Duration::from_secs(61),
            C,
        );
        assert!(!w.armed());
        w.on_coordinator_request(t0 + Duration::from_secs(62), C);
        assert!(w.armed());
    }

    #[test]
    fn a_start_request_overtaking_the_last_prepared_status_still_arms() {
        // START request arrives, then a stale PREPARED status, then RUNNING.
        let t0 = Instant::now();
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
        assert!(w.poll(t0 + Duration::from_secs(6)).is_some());
    }

    #[test]
    fn statuses_keep_it_quiet() {
        let t0 = Instant::now();
        let mut w = Watchdog::new("lauv_1", T);
        w.on_coordinator_request(t0, C);
        for s in 0..20 {
            let t = t0 + Duration::from_secs(s);
            w.on_status(&status(FormationStatus::PHASE_RUNNING, &["lauv_1"]), t, C);
            assert_eq!(w.poll(t + Duration::from_millis(900)), None);
        }
    }

    #[test]
    fn not_armed_without_request_or_outside_the_mission() {
        let t0 = Instant::now();
        let far = t0 + Duration::from_secs(100);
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
        let t0 = Instant::now();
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
        let later = t0 + Duration::from_secs(4);
        assert!(!w.on_status(
            &status(FormationStatus::PHASE_RUNNING, &["lauv_1"]),
            later,
            other
        ));
        assert!(w.poll(t0 + Duration::from_secs(6)).is_some());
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
}
