//! Progress through a corner (issue 12 item 3): a vehicle cutting a 90 degree
//! corner on a 10 m arc moves its progress smoothly with `progress_source:
//! continuous`, where the closest point of the path (`geometric`) jumps by
//! several metres in one step when the closest leg changes; two vehicles on
//! their displaced paths at the same place of the turn have the same progress.
#![allow(clippy::unwrap_used)]

mod formation_common;
use formation_common::*;

use imc_ros2::formation::mission::{Mission, ProgressSource};
use imc_ros2::geo::{Wgs84, destination, haversine_distance};
use std::f64::consts::FRAC_PI_2;

fn l_mission(source: ProgressSource) -> Mission {
    let mut m = load("field/l_two.yaml");
    m.method.progress_source = source;
    m
}

/// A track along `path` (north then east) that cuts the corner on a circle of
/// radius `r` tangent to both legs, one point every `step` metres.
fn cut_corner(a: Wgs84, corner: Wgs84, end: Wgs84, r: f64, step: f64) -> Vec<Wgs84> {
    let mut out = Vec::new();
    let leg0 = haversine_distance(a, corner);
    let mut s = 0.0;
    while s < leg0 - r {
        out.push(destination(a, 0.0, s));
        s += step;
    }
    let t0 = destination(a, 0.0, leg0 - r);
    let centre = destination(t0, FRAC_PI_2, r);
    let n = ((FRAC_PI_2 * r) / step).ceil() as usize;
    for k in 0..=n {
        let phi = FRAC_PI_2 * k as f64 / n as f64;
        out.push(destination(centre, (-phi.cos()).atan2(phi.sin()), r));
    }
    let t1 = destination(corner, FRAC_PI_2, r);
    let leg1 = haversine_distance(corner, end);
    let mut s = step;
    while s < leg1 - r {
        out.push(destination(t1, FRAC_PI_2, s));
        s += step;
    }
    out
}

/// Largest progress step (metres of path) of the master flying the track, the
/// slave flying the same track displaced onto its own path.
fn largest_step(source: ProgressSource) -> (f64, Vec<(f64, f64)>) {
    let mut r = Rig::started(l_mission(source));
    let wm = r.c.member_path(0).unwrap().waypoints().to_vec();
    let ws = r.c.member_path(1).unwrap().waypoints().to_vec();
    let len = r.c.member_path(0).unwrap().length();
    let tm = cut_corner(wm[0], wm[1], wm[2], 10.0, 0.5);
    let ts = cut_corner(ws[0], ws[1], ws[2], 10.0, 0.5);
    let mut last: Option<f64> = None;
    let mut worst: f64 = 0.0;
    let mut pairs = Vec::new();
    for (pm, ps) in tm.iter().zip(&ts) {
        r.step(0.5, &[Some(*pm), Some(*ps)]);
        let st = r.c.status();
        let p = st.members[0].progress / 100.0 * len;
        if let Some(l) = last {
            worst = worst.max((p - l).abs());
        }
        last = Some(p);
        pairs.push((st.members[0].progress, st.members[1].progress));
    }
    (worst, pairs)
}

#[test]
fn continuous_progress_does_not_jump_where_the_closest_leg_changes() {
    let (cont, pairs) = largest_step(ProgressSource::Continuous);
    let (geom, _) = largest_step(ProgressSource::Geometric);
    eprintln!("largest step over 0.5 m of track: continuous {cont:.2} m, geometric {geom:.2} m");
    // 0.5 m of track: at most ~0.7 m of path anywhere on the arc.
    assert!(cont < 1.0, "continuous progress stepped {cont:.2} m");
    // The closest point jumps by ~2 x 2.9 m at the middle of the arc.
    assert!(geom > 4.0, "geometric progress stepped only {geom:.2} m");
    // Master and slave fly congruent tracks on displaced paths: same progress.
    for (m, s) in pairs {
        assert!((m - s).abs() < 0.2, "master {m:.2} % vs slave {s:.2} %");
    }
}
