//! The sans-IO simulated vehicle: the [`model`](crate::sim::model), a plan engine
//! and plan database like DUNE's (Plan.Engine, Plan.DB), a vehicle supervisor
//! (op modes) and the periodic IMC output of DUNE's LAUV simulator.
//!
//! No clock, no IO: the caller passes `now` (seconds since the Unix epoch; any
//! monotonic virtual clock works) to every call, feeds received packets to
//! [`SimVehicle::handle_packet`], calls [`SimVehicle::step`] regularly (20 Hz or
//! faster gives the full EstimatedState rate) and takes the packets to send with
//! [`SimVehicle::poll_output`] / [`SimVehicle::drain_outputs`].
//!
//! ```
//! use imc_ros2::geo::Wgs84;
//! use imc_ros2::sim::engine::{SimVehicle, SimVehicleConfig};
//!
//! let cfg = SimVehicleConfig::new("lauv-1", 0x00D1, Wgs84::from_degrees(41.185, -8.7062, 0.0));
//! let mut v = SimVehicle::new(cfg);
//! let mut now = 1_700_000_000.0;
//! for _ in 0..100 {
//!     v.step(now);
//!     for pkt in v.drain_outputs() {
//!         // send pkt to the vehicle's peers
//!         let _ = pkt;
//!     }
//!     now += 0.05;
//! }
//! assert_eq!(v.op_mode(), imc_ros2::imc::VehicleStateOpMode::SERVICE);
//! ```
//!
//! # Invariants
//! * The plan engine state (PlanControlState.state) is derived from the supervisor's
//!   op mode and the execution: BOOT/ERROR → BLOCKED, an execution without a running
//!   maneuver yet (parsed, calibrating) → INITIALIZING, one with a running maneuver →
//!   EXECUTING, otherwise READY.
//! * There is a running maneuver (op mode MANEUVER) if and only if an execution
//!   exists and is not calibrating.
//! * Every request that passes the address check gets at least one reply.

mod control;
mod report;

use std::collections::{HashMap, VecDeque};

use crate::geo::Wgs84;
use crate::imc::{
    Header, Message, Packet, Plaintext, PlanControlStateLastOutcome, PlanControlStateState,
    VehicleStateOpMode, addr,
};

use super::faults::{ActiveFaults, FaultError, SimFault};
use super::model::{Guidance, ModelParams, ModelState, VehicleModel};
use super::plan::{ManeuverSpec, ParsedPlan};
use super::plandb::PlanDb;
use super::profile::{Disturbances, Realism, VehicleProfile};
use super::progress::Progress;

pub use report::entity;

/// Output rates (DUNE LAUV simulator defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputRates {
    /// EstimatedState, Hz (20).
    pub estimated_state_hz: f64,
    /// VehicleState periodic rate, Hz (2), plus on every change.
    pub vehicle_state_hz: f64,
    /// PlanControlState periodic rate, Hz (3), plus on every change.
    pub plan_control_state_hz: f64,
    /// Heartbeat, Hz (1).
    pub heartbeat_hz: f64,
    /// Announce period, s (10).
    pub announce_period_s: f64,
}

impl Default for OutputRates {
    fn default() -> Self {
        OutputRates {
            estimated_state_hz: 20.0,
            vehicle_state_hz: 2.0,
            plan_control_state_hz: 3.0,
            heartbeat_hz: 1.0,
            announce_period_s: 10.0,
        }
    }
}

/// Configuration of one simulated vehicle (engine level, already validated).
#[derive(Debug, Clone, PartialEq)]
pub struct SimVehicleConfig {
    /// System name (Announce sys_name), e.g. `lauv-simulator-1`.
    pub name: String,
    /// IMC address.
    pub imc_id: u16,
    /// Start position.
    pub start: Wgs84,
    /// Start heading, rad clockwise from north.
    pub heading_rad: f64,
    /// Vehicle model parameters.
    pub model: ModelParams,
    /// Time spent in BOOT before SERVICE, s.
    pub boot_time_s: f64,
    /// Time spent in ERROR after an Abort, s (DUNE returns to SERVICE once entity
    /// monitoring reports no error).
    pub abort_error_s: f64,
    /// Calibration time of a START with the CALIBRATE flag, s (DUNE minimum 3 s).
    pub calibration_s: f64,
    /// Absolute maximum depth accepted in plans, m (100 for lauv-simulator-1).
    pub max_depth_m: f64,
    /// Output rates.
    pub rates: OutputRates,
    /// Announce `services` (the IO layer sets it once it knows its ports).
    pub services: String,
    /// Seeded disturbances of the realistic preset (None: undisturbed).
    pub realism: Option<Realism>,
}

