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

// ---------------------------------------------------------------------------
// The project's demo mission flown on three of DUNE's simulators
// (tests/fixtures/dune-formation-demo: DUNE's own logs, trimmed to PlanControl,
// PlanControlState, DesiredPath/Speed, VehicleState, PlanDB and EstimatedState at
// 5 Hz; in DUNE's Simulation profile EstimatedState is within 6 cm of the
// simulator's ground truth). Every PlanControl request the vehicle got is replayed
// into a lauv_sim vehicle at the same time, from the same start: the DUNE-fitted
// model (`ModelParams::dune()`) must fly the same track with the same timing; the
// ideal model is shown beside it (and must be clearly worse, or the fit says
// nothing).

use imc_ros2::imc::PlanControlType;
use imc_ros2::sim::model::ModelParams;

struct DuneVehicle {
    imc_id: u16,
    /// (t, position, u) of every EstimatedState.
    track: Vec<(f64, Wgs84, f64)>,
    /// PlanControl requests addressed to the vehicle.
    requests: Vec<Packet>,
    /// (t, plan id, maneuver id) whenever an EXECUTING maneuver starts.
    switches: Vec<(f64, String, String)>,
}

impl DuneVehicle {
    /// The start of maneuver `man` of plan `plan`; panics when it never started.
    fn switch(&self, plan: &str, man: &str) -> &(f64, String, String) {
        self.switches
            .iter()
            .find(|x| x.1 == plan && x.2 == man)
            .unwrap_or_else(|| panic!("{plan}/{man} never started in lauv_sim"))
    }
}

fn demo_log(k: u32) -> DuneVehicle {
    fixture_log("dune-formation-demo", k)
}

/// Vehicle `k` of a DUNE log folder in `tests/fixtures/`.
fn fixture_log(dir: &str, k: u32) -> DuneVehicle {
    let path = format!(
        "{}/tests/fixtures/{dir}/lauv-simulator-{k}.lsf.gz",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut bytes = Vec::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(path).unwrap())
        .read_to_end(&mut bytes)
        .unwrap();
    let mut dec = StreamDecoder::new();
    dec.push(&bytes);
    let mut pkts = Vec::new();
    while let Some(p) = dec.next_packet() {
        pkts.push(p.unwrap());
    }
    let imc_id = pkts
        .iter()
        .find(|p| matches!(p.message, Message::EstimatedState(_)))
        .unwrap()
        .header
        .src;
    let mut v = DuneVehicle {
        imc_id,
        track: Vec::new(),
        requests: Vec::new(),
        switches: Vec::new(),
    };
    let mut last: Option<(String, String)> = None;
    for p in pkts {
        let t = p.header.timestamp;
        match &p.message {
            Message::EstimatedState(e) if p.header.src == imc_id => {
                v.track.push((t, position(e), f64::from(e.u)));
            }
            Message::PlanControl(pc)
                if pc.r#type == PlanControlType::REQUEST && p.header.dst == imc_id =>
            {
                v.requests.push(p.clone());
            }
            Message::PlanControlState(s) if p.header.src == imc_id => {
                let key = (s.plan_id.to_string(), s.man_id.to_string());
                if s.state == PlanControlStateState::EXECUTING && last.as_ref() != Some(&key) {
                    v.switches.push((t, key.0.clone(), key.1.clone()));
                }
                last = (s.state == PlanControlStateState::EXECUTING).then_some(key);
            }
            _ => {}
        }
    }
    v
}

