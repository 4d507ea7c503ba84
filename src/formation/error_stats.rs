//! Running statistics of a formation (TC1) error: what the coordinator's summary
//! reports per slave and the scenario harness per run. One definition, so the two
//! figures are computed alike; the unit (metres, epsilon) is the caller's.

/// Count, sum, sum of squares and largest value of error samples. No allocation;
/// the empty accumulator reports 0 for every figure.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ErrorAccumulator {
    n: u64,
    sum: f64,
    sum_sq: f64,
    max: f64,
}

impl ErrorAccumulator {
    /// Adds one sample (a non-negative, finite error; callers skip unknown ones).
    pub fn add(&mut self, error: f64) {
        self.n += 1;
        self.sum += error;
        self.sum_sq += error * error;
        self.max = self.max.max(error);
    }

    /// Samples added.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// Mean error; 0 without samples.
    pub fn mean(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.sum / self.n as f64
        }
    }

    /// Root-mean-square error; 0 without samples.
    pub fn rms(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            (self.sum_sq / self.n as f64).sqrt()
        }
    }

    /// Largest error; 0 without samples.
    pub fn max(&self) -> f64 {
        self.max
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_of_known_samples() {
        let mut a = ErrorAccumulator::default();
        assert_eq!((a.count(), a.mean(), a.rms(), a.max()), (0, 0.0, 0.0, 0.0));
        for e in [3.0, 4.0, 0.0, 5.0] {
            a.add(e);
        }
        assert_eq!(a.count(), 4);
        assert_eq!(a.mean(), 3.0);
        assert_eq!(a.rms(), (50.0f64 / 4.0).sqrt());
        assert_eq!(a.max(), 5.0);
    }
}
