//! The formation controller: a sans-IO state machine (quinn-proto style).
//!
//! The caller feeds observations with [`Controller::handle_input`], calls
//! [`Controller::tick`] at the loop rate (the thesis: 5 Hz) and at
//! [`Controller::poll_timeout`] (the earliest timer: a link timeout, the end of a master
//! wait, ...), drains [`Controller::poll_command`] (PlanControl requests to send) and
//! [`Controller::poll_event`], and reads [`Controller::status`]. Time is always an
//! argument ([`Time`], see `docs/architecture.md`, "Time"); nothing here reads a clock
//! or does IO.
//!
//! # Invariants
//!
//! * Every member has exactly one [`Behaviour`] at a time.
//! * At most one master wait is in progress, and the master waits at most
//!   `master_waits_per_slave` times for each slave; a slave wait has no time limit.
//! * A member in collision avoidance takes no TC1 action; TC2 is evaluated before
//!   TC1 in every tick, and a member is in at most one avoidance pair.
//! * A waiting vehicle resumes only when its error is within
//!   `resume_fraction * epsilon` (or the master wait timed out, or the progress order
//!   flipped so that it is no longer the one with the higher progress).
//! * Progress is measured on each member's original full path, whatever plan it runs.
//! * A command is queued only on a behaviour change (or a speed change beyond the
//!   threshold, at most every `min_interval`), never every tick: the steady-state
//!   tick allocates nothing.
//! * Inactive members (detached, faulty) are never commanded by the loop and never
//!   count for TC1, TC2, progress or completion.
//! * A master fault aborts the mission (every member gets STOP); a slave fault
//!   takes that slave out of the team and STOPs it; the mission goes on.
//! * A member seen not executing the plan it was told to run (READY/BLOCKED, in
//!   SERVICE, its START acknowledged, not completed) for longer than
//!   [`PLAN_STOPPED_GRACE`] while the mission runs is a fault (a restarted vehicle
//!   that lost its plan); a member waiting stopped on purpose has no plan to run.
//! * A link down for less than `link_timeout` freezes: no new TC1 strategy that
//!   involves the member starts; longer is a fault.

mod member;
mod stopped;
mod supervise;
mod tc1;
mod tc2;
pub(crate) mod timers;
mod types;
mod update;

use std::collections::VecDeque;

pub use stopped::PLAN_STOPPED_GRACE;
pub use types::{
    AbortReason, Behaviour, Event, EventKind, Fault, Input, LastOutcome, MemberStatus, OpMode,
    Phase, PlanState, ReplyType, RequestState, Status, Strategy, Time, WaitReason,
    course_over_ground,
};

use self::member::{CurrentPlan, Member};
use super::error::FormationError;
use super::mission::{MemberSpec, Method, Mission, Release, Role, WaitBehaviour};
use super::plan::{TeamPlan, check_path_collisions, displaced_waypoints, plan_team};
use super::request::{
    Command, CommandKind, MemberId, PlanOp, PlanSpec, goto_plan, mission_plan_id,
    prepare_hold_plan, prepare_plan, resume_plan, wait_plan,
};
use crate::geo::{WaypointPath, Wgs84, lead_in_point};

/// Shortest approach leg to the start hold, m (a LAUV needs a few metres to
/// straighten out after a turn).
const APPROACH_MIN: f64 = 15.0;

/// Requests remembered for outcome tracking (oldest forgotten first).
const REQUEST_HISTORY: usize = 256;

#[derive(Debug, Clone, Copy)]
struct RequestRecord {
    request_id: u16,
    member: MemberId,
    op: PlanOp,
    kind: CommandKind,
    outcome: RequestState,
}

/// The formation controller. See the module documentation.
#[derive(Debug, Clone)]
pub struct Controller {
    mission: Mission,
    team: TeamPlan,
    members: Vec<Member>,
    master: MemberId,
    phase: Phase,
    commands: VecDeque<Command>,
    events: VecDeque<Event>,
    next_request_id: u16,
    requests: VecDeque<RequestRecord>,
    status: Status,
    started_at: Option<Time>,
    /// The time of the last [`Controller::tick`].
    last_tick: Option<Time>,
    skew_reported: bool,
    /// `release: formation`: when every active member had reached its hold.
    all_arrived_at: Option<Time>,
    origin: Wgs84,
    cos_origin: f64,
}

