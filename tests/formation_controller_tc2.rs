//! TC2 collision avoidance (method section 6).
#![allow(clippy::unwrap_used)]

mod formation_common;
use formation_common::*;

use imc_ros2::formation::controller::{Behaviour, EventKind, Input};
use imc_ros2::formation::request::{CommandKind, FormationManeuver};
use imc_ros2::geo::{bearing, destination};

/// Feed one member's navigation with an explicit speed and course.
fn nav(r: &mut Rig, member: usize, position: imc_ros2::geo::Wgs84, speed: f64, heading: f64) {
    r.c.handle_input(
        Input::Navigation {
            member,
            position,
            speed,
            course: heading,
            psi: heading,
            u: speed,
        },
        r.t,
    );
}

fn tc2_events(r: &Rig) -> Vec<(usize, usize, f64, bool, imc_ros2::geo::Wgs84)> {
    r.events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::Tc2Violated {
                holder,
                yielder,
                distance,
                predicted,
                retreat,
            } => Some((holder, yielder, distance, predicted, retreat)),
            _ => None,
        })
        .collect()
}

fn angle_between(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

#[test]
fn lower_priority_yields_the_holder_keeps_its_plan_overriding_tc1() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml")); // d_min 5
    let mp = r.on_path(0, 50.0, 0.0);
    let a = destination(mp, 2.0, 3.0); // 3 m from the master: TC1 and TC2 violated
    let b = r.on_path(2, 50.0, 0.0);
    r.step(0.2, &[Some(mp), Some(a), Some(b)]);
    let tc2 = tc2_events(&r);
    assert_eq!(tc2.len(), 1);
    let (holder, yielder, distance, predicted, target) = tc2[0];
    assert_eq!((holder, yielder, predicted), (0, 1, false));
    assert!((distance - 3.0).abs() < 0.01);
    // Only the yielder gets a new plan: brake (STOP) or a Goto at the highest
    // speed on a course that opens the distance (within 90 degrees of "away").
    let cmd = r.commands_to(1, |k| *k == CommandKind::Retreat);
    assert_eq!(cmd.len(), 1);
    if let Some(arg) = cmd[0].arg.as_ref() {
        let FormationManeuver::Goto { speed, .. } = arg.maneuvers[0].1 else {
            panic!("not a Goto")
        };
        assert_eq!(speed, 2.0);
        assert!(angle_between(bearing(a, target), bearing(mp, a)) < std::f64::consts::FRAC_PI_2);
    }
    assert!(
        r.commands.iter().all(|c| c.member != 0),
        "the holder keeps its plan"
    );
    assert!(
        r.strategies().is_empty(),
        "TC2 is checked before TC1 and overrides it"
    );
    assert!(matches!(
        r.behaviour(0),
        Behaviour::CollisionAvoidance {
            other: 1,
            yielding: false
        }
    ));
    assert!(matches!(
        r.behaviour(1),
        Behaviour::CollisionAvoidance {
            other: 0,
            yielding: true
        }
    ));

    // Past d_min and the guard (7.5 m) but not the release distance (10 m): held.
    r.clear();
    for _ in 0..50 {
        r.step(0.2, &[Some(mp), Some(destination(mp, 2.0, 9.0)), Some(b)]);
    }
    assert!(r.commands.is_empty(), "{:?}", r.commands);
    assert_eq!(r.count(|k| matches!(k, EventKind::Tc2Cleared { .. })), 0);
    // Past the release distance: released only after the dwell (5 s).
    let a3 = destination(mp, 2.0, 11.0);
    for _ in 0..20 {
        r.step(0.2, &[Some(mp), Some(a3), Some(b)]);
    }
    assert_eq!(
        r.count(|k| matches!(k, EventKind::Tc2Cleared { .. })),
        0,
        "dwell"
    );
    for _ in 0..10 {
        r.step(0.2, &[Some(mp), Some(a3), Some(b)]);
    }
    assert_eq!(
        r.count(|k| *k
            == EventKind::Tc2Cleared {
                holder: 0,
                yielder: 1
            }),
        1
    );
    assert_eq!(r.commands_to(1, is_resume).len(), 1);
    assert!(
        r.commands_to(0, is_resume).is_empty(),
        "the holder never left its path"
    );
    assert_eq!(r.behaviour(0), Behaviour::PathFollowing);
    // A, 11 m from the master, is out of formation: TC1 handles it from now on.
    assert!(!matches!(
        r.behaviour(1),
        Behaviour::CollisionAvoidance { .. }
    ));
}

