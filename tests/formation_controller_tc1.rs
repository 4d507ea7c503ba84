//! TC1 and the cooperative strategies (method sections 4 and 5), on scripted
//! observations. Geometry: `slave_b_falls_behind` heads north with A (20, -20) and
//! B (-20, -20) behind the master, so a slave ahead is too close (CS3) and a slave
//! behind too far (CS1); `master_falls_behind` heads east with A (50, 0) ahead, so
//! a slave ahead is too far (CS2) and behind too close (CS4).
#![allow(clippy::unwrap_used)]

mod formation_common;
use formation_common::*;

use imc_ros2::formation::controller::{Behaviour, EventKind, Strategy, WaitReason};
use imc_ros2::formation::mission::{Epsilon, ProgressSource, Tc1Check, WaitBehaviour};
use imc_ros2::formation::request::{CommandKind, FormationManeuver, PlanOp};
use imc_ros2::geo::{bearing, destination, haversine_distance};

#[test]
fn cs3_slave_ahead_too_close_waits_without_time_limit() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 57.0, 50.0]);
    assert_eq!(r.strategies(), vec![(Strategy::Cs3, 1, 0)]);
    let waits = r.commands_to(1, is_wait);
    assert_eq!(waits.len(), 1);
    // Default wait behaviour: StationKeeping at the current position.
    let arg = waits[0].arg.as_ref().unwrap();
    assert!(
        matches!(arg.maneuvers[0].1, FormationManeuver::StationKeeping { center, .. }
        if haversine_distance(center, r.on_path(1, 57.0, 0.0)) < 0.01)
    );
    assert!(
        r.commands_to(0, is_wait).is_empty(),
        "the master does not wait for a slave ahead"
    );
    r.clear();
    for _ in 0..1000 {
        r.step_along(0.2, &[50.0, 57.0, 50.0]);
    }
    assert!(r.commands.is_empty() && r.count(|k| matches!(k, EventKind::Resumed { .. })) == 0);
    assert!(matches!(
        r.behaviour(1),
        Behaviour::Waiting(WaitReason::SlaveAhead {
            strategy: Strategy::Cs3,
            ..
        })
    ));
}

