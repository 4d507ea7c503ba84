//! Stale coordinator requests, a pure judgement (time is an argument).
//!
//! # Why
//!
//! RustDDS lets a newly matched reliable reader repair every sample still in a
//! writer's history, Volatile durability or not. A bridge that restarts during
//! a mission therefore receives the coordinator's *old* requests on
//! `imc/plan_control_request` (the LOAD, the prepare plan, the mission START, ...) as
//! soon as its new reader matches the coordinator's writer. Forwarded, they
//! restart the vehicle's plan from its beginning: the slave falls behind and the
//! mission fails.
//!
//! # Rule
//!
//! A request is judged by its `header.stamp` against the coordinator's clock,
//! read from the stamps of `/formation/status` (both stamped by the
//! coordinator, so the hosts' clocks need not agree): older than
//! [`MAX_REQUEST_AGE_S`] on that clock is [`Verdict::Stale`] and is dropped. A
//! request more than [`MAX_CLOCK_SKEW_S`] *ahead* of that clock is
//! [`Verdict::Future`] and is dropped too. Before any stamped status has arrived
//! the verdict is [`Verdict::Unknown`] (the node then waits up to [`JUDGE_WAIT`]
//! for one, and forwards if none comes: without a coordinator status nothing can
//! be judged).
//!
//! **Unstamped requests** (stamp zero, e.g. `ros2 topic pub` by hand) follow one
//! rule: they are judged as if stamped at their arrival, i.e. always fresh. The
//! coordinator stamps every request, so a replay of its history is never
//! unstamped; a hand-made request is an operator's, validated like any other.
//!
//! **Bounded clock skew.** A status stamped more than [`MAX_CLOCK_SKEW_S`] ahead
//! of this host's own clock is ignored (and logged): otherwise one status from
//! the future (a wrong clock, or a spoofer) would make every live request look
//! stale. The coordinator's and the bridge's hosts must agree within that bound
//! (NTP does far better).
//!
//! The clock follows the *latest received* status, not the highest stamp: a
//! replayed status (also repaired from the coordinator's history) is at most
//! that history's span old, and a new coordinator whose clock is behind the old
//! one's takes over at once.

use std::time::Duration;

use crate::clock::Time;

/// A request older than this on the coordinator's clock was not meant for this
/// bridge's vehicle now, s. Live requests reach the bridge within a fraction of
/// a second of the status published with them; a replay is older than the
/// bridge's restart.
pub const MAX_REQUEST_AGE_S: f64 = 5.0;

/// Most a coordinator's clock may be ahead of this host's, s (statuses further
/// ahead are ignored, requests further ahead of the coordinator's clock dropped).
pub const MAX_CLOCK_SKEW_S: f64 = 30.0;

/// How long a request waits for a first coordinator status to be judged.
pub const JUDGE_WAIT: Duration = Duration::from_secs(2);

/// What to do with a request from the coordinator's channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Forward it.
    Fresh,
    /// Drop it: it is this old on the coordinator's clock, s.
    Stale {
        /// Age, s.
        age_s: f64,
    },
    /// Drop it: it is stamped this far ahead of the coordinator's clock, s.
    Future {
        /// s ahead.
        ahead_s: f64,
    },
    /// No coordinator status seen yet: cannot tell.
    Unknown,
}

/// The coordinator's clock as seen through its status stamps.
#[derive(Debug, Clone, Default)]
pub struct CoordinatorClock {
    latest: Option<(f64, Time)>,
}

fn stamped(s: f64) -> bool {
    s.is_finite() && s > 0.0
}