impl SimVehicleConfig {
    /// This configuration flying `profile` (model parameters and disturbances).
    pub fn with_profile(mut self, profile: &VehicleProfile) -> Self {
        self.model = profile.params();
        self.realism = match profile {
            VehicleProfile::Realistic(r) => Some(*r),
            _ => None,
        };
        self
    }

    /// Defaults of DUNE's lauv-simulator-1 with the given identity and position.
    pub fn new(name: &str, imc_id: u16, start: Wgs84) -> Self {
        SimVehicleConfig {
            name: name.to_owned(),
            imc_id,
            start,
            heading_rad: 0.0,
            model: ModelParams::default(),
            boot_time_s: 2.0,
            abort_error_s: 1.0,
            calibration_s: 3.0,
            max_depth_m: 100.0,
            rates: OutputRates::default(),
            services: String::new(),
            realism: None,
        }
    }
}

/// The request whose op/request_id later asynchronous outcomes reuse (DUNE).
#[derive(Debug, Clone, PartialEq)]
struct RequestRef {
    op: crate::imc::PlanControlOp,
    request_id: u16,
    plan_id: Plaintext,
    src: u16,
    src_ent: u8,
}

/// The maneuver the supervisor is running.
#[derive(Debug, Clone, PartialEq)]
struct ManeuverRun {
    index: usize,
    spec: ManeuverSpec,
    stime: f64,
    /// First time the vehicle was on station / on the loiter circle.
    on_station_since: Option<f64>,
}

/// A plan being executed.
#[derive(Debug, Clone, PartialEq)]
struct Execution {
    plan: ParsedPlan,
    plan_id: Plaintext,
    progress: Progress,
    calibrating_until: Option<f64>,
    ignore_errors: bool,
    maneuver: Option<ManeuverRun>,
}

/// One simulated vehicle, sans IO. See the module documentation.
#[derive(Debug, Clone)]
pub struct SimVehicle {
    cfg: SimVehicleConfig,
    model: VehicleModel,
    db: PlanDb,
    out: VecDeque<Packet>,
    started: Option<f64>,
    last_step: Option<f64>,
    abort_error_until: Option<f64>,
    last_error: String,
    last_error_time: f64,
    faults: ActiveFaults,
    exec: Option<Execution>,
    plan_id: Plaintext,
    last_outcome: PlanControlStateLastOutcome,
    pcs_progress: f32,
    pcs_eta: i32,
    last_request: Option<RequestRef>,
    report: report::Reporter,
    systems: HashMap<u16, String>,
    disturbances: Option<Disturbances>,
}