#[test]
fn a_yielder_coming_up_behind_slows_off_the_line_and_one_meeting_head_on_turns_away() {
    // Master heading north at 1 m/s; B 12 m behind it on its line at 2 m/s, A far.
    // After a START DUNE's speed loop drops to its floor (the vehicle slows as if
    // braking), so turning off the line while slowing beats braking on it.
    let mut m = load("slave_b_falls_behind.yaml");
    m.team[1].east = 40.0;
    let mut r = Rig::started(m);
    let mp = r.on_path(0, 60.0, 0.0);
    let far = r.on_path(1, 60.0, 0.0);
    r.t += 0.2;
    nav(&mut r, 0, mp, 1.0, 0.0);
    nav(&mut r, 1, far, 1.0, 0.0);
    let behind = destination(mp, std::f64::consts::PI, 12.0);
    nav(&mut r, 2, behind, 2.0, 0.0);
    r.c.tick(r.t);
    r.drain();
    let tc2 = tc2_events(&r);
    assert_eq!(tc2.len(), 1, "{:?}", r.events);
    let cmd = r.commands_to(2, |k| *k == CommandKind::Retreat);
    assert_eq!(cmd.len(), 1);
    if cmd[0].op == imc_ros2::formation::request::PlanOp::Start {
        // Not on along the master's track: at least 60 degrees off it.
        let course = bearing(behind, tc2[0].4);
        assert!(angle_between(course, 0.0) >= 1.0, "{course}");
    }

    // Head on: B 12 m north of the master, coming south at 1 m/s.
    let mut m = load("slave_b_falls_behind.yaml");
    m.team[1].east = 40.0;
    let mut r = Rig::started(m);
    r.t += 0.2;
    nav(&mut r, 0, mp, 1.0, 0.0);
    nav(&mut r, 1, far, 1.0, 0.0);
    let b = destination(mp, 0.0, 12.0);
    nav(&mut r, 2, b, 1.0, std::f64::consts::PI);
    r.c.tick(r.t);
    r.drain();
    let tc2 = tc2_events(&r);
    assert_eq!(tc2.len(), 1);
    let cmd = r.commands_to(2, |k| *k == CommandKind::Retreat);
    assert!(
        cmd[0].arg.is_some(),
        "a Goto, not a brake, when meeting head on"
    );
    // It turns off the master's track (not straight on, not straight back).
    let course = bearing(b, tc2[0].4);
    assert!(
        angle_between(course, std::f64::consts::PI) > 0.3,
        "{course}"
    );
}

#[test]
fn a_predicted_conflict_is_acted_on_before_d_min_and_never_sends_the_yielder_closer() {
    let mut m = load("slave_b_falls_behind.yaml");
    m.method.prediction_horizon = 10.0;
    let mut r = Rig::started(m);
    let mp = r.on_path(0, 50.0, 0.0);
    let a = destination(mp, std::f64::consts::FRAC_PI_2, 9.0);
    let b = r.on_path(2, 50.0, 0.0);
    r.t += 0.2;
    nav(&mut r, 0, mp, 0.0, 0.0);
    nav(&mut r, 1, a, 1.0, -std::f64::consts::FRAC_PI_2);
    nav(&mut r, 2, b, 1.0, 0.0);
    r.c.tick(r.t);
    r.drain();
    let tc2 = tc2_events(&r);
    assert_eq!(tc2.len(), 1);
    assert!(tc2[0].3, "predicted");
    let cmd = r.commands_to(1, |k| *k == CommandKind::Retreat);
    if cmd[0].arg.is_some() {
        assert!(
            angle_between(bearing(a, tc2[0].4), bearing(mp, a)) < std::f64::consts::FRAC_PI_2,
            "the escape course opens the distance"
        );
    }
}

#[test]
fn a_running_manoeuvre_is_not_re_sent_every_tick() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    let mp = r.on_path(0, 50.0, 0.0);
    let b = r.on_path(2, 50.0, 0.0);
    for _ in 0..100 {
        r.step(0.2, &[Some(mp), Some(destination(mp, 2.0, 4.0)), Some(b)]);
    }
    let n = r.commands_to(1, |k| *k == CommandKind::Retreat).len();
    assert!((1..=1 + 20 / 2).contains(&n), "at most one every 2 s: {n}");
    assert_eq!(tc2_events(&r).len(), 1, "one conflict, one event");
}

