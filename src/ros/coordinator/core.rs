//! The coordinator's logic without IO: mission loading, operator actions, bridge
//! observations in, plan requests and events out, request follow-up (timeouts,
//! start skew), link supervision from telemetry age, and the journal. The node
//! ([`super::node`]) only moves messages between this and DDS; time is an argument.
//!
//! # Invariants
//! * Nothing is queued for a vehicle unless the whole mission file passed every
//!   check (a rejected `load_mission` changes nothing, the old mission stays).
//! * A request is published only when the member's bridge is known to listen
//!   (its `imc/plan_control_request` subscription discovered); one held longer than
//!   `bridge_timeout`, or published and never answered within `reply_timeout`,
//!   is failed here (fed to the controller as a FAILURE reply), so nothing hangs.
//! * A member's link is up when its bridge reports the IMC link connected and its
//!   telemetry is younger than `telemetry_timeout`; changes are fed to the
//!   controller, which turns a long outage into a fault.

use std::collections::HashMap;

use crate::formation::controller::{EventKind, Input, OpMode, Phase, ReplyType, Status};
use crate::formation::request::{Command, CommandKind, MemberId, PlanOp};
use crate::formation::{Controller, Mission};
use crate::ros::msg::{
    EstimatedState, FormationEvent, FormationStatus, LinkState, PlanControl, PlanControlState,
    VehicleState,
};
use crate::ros::std_types::Path;

use super::envelope::{self, Envelopes};
use super::formation_msgs;
use super::journal::{Journal, Outcome, Summary};
use super::mission_log;
use super::scenario::{ScenarioFault, check_mission_file, parse_mission_syntax};

/// Timeouts of the request follow-up and link supervision, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreOptions {
    /// A request held because the member's bridge is not (yet) listening fails
    /// after this long.
    pub bridge_timeout: f64,
    /// A published request with no SUCCESS/FAILURE reply fails after this long
    /// (the bridge itself reports FAILURE after its last retry; this covers a
    /// bridge that died with the request).
    pub reply_timeout: f64,
    /// Telemetry older than this counts as the member's link down.
    pub telemetry_timeout: f64,
}

impl Default for CoreOptions {
    fn default() -> Self {
        CoreOptions {
            bridge_timeout: 15.0,
            reply_timeout: 30.0,
            telemetry_timeout: 3.0,
        }
    }
}

/// A request ready to publish on `/<vehicle>/imc/plan_control_request`.
#[derive(Debug, Clone, PartialEq)]
pub struct OutRequest {
    /// Member.
    pub member: MemberId,
    /// Vehicle name (the bridge's namespace).
    pub vehicle: String,
    /// The request.
    pub message: PlanControl,
}

/// Something the operator log should say (beyond the controller's events).
#[derive(Debug, Clone, PartialEq)]
pub struct Note {
    /// true = warning, false = info.
    pub warn: bool,
    /// The line.
    pub text: String,
}

#[derive(Debug, Clone)]
struct Held {
    cmd: Command,
    since: f64,
}

#[derive(Debug, Clone, Copy)]
struct Sent {
    member: MemberId,
    op: PlanOp,
    kind: CommandKind,
    at: f64,
}

#[derive(Debug, Clone, Default)]
struct MemberWatch {
    last_telemetry: Option<f64>,
    link_connected: Option<bool>,
    link_fed: bool,
    op_mode: Option<OpMode>,
}

#[derive(Debug)]
struct Loaded {
    controller: Controller,
    faults: Vec<ScenarioFault>,
    journal: Journal,
    watch: Vec<MemberWatch>,
    held: Vec<Held>,
    sent: HashMap<u16, Sent>,
    start_requests: Vec<u16>,
    start_acks: Vec<f64>,
    start_skew_done: bool,
    start_time: Option<f64>,
}

/// Largest mission YAML accepted, bytes (a real mission is a few kB; this bounds the
/// parser's work and memory for a file or a `load_mission` call).
pub const MAX_MISSION_BYTES: usize = 1 << 20;

/// The coordinator core. See the module documentation.
#[derive(Debug, Default)]
pub struct Core {
    opts: CoreOptions,
    /// The bridges' limits and fences (empty: unknown, not checked).
    envelopes: Envelopes,
    loaded: Option<Loaded>,
    events: Vec<FormationEvent>,
    notes: Vec<Note>,
    /// Per vehicle: the DDS GUID (`client_guid` form) of our request publisher.
    request_writers: HashMap<String, String>,
}

