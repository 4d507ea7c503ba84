//! Metrics of a run for the comparison report.

use super::Run;
use imc_ros2::formation::controller::{EventKind, Phase, Status, Strategy};
use imc_ros2::formation::error_stats::ErrorAccumulator;
use imc_ros2::formation::mission::Role;
use imc_ros2::formation::plan::TeamPlan;
use imc_ros2::geo::{Wgs84, destination, haversine_distance};

/// Figures of one run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Metrics {
    /// The mission reached Done.
    pub completed: bool,
    /// START to Done (or to the end of the run), s.
    pub mission_time: f64,
    /// Mean formation error of the active slaves while running (true positions,
    /// position error), in units of epsilon.
    pub mean_error: f64,
    /// Largest TC1 error, in units of epsilon.
    pub max_error: f64,
    /// 95th percentile of the formation error samples, in units of epsilon.
    pub p95_error: f64,
    /// First to last active vehicle completing its mission plan, s (None if
    /// fewer than two completed).
    pub finish_spread: Option<f64>,
    /// Time with at least one active slave out of formation (error > epsilon), s.
    pub time_out: f64,
    /// Activations of CS1..CS5 (index 0..4).
    pub strategies: [u32; 5],
    /// TC2 (collision-avoidance) activations.
    pub tc2: u32,
    /// Speed changes sent (speed synchronisation).
    pub speed_changes: u32,
    /// Start skew, s (None if not every member reported EXECUTING).
    pub start_skew: Option<f64>,
    /// Smallest distance between two active vehicles while running, m.
    pub min_separation: f64,
    /// Out-of-band episodes of the slaves (true positions): one starts when a
    /// slave's error exceeds epsilon and ends when it is back below
    /// [`RECOVERED`] epsilon (the TC1 debounce), so an error hovering at the
    /// bound is one episode.
    pub violations: u32,
    /// Mean duration of those episodes, s (an episode still open at the end
    /// counts up to the end); None without any.
    pub time_out_per_violation: Option<f64>,
    /// Mean error in epsilon over the [`AFTER_RECOVERY`] s that follow the end of
    /// each episode (cut short by the next episode or the end); None without a
    /// recovery.
    pub error_after_recovery: Option<f64>,
    /// Largest slave error at START (first running sample), epsilon.
    pub start_error: f64,
    /// The pair of [`Metrics::min_separation`] and when (s after T0).
    pub min_separation_at: (usize, usize, f64),
}

impl Metrics {
    /// Every strategy and TC2 activation.
    pub fn activations(&self) -> u32 {
        self.strategies.iter().sum::<u32>() + self.tc2
    }
}

/// An out-of-band episode ends below this fraction of epsilon.
pub const RECOVERED: f64 = 0.9;
/// Window after a recovery over which [`Metrics::error_after_recovery`] is taken, s.
pub const AFTER_RECOVERY: f64 = 30.0;

/// Per-slave episode state.
#[derive(Debug, Default, Clone, Copy)]
struct SlaveTrack {
    out_since: Option<f64>,
    recovered_at: Option<f64>,
}

#[derive(Debug, Default)]
pub(super) struct Accumulator {
    tracks: Vec<SlaveTrack>,
    episodes: Vec<f64>,
    after_sum: f64,
    after_n: u64,
    start_error: Option<f64>,
    errors: ErrorAccumulator,
    time_out: f64,
    last_time: f64,
    min_sep: Option<f64>,
    min_at: (usize, usize, f64),
    // Every error sample, for the percentile (bounded by the mission length).
    samples: Vec<f64>,
}