impl Controller {
    /// Validate and plan `mission`, queue a LOAD of each member's mission plan;
    /// phase [`Phase::Loaded`]. Nothing is queued when validation or planning fails.
    pub fn new(mission: Mission, now: Time) -> Result<Self, FormationError> {
        mission.validate()?;
        let team = plan_team(&mission)?;
        let master = team.master;
        let members: Vec<Member> = team
            .members
            .iter()
            .map(|p| {
                Member::new(
                    p.clone(),
                    mission_plan_id(&mission.name, &p.name),
                    mission.speed,
                )
            })
            .collect();
        let origin = team.members[master]
            .path
            .waypoints()
            .first()
            .copied()
            .unwrap_or_default();
        let status = Status {
            time: now,
            phase: Phase::Loaded,
            team_progress: 0.0,
            team_eta: team.estimated_duration,
            members: Vec::with_capacity(members.len()),
        };
        let mut c = Self {
            mission,
            team,
            members,
            master,
            phase: Phase::Loaded,
            commands: VecDeque::with_capacity(64),
            events: VecDeque::with_capacity(64),
            next_request_id: 1,
            requests: VecDeque::with_capacity(REQUEST_HISTORY),
            status,
            started_at: None,
            last_tick: None,
            skew_reported: false,
            all_arrived_at: None,
            origin,
            cos_origin: origin.lat.cos(),
        };
        for id in 0..c.members.len() {
            let spec = c.mission_spec(id, 0, c.mission.speed);
            c.send(id, PlanOp::Load, Some(spec), CommandKind::Load);
        }
        c.refresh_status(now);
        Ok(c)
    }

    /// The mission.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    /// The plans (paths, lead-in points, epsilons, estimated duration).
    pub fn team_plan(&self) -> &TeamPlan {
        &self.team
    }

    /// Current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Number of members (active or not).
    pub fn member_count(&self) -> usize {
        self.members.len()
    }

    /// Member id of a vehicle name.
    pub fn member_id(&self, name: &str) -> Option<MemberId> {
        self.members.iter().position(|m| m.plan.name == name)
    }

    /// Vehicle name of a member.
    pub fn member_name(&self, id: MemberId) -> Option<&str> {
        self.members.get(id).map(|m| m.plan.name.as_str())
    }

    /// The master's id.
    pub fn master(&self) -> MemberId {
        self.master
    }

    /// Full path of a member (its waypoints A..Z).
    pub fn member_path(&self, id: MemberId) -> Option<&WaypointPath> {
        self.members.get(id).map(|m| &m.plan.path)
    }

    /// Next command to send, oldest first.
    pub fn poll_command(&mut self) -> Option<Command> {
        self.commands.pop_front()
    }

    /// Next event, oldest first.
    pub fn poll_event(&mut self) -> Option<Event> {
        self.events.pop_front()
    }

    /// Snapshot refreshed by the last tick (or operator action).
    pub fn status(&self) -> &Status {
        &self.status
    }

    /// Outcome of a request id sent by this controller (recent ones only).
    pub fn request_outcome(&self, request_id: u16) -> Option<RequestState> {
        self.requests
            .iter()
            .rev()
            .find(|r| r.request_id == request_id)
            .map(|r| r.outcome)
    }

    /// Requests still waiting for a reply.
    pub fn pending_requests(&self) -> usize {
        self.requests
            .iter()
            .filter(|r| r.outcome == RequestState::Pending)
            .count()
    }

    /// Operator: get in formation. Each active member starts its `[X, A]` plan.
    pub fn prepare(&mut self, now: Time) -> Result<(), FormationError> {
        if !matches!(self.phase, Phase::Loaded | Phase::Ready) {
            return Err(FormationError::WrongPhase {
                action: "prepare",
                phase: self.phase,
            });
        }
        self.all_arrived_at = None;
        for id in 0..self.members.len() {
            if self.members[id].active {
                self.members[id].arrived = false;
                self.send_prepare(id);
            }
        }
        self.set_phase(Phase::Preparing, now);
        self.refresh_status(now);
        Ok(())
    }

