//! Scenario harness on a virtual clock: N simulated LAUVs (the simulator's
//! sans-IO [`SimVehicle`], with DUNE's plan engine) plus the controller, joined by
//! a bridge model with delays, dropped messages, retries and "never acknowledged"
//! FAILUREs; scripted faults; metrics for the comparison report.
//!
//! Deterministic: one seeded RNG, ordered queues, no clock. The same scenario and
//! variant give the same events, commands and metrics every time.
//!
//! (The harness depends on `sim` for the vehicles; the library's `formation` does not.)

mod bridge;
pub mod field;
mod metrics;
pub mod quality;
pub mod report;
pub mod scenarios;
pub mod team;

use std::sync::Arc;

use rand::SeedableRng;
use rand::rngs::SmallRng;

pub use metrics::{AFTER_RECOVERY, Metrics, RECOVERED};

use imc_ros2::formation::Controller;
use imc_ros2::formation::FormationError;
use imc_ros2::formation::controller::{Event, EventKind, Input, Phase};
use imc_ros2::formation::mission::{Method, MethodOptions, Mission};
use imc_ros2::formation::request::{Command, MemberId};
use imc_ros2::geo::{Ned, Wgs84, bearing, displace};
use imc_ros2::sim::engine::{SimVehicle, SimVehicleConfig};
use imc_ros2::sim::faults::SimFault;
use imc_ros2::sim::profile::VehicleProfile;

/// Virtual epoch of every run (any value works; an epoch keeps headers realistic).
pub const T0: f64 = 1_700_000_000.0;

/// Network and loop knobs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knobs {
    /// Simulation step, s.
    pub dt: f64,
    /// Controller tick period, s (thesis: 5 Hz).
    pub tick: f64,
    /// Delay of every observation (vehicle -> controller), s.
    pub obs_delay: f64,
    /// Delay of every command (controller -> vehicle), s.
    pub cmd_delay: f64,
    /// Probability that one message (either way) is lost.
    pub drop: f64,
    /// RNG seed.
    pub seed: u64,
    /// The bridge re-sends a request not acknowledged within this, s.
    pub ack_timeout: f64,
    /// Attempts before the bridge reports FAILURE ("never acknowledged").
    pub attempts: u32,
}

impl Default for Knobs {
    fn default() -> Self {
        Self {
            dt: 0.1,
            tick: 0.2,
            obs_delay: 0.0,
            cmd_delay: 0.0,
            drop: 0.0,
            seed: 1,
            ack_timeout: 1.0,
            attempts: 3,
        }
    }
}

/// A scripted action.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Inject a simulator fault (stop, speed degradation, error, current...).
    Fault {
        /// Vehicle (member id).
        vehicle: MemberId,
        /// The fault.
        fault: SimFault,
    },
    /// Cut every message of a vehicle, both ways, for `duration` s.
    LinkLoss {
        /// Vehicle.
        vehicle: MemberId,
        /// How long, s.
        duration: f64,
    },
    /// Operator detaches a member.
    Detach(MemberId),
    /// Operator attaches a member back.
    Attach(MemberId),
    /// Someone else sends `vehicle` a Goto towards `toward`'s current position
    /// (a wrong plan from another console): provokes a near-collision.
    Rogue {
        /// Vehicle sent astray.
        vehicle: MemberId,
        /// Target vehicle.
        toward: MemberId,
    },
}

/// An action at a time after the mission start.
#[derive(Debug, Clone, PartialEq)]
pub struct Scripted {
    /// Seconds after START.
    pub at: f64,
    /// What.
    pub action: Action,
}

/// How the team starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// Spawned at the lead-in points X, prepare `[X, A]`, start when all arrived.
    Prepared,
    /// Spawned at each first waypoint A moved by an offset (metres north, east),
    /// started at once without prepare.
    Direct(Vec<Ned>),
    /// Every vehicle spawned at this one point (like DUNE's simulators, which all
    /// start at their default position), prepare `[X, A]`, start when ready.
    PreparedAt(Wgs84),
}

