//! Time: the one type the sans-IO cores take ([`Time`]), the process's monotonic clock
//! that the IO edges read it from ([`monotonic_now`]), the wall clock read in one place
//! ([`epoch_now`]), and the calendar date of a day count (IMC JSON times, the
//! simulator's GPS fix, keystore validity dates).
//!
//! # The policy
//!
//! * Every sans-IO core (link request tracker and liveness, the bridge's watchdog,
//!   freshness judge and request ids, the action goal table, the formation
//!   `Controller`, the coordinator `Core`, the simulator engine) is handed `now: Time`
//!   and never reads a clock itself.
//! * A [`Time`] is seconds on a **monotonic** clock: a wall-clock step (NTP, an
//!   operator's `date`) must not end a master wait early or expire every request at
//!   once. Tests and the scenario harness start their virtual clock at 0.
//! * In a running process the IO edges (link drivers, the nodes, the simulator's tasks)
//!   read [`monotonic_now`]: the wall clock read **once**, when the process first asks,
//!   plus the monotonic time elapsed since ([`MonotonicClock`]). So times read as Unix
//!   epoch seconds (a node's own stamps are meaningful to other hosts and in bags)
//!   and never jump. Deadlines go back to `std::time::Instant` for sleeping with
//!   [`instant_of`].
//! * [`epoch_now`] (the wall clock itself) is for what must be a wall-clock reading:
//!   checks against another host's stamps, file names, certificates.
//! * IMC timestamps and ROS stamps are seconds since the Unix epoch.

use std::sync::OnceLock;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// A point in time, in seconds, on a monotonic clock: the one time type every sans-IO
/// core takes (see the [module docs](self)). In a running process it is
/// [`monotonic_now`] (Unix-epoch scale); in tests, a virtual clock from 0.
pub type Time = f64;

/// The earliest of `a` and `b` (a `min` for deadlines; `None` is "no deadline", and a
/// NaN never wins).
pub fn earliest(a: Option<Time>, b: Option<Time>) -> Option<Time> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if y < x { y } else { x }),
        (x, None) => x,
        (None, y) => y,
    }
}

/// Seconds of a `Duration`, for adding to a [`Time`].
pub fn secs(d: Duration) -> f64 {
    d.as_secs_f64()
}

/// Monotonic time since `start`, expressed on the epoch scale read at `start`.
#[derive(Debug, Clone, Copy)]
pub struct MonotonicClock {
    start: Instant,
    epoch_at_start: f64,
}

impl MonotonicClock {
    /// A clock that read `epoch_at_start` (s since the Unix epoch) at `start`.
    pub fn new(start: Instant, epoch_at_start: f64) -> MonotonicClock {
        MonotonicClock {
            start,
            epoch_at_start,
        }
    }

    /// Reads both clocks now.
    pub fn started_now() -> MonotonicClock {
        MonotonicClock::new(Instant::now(), epoch_now())
    }

    /// The clock's time at `now`.
    pub fn at(&self, now: Instant) -> Time {
        self.epoch_at_start + now.saturating_duration_since(self.start).as_secs_f64()
    }

    /// The clock's time now.
    pub fn now(&self) -> Time {
        self.at(Instant::now())
    }

    /// The instant at which the clock reads `t` (a core's deadline, to sleep until); the
    /// start for a time before it, `None` for one beyond any instant.
    pub fn instant_of(&self, t: Time) -> Option<Instant> {
        let after = Duration::try_from_secs_f64((t - self.epoch_at_start).max(0.0)).ok()?;
        self.start.checked_add(after)
    }
}

/// The process's clock, started on first use.
fn process_clock() -> &'static MonotonicClock {
    static CLOCK: OnceLock<MonotonicClock> = OnceLock::new();
    CLOCK.get_or_init(MonotonicClock::started_now)
}

/// Now, on the process's monotonic clock (epoch scale): what an IO edge hands a core.
pub fn monotonic_now() -> Time {
    process_clock().now()
}