    /// Operator: start. Every active member gets START of its mission plan in the
    /// same call (the start skew is measured from their EXECUTING reports). Allowed
    /// from Loaded (without prepare) or Ready.
    pub fn start(&mut self, now: Time) -> Result<(), FormationError> {
        if !matches!(self.phase, Phase::Loaded | Phase::Ready) {
            return Err(FormationError::WrongPhase {
                action: "start",
                phase: self.phase,
            });
        }
        for id in 0..self.members.len() {
            if self.members[id].active {
                let spec = self.mission_spec(id, 0, self.mission.speed);
                self.send(id, PlanOp::Start, Some(spec), CommandKind::Mission);
                let m = &mut self.members[id];
                m.executing_at = None;
                m.behaviour = Behaviour::PathFollowing;
                m.last_speed_send = now;
            }
        }
        self.started_at = Some(now);
        self.set_phase(Phase::Running, now);
        self.refresh_status(now);
        Ok(())
    }

    /// Operator: abort. Every member still in the team gets STOP.
    pub fn abort(&mut self, now: Time) -> Result<(), FormationError> {
        self.abort_with(AbortReason::Operator, now)
    }

    /// Operator: replan. Stops every member like abort; the operator then loads a
    /// changed mission into a new controller.
    pub fn replan(&mut self, now: Time) -> Result<(), FormationError> {
        self.abort_with(AbortReason::Replan, now)
    }

    fn abort_with(&mut self, reason: AbortReason, now: Time) -> Result<(), FormationError> {
        if matches!(self.phase, Phase::Done | Phase::Aborted) {
            return Err(FormationError::WrongPhase {
                action: "abort",
                phase: self.phase,
            });
        }
        for id in 0..self.members.len() {
            if self.members[id].active {
                self.send(id, PlanOp::Stop, None, CommandKind::SafeStop);
            }
        }
        self.emit(now, EventKind::Aborted { reason });
        self.set_phase(Phase::Aborted, now);
        self.refresh_status(now);
        Ok(())
    }

    /// Operator: take a slave out of the team at run time. It keeps running
    /// whatever plan it has (the operator owns it now); the team stops waiting for it.
    pub fn detach(&mut self, id: MemberId, now: Time) -> Result<(), FormationError> {
        let m = self.members.get(id).ok_or(FormationError::UnknownMember {
            name: format!("#{id}"),
        })?;
        if m.plan.role == Role::Master {
            return Err(FormationError::DetachMaster);
        }
        if !m.active {
            return Ok(());
        }
        self.deactivate(id, now);
        self.emit(now, EventKind::Detached { member: id });
        self.refresh_status(now);
        Ok(())
    }

    /// Operator: put a detached slave back in the team. During a mission it joins
    /// with its remaining path from the waypoint after its closest point.
    pub fn attach(&mut self, id: MemberId, now: Time) -> Result<(), FormationError> {
        let m = self
            .members
            .get_mut(id)
            .ok_or(FormationError::UnknownMember {
                name: format!("#{id}"),
            })?;
        if m.active {
            return Err(FormationError::AlreadyAttached {
                name: m.plan.name.clone(),
            });
        }
        m.active = true;
        m.fault = None;
        m.finished = false;
        m.behaviour = Behaviour::PathFollowing;
        m.violated = false;
        m.violated_since = None;
        self.join(id);
        self.emit(now, EventKind::Attached { member: id });
        self.refresh_status(now);
        Ok(())
    }

    /// Operator: add a new slave at run time (validated like a mission member and
    /// collision-checked against every path). Returns its id.
    pub fn attach_new(&mut self, spec: MemberSpec, now: Time) -> Result<MemberId, FormationError> {
        let mut probe = self.mission.clone();
        probe.team.push(spec.clone());
        probe.validate()?;
        if spec.role != Role::Slave {
            return Err(FormationError::field(
                "team",
                super::error::Invalid::MasterCount { count: 2 },
            ));
        }
        let master_wps = self.members[self.master].plan.path.waypoints().to_vec();
        let wps = displaced_waypoints(
            &master_wps,
            spec.east,
            spec.north,
            self.mission.method.path_model,
        );
        let lead_in = match (wps.first(), wps.get(1)) {
            (Some(&a), Some(&b)) => lead_in_point(a, b, self.mission.method.lead_in),
            _ => Wgs84::default(),
        };
        let d_ms = spec.desired_distance();
        let plan = super::plan::MemberPlan {
            name: spec.name.clone(),
            role: Role::Slave,
            east: spec.east,
            north: spec.north,
            desired_distance: d_ms,
            epsilon: self.mission.constraints.epsilon.metres_for(d_ms),
            lead_in,
            path: WaypointPath::new(wps),
        };
        let mut all: Vec<_> = self.members.iter().map(|m| m.plan.clone()).collect();
        all.push(plan.clone());
        check_path_collisions(&all, self.mission.constraints.d_min)?;
        self.mission.team.push(spec);
        self.team.members.push(plan.clone());
        let id = self.members.len();
        self.members.push(Member::new(
            plan,
            mission_plan_id(&self.mission.name, &self.mission.team[id].name),
            self.mission.speed,
        ));
        self.join(id);
        self.emit(now, EventKind::Attached { member: id });
        self.refresh_status(now);
        Ok(id)
    }