/// The DUNE vehicle's requests replayed into lauv_sim with `params`.
fn replay(d: &DuneVehicle, params: ModelParams) -> DuneVehicle {
    let (t0, start, _) = d.track[0];
    let heading = 0.0; // DUNE's simulator starts heading north (psi 0 in the log).
    let mut cfg = SimVehicleConfig::new("lauv-simulator", d.imc_id, start);
    cfg.heading_rad = heading;
    cfg.boot_time_s = 0.0;
    cfg.model = params;
    let mut v = SimVehicle::new(cfg);
    let end = d.track.last().unwrap().0;
    let mut out = DuneVehicle {
        imc_id: d.imc_id,
        track: Vec::new(),
        requests: Vec::new(),
        switches: Vec::new(),
    };
    let mut next = 0;
    let mut last: Option<(String, String)> = None;
    let mut t = t0;
    v.step(t);
    while t < end {
        t += 0.05;
        while let Some(r) = d.requests.get(next).filter(|r| r.header.timestamp <= t) {
            v.handle_packet(r, r.header.timestamp);
            next += 1;
        }
        v.step(t);
        let s = v.state();
        out.track.push((t, s.position, s.u_mps));
        for p in v.drain_outputs() {
            if let Message::PlanControlState(s) = &p.message {
                let key = (s.plan_id.to_string(), s.man_id.to_string());
                if s.state == PlanControlStateState::EXECUTING && last.as_ref() != Some(&key) {
                    out.switches.push((t, key.0.clone(), key.1.clone()));
                }
                last = (s.state == PlanControlStateState::EXECUTING).then_some(key);
            }
        }
    }
    out
}

fn sample(track: &[(f64, Wgs84, f64)], t: f64) -> (Wgs84, f64) {
    let i = track.partition_point(|x| x.0 < t).min(track.len() - 1);
    (track[i].1, track[i].2)
}

/// Largest and mean distance between the two tracks over DUNE's samples.
fn track_error(dune: &DuneVehicle, sim: &DuneVehicle) -> (f64, f64, f64) {
    let (mut worst, mut sum, mut n, mut at) = (0.0f64, 0.0, 0.0, 0.0);
    let first = dune.requests[0].header.timestamp;
    for &(t, p, _) in dune.track.iter().filter(|x| x.0 >= first) {
        let d = displacement(p, sample(&sim.track, t).0).horizontal_norm();
        if d > worst {
            worst = d;
            at = t - first;
        }
        sum += d;
        n += 1.0;
    }
    (worst, sum / n, at)
}

/// Seconds from `from` until u first reaches `speed`.
fn time_to_speed(track: &[(f64, Wgs84, f64)], from: f64, speed: f64) -> f64 {
    track
        .iter()
        .find(|x| x.0 >= from && x.2 >= speed)
        .map_or(f64::INFINITY, |x| x.0 - from)
}

/// Mean speed over ground between `a` and `b` (from the positions).
fn ground_speed(track: &[(f64, Wgs84, f64)], a: f64, b: f64) -> f64 {
    displacement(sample(track, a).0, sample(track, b).0).horizontal_norm() / (b - a)
}

