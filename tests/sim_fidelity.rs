//! lauv_sim against a real DUNE log (tests/fixtures/dune-lauv-simulator-plan: stock
//! lauv-simulator-1 running a plan of two surface Gotos at 1.2 m/s): the same plan
//! from the same start gives a similar track, timing, statistics and progress.
#![allow(clippy::unwrap_used)]

mod sim_support;

use std::io::Read;

use imc_ros2::geo::{Ned, Wgs84, displace, displacement};
use imc_ros2::imc::{
    EstimatedState, Message, Packet, PlanControlOp, PlanControlStateState, PlanSpecification,
    StreamDecoder,
};
use imc_ros2::sim::engine::{SimVehicle, SimVehicleConfig};
use sim_support::*;

fn dune_log() -> Vec<Packet> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/dune-lauv-simulator-plan/Data.lsf.gz"
    );
    let mut bytes = Vec::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(path).unwrap())
        .read_to_end(&mut bytes)
        .unwrap();
    let mut dec = StreamDecoder::new();
    let mut out = Vec::new();
    for chunk in bytes.chunks(64 * 1024) {
        dec.push(chunk);
        while let Some(p) = dec.next_packet() {
            out.push(p.unwrap());
        }
    }
    eprintln!("{} packets", out.len());
    out
}

fn position(es: &EstimatedState) -> Wgs84 {
    displace(
        Wgs84 {
            lat: es.lat,
            lon: es.lon,
            height: f64::from(es.height),
        },
        Ned {
            north: f64::from(es.x),
            east: f64::from(es.y),
            down: 0.0,
        },
    )
}

struct Run {
    /// (t since start, position)
    track: Vec<(f64, Wgs84)>,
    goto2_at: f64,
    total_s: f64,
    progress_at_goto2: f32,
}

fn dune_run(log: &[Packet]) -> (PlanSpecification, f64, Wgs84, f64, Run) {
    let spec = log
        .iter()
        .find_map(|p| match &p.message {
            Message::PlanSpecification(s) => Some(s.clone()),
            _ => None,
        })
        .unwrap();
    let es: Vec<(f64, EstimatedState)> = log
        .iter()
        .filter_map(|p| match &p.message {
            Message::EstimatedState(e) => Some((p.header.timestamp, e.clone())),
            _ => None,
        })
        .collect();
    let t0 = es[0].0;
    let heading = f64::from(es[0].1.psi);
    let start = position(&es[0].1);
    let goto2 = log
        .iter()
        .find_map(|p| match &p.message {
            Message::PlanControlState(s) if s.man_id == "goto2" => {
                Some((p.header.timestamp - t0, s.plan_progress))
            }
            _ => None,
        })
        .unwrap();
    let total = log
        .iter()
        .find_map(|p| match &p.message {
            Message::PlanControl(pc) => match pc.arg.as_deref() {
                Some(Message::PlanStatistics(st)) => total_of(&st.durations.to_string()),
                _ => None,
            },
            _ => None,
        })
        .unwrap();
    let track = es.iter().map(|(t, e)| (t - t0, position(e))).collect();
    (
        spec,
        t0,
        start,
        heading,
        Run {
            track,
            goto2_at: goto2.0,
            total_s: total,
            progress_at_goto2: goto2.1,
        },
    )
}

fn total_of(durations: &str) -> Option<f64> {
    durations
        .split(',')
        .find_map(|kv| kv.strip_prefix("Total="))
        .and_then(|v| v.parse().ok())
}

fn sim_run(spec: PlanSpecification, t0: f64, start: Wgs84, heading: f64) -> Run {
    let mut cfg = SimVehicleConfig::new("lauv-simulator-1", VEHICLE, start);
    cfg.heading_rad = heading;
    cfg.boot_time_s = 0.0;
    let mut v = SimVehicle::new(cfg);
    v.step(t0 - 0.1);
    let start_req = packet_to(
        VEHICLE,
        request(
            PlanControlOp::START,
            1,
            "probe_plan",
            Some(Message::PlanSpecification(spec)),
        ),
        t0,
    );
    v.handle_packet(&start_req, t0);
    let mut total_s = 0.0;
    for p in v.drain_outputs() {
        if let Message::PlanControl(pc) = &p.message
            && let Some(Message::PlanStatistics(st)) = pc.arg.as_deref()
        {
            total_s = total_of(&st.durations.to_string()).unwrap();
        }
    }
    let mut track = Vec::new();
    let mut goto2_at = f64::NAN;
    let mut progress_at_goto2 = f32::NAN;
    let mut t = 0.0;
    while t < 45.0 {
        t += 0.05;
        v.step(t0 + t);
        track.push((t, v.state().position));
        for p in v.drain_outputs() {
            if let Message::PlanControlState(s) = &p.message
                && s.man_id == "goto2"
                && goto2_at.is_nan()
                && s.state == PlanControlStateState::EXECUTING
            {
                goto2_at = t;
            }
            if let Message::PlanControlState(s) = &p.message
                && s.man_id == "goto2"
                && s.plan_progress >= 0.0
                && progress_at_goto2.is_nan()
            {
                progress_at_goto2 = s.plan_progress;
            }
        }
    }
    Run {
        track,
        goto2_at,
        total_s,
        progress_at_goto2,
    }
}

fn at(track: &[(f64, Wgs84)], t: f64) -> Wgs84 {
    track
        .iter()
        .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
        .unwrap()
        .1
}

#[test]
fn same_plan_same_start_behaves_like_dune() {
    let log = dune_log();
    let (spec, t0, start, heading, dune) = dune_run(&log);
    let sim = sim_run(spec, t0, start, heading);
    eprintln!(
        "goto2 starts: DUNE {:.1} s, sim {:.1} s",
        dune.goto2_at, sim.goto2_at
    );
    eprintln!(
        "PlanStatistics Total: DUNE {:.1} s, sim {:.1} s",
        dune.total_s, sim.total_s
    );
    eprintln!(
        "progress when goto2 starts: DUNE {:.1} %, sim {:.1} %",
        dune.progress_at_goto2, sim.progress_at_goto2
    );
    let mut worst: f64 = 0.0;
    for t in [5.0, 10.0, 20.0, 30.0, 39.0, 44.0] {
        let d = displacement(at(&dune.track, t), at(&sim.track, t)).horizontal_norm();
        eprintln!("t={t:>4} s: sim is {d:.1} m from DUNE");
        worst = worst.max(d);
    }
    // Same time-profile formula and positions: the same estimate.
    assert!(
        (sim.total_s - dune.total_s).abs() < 0.01 * dune.total_s,
        "Total {} vs {}",
        sim.total_s,
        dune.total_s
    );
    // DUNE's simulated LAUV cruises ~15 % above the commanded 1.2 m/s (u 1.36-1.53);
    // lauv_sim holds the commanded speed, so it is a little slower.
    assert!(
        (sim.goto2_at - dune.goto2_at).abs() < 0.2 * dune.goto2_at,
        "goto1 took {} s vs DUNE {} s",
        sim.goto2_at,
        dune.goto2_at
    );
    assert!(
        (sim.progress_at_goto2 - dune.progress_at_goto2).abs() < 10.0,
        "progress {} vs {}",
        sim.progress_at_goto2,
        dune.progress_at_goto2
    );
    assert!(
        worst < 10.0,
        "track differs from DUNE's by up to {worst:.1} m"
    );
}
