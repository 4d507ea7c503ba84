//! The stopped-plan rule (a member seen not executing the plan it was told to run,
//! e.g. a restarted vehicle back in SERVICE without its plan, is a fault) and the
//! normal transitions that must not trigger it: a START not yet acknowledged, a
//! stale READY right after a plan switch, a vehicle waiting stopped on purpose,
//! the end of a plan.
#![allow(clippy::unwrap_used)]

mod formation_common;
use formation_common::*;

use imc_ros2::formation::controller::{
    AbortReason, EventKind, Fault, Input, LastOutcome, OpMode, PLAN_STOPPED_GRACE, Phase,
    PlanState, ReplyType, Strategy,
};
use imc_ros2::formation::mission::WaitBehaviour;
use imc_ros2::formation::request::{CommandKind, MemberId, PlanOp};

/// A three-vehicle team on a virtual clock with a minimal vehicle model: a member
/// moves 1 m/s along its path while its last request is a START, acknowledges
/// every request (when `ack`), reports EXECUTING while moving, READY/SERVICE when
/// stopped; a `restarted` member stays where it is and reports READY/SERVICE with
/// no plan; a `frozen` member keeps executing but does not move (propulsion cut).
struct Team {
    r: Rig,
    along: Vec<f64>,
    length: Vec<f64>,
    acked: usize,
    ack: bool,
    frozen: Vec<bool>,
    restarted: Vec<bool>,
    done: Vec<bool>,
}

impl Team {
    fn new(wait: WaitBehaviour) -> Team {
        let mut m = load("slave_b_falls_behind.yaml");
        m.method.wait_behaviour = wait;
        let r = Rig::with_starts(m);
        let n = r.c.member_count();
        let length = (0..n)
            .map(|i| r.c.member_path(i).unwrap().length())
            .collect();
        Team {
            r,
            along: vec![0.0; n],
            length,
            acked: 0,
            ack: true,
            frozen: vec![false; n],
            restarted: vec![false; n],
            done: vec![false; n],
        }
    }

    /// The last request to `id` is a START (it should be running a plan).
    fn moving(&self, id: MemberId) -> bool {
        self.r
            .commands
            .iter()
            .rev()
            .find(|c| c.member == id && c.op != PlanOp::Load)
            .is_some_and(|c| c.op == PlanOp::Start)
    }

    fn report(
        &mut self,
        id: MemberId,
        op_mode: OpMode,
        state: PlanState,
        plan: &str,
        out: LastOutcome,
    ) {
        self.r.input(Input::VehicleState {
            member: id,
            op_mode,
        });
        self.r.input(Input::PlanControlState {
            member: id,
            state,
            plan_id: plan,
            plan_progress: -1.0,
            plan_eta: -1.0,
            last_outcome: out,
        });
    }

    /// One second: five 0.2 s ticks, then replies and one state report each.
    fn second(&mut self) {
        let n = self.along.len();
        for _ in 0..5 {
            for id in 0..n {
                if self.moving(id) && !self.frozen[id] && !self.restarted[id] && !self.done[id] {
                    self.along[id] += 0.2;
                }
            }
            let along = self.along.clone();
            self.r.step_along(0.2, &along);
        }
        if self.ack {
            self.ack_all();
        }
        for id in 0..n {
            let plan = self.r.current_plan(id).unwrap_or_default();
            if self.restarted[id] {
                self.report(id, OpMode::Service, PlanState::Ready, "", LastOutcome::None);
            } else if self.done[id] {
                self.report(
                    id,
                    OpMode::Service,
                    PlanState::Ready,
                    &plan,
                    LastOutcome::Success,
                );
            } else if !self.moving(id) {
                self.report(
                    id,
                    OpMode::Service,
                    PlanState::Ready,
                    &plan,
                    LastOutcome::Failure,
                );
            } else if self.along[id] >= self.length[id] {
                self.done[id] = true;
                self.report(
                    id,
                    OpMode::Service,
                    PlanState::Ready,
                    &plan,
                    LastOutcome::Success,
                );
            } else {
                self.report(
                    id,
                    OpMode::Maneuver,
                    PlanState::Executing,
                    &plan,
                    LastOutcome::None,
                );
            }
        }
    }

    /// SUCCESS to every request not acknowledged yet.
    fn ack_all(&mut self) {
        let new: Vec<_> = self.r.commands[self.acked..]
            .iter()
            .map(|c| (c.member, c.request_id))
            .collect();
        self.acked = self.r.commands.len();
        for (member, request_id) in new {
            self.r.input(Input::PlanControlReply {
                member,
                request_id,
                reply: ReplyType::Success,
                info: "",
            });
        }
    }

