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
    /// The pair of [`Metrics::min_separation`] and when (s after T0).
    pub min_separation_at: (usize, usize, f64),
}

impl Metrics {
    /// Every strategy and TC2 activation.
    pub fn activations(&self) -> u32 {
        self.strategies.iter().sum::<u32>() + self.tc2
    }
}

#[derive(Debug, Default)]
pub(super) struct Accumulator {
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
            min_separation_at: self.min_at,
            ..Metrics::default()
        };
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
