//! `Controller::poll_timeout`: a caller that ticks only at the controller's deadlines
//! (no loop-rate polling between observations) sees every timer act at its time.
#![allow(clippy::unwrap_used)]

mod formation_common;
use formation_common::*;

use imc_ros2::formation::controller::{EventKind, Fault, Phase};

/// Ticks at `poll_timeout` (only) until `until` holds for the events seen, at most
/// `max_ticks` times; the time of the tick that saw it.
fn tick_at_deadlines(r: &mut Rig, max_ticks: usize, until: impl Fn(&EventKind) -> bool) -> f64 {
    for _ in 0..max_ticks {
        let t = r.c.poll_timeout().expect("a timer runs");
        assert!(t > r.t, "deadline {t} not after the last tick {}", r.t);
        r.t = t;
        r.c.tick(t);
        r.drain();
        if r.count(&until) > 0 {
            return t;
        }
    }
    panic!("not seen within {max_ticks} deadline ticks: {:?}", r.events);
}

#[test]
fn no_timer_no_deadline() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[10.0, 10.0, 10.0]);
    assert_eq!(r.c.poll_timeout(), None, "{:?}", r.c.status());
}

#[test]
fn a_lost_link_faults_at_the_link_timeout() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[10.0, 10.0, 10.0]);
    let timeout = r.c.mission().constraints.link_timeout;
    let lost_at = r.t;
    r.link(1, false);
    let deadline = r.c.poll_timeout().unwrap();
    assert!((deadline - (lost_at + timeout)).abs() < 1e-9, "{deadline}");
    // Just before: nothing; the deadline does not move.
    r.c.tick(deadline - 0.01);
    r.drain();
    assert!(r.c.status().members[1].active);
    assert_eq!(r.c.poll_timeout(), Some(deadline));
    let t = tick_at_deadlines(&mut r, 1, |k| {
        *k == EventKind::MemberFault {
            member: 1,
            fault: Fault::LinkLost,
        }
    });
    assert_eq!(t, deadline);
    assert!(!r.c.status().members[1].active);
}

#[test]
fn the_master_wait_ends_at_its_limit() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[50.0, 50.0, 40.0]);
    let since = r.t;
    let max_wait = r.c.mission().constraints.master_wait_max;
    r.clear();
    // Not before the limit ...
    r.c.tick(since + max_wait - 0.01);
    r.drain();
    assert_eq!(
        r.count(|k| matches!(k, EventKind::MasterWaitTimeout { .. })),
        0
    );
    // ... and at it, with a handful of deadline ticks instead of 150 loop ticks.
    let t = tick_at_deadlines(&mut r, 5, |k| {
        *k == EventKind::MasterWaitTimeout { slave: 2 }
    });
    assert!(
        (t - (since + max_wait)).abs() < 1e-9,
        "{t} vs {}",
        since + max_wait
    );
}

#[test]
fn an_aborted_mission_has_no_deadline() {
    let mut r = Rig::started(load("slave_b_falls_behind.yaml"));
    r.step_along(0.2, &[10.0, 10.0, 10.0]);
    r.link(1, false);
    assert!(r.c.poll_timeout().is_some());
    r.c.abort(r.t + 1.0).unwrap();
    assert_eq!(r.c.phase(), Phase::Aborted);
    assert_eq!(r.c.poll_timeout(), None);
}
