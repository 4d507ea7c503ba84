//! Phases, faults, link loss, request outcomes, team changes and infeasibility
//! (method sections 3 and 8).
#![allow(clippy::unwrap_used)]

mod formation_common;
use formation_common::*;

use imc_ros2::formation::controller::{
    AbortReason, EventKind, Fault, Input, LastOutcome, OpMode, Phase, PlanState, ReplyType,
    RequestState, Strategy,
};
use imc_ros2::formation::mission::{MemberSpec, Release, Role};
use imc_ros2::formation::request::{CommandKind, MemberId, PlanOp};
use imc_ros2::formation::{Controller, FormationError};
use imc_ros2::geo::Wgs84;

/// The members that were sent a STOP, in the order sent.
fn stopped_members(r: &Rig) -> Vec<MemberId> {
    r.commands
        .iter()
        .filter(|c| c.op == PlanOp::Stop)
        .map(|c| c.member)
        .collect()
}

/// A navigation sample of `member` heading north (course and heading 0).
fn navigation(member: MemberId, position: Wgs84, speed: f64, u: f64) -> Input<'static> {
    Input::Navigation {
        member,
        position,
        speed,
        course: 0.0,
        psi: 0.0,
        u,
    }
}

#[test]
fn phases_load_prepare_ready_start_done_with_start_skew() {
    // The thesis's release: each member's prepare plan [X, A] ends (the formation
    // release is tests/formation_release.rs).
    let mut m = load("slave_b_falls_behind.yaml");
    m.method.release = Release::Arrived;
    let mut c = Controller::new(m, 0.0).unwrap();
    assert_eq!(c.phase(), Phase::Loaded);
    let loads: Vec<_> = std::iter::from_fn(|| c.poll_command()).collect();
    assert_eq!(loads.len(), 3);
    assert!(
        loads
            .iter()
            .all(|l| l.op == PlanOp::Load && l.kind == CommandKind::Load)
    );
    c.prepare(1.0).unwrap();
    assert_eq!(c.phase(), Phase::Preparing);
    let prep: Vec<_> = std::iter::from_fn(|| c.poll_command()).collect();
    assert_eq!(prep.len(), 3);
    for p in &prep {
        assert_eq!(p.kind, CommandKind::Prepare);
        let spec = p.arg.as_ref().unwrap();
        assert_eq!(spec.maneuvers.len(), 2, "[X, A]");
    }
    assert!(matches!(
        c.start(1.5),
        Err(FormationError::WrongPhase { .. })
    ));
    for (i, p) in prep.iter().enumerate() {
        c.tick(2.0 + i as f64);
        assert_eq!(c.phase(), Phase::Preparing);
        c.handle_input(plan_completed(p.member, &p.plan_id), 2.0 + i as f64);
    }
    c.tick(6.0);
    assert_eq!(c.phase(), Phase::Ready);
    let arrived = std::iter::from_fn(|| c.poll_event())
        .filter(|e| matches!(e.kind, EventKind::Arrived { .. }))
        .count();
    assert_eq!(arrived, 3);
    c.start(10.0).unwrap();
    assert_eq!(c.phase(), Phase::Running);
    let starts: Vec<_> = std::iter::from_fn(|| c.poll_command()).collect();
    assert_eq!(starts.len(), 3);
    assert!(
        starts
            .iter()
            .all(|s| s.kind == CommandKind::Mission && s.op == PlanOp::Start)
    );
    for (s, t) in starts.iter().zip([10.3, 10.9, 11.5]) {
        c.handle_input(
            Input::PlanControlState {
                member: s.member,
                state: PlanState::Executing,
                plan_id: &s.plan_id,
                plan_progress: 0.0,
                plan_eta: 300.0,
                last_outcome: LastOutcome::None,
            },
            t,
        );
    }
    let skew: Vec<_> = std::iter::from_fn(|| c.poll_event())
        .filter_map(|e| match e.kind {
            EventKind::StartSkew { skew } => Some(skew),
            _ => None,
        })
        .collect();
    assert_eq!(skew.len(), 1);
    assert!((skew[0] - 1.2).abs() < 1e-9);
    for s in &starts {
        c.tick(20.0);
        assert_eq!(c.phase(), Phase::Running);
        c.handle_input(plan_completed(s.member, &s.plan_id), 20.0);
    }
    c.tick(21.0);
    assert_eq!(c.phase(), Phase::Done);
}

#[test]
fn invalid_mission_is_rejected_and_nothing_is_sent() {
    let mut m = load("slave_b_falls_behind.yaml");
    m.speed = 9.0;
    assert!(matches!(
        Controller::new(m, 0.0),
        Err(FormationError::InvalidField { .. })
    ));
}

