//! Vehicle profiles: the realistic preset is seeded (same seed, same vehicle), its
//! imperfections show (speed bias, slower start, current, a heavy vehicle turns
//! wider), and the ideal model stays the default.
#![allow(clippy::unwrap_used)]

mod sim_support;

use imc_ros2::geo::displacement;
use imc_ros2::imc::Message;
use imc_ros2::imc::PlanControlOp;
use imc_ros2::sim::engine::{SimVehicle, SimVehicleConfig};
use imc_ros2::sim::model::ModelParams;
use imc_ros2::sim::profile::{Realism, VehicleProfile};
use sim_support::*;

const T0: f64 = 1_700_000_000.0;

/// Flies an L (100 m north, then 60 m east) at 1.5 m/s for 120 s; returns the
/// (t, north, east) track relative to the start, every second.
fn fly(profile: &VehicleProfile) -> Vec<(f64, f64, f64)> {
    let o = origin();
    let mut cfg = SimVehicleConfig::new("lauv", VEHICLE, o).with_profile(profile);
    cfg.boot_time_s = 0.0;
    let mut v = SimVehicle::new(cfg);
    v.step(T0);
    let spec = goto_plan("l", &[offset(o, 100.0, 0.0), offset(o, 100.0, 60.0)], 1.5);
    let req = request(
        PlanControlOp::START,
        1,
        "l",
        Some(Message::PlanSpecification(spec)),
    );
    v.handle_packet(&packet_to(VEHICLE, req, T0), T0);
    let mut out = Vec::new();
    let mut t = 0.0;
    while t < 120.0 {
        t += 0.1;
        v.step(T0 + t);
        v.drain_outputs();
        if (t * 10.0).round() as i64 % 10 == 0 {
            let d = displacement(o, v.state().position);
            out.push((t, d.north, d.east));
        }
    }
    out
}

fn realistic(seed: u64) -> VehicleProfile {
    VehicleProfile::Realistic(Realism::new(seed, 42))
}

fn at(track: &[(f64, f64, f64)], t: f64) -> (f64, f64) {
    let p = track.iter().find(|x| x.0 >= t - 1e-6).unwrap();
    (p.1, p.2)
}

#[test]
fn the_realistic_preset_is_seeded_per_vehicle() {
    assert_eq!(realistic(3).params(), realistic(3).params());
    assert_eq!(fly(&realistic(3)), fly(&realistic(3)));
    assert_ne!(realistic(3).params(), realistic(4).params());
    assert_ne!(fly(&realistic(3)), fly(&realistic(4)));
    // Ideal stays the default; DUNE's profile is the fitted model.
    assert_eq!(VehicleProfile::default().params(), ModelParams::ideal());
    assert_eq!(VehicleProfile::Dune.params(), ModelParams::dune());
    assert!(VehicleProfile::Dune.disturbances().is_none());
}

#[test]
fn realistic_vehicles_differ_from_dune_in_speed_start_and_drift() {
    let dune = fly(&VehicleProfile::Dune);
    let mut along = Vec::new();
    let mut cross = Vec::new();
    for seed in 0..8 {
        let r = fly(&realistic(seed));
        // Progress along the first leg after 40 s, and drift off it.
        along.push(at(&r, 40.0).0 - at(&dune, 40.0).0);
        cross.push(at(&r, 40.0).1.abs());
    }
    eprintln!("along-track offset vs DUNE at 40 s: {along:.1?}");
    eprintln!("cross-track at 40 s: {cross:.1?}");
    let spread = along.iter().cloned().fold(f64::MIN, f64::max)
        - along.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        spread > 3.0,
        "8 realistic vehicles within {spread:.1} m of each other"
    );
    // Slower starts on average (acceleration factor in [0.6, 1]).
    let mean = along.iter().sum::<f64>() / along.len() as f64;
    assert!(
        mean < 0.0,
        "realistic vehicles not behind DUNE's on average: {mean:.1} m"
    );
    // The current pushes them off the line; guidance brings them back (< 5 m).
    assert!(cross.iter().all(|c| *c < 5.0), "cross-track {cross:?}");
    assert!(
        dune.iter().all(|p| p.2.abs() < 1e-6 || p.0 > 50.0),
        "DUNE's drifts"
    );
}

#[test]
fn a_heavy_vehicle_turns_wider() {
    let light = realistic(5);
    let heavy = match light {
        VehicleProfile::Realistic(r) => VehicleProfile::Realistic(Realism { heavy: true, ..r }),
        _ => unreachable!(),
    };
    // Overshoot past the corner's north line (100 m) while turning east.
    let overshoot =
        |track: &[(f64, f64, f64)]| track.iter().map(|p| p.1 - 100.0).fold(f64::MIN, f64::max);
    let (ol, oh) = (overshoot(&fly(&light)), overshoot(&fly(&heavy)));
    eprintln!("overshoot past the corner: light {ol:.1} m, heavy {oh:.1} m");
    assert!(oh > ol + 3.0, "heavy {oh:.1} m vs light {ol:.1} m");
}
