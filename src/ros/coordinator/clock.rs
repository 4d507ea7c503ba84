//! The coordinator's clock: monotonic seconds on the Unix-epoch scale.
//!
//! The core and the formation controller take time as an argument
//! ([`crate::formation::controller::Time`], seconds). In the node that time must be
//! *monotonic* - a wall-clock step (NTP, an operator's `date`) must not end a master
//! wait early or time out every request at once - and its stamps must still read as
//! epoch times to the bridges and bags (a bridge judges a request's age on the
//! coordinator's own status stamps, and rejects statuses far ahead of its host's clock).
//! So the wall clock is read once, when the node starts (the IO edge), and the time the
//! core sees is that epoch plus the monotonic time elapsed since.

use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Monotonic time since `start`, expressed on the epoch scale read at `start`.
#[derive(Debug, Clone, Copy)]
pub struct MissionClock {
    start: Instant,
    epoch_at_start: f64,
}

impl MissionClock {
    /// A clock that read `epoch_at_start` (s since the Unix epoch) at `start`.
    pub fn new(start: Instant, epoch_at_start: f64) -> MissionClock {
        MissionClock {
            start,
            epoch_at_start,
        }
    }

    /// Reads both clocks now (the only wall-clock read of the coordinator node).
    pub fn started_now() -> MissionClock {
        let epoch = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        MissionClock::new(Instant::now(), epoch)
    }

    /// The clock's time at `now`.
    pub fn at(&self, now: Instant) -> f64 {
        self.epoch_at_start + now.saturating_duration_since(self.start).as_secs_f64()
    }

    /// The clock's time now.
    pub fn now(&self) -> f64 {
        self.at(Instant::now())
    }

    /// The instant at which the clock reads `t` (a deadline of the core); the start for
    /// a time before it, `None` for one beyond any instant.
    pub fn instant_of(&self, t: f64) -> Option<Instant> {
        let after = Duration::try_from_secs_f64((t - self.epoch_at_start).max(0.0)).ok()?;
        self.start.checked_add(after)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const T: f64 = 1_765_500_000.0;

    #[test]
    fn time_runs_on_the_monotonic_clock_from_the_epoch_read_at_start() {
        let start = Instant::now();
        let c = MissionClock::new(start, T);
        assert_eq!(c.at(start), T);
        let later = start + Duration::from_millis(2500);
        assert!((c.at(later) - (T + 2.5)).abs() < 1e-6);
        // An instant before the start (cannot come from the node) reads as the start.
        if let Some(before) = start.checked_sub(Duration::from_secs(1)) {
            assert_eq!(c.at(before), T);
        }
    }

    #[test]
    fn deadlines_map_back_to_instants() {
        let start = Instant::now();
        let c = MissionClock::new(start, T);
        let d = c.instant_of(T + 10.0).unwrap();
        assert_eq!(d - start, Duration::from_secs(10));
        assert!((c.at(d) - (T + 10.0)).abs() < 1e-6);
        assert_eq!(c.instant_of(T - 5.0), Some(start), "overdue: now");
        assert_eq!(c.instant_of(f64::INFINITY), None);
        assert_eq!(c.instant_of(f64::NAN), Some(start));
    }
}
