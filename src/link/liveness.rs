//! Link liveness from the time of the last received packet (pure, time passed in).
//!
//! A link is *up* while some valid packet from the vehicle arrived less than `timeout` ago.

use std::time::Duration;

use crate::clock::{self, Time};

/// Tracks the last-receive time and answers "is the link up at `now`?".
#[derive(Debug, Clone)]
pub struct Liveness {
    timeout: Duration,
    last_rx: Option<Time>,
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
    pub fn on_rx(&mut self, now: Time) {
        // Keep the latest even if callers pass times slightly out of order.
        if self.last_rx.is_none_or(|t| now > t) {
            self.last_rx = Some(now);
        }
    }

    /// When the last packet arrived.
    pub fn last_rx(&self) -> Option<Time> {
        self.last_rx
    }

    /// Time since the last packet (zero if `now` is before it).
    pub fn age(&self, now: Time) -> Option<Duration> {
        self.last_rx
            .map(|t| Duration::try_from_secs_f64(now - t).unwrap_or(Duration::ZERO))
    }

    /// Up: a packet arrived less than `timeout` before `now`.
    pub fn is_up(&self, now: Time) -> bool {
        self.age(now).is_some_and(|age| age < self.timeout)
    }

    /// When the link goes down unless another packet arrives (`None` if never up).
    pub fn down_at(&self) -> Option<Time> {
        self.last_rx.map(|t| t + clock::secs(self.timeout))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const D: Duration = Duration::from_secs(1);
    const S: Time = 1.0;

    #[test]
    fn up_within_timeout_only() {
        let t0: Time = 1000.0;
        let mut l = Liveness::new(3 * D);
        assert!(!l.is_up(t0));
        assert_eq!(l.age(t0), None);
        assert_eq!(l.down_at(), None);
        l.on_rx(t0);
        assert!(l.is_up(t0));
        assert!(l.is_up(t0 + 2.0 * S));
        assert!(!l.is_up(t0 + 3.0 * S));
        assert_eq!(l.age(t0 + 2.0 * S), Some(2 * D));
        assert_eq!(l.down_at(), Some(t0 + 3.0 * S));
        l.on_rx(t0 + 5.0 * S);
        assert!(l.is_up(t0 + 7.0 * S));
        assert_eq!(l.last_rx(), Some(t0 + 5.0 * S));
    }

    #[test]
    fn out_of_order_times_keep_latest() {
        let t0: Time = 1000.0;
        let mut l = Liveness::new(3 * D);
        l.on_rx(t0 + 4.0 * S);
        l.on_rx(t0 + S);
        assert_eq!(l.last_rx(), Some(t0 + 4.0 * S));
        assert_eq!(l.age(t0), Some(Duration::ZERO));
    }
}