#[test]
fn demo_mission_replayed_on_the_dune_model_flies_like_dune() {
    let dune: Vec<DuneVehicle> = (1..=3).map(demo_log).collect();
    let t_ref = dune[0].requests[0].header.timestamp;
    let mut worst_dune_model: f64 = 0.0;
    let mut worst_ideal: f64 = 0.0;
    let mut sims = Vec::new();
    for d in &dune {
        assert!(d.requests.len() >= 3, "requests of 0x{:04X}", d.imc_id);
        let sim = replay(d, ModelParams::dune());
        let ideal = replay(d, ModelParams::ideal());
        let (w, mean, at) = track_error(d, &sim);
        let (wi, mi, _) = track_error(d, &ideal);
        eprintln!(
            "0x{:04X}: track vs DUNE: dune model max {w:.1} m (at {at:.0} s) mean {mean:.1} m; ideal max {wi:.1} m mean {mi:.1} m",
            d.imc_id
        );
        worst_dune_model = worst_dune_model.max(w);
        worst_ideal = worst_ideal.max(wi);
        // Every maneuver DUNE started, the model starts at about the same time.
        for (t, plan, man) in &d.switches {
            let s = sim.switch(plan, man);
            eprintln!(
                "  {plan}/{man}: DUNE {:.1} s, lauv_sim {:.1} s",
                t - t_ref,
                s.0 - t_ref
            );
            assert!(
                (s.0 - t).abs() <= 1.5,
                "{plan}/{man} starts {:.1} s apart",
                s.0 - t
            );
        }
        // Speed from rest after the first START: DUNE ramps its RPM.
        let start = d
            .requests
            .iter()
            .find(
                |r| matches!(&r.message, Message::PlanControl(pc) if pc.op == PlanControlOp::START),
            )
            .unwrap()
            .header
            .timestamp;
        let (td, ts) = (
            time_to_speed(&d.track, start, 1.4),
            time_to_speed(&sim.track, start, 1.4),
        );
        let ti = time_to_speed(&ideal.track, start, 1.4);
        eprintln!("  0 -> 1.4 m/s: DUNE {td:.1} s, dune model {ts:.1} s, ideal {ti:.1} s");
        assert!((td - ts).abs() <= 2.0, "ramp {ts:.1} s vs DUNE {td:.1} s");
        sims.push(sim);
    }
    // Speed held on the mission's first leg (commanded 1.5 m/s), t_ref + 52..75 s.
    for (d, s) in dune.iter().zip(&sims) {
        let (a, b) = (t_ref + 52.0, t_ref + 75.0);
        let (vd, vs) = (ground_speed(&d.track, a, b), ground_speed(&s.track, a, b));
        eprintln!(
            "0x{:04X}: cruise over ground DUNE {vd:.2} m/s, lauv_sim {vs:.2} m/s",
            d.imc_id
        );
        assert!((vd - vs).abs() <= 0.03 * vd, "cruise {vs:.2} vs {vd:.2}");
    }
    // The formation at the mission's START (what the coordinator saw: both slaves
    // ~8.2 m from their places, epsilon 6 m): slaves 30 m east / west of the master.
    let mission_start = dune[0]
        .requests
        .iter()
        .find(|r| {
            matches!(&r.message, Message::PlanControl(pc) if pc.plan_id == "demo_lauv_1"
            && pc.op == PlanControlOp::START)
        })
        .unwrap()
        .header
        .timestamp;
    for (k, east) in [(1usize, 30.0), (2, -30.0)] {
        let err = |v: &[DuneVehicle]| {
            let m = sample(&v[0].track, mission_start).0;
            let place = displace(
                m,
                Ned {
                    north: 0.0,
                    east,
                    down: 0.0,
                },
            );
            displacement(place, sample(&v[k].track, mission_start).0).horizontal_norm()
        };
        let (ed, es) = (err(&dune), err(&sims));
        eprintln!("slave {k}: formation error at START: DUNE {ed:.1} m, lauv_sim {es:.1} m");
        assert!(
            (ed - es).abs() <= 2.0,
            "error at START {es:.1} vs DUNE {ed:.1}"
        );
    }
    eprintln!("worst track error: dune model {worst_dune_model:.1} m, ideal {worst_ideal:.1} m");
    assert!(
        worst_dune_model <= 4.0,
        "track {worst_dune_model:.1} m from DUNE's"
    );
    assert!(
        worst_ideal > 2.0 * worst_dune_model,
        "the ideal model ({worst_ideal:.1} m) is not clearly worse than the fit"
    );
}

// --- Field-like missions at 1 m/s (tests/fixtures/dune-field-*/): DUNE's speed
// controller. At 1 m/s commanded DUNE's LAUV overshoots after every START (a
// feed-forward of 1.22 x the command plus an integrator that winds up while the
// RPM ramps) and converges to the command over minutes (~33 s time constant); the
// first thrust after a START depends on how long the speed loop was off. A model
// with a constant speed ratio (the earlier fit, 1.245 x) cannot fly both the
// overshoot and the 1.0 m/s reached at the end of the mission.

/// Speed u at `t` (nearest sample).
fn u_at(track: &[(f64, Wgs84, f64)], t: f64) -> f64 {
    sample(track, t).1
}

/// Times of the PlanControl STARTs addressed to the vehicle.
fn starts(d: &DuneVehicle) -> Vec<f64> {
    d.requests
        .iter()
        .filter(|r| matches!(&r.message, Message::PlanControl(pc) if pc.op == PlanControlOp::START))
        .map(|r| r.header.timestamp)
        .collect()
}

/// Largest and mean |u_sim - u_dune| from the first START on, m/s.
fn speed_error(d: &DuneVehicle, sim: &DuneVehicle) -> (f64, f64) {
    let first = starts(d)[0];
    let (mut worst, mut sum, mut n) = (0.0f64, 0.0, 0.0);
    for &(t, _, ud) in d.track.iter().filter(|x| x.0 >= first) {
        let e = (u_at(&sim.track, t) - ud).abs();
        sum += e;
        n += 1.0;
        worst = worst.max(e);
    }
    (worst, sum / n)
}