    /// Bring a (re)attached member up to the current phase.
    fn join(&mut self, id: MemberId) {
        match self.phase {
            Phase::Loaded => {
                let spec = self.mission_spec(id, 0, self.mission.speed);
                self.send(id, PlanOp::Load, Some(spec), CommandKind::Load);
            }
            Phase::Preparing | Phase::Ready => {
                self.members[id].arrived = false;
                self.send_prepare(id);
            }
            Phase::Running => self.members[id].join_pending = true,
            Phase::Done | Phase::Aborted => {}
        }
    }

    /// Feed one observation taken at `now`.
    pub fn handle_input(&mut self, input: Input<'_>, now: Time) {
        supervise::handle_input(self, input, now);
    }

    /// When the controller must be [`tick`](Self::tick)ed next even if no observation
    /// arrives: the earliest of its timers (link timeout, plan-stopped grace, the end of a
    /// master wait, the next allowed speed change, the infeasibility duration, TC2's
    /// release dwell and re-planning period) after the last tick; `None` when no timer
    /// runs or the mission is over. A tick at this time acts on the timer; observations
    /// still call for a tick at the loop rate (they change progress and TC1 errors).
    pub fn poll_timeout(&self) -> Option<Time> {
        timers::poll_timeout(self, self.last_tick)
    }

    /// Run the control loop once at `now`.
    pub fn tick(&mut self, now: Time) {
        self.last_tick = Some(now);
        update::derive(self, now);
        supervise::tick(self, now);
        if self.phase == Phase::Running {
            tc2::check(self, now);
            match self.mission.method.kind {
                Method::StopAndWait => tc1::stop_and_wait(self, now),
                Method::SpeedSync => tc1::speed_sync(self, now),
            }
            supervise::infeasibility(self, now);
            supervise::completion(self, now);
        }
        self.refresh_status(now);
    }

    // ---- helpers shared by the submodules ----

    fn set_phase(&mut self, to: Phase, now: Time) {
        if self.phase != to {
            let from = self.phase;
            self.phase = to;
            self.emit(now, EventKind::Phase { from, to });
        }
    }

    fn emit(&mut self, time: Time, kind: EventKind) {
        self.events.push_back(Event { time, kind });
    }

    fn mission_spec(&self, id: MemberId, from: usize, speed: f64) -> PlanSpec {
        let m = &self.members[id];
        if from == 0 {
            goto_plan(
                m.base.clone(),
                format!("formation mission {}", self.mission.name),
                m.plan.path.waypoints(),
                0,
                self.mission.depth,
                speed,
            )
        } else {
            resume_plan(
                &m.base,
                m.plan.path.waypoints(),
                from,
                self.mission.depth,
                speed,
            )
        }
    }

    fn send_prepare(&mut self, id: MemberId) {
        let m = &self.members[id];
        let spec = match self.mission.method.release {
            Release::Arrived => {
                let first = m.plan.path.waypoints().first().copied().unwrap_or_default();
                prepare_plan(
                    &m.base,
                    m.plan.lead_in,
                    first,
                    self.mission.depth,
                    self.mission.speed,
                )
            }
            Release::Formation => {
                let first = m.plan.path.waypoints().first().copied().unwrap_or_default();
                // As far behind X as X is behind A, so the vehicle reaches X
                // along the first leg and rests there heading the right way.
                let approach = lead_in_point(
                    m.plan.lead_in,
                    first,
                    self.mission.method.lead_in.max(APPROACH_MIN),
                );
                prepare_hold_plan(
                    &m.base,
                    approach,
                    m.plan.lead_in,
                    self.mission.depth,
                    self.hold_radius(id),
                    self.mission.speed,
                )
            }
        };
        self.send(id, PlanOp::Start, Some(spec), CommandKind::Prepare);
    }

