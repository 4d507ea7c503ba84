//! The pure impairment model: seeded decisions per chunk or datagram, time as an input.
//!
//! Invariants: for [`Transport::Tcp`] the delivery times of one stream never decrease
//! (bytes stay in order) and corruption never changes a chunk's length; for
//! [`Transport::Udp`] each datagram is delivered zero, one or two times. The same
//! configuration, seed and inputs give the same outputs.

use std::time::Duration;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::relay::spec::SpecError;

/// Which kind of traffic the model shapes (see the [module table](crate::relay)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transport {
    /// A byte stream: order kept, no loss, duplication or reordering.
    Tcp,
    /// Datagrams: loss, duplication and reordering apply.
    Udp,
}

/// A scheduled outage: from `start` (since the relay started) for `length`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cut {
    /// When the cut begins, from the relay's start.
    pub start: Duration,
    /// How long it lasts.
    pub length: Duration,
}

impl Cut {
    /// Whether `now` (since the relay started) lies inside the window `[start, start+length)`.
    pub fn contains(&self, now: Duration) -> bool {
        now >= self.start && now < self.start.saturating_add(self.length)
    }
}

/// What to do to the traffic. Probabilities are per chunk/datagram, except `corrupt`,
/// which is per byte.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpairmentConfig {
    /// TCP or UDP semantics.
    pub transport: Transport,
    /// Fixed one-way delay.
    pub delay: Duration,
    /// Delay varies uniformly in `delay ± jitter` (never below zero).
    pub jitter: Duration,
    /// UDP: probability a datagram is dropped.
    pub loss: f64,
    /// UDP: probability a datagram is sent twice.
    pub duplicate: f64,
    /// UDP: probability a datagram is held back by `reorder_hold` so later ones overtake it.
    pub reorder: f64,
    /// How long a reordered datagram is held back.
    pub reorder_hold: Duration,
    /// Probability that a byte gets one bit flipped.
    pub corrupt: f64,
    /// TCP: probability that a chunk (and so everything after it) stalls by `stall_for`.
    pub stall: f64,
    /// How long a TCP stall lasts.
    pub stall_for: Duration,
    /// Scheduled outages.
    pub cuts: Vec<Cut>,
}

impl ImpairmentConfig {
    /// No impairment at all for `transport` (a plain relay).
    pub fn new(transport: Transport) -> Self {
        ImpairmentConfig {
            transport,
            delay: Duration::ZERO,
            jitter: Duration::ZERO,
            loss: 0.0,
            duplicate: 0.0,
            reorder: 0.0,
            reorder_hold: Duration::from_millis(50),
            corrupt: 0.0,
            stall: 0.0,
            stall_for: Duration::from_secs(1),
            cuts: Vec::new(),
        }
    }

    /// Check that every probability is a number in 0..=1.
    pub fn validate(&self) -> Result<(), SpecError> {
        let probabilities = [
            ("loss", self.loss),
            ("duplicate", self.duplicate),
            ("reorder", self.reorder),
            ("corrupt", self.corrupt),
            ("stall", self.stall),
        ];
        for (name, value) in probabilities {
            if !(0.0..=1.0).contains(&value) {
                return Err(SpecError::Probability { name, value });
            }
        }
        Ok(())
    }

    /// Whether `now` lies inside any cut window.
    pub fn cut_active(&self, now: Duration) -> bool {
        self.cuts.iter().any(|c| c.contains(now))
    }
}

/// Running totals of one direction.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ImpairmentCounters {
    /// Chunks or datagrams offered to the model.
    pub received: u64,
    /// Deliveries scheduled (duplicates included).
    pub forwarded: u64,
    /// Bytes in the scheduled deliveries.
    pub forwarded_bytes: u64,
    /// Datagrams lost on purpose.
    pub dropped: u64,
    /// Extra copies scheduled.
    pub duplicated: u64,
    /// Datagrams held back to be overtaken.
    pub reordered: u64,
    /// Bytes with a flipped bit.
    pub corrupted: u64,
    /// TCP stalls started.
    pub stalls: u64,
    /// Chunks or datagrams dropped because a cut was active.
    pub cut: u64,
}

