//! The mission journal: what the headless summary (`--summary FILE`) reports.
//! Pure accumulation: the core feeds it events, status snapshots and request
//! outcomes with their times; [`Journal::summary`] gives the serialisable result.
//!
//! Times in the summary are seconds since the mission was loaded.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::formation::controller::{Phase, Status};
use crate::formation::error_stats::ErrorAccumulator;
use crate::formation::mission::Role;
use crate::ros::msg::FormationEvent;

use super::formation_msgs::phase_name;

/// How a mission ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Every active member finished its plan.
    Done,
    /// Aborted (operator, replan or a master fault).
    Aborted,
    /// The time limit was reached first (the team was then aborted).
    TimeLimit,
    /// The team never became ready (not every member heard from, or prepare did
    /// not complete in time).
    NotReady,
    /// Still running when the summary was taken.
    Running,
}

impl Outcome {
    /// The mission succeeded.
    pub fn success(self) -> bool {
        self == Outcome::Done
    }
}

/// Formation-error statistics of one slave while the mission ran.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Samples (one per loop tick with a known error).
    pub samples: u64,
    /// Mean TC1 error, m.
    pub mean_m: f64,
    /// Root-mean-square TC1 error, m.
    pub rms_m: f64,
    /// Largest TC1 error, m.
    pub max_m: f64,
    /// Time with the error above epsilon, s.
    pub time_out_of_formation_s: f64,
}

/// One vehicle in the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleSummary {
    /// Vehicle name.
    pub name: String,
    /// `master` or `slave`.
    pub role: &'static str,
    /// Still in the team at the end.
    pub active: bool,
    /// Finished its mission plan.
    pub finished: bool,
    /// Final mission progress, percent.
    pub progress: f64,
    /// Epsilon, m.
    pub epsilon_m: f64,
    /// TC1 error statistics while running (slaves).
    pub error: ErrorStats,
}

/// One event with its time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventRecord {
    /// s since load.
    pub t: f64,
    /// Short kind name (`phase`, `cs1`, `tc1_violated`, `fault`, ...).
    pub kind: String,
    /// Vehicles concerned.
    pub vehicles: Vec<String>,
    /// The operator's text.
    pub text: String,
}

/// Request statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct RequestStats {
    /// Requests published.
    pub sent: u64,
    /// Acknowledged with SUCCESS.
    pub succeeded: u64,
    /// FAILURE (from the vehicle, the bridge, or the coordinator's own timeout).
    pub failed: u64,
}

/// The headless summary written as JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Mission name.
    pub mission: String,
    /// How it ended.
    pub outcome: Outcome,
    /// `outcome == done`.
    pub success: bool,
    /// Epoch time of the load, s.
    pub loaded_at_epoch_s: f64,
    /// First entry into each phase, s since load.
    pub phase_times: BTreeMap<&'static str, f64>,
    /// Time from start to the end (done or aborted), s.
    pub mission_time_s: Option<f64>,
    /// Time between the first and the last START acknowledgement, s.
    pub start_skew_s: Option<f64>,
    /// Time between the first and the last member reporting its mission plan
    /// executing (PlanControlState), s.
    pub start_skew_executing_s: Option<f64>,
    /// Team progress at the end, percent.
    pub team_progress: f64,
    /// Per vehicle.
    pub vehicles: Vec<VehicleSummary>,
    /// Requests.
    pub requests: RequestStats,
    /// Every event, in order.
    pub events: Vec<EventRecord>,
    /// Control-loop tick durations (set by the node; absent when not measured).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loop_timing: Option<super::timing::LoopTimingSummary>,
}

#[derive(Debug, Clone, Default)]
struct ErrAcc {
    errors: ErrorAccumulator,
    out_s: f64,
}

/// Accumulates one mission. See the module documentation.
#[derive(Debug, Clone)]
pub struct Journal {
    mission: String,
    t0: f64,
    phase_times: BTreeMap<&'static str, f64>,
    last_sample: Option<f64>,
    errors: Vec<ErrAcc>,
    events: Vec<EventRecord>,
    requests: RequestStats,
    start_skew: Option<f64>,
    start_skew_executing: Option<f64>,
    started_at: Option<f64>,
    ended_at: Option<f64>,
}

/// Most events kept (a long mission with a flapping constraint stays bounded).
pub const MAX_EVENTS: usize = 10_000;