/// A scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Short name.
    pub name: &'static str,
    /// What it shows.
    pub description: &'static str,
    /// The mission (its method options are replaced by the variant's).
    pub mission: Mission,
    /// Start mode.
    pub start: Start,
    /// Scripted actions.
    pub script: Vec<Scripted>,
    /// Knobs.
    pub knobs: Knobs,
    /// Longest mission time simulated after START, s.
    pub max_time: f64,
    /// Per-vehicle simulator set-up (a model preset); `None` = the ideal model.
    pub setup: Option<VehicleSetup>,
}

/// Per-vehicle simulator set-up, e.g. a realistic model preset (speed bias,
/// slow start, wide turns, nav drift): called for every member `i` with the run's
/// seed on its [`SimVehicleConfig`] before the vehicle is created.
#[derive(Clone)]
pub struct VehicleSetup(pub Arc<SetupFn>);

/// The function of a [`VehicleSetup`]: (member index, run seed, its config).
pub type SetupFn = dyn Fn(usize, u64, &mut SimVehicleConfig) + Send + Sync;

impl VehicleSetup {
    /// Wrap a set-up function.
    pub fn new(f: impl Fn(usize, u64, &mut SimVehicleConfig) + Send + Sync + 'static) -> Self {
        Self(Arc::new(f))
    }
}

impl std::fmt::Debug for VehicleSetup {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("VehicleSetup(..)")
    }
}

impl PartialEq for VehicleSetup {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Scenario {
    /// The same scenario with every vehicle set up by `setup` (name kept).
    pub fn with_setup(mut self, setup: VehicleSetup) -> Self {
        self.setup = Some(setup);
        self
    }
}

/// The method settings compared by the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// The thesis: stop-and-wait, vehicle progress, STOP to wait, distance band,
    /// no hysteresis (resume_fraction 1), no violation debounce (restore_fraction 1).
    ThesisRules,
    /// Stop-and-wait with our defaults: geometric progress, station keeping,
    /// position error, hysteresis 0.5.
    Hysteresis,
    /// Speed synchronisation with our defaults.
    SpeedSync,
    /// Stop-and-wait with our defaults and the start in formation
    /// (`release: formation`: hold at the lead-in points, released when every
    /// slave is within `release_fraction * epsilon`).
    FormationStart,
}

impl Variant {
    /// Every variant, in report order.
    pub const ALL: [Variant; 4] = [
        Variant::ThesisRules,
        Variant::Hysteresis,
        Variant::FormationStart,
        Variant::SpeedSync,
    ];

    /// Report label.
    pub fn label(self) -> &'static str {
        match self {
            Variant::ThesisRules => "thesis-rules",
            Variant::Hysteresis => "hysteresis",
            Variant::SpeedSync => "speed-sync",
            Variant::FormationStart => "formation-start",
        }
    }

    /// The mission with this variant's method settings (the scenario's
    /// prediction horizon and retreat factor are kept).
    pub fn apply(self, m: &Mission) -> Mission {
        let mut m = m.clone();
        let keep = m.method;
        let mut opts = match self {
            Variant::ThesisRules => MethodOptions::thesis_rules(),
            Variant::Hysteresis => MethodOptions::default(),
            Variant::SpeedSync => MethodOptions {
                kind: Method::SpeedSync,
                ..MethodOptions::default()
            },
            Variant::FormationStart => MethodOptions {
                release: imc_ros2::formation::mission::Release::Formation,
                ..MethodOptions::default()
            },
        };
        opts.prediction_horizon = keep.prediction_horizon;
        opts.retreat_factor = keep.retreat_factor;
        opts.lead_in = keep.lead_in;
        m.method = opts;
        m.constraints.resume_fraction = match self {
            Variant::ThesisRules => 1.0,
            _ => imc_ros2::formation::mission::defaults::resume_fraction(),
        };
        m.constraints.restore_fraction = match self {
            Variant::ThesisRules => 1.0,
            _ => imc_ros2::formation::mission::defaults::restore_fraction(),
        };
        if self == Variant::ThesisRules {
            // The thesis: the master waits once for each slave.
            m.constraints.master_waits_per_slave = 1;
        }
        m
    }
}

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Every event, in order (times in seconds after [`T0`]).
    pub events: Vec<Event>,
    /// Every command the controller issued, with its time after [`T0`].
    pub commands: Vec<(f64, Command)>,
    /// Mission start time after [`T0`] (None if never started).
    pub start_time: Option<f64>,
    /// Metrics.
    pub metrics: Metrics,
    /// Final phase.
    pub phase: Phase,
}

