//! The pure vehicle model on a virtual clock: turning radius, acceptance, drift,
//! coasting, speed limits, reference reset.
#![allow(clippy::unwrap_used)]

use imc_ros2::geo::{Ned, Wgs84, displace, displacement};
use imc_ros2::sim::model::{Guidance, ModelParams, VehicleModel};

fn start() -> Wgs84 {
    Wgs84::from_degrees(41.185, -8.7062, 0.0)
}

fn offset(n: f64, e: f64) -> Wgs84 {
    displace(
        start(),
        Ned {
            north: n,
            east: e,
            down: 0.0,
        },
    )
}

/// Runs until `done` or `max_s`, returns elapsed time.
fn run_until(
    m: &mut VehicleModel,
    dt: f64,
    max_s: f64,
    mut done: impl FnMut(&VehicleModel) -> bool,
) -> f64 {
    let mut t = 0.0;
    while t < max_s && !done(m) {
        m.step(dt);
        t += dt;
    }
    t
}

#[test]
fn goto_arrives_within_acceptance_radius_at_about_commanded_speed() {
    let mut m = VehicleModel::new(ModelParams::default(), start(), 0.0);
    let target = offset(300.0, 100.0);
    m.set_command(Guidance::Goto {
        target,
        speed_mps: 1.5,
    });
    let t = run_until(&mut m, 0.05, 2000.0, |m| m.arrived());
    assert!(m.arrived(), "not arrived after {t} s");
    let miss = displacement(m.state().position, target).horizontal_norm();
    // DUNE-like early arrival: about 5 s before the target at cruise speed.
    let early = m.params().arrival_time_s * m.state().u_mps;
    assert!(
        miss <= early + 0.1 && miss > early - 1.0,
        "arrived {miss} m from the target, expected ~{early}"
    );
    let straight = 300f64.hypot(100.0) - early;
    // Straight line at 1.5 m/s plus a turn and the speed ramp: not faster, not much slower.
    assert!(
        t > straight / 1.5 * 0.95 && t < straight / 1.5 * 1.3,
        "took {t} s"
    );
}

#[test]
fn turning_radius_is_lauv_like() {
    let mut m = VehicleModel::new(ModelParams::default(), start(), 0.0);
    // Get up to speed heading north, then ask for a point far behind.
    m.set_command(Guidance::Goto {
        target: offset(10_000.0, 0.0),
        speed_mps: 1.5,
    });
    run_until(&mut m, 0.05, 60.0, |_| false);
    let base = m.state().ned;
    m.set_command(Guidance::Goto {
        target: offset(-2000.0, 0.0),
        speed_mps: 1.5,
    });
    let mut max_lateral: f64 = 0.0;
    run_until(&mut m, 0.05, 200.0, |m| {
        max_lateral = max_lateral.max((m.state().ned.east - base.east).abs());
        false
    });
    eprintln!("U-turn lateral excursion {max_lateral:.1} m");
    // A U-turn moves the vehicle sideways by about one turning diameter.
    assert!(
        (16.0..=45.0).contains(&max_lateral),
        "U-turn diameter {max_lateral} m"
    );
    // And it ends up going south on the leg.
    let s = m.state();
    assert!(s.vx_mps < -1.3, "vx {}", s.vx_mps);
    assert!(
        (s.ned.east - base.east).abs() < 3.0,
        "cross-track {}",
        s.ned.east - base.east
    );
}