#[test]
fn speed_sync_never_re_sends_a_plan_to_a_member_in_avoidance() {
    let mut m = load("slave_b_falls_behind.yaml");
    m.method.kind = imc_ros2::formation::mission::Method::SpeedSync;
    let mut r = Rig::started(m);
    let b = r.on_path(2, 20.0, 0.0); // B far behind: speed sync wants it faster
    for k in 0..100 {
        let s = 50.0 + 0.2 * f64::from(k);
        let mp = r.on_path(0, s, 0.0);
        r.step(0.2, &[Some(mp), Some(destination(mp, 2.0, 4.0)), Some(b)]);
    }
    assert_eq!(tc2_events(&r).len(), 1);
    let after_tc2: Vec<_> = r
        .commands
        .iter()
        .skip_while(|c| c.kind != CommandKind::Retreat)
        .filter(|c| c.member == 1 && matches!(c.kind, CommandKind::SpeedChange { .. }))
        .collect();
    assert!(after_tc2.is_empty(), "{after_tc2:?}");
}

#[test]
fn a_closer_actual_threat_re_pairs_a_busy_member() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    let mp = r.on_path(0, 50.0, 0.0);
    let a = destination(mp, 2.0, 3.0);
    let b = r.on_path(2, 50.0, 0.0);
    r.step(0.2, &[Some(mp), Some(a), Some(b)]); // (master, A)
    r.clear();
    r.step(0.2, &[Some(mp), Some(a), Some(destination(a, 0.3, 2.0))]); // B 2 m from A
    assert_eq!(
        r.count(|k| matches!(
            k,
            EventKind::Tc2Violated {
                holder: 1,
                yielder: 2,
                ..
            }
        )),
        1
    );
}

#[test]
fn slave_slave_pair_the_later_slave_yields() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    let mp = r.on_path(0, 50.0, 0.0);
    let a = r.on_path(1, 50.0, 0.0);
    let b = destination(a, -1.5, 4.0);
    r.step(0.2, &[Some(mp), Some(a), Some(b)]);
    assert_eq!(
        r.count(|k| matches!(
            k,
            EventKind::Tc2Violated {
                holder: 1,
                yielder: 2,
                ..
            }
        )),
        1
    );
}

#[test]
fn prediction_acts_on_the_closest_point_of_approach() {
    // (prediction_horizon, tc2_guard_time, conflicts): the guard look-ahead always
    // applies unless set to 0.
    for (horizon, guard, expected) in [(0.0, 0.0, 0), (10.0, 0.0, 1), (0.0, 8.0, 1)] {
        let mut m = load("slave_b_falls_behind.yaml");
        m.method.prediction_horizon = horizon;
        m.method.tc2_guard_time = guard;
        let mut r = Rig::started(m);
        let mp = r.on_path(0, 50.0, 0.0);
        let a = destination(mp, std::f64::consts::FRAC_PI_2, 8.0); // 8 m east
        let b = r.on_path(2, 50.0, 0.0);
        r.t += 0.2;
        r.c.handle_input(
            Input::Navigation {
                member: 0,
                position: mp,
                speed: 0.0,
                course: 0.0,
                psi: 0.0,
                u: 0.0,
            },
            r.t,
        );
        // A heads west at 1 m/s: CPA 0 m in 8 s.
        r.c.handle_input(
            Input::Navigation {
                member: 1,
                position: a,
                speed: 1.0,
                course: -std::f64::consts::FRAC_PI_2,
                psi: -std::f64::consts::FRAC_PI_2,
                u: 1.0,
            },
            r.t,
        );
        r.c.handle_input(
            Input::Navigation {
                member: 2,
                position: b,
                speed: 1.0,
                course: 0.0,
                psi: 0.0,
                u: 1.0,
            },
            r.t,
        );
        r.c.tick(r.t);
        r.drain();
        assert_eq!(
            r.count(|k| matches!(
                k,
                EventKind::Tc2Violated {
                    predicted: true,
                    ..
                }
            )),
            expected,
            "horizon {horizon}, guard {guard}"
        );
    }
}

#[test]
fn tc2_pairs_with_a_detached_member_are_ignored() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.c.detach(2, r.t).unwrap();
    let mp = r.on_path(0, 50.0, 0.0);
    let a = r.on_path(1, 50.0, 0.0);
    r.step(0.2, &[Some(mp), Some(a), Some(destination(a, 0.0, 1.0))]);
    assert_eq!(r.count(|k| matches!(k, EventKind::Tc2Violated { .. })), 0);
}