impl SimVehicle {
    /// A vehicle at rest at its start position, in BOOT until `boot_time_s` after
    /// the first call that passes `now`.
    pub fn new(cfg: SimVehicleConfig) -> Self {
        let model = VehicleModel::new(cfg.model, cfg.start, cfg.heading_rad);
        let report = report::Reporter::new(&cfg.rates);
        let disturbances = cfg.realism.as_ref().map(Disturbances::new);
        SimVehicle {
            disturbances,
            cfg,
            model,
            db: PlanDb::new(),
            out: VecDeque::new(),
            started: None,
            last_step: None,
            abort_error_until: None,
            last_error: String::new(),
            last_error_time: -1.0,
            faults: ActiveFaults::default(),
            exec: None,
            plan_id: Plaintext::new(),
            last_outcome: PlanControlStateLastOutcome::NONE,
            pcs_progress: -1.0,
            pcs_eta: -1,
            last_request: None,
            report,
            systems: HashMap::new(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &SimVehicleConfig {
        &self.cfg
    }

    /// System name.
    pub fn name(&self) -> &str {
        &self.cfg.name
    }

    /// IMC address.
    pub fn imc_id(&self) -> u16 {
        self.cfg.imc_id
    }

    /// Vehicle state (position, velocity).
    pub fn state(&self) -> ModelState {
        self.model.state()
    }

    /// The vehicle model.
    pub fn model(&self) -> &VehicleModel {
        &self.model
    }

    /// The plan database.
    pub fn plan_db(&self) -> &PlanDb {
        &self.db
    }

    /// Replaces the Announce `services` text.
    pub fn set_services(&mut self, services: String) {
        self.cfg.services = services;
    }

    /// Current op mode (VehicleState.op_mode) as of the last call.
    pub fn op_mode(&self) -> VehicleStateOpMode {
        self.op_mode_at(self.last_step.unwrap_or(0.0))
    }

    /// Current plan engine state (PlanControlState.state).
    pub fn plan_state(&self) -> PlanControlStateState {
        self.plan_state_at(self.last_step.unwrap_or(0.0))
    }

    /// Outcome of the last plan.
    pub fn last_outcome(&self) -> PlanControlStateLastOutcome {
        self.last_outcome
    }

    /// False while a link-drop fault is active: the IO layer then neither sends nor
    /// delivers packets.
    pub fn link_up(&self, now: f64) -> bool {
        self.faults.link_down_until.is_none_or(|u| now >= u)
    }

    /// Next output packet, oldest first.
    pub fn poll_output(&mut self) -> Option<Packet> {
        self.out.pop_front()
    }

    /// All pending output packets, oldest first.
    pub fn drain_outputs(&mut self) -> Vec<Packet> {
        self.out.drain(..).collect()
    }

    /// Applies `fault` at `now`. Refuses out-of-range numbers and changes nothing then.
    pub fn inject(&mut self, fault: &SimFault, now: f64) -> Result<(), FaultError> {
        fault.validate()?;
        self.ensure_started(now);
        if let SimFault::Current {
            north_mps,
            east_mps,
        } = fault
        {
            self.model.set_current(*north_mps, *east_mps);
        }
        self.faults.apply(fault, now);
        if let SimFault::Error {
            entity,
            description,
            ..
        } = fault
        {
            self.last_error = format!("{entity}: {description}");
            self.last_error_time = now;
        }
        self.apply_fault_effects();
        self.supervise(now);
        Ok(())
    }

    /// Handles one received packet (any message; what DUNE ignores is ignored).
    pub fn handle_packet(&mut self, pkt: &Packet, now: f64) {
        self.ensure_started(now);
        let own = self.cfg.imc_id;
        let to_me = pkt.header.dst == own || pkt.header.dst == addr::BROADCAST;
        match &pkt.message {
            Message::PlanControl(pc) if to_me => self.handle_plan_control(pc, &pkt.header, now),
            Message::PlanDB(req) => {
                let src = self.requester(&pkt.header);
                let sname = self.systems.get(&src).cloned().unwrap_or_default();
                if let Some(reply) = self.db.handle(req, src, &sname, now) {
                    let h = self.reply_header(&pkt.header, entity::PLAN_DB, now);
                    self.push(h, Message::PlanDB(reply));
                }
            }
            Message::Abort(_) if pkt.header.dst == own => self.abort(&pkt.header, now),
            // Names of other systems, for texts like DUNE's abort message (bounded).
            Message::Announce(a) if pkt.header.src != own && self.systems.len() < 4096 => {
                self.systems
                    .insert(pkt.header.src, a.sys_name.to_string_lossy().into_owned());
            }
            Message::EntityList(el) if to_me => {
                if let Some(reply) = report::entity_list_reply(el) {
                    let h = self.reply_header(&pkt.header, entity::DAEMON, now);
                    self.push(h, Message::EntityList(reply));
                }
            }
            _ => {}
        }
        self.report_changes(now);
    }

    /// Advances the vehicle to `now`: moves the model, runs the plan, emits due
    /// periodic messages and change reports. Time going backwards is ignored for
    /// the model (dt = 0).
    pub fn step(&mut self, now: f64) {
        self.ensure_started(now);
        let dt = match self.last_step {
            Some(t) if now.is_finite() => (now - t).clamp(0.0, 60.0),
            _ => 0.0,
        };
        if now.is_finite() && self.last_step.is_none_or(|t| now > t) {
            self.last_step = Some(now);
        }
        self.faults.expire(now);
        self.apply_fault_effects();
        if let Some(d) = self.disturbances.as_mut() {
            let now_d = d.step(dt);
            self.model.set_speed_noise(now_d.speed_factor);
            self.model
                .set_disturbance_current(now_d.current_north_mps, now_d.current_east_mps);
        }
        self.model.step(dt);
        self.supervise(now);
        self.advance_execution(now);
        self.report_periodic(now);
        self.report_changes(now);
    }

    fn ensure_started(&mut self, now: f64) {
        if self.started.is_none() && now.is_finite() {
            self.started = Some(now);
            self.last_step = Some(now);
            self.report.start(now);
            self.push_plan_db_boot(now);
        }
    }

    fn apply_fault_effects(&mut self) {
        self.model.set_propulsion(self.faults.stop.is_none());
        self.model
            .set_speed_factor(self.faults.speed.map_or(1.0, |(f, _)| f));
    }

    fn op_mode_at(&self, now: f64) -> VehicleStateOpMode {
        let boot_over = self
            .started
            .is_some_and(|s| now >= s + self.cfg.boot_time_s);
        if !boot_over {
            return VehicleStateOpMode::BOOT;
        }
        let ignoring = self.exec.as_ref().is_some_and(|e| e.ignore_errors);
        if self.abort_error_until.is_some_and(|u| now < u)
            || (self.faults.error.is_some() && !ignoring)
        {
            return VehicleStateOpMode::ERROR;
        }
        match &self.exec {
            Some(e) if e.calibrating_until.is_some() => VehicleStateOpMode::CALIBRATION,
            Some(e) if e.maneuver.is_some() => VehicleStateOpMode::MANEUVER,
            _ => VehicleStateOpMode::SERVICE,
        }
    }

    /// The plan fails when the vehicle goes into ERROR under it.
    fn supervise(&mut self, now: f64) {
        if self.abort_error_until.is_some_and(|u| now >= u) {
            self.abort_error_until = None;
        }
        if self.exec.is_some() && self.op_mode_at(now) == VehicleStateOpMode::ERROR {
            let why = if self.last_error.is_empty() {
                "vehicle error".to_owned()
            } else {
                self.last_error.clone()
            };
            self.fail_plan(&why, now);
        }
    }

    /// Abort: acted on only when addressed to this vehicle (checked by the caller).
    fn abort(&mut self, h: &Header, now: f64) {
        let who = self
            .systems
            .get(&h.src)
            .cloned()
            .unwrap_or_else(|| format!("0x{:04X}", h.src));
        self.last_error = format!("got abort request from system {who}");
        self.last_error_time = now;
        self.abort_error_until = Some(now + self.cfg.abort_error_s.max(0.0));
        let why = self.last_error.clone();
        if self.exec.is_some() {
            self.fail_plan(&why, now);
        } else {
            self.model.set_command(Guidance::Idle);
        }
    }

    fn requester(&self, h: &Header) -> u16 {
        // DUNE replaces an unknown source with its own address.
        if h.src == addr::NULL {
            self.cfg.imc_id
        } else {
            h.src
        }
    }

    fn reply_header(&self, req: &Header, src_ent: u8, now: f64) -> Header {
        Header {
            timestamp: now,
            src: self.cfg.imc_id,
            src_ent,
            dst: self.requester(req),
            dst_ent: req.src_ent,
        }
    }

    fn push(&mut self, header: Header, message: Message) {
        // Bounded: a caller that never drains loses the oldest packets, not memory.
        if self.out.len() >= 10_000 {
            self.out.pop_front();
        }
        self.out.push_back(Packet { header, message });
    }
}
