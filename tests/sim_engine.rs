//! The sans-IO engine on a virtual clock: output rates, plan execution with DUNE's
//! reply sequence and op modes, malformed plans, Plan DB, abort, faults.
#![allow(clippy::unwrap_used)]

mod sim_support;

use imc_ros2::imc::{
    Abort, Loiter, LoiterType, Message, Packet, PlanControlOp, PlanControlStateLastOutcome,
    PlanControlStateState, PlanControlType, PlanDB, PlanDBOp, PlanDBType, SpeedUnits,
    StationKeeping, VehicleStateFlags, VehicleStateOpMode, addr,
};
use imc_ros2::sim::engine::{SimVehicle, SimVehicleConfig};
use imc_ros2::sim::faults::SimFault;
use sim_support::*;

const T0: f64 = 1_700_000_000.0;

struct Harness {
    v: SimVehicle,
    now: f64,
    log: Vec<Packet>,
}

impl Harness {
    fn new() -> Self {
        let mut h = Harness {
            v: SimVehicle::new(SimVehicleConfig::new("lauv-test", VEHICLE, origin())),
            now: T0,
            log: Vec::new(),
        };
        h.run(3.0);
        h
    }

    fn run(&mut self, seconds: f64) {
        let end = self.now + seconds;
        while self.now < end - 1e-9 {
            self.now += 0.05;
            self.v.step(self.now);
            self.log.extend(self.v.drain_outputs());
        }
    }

    /// Runs until `f` holds for an output packet (returns it) or `max_s` passes.
    fn run_until(&mut self, max_s: f64, mut f: impl FnMut(&Packet) -> bool) -> Option<Packet> {
        let end = self.now + max_s;
        while self.now < end {
            self.now += 0.05;
            self.v.step(self.now);
            for p in self.v.drain_outputs() {
                let hit = f(&p);
                self.log.push(p.clone());
                if hit {
                    return Some(p);
                }
            }
        }
        None
    }

    fn send(&mut self, m: impl Into<Message>) -> Vec<Packet> {
        self.send_to(VEHICLE, m)
    }

    fn send_to(&mut self, dst: u16, m: impl Into<Message>) -> Vec<Packet> {
        let pkt = packet_to(dst, m, self.now);
        self.v.handle_packet(&pkt, self.now);
        let out = self.v.drain_outputs();
        self.log.extend(out.iter().cloned());
        out
    }

    fn clear(&mut self) {
        self.log.clear();
    }
}

fn count(log: &[Packet], id: u16) -> usize {
    log.iter().filter(|p| p.message.id() == id).count()
}

#[test]
fn boots_into_service_and_publishes_at_dune_rates() {
    let mut v = SimVehicle::new(SimVehicleConfig::new("lauv-test", VEHICLE, origin()));
    v.step(T0);
    assert_eq!(v.op_mode(), VehicleStateOpMode::BOOT);
    assert_eq!(v.plan_state(), PlanControlStateState::BLOCKED);
    let mut log = Vec::new();
    let mut now = T0;
    while now < T0 + 20.0 - 1e-9 {
        now += 0.01;
        v.step(now);
        log.extend(v.drain_outputs());
    }
    assert_eq!(v.op_mode(), VehicleStateOpMode::SERVICE);
    assert_eq!(v.plan_state(), PlanControlStateState::READY);
    let es = count(&log, 350);
    assert!((398..=402).contains(&es), "EstimatedState {es} in 20 s");
    let hb = count(&log, 150);
    assert!((20..=21).contains(&hb), "Heartbeat {hb}");
    let vs = count(&log, 500);
    assert!(
        (40..=44).contains(&vs),
        "VehicleState {vs} (2 Hz + changes)"
    );
    let pcs = count(&log, 560);
    assert!((60..=64).contains(&pcs), "PlanControlState {pcs}");
    let ann = count(&log, 151);
    assert!((2..=3).contains(&ann), "Announce {ann}");
    for p in &log {
        assert_eq!(p.header.src, VEHICLE);
        let want_dst = if p.message.id() == 151 {
            addr::ANNOUNCE
        } else {
            addr::NULL
        };
        assert_eq!(p.header.dst, want_dst, "{:?}", p.message.name());
    }
    // At rest at the start position.
    let es = log.iter().rev().find_map(|p| match &p.message {
        Message::EstimatedState(e) => Some(e.clone()),
        _ => None,
    });
    let es = es.unwrap();
    assert!((es.lat - origin().lat).abs() < 1e-12 && es.x.abs() < 1e-3 && es.u.abs() < 1e-6);
}

