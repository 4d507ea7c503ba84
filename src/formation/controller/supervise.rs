//! Observations, replies, faults, link loss, arrival, completion and
//! infeasibility (method sections 3 and 8).

use super::Controller;
use super::stopped::{PLAN_STOPPED_GRACE, StoppedView, idle_state, stopped};
use super::types::{
    AbortReason, Behaviour, EventKind, Fault, Input, LastOutcome, OpMode, Phase, PlanState,
    ReplyType, RequestState, Time,
};
use crate::formation::mission::{Release, Role};
use crate::formation::request::{CommandKind, MemberId, PlanOp};
use crate::geo::{Wgs84, haversine_distance};

pub(super) fn handle_input(c: &mut Controller, input: Input<'_>, now: Time) {
    match input {
        Input::Navigation {
            member,
            position,
            speed,
            course,
            psi,
            u,
        } => {
            // Bad numbers from a link change nothing.
            if !position.is_valid() || ![speed, course, psi, u].iter().all(|x| x.is_finite()) {
                return;
            }
            if let Some(m) = c.members.get_mut(member) {
                m.position = Some(Wgs84 { ..position });
                m.speed = speed.clamp(0.0, 100.0);
                m.course = course;
                m.psi = psi;
                m.u = u.clamp(-100.0, 100.0);
            }
        }
        Input::VehicleState { member, op_mode } => {
            let Some(m) = c.members.get_mut(member) else {
                return;
            };
            m.op_mode = op_mode;
            if op_mode == OpMode::Error && m.active {
                fault(c, member, Fault::VehicleError, now);
            }
        }
        Input::PlanControlState {
            member,
            state,
            plan_id,
            plan_progress,
            plan_eta,
            last_outcome,
        } => plan_control_state(
            c,
            member,
            state,
            plan_id,
            plan_progress,
            plan_eta,
            last_outcome,
            now,
        ),
        Input::PlanControlReply {
            member,
            request_id,
            reply,
            info: _,
        } => plan_control_reply(c, member, request_id, reply, now),
        Input::Link { member, up } => {
            let Some(m) = c.members.get_mut(member) else {
                return;
            };
            if m.link_up == up {
                return;
            }
            m.link_up = up;
            m.link_down_since = if up { None } else { Some(now) };
            c.emit(now, EventKind::Link { member, up });
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn plan_control_state(
    c: &mut Controller,
    member: MemberId,
    state: PlanState,
    plan_id: &str,
    plan_progress: f64,
    plan_eta: f64,
    last_outcome: LastOutcome,
    now: Time,
) {
    let phase = c.phase;
    // With a hold at X the prepare plan never ends; arrival is geometric.
    let arrived_by_plan = c.mission.method.release == Release::Arrived;
    let Some(m) = c.members.get_mut(member) else {
        return;
    };
    // Whatever plan id it names (a restarted vehicle names none), an idle plan
    // engine while a plan is expected starts the stopped-plan clock.
    if idle_state(state) && m.current.is_some() && !m.plan_done {
        m.idle_since.get_or_insert(now);
    } else {
        m.idle_since = None;
    }
    let Some(cur) = m.current.as_ref() else {
        return;
    };
    if cur.plan_id != plan_id {
        return;
    }
    let kind = cur.kind;
    if plan_progress.is_finite() {
        m.vehicle_progress = plan_progress;
    }
    if plan_eta.is_finite() {
        m.vehicle_eta = plan_eta;
    }
    let executing = state == PlanState::Executing;
    let completed = matches!(state, PlanState::Ready | PlanState::Blocked)
        && last_outcome == LastOutcome::Success;
    if executing && kind == CommandKind::Mission && m.executing_at.is_none() {
        m.executing_at = Some(now);
        check_start_skew(c, now);
        return;
    }
    if !completed || !m.active {
        return;
    }
    m.plan_done = true;
    m.idle_since = None;
    match (phase, kind) {
        (Phase::Preparing, CommandKind::Prepare) if !m.arrived && arrived_by_plan => {
            m.arrived = true;
            c.emit(now, EventKind::Arrived { member });
        }
        (Phase::Running, CommandKind::Mission | CommandKind::Resume { .. })
        | (Phase::Running, CommandKind::SpeedChange { .. })
            if !m.finished =>
        {
            m.finished = true;
            m.progress = 100.0;
            m.arc = m.plan.path.length();
            c.emit(now, EventKind::Finished { member });
        }
        _ => {}
    }
}

fn check_start_skew(c: &mut Controller, now: Time) {
    if c.skew_reported {
        return;
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for m in c.members.iter().filter(|m| m.active) {
        match m.executing_at {
            Some(t) => {
                lo = lo.min(t);
                hi = hi.max(t);
            }
            None => return,
        }
    }
    if lo.is_finite() {
        c.skew_reported = true;
        c.emit(now, EventKind::StartSkew { skew: hi - lo });
    }
}

fn plan_control_reply(
    c: &mut Controller,
    member: MemberId,
    request_id: u16,
    reply: ReplyType,
    now: Time,
) {
    let Some(rec) = c
        .requests
        .iter_mut()
        .rev()
        .find(|r| r.request_id == request_id && r.member == member)
    else {
        return;
    };
    match reply {
        ReplyType::InProgress => {}
        ReplyType::Success => {
            if rec.outcome == RequestState::Pending {
                rec.outcome = RequestState::Success;
            }
            // The stopped-plan clock counts from the acknowledgement of the
            // current plan: idle reports from before it are the old plan's.
            if let Some(m) = c.members.get_mut(member)
                && m.current
                    .as_ref()
                    .is_some_and(|cur| cur.request_id == request_id)
            {
                m.idle_since = None;
            }
        }
        ReplyType::Failure => {
            rec.outcome = RequestState::Failure;
            let (op, kind) = (rec.op, rec.kind);
            c.emit(
                now,
                EventKind::CommandFailed {
                    member,
                    request_id,
                    op,
                    kind,
                },
            );
            // A failed START of the plan the member is meant to run is a fault of
            // that member; a failed STOP or LOAD is only reported.
            let current = c
                .members
                .get(member)
                .and_then(|m| m.current.as_ref())
                .is_some_and(|cur| cur.request_id == request_id);
            if op == PlanOp::Start
                && current
                && matches!(c.phase, Phase::Preparing | Phase::Ready | Phase::Running)
            {
                fault(c, member, Fault::CommandFailed, now);
            }
        }
    }
}

/// A member fault: the master's aborts the mission, a slave's takes it out.
pub(super) fn fault(c: &mut Controller, id: MemberId, fault: Fault, now: Time) {
    if matches!(c.phase, Phase::Done | Phase::Aborted) {
        return;
    }
    let Some(m) = c.members.get(id) else { return };
    if !m.active {
        return;
    }
    let is_master = m.plan.role == Role::Master;
    c.emit(now, EventKind::MemberFault { member: id, fault });
    if is_master {
        let _ = c.abort_with(AbortReason::Master(fault), now);
        return;
    }
    c.members[id].fault = Some(fault);
    c.deactivate(id, now);
    c.send(id, PlanOp::Stop, None, CommandKind::SafeStop);
    c.refresh_status(now);
}

/// Per-tick supervision before the constraint checks.
pub(super) fn tick(c: &mut Controller, now: Time) {
    let timeout = c.mission.constraints.link_timeout;
    for id in 0..c.members.len() {
        let m = &c.members[id];
        if let Some(since) = m.link_down_since
            && m.active
            && now - since > timeout
        {
            fault(c, id, Fault::LinkLost, now);
        }
    }
    match c.phase {
        Phase::Preparing => match c.mission.method.release {
            Release::Arrived => {
                if c.members.iter().filter(|m| m.active).all(|m| m.arrived) {
                    c.set_phase(Phase::Ready, now);
                }
            }
            Release::Formation => release_in_formation(c, now),
        },
        Phase::Running => {
            for id in 0..c.members.len() {
                if stopped(&stopped_view(c, id), now, PLAN_STOPPED_GRACE) {
                    fault(c, id, Fault::PlanStopped, now);
                }
            }
            for id in 0..c.members.len() {
                let m = &c.members[id];
                if m.join_pending && m.active && m.position.is_some() {
                    c.members[id].join_pending = false;
                    c.members[id].behaviour = Behaviour::PathFollowing;
                    c.command_resume(id);
                }
            }
        }
        _ => {}
    }
}

/// A vehicle this slow is at rest in its hold (coasting ends below it), m/s.
const HOLDING_SPEED: f64 = 0.3;

/// `release: formation`: a member has arrived once it holds (at rest within its
/// hold radius of its lead-in point); when all have, the team is ready as soon
/// as all hold at once and every slave's TC1 error is within `release_fraction *
/// epsilon` (or the release timeout passed).
fn release_in_formation(c: &mut Controller, now: Time) {
    let mut all_holding = true;
    for id in 0..c.members.len() {
        let r = c.hold_radius(id);
        let m = &c.members[id];
        if !m.active {
            continue;
        }
        // Holding: inside its hold circle and at rest (not passing through X
        // on the way to the approach point, nor on its way back after a drift).
        let holding = m.speed <= HOLDING_SPEED
            && m.position
                .is_some_and(|p| haversine_distance(p, m.plan.lead_in) <= r);
        all_holding &= holding;
        if holding && !m.arrived {
            c.members[id].arrived = true;
            c.emit(now, EventKind::Arrived { member: id });
        }
    }
    if !c.members.iter().filter(|m| m.active).all(|m| m.arrived) {
        return;
    }
    let since = *c.all_arrived_at.get_or_insert(now);
    let fraction = c.mission.method.release_fraction;
    let mut worst: f64 = 0.0;
    let mut known = true;
    for (id, m) in c.members.iter().enumerate() {
        if id == c.master || !m.active || m.plan.role != Role::Slave {
            continue;
        }
        if !m.tc1_known || m.plan.epsilon <= 0.0 {
            known = false;
            continue;
        }
        worst = worst.max(m.error / m.plan.epsilon);
    }
    let in_formation = all_holding && known && worst <= fraction;
    let timeout = c.mission.method.release_timeout;
    let timed_out = timeout > 0.0 && now - since >= timeout;
    if in_formation || timed_out {
        c.emit(
            now,
            EventKind::Released {
                worst,
                timed_out: !in_formation,
            },
        );
        c.set_phase(Phase::Ready, now);
    }
}

/// The stopped-plan rule's view of member `id`.
fn stopped_view(c: &Controller, id: MemberId) -> StoppedView {
    let m = &c.members[id];
    let start_acknowledged = m
        .current
        .as_ref()
        .is_some_and(|cur| c.request_outcome(cur.request_id) != Some(RequestState::Pending));
    StoppedView {
        running: c.phase == Phase::Running,
        in_mission: m.active && !m.finished,
        plan_expected: m.current.is_some() && !m.plan_done,
        start_acknowledged,
        link_up: m.link_up,
        op_mode: m.op_mode,
        idle_since: m.idle_since,
    }
}

/// Infeasibility (method section 8): more than `k` violations, or violated longer
/// than `T`, raises one event per slave.
pub(super) fn infeasibility(c: &mut Controller, now: Time) {
    let k = c.mission.constraints.infeasible_violations;
    let t = c.mission.constraints.infeasible_duration;
    for id in 0..c.members.len() {
        let m = &c.members[id];
        if !m.active || m.infeasible_reported || m.plan.role != Role::Slave {
            continue;
        }
        let violated_for = m.violated_since.map_or(0.0, |s| now - s);
        if m.violations > k || violated_for > t {
            let violations = m.violations;
            c.members[id].infeasible_reported = true;
            c.emit(
                now,
                EventKind::Infeasible {
                    slave: id,
                    violations,
                    violated_for,
                },
            );
        }
    }
}

/// Done when every active member finished its plan.
pub(super) fn completion(c: &mut Controller, now: Time) {
    let mut any = false;
    for m in c.members.iter().filter(|m| m.active) {
        if !m.finished {
            return;
        }
        any = true;
    }
    if any {
        c.set_phase(Phase::Done, now);
    }
}