impl Run {
    /// Events of one kind (predicate), with their time after START.
    pub fn events_where(&self, f: impl Fn(&EventKind) -> bool) -> Vec<(f64, EventKind)> {
        let s = self.start_time.unwrap_or(0.0);
        self.events
            .iter()
            .filter(|e| f(&e.kind))
            .map(|e| (e.time - s, e.kind))
            .collect()
    }
}

/// Run one scenario with one variant (every vehicle the ideal model).
pub fn run(sc: &Scenario, variant: Variant) -> Result<Run, FormationError> {
    run_with(sc, variant, &[])
}

/// Run one scenario with one variant, vehicle `i` flying `profiles[i]` (missing
/// entries: the ideal model), e.g. the realistic preset of `sim::profile`.
pub fn run_with(
    sc: &Scenario,
    variant: Variant,
    profiles: &[VehicleProfile],
) -> Result<Run, FormationError> {
    let mission = variant.apply(&sc.mission);
    mission.validate()?;
    let plan = imc_ros2::formation::plan::plan_team(&mission)?;
    let k = sc.knobs;
    let mut rng = SmallRng::seed_from_u64(k.seed);

    // Vehicles at X (prepared) or at A + offset (direct), heading along the first leg.
    let mut vehicles: Vec<SimVehicle> = plan
        .members
        .iter()
        .enumerate()
        .map(|(i, mp)| {
            let w = mp.path.waypoints();
            let (a, b) = (
                w.first().copied().unwrap_or_default(),
                w.get(1).copied().unwrap_or_default(),
            );
            let start: Wgs84 = match &sc.start {
                Start::Prepared => mp.lead_in,
                Start::PreparedAt(p) => *p,
                Start::Direct(offsets) => displace(a, offsets.get(i).copied().unwrap_or_default()),
            };
            let mut cfg = SimVehicleConfig::new(
                &mp.name,
                0x0100 + i as u16,
                Wgs84 {
                    height: 0.0,
                    ..start
                },
            )
            .with_profile(profiles.get(i).unwrap_or(&VehicleProfile::Ideal));
            cfg.heading_rad = bearing(a, b);
            cfg.rates.estimated_state_hz = 5.0;
            if let Some(setup) = &sc.setup {
                (setup.0)(i, k.seed, &mut cfg);
            }
            SimVehicle::new(cfg)
        })
        .collect();

    // Boot the vehicles (DUNE refuses plans in BOOT).
    let mut t = 0.0;
    while t < 3.0 {
        for v in vehicles.iter_mut() {
            v.step(T0 + t);
            v.drain_outputs();
        }
        t += k.dt;
    }

    let mut c = Controller::new(mission.clone(), t)?;
    let mut net = bridge::Bridge::new(vehicles.len());
    let mut out = Run {
        events: Vec::new(),
        commands: Vec::new(),
        start_time: None,
        metrics: Metrics::default(),
        phase: c.phase(),
    };
    let mut acc = metrics::Accumulator::default();
    let mut positions: Vec<Wgs84> = Vec::with_capacity(vehicles.len());
    match sc.start {
        Start::Prepared | Start::PreparedAt(_) => c.prepare(t)?,
        Start::Direct(_) => {
            c.start(t)?;
            out.start_time = Some(t);
        }
    }
    // When each vehicle last completed a plan after START (its mission plan).
    let mut finished_at: Vec<Option<f64>> = vec![None; vehicles.len()];
    let mut was_ready = vec![false; vehicles.len()];
    let mut script: Vec<&Scripted> = sc.script.iter().collect();
    script.sort_by(|a, b| a.at.total_cmp(&b.at));
    let mut next_action = 0;
    let mut next_tick = t;
    let mut end_at: Option<f64> = None;
    let prepare_deadline = t + 300.0;

    loop {
        t += k.dt;
        // Scripted actions (relative to START).
        if let Some(s0) = out.start_time {
            while let Some(s) = script.get(next_action).filter(|s| s0 + s.at <= t + 1e-9) {
                apply_action(&s.action, &mut c, &mut vehicles, &mut net, t);
                next_action += 1;
            }
        }
        // Commands due at the vehicles, vehicles stepped, observations queued.
        net.deliver_commands(&mut vehicles, t);
        for (i, v) in vehicles.iter_mut().enumerate() {
            v.step(T0 + t);
            let ready = v.plan_state() == imc_ros2::imc::PlanControlStateState::READY
                && v.last_outcome() == imc_ros2::imc::PlanControlStateLastOutcome::SUCCESS;
            if out.start_time.is_some() && ready && !was_ready[i] {
                finished_at[i] = Some(t);
            }
            was_ready[i] = ready;
            while let Some(pkt) = v.poll_output() {
                net.observe(i, pkt, t, &k, &mut rng);
            }
        }
        net.deliver_observations(&mut c, t);
        net.bridge_timeouts(&mut c, t, &k, &mut rng);
        for (i, up) in net.link_changes(t) {
            c.handle_input(Input::Link { member: i, up }, t);
        }
        if t + 1e-9 >= next_tick {
            next_tick += k.tick;
            c.tick(t);
            while let Some(cmd) = c.poll_command() {
                net.send(&cmd, t, &k, &mut rng);
                out.commands.push((t, cmd));
            }
            while let Some(e) = c.poll_event() {
                out.events.push(e);
            }
            if c.phase() == Phase::Ready && out.start_time.is_none() {
                c.start(t)?;
                out.start_time = Some(t);
                while let Some(cmd) = c.poll_command() {
                    net.send(&cmd, t, &k, &mut rng);
                    out.commands.push((t, cmd));
                }
            }
            if c.phase() == Phase::Running {
                positions.clear();
                positions.extend(vehicles.iter().map(|v| v.state().position));
                acc.sample(c.status(), c.team_plan(), &positions, k.tick);
                acc.sample_separation(c.status(), &positions);
            }
        }
        match (c.phase(), end_at) {
            (Phase::Done | Phase::Aborted, None) => end_at = Some(t + 5.0),
            (_, Some(e)) if t >= e => break,
            _ => {}
        }
        let limit = out.start_time.map_or(prepare_deadline, |s| s + sc.max_time);
        if t >= limit && end_at.is_none() {
            break;
        }
    }
    out.phase = c.phase();
    out.metrics = acc.finish(&out, c.phase());
    let active: Vec<f64> = finished_at
        .iter()
        .enumerate()
        .filter(|(i, _)| c.status().members.get(*i).is_some_and(|m| m.active))
        .filter_map(|(_, f)| *f)
        .collect();
    if active.len() >= 2 {
        let lo = active.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = active.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        out.metrics.finish_spread = Some(hi - lo);
    }
    Ok(out)
}

fn apply_action(
    a: &Action,
    c: &mut Controller,
    vehicles: &mut [SimVehicle],
    net: &mut bridge::Bridge,
    t: f64,
) {
    match a {
        Action::Fault { vehicle, fault } => {
            if let Some(v) = vehicles.get_mut(*vehicle) {
                // Scenario faults are written by us and valid.
                let _ = v.inject(fault, T0 + t);
            }
        }
        Action::LinkLoss { vehicle, duration } => net.cut(*vehicle, t, *duration),
        Action::Detach(m) => {
            let _ = c.detach(*m, t);
        }
        Action::Attach(m) => {
            let _ = c.attach(*m, t);
        }
        Action::Rogue { vehicle, toward } => {
            let target = vehicles.get(*toward).map(|v| v.state().position);
            if let (Some(target), Some(v)) = (target, vehicles.get_mut(*vehicle)) {
                bridge::send_rogue(v, target, t);
            }
        }
    }
}