impl CoordinatorClock {
    /// A `/formation/status` stamped `stamp_s` (s since the epoch, the
    /// coordinator's clock) arrived at `now`, when this host's clock read
    /// `wall_now_s`. Unstamped statuses are ignored; one stamped more than
    /// [`MAX_CLOCK_SKEW_S`] ahead of `wall_now_s` too: `Err(s ahead)`, for the log.
    pub fn on_status(&mut self, stamp_s: f64, now: Time, wall_now_s: f64) -> Result<(), f64> {
        if stamped(stamp_s) {
            let ahead = stamp_s - wall_now_s;
            if ahead > MAX_CLOCK_SKEW_S {
                return Err(ahead);
            }
            self.latest = Some((stamp_s, now));
        }
        Ok(())
    }

    /// The coordinator's time at `now`, if a stamped status was seen.
    pub fn coordinator_now(&self, now: Time) -> Option<f64> {
        self.latest.map(|(s, at)| s + (now - at).max(0.0))
    }

    /// Judges a request stamped `stamp_s` that arrived at `now`.
    pub fn judge(&self, stamp_s: f64, now: Time) -> Verdict {
        if !stamped(stamp_s) {
            return Verdict::Fresh;
        }
        match self.coordinator_now(now) {
            None => Verdict::Unknown,
            Some(c) if c - stamp_s > MAX_REQUEST_AGE_S => Verdict::Stale { age_s: c - stamp_s },
            Some(c) if stamp_s - c > MAX_CLOCK_SKEW_S => Verdict::Future {
                ahead_s: stamp_s - c,
            },
            Some(_) => Verdict::Fresh,
        }
    }
}

/// What the node does with a request from the coordinator's channel, given the
/// [`Verdict`] on it after it has `waited` since it arrived.
#[derive(Debug, Clone, PartialEq)]
pub enum Judged {
    /// Forward it (fresh, or no coordinator status came within [`JUDGE_WAIT`]).
    Forward,
    /// Drop it without a reply; the text says why (for the log and the audit trail).
    Drop(String),
    /// No coordinator status yet: ask again after [`JUDGE_POLL`].
    Wait,
}

/// How often a request waiting for a first coordinator status is judged again.
pub const JUDGE_POLL: Duration = Duration::from_millis(50);