#[test]
fn idle_vehicle_coasts_to_rest_and_drifts_with_the_current() {
    let p = ModelParams {
        current_east_mps: 0.2,
        ..ModelParams::default()
    };
    let mut m = VehicleModel::new(p, start(), 0.0);
    m.set_command(Guidance::Goto {
        target: offset(1000.0, 0.0),
        speed_mps: 2.0,
    });
    run_until(&mut m, 0.05, 30.0, |_| false);
    let u_moving = m.state().u_mps;
    assert!(u_moving > 1.9, "u {u_moving}");
    m.set_command(Guidance::Idle);
    m.step(1.0);
    let u1 = m.state().u_mps;
    assert!(
        u1 < u_moving && u1 > 0.5,
        "coasting, not stopping dead: {u1}"
    );
    run_until(&mut m, 0.05, 120.0, |_| false);
    assert!(m.state().u_mps < 0.01);
    let before = m.state().position;
    run_until(&mut m, 0.1, 100.0, |_| false);
    let d = displacement(before, m.state().position);
    assert!(
        (d.east - 20.0).abs() < 0.5,
        "drifted east {} m in 100 s",
        d.east
    );
    assert!(d.north.abs() < 0.5, "drifted north {} m", d.north);
    assert!((m.state().vy_mps - 0.2).abs() < 1e-9);
}

#[test]
fn speed_commands_are_clamped_to_the_lauv_limits() {
    let mut m = VehicleModel::new(ModelParams::default(), start(), 0.0);
    m.set_command(Guidance::Goto {
        target: offset(5000.0, 0.0),
        speed_mps: 5.0,
    });
    run_until(&mut m, 0.05, 40.0, |_| false);
    let u = m.state().u_mps;
    assert!(u <= 2.0 + 1e-9 && u > 1.95, "u {u}");
    m.set_command(Guidance::Goto {
        target: offset(5000.0, 0.0),
        speed_mps: 0.1,
    });
    run_until(&mut m, 0.05, 60.0, |_| false);
    let u = m.state().u_mps;
    assert!((u - 0.5).abs() < 0.01, "u {u}");
    m.set_speed_factor(0.5);
    run_until(&mut m, 0.05, 60.0, |_| false);
    assert!((m.state().u_mps - 0.25).abs() < 0.01);
}

#[test]
fn reference_moves_past_1000_m_and_position_stays_continuous() {
    let mut m = VehicleModel::new(ModelParams::default(), start(), 0.0);
    let target = offset(1500.0, 0.0);
    m.set_command(Guidance::Goto {
        target,
        speed_mps: 2.0,
    });
    let mut rebased = false;
    let mut last = m.state().position;
    run_until(&mut m, 0.1, 2000.0, |m| {
        let s = m.state();
        assert!(s.ned.north.hypot(s.ned.east) <= 1000.0 + 1.0);
        let jump = displacement(last, s.position).horizontal_norm();
        assert!(jump < 0.5, "position jumped {jump} m");
        last = s.position;
        if s.reference != start() {
            rebased = true;
        }
        m.arrived()
    });
    assert!(rebased, "reference never moved");
    assert!(m.arrived());
    let miss = displacement(m.state().position, target).horizontal_norm();
    let early = m.params().arrival_time_s * m.state().u_mps;
    assert!(miss < early + 0.5, "miss {miss}");
}

#[test]
fn without_early_arrival_the_acceptance_radius_decides() {
    let p = ModelParams {
        arrival_time_s: 0.0,
        ..ModelParams::default()
    };
    let mut m = VehicleModel::new(p, start(), 2.0);
    let target = offset(-120.0, 60.0);
    m.set_command(Guidance::Goto {
        target,
        speed_mps: 1.2,
    });
    run_until(&mut m, 0.05, 600.0, |m| m.arrived());
    assert!(m.arrived());
    let miss = displacement(m.state().position, target).horizontal_norm();
    assert!(
        miss <= p.acceptance_radius_m + 0.1 && miss > p.acceptance_radius_m - 1.0,
        "miss {miss}"
    );
}

#[test]
fn station_keeping_holds_the_radius_against_a_current() {
    let p = ModelParams {
        current_north_mps: 0.1,
        ..ModelParams::default()
    };
    let mut m = VehicleModel::new(p, start(), 0.0);
    let center = offset(-100.0, 50.0);
    m.set_command(Guidance::StationKeeping {
        center,
        radius_m: 15.0,
        speed_mps: 1.2,
    });
    run_until(&mut m, 0.05, 600.0, |m| m.arrived());
    assert!(m.arrived());
    let mut worst: f64 = 0.0;
    run_until(&mut m, 0.05, 900.0, |m| {
        worst = worst.max(displacement(center, m.state().position).horizontal_norm());
        false
    });
    assert!(worst < 15.0 + 5.0, "left the station by {worst} m");
}