/// The earlier constant-ratio fit (1.245 x the command, RPM kick of half the
/// error), kept here as the yardstick the speed controller must beat.
fn constant_ratio_model() -> ModelParams {
    ModelParams {
        speed_bias: 1.245,
        speed_integral_gain: 0.0,
        kick_after_idle: false,
        top_speed_mps: f64::INFINITY,
        max_thrust_mps: f64::INFINITY,
        ..ModelParams::dune()
    }
}

#[test]
fn field_missions_at_one_mps_replayed_on_the_dune_model_fly_like_dune() {
    for dir in ["dune-field-l_two", "dune-field-straight_master_stops"] {
        let dune: Vec<DuneVehicle> = (1..=2).map(|k| fixture_log(dir, k)).collect();
        let t_ref = dune[0].requests[0].header.timestamp;
        let mut sims = Vec::new();
        for d in &dune {
            let sim = replay(d, ModelParams::dune());
            let old = replay(d, constant_ratio_model());
            let (w, mean, at) = track_error(d, &sim);
            let (wo, mo, _) = track_error(d, &old);
            let (uw, um) = speed_error(d, &sim);
            let (uwo, umo) = speed_error(d, &old);
            eprintln!(
                "{dir} 0x{:04X}: track max {w:.1} m (at {at:.0} s) mean {mean:.1} m, u error max {uw:.2} mean {um:.3} m/s; constant-ratio model: track max {wo:.1} mean {mo:.1} m, u max {uwo:.2} mean {umo:.3}",
                d.imc_id
            );
            // Speed after every START (the overshoot, the kick or the drop to the
            // floor, the decay): DUNE's u within 0.15 m/s at +3, +6, +10, +20, +40 s.
            for s in starts(d) {
                let next = starts(d)
                    .into_iter()
                    .find(|&x| x > s + 0.5)
                    .unwrap_or(f64::INFINITY);
                for dt in [3.0, 6.0, 10.0, 20.0, 40.0] {
                    let t = s + dt;
                    if t >= next || t > d.track.last().unwrap().0 {
                        continue;
                    }
                    let (ud, us) = (u_at(&d.track, t), u_at(&sim.track, t));
                    eprintln!(
                        "  START at {:.1} s +{dt:.0} s: u DUNE {ud:.2}, lauv_sim {us:.2}",
                        s - t_ref
                    );
                    assert!(
                        (ud - us).abs() <= 0.15,
                        "{dir} 0x{:04X}: u {us:.2} vs DUNE {ud:.2} at START+{dt} s",
                        d.imc_id
                    );
                }
            }
            // Every maneuver starts within 3 s of DUNE's (about 3 m along the track).
            for (t, plan, man) in &d.switches {
                let s = sim.switch(plan, man);
                assert!(
                    (s.0 - t).abs() <= 3.0,
                    "{dir} {plan}/{man} starts {:.1} s apart",
                    s.0 - t
                );
            }
            assert!(
                w <= 6.0,
                "{dir} 0x{:04X}: track {w:.1} m from DUNE's",
                d.imc_id
            );
            assert!(
                um <= 0.05,
                "{dir} 0x{:04X}: mean u error {um:.3} m/s",
                d.imc_id
            );
            // The yardstick is clearly worse on speed: the fit is not a coincidence.
            assert!(
                umo > 2.0 * um,
                "{dir}: constant ratio {umo:.3} vs {um:.3} m/s"
            );
            sims.push(sim);
        }
        // Speed at the end of the mission: converged to ~1 m/s in both.
        for (d, s) in dune.iter().zip(&sims) {
            let end = d.track.last().unwrap().0;
            let (a, b) = (end - 40.0, end - 15.0);
            let (vd, vs) = (ground_speed(&d.track, a, b), ground_speed(&s.track, a, b));
            eprintln!(
                "{dir} 0x{:04X}: ground speed near the end DUNE {vd:.2}, lauv_sim {vs:.2} m/s",
                d.imc_id
            );
            assert!(
                (vd - vs).abs() <= 0.05 * vd,
                "{dir}: end speed {vs:.2} vs {vd:.2}"
            );
        }
    }
}