impl Journal {
    /// A journal for `mission` loaded at `now` (epoch s).
    pub fn new(mission: &str, now: f64) -> Journal {
        let mut phase_times = BTreeMap::new();
        phase_times.insert(phase_name(Phase::Loaded), 0.0);
        Journal {
            mission: mission.to_owned(),
            t0: now,
            phase_times,
            last_sample: None,
            errors: Vec::new(),
            events: Vec::new(),
            requests: RequestStats::default(),
            start_skew: None,
            start_skew_executing: None,
            started_at: None,
            ended_at: None,
        }
    }

    /// Seconds since load.
    pub fn rel(&self, now: f64) -> f64 {
        now - self.t0
    }

    /// A phase was entered at `now`.
    pub fn phase(&mut self, phase: Phase, now: f64) {
        let t = self.rel(now);
        self.phase_times.entry(phase_name(phase)).or_insert(t);
        match phase {
            Phase::Running => {
                self.started_at.get_or_insert(now);
            }
            Phase::Done | Phase::Aborted => {
                self.ended_at.get_or_insert(now);
            }
            _ => {}
        }
    }

    /// An event (already translated) happened.
    pub fn event(&mut self, kind: &str, msg: &FormationEvent, time: f64) {
        if self.events.len() < MAX_EVENTS {
            self.events.push(EventRecord {
                t: self.rel(time),
                kind: kind.to_owned(),
                vehicles: msg.vehicles.clone(),
                text: msg.text.clone(),
            });
        }
    }

    /// A request was published.
    pub fn request_sent(&mut self) {
        self.requests.sent += 1;
    }

    /// A request ended: SUCCESS (`true`) or FAILURE.
    pub fn request_done(&mut self, success: bool) {
        if success {
            self.requests.succeeded += 1;
        } else {
            self.requests.failed += 1;
        }
    }

    /// The START acknowledgement skew was measured.
    pub fn start_skew(&mut self, skew: f64) {
        self.start_skew = Some(skew);
    }

    /// The executing-report skew was measured.
    pub fn start_skew_executing(&mut self, skew: f64) {
        self.start_skew_executing = Some(skew);
    }

    /// A status snapshot at `now` (one per loop tick): error statistics are
    /// accumulated while the mission runs, weighted by the tick interval.
    pub fn sample(&mut self, status: &Status, now: f64) {
        let dt = self.last_sample.map_or(0.0, |t| (now - t).max(0.0));
        self.last_sample = Some(now);
        if self.errors.len() < status.members.len() {
            self.errors.resize(status.members.len(), ErrAcc::default());
        }
        if status.phase != Phase::Running {
            return;
        }
        for (m, acc) in status.members.iter().zip(self.errors.iter_mut()) {
            if m.role != Role::Slave || !m.active || m.finished || !m.error.is_finite() {
                continue;
            }
            acc.errors.add(m.error);
            if m.error > m.epsilon {
                acc.out_s += dt;
            }
        }
    }

    /// The summary as of `status` with `outcome`.
    pub fn summary(&self, status: Option<&Status>, outcome: Outcome, now: f64) -> Summary {
        let vehicles = status
            .map(|s| {
                s.members
                    .iter()
                    .enumerate()
                    .map(|(i, m)| {
                        let acc = self.errors.get(i).cloned().unwrap_or_default();
                        VehicleSummary {
                            name: m.name.clone(),
                            role: match m.role {
                                Role::Master => "master",
                                Role::Slave => "slave",
                            },
                            active: m.active,
                            finished: m.finished,
                            progress: m.progress,
                            epsilon_m: m.epsilon,
                            error: ErrorStats {
                                samples: acc.errors.count(),
                                mean_m: acc.errors.mean(),
                                rms_m: acc.errors.rms(),
                                max_m: acc.errors.max(),
                                time_out_of_formation_s: acc.out_s,
                            },
                        }
                    })
                    .collect()
            })
            .unwrap_or_default();
        let end = self.ended_at.unwrap_or(now);
        Summary {
            mission: self.mission.clone(),
            outcome,
            success: outcome.success(),
            loaded_at_epoch_s: self.t0,
            phase_times: self.phase_times.clone(),
            mission_time_s: self.started_at.map(|s| end - s),
            start_skew_s: self.start_skew,
            start_skew_executing_s: self.start_skew_executing,
            team_progress: status.map_or(0.0, |s| s.team_progress),
            vehicles,
            requests: self.requests,
            events: self.events.clone(),
            loop_timing: None,
        }
    }
}
