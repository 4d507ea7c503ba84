//! Control-loop timing: how long each tick of the coordinator took (controller,
//! status publication, requests sent) and how regular the ticks were. Pure
//! accumulation of durations the node measures; reported in the headless summary
//! (`loop_timing`), so a soak shows whether the loop keeps its rate.
//!
//! Durations go into a fixed histogram (10 us buckets up to 100 ms - a whole
//! period at 10 Hz - then one overflow bucket), so memory stays bounded however long the run.

use serde::Serialize;

/// Histogram bucket width, s.
const BUCKET_S: f64 = 10e-6;
/// Buckets below the overflow bucket (100 ms / 10 us).
const BUCKETS: usize = 10_000;

/// The loop timing as the summary reports it. Times in milliseconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct LoopTimingSummary {
    /// Ticks measured.
    pub ticks: u64,
    /// Mean tick duration, ms.
    pub mean_ms: f64,
    /// Median tick duration, ms (10 us resolution).
    pub p50_ms: f64,
    /// 99th percentile of the tick duration, ms (10 us resolution).
    pub p99_ms: f64,
    /// Longest tick, ms.
    pub max_ms: f64,
    /// Longest time between the starts of two ticks, ms (the period when the
    /// loop keeps up).
    pub max_interval_ms: f64,
    /// Ticks that started more than 1.5 periods after the previous one.
    pub late_ticks: u64,
}

/// Accumulates tick durations and intervals. See the module documentation.
#[derive(Debug, Clone)]
pub struct LoopTiming {
    period_s: f64,
    counts: Vec<u64>,
    ticks: u64,
    sum_s: f64,
    max_s: f64,
    last_start: Option<f64>,
    max_interval_s: f64,
    late: u64,
}

impl LoopTiming {
    /// A timing for a loop of period `period_s` (seconds).
    pub fn new(period_s: f64) -> LoopTiming {
        LoopTiming {
            period_s,
            counts: vec![0; BUCKETS + 1],
            ticks: 0,
            sum_s: 0.0,
            max_s: 0.0,
            last_start: None,
            max_interval_s: 0.0,
            late: 0,
        }
    }

    /// A new loop period (the rate parameter changed): later ticks are judged
    /// late against it.
    pub fn set_period(&mut self, period_s: f64) {
        self.period_s = period_s;
        self.last_start = None;
    }

    /// One tick that started at `start` (any monotonic clock, s) and took
    /// `duration` s. Negative or non-finite values are ignored.
    pub fn record(&mut self, start: f64, duration: f64) {
        if !(start.is_finite() && duration.is_finite() && duration >= 0.0) {
            return;
        }
        if let Some(prev) = self.last_start {
            let interval = start - prev;
            if interval > self.max_interval_s {
                self.max_interval_s = interval;
            }
            if interval > 1.5 * self.period_s {
                self.late += 1;
            }
        }
        self.last_start = Some(start);
        let bucket = ((duration / BUCKET_S) as usize).min(BUCKETS);
        if let Some(c) = self.counts.get_mut(bucket) {
            *c += 1;
        }
        self.ticks += 1;
        self.sum_s += duration;
        self.max_s = self.max_s.max(duration);
    }

    /// Upper edge of the bucket holding the `q` quantile, s (the exact maximum
    /// for the overflow bucket).
    fn quantile(&self, q: f64) -> f64 {
        if self.ticks == 0 {
            return 0.0;
        }
        let rank = ((self.ticks as f64) * q).ceil().max(1.0) as u64;
        let mut seen = 0;
        for (i, c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                return if i == BUCKETS {
                    self.max_s
                } else {
                    ((i + 1) as f64 * BUCKET_S).min(self.max_s)
                };
            }
        }
        self.max_s
    }

    /// The figures so far.
    pub fn summary(&self) -> LoopTimingSummary {
        let mean = if self.ticks > 0 {
            self.sum_s / self.ticks as f64
        } else {
            0.0
        };
        LoopTimingSummary {
            ticks: self.ticks,
            mean_ms: mean * 1e3,
            p50_ms: self.quantile(0.5) * 1e3,
            p99_ms: self.quantile(0.99) * 1e3,
            max_ms: self.max_s * 1e3,
            max_interval_ms: self.max_interval_s * 1e3,
            late_ticks: self.late,
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn quantiles_mean_and_max_of_known_durations() {
        let mut t = LoopTiming::new(0.1);
        // 100 ticks of 1..=100 x 0.1 ms, 0.1 s apart.
        for i in 1..=100 {
            t.record(i as f64 * 0.1, i as f64 * 1e-4);
        }
        let s = t.summary();
        assert_eq!(s.ticks, 100);
        assert!((s.mean_ms - 5.05).abs() < 1e-9, "{s:?}");
        // The 50th duration is 5.0 ms: its bucket's upper edge is 5.01 ms at most.
        assert!(s.p50_ms >= 5.0 - 1e-9 && s.p50_ms <= 5.01 + 1e-9, "{s:?}");
        assert!(s.p99_ms >= 9.9 - 1e-9 && s.p99_ms <= 9.91 + 1e-9, "{s:?}");
        assert!((s.max_ms - 10.0).abs() < 1e-9);
        assert!((s.max_interval_ms - 100.0).abs() < 1e-6);
        assert_eq!(s.late_ticks, 0);
    }

    #[test]
    fn late_ticks_and_overflow_are_counted() {
        let mut t = LoopTiming::new(0.1);
        t.record(0.0, 0.001);
        t.record(0.1, 0.001);
        t.record(0.4, 2.5); // 0.3 s after the previous start, and over 100 ms long
        t.record(f64::NAN, 0.001); // ignored
        t.record(0.5, -1.0); // ignored
        let s = t.summary();
        assert_eq!(s.ticks, 3);
        assert_eq!(s.late_ticks, 1);
        assert!((s.max_interval_ms - 300.0).abs() < 1e-6);
        assert!((s.p99_ms - 2500.0).abs() < 1e-9, "{s:?}");
        assert!((s.max_ms - 2500.0).abs() < 1e-9);
    }

    #[test]
    fn an_empty_timing_reports_zeros() {
        assert_eq!(LoopTiming::new(0.1).summary(), LoopTimingSummary::default());
    }
}