/// Turns a [`Verdict`] on request `request_id` into what the node does with it.
pub fn decide(verdict: Verdict, waited: Duration, request_id: u16) -> Judged {
    match verdict {
        Verdict::Fresh => Judged::Forward,
        Verdict::Stale { age_s } => Judged::Drop(format!(
            "imc/plan_control_request {request_id} dropped: {age_s:.1} s old on the coordinator's \
             clock (a replay of its history to this restarted bridge)"
        )),
        Verdict::Future { ahead_s } => Judged::Drop(format!(
            "imc/plan_control_request {request_id} dropped: stamped {ahead_s:.1} s ahead of the \
             coordinator's clock"
        )),
        // Without a coordinator status nothing can be judged: forward after the wait.
        Verdict::Unknown if waited >= JUDGE_WAIT => Judged::Forward,
        Verdict::Unknown => Judged::Wait,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const T: f64 = 1_765_500_000.0;

    #[test]
    fn replayed_requests_are_stale_live_ones_fresh() {
        let t0 = 1000.0;
        let mut c = CoordinatorClock::default();
        assert_eq!(c.judge(T, t0), Verdict::Unknown);
        c.on_status(T + 20.0, t0, T + 20.0).unwrap();
        // The LOAD and START of 20 and 12 s ago, replayed by DDS.
        assert_eq!(c.judge(T, t0), Verdict::Stale { age_s: 20.0 });
        assert!(matches!(c.judge(T + 8.0, t0), Verdict::Stale { .. }));
        // A request published with the status, or a little before or after it.
        assert_eq!(c.judge(T + 20.0, t0), Verdict::Fresh);
        assert_eq!(c.judge(T + 18.0, t0), Verdict::Fresh);
        assert_eq!(c.judge(T + 20.5, t0), Verdict::Fresh);
        // The clock runs on between statuses (on this host's monotonic clock).
        let later = t0 + 10.0;
        assert!((c.coordinator_now(later).unwrap() - (T + 30.0)).abs() < 1e-6);
        assert!(matches!(c.judge(T + 20.0, later), Verdict::Stale { .. }));
        assert_eq!(c.judge(T + 29.0, later), Verdict::Fresh);
    }

    #[test]
    fn unstamped_requests_and_statuses() {
        let t0 = 1000.0;
        let mut c = CoordinatorClock::default();
        // A request published by hand (zero stamp) is never judged.
        assert_eq!(c.judge(0.0, t0), Verdict::Fresh);
        assert_eq!(c.judge(f64::NAN, t0), Verdict::Fresh);
        c.on_status(0.0, t0, T).unwrap();
        c.on_status(f64::INFINITY, t0, T).unwrap();
        assert_eq!(c.coordinator_now(t0), None);
        assert_eq!(c.judge(T, t0), Verdict::Unknown);
    }

    #[test]
    fn the_latest_status_sets_the_clock_even_if_it_is_behind() {
        // A new coordinator on a host whose clock is an hour behind takes over.
        let t0 = 1000.0;
        let mut c = CoordinatorClock::default();
        c.on_status(T + 3600.0, t0, T + 3600.0).unwrap();
        c.on_status(T, t0 + 1.0, T + 3600.0).unwrap();
        assert_eq!(c.judge(T + 1.0, t0 + 1.0), Verdict::Fresh);
    }

    #[test]
    fn a_status_from_the_future_is_ignored_and_live_requests_stay_fresh() {
        let t0 = 1000.0;
        let mut c = CoordinatorClock::default();
        c.on_status(T, t0, T).unwrap();
        // A status an hour ahead of this host's clock (wrong clock or a spoofer): ignored,
        // so the coordinator's live requests are not judged stale by it.
        let ahead = c.on_status(T + 3600.0, t0, T).unwrap_err();
        assert!((ahead - 3600.0).abs() < 1e-6);
        assert_eq!(c.judge(T, t0), Verdict::Fresh);
        // Within the bound it is the coordinator's clock.
        c.on_status(T + MAX_CLOCK_SKEW_S - 1.0, t0, T).unwrap();
        assert!((c.coordinator_now(t0).unwrap() - (T + MAX_CLOCK_SKEW_S - 1.0)).abs() < 1e-6);
    }

    #[test]
    fn a_request_from_the_future_is_dropped() {
        let t0 = 1000.0;
        let mut c = CoordinatorClock::default();
        c.on_status(T, t0, T).unwrap();
        assert!(matches!(
            c.judge(T + 600.0, t0),
            Verdict::Future { ahead_s } if (ahead_s - 600.0).abs() < 1e-6
        ));
        assert_eq!(c.judge(T + 1.0, t0), Verdict::Fresh);
    }

    #[test]
    fn verdicts_become_actions() {
        assert_eq!(decide(Verdict::Fresh, Duration::ZERO, 3), Judged::Forward);
        let Judged::Drop(why) = decide(Verdict::Stale { age_s: 20.04 }, Duration::ZERO, 3) else {
            panic!("a stale request is dropped");
        };
        assert!(
            why.starts_with("imc/plan_control_request 3 dropped: 20.0 s old"),
            "{why}"
        );
        let Judged::Drop(why) = decide(Verdict::Future { ahead_s: 600.0 }, Duration::ZERO, 4)
        else {
            panic!("a request from the future is dropped");
        };
        assert!(why.contains("stamped 600.0 s ahead"), "{why}");
        // Unknown: wait for a status, but not for ever.
        assert_eq!(decide(Verdict::Unknown, Duration::ZERO, 3), Judged::Wait);
        assert_eq!(
            decide(Verdict::Unknown, JUDGE_WAIT - JUDGE_POLL, 3),
            Judged::Wait
        );
        assert_eq!(decide(Verdict::Unknown, JUDGE_WAIT, 3), Judged::Forward);
    }
}