/// What [`monotonic_now`] read (or will read) at `instant`: for a driver that already
/// holds an `Instant` (a tokio timer's, a packet's arrival).
pub fn time_at(instant: Instant) -> Time {
    process_clock().at(instant)
}

/// The instant at which [`monotonic_now`] reads `t` (for `sleep_until`); `None` beyond
/// any instant (sleep forever).
pub fn instant_of(t: Time) -> Option<Instant> {
    process_clock().instant_of(t)
}

/// Seconds since the Unix epoch (0 for a system clock set before 1970).
pub fn epoch_now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// (year, month 1-12, day 1-31) of a day count since 1970-01-01 in the proleptic
/// Gregorian calendar (the era-based conversion: 400-year eras of 146 097 days).
/// Counts beyond +-10^15 days (far outside any timestamp) are clamped, so no input
/// overflows.
pub fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days.clamp(-1_000_000_000_000_000, 1_000_000_000_000_000) + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    // month is 1..=12 and day 1..=31 by construction.
    (year, month as u32, day as u32)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn days_to_dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(-1), (1969, 12, 31));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(20_454), (2026, 1, 1));
        // 1797033305 s since the epoch: 2026-12-11 (a DUNE simulator log).
        assert_eq!(civil_from_days(1_797_033_305 / 86_400), (2026, 12, 11));
        // 9999-12-31, the last day IMC JSON prints as a date.
        assert_eq!(civil_from_days(2_932_896), (9999, 12, 31));
        // Extremes are clamped, not overflowed.
        let _ = civil_from_days(i64::MAX);
        let _ = civil_from_days(i64::MIN);
    }

    const T: f64 = 1_765_500_000.0;

    #[test]
    fn time_runs_on_the_monotonic_clock_from_the_epoch_read_at_start() {
        let start = Instant::now();
        let c = MonotonicClock::new(start, T);
        assert_eq!(c.at(start), T);
        let later = start + Duration::from_millis(2500);
        assert!((c.at(later) - (T + 2.5)).abs() < 1e-6);
        // An instant before the start (cannot come from a driver) reads as the start.
        if let Some(before) = start.checked_sub(Duration::from_secs(1)) {
            assert_eq!(c.at(before), T);
        }
    }

    #[test]
    fn deadlines_map_back_to_instants() {
        let start = Instant::now();
        let c = MonotonicClock::new(start, T);
        let d = c.instant_of(T + 10.0).unwrap();
        assert_eq!(d - start, Duration::from_secs(10));
        assert!((c.at(d) - (T + 10.0)).abs() < 1e-6);
        assert_eq!(c.instant_of(T - 5.0), Some(start), "overdue: now");
        assert_eq!(c.instant_of(f64::INFINITY), None);
        assert_eq!(c.instant_of(f64::NAN), Some(start));
    }

    #[test]
    fn the_process_clock_reads_the_epoch_and_never_goes_back() {
        let a = monotonic_now();
        let b = monotonic_now();
        assert!(b >= a);
        assert!(
            (a - epoch_now()).abs() < 5.0,
            "{a} is not on the epoch scale"
        );
        let deadline = instant_of(a + 1.0).unwrap();
        assert!(deadline > Instant::now() - Duration::from_secs(1));
    }

    #[test]
    fn earliest_deadline() {
        assert_eq!(earliest(None, None), None);
        assert_eq!(earliest(Some(2.0), None), Some(2.0));
        assert_eq!(earliest(None, Some(3.0)), Some(3.0));
        assert_eq!(earliest(Some(2.0), Some(1.0)), Some(1.0));
        assert_eq!(earliest(Some(2.0), Some(f64::NAN)), Some(2.0));
    }

    #[test]
    fn epoch_now_is_the_unix_time_in_seconds() {
        let secs = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let t = epoch_now();
        // Seconds, not ms or ns, and today's date (2020-01-01 .. 2100-01-01).
        assert!((1_577_836_800.0..4_102_444_800.0).contains(&t), "{t}");
        assert!((t - secs as f64).abs() < 5.0, "{t} vs {secs}");
    }
}
