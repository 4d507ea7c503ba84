//! TC2 collision avoidance (method section 6).
#![allow(clippy::unwrap_used)]

mod formation_common;
use formation_common::*;

use imc_ros2::formation::controller::{Behaviour, EventKind, Input};
use imc_ros2::formation::request::{CommandKind, Maneuver};
use imc_ros2::geo::{bearing, destination, haversine_distance};

#[test]
fn lower_priority_retreats_the_other_holds_overriding_tc1() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml")); // d_min 5
    let mp = r.on_path(0, 50.0, 0.0);
    let a = destination(mp, 2.0, 3.0); // 3 m from the master: TC1 and TC2 violated
    let b = r.on_path(2, 50.0, 0.0);
    r.step(0.2, &[Some(mp), Some(a), Some(b)]);
    let tc2: Vec<_> = r
        .events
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
        .collect();
    assert_eq!(tc2.len(), 1);
    let (holder, yielder, distance, predicted, retreat) = tc2[0];
    assert_eq!((holder, yielder, predicted), (0, 1, false));
    assert!((distance - 3.0).abs() < 0.01);
    // Retreat point on the line from the master through A, at 1.5 d_min from the master.
    assert!((haversine_distance(mp, retreat) - 7.5).abs() < 0.01);
    assert!((bearing(mp, retreat) - bearing(mp, a)).abs() < 1e-6);
    let cmd = r.commands_to(1, |k| *k == CommandKind::Retreat);
    // The Goto aims goto_tolerance (5 m) beyond the retreat point, on the same
    // line, at the highest allowed speed (2 m/s).
    let Maneuver::Goto { target, speed, .. } = cmd[0].arg.as_ref().unwrap().maneuvers[0].1 else {
        panic!("not a Goto")
    };
    assert!((haversine_distance(mp, target) - 12.5).abs() < 0.01);
    assert!((bearing(mp, target) - bearing(mp, a)).abs() < 1e-6);
    assert_eq!(speed, 2.0);
    assert_eq!(r.commands_to(0, is_wait).len(), 1, "the holder holds");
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

    // Apart, but not past the release distance d_min (1 + 0.5 * 0.5) = 6.25 m: hold.
    r.clear();
    let a2 = destination(mp, 2.0, 6.0);
    r.step(0.2, &[Some(mp), Some(a2), Some(b)]);
    assert!(r.commands.is_empty());
    let a3 = destination(mp, 2.0, 6.5);
    r.step(0.2, &[Some(mp), Some(a3), Some(b)]);
    assert_eq!(
        r.count(|k| *k
            == EventKind::Tc2Cleared {
                holder: 0,
                yielder: 1
            }),
        1
    );
    assert_eq!(r.commands_to(0, is_resume).len(), 1);
    assert_eq!(r.commands_to(1, is_resume).len(), 1);
    assert_eq!(r.behaviour(0), Behaviour::PathFollowing);
}

#[test]
fn a_predicted_conflict_never_sends_the_yielder_closer() {
    let mut m = load("slave_b_falls_behind.yaml");
    m.method.prediction_horizon = 10.0;
    let mut r = Rig::started(m);
    let mp = r.on_path(0, 50.0, 0.0);
    let a = destination(mp, std::f64::consts::FRAC_PI_2, 9.0);
    let b = r.on_path(2, 50.0, 0.0);
    r.t += 0.2;
    r.c.handle_input(
        Input::Navigation {
            member: 0,
            position: mp,
            speed: 0.0,
            heading: 0.0,
        },
        r.t,
    );
    r.c.handle_input(
        Input::Navigation {
            member: 1,
            position: a,
            speed: 1.0,
            heading: -std::f64::consts::FRAC_PI_2,
        },
        r.t,
    );
    r.c.handle_input(
        Input::Navigation {
            member: 2,
            position: b,
            speed: 1.0,
            heading: 0.0,
        },
        r.t,
    );
    r.c.tick(r.t);
    r.drain();
    let retreat = r.events.iter().find_map(|e| match e.kind {
        EventKind::Tc2Violated {
            retreat,
            predicted: true,
            ..
        } => Some(retreat),
        _ => None,
    });
    // 9 m apart: the retreat point is 9 + (1.5 - 1) * 5 = 11.5 m away, not 7.5 m.
    assert!((haversine_distance(mp, retreat.unwrap()) - 11.5).abs() < 0.01);
}

#[test]
fn a_retreat_that_ended_too_close_is_sent_again() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    let mp = r.on_path(0, 50.0, 0.0);
    let b = r.on_path(2, 50.0, 0.0);
    r.step(0.2, &[Some(mp), Some(destination(mp, 2.0, 3.0)), Some(b)]);
    let n = r.commands_to(1, |k| *k == CommandKind::Retreat).len();
    assert_eq!(n, 1);
    r.complete_current(1);
    r.step(0.2, &[Some(mp), Some(destination(mp, 2.0, 4.0)), Some(b)]);
    assert_eq!(r.commands_to(1, |k| *k == CommandKind::Retreat).len(), 2);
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
fn seed_like_resume_fraction_releases_just_past_d_min() {
    let mut m = load("slave_b_falls_behind.yaml");
    m.constraints.resume_fraction = 1.0;
    let mut r = Rig::started(m);
    let mp = r.on_path(0, 50.0, 0.0);
    let b = r.on_path(2, 50.0, 0.0);
    r.step(0.2, &[Some(mp), Some(destination(mp, 2.0, 3.0)), Some(b)]);
    r.clear();
    r.step(0.2, &[Some(mp), Some(destination(mp, 2.0, 5.2)), Some(b)]);
    assert_eq!(r.count(|k| matches!(k, EventKind::Tc2Cleared { .. })), 1);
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
    for (horizon, expected) in [(0.0, 0), (10.0, 1)] {
        let mut m = load("slave_b_falls_behind.yaml");
        m.method.prediction_horizon = horizon;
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
                heading: 0.0,
            },
            r.t,
        );
        // A heads west at 1 m/s: CPA 0 m in 8 s.
        r.c.handle_input(
            Input::Navigation {
                member: 1,
                position: a,
                speed: 1.0,
                heading: -std::f64::consts::FRAC_PI_2,
            },
            r.t,
        );
        r.c.handle_input(
            Input::Navigation {
                member: 2,
                position: b,
                speed: 1.0,
                heading: 0.0,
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
            "horizon {horizon}"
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