#[test]
fn cs2_slave_ahead_too_far_waits() {
    let mut r = Rig::started(load("master_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 59.0]);
    assert_eq!(r.strategies(), vec![(Strategy::Cs2, 1, 0)]);
}

#[test]
fn cs4_master_catches_up_master_waits() {
    let mut r = Rig::started(load("master_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 41.0]);
    assert_eq!(r.strategies(), vec![(Strategy::Cs4, 0, 1)]);
    assert_eq!(r.commands_to(0, is_wait).len(), 1);
}

#[test]
fn no_strategy_while_tc1_holds() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    for k in 0..100 {
        let s = k as f64;
        r.step_along(1.0, &[s, s + 5.0, s - 5.0]);
    }
    assert!(r.strategies().is_empty());
    assert!(r.commands.is_empty());
}

#[test]
fn hysteresis_resume_only_within_resume_fraction_of_epsilon() {
    for (rf, resumes_at_6) in [(0.5, false), (1.0, true)] {
        let mut m = load("master_falls_behind.yaml"); // epsilon 7.5 m
        m.constraints.resume_fraction = rf;
        let mut r = Rig::started(m);
        r.step_along(0.2, &[50.0, 60.0]);
        assert_eq!(r.strategies(), vec![(Strategy::Cs2, 1, 0)]);
        r.clear();
        r.step_along(0.2, &[54.0, 60.0]); // error 6 m: TC1 holds again
        let resumed = r.count(|k| matches!(k, EventKind::Resumed { member: 1, .. })) == 1;
        assert_eq!(resumed, resumes_at_6, "resume_fraction {rf}");
        r.step_along(0.2, &[57.5, 60.0]); // error 2.5 m < 0.5 * 7.5
        assert_eq!(
            r.count(|k| matches!(k, EventKind::Resumed { member: 1, .. })),
            1
        );
        let resume = r.commands_to(1, is_resume);
        assert_eq!(resume.len(), 1);
        assert_eq!(resume[0].plan_id, "master_falls_behind_lauv_2 from WP 1");
        assert_eq!(resume[0].arg.as_ref().unwrap().maneuvers.len(), 2);
    }
}

#[test]
fn cs1_master_waits_once_for_the_lagging_slave_cs5_others_wait_timeout_30s() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 50.0, 40.0]);
    assert_eq!(
        r.strategies(),
        vec![(Strategy::Cs1, 0, 2), (Strategy::Cs5, 1, 2)]
    );
    assert_eq!(r.commands_to(0, is_wait).len(), 1);
    assert_eq!(r.commands_to(1, is_wait).len(), 1);
    assert!(
        r.commands_to(2, is_wait).is_empty(),
        "the lagging slave keeps going"
    );
    let t0 = r.t;
    r.clear();
    while r.t < t0 + 29.9 {
        r.step_along(0.2, &[50.0, 50.0, 40.0]);
    }
    assert!(r.commands.is_empty(), "{:?}", r.commands);
    while r.t < t0 + 30.1 {
        r.step_along(0.2, &[50.0, 50.0, 40.0]);
    }
    assert_eq!(
        r.count(|k| *k == EventKind::MasterWaitTimeout { slave: 2 }),
        1
    );
    assert_eq!(r.count(|k| *k == EventKind::Lagging { slave: 2 }), 1);
    let waited: Vec<_> = r
        .events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::Resumed { member, waited } => Some((member, waited)),
            _ => None,
        })
        .collect();
    assert_eq!(waited.len(), 2);
    for (m, w) in &waited {
        assert!([0, 1].contains(m));
        assert!((w - 30.0).abs() < 0.25, "{w}");
    }
    // Once per slave: B still lags, the master does not wait again.
    r.clear();
    for k in 0..200 {
        let s = 50.0 + k as f64 * 0.2;
        r.step_along(0.2, &[s, s, 40.0]);
    }
    assert!(r.strategies().is_empty());
    assert_eq!(
        r.count(|k| matches!(k, EventKind::Lagging { .. })),
        0,
        "lagging reported once"
    );
}

#[test]
fn master_waits_per_slave_is_configurable() {
    let mut m = load("slave_b_falls_behind.yaml");
    m.constraints.master_waits_per_slave = 2;
    m.constraints.master_wait_max = 5.0;
    let mut r = Rig::started(m);
    for _ in 0..100 {
        r.step_along(0.2, &[50.0, 50.0, 40.0]);
    }
    let cs1 = r
        .strategies()
        .iter()
        .filter(|s| s.0 == Strategy::Cs1)
        .count();
    assert_eq!(cs1, 2);
    assert_eq!(
        r.count(|k| matches!(k, EventKind::MasterWaitTimeout { .. })),
        2
    );
}

#[test]
fn master_wait_ends_when_the_slave_is_back_within_hysteresis() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 50.0, 40.0]);
    r.clear();
    r.step_along(1.0, &[50.0, 50.0, 46.0]); // error ~4 m: holds, not within 0.5 eps
    assert!(r.commands.is_empty());
    r.step_along(1.0, &[50.0, 50.0, 48.0]); // error 2 m
    assert_eq!(
        r.count(|k| matches!(k, EventKind::Resumed { member: 0, .. })),
        1
    );
    assert_eq!(
        r.count(|k| matches!(k, EventKind::Resumed { member: 1, .. })),
        1
    );
    assert_eq!(
        r.count(|k| matches!(
            k,
            EventKind::Lagging { .. } | EventKind::MasterWaitTimeout { .. }
        )),
        0
    );
}

