//! [`ReceiveBackoff`]: how a receive loop waits after a DDS error.

use std::time::Duration;

/// Exponential back-off for a persistent DDS receive error: 100 ms doubling to 5 s, reset
/// by the next successful take (a broken reader does not spin a core nor flood the log).
#[derive(Debug, Default)]
pub struct ReceiveBackoff {
    failures: u32,
}

impl ReceiveBackoff {
    /// Most time between two attempts.
    pub const MAX: Duration = Duration::from_secs(5);

    /// The delay before the next attempt, after one more failure.
    pub fn next_delay(&mut self) -> Duration {
        let d = Duration::from_millis(100)
            .saturating_mul(1u32 << self.failures.min(6))
            .min(Self::MAX);
        self.failures = self.failures.saturating_add(1);
        d
    }

    /// A take succeeded.
    pub fn reset(&mut self) {
        self.failures = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn receive_errors_back_off_to_a_bound_and_reset() {
        let mut b = ReceiveBackoff::default();
        let delays: Vec<Duration> = (0..10).map(|_| b.next_delay()).collect();
        assert_eq!(delays[0], Duration::from_millis(100));
        assert_eq!(delays[1], Duration::from_millis(200));
        assert!(delays.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!(
            *delays.last().unwrap_or(&Duration::ZERO),
            ReceiveBackoff::MAX
        );
        b.reset();
        assert_eq!(b.next_delay(), Duration::from_millis(100));
    }
}