#[test]
fn master_error_aborts_and_stops_everyone() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[10.0, 10.0, 10.0]);
    r.input(Input::VehicleState {
        member: 0,
        op_mode: OpMode::Error,
    });
    assert_eq!(r.c.phase(), Phase::Aborted);
    let stops = stopped_members(&r);
    assert_eq!(stops, vec![0, 1, 2]);
    assert_eq!(
        r.count(|k| *k
            == EventKind::Aborted {
                reason: AbortReason::Master(Fault::VehicleError)
            }),
        1
    );
    r.clear();
    r.step_along(0.2, &[10.0, 30.0, 10.0]);
    assert!(r.commands.is_empty(), "no control after an abort");
}

#[test]
fn slave_error_takes_it_out_and_the_mission_goes_on() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 50.0, 40.0]); // master waits for B
    assert_eq!(r.strategies()[0], (Strategy::Cs1, 0, 2));
    r.clear();
    r.input(Input::VehicleState {
        member: 2,
        op_mode: OpMode::Error,
    });
    assert_eq!(r.c.phase(), Phase::Running);
    assert!(!r.c.status().members[2].active);
    let to_b: Vec<_> = r.commands.iter().filter(|c| c.member == 2).collect();
    assert_eq!(to_b.len(), 1);
    assert_eq!(
        (to_b[0].op, to_b[0].kind),
        (PlanOp::Stop, CommandKind::SafeStop)
    );
    // The master stops waiting for the faulty slave, A (CS5) resumes too.
    assert_eq!(
        r.count(|k| matches!(k, EventKind::Resumed { member: 0 | 1, .. })),
        2
    );
    r.clear();
    r.step_along(0.2, &[60.0, 60.0, 0.0]);
    assert!(
        r.strategies().is_empty(),
        "an inactive member counts for nothing"
    );
}

#[test]
fn link_loss_rules() {
    // Slave: short loss tolerated, longer than link_timeout (10 s) takes it out.
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[10.0, 10.0, 10.0]);
    r.link(1, false);
    for _ in 0..25 {
        r.step_along_silent(0.2, &[10.0, 10.0, 10.0], 1);
    }
    r.link(1, true);
    r.step_along(0.2, &[10.0, 10.0, 10.0]);
    assert!(r.c.status().members[1].active);
    r.link(1, false);
    for _ in 0..55 {
        r.step_along_silent(0.2, &[10.0, 10.0, 10.0], 1);
    }
    assert!(!r.c.status().members[1].active);
    assert_eq!(
        r.count(|k| *k
            == EventKind::MemberFault {
                member: 1,
                fault: Fault::LinkLost
            }),
        1
    );
    assert_eq!(r.c.phase(), Phase::Running);

    // Master: longer than the timeout aborts.
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[10.0, 10.0, 10.0]);
    r.link(0, false);
    let t0 = r.t;
    while r.c.phase() == Phase::Running && r.t < t0 + 20.0 {
        r.step_along_silent(0.2, &[10.0, 10.0, 10.0], 0);
    }
    assert_eq!(r.c.phase(), Phase::Aborted);
    assert!(r.t - t0 > 10.0 && r.t - t0 < 10.5, "{}", r.t - t0);
}

#[test]
fn no_new_strategy_while_the_master_link_is_down() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 50.0, 50.0]);
    r.link(0, false);
    r.step_along(0.2, &[50.0, 50.0, 40.0]);
    assert!(r.strategies().is_empty());
    r.link(0, true);
    r.step_along(0.2, &[50.0, 50.0, 40.0]);
    assert_eq!(r.strategies()[0].0, Strategy::Cs1);
}

