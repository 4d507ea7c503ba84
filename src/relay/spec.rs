//! Command-line forms of relay settings: durations (`100ms`, `1.5s`, `2m`) and cut
//! windows (`START+LENGTH`, e.g. `30s+10s`).

use std::time::Duration;

use crate::relay::impairment::Cut;

/// A relay setting that could not be parsed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// Not a duration: a non-negative number followed by `us`, `ms`, `s` or `m`.
    #[error("{text:?} is not a duration (a number followed by us, ms, s or m, e.g. 100ms)")]
    Duration {
        /// The text given.
        text: String,
    },
    /// A probability outside 0..=1 (or not a number).
    #[error("--{name} {value} is not a probability (0 to 1)")]
    Probability {
        /// The setting.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// Not a cut window `START+LENGTH`.
    #[error("{text:?} is not a cut window START+LENGTH (e.g. 30s+10s)")]
    Cut {
        /// The text given.
        text: String,
    },
}

/// Parse a duration: a finite non-negative number with unit `us`, `ms`, `s` or `m`.
pub fn parse_duration(text: &str) -> Result<Duration, SpecError> {
    let err = || SpecError::Duration {
        text: text.to_string(),
    };
    let t = text.trim();
    // Longest suffix first: "ms" and "us" end in "s".
    let (number, scale) = if let Some(n) = t.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = t.strip_suffix("us") {
        (n, 1e-6)
    } else if let Some(n) = t.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = t.strip_suffix('m') {
        (n, 60.0)
    } else {
        return Err(err());
    };
    let value: f64 = number.trim().parse().map_err(|_| err())?;
    Duration::try_from_secs_f64(value * scale).map_err(|_| err())
}

/// Parse a cut window `START+LENGTH` (both durations, from the relay's start).
pub fn parse_cut(text: &str) -> Result<Cut, SpecError> {
    let err = || SpecError::Cut {
        text: text.to_string(),
    };
    let (start, length) = text.split_once('+').ok_or_else(err)?;
    let start = parse_duration(start).map_err(|_| err())?;
    let length = parse_duration(length).map_err(|_| err())?;
    Ok(Cut { start, length })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn durations() {
        assert_eq!(parse_duration("100ms").unwrap(), Duration::from_millis(100));
        assert_eq!(parse_duration("1.5s").unwrap(), Duration::from_millis(1500));
        assert_eq!(parse_duration("2m").unwrap(), Duration::from_secs(120));
        assert_eq!(parse_duration("250us").unwrap(), Duration::from_micros(250));
        for bad in ["", "10", "-1s", "NaNs", "infs", "1e400s", "s", "10h"] {
            assert!(parse_duration(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn cuts() {
        let c = parse_cut("30s+10s").unwrap();
        assert_eq!(c.start, Duration::from_secs(30));
        assert_eq!(c.length, Duration::from_secs(10));
        for bad in ["30s", "30s+", "+10s", "30+10", "a+b"] {
            assert!(parse_cut(bad).is_err(), "{bad}");
        }
    }
}
