//! The wall clock, read in one place, and the calendar date of a day count
//! (IMC JSON times, the simulator's GPS fix, keystore validity dates).
//!
//! IMC timestamps and ROS stamps are seconds since the Unix epoch. The sans-IO
//! cores (codec, link tracker, formation controller, simulator engine, the nodes'
//! decision modules) are handed `now` and never read a clock themselves, so only
//! the IO edges (link drivers, the simulator's tasks, the nodes, the binaries)
//! call [`epoch_now`].

use std::time::{SystemTime, UNIX_EPOCH};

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
