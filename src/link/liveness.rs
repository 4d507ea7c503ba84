//! Link liveness from the time of the last received packet (pure, time passed in).
//!
//! A link is *up* while some valid packet from the vehicle arrived less than `timeout` ago.

use std::time::{Duration, Instant};

/// Tracks the last-receive time and answers "is the link up at `now`?".
#[derive(Debug, Clone)]
pub struct Liveness {
    timeout: Duration,
    last_rx: Option<Instant>,
}

impl Liveness {
    /// Nothing received yet; `timeout` is how long a link stays up after a packet.
    pub fn new(timeout: Duration) -> Self {
        Liveness {
            timeout,
            last_rx: None,
        }
    }

    /// A valid packet arrived at `now`.
    pub fn on_rx(&mut self, now: Instant) {
        // Keep the latest even if callers pass times slightly out of order.
        if self.last_rx.is_none_or(|t| now > t) {
            self.last_rx = Some(now);
        }
    }

    /// When the last packet arrived.
    pub fn last_rx(&self) -> Option<Instant> {
        self.last_rx
    }

    /// Time since the last packet (zero if `now` is before it).
    pub fn age(&self, now: Instant) -> Option<Duration> {
        self.last_rx.map(|t| now.saturating_duration_since(t))
    }

    /// Up: a packet arrived less than `timeout` before `now`.
    pub fn is_up(&self, now: Instant) -> bool {
        self.age(now).is_some_and(|age| age < self.timeout)
    }

    /// When the link goes down unless another packet arrives (`None` if never up).
    pub fn down_at(&self) -> Option<Instant> {
        self.last_rx.and_then(|t| t.checked_add(self.timeout))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn up_within_timeout_only() {
        let t0 = Instant::now();
        let s = Duration::from_secs(1);
        let mut l = Liveness::new(3 * s);
        assert!(!l.is_up(t0));
        assert_eq!(l.age(t0), None);
        assert_eq!(l.down_at(), None);
        l.on_rx(t0);
        assert!(l.is_up(t0));
        assert!(l.is_up(t0 + 2 * s));
        assert!(!l.is_up(t0 + 3 * s));
        assert_eq!(l.age(t0 + 2 * s), Some(2 * s));
        assert_eq!(l.down_at(), Some(t0 + 3 * s));
        l.on_rx(t0 + 5 * s);
        assert!(l.is_up(t0 + 7 * s));
        assert_eq!(l.last_rx(), Some(t0 + 5 * s));
    }

    #[test]
    fn out_of_order_times_keep_latest() {
        let t0 = Instant::now();
        let s = Duration::from_secs(1);
        let mut l = Liveness::new(3 * s);
        l.on_rx(t0 + 4 * s);
        l.on_rx(t0 + s);
        assert_eq!(l.last_rx(), Some(t0 + 4 * s));
        assert_eq!(l.age(t0), Some(Duration::ZERO));
    }
}