#[test]
fn loiter_circles_at_the_radius() {
    let mut m = VehicleModel::new(ModelParams::default(), start(), 0.0);
    let center = offset(200.0, 0.0);
    m.set_command(Guidance::Loiter {
        center,
        radius_m: 40.0,
        speed_mps: 1.5,
        clockwise: true,
    });
    run_until(&mut m, 0.05, 600.0, |m| m.arrived());
    assert!(m.arrived());
    run_until(&mut m, 0.05, 60.0, |_| false);
    let (mut lo, mut hi) = (f64::MAX, 0.0f64);
    let mut heading_sum = 0.0;
    let mut prev = m.state().heading_rad;
    run_until(&mut m, 0.05, 400.0, |m| {
        let d = displacement(center, m.state().position).horizontal_norm();
        lo = lo.min(d);
        hi = hi.max(d);
        let h = m.state().heading_rad;
        heading_sum += imc_ros2::sim::model::wrap_angle(h - prev);
        prev = h;
        false
    });
    assert!(lo > 34.0 && hi < 46.0, "radius between {lo} and {hi}");
    // Clockwise = heading increases.
    assert!(heading_sum > 6.0, "turned {heading_sum} rad");
}

#[test]
fn result_barely_depends_on_the_step_size() {
    let mk = || {
        let mut m = VehicleModel::new(ModelParams::default(), start(), 1.0);
        m.set_command(Guidance::Goto {
            target: offset(150.0, -80.0),
            speed_mps: 1.2,
        });
        m
    };
    let mut a = mk();
    let mut b = mk();
    for _ in 0..1200 {
        a.step(0.05);
    }
    for _ in 0..60 {
        b.step(1.0);
    }
    let d = displacement(a.state().position, b.state().position).horizontal_norm();
    assert!(d < 0.5, "1 s steps differ from 0.05 s steps by {d} m");
    // Garbage dt does nothing.
    let before = b.state();
    b.step(f64::NAN);
    b.step(-1.0);
    assert_eq!(before, b.state());
}

/// DUNE's StationKeep (helper E's reading of DUNE's source): moving to the
/// centre the propeller stops once inside the radius and within 5 s of it at
/// the current speed, so the vehicle coasts onto the station and parks there; a
/// radius of a few metres does not make it loop around the centre.
#[test]
fn station_keeping_parks_a_cruising_dune_lauv_inside_a_small_radius() {
    let mut m = VehicleModel::new(ModelParams::dune(), start(), 0.0);
    m.set_command(Guidance::Goto {
        target: offset(500.0, 0.0),
        speed_mps: 1.0,
    });
    run_until(&mut m, 0.05, 60.0, |_| false);
    assert!(m.state().u_mps > 1.0, "cruising first");
    let centre = offset(displacement(start(), m.state().position).north + 15.0, 0.0);
    let radius = 4.0;
    m.set_command(Guidance::StationKeeping {
        center: centre,
        radius_m: radius,
        speed_mps: 1.0,
    });
    let mut entered = false;
    let mut worst_after: f64 = 0.0;
    let mut t = 0.0;
    while t < 90.0 {
        m.step(0.05);
        t += 0.05;
        let d = displacement(centre, m.state().position).horizontal_norm();
        entered |= d <= radius;
        if entered {
            worst_after = worst_after.max(d);
        }
    }
    assert!(entered, "never reached the station");
    assert!(
        worst_after <= radius + 0.2,
        "left its {radius} m station after reaching it: {worst_after:.1} m"
    );
    assert!(m.state().u_mps < 0.2, "parked, u = {}", m.state().u_mps);
}
