//! Capped exponential backoff between connection attempts (pure, no clock).
//!
//! Delays go `min, 2·min, 4·min, ...` up to `max` and stay there; [`Backoff::reset`] after
//! a connection proved healthy (the driver resets on the first valid packet, not on a bare
//! TCP connect, so a server that accepts and drops at once does not make us spin at `min`).

use std::time::Duration;

/// Capped exponential backoff schedule.
#[derive(Debug, Clone)]
pub struct Backoff {
    min: Duration,
    max: Duration,
    next: Duration,
}

impl Backoff {
    /// A schedule from `min` doubling up to `max` (`max` below `min` is raised to `min`).
    pub fn new(min: Duration, max: Duration) -> Self {
        Backoff {
            min,
            max: max.max(min),
            next: min,
        }
    }

    /// The delay before the next attempt; advances the schedule.
    pub fn next_delay(&mut self) -> Duration {
        let delay = self.next;
        self.next = self.next.saturating_mul(2).min(self.max);
        delay
    }

    /// Peek at the delay [`next_delay`](Self::next_delay) would return.
    pub fn peek(&self) -> Duration {
        self.next
    }

    /// Back to `min` (after a healthy connection).
    pub fn reset(&mut self) {
        self.next = self.min;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(v: u64) -> Duration {
        Duration::from_millis(v)
    }

    #[test]
    fn doubles_then_caps() {
        let mut b = Backoff::new(ms(100), ms(1000));
        let got: Vec<_> = (0..7).map(|_| b.next_delay()).collect();
        assert_eq!(
            got,
            [
                ms(100),
                ms(200),
                ms(400),
                ms(800),
                ms(1000),
                ms(1000),
                ms(1000)
            ]
        );
    }

    #[test]
    fn reset_starts_over() {
        let mut b = Backoff::new(ms(50), ms(400));
        b.next_delay();
        b.next_delay();
        assert_eq!(b.peek(), ms(200));
        b.reset();
        assert_eq!(b.next_delay(), ms(50));
    }

    #[test]
    fn max_below_min_and_huge_values() {
        let mut b = Backoff::new(ms(500), ms(10));
        assert_eq!(b.next_delay(), ms(500));
        assert_eq!(b.next_delay(), ms(500));
        let mut h = Backoff::new(Duration::MAX / 2 + ms(1), Duration::MAX);
        h.next_delay();
        assert_eq!(h.next_delay(), Duration::MAX);
    }
}