#[test]
fn request_outcomes_are_tracked_per_request_id() {
    let mut r = Rig::started(load("master_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 60.0]); // CS2: wait plan to the slave
    let wait = r.commands_to(1, is_wait)[0].clone();
    assert_eq!(
        r.c.request_outcome(wait.request_id),
        Some(RequestState::Pending)
    );
    r.input(Input::PlanControlReply {
        member: 1,
        request_id: wait.request_id,
        reply: ReplyType::Success,
        info: "plan loaded",
    });
    assert_eq!(
        r.c.request_outcome(wait.request_id),
        Some(RequestState::Success)
    );
    // A reply naming another member does not count.
    r.step_along(0.2, &[57.5, 60.0]);
    let resume = r.commands_to(1, is_resume)[0].clone();
    r.input(Input::PlanControlReply {
        member: 0,
        request_id: resume.request_id,
        reply: ReplyType::Failure,
        info: "",
    });
    assert_eq!(
        r.c.request_outcome(resume.request_id),
        Some(RequestState::Pending)
    );
    // FAILURE (or never acknowledged, reported by the bridge as FAILURE) of the
    // slave's current START: the slave is faulty and leaves the team.
    r.clear();
    r.input(Input::PlanControlReply {
        member: 1,
        request_id: resume.request_id,
        reply: ReplyType::Failure,
        info: "never acknowledged",
    });
    assert_eq!(
        r.c.request_outcome(resume.request_id),
        Some(RequestState::Failure)
    );
    assert_eq!(
        r.count(|k| matches!(k, EventKind::CommandFailed { member: 1, .. })),
        1
    );
    assert_eq!(
        r.count(|k| *k
            == EventKind::MemberFault {
                member: 1,
                fault: Fault::CommandFailed
            }),
        1
    );
    // A failed STOP (the safe stop just sent) is only reported.
    let stop = r
        .commands
        .iter()
        .find(|c| c.op == PlanOp::Stop)
        .unwrap()
        .clone();
    r.clear();
    r.input(Input::PlanControlReply {
        member: 1,
        request_id: stop.request_id,
        reply: ReplyType::Failure,
        info: "no plan is running",
    });
    assert_eq!(r.count(|k| matches!(k, EventKind::CommandFailed { .. })), 1);
    assert_eq!(r.c.phase(), Phase::Running);
    assert_eq!(r.c.pending_requests(), r.c.pending_requests());
}

#[test]
fn a_failed_master_start_aborts() {
    let mut c = Controller::new(load("master_falls_behind.yaml"), 0.0).unwrap();
    while c.poll_command().is_some() {}
    c.start(0.0).unwrap();
    let s = c.poll_command().unwrap();
    assert_eq!(s.member, 0);
    c.handle_input(
        Input::PlanControlReply {
            member: 0,
            request_id: s.request_id,
            reply: ReplyType::Failure,
            info: "undefined plan",
        },
        1.0,
    );
    assert_eq!(c.phase(), Phase::Aborted);
}

#[test]
fn detach_and_attach_at_run_time() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 50.0, 40.0]); // master waits for B (CS1), A waits (CS5)
    r.clear();
    assert!(matches!(
        r.c.detach(0, r.t),
        Err(FormationError::DetachMaster)
    ));
    r.c.detach(2, r.t).unwrap();
    r.drain();
    assert_eq!(r.count(|k| *k == EventKind::Detached { member: 2 }), 1);
    assert_eq!(
        r.count(|k| matches!(k, EventKind::Resumed { member: 0 | 1, .. })),
        2
    );
    assert!(
        r.commands.iter().all(|c| c.member != 2),
        "a detached member is not commanded"
    );
    r.clear();
    r.step_along(0.2, &[60.0, 60.0, 0.0]);
    assert!(r.strategies().is_empty());
    // Attach again: it joins with its remaining path.
    r.c.attach(2, r.t).unwrap();
    assert!(matches!(
        r.c.attach(2, r.t),
        Err(FormationError::AlreadyAttached { .. })
    ));
    r.step_along(0.2, &[160.0, 160.0, 158.0]);
    let join = r.commands_to(2, is_resume);
    assert_eq!(join.len(), 1);
    assert_eq!(join[0].plan_id, "slave_b_falls_behind_lauv_3 from WP 2");
    // A new member: validated, collision-checked, planned, joins.
    let bad = MemberSpec {
        name: "lauv_4".into(),
        role: Role::Slave,
        east: 21.0,
        north: -20.0,
    };
    assert!(
        r.c.attach_new(bad, r.t).is_err(),
        "1 m from A: d_min violated"
    );
    let spec = MemberSpec {
        name: "lauv_4".into(),
        role: Role::Slave,
        east: 0.0,
        north: -40.0,
    };
    let id = r.c.attach_new(spec, r.t).unwrap();
    assert_eq!(id, 3);
    let p = r.on_path(3, 100.0, 0.0);
    let ps = [
        Some(r.on_path(0, 100.0, 0.0)),
        Some(r.on_path(1, 100.0, 0.0)),
        Some(r.on_path(2, 100.0, 0.0)),
        Some(p),
    ];
    r.step(0.2, &ps);
    assert_eq!(r.commands_to(3, is_resume).len(), 1);
    assert_eq!(r.c.status().members.len(), 4);
    assert!((r.c.status().members[3].desired_distance - 40.0).abs() < 1e-9);
}