    /// One second on the spot, every member still reporting READY with the
    /// prepare plan (a START not acknowledged yet, or a stale report after it).
    fn stale_ready_second(&mut self) {
        self.r.step_along(1.0, &[0.0, 0.0, 0.0]);
        for id in 0..3 {
            self.report(
                id,
                OpMode::Service,
                PlanState::Ready,
                "prepare",
                LastOutcome::Success,
            );
        }
    }

    fn seconds(&mut self, s: u32) {
        for _ in 0..s {
            self.second();
        }
    }

    fn stopped_faults(&self) -> Vec<(MemberId, f64)> {
        self.r
            .events
            .iter()
            .filter_map(|e| match e.kind {
                EventKind::MemberFault { member, fault } => {
                    assert_eq!(fault, Fault::PlanStopped, "{e:?}");
                    Some((member, e.time))
                }
                _ => None,
            })
            .collect()
    }
}

#[test]
fn a_restarted_slave_is_dropped_after_the_grace_and_the_mission_completes() {
    for wait in [WaitBehaviour::Stop, WaitBehaviour::StationKeeping] {
        let mut t = Team::new(wait);
        t.seconds(10);
        t.restarted[2] = true;
        let restarted_at = t.r.t;
        t.seconds((PLAN_STOPPED_GRACE as u32) + 3);
        let faults = t.stopped_faults();
        assert_eq!(faults.len(), 1, "{faults:?}");
        let (member, at) = faults[0];
        assert_eq!(member, 2);
        let after = at - restarted_at;
        assert!(
            after > PLAN_STOPPED_GRACE && after < PLAN_STOPPED_GRACE + 2.5,
            "dropped {after} s after the restart"
        );
        assert!(!t.r.c.status().members[2].active);
        let stops = t.r.commands_to(2, |k| *k == CommandKind::SafeStop);
        assert_eq!(stops.len(), 1);
        assert_eq!(t.r.c.phase(), Phase::Running);
        // The master and A go on to the end; nobody else is ever taken out.
        while t.r.c.phase() == Phase::Running && t.r.t < 600.0 {
            t.second();
        }
        assert_eq!(t.r.c.phase(), Phase::Done, "{wait:?}");
        assert_eq!(t.stopped_faults().len(), 1);
        let st = t.r.c.status();
        assert!(st.members[0].finished && st.members[1].finished);
    }
}

#[test]
fn a_restarted_master_aborts_the_team() {
    let mut t = Team::new(WaitBehaviour::Stop);
    t.seconds(10);
    t.restarted[0] = true;
    t.seconds((PLAN_STOPPED_GRACE as u32) + 3);
    assert_eq!(t.r.c.phase(), Phase::Aborted);
    assert_eq!(
        t.r.count(|k| *k
            == EventKind::Aborted {
                reason: AbortReason::Master(Fault::PlanStopped)
            }),
        1
    );
    let stops: Vec<_> =
        t.r.commands
            .iter()
            .filter(|c| c.kind == CommandKind::SafeStop)
            .map(|c| c.member)
            .collect();
    assert_eq!(stops, vec![0, 1, 2]);
}

#[test]
fn members_waiting_stopped_on_purpose_are_not_stopped_members() {
    // B loses propulsion but keeps executing: the master and A wait (STOP) for
    // the whole master wait and longer, READY in SERVICE, without a fault.
    let mut t = Team::new(WaitBehaviour::Stop);
    t.seconds(10);
    t.frozen[2] = true;
    t.seconds(80);
    assert!(
        t.r.strategies().contains(&(Strategy::Cs1, 0, 2)),
        "{:?}",
        t.r.strategies()
    );
    assert!(t.r.strategies().iter().any(|s| s.0 == Strategy::Cs5));
    assert!(t.stopped_faults().is_empty());
    assert_eq!(t.r.c.phase(), Phase::Running);
    assert!(t.r.c.status().members.iter().all(|m| m.active));
}

#[test]
fn a_start_in_flight_or_a_stale_ready_is_not_a_stop() {
    // No acknowledgement for 30 s while every vehicle still reports READY with the
    // previous plan: the START is in flight, not refused.
    let mut t = Team::new(WaitBehaviour::Stop);
    t.ack = false;
    for _ in 0..30 {
        t.stale_ready_second();
    }
    assert!(t.stopped_faults().is_empty());
    // Acknowledged now, a few more stale READY samples, then EXECUTING: no fault
    // (the clock counts from the acknowledgement).
    t.ack_all();
    t.ack = true;
    for _ in 0..((PLAN_STOPPED_GRACE as u32) - 3) {
        t.stale_ready_second();
    }
    t.seconds(20);
    assert!(t.stopped_faults().is_empty());
    assert!(t.r.c.status().members.iter().all(|m| m.active));
}