    /// Radius of member `id`'s hold at its lead-in point (`release: formation`), m: a
    /// fraction of the band (the master's: its slaves' smallest epsilon), within
    /// [`MIN_HOLD_RADIUS`](super::mission::defaults::MIN_HOLD_RADIUS) and
    /// `station_keeping_radius`.
    pub fn hold_radius(&self, id: MemberId) -> f64 {
        let o = &self.mission.method;
        if o.hold_radius_fraction <= 0.0 {
            return o.station_keeping_radius;
        }
        let eps = match self.members.get(id) {
            Some(m) if m.plan.role == Role::Slave => m.plan.epsilon,
            _ => self
                .members
                .iter()
                .filter(|m| m.plan.role == Role::Slave)
                .map(|m| m.plan.epsilon)
                .fold(f64::INFINITY, f64::min),
        };
        let r = o.hold_radius_fraction * eps;
        if !r.is_finite() {
            return o.station_keeping_radius;
        }
        r.max(super::mission::defaults::MIN_HOLD_RADIUS)
            .min(o.station_keeping_radius)
    }

    /// Queue a request; a START becomes the member's current plan.
    fn send(&mut self, id: MemberId, op: PlanOp, arg: Option<PlanSpec>, kind: CommandKind) {
        let request_id = self.next_request_id;
        self.next_request_id = self.next_request_id.wrapping_add(1).max(1);
        let plan_id = arg.as_ref().map(|a| a.plan_id.clone()).unwrap_or_default();
        if let Some(m) = self.members.get_mut(id) {
            // A new request starts the stopped-plan clock afresh.
            m.idle_since = None;
            match op {
                PlanOp::Start => {
                    let from_wp = match kind {
                        CommandKind::Resume { from_wp } | CommandKind::SpeedChange { from_wp } => {
                            from_wp
                        }
                        _ => 0,
                    };
                    m.current = Some(CurrentPlan {
                        plan_id: plan_id.clone(),
                        kind,
                        from_wp,
                        request_id,
                    });
                    m.vehicle_progress = -1.0;
                    m.plan_done = false;
                }
                PlanOp::Stop => m.current = None,
                PlanOp::Load => {}
            }
        }
        if self.requests.len() >= REQUEST_HISTORY {
            self.requests.pop_front();
        }
        self.requests.push_back(RequestRecord {
            request_id,
            member: id,
            op,
            kind,
            outcome: RequestState::Pending,
        });
        self.commands.push_back(Command {
            member: id,
            request_id,
            op,
            plan_id,
            arg,
            kind,
        });
    }

    /// Make a member wait in place (formation preservation or holding).
    fn command_wait(&mut self, id: MemberId) {
        match self.mission.method.wait_behaviour {
            WaitBehaviour::Stop => self.send(id, PlanOp::Stop, None, CommandKind::Wait),
            WaitBehaviour::StationKeeping => {
                let m = &self.members[id];
                let center = m.position.unwrap_or_default();
                let spec = wait_plan(
                    &m.base,
                    center,
                    self.mission.depth,
                    self.mission.method.station_keeping_radius,
                    self.mission.speed,
                );
                self.send(id, PlanOp::Start, Some(spec), CommandKind::Wait);
            }
        }
    }

    /// Resume path following from the waypoint after the closest point.
    fn command_resume(&mut self, id: MemberId) {
        let m = &self.members[id];
        let from = m.next_wp;
        let speed = m.plan_speed;
        let spec = self.mission_spec(id, from, speed);
        let kind = if from == 0 {
            CommandKind::Mission
        } else {
            CommandKind::Resume { from_wp: from }
        };
        self.send(id, PlanOp::Start, Some(spec), kind);
    }

    /// Take a member out of the loop, unwinding every wait or avoidance that
    /// involves it.
    fn deactivate(&mut self, id: MemberId, now: Time) {
        self.members[id].active = false;
        self.members[id].join_pending = false;
        self.members[id].behaviour = Behaviour::PathFollowing;
        if self.phase != Phase::Running {
            return;
        }
        for other in 0..self.members.len() {
            if other == id || !self.members[other].active {
                continue;
            }
            match self.members[other].behaviour {
                Behaviour::Waiting(WaitReason::MasterFor { slave, .. }) if slave == id => {
                    tc1::end_master_wait(self, now);
                }
                Behaviour::CollisionAvoidance { other: o, .. } if o == id => {
                    tc1::resume(self, other, now);
                }
                _ => {}
            }
        }
    }

    fn refresh_status(&mut self, now: Time) {
        update::refresh_status(self, now);
    }
}