/// Result of an operator action: a message for the service response.
pub type ActionResult = Result<String, String>;

impl Core {
    /// A core with no mission.
    pub fn new(opts: CoreOptions) -> Core {
        Core {
            opts,
            ..Core::default()
        }
    }

    /// The bridges' envelopes every later mission is checked against at load
    /// (see [`envelope`]).
    pub fn set_envelopes(&mut self, envelopes: Envelopes) {
        self.envelopes = envelopes;
    }

    /// Loads a mission file's text at `now`: every check of the file, the
    /// mission (method section 7), the ROS names and the path collision check.
    /// On success the previous mission (if any) is replaced - only when it is not
    /// running - and a LOAD is queued for every member. On failure nothing changes.
    pub fn load_mission(&mut self, yaml: &str, now: f64) -> Result<String, Vec<String>> {
        if yaml.len() > MAX_MISSION_BYTES {
            return Err(vec![format!(
                "mission file: {} bytes, more than the limit of {MAX_MISSION_BYTES}",
                yaml.len()
            )]);
        }
        if let Some(l) = &self.loaded
            && matches!(
                l.controller.phase(),
                Phase::Preparing | Phase::Ready | Phase::Running
            )
        {
            return Err(vec![format!(
                "mission {} is {}: abort it before loading another",
                l.controller.mission().name,
                formation_msgs::phase_name(l.controller.phase())
            )]);
        }
        let file = parse_mission_syntax(yaml)?;
        // Every problem at once (the operator fixes them in one go), then the
        // controller's own build (the path collision check) when all passed.
        let errors = check_mission_file(&file);
        if !errors.is_empty() {
            return Err(errors);
        }
        let controller =
            Controller::new(file.mission.clone(), now).map_err(|e| vec![e.to_string()])?;
        // Each member's whole track, lead-in first, against its bridge's envelope.
        let tracks: Vec<(String, crate::geo::WaypointPath)> = controller
            .team_plan()
            .members
            .iter()
            .map(|m| {
                let mut wps = vec![m.lead_in];
                wps.extend_from_slice(m.path.waypoints());
                (m.name.clone(), crate::geo::WaypointPath::new(wps))
            })
            .collect();
        let errors = envelope::check_mission(&file.mission, &tracks, &self.envelopes);
        if !errors.is_empty() {
            return Err(errors);
        }
        Ok(self.install(controller, file.mission, file.faults, now))
    }

