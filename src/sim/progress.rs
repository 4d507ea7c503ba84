//! Plan progress and ETA computed the way DUNE's Plan.Engine does
//! (`docs/imc-protocol.md` section 5): a time profile built at parse time from the
//! vehicle position, then progress derived from the running maneuver's ETA, monotonic,
//! −1 when it cannot be computed.

use crate::geo::{Wgs84, displacement};
use crate::imc::{PlanStatistics, PlanStatisticsProperties, PlanStatisticsType};

use super::plan::ParsedPlan;

/// DUNE's `Time Of Arrival Factor`: each leg's estimate is shortened by this many
/// seconds' worth of distance at the leg's speed.
pub const TIME_OF_ARRIVAL_FACTOR: f64 = 5.0;

/// Time profile of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeProfile {
    /// Cumulative time at the end of each maneuver of the execution sequence, s;
    /// `None` from the first maneuver whose duration is unknown (forever) on.
    pub cumulative: Vec<(usize, Option<f64>)>,
    /// Leg distance of each maneuver of the sequence, m.
    pub distances: Vec<(usize, f64)>,
    /// Duration of the timed part (end of the last maneuver with a known duration), s.
    pub exec_s: f64,
    /// `exec_s` plus the calibration time, s.
    pub total_s: f64,
    /// Progress can be computed (linear, acyclic plan with a timed part).
    pub linear: bool,
    /// PlanStatistics properties.
    pub properties: PlanStatisticsProperties,
}

impl TimeProfile {
    /// Builds the profile of `plan` starting at `from`; `calibration_s` is added to
    /// the total when the plan calibrates first.
    pub fn new(plan: &ParsedPlan, from: Wgs84, calibration_s: f64) -> Self {
        let (seq, cyclic) = plan.sequence();
        let mut properties = PlanStatisticsProperties::BASIC;
        if plan.nonlinear {
            properties |= PlanStatisticsProperties::NONLINEAR;
        }
        if cyclic {
            properties |= PlanStatisticsProperties::CYCLICAL;
        }
        let mut here = from;
        let mut t = Some(0.0);
        let mut exec_s = 0.0;
        let mut cumulative = Vec::with_capacity(seq.len());
        let mut distances = Vec::with_capacity(seq.len());
        for &i in &seq {
            let Some(m) = plan.maneuvers.get(i) else {
                break;
            };
            let wp = m.spec.waypoint();
            let dist =
                (displacement(here, wp).horizontal_norm() - m.spec.arrival_offset_m()).max(0.0);
            let speed = m.spec.speed_mps();
            let travel = (dist - TIME_OF_ARRIVAL_FACTOR * speed).max(0.0) / speed;
            t = match (t, m.spec.dwell_s()) {
                (Some(t0), Some(dwell)) => Some(t0 + travel + dwell),
                _ => {
                    properties |= PlanStatisticsProperties::INFINITE;
                    None
                }
            };
            if let Some(v) = t {
                exec_s = v;
            }
            cumulative.push((i, t));
            distances.push((i, dist));
            here = wp;
        }
        let linear = !plan.nonlinear && !cyclic && exec_s > 0.0;
        TimeProfile {
            cumulative,
            distances,
            exec_s,
            total_s: exec_s + calibration_s.max(0.0),
            linear,
            properties,
        }
    }

    /// Cumulative time at the end of maneuver `index`, if known.
    pub fn cumulative_at(&self, index: usize) -> Option<f64> {
        self.cumulative
            .iter()
            .find(|(i, _)| *i == index)
            .and_then(|(_, t)| *t)
    }

    /// True when `index` comes after the last maneuver with a known end time.
    pub fn past_timed_part(&self, index: usize) -> bool {
        let pos = self.cumulative.iter().position(|(i, _)| *i == index);
        let last_timed = self.cumulative.iter().rposition(|(_, t)| t.is_some());
        match (pos, last_timed) {
            (Some(p), Some(l)) => p > l,
            _ => false,
        }
    }

    /// PREPLAN statistics in DUNE's format: `durations` =
    /// `Total=87.2,Execution=87.2,Calibration=0.0,Maneuver goto1=42.2,...` (seconds,
    /// one decimal); `distances`, `actions`, `fuel` empty (DUNE leaves distances
    /// empty; fuel is not modelled).
    pub fn statistics(&self, plan: &ParsedPlan) -> PlanStatistics {
        let mut durations = vec![
            format!("Total={:.1}", self.total_s),
            format!("Execution={:.1}", self.exec_s),
            format!("Calibration={:.1}", self.total_s - self.exec_s),
        ];
        let mut prev = 0.0;
        for &(i, t) in &self.cumulative {
            if let (Some(t), Some(m)) = (t, plan.maneuvers.get(i)) {
                durations.push(format!("Maneuver {}={:.1}", m.id, t - prev));
                prev = t;
            }
        }
        PlanStatistics {
            plan_id: plan.spec.plan_id.clone(),
            r#type: PlanStatisticsType::PREPLAN,
            properties: self.properties,
            durations: durations.join(",").into(),
            ..Default::default()
        }
    }
}

/// Monotonic progress tracker of one plan execution.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    profile: TimeProfile,
    best: f64,
}

impl Progress {
    /// Tracker for `profile`, at 0 %.
    pub fn new(profile: TimeProfile) -> Self {
        Progress { profile, best: 0.0 }
    }

    /// The profile.
    pub fn profile(&self) -> &TimeProfile {
        &self.profile
    }

    /// Progress while calibrating with `remaining_s` left, percent or −1.
    pub fn calibrating(&mut self, remaining_s: f64) -> f64 {
        if !self.profile.linear || self.profile.total_s <= 0.0 {
            return -1.0;
        }
        let p = 100.0
            * (1.0 - (remaining_s.max(0.0) + self.profile.exec_s) / self.profile.total_s)
                .clamp(0.0, 1.0);
        self.raise(p)
    }

    /// Progress while maneuver `index` runs with `maneuver_eta_s` (VehicleState
    /// maneuver_eta; 0 and 65535 mean unknown), percent or −1.
    pub fn executing(&mut self, index: usize, maneuver_eta_s: u16) -> f64 {
        let pf = &self.profile;
        if !pf.linear || pf.exec_s <= 0.0 || pf.total_s <= 0.0 {
            return -1.0;
        }
        if pf.past_timed_part(index) {
            return self.raise(100.0);
        }
        if maneuver_eta_s == 0 || maneuver_eta_s == u16::MAX {
            return if self.best > 0.0 { self.best } else { -1.0 };
        }
        let Some(at) = pf.cumulative_at(index) else {
            return -1.0;
        };
        let time_left = (pf.exec_s - at + f64::from(maneuver_eta_s)).clamp(0.0, pf.exec_s);
        let exec_prog = 100.0 * (1.0 - time_left / pf.exec_s);
        let p = 100.0 - (100.0 * pf.exec_s / pf.total_s) * (1.0 - exec_prog / 100.0);
        self.raise(p)
    }

    /// Plan ETA for `progress` (DUNE: `total · (1 − progress/100)`, −1 when unknown).
    pub fn eta(&self, progress: f64) -> i32 {
        if progress < 0.0 {
            return -1;
        }
        // Truncation like DUNE's (int) cast; bounded by the u16 durations involved.
        (self.profile.total_s * (1.0 - progress / 100.0)).clamp(0.0, f64::from(i32::MAX)) as i32
    }

    fn raise(&mut self, p: f64) -> f64 {
        if p.is_finite() && p > self.best {
            self.best = p.min(100.0);
        }
        self.best
    }
}