#[test]
fn unsuccessful_mission_sequence_slaves_wait_again() {
    // The sequence that went wrong in the thesis: master stopped, both slaves
    // wait; master restarts and overtakes (CS1, master waits, slaves resume);
    // master's progress drops below the slaves' again - the slaves must wait again.
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 57.0, 57.0]);
    assert_eq!(
        r.strategies(),
        vec![(Strategy::Cs3, 1, 0), (Strategy::Cs3, 2, 0)]
    );
    r.clear();
    r.step_along(0.2, &[64.0, 57.0, 57.0]);
    assert_eq!(
        r.count(|k| matches!(k, EventKind::Resumed { member: 1 | 2, .. })),
        2
    );
    assert_eq!(r.strategies(), vec![(Strategy::Cs1, 0, 1)]);
    r.clear();
    r.step_along(0.2, &[64.0, 71.0, 71.0]);
    assert_eq!(
        r.count(|k| matches!(k, EventKind::Resumed { member: 0, .. })),
        1
    );
    assert_eq!(
        r.strategies(),
        vec![(Strategy::Cs3, 1, 0), (Strategy::Cs3, 2, 0)]
    );
    assert_eq!(r.commands_to(1, is_wait).len(), 1);
    assert_eq!(r.commands_to(2, is_wait).len(), 1);
}