impl Accumulator {
    /// Formation error from the vehicles' true positions, the same definition for
    /// every variant: `|p_slave - (p_master + offset)| / epsilon` (what TC1 says).
    pub fn sample(&mut self, st: &Status, plan: &TeamPlan, positions: &[Wgs84], dt: f64) {
        let mut out = false;
        let Some(&mp) = positions.get(plan.master) else {
            return;
        };
        if self.tracks.len() < plan.members.len() {
            self.tracks
                .resize(plan.members.len(), SlaveTrack::default());
        }
        let now = st.time;
        let first = self.start_error.is_none();
        let mut worst: f64 = 0.0;
        for (i, m) in plan.members.iter().enumerate() {
            let active = st.members.get(i).is_some_and(|r| r.active);
            if m.role != Role::Slave || !active || m.epsilon <= 0.0 {
                continue;
            }
            let Some(&p) = positions.get(i) else { continue };
            let desired = destination(mp, m.east.atan2(m.north), m.desired_distance);
            let e = haversine_distance(p, desired) / m.epsilon;
            self.errors.add(e);
            if self.samples.len() < 1_000_000 {
                self.samples.push(e);
            }
            out |= e > 1.0;
            worst = worst.max(e);
            let tr = &mut self.tracks[i];
            match tr.out_since {
                None if e > 1.0 => {
                    tr.out_since = Some(now);
                    tr.recovered_at = None;
                }
                Some(since) if e < RECOVERED => {
                    self.episodes.push(now - since);
                    tr.out_since = None;
                    tr.recovered_at = Some(now);
                }
                _ => {}
            }
            if tr.out_since.is_none()
                && let Some(r) = tr.recovered_at
            {
                if now - r <= AFTER_RECOVERY {
                    self.after_sum += e;
                    self.after_n += 1;
                } else {
                    tr.recovered_at = None;
                }
            }
        }
        if first {
            self.start_error = Some(worst);
        }
        if out {
            self.time_out += dt;
        }
        self.last_time = st.time;
    }

    /// Smallest pairwise distance of the active members' true positions.
    pub fn sample_separation(&mut self, st: &Status, positions: &[Wgs84]) {
        for i in 0..positions.len() {
            for j in i + 1..positions.len() {
                let active = |k: usize| st.members.get(k).is_some_and(|m| m.active);
                if active(i) && active(j) {
                    let d = haversine_distance(positions[i], positions[j]);
                    if self.min_sep.is_none_or(|m| d < m) {
                        self.min_sep = Some(d);
                        self.min_at = (i, j, st.time);
                    }
                }
            }
        }
    }

    pub fn finish(&self, run: &Run, phase: Phase) -> Metrics {
        let mut m = Metrics {
            completed: phase == Phase::Done,
            mean_error: self.errors.mean(),
            max_error: self.errors.max(),
            p95_error: if self.samples.is_empty() {
                0.0
            } else {
                let mut v = self.samples.clone();
                v.sort_by(f64::total_cmp);
                crate::stats::percentile(&v, 0.95)
            },
            time_out: self.time_out,
            min_separation: self.min_sep.unwrap_or(f64::NAN),
            start_error: self.start_error.unwrap_or(0.0),
            error_after_recovery: (self.after_n > 0).then(|| self.after_sum / self.after_n as f64),
            min_separation_at: self.min_at,
            ..Metrics::default()
        };
        let mut episodes = self.episodes.clone();
        for tr in &self.tracks {
            if let Some(since) = tr.out_since {
                episodes.push((self.last_time - since).max(0.0));
            }
        }
        m.violations = u32::try_from(episodes.len()).unwrap_or(u32::MAX);
        m.time_out_per_violation =
            (!episodes.is_empty()).then(|| episodes.iter().sum::<f64>() / episodes.len() as f64);
        let start = run.start_time.unwrap_or(0.0);
        m.mission_time = (self.last_time - start).max(0.0);
        for e in &run.events {
            match e.kind {
                EventKind::Strategy { strategy, .. } => {
                    let i = match strategy {
                        Strategy::Cs1 => 0,
                        Strategy::Cs2 => 1,
                        Strategy::Cs3 => 2,
                        Strategy::Cs4 => 3,
                        Strategy::Cs5 => 4,
                    };
                    m.strategies[i] += 1;
                }
                EventKind::Tc2Violated { .. } => m.tc2 += 1,
                EventKind::SpeedChanged { .. } => m.speed_changes += 1,
                EventKind::StartSkew { skew } => m.start_skew = Some(skew),
                EventKind::Phase {
                    to: Phase::Done, ..
                } => m.mission_time = e.time - start,
                _ => {}
            }
        }
        m
    }
}