#[test]
fn plan_of_gotos_runs_to_completion_with_dune_replies_and_modes() {
    let mut h = Harness::new();
    let a = offset(origin(), 60.0, 0.0);
    let b = offset(origin(), 60.0, 60.0);
    let spec = goto_plan("square", &[a, b], 1.5);
    h.clear();
    let out = h.send(request(
        PlanControlOp::START,
        7,
        "square",
        Some(Message::PlanSpecification(spec)),
    ));
    let r = replies(&out);
    assert_eq!(
        r,
        vec![
            (PlanControlType::SUCCESS, 7, "plan loaded".to_string()),
            (
                PlanControlType::SUCCESS,
                7,
                "goto1: executing maneuver".to_string()
            ),
        ]
    );
    // Both replies carry PlanStatistics and go back to the requester.
    for p in out.iter().filter(|p| p.message.id() == 559) {
        assert_eq!(p.header.dst, CLIENT);
        let Message::PlanControl(pc) = &p.message else {
            unreachable!()
        };
        assert!(matches!(
            pc.arg.as_deref(),
            Some(Message::PlanStatistics(_))
        ));
        assert_eq!(pc.plan_id.to_string(), "square");
    }
    // The spec id equals the request's plan id: stored, and PlanDB SET announced.
    assert!(h.v.plan_db().get(&"square".into()).is_some());
    assert!(out.iter().any(|p| matches!(&p.message, Message::PlanDB(d) if d.op == PlanDBOp::SET && d.r#type == PlanDBType::SUCCESS)));
    // State sequence in the same instant: INITIALIZING then EXECUTING; MANEUVER.
    let states: Vec<_> = out
        .iter()
        .filter_map(|p| match &p.message {
            Message::PlanControlState(s) => Some(s.state),
            _ => None,
        })
        .collect();
    assert_eq!(
        states,
        vec![
            PlanControlStateState::INITIALIZING,
            PlanControlStateState::EXECUTING
        ]
    );
    assert_eq!(h.v.op_mode(), VehicleStateOpMode::MANEUVER);
    let done = h.run_until(
        400.0,
        |p| matches!(&p.message, Message::PlanControl(pc) if pc.info == "plan completed"),
    );
    let done = done.expect("plan never completed");
    let Message::PlanControl(pc) = &done.message else {
        unreachable!()
    };
    assert_eq!(
        (pc.r#type, pc.op, pc.request_id),
        (PlanControlType::SUCCESS, PlanControlOp::START, 7)
    );
    h.run(1.0);
    assert_eq!(h.v.op_mode(), VehicleStateOpMode::SERVICE);
    assert_eq!(h.v.plan_state(), PlanControlStateState::READY);
    assert_eq!(h.v.last_outcome(), PlanControlStateLastOutcome::SUCCESS);
    // The vehicle stopped near the last waypoint.
    let miss = imc_ros2::geo::displacement(h.v.state().position, b).horizontal_norm();
    assert!(miss < 8.0, "ended {miss} m from goto2");
    // Maneuvers in order, each reported with man_type 450, and MANEUVER_DONE seen.
    let mut men: Vec<String> = Vec::new();
    let mut progress: Vec<f32> = Vec::new();
    let mut etas: Vec<i32> = Vec::new();
    for p in &h.log {
        if let Message::PlanControlState(s) = &p.message
            && s.state == PlanControlStateState::EXECUTING
        {
            assert_eq!(s.man_type, 450);
            let m = s.man_id.to_string();
            if men.last() != Some(&m) {
                men.push(m);
            }
            if s.plan_progress >= 0.0 {
                progress.push(s.plan_progress);
                etas.push(s.plan_eta);
            }
        }
    }
    assert_eq!(men, vec!["goto1", "goto2"]);
    assert!(h.log.iter().any(|p| matches!(&p.message, Message::VehicleState(v) if v.flags.contains(VehicleStateFlags::MANEUVER_DONE))));
    // Progress DUNE's way: known, monotonic, from near 0 to near 100, ETA shrinking.
    assert!(progress.len() > 100, "{} progress samples", progress.len());
    assert!(
        progress.windows(2).all(|w| w[1] >= w[0]),
        "progress not monotonic"
    );
    assert!(
        progress[0] < 15.0 && *progress.last().unwrap() > 85.0,
        "{:?}..{:?}",
        progress.first(),
        progress.last()
    );
    assert!(
        etas[0] > 50 && *etas.last().unwrap() < 20,
        "eta {} .. {}",
        etas[0],
        etas.last().unwrap()
    );
}

#[test]
fn requests_not_addressed_to_the_vehicle_are_ignored() {
    let mut h = Harness::new();
    let spec = goto_plan("p", &[offset(origin(), 30.0, 0.0)], 1.0);
    for dst in [addr::NULL, 0x00D2] {
        let out = h.send_to(
            dst,
            request(
                PlanControlOp::START,
                1,
                "p",
                Some(Message::PlanSpecification(spec.clone())),
            ),
        );
        assert!(
            replies(&out).is_empty(),
            "answered a request to 0x{dst:04X}"
        );
    }
    assert_eq!(h.v.plan_state(), PlanControlStateState::READY);
    // Broadcast is accepted, as DUNE does.
    let out = h.send_to(
        addr::BROADCAST,
        request(
            PlanControlOp::START,
            2,
            "p",
            Some(Message::PlanSpecification(spec)),
        ),
    );
    assert_eq!(replies(&out).len(), 2);
}

#[test]
fn stop_load_get_and_stored_plans_follow_dune() {
    let mut h = Harness::new();
    // STOP with nothing running.
    let r = replies(&h.send(request(PlanControlOp::STOP, 1, "", None)));
    assert_eq!(
        r,
        vec![(
            PlanControlType::FAILURE,
            1,
            "no plan is running, request ignored".into()
        )]
    );
    // START of an unknown stored plan, and with no id.
    let r = replies(&h.send(request(PlanControlOp::START, 2, "nope", None)));
    assert_eq!(
        r,
        vec![(PlanControlType::FAILURE, 2, "undefined plan".into())]
    );
    let r = replies(&h.send(request(PlanControlOp::START, 3, "", None)));
    assert_eq!(
        r,
        vec![(PlanControlType::FAILURE, 3, "undefined plan id".into())]
    );
    // PlanDB SET then GET_STATE then START by id.
    let spec = goto_plan("stored", &[offset(origin(), 0.0, 200.0)], 1.2);
    let set = PlanDB {
        r#type: PlanDBType::REQUEST,
        op: PlanDBOp::SET,
        request_id: 9,
        plan_id: "stored".into(),
        arg: Some(Box::new(Message::PlanSpecification(spec.clone()))),
        info: "".into(),
    };
    let out = h.send(set);
    let Some(Message::PlanDB(rep)) = out
        .iter()
        .map(|p| p.message.clone())
        .find(|m| m.id() == 556)
    else {
        panic!("no PlanDB reply")
    };
    assert_eq!(
        (rep.r#type, rep.op, rep.request_id),
        (PlanDBType::SUCCESS, PlanDBOp::SET, 9)
    );
    assert_eq!(rep.info, "OK (new entry)");
    assert!(
        matches!(rep.arg.as_deref(), Some(Message::PlanDBInformation(i)) if i.md5.len() == 16 && i.plan_id == "stored")
    );
    let get_state = PlanDB {
        r#type: PlanDBType::REQUEST,
        op: PlanDBOp::GET_STATE,
        request_id: 10,
        plan_id: "".into(),
        arg: None,
        info: "".into(),
    };
    let out = h.send(get_state);
    let st = out
        .iter()
        .find_map(|p| match &p.message {
            Message::PlanDB(d) => match d.arg.as_deref() {
                Some(Message::PlanDBState(s)) => Some(s.clone()),
                _ => None,
            },
            _ => None,
        })
        .unwrap();
    assert_eq!(st.plan_count, 1);
    assert_eq!(st.md5.len(), 16);
    let get = PlanDB {
        r#type: PlanDBType::REQUEST,
        op: PlanDBOp::GET,
        request_id: 11,
        plan_id: "stored".into(),
        arg: None,
        info: "".into(),
    };
    let out = h.send(get);
    assert!(out.iter().any(|p| matches!(&p.message, Message::PlanDB(d) if matches!(d.arg.as_deref(), Some(Message::PlanSpecification(s)) if *s == spec))));
    // LOAD: plan loaded, stays READY.
    let r = replies(&h.send(request(PlanControlOp::LOAD, 12, "stored", None)));
    assert_eq!(
        r,
        vec![(PlanControlType::SUCCESS, 12, "plan loaded".into())]
    );
    assert_eq!(h.v.plan_state(), PlanControlStateState::READY);
    // START by id.
    let r = replies(&h.send(request(PlanControlOp::START, 13, "stored", None)));
    assert_eq!(
        r[1],
        (
            PlanControlType::SUCCESS,
            13,
            "goto1: executing maneuver".into()
        )
    );
    h.run(5.0);
    // GET returns the running spec; LOAD is refused while running.
    let out = h.send(request(PlanControlOp::GET, 14, "", None));
    assert!(out.iter().any(|p| matches!(&p.message, Message::PlanControl(pc) if pc.r#type == PlanControlType::SUCCESS && matches!(pc.arg.as_deref(), Some(Message::PlanSpecification(_))))));
    let r = replies(&h.send(request(PlanControlOp::LOAD, 15, "stored", None)));
    assert_eq!(
        r,
        vec![(PlanControlType::FAILURE, 15, "cannot load plan now".into())]
    );
    // STOP: SUCCESS "OK" with the stopped plan id, READY, outcome FAILURE, SERVICE.
    let out = h.send(request(PlanControlOp::STOP, 16, "", None));
    let pc = out
        .iter()
        .find_map(|p| match &p.message {
            Message::PlanControl(pc) => Some(pc.clone()),
            _ => None,
        })
        .unwrap();
    assert_eq!(
        (pc.r#type, pc.info.to_string(), pc.plan_id.to_string()),
        (PlanControlType::SUCCESS, "OK".into(), "stored".into())
    );
    // Like DUNE, the STOP reply carries the plan's statistics (DUNE's duration format).
    let Some(Message::PlanStatistics(st)) = pc.arg.as_deref() else {
        panic!("STOP reply without PlanStatistics")
    };
    let d = st.durations.to_string();
    assert!(
        d.starts_with("Total=") && d.contains(",Execution=") && d.contains(",Maneuver goto1="),
        "{d}"
    );
    h.run(0.5);
    assert_eq!(h.v.plan_state(), PlanControlStateState::READY);
    assert_eq!(h.v.last_outcome(), PlanControlStateLastOutcome::FAILURE);
    assert_eq!(h.v.op_mode(), VehicleStateOpMode::SERVICE);
    // DEL, then START by id fails again.
    let del = PlanDB {
        r#type: PlanDBType::REQUEST,
        op: PlanDBOp::DEL,
        request_id: 17,
        plan_id: "stored".into(),
        arg: None,
        info: "".into(),
    };
    h.send(del);
    let r = replies(&h.send(request(PlanControlOp::START, 18, "stored", None)));
    assert_eq!(
        r,
        vec![(PlanControlType::FAILURE, 18, "undefined plan".into())]
    );
}

#[test]
fn malformed_plans_get_failure_with_a_reason_and_change_nothing() {
    let mut h = Harness::new();
    let p = offset(origin(), 50.0, 0.0);
    let mut cases: Vec<(Message, &str)> = Vec::new();
    let mut empty = goto_plan("bad", &[p], 1.0);
    empty.maneuvers.clear();
    cases.push((Message::PlanSpecification(empty), "no maneuvers"));
    let mut nostart = goto_plan("bad", &[p, p], 1.0);
    nostart.start_man_id = "missing".into();
    cases.push((
        Message::PlanSpecification(nostart),
        "invalid start maneuver",
    ));
    let mut nowhere = goto_plan("bad", &[p, p], 1.0);
    nowhere.transitions.push(transition("goto2", "goto9"));
    cases.push((
        Message::PlanSpecification(nowhere),
        "unknown maneuver 'goto9'",
    ));
    let mut nan = goto_plan("bad", &[p], 1.0);
    nan.maneuvers[0] = maneuver(
        "goto1",
        goto(
            imc_ros2::geo::Wgs84 {
                lat: f64::NAN,
                lon: 0.1,
                height: 0.0,
            },
            1.0,
        ),
    );
    cases.push((Message::PlanSpecification(nan), "invalid coordinates"));
    let mut unknown = goto_plan("bad", &[p], 1.0);
    unknown.maneuvers[0] = maneuver("hb", imc_ros2::imc::Heartbeat {});
    unknown.start_man_id = "hb".into();
    cases.push((
        Message::PlanSpecification(unknown),
        "unsupported maneuver type",
    ));
    let mut orphan = goto_plan("bad", &[p, p], 1.0);
    orphan.transitions.clear();
    cases.push((Message::PlanSpecification(orphan), "unreachable"));
    let mut deep = goto_plan("bad", &[p], 1.0);
    if let Some(Message::Goto(g)) = deep.maneuvers[0].data.as_deref_mut() {
        g.z = 150.0;
    }
    cases.push((Message::PlanSpecification(deep), "maximum depth"));
    let mut slow = goto_plan("bad", &[p], 1.0);
    if let Some(Message::Goto(g)) = slow.maneuvers[0].data.as_deref_mut() {
        g.speed = -1.0;
    }
    cases.push((Message::PlanSpecification(slow), "invalid speed"));
    cases.push((
        Message::Heartbeat(imc_ros2::imc::Heartbeat {}),
        "undefined maneuver or plan",
    ));
    let racetrack = Loiter {
        lat: p.lat,
        lon: p.lon,
        r#type: LoiterType::RACETRACK,
        radius: 20.0,
        speed: 1.0,
        duration: 10,
        ..Default::default()
    };
    cases.push((Message::Loiter(racetrack), "unsupported maneuver type"));
    for (i, (arg, why)) in cases.into_iter().enumerate() {
        let id = 100 + i as u16;
        let r = replies(&h.send(request(PlanControlOp::START, id, "bad", Some(arg))));
        assert_eq!(r.len(), 1, "case {why}: {r:?}");
        assert_eq!(r[0].0, PlanControlType::FAILURE, "case {why}");
        assert!(r[0].2.contains(why), "case {why}: got '{}'", r[0].2);
        assert_eq!(h.v.plan_state(), PlanControlStateState::READY);
        assert_eq!(h.v.op_mode(), VehicleStateOpMode::SERVICE);
        assert!(h.v.plan_db().is_empty());
    }
    // Still works afterwards.
    let r = replies(&h.send(request(
        PlanControlOp::START,
        1,
        "good",
        Some(Message::Goto(goto(p, 1.0))),
    )));
    assert_eq!(
        r[1],
        (
            PlanControlType::SUCCESS,
            1,
            "Goto: executing maneuver".into()
        )
    );
}

#[test]
fn station_keeping_and_loiter_complete_after_their_duration() {
    let mut h = Harness::new();
    let c = offset(origin(), 40.0, 0.0);
    let sk = StationKeeping {
        lat: c.lat,
        lon: c.lon,
        radius: 10.0,
        duration: 20,
        speed: 1.2,
        speed_units: SpeedUnits::METERS_PS,
        ..Default::default()
    };
    let r = replies(&h.send(request(
        PlanControlOp::START,
        1,
        "sk",
        Some(Message::StationKeeping(sk)),
    )));
    assert_eq!(r[1].2, "StationKeeping: executing maneuver");
    let start = h.now;
    let done = h.run_until(
        200.0,
        |p| matches!(&p.message, Message::PlanControl(pc) if pc.info == "plan completed"),
    );
    assert!(done.is_some());
    // ~30 m at 1.2 m/s then 20 s on station.
    assert!(
        h.now - start > 20.0 + 15.0,
        "done after {} s",
        h.now - start
    );
    let l = offset(origin(), -60.0, 0.0);
    let loiter = Loiter {
        lat: l.lat,
        lon: l.lon,
        r#type: LoiterType::CIRCULAR,
        radius: 25.0,
        duration: 60,
        speed: 1.5,
        ..Default::default()
    };
    let r = replies(&h.send(request(
        PlanControlOp::START,
        2,
        "lt",
        Some(Message::Loiter(loiter)),
    )));
    assert_eq!(r[1].2, "Loiter: executing maneuver");
    let done = h.run_until(
        400.0,
        |p| matches!(&p.message, Message::PlanControl(pc) if pc.info == "plan completed"),
    );
    assert!(done.is_some());
    assert_eq!(h.v.last_outcome(), PlanControlStateLastOutcome::SUCCESS);
}

#[test]
fn abort_fails_the_plan_blocks_then_recovers() {
    let mut h = Harness::new();
    let spec = goto_plan("p", &[offset(origin(), 300.0, 0.0)], 1.5);
    h.send(request(
        PlanControlOp::START,
        5,
        "p",
        Some(Message::PlanSpecification(spec)),
    ));
    h.run(5.0);
    // Abort to someone else: ignored.
    h.send_to(addr::NULL, Abort {});
    assert_eq!(h.v.op_mode(), VehicleStateOpMode::MANEUVER);
    let out = h.send(Abort {});
    let r = replies(&out);
    assert_eq!(r.len(), 1);
    assert_eq!((r[0].0, r[0].1), (PlanControlType::FAILURE, 5));
    assert!(r[0].2.contains("abort"), "{}", r[0].2);
    assert_eq!(h.v.op_mode(), VehicleStateOpMode::ERROR);
    assert_eq!(h.v.plan_state(), PlanControlStateState::BLOCKED);
    let r = replies(&h.send(request(PlanControlOp::START, 6, "p", None)));
    assert_eq!(r[0].0, PlanControlType::FAILURE);
    h.run(2.0);
    assert_eq!(h.v.op_mode(), VehicleStateOpMode::SERVICE);
    assert_eq!(h.v.plan_state(), PlanControlStateState::READY);
    assert_eq!(h.v.last_outcome(), PlanControlStateLastOutcome::FAILURE);
}

#[test]
fn faults_stop_degrade_error_and_drop_the_link() {
    let mut h = Harness::new();
    let spec = goto_plan("p", &[offset(origin(), 2000.0, 0.0)], 2.0);
    h.send(request(
        PlanControlOp::START,
        5,
        "p",
        Some(Message::PlanSpecification(spec)),
    ));
    h.run(20.0);
    assert!(h.v.state().u_mps > 1.9);
    // Stop: halts, plan keeps executing.
    h.v.inject(
        &SimFault::Stop {
            duration_s: Some(60.0),
        },
        h.now,
    )
    .unwrap();
    h.run(50.0);
    assert!(h.v.state().u_mps < 0.05, "u {}", h.v.state().u_mps);
    assert_eq!(h.v.plan_state(), PlanControlStateState::EXECUTING);
    h.run(30.0);
    assert!(h.v.state().u_mps > 1.5, "propulsion back");
    // Degradation.
    h.v.inject(
        &SimFault::SpeedDegradation {
            factor: 0.5,
            duration_s: None,
        },
        h.now,
    )
    .unwrap();
    h.run(20.0);
    assert!(
        (h.v.state().u_mps - 1.0).abs() < 0.05,
        "u {}",
        h.v.state().u_mps
    );
    // Bad numbers are refused.
    assert!(
        h.v.inject(
            &SimFault::SpeedDegradation {
                factor: f64::NAN,
                duration_s: None
            },
            h.now
        )
        .is_err()
    );
    // Link drop.
    assert!(h.v.link_up(h.now));
    h.v.inject(&SimFault::LinkDrop { duration_s: 5.0 }, h.now)
        .unwrap();
    assert!(!h.v.link_up(h.now + 1.0));
    h.run(6.0);
    assert!(h.v.link_up(h.now));
    // Error: plan fails, ERROR until cleared.
    h.clear();
    h.v.inject(
        &SimFault::Error {
            entity: "GPS".into(),
            description: "no fix".into(),
            duration_s: None,
        },
        h.now,
    )
    .unwrap();
    let r = replies(&h.v.drain_outputs());
    assert_eq!(r.len(), 1);
    assert_eq!(r[0].0, PlanControlType::FAILURE);
    assert!(r[0].2.contains("no fix"));
    h.run(1.0);
    assert_eq!(h.v.op_mode(), VehicleStateOpMode::ERROR);
    assert!(h.log.iter().any(|p| matches!(&p.message, Message::VehicleState(v) if v.error_ents == "GPS" && v.error_count == 1)));
    h.v.inject(&SimFault::Clear, h.now).unwrap();
    h.run(1.0);
    assert_eq!(h.v.op_mode(), VehicleStateOpMode::SERVICE);
    // Current: the idle vehicle drifts.
    h.v.inject(
        &SimFault::Current {
            north_mps: 0.0,
            east_mps: 0.3,
        },
        h.now,
    )
    .unwrap();
    h.run(60.0);
    let before = h.v.state().position;
    h.run(10.0);
    let d = imc_ros2::geo::displacement(before, h.v.state().position);
    assert!((d.east - 3.0).abs() < 0.2, "drift {} m", d.east);
}

#[test]
fn progress_is_unknown_for_cyclic_plans() {
    let mut h = Harness::new();
    let mut spec = goto_plan(
        "loop",
        &[offset(origin(), 40.0, 0.0), offset(origin(), 0.0, 0.0)],
        1.5,
    );
    spec.transitions.push(transition("goto2", "goto1"));
    h.send(request(
        PlanControlOp::START,
        1,
        "loop",
        Some(Message::PlanSpecification(spec)),
    ));
    h.clear();
    h.run(60.0);
    let pcs: Vec<_> = h
        .log
        .iter()
        .filter_map(|p| match &p.message {
            Message::PlanControlState(s) => Some(s.clone()),
            _ => None,
        })
        .collect();
    assert!(pcs.len() > 100);
    assert!(
        pcs.iter()
            .all(|s| s.state == PlanControlStateState::EXECUTING
                && s.plan_progress < 0.0
                && s.plan_eta == -1)
    );
}

#[test]
fn calibrate_flag_calibrates_first_without_an_executing_reply() {
    let mut h = Harness::new();
    let spec = goto_plan("cal", &[offset(origin(), 80.0, 0.0)], 1.5);
    let mut pc = request(
        PlanControlOp::START,
        3,
        "cal",
        Some(Message::PlanSpecification(spec)),
    );
    pc.flags = imc_ros2::imc::PlanControlFlags::CALIBRATE;
    let r = replies(&h.send(pc));
    assert_eq!(r, vec![(PlanControlType::SUCCESS, 3, "plan loaded".into())]);
    h.run(1.0);
    assert_eq!(h.v.op_mode(), VehicleStateOpMode::CALIBRATION);
    assert_eq!(h.v.plan_state(), PlanControlStateState::INITIALIZING);
    // Progress during calibration is known and small (calibration is part of the total).
    let cal_progress: Vec<f32> = h
        .log
        .iter()
        .filter_map(|p| match &p.message {
            Message::PlanControlState(s)
                if s.state == PlanControlStateState::INITIALIZING && s.plan_progress >= 0.0 =>
            {
                Some(s.plan_progress)
            }
            _ => None,
        })
        .collect();
    assert!(
        !cal_progress.is_empty() && cal_progress.iter().all(|p| *p < 10.0),
        "{cal_progress:?}"
    );
    h.clear();
    h.run(3.0);
    assert_eq!(h.v.op_mode(), VehicleStateOpMode::MANEUVER);
    assert_eq!(h.v.plan_state(), PlanControlStateState::EXECUTING);
    assert!(
        replies(&h.log).is_empty(),
        "no reply when the maneuver starts after calibration"
    );
}

#[test]
fn a_new_start_replaces_the_running_plan() {
    let mut h = Harness::new();
    let first = goto_plan("first", &[offset(origin(), 500.0, 0.0)], 1.5);
    h.send(request(
        PlanControlOp::START,
        1,
        "first",
        Some(Message::PlanSpecification(first)),
    ));
    h.run(5.0);
    let second = goto_plan("second", &[offset(origin(), 0.0, 20.0)], 1.5);
    let r = replies(&h.send(request(
        PlanControlOp::START,
        2,
        "second",
        Some(Message::PlanSpecification(second)),
    )));
    assert_eq!(r.iter().map(|x| x.1).collect::<Vec<_>>(), vec![2, 2]);
    let done = h.run_until(
        120.0,
        |p| matches!(&p.message, Message::PlanControl(pc) if pc.info == "plan completed"),
    );
    let Message::PlanControl(pc) = &done.unwrap().message else {
        unreachable!()
    };
    assert_eq!(
        (pc.request_id, pc.plan_id.to_string()),
        (2, "second".to_string())
    );
}

#[test]
fn entity_list_query_is_answered_and_entities_report_each_second() {
    let mut h = Harness::new();
    let q = imc_ros2::imc::EntityList {
        op: imc_ros2::imc::EntityListOp::QUERY,
        list: "".into(),
    };
    let out = h.send(q);
    let rep = out
        .iter()
        .find_map(|p| match &p.message {
            Message::EntityList(e) if e.op == imc_ros2::imc::EntityListOp::REPORT => {
                Some(e.list.to_string())
            }
            _ => None,
        })
        .unwrap();
    assert!(
        rep.contains("Plan Engine=51") && rep.contains("Navigation=49"),
        "{rep}"
    );
    h.clear();
    h.run(10.0);
    let es: Vec<_> = h.log.iter().filter(|p| p.message.id() == 1).collect();
    assert!(
        (60..=66).contains(&es.len()),
        "{} EntityState in 10 s",
        es.len()
    );
    assert!(es.iter().all(|p| matches!(&p.message, Message::EntityState(s) if s.state == imc_ros2::imc::EntityStateState::NORMAL)));
}