#[test]
fn the_vehicle_with_higher_progress_waits() {
    // Same violation size, opposite sides: who waits follows progress only.
    let mut r = Rig::started(load("master_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 58.0]);
    let mut r2 = Rig::started(load("master_falls_behind.yaml"));
    r2.step_along(0.2, &[58.0, 50.0]);
    assert_eq!(r.strategies()[0].1, 1);
    assert_eq!(r2.strategies()[0].1, 0);
}

#[test]
fn geometric_progress_is_measured_on_the_full_path_after_a_resume() {
    let mut r = Rig::started(load("master_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 60.0]);
    r.step_along(0.2, &[57.5, 60.0]); // resumed "from WP 1"
    assert!(r.current_plan(1).unwrap().ends_with("from WP 1"));
    let east = std::f64::consts::FRAC_PI_2;
    let p = destination(r.c.member_path(1).unwrap().waypoints()[1], east, 75.0);
    let m = r.on_path(0, 225.0, 0.0);
    r.step(0.2, &[Some(m), Some(p)]);
    let st = &r.c.status().members;
    assert!((st[1].progress - 75.0).abs() < 0.1, "{}", st[1].progress);
    assert!((st[0].progress - 75.0).abs() < 0.1);
}

#[test]
fn vehicle_progress_source_maps_a_resumed_plan_onto_the_full_path() {
    let mut m = load("master_falls_behind.yaml");
    m.method.progress_source = ProgressSource::Vehicle;
    let mut r = Rig::started(m);
    let master_plan =
        r.c.member_path(0)
            .map(|_| "master_falls_behind_lauv_1")
            .unwrap();
    let slave_plan = "master_falls_behind_lauv_2";
    use imc_ros2::formation::controller::{Input, LastOutcome, PlanState};
    let pcs = |member, plan_id, p| Input::PlanControlState {
        member,
        state: PlanState::Executing,
        plan_id,
        plan_progress: p,
        plan_eta: 10.0,
        last_outcome: LastOutcome::None,
    };
    r.input(pcs(0, master_plan, 10.0));
    r.input(pcs(1, slave_plan, 40.0)); // the vehicle claims 40 %: a jump
    r.step_along(0.2, &[30.0, 30.0]);
    // Positions agree, but the reported progress says the slave is ahead: wait.
    assert_eq!(r.c.status().members[1].progress, 40.0);
    r.clear();
    // A plan that is not the member's current one is ignored.
    r.input(pcs(1, "someone_else", 90.0));
    r.step_along(0.2, &[30.0, 30.0]);
    assert_eq!(r.c.status().members[1].progress, 40.0);
}

#[test]
fn tc1_check_kinds_distance_band_vs_position_error() {
    // Right distance, wrong bearing: the band holds, the position error does not.
    for (check, violated) in [
        (Tc1Check::DistanceBand, false),
        (Tc1Check::PositionError, true),
    ] {
        let mut m = load("slave_b_falls_behind.yaml");
        m.method.tc1_check = check;
        let mut r = Rig::started(m);
        let mp = r.on_path(0, 50.0, 0.0);
        let a = r.on_path(1, 50.0, 0.0);
        let rotated = destination(mp, bearing(mp, a) + 0.5, haversine_distance(mp, a));
        let b = r.on_path(2, 50.0, 0.0);
        r.step(0.2, &[Some(mp), Some(rotated), Some(b)]);
        let n = r.count(|k| matches!(k, EventKind::Tc1Violated { slave: 1, .. }));
        assert_eq!(n == 1, violated, "{check:?}");
    }
}

#[test]
fn epsilon_in_metres_or_percent() {
    for (eps, violated) in [
        (Epsilon::Metres(2.0), true),
        (Epsilon::Percent(20.0), false),
    ] {
        let mut m = load("slave_b_falls_behind.yaml");
        m.constraints.epsilon = eps;
        let mut r = Rig::started(m);
        r.step_along(0.2, &[50.0, 53.0, 50.0]);
        assert_eq!(
            r.count(|k| matches!(k, EventKind::Tc1Violated { slave: 1, .. })) == 1,
            violated
        );
        assert_eq!(
            r.c.status().members[1].epsilon,
            eps.metres_for(800f64.sqrt())
        );
    }
}

#[test]
fn wait_behaviour_stop_sends_plan_control_stop() {
    let mut m = load("master_falls_behind.yaml");
    m.method.wait_behaviour = WaitBehaviour::Stop;
    let mut r = Rig::started(m);
    r.step_along(0.2, &[50.0, 60.0]);
    let w = r.commands_to(1, is_wait);
    assert_eq!(w.len(), 1);
    assert_eq!(w[0].op, PlanOp::Stop);
    assert!(w[0].arg.is_none());
}

#[test]
fn speed_sync_nudges_speed_without_waiting() {
    let mut m = load("slave_b_falls_behind.yaml");
    m.method.kind = imc_ros2::formation::mission::Method::SpeedSync;
    let mut r = Rig::started(m);
    r.t = 10.0;
    r.step_along(0.2, &[50.0, 50.0, 40.0]); // B 10 m behind on a 300 m path
    let sc: Vec<_> = r
        .events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::SpeedChanged { member, speed } => Some((member, speed)),
            _ => None,
        })
        .collect();
    assert_eq!(sc.len(), 1);
    assert_eq!(sc[0].0, 2);
    let expected = 1.0 * (1.0 + 20.0 * 10.0 / 300.0);
    assert!((sc[0].1 - expected).abs() < 1e-3, "{}", sc[0].1);
    assert!(r.strategies().is_empty(), "speed sync never waits");
    let cmd = r.commands_to(2, |k| matches!(k, CommandKind::SpeedChange { .. }));
    assert!(
        matches!(cmd[0].arg.as_ref().unwrap().maneuvers[0].1, FormationManeuver::Goto { speed, .. } if (speed - expected).abs() < 1e-3)
    );
    r.clear();
    // Same error: no re-send. Larger error within min_interval: no re-send either.
    r.step_along(0.2, &[50.0, 50.0, 40.0]);
    r.step_along(0.2, &[50.0, 50.0, 35.0]);
    assert!(r.commands.is_empty());
    // After min_interval it is re-sent, clamped to the speed limit (2 m/s).
    r.step_along(3.0, &[50.0, 50.0, 0.0]);
    let sc: Vec<_> = r
        .events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::SpeedChanged { member: 2, speed } => Some(speed),
            _ => None,
        })
        .collect();
    assert_eq!(sc, vec![2.0]);
    // A slave ahead slows down, never below 0.5 m/s.
    r.step_along(3.0, &[50.0, 90.0, 50.0]);
    assert!(r.events.iter().any(|e| e.kind
        == EventKind::SpeedChanged {
            member: 1,
            speed: 0.5
        }));
}