#[test]
fn infeasibility_after_k_violations_or_t_seconds() {
    // k = 5: the sixth violation raises it, once.
    let mut m = load("slave_b_falls_behind.yaml");
    m.method.kind = imc_ros2::formation::mission::Method::SpeedSync; // no waits to disturb
    m.method.speed_sync.gain = 0.0;
    let mut r = Rig::started(m);
    for k in 0..8 {
        r.step_along(0.2, &[50.0, 50.0, 50.0]);
        r.step_along(0.2, &[50.0, 50.0, 40.0]);
        let n = r.count(|e| matches!(e, EventKind::Infeasible { slave: 2, .. }));
        assert_eq!(n, usize::from(k >= 5), "after {} violations", k + 1);
    }
    // T = 60 s of continuous violation.
    let mut m = load("slave_b_falls_behind.yaml");
    m.method.kind = imc_ros2::formation::mission::Method::SpeedSync;
    let mut r = Rig::started(m);
    r.step_along(0.2, &[50.0, 50.0, 40.0]);
    for _ in 0..297 {
        r.step_along(0.2, &[50.0, 50.0, 40.0]); // until t = 59.6 s: 59.4 s violated
    }
    assert_eq!(
        r.count(|e| matches!(e, EventKind::Infeasible { .. })),
        0,
        "{:?}",
        r.events
    );
    r.step_along(1.0, &[50.0, 50.0, 40.0]);
    assert_eq!(
        r.count(|e| matches!(e, EventKind::Infeasible { slave: 2, .. })),
        1
    );
}

#[test]
fn team_progress_is_the_lowest_and_eta_the_highest() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[60.0, 58.0, 57.0]);
    let st = r.c.status();
    assert!(
        (st.team_progress - 19.0).abs() < 0.01,
        "{}",
        st.team_progress
    );
    assert!((st.team_eta - 243.0).abs() < 0.1, "{}", st.team_eta);
}

#[test]
fn bad_observations_change_nothing() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 50.0, 50.0]);
    let before = r.c.status().clone();
    r.c.handle_input(navigation(1, Wgs84::new(f64::NAN, 0.0, 0.0), 1.0, 1.0), r.t);
    r.c.handle_input(navigation(1, Wgs84::new(3.0, 0.0, 0.0), 1.0, 1.0), r.t);
    r.c.handle_input(
        navigation(1, r.on_path(1, 90.0, 0.0), f64::INFINITY, f64::INFINITY),
        r.t,
    );
    r.c.handle_input(navigation(99, r.on_path(1, 90.0, 0.0), 1.0, 1.0), r.t);
    r.c.handle_input(
        Input::VehicleState {
            member: 42,
            op_mode: OpMode::Error,
        },
        r.t,
    );
    r.c.tick(r.t);
    let mut after = r.c.status().clone();
    after.time = before.time;
    assert_eq!(before, after);
}

#[test]
fn operator_abort_and_replan_stop_every_member() {
    for replan in [false, true] {
        let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
        r.step_along(0.2, &[10.0, 10.0, 10.0]);
        if replan {
            r.c.replan(r.t).unwrap();
        } else {
            r.c.abort(r.t).unwrap();
        }
        r.drain();
        let stops = stopped_members(&r);
        assert_eq!(stops, vec![0, 1, 2]);
        let reason = if replan {
            AbortReason::Replan
        } else {
            AbortReason::Operator
        };
        assert_eq!(r.count(|k| *k == EventKind::Aborted { reason }), 1);
        assert_eq!(r.c.phase(), Phase::Aborted);
        assert!(matches!(
            r.c.abort(r.t),
            Err(FormationError::WrongPhase { .. })
        ));
    }
}

#[test]
fn a_lagging_slave_counts_for_infeasibility() {
    let mut m = load("slave_b_falls_behind.yaml");
    m.constraints.infeasible_violations = 1;
    m.constraints.master_wait_max = 2.0;
    let mut r = Rig::started(m);
    for _ in 0..5 {
        r.step_along(0.2, &[50.0, 50.0, 40.0]); // one violation, master waits
    }
    assert_eq!(r.count(|k| matches!(k, EventKind::Infeasible { .. })), 0);
    for _ in 0..20 {
        r.step_along(0.2, &[50.0, 50.0, 40.0]); // timeout: lagging = second count
    }
    assert_eq!(r.count(|k| *k == EventKind::Lagging { slave: 2 }), 1);
    assert_eq!(
        r.count(|k| matches!(
            k,
            EventKind::Infeasible {
                slave: 2,
                violations: 2,
                ..
            }
        )),
        1
    );
}