/// One direction of the relay: the configuration, a seeded generator and counters.
#[derive(Debug, Clone)]
pub struct Impairment {
    config: ImpairmentConfig,
    rng: StdRng,
    counters: ImpairmentCounters,
    /// TCP: the last delivery time of this stream, so chunks never overtake.
    last_delivery: Duration,
}

impl Impairment {
    /// A model for `config` with generator seed `seed`.
    pub fn new(config: ImpairmentConfig, seed: u64) -> Result<Self, SpecError> {
        config.validate()?;
        Ok(Impairment {
            config,
            rng: StdRng::seed_from_u64(seed),
            counters: ImpairmentCounters::default(),
            last_delivery: Duration::ZERO,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ImpairmentConfig {
        &self.config
    }

    /// The running totals.
    pub fn counters(&self) -> &ImpairmentCounters {
        &self.counters
    }

    /// Whether a cut is active at `now`.
    pub fn cut_active(&self, now: Duration) -> bool {
        self.config.cut_active(now)
    }

    /// A new TCP stream starts: forget the previous stream's last delivery time.
    pub fn reset_stream(&mut self) {
        self.last_delivery = Duration::ZERO;
    }

    /// Decide the fate of one chunk (TCP) or datagram (UDP) that arrived at `now` (since
    /// the relay started): the deliveries as `(deliver_at, bytes)`, possibly none.
    pub fn schedule(&mut self, now: Duration, bytes: &[u8]) -> Vec<(Duration, Vec<u8>)> {
        self.counters.received = self.counters.received.saturating_add(1);
        if self.config.cut_active(now) {
            self.counters.cut = self.counters.cut.saturating_add(1);
            return Vec::new();
        }
        let udp = self.config.transport == Transport::Udp;
        if udp && self.chance(self.config.loss) {
            self.counters.dropped = self.counters.dropped.saturating_add(1);
            return Vec::new();
        }
        let mut data = bytes.to_vec();
        self.corrupt(&mut data);
        let mut at = now.saturating_add(self.sample_delay());
        let mut out = Vec::with_capacity(2);
        if udp {
            if self.chance(self.config.reorder) {
                self.counters.reordered = self.counters.reordered.saturating_add(1);
                at = at.saturating_add(self.config.reorder_hold);
            }
            if self.chance(self.config.duplicate) {
                self.counters.duplicated = self.counters.duplicated.saturating_add(1);
                out.push((at, data.clone()));
            }
        } else {
            if self.chance(self.config.stall) {
                self.counters.stalls = self.counters.stalls.saturating_add(1);
                at = at.saturating_add(self.config.stall_for);
            }
            at = at.max(self.last_delivery);
            self.last_delivery = at;
        }
        out.push((at, data));
        for (_, d) in &out {
            self.counters.forwarded = self.counters.forwarded.saturating_add(1);
            self.counters.forwarded_bytes =
                self.counters.forwarded_bytes.saturating_add(d.len() as u64);
        }
        out
    }

    fn chance(&mut self, p: f64) -> bool {
        // gen_bool panics outside 0..=1; validate() rules that out, and p == 0 draws
        // nothing so an unimpaired run consumes no randomness.
        p > 0.0 && self.rng.gen_bool(p.clamp(0.0, 1.0))
    }

    fn sample_delay(&mut self) -> Duration {
        let delay = self.config.delay.as_secs_f64();
        let jitter = self.config.jitter.as_secs_f64();
        if jitter <= 0.0 {
            return self.config.delay;
        }
        let offset = self.rng.gen_range(-jitter..=jitter);
        Duration::try_from_secs_f64((delay + offset).max(0.0)).unwrap_or(Duration::ZERO)
    }

    fn corrupt(&mut self, data: &mut [u8]) {
        if self.config.corrupt <= 0.0 {
            return;
        }
        for byte in data.iter_mut() {
            if self.rng.gen_bool(self.config.corrupt.clamp(0.0, 1.0)) {
                let bit: u32 = self.rng.gen_range(0..8);
                *byte ^= 1u8 << bit;
                self.counters.corrupted = self.counters.corrupted.saturating_add(1);
            }
        }
    }
}

#[cfg(test)]
#[path = "impairment_tests.rs"]
mod tests;
