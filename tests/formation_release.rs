//! The start in formation (issue 12 item 2): with `release: formation` the team
//! is ready only when the formation is within `release_fraction * epsilon` at
//! the lead-in points, whatever the vehicles report about their prepare plans;
//! the hold is a StationKeeping whose radius follows the band.
#![allow(clippy::unwrap_used)]

mod formation_common;
use formation_common::*;

use imc_ros2::formation::Controller;
use imc_ros2::formation::controller::{EventKind, Input, Phase};
use imc_ros2::formation::mission::Release;
use imc_ros2::formation::request::{CommandKind, FormationManeuver};
use imc_ros2::geo::{Wgs84, destination, haversine_distance};
use std::f64::consts::PI;

struct Prep {
    c: Controller,
    t: f64,
    events: Vec<EventKind>,
}

impl Prep {
    fn new(release: Release) -> Prep {
        let mut m = load("slave_b_falls_behind.yaml");
        m.method.release = release;
        let mut c = Controller::new(m, 0.0).unwrap();
        while c.poll_command().is_some() {}
        c.prepare(1.0).unwrap();
        Prep {
            c,
            t: 1.0,
            events: Vec::new(),
        }
    }

    /// Every member at `pos[i]`, each reporting its prepare plan finished (what
    /// the thesis's release counts as arrival), then a tick.
    fn step(&mut self, pos: &[Wgs84]) {
        self.t += 0.5;
        while self.c.poll_command().is_some() {}
        for (id, p) in pos.iter().enumerate() {
            self.c.handle_input(
                Input::Navigation {
                    member: id,
                    position: *p,
                    speed: 0.0,
                    course: 0.0,
                    psi: 0.0,
                    u: 0.0,
                },
                self.t,
            );
            let plan_id = format!(
                "{}_{}_prepare",
                self.c.mission().name,
                self.c.member_name(id).unwrap()
            );
            self.c.handle_input(plan_completed(id, &plan_id), self.t);
        }
        self.c.tick(self.t);
        while let Some(e) = self.c.poll_event() {
            self.events.push(e.kind);
        }
    }

    fn lead_ins(&self) -> Vec<Wgs84> {
        self.c
            .team_plan()
            .members
            .iter()
            .map(|m| m.lead_in)
            .collect()
    }
}

/// The master 2.5 m south of its X, slave B 2.5 m north of its own: both inside
/// their 3 m hold circles, B 5 m out of place (more than 0.5 epsilon).
fn split(x: &[Wgs84], eps: f64) -> (Wgs84, Wgs84) {
    assert!(5.0 > 0.5 * eps && 5.0 < eps, "epsilon {eps}");
    (destination(x[0], PI, 2.5), destination(x[2], 0.0, 2.5))
}

#[test]
fn prepare_plan_holds_at_the_lead_in_point_with_a_radius_from_epsilon() {
    let mut m = load("slave_b_falls_behind.yaml");
    m.method.release = Release::Formation;
    let mut c = Controller::new(m, 0.0).unwrap();
    while c.poll_command().is_some() {}
    c.prepare(1.0).unwrap();
    let eps = c.team_plan().members[1].epsilon;
    let cmds: Vec<_> = std::iter::from_fn(|| c.poll_command()).collect();
    assert_eq!(cmds.len(), 3);
    for cmd in cmds {
        assert_eq!(cmd.kind, CommandKind::Prepare);
        let spec = cmd.arg.unwrap();
        let x = c.team_plan().members[cmd.member].lead_in;
        let a = c.team_plan().members[cmd.member].path.waypoints()[0];
        match spec.maneuvers.as_slice() {
            [
                (
                    _,
                    FormationManeuver::Goto {
                        target: approach, ..
                    },
                ),
                (_, FormationManeuver::Goto { target, .. }),
                (
                    _,
                    FormationManeuver::StationKeeping {
                        center,
                        radius,
                        duration,
                        ..
                    },
                ),
            ] => {
                assert_eq!(*target, x);
                assert_eq!(*center, x);
                // The approach is behind X on the first leg's line: X is reached
                // heading along the leg.
                let (d_ax, d_px, d_pa) = (
                    haversine_distance(a, x),
                    haversine_distance(*approach, x),
                    haversine_distance(*approach, a),
                );
                assert!(d_px >= 15.0, "{d_px}");
                assert!((d_pa - (d_px + d_ax)).abs() < 0.1, "P, X, A in line");
                assert_eq!(*duration, 0, "held until released");
                // 0.5 epsilon (5.7 m here: 2.8 m) floored at 3 m, far below the
                // old fixed 10 m.
                assert!(
                    *radius >= 3.0 && *radius <= (0.5 * eps).max(3.0) + 1e-9,
                    "{radius}"
                );
            }
            other => panic!("expected Goto P, Goto X, StationKeeping at X, got {other:?}"),
        }
    }
}