    fn install(
        &mut self,
        controller: Controller,
        mission: Mission,
        faults: Vec<ScenarioFault>,
        now: f64,
    ) -> String {
        let n = controller.member_count();
        let text = format!(
            "mission {} loaded: {} members ({}), {:.0} m, estimated {:.0} s",
            mission.name,
            n,
            mission
                .team
                .iter()
                .map(|m| m.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            controller
                .member_path(controller.master())
                .map_or(0.0, |p| p.length()),
            controller.team_plan().estimated_duration
        );
        self.loaded = Some(Loaded {
            journal: Journal::new(&mission.name, now),
            controller,
            faults,
            watch: vec![MemberWatch::default(); n],
            held: Vec::new(),
            sent: HashMap::new(),
            start_requests: Vec::new(),
            start_acks: Vec::new(),
            start_skew_done: false,
            start_time: None,
        });
        self.note(false, text.clone());
        self.drain(now);
        text
    }

    /// The loaded mission's controller.
    pub fn controller(&self) -> Option<&Controller> {
        self.loaded.as_ref().map(|l| &l.controller)
    }

    /// The loaded mission's scenario faults.
    pub fn faults(&self) -> &[ScenarioFault] {
        self.loaded.as_ref().map_or(&[], |l| &l.faults)
    }

    /// Epoch time of the mission START, once started.
    pub fn start_time(&self) -> Option<f64> {
        self.loaded.as_ref().and_then(|l| l.start_time)
    }

    /// Current phase (`None` = no mission).
    pub fn phase(&self) -> Option<Phase> {
        self.controller().map(Controller::phase)
    }

    /// Vehicle names of the loaded team, in team order.
    pub fn vehicles(&self) -> Vec<String> {
        self.controller()
            .map(|c| {
                (0..c.member_count())
                    .filter_map(|i| c.member_name(i).map(str::to_owned))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// Planned paths (vehicle, `nav_msgs/Path`) of the loaded team.
    pub fn paths(&self, now: f64) -> Vec<(String, Path)> {
        let Some(c) = self.controller() else {
            return Vec::new();
        };
        let plan = c.team_plan();
        let origin = plan
            .members
            .get(c.master())
            .and_then(|m| m.path.waypoints().first().copied())
            .unwrap_or_default();
        plan.members
            .iter()
            .map(|m| {
                (
                    m.name.clone(),
                    formation_msgs::path_message(now, origin, m.lead_in, m.path.waypoints()),
                )
            })
            .collect()
    }

    fn with_controller(
        &mut self,
        now: f64,
        what: &str,
        f: impl FnOnce(&mut Controller, f64) -> Result<(), crate::formation::FormationError>,
    ) -> ActionResult {
        let Some(l) = self.loaded.as_mut() else {
            return Err(format!("{what}: no mission loaded"));
        };
        f(&mut l.controller, now).map_err(|e| format!("{what}: {e}"))?;
        self.drain(now);
        Ok(format!("{what}: done"))
    }

    /// Operator: get in formation.
    pub fn prepare(&mut self, now: f64) -> ActionResult {
        self.note(false, "operator: prepare (get in formation)".into());
        self.with_controller(now, "prepare", Controller::prepare)
    }

    /// Operator: start. Every member's START is queued in the same call (and
    /// published in the same loop turn: concurrently).
    pub fn start(&mut self, now: f64) -> ActionResult {
        self.note(false, "operator: start".into());
        let r = self.with_controller(now, "start", Controller::start);
        if r.is_ok()
            && let Some(l) = self.loaded.as_mut()
        {
            // The mission START of every member, queued by this one call: the
            // skew between their acknowledgements is measured.
            l.start_time = Some(now);
            l.start_requests = l
                .held
                .iter()
                .filter(|h| h.cmd.kind == CommandKind::Mission && h.cmd.op == PlanOp::Start)
                .map(|h| h.cmd.request_id)
                .collect();
        }
        r
    }

    /// Operator: abort (every member still in the team gets STOP).
    pub fn abort(&mut self, now: f64) -> ActionResult {
        self.note(true, "operator: abort".into());
        self.with_controller(now, "abort", Controller::abort)
    }

    /// Operator: replan (stops like abort; load the changed mission next).
    pub fn replan(&mut self, now: f64) -> ActionResult {
        self.note(false, "operator: replan".into());
        self.with_controller(now, "replan", Controller::replan)
    }

    fn member(&self, vehicle: &str) -> Result<MemberId, String> {
        let c = self.controller().ok_or("no mission loaded")?;
        c.member_id(vehicle)
            .ok_or_else(|| format!("no team member {vehicle:?}"))
    }

    /// Operator: take a slave out of the team.
    pub fn detach(&mut self, vehicle: &str, now: f64) -> ActionResult {
        let id = self.member(vehicle).map_err(|e| format!("detach: {e}"))?;
        self.note(false, format!("operator: detach {vehicle}"));
        self.with_controller(now, "detach", |c, t| c.detach(id, t))
    }

    /// Operator: put a detached member back.
    pub fn attach(&mut self, vehicle: &str, now: f64) -> ActionResult {
        let id = self.member(vehicle).map_err(|e| format!("attach: {e}"))?;
        self.note(false, format!("operator: attach {vehicle}"));
        self.with_controller(now, "attach", |c, t| c.attach(id, t))
    }

    fn input(&mut self, vehicle: &str, now: f64, f: impl FnOnce(MemberId) -> Option<InputOwned>) {
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        let Some(id) = l.controller.member_id(vehicle) else {
            return;
        };
        if let Some(input) = f(id) {
            input.feed(&mut l.controller, now);
        }
        self.drain(now);
    }

    /// `/<vehicle>/imc/estimated_state`.
    pub fn on_estimated_state(&mut self, vehicle: &str, es: &EstimatedState, now: f64) {
        if let Some(l) = self.loaded.as_mut()
            && let Some(id) = l.controller.member_id(vehicle)
            && let Some(w) = l.watch.get_mut(id)
        {
            w.last_telemetry = Some(now);
        }
        self.input(vehicle, now, |id| {
            formation_msgs::navigation_input(id, es).map(InputOwned::Plain)
        });
    }

    /// `/<vehicle>/imc/vehicle_state`.
    pub fn on_vehicle_state(&mut self, vehicle: &str, vs: &VehicleState, now: f64) {
        if let Some(l) = self.loaded.as_mut()
            && let Some(id) = l.controller.member_id(vehicle)
            && let Some(w) = l.watch.get_mut(id)
        {
            let mode = OpMode::from_imc(vs.op_mode);
            if w.op_mode != Some(mode) && w.op_mode.is_some() {
                let warn = mode == OpMode::Error;
                let text = format!(
                    "{vehicle} op mode {:?}{}",
                    mode,
                    if vs.last_error.is_empty() || !warn {
                        String::new()
                    } else {
                        format!(" ({})", vs.last_error)
                    }
                );
                self.notes.push(Note { warn, text });
            }
            w.op_mode = Some(mode);
        }
        self.input(vehicle, now, |id| {
            Some(InputOwned::Plain(formation_msgs::vehicle_state_input(
                id, vs,
            )))
        });
    }

    /// `/<vehicle>/imc/plan_control_state`.
    pub fn on_plan_control_state(&mut self, vehicle: &str, pcs: &PlanControlState, now: f64) {
        self.input(vehicle, now, |id| Some(InputOwned::Pcs(id, pcs.clone())));
    }

    /// `/<vehicle>/link`.
    pub fn on_link_state(&mut self, vehicle: &str, ls: &LinkState, _now: f64) {
        if let Some(l) = self.loaded.as_mut()
            && let Some(id) = l.controller.member_id(vehicle)
            && let Some(w) = l.watch.get_mut(id)
        {
            w.link_connected = Some(ls.connected);
        }
    }

    /// Our requests to `vehicle` are published by the DDS writer `guid` (32 hex digits,
    /// the `client_guid` form): its replies are those carrying it.
    pub fn set_request_writer(&mut self, vehicle: &str, guid: String) {
        self.request_writers.insert(vehicle.to_string(), guid);
    }

    /// Is `pc` a reply to one of our requests? The bridge routes replies by request
    /// identity (`docs/ros-interface.md`): ours carry our request writer's GUID; without
    /// a known writer (no DDS, e.g. tests), our client name. The request id alone is not
    /// enough: other clients' ids may equal ours.
    pub fn is_reply_to_us(&self, vehicle: &str, pc: &PlanControl) -> bool {
        match self.request_writers.get(vehicle) {
            Some(guid) => !guid.is_empty() && pc.client_guid == *guid,
            None => pc.client == formation_msgs::CLIENT_NAME,
        }
    }

    /// `/<vehicle>/imc/plan_control_reply`: the vehicle's reply (or the bridge's
    /// own FAILURE) to one of our requests; replies to others are ignored.
    pub fn on_plan_control_reply(&mut self, vehicle: &str, pc: &PlanControl, now: f64) {
        if !self.is_reply_to_us(vehicle, pc) {
            return; // another client's (its id may equal one of ours)
        }
        let Some(reply) = formation_msgs::reply_type(pc) else {
            return;
        };
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        let Some(id) = l.controller.member_id(vehicle) else {
            return;
        };
        if l.controller.request_outcome(pc.request_id).is_none() {
            return; // not ours (e.g. a plan_control service call of someone else)
        }
        if reply != ReplyType::InProgress
            && let Some(s) = l.sent.get(&pc.request_id).copied()
            && s.member == id
        {
            l.sent.remove(&pc.request_id);
            let ok = reply == ReplyType::Success;
            l.journal.request_done(ok);
            if !ok {
                self.notes.push(Note {
                    warn: true,
                    text: format!(
                        "{vehicle}: request {} {} ({}) failed: {}",
                        pc.request_id,
                        formation_msgs::op_name(s.op),
                        formation_msgs::command_purpose(s.kind),
                        if pc.info.is_empty() {
                            "no reason given"
                        } else {
                            &pc.info
                        }
                    ),
                });
            }
            if ok && l.start_requests.contains(&pc.request_id) {
                l.start_acks.push(now);
            }
        }
        l.controller.handle_input(
            Input::PlanControlReply {
                member: id,
                request_id: pc.request_id,
                reply,
                info: &pc.info,
            },
            now,
        );
        self.check_start_skew(now);
        self.drain(now);
    }

    fn check_start_skew(&mut self, now: f64) {
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        if l.start_skew_done || l.start_requests.is_empty() {
            return;
        }
        let pending = l
            .start_requests
            .iter()
            .any(|r| l.sent.contains_key(r) || l.held.iter().any(|h| h.cmd.request_id == *r));
        if pending {
            return;
        }
        l.start_skew_done = true;
        let lo = l.start_acks.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = l
            .start_acks
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() {
            let skew = hi - lo;
            l.journal.start_skew(skew);
            let text = format!(
                "START acknowledged by {} of {} members; start skew {:.3} s",
                l.start_acks.len(),
                l.start_requests.len(),
                skew
            );
            let msg = FormationEvent {
                header: formation_msgs::header(now, ""),
                kind: FormationEvent::INFO,
                vehicles: Vec::new(),
                text: text.clone(),
            };
            l.journal.event("start_ack_skew", &msg, now);
            self.events.push(msg);
            self.notes.push(Note { warn: false, text });
        }
    }

    /// Takes the controller's new commands and events into the outbox and the
    /// journal.
    fn drain(&mut self, now: f64) {
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        while let Some(cmd) = l.controller.poll_command() {
            l.held.push(Held { cmd, since: now });
        }
        while let Some(e) = l.controller.poll_event() {
            let c = &l.controller;
            let msg = mission_log::event_message(&e, |id| c.member_name(id).unwrap_or("?"));
            match e.kind {
                EventKind::Phase { to, .. } => l.journal.phase(to, e.time),
                EventKind::StartSkew { skew } => l.journal.start_skew_executing(skew),
                _ => {}
            }
            l.journal
                .event(formation_msgs::event_name(&e.kind), &msg, e.time);
            let warn = matches!(
                e.kind,
                EventKind::MemberFault { .. }
                    | EventKind::CommandFailed { .. }
                    | EventKind::Aborted { .. }
                    | EventKind::Infeasible { .. }
                    | EventKind::Lagging { .. }
                    | EventKind::Tc1Violated { .. }
                    | EventKind::Tc2Violated { .. }
                    | EventKind::Link { up: false, .. }
            );
            self.notes.push(Note {
                warn,
                text: msg.text.clone(),
            });
            self.events.push(msg);
        }
    }

    /// Requests whose bridge listens (`listening(member)`), ready to publish now;
    /// the others stay held. Call after every action and input (START requests
    /// then go out in the same turn).
    pub fn poll_requests(&mut self, now: f64, listening: impl Fn(&str) -> bool) -> Vec<OutRequest> {
        let Some(l) = self.loaded.as_mut() else {
            return Vec::new();
        };
        let mut out = Vec::new();
        let mut keep = Vec::new();
        for h in l.held.drain(..) {
            let vehicle = l
                .controller
                .member_name(h.cmd.member)
                .unwrap_or("")
                .to_owned();
            if listening(&vehicle) {
                l.sent.insert(
                    h.cmd.request_id,
                    Sent {
                        member: h.cmd.member,
                        op: h.cmd.op,
                        kind: h.cmd.kind,
                        at: now,
                    },
                );
                l.journal.request_sent();
                out.push(OutRequest {
                    member: h.cmd.member,
                    vehicle,
                    message: formation_msgs::plan_control_request(&h.cmd, now),
                });
            } else {
                keep.push(h);
            }
        }
        l.held = keep;
        out
    }

    /// One loop turn at `now`: request timeouts, link supervision, the controller
    /// tick. Returns the status to publish.
    pub fn tick(&mut self, now: f64) -> FormationStatus {
        self.expire_requests(now);
        self.supervise_links(now);
        let Some(l) = self.loaded.as_mut() else {
            return formation_msgs::status_message(now, "", None);
        };
        l.controller.tick(now);
        self.drain(now);
        let Some(l) = self.loaded.as_mut() else {
            return formation_msgs::status_message(now, "", None);
        };
        l.journal.sample(l.controller.status(), now);
        formation_msgs::status_message(
            now,
            &l.controller.mission().name,
            Some(l.controller.status()),
        )
    }

    fn fail(&mut self, member: MemberId, request_id: u16, why: String, now: f64) {
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        let name = l.controller.member_name(member).unwrap_or("?").to_owned();
        l.journal.request_done(false);
        self.notes.push(Note {
            warn: true,
            text: format!("{name}: request {request_id} failed: {why}"),
        });
        l.controller.handle_input(
            Input::PlanControlReply {
                member,
                request_id,
                reply: ReplyType::Failure,
                info: &why,
            },
            now,
        );
    }

    fn expire_requests(&mut self, now: f64) {
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        let mut failed = Vec::new();
        let bridge_timeout = self.opts.bridge_timeout;
        l.held.retain(|h| {
            let late = now - h.since > bridge_timeout;
            if late {
                failed.push((
                    h.cmd.member,
                    h.cmd.request_id,
                    format!("no bridge listening for {bridge_timeout:.0} s"),
                ));
            }
            !late
        });
        let reply_timeout = self.opts.reply_timeout;
        l.sent.retain(|id, s| {
            let late = now - s.at > reply_timeout;
            if late {
                failed.push((
                    s.member,
                    *id,
                    format!("no reply within {reply_timeout:.0} s"),
                ));
            }
            !late
        });
        for (m, id, why) in failed {
            self.fail(m, id, why, now);
        }
        self.check_start_skew(now);
        self.drain(now);
    }

    fn supervise_links(&mut self, now: f64) {
        let Some(l) = self.loaded.as_mut() else {
            return;
        };
        let timeout = self.opts.telemetry_timeout;
        for (id, w) in l.watch.iter_mut().enumerate() {
            let fresh = w.last_telemetry.is_some_and(|t| now - t <= timeout);
            let up = fresh && w.link_connected != Some(false);
            // Before the first telemetry the link is unknown: only a link that
            // was once up is reported down.
            if up != w.link_fed && (up || w.last_telemetry.is_some()) {
                w.link_fed = up;
                l.controller
                    .handle_input(Input::Link { member: id, up }, now);
            }
        }
        self.drain(now);
    }

    /// Every member heard from (fresh telemetry, op mode neither BOOT nor ERROR),
    /// its bridge listening, and no LOAD still unanswered: what the headless
    /// driver waits for before `prepare`.
    pub fn team_ready(&self, now: f64, listening: impl Fn(&str) -> bool) -> bool {
        let Some(l) = self.loaded.as_ref() else {
            return false;
        };
        let timeout = self.opts.telemetry_timeout;
        let members_ok = l.watch.iter().enumerate().all(|(id, w)| {
            w.last_telemetry.is_some_and(|t| now - t <= timeout)
                && matches!(w.op_mode, Some(m) if m != OpMode::Boot && m != OpMode::Error)
                && l.controller.member_name(id).is_some_and(&listening)
        });
        members_ok && l.held.is_empty() && l.sent.values().all(|s| s.op != PlanOp::Load)
    }

    /// Requests published or held that have no outcome yet (SUCCESS, FAILURE or
    /// the bridge's timeout): the headless run waits for these before its summary.
    pub fn outstanding_requests(&self) -> usize {
        self.loaded
            .as_ref()
            .map_or(0, |l| l.sent.len() + l.held.len())
    }

    /// Events produced since the last call (publish on `/formation/events`).
    pub fn take_events(&mut self) -> Vec<FormationEvent> {
        std::mem::take(&mut self.events)
    }

    /// Operator log lines since the last call.
    pub fn take_notes(&mut self) -> Vec<Note> {
        std::mem::take(&mut self.notes)
    }

    fn note(&mut self, warn: bool, text: String) {
        self.notes.push(Note { warn, text });
    }

    /// The summary of the loaded mission as of `now`.
    pub fn summary(&self, outcome: Outcome, now: f64) -> Option<Summary> {
        let l = self.loaded.as_ref()?;
        Some(l.journal.summary(Some(l.controller.status()), outcome, now))
    }

    /// The controller status (None = no mission).
    pub fn status(&self) -> Option<&Status> {
        self.controller().map(Controller::status)
    }
}

/// An input whose borrowed data is owned here.
enum InputOwned {
    Plain(Input<'static>),
    Pcs(MemberId, PlanControlState),
}

impl InputOwned {
    fn feed(self, c: &mut Controller, now: f64) {
        match self {
            InputOwned::Plain(i) => c.handle_input(i, now),
            InputOwned::Pcs(id, pcs) => {
                c.handle_input(formation_msgs::plan_control_state_input(id, &pcs), now)
            }
        }
    }
}
