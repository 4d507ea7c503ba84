//! Sample statistics shared by the harness metrics and the soak/bench figures.

/// Nearest-rank percentile `p` (0..1, clamped) of `sorted` (ascending); NaN when
/// empty. The rank is `ceil(p * n)`, at least 1: the p50 of 1..=100 is 50, the
/// p99 is 99.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let n = sorted.len();
    let rank = ((p.clamp(0.0, 1.0) * n as f64).ceil() as usize).clamp(1, n);
    sorted[rank - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_are_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(&v, 0.5), 50.0);
        assert_eq!(percentile(&v, 0.95), 95.0);
        assert_eq!(percentile(&v, 0.99), 99.0);
        assert_eq!(percentile(&v, 1.0), 100.0);
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 0.001), 1.0);
        // Out-of-range and NaN p stay inside the samples.
        assert_eq!(percentile(&v, 2.0), 100.0);
        assert_eq!(percentile(&v, -1.0), 1.0);
        assert_eq!(percentile(&v, f64::NAN), 1.0);
        assert!(percentile(&[], 0.5).is_nan());
        assert_eq!(percentile(&[3.0], 0.99), 3.0);
    }
}