#[test]
fn release_waits_for_the_formation_not_for_the_arrivals() {
    let mut p = Prep::new(Release::Formation);
    let x = p.lead_ins();
    let eps = p.c.team_plan().members[2].epsilon;
    // Everyone reports its prepare plan done and holds within its hold circle
    // (3 m), but the master sits 2.5 m south of its X and slave B 2.5 m north of
    // its own: B is 5 m (0.88 epsilon) from where it should be relative to the
    // master, out of the release band (0.5 epsilon).
    let (m_off, b_off) = split(&x, eps);
    let pos = [m_off, destination(x[1], PI, 2.5), b_off];
    for _ in 0..20 {
        p.step(&pos);
    }
    assert_eq!(
        p.c.phase(),
        Phase::Preparing,
        "released with a slave 0.9 epsilon out of place: {:?}",
        p.events
    );
    assert!(
        p.events
            .iter()
            .all(|e| !matches!(e, EventKind::Released { .. }))
    );
    // B drifts to 0.3 epsilon from its place: ready, the worst error reported.
    let b_in = destination(x[2], PI, 2.5 - 0.3 * eps);
    p.step(&[m_off, destination(x[1], PI, 2.5), b_in]);
    assert_eq!(p.c.phase(), Phase::Ready);
    let released: Vec<_> = p
        .events
        .iter()
        .filter_map(|e| match e {
            EventKind::Released { worst, timed_out } => Some((*worst, *timed_out)),
            _ => None,
        })
        .collect();
    assert_eq!(released.len(), 1);
    assert!(!released[0].1);
    assert!((released[0].0 - 0.3).abs() < 0.05, "{released:?}");
}

#[test]
fn the_thesis_release_counts_arrivals_only() {
    // The same picture with release: arrived is ready at once: what the DUNE runs
    // of issue 12 did (slaves 8 m out of place at START, epsilon 6 m).
    let mut p = Prep::new(Release::Arrived);
    let x = p.lead_ins();
    let eps = p.c.team_plan().members[2].epsilon;
    let (m_off, b_off) = split(&x, eps);
    p.step(&[m_off, x[1], b_off]);
    assert_eq!(p.c.phase(), Phase::Ready);
}

#[test]
fn release_timeout_readies_the_team_and_says_so() {
    let mut m = load("slave_b_falls_behind.yaml");
    m.method.release = Release::Formation;
    m.method.release_timeout = 5.0;
    let mut p = Prep {
        c: Controller::new(m, 0.0).unwrap(),
        t: 1.0,
        events: Vec::new(),
    };
    while p.c.poll_command().is_some() {}
    p.c.prepare(1.0).unwrap();
    let x = p.lead_ins();
    let eps = p.c.team_plan().members[2].epsilon;
    let (m_off, b_off) = split(&x, eps);
    for _ in 0..8 {
        p.step(&[m_off, x[1], b_off]);
    }
    assert_eq!(
        p.c.phase(),
        Phase::Preparing,
        "5 s not yet passed: {:?}",
        p.events
    );
    for _ in 0..4 {
        p.step(&[m_off, x[1], b_off]);
    }
    assert_eq!(p.c.phase(), Phase::Ready);
    assert!(p.events.iter().any(|e| matches!(
        e,
        EventKind::Released {
            timed_out: true,
            ..
        }
    )));
}

#[test]
fn a_member_far_from_its_lead_in_point_has_not_arrived() {
    let mut p = Prep::new(Release::Formation);
    let x = p.lead_ins();
    // The whole team in perfect formation but 30 m north of the lead-in points.
    let moved: Vec<_> = x.iter().map(|&w| destination(w, 0.0, 30.0)).collect();
    for _ in 0..5 {
        p.step(&moved);
    }
    assert_eq!(p.c.phase(), Phase::Preparing);
    assert!(
        p.events
            .iter()
            .all(|e| !matches!(e, EventKind::Arrived { .. }))
    );
}
