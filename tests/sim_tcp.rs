//! The running simulator over loopback TCP with a plain tokio TcpStream and the IMC
//! StreamDecoder: plan execution, garbage input, vanishing clients, link-drop fault,
//! and three simulators in one process.
#![allow(clippy::unwrap_used)]

mod sim_support;

use std::time::Duration;

use imc_ros2::clock::epoch_now;
use imc_ros2::imc::{
    Message, PlanControlOp, PlanControlStateState, PlanControlType, VehicleStateOpMode,
};
use imc_ros2::sim::config::TeamConfig;
use imc_ros2::sim::faults::SimFault;
use imc_ros2::sim::team::{SimHandle, Team};
use sim_support::*;

const SECS: fn(u64) -> Duration = Duration::from_secs;

async fn wait_service(c: &mut TcpClient) {
    let p = c
        .recv_until(SECS(5), |p| {
            op_mode_of(p) == Some(VehicleStateOpMode::SERVICE)
        })
        .await;
    assert!(p.is_some(), "vehicle never reached SERVICE");
}

#[tokio::test]
async fn plan_of_gotos_over_tcp_gives_dune_replies_and_modes() {
    let sim = SimHandle::spawn(&test_vehicle("lauv-tcp", VEHICLE), None)
        .await
        .unwrap();
    assert_eq!(sim.tcp_addr().ip().to_string(), "127.0.0.1");
    let mut c = TcpClient::connect(sim.tcp_addr()).await;
    wait_service(&mut c).await;
    let here = sim.snapshot().await.unwrap().state.position;
    let a = offset(here, 10.0, 0.0);
    let b = offset(here, 10.0, 10.0);
    let spec = goto_plan("tcp-plan", &[a, b], 2.0);
    let start = epoch_now();
    c.send(&packet_to(
        VEHICLE,
        request(
            PlanControlOp::START,
            42,
            "tcp-plan",
            Some(Message::PlanSpecification(spec)),
        ),
        start,
    ))
    .await;
    let done = c
        .recv_until(SECS(40), |p| is_reply(p, "plan completed"))
        .await;
    assert!(done.is_some(), "no 'plan completed' within 40 s");
    let seen = &c.seen;
    // Echo of our own request first (DUNE's loopback), then the replies in order.
    let pcs: Vec<(u16, PlanControlType, String)> = seen
        .iter()
        .filter_map(|p| match &p.message {
            Message::PlanControl(pc) => Some((p.header.src, pc.r#type, pc.info.to_string())),
            _ => None,
        })
        .collect();
    assert_eq!(
        pcs,
        vec![
            (CLIENT, PlanControlType::REQUEST, String::new()),
            (VEHICLE, PlanControlType::SUCCESS, "plan loaded".into()),
            (
                VEHICLE,
                PlanControlType::SUCCESS,
                "goto1: executing maneuver".into()
            ),
            (VEHICLE, PlanControlType::SUCCESS, "plan completed".into()),
        ]
    );
    // Op modes: SERVICE -> MANEUVER -> SERVICE; plan states READY -> INITIALIZING -> EXECUTING -> READY.
    let mut modes: Vec<VehicleStateOpMode> = seen.iter().filter_map(op_mode_of).collect();
    modes.dedup();
    let tail: Vec<_> = modes
        .iter()
        .skip_while(|m| **m != VehicleStateOpMode::SERVICE)
        .copied()
        .collect();
    assert_eq!(
        tail,
        vec![VehicleStateOpMode::SERVICE, VehicleStateOpMode::MANEUVER]
    );
    let after = c
        .recv_until(SECS(2), |p| {
            op_mode_of(p) == Some(VehicleStateOpMode::SERVICE)
        })
        .await;
    assert!(after.is_some(), "back to SERVICE after the plan");
    let ready = c
        .recv_until(SECS(2), |p| matches!(&p.message, Message::PlanControlState(s) if s.state == PlanControlStateState::READY))
        .await;
    assert!(ready.is_some(), "back to READY after the plan");
    let mut states: Vec<PlanControlStateState> = c
        .seen
        .iter()
        .filter_map(|p| match &p.message {
            Message::PlanControlState(s) => Some(s.state),
            _ => None,
        })
        .collect();
    states.dedup();
    let tail: Vec<_> = states
        .iter()
        .skip_while(|s| **s != PlanControlStateState::READY)
        .copied()
        .collect();
    assert_eq!(
        tail,
        vec![
            PlanControlStateState::READY,
            PlanControlStateState::INITIALIZING,
            PlanControlStateState::EXECUTING,
            PlanControlStateState::READY
        ]
    );
    // EstimatedState at 20 Hz on TCP, every frame from the vehicle's own address.
    let n_es = c.seen.iter().filter(|p| p.message.id() == 350).count() as f64;
    let rate = n_es / (epoch_now() - start);
    assert!(rate > 12.0 && rate < 23.0, "EstimatedState {rate:.1} Hz");
    // No Heartbeat on the BackSeat port, as DUNE.
    assert!(c.seen.iter().all(|p| p.message.id() != 150));
    assert_eq!(c.decoder.stats().crc_errors, 0);
    sim.shutdown().await;
}

#[tokio::test]
async fn garbage_then_a_valid_request_still_works_and_vanishing_clients_cost_nothing() {
    let sim = SimHandle::spawn(&test_vehicle("lauv-garbage", VEHICLE), None)
        .await
        .unwrap();
    // A client that sends half a frame and vanishes.
    {
        let mut c = TcpClient::connect(sim.tcp_addr()).await;
        let bytes = packet_to(
            VEHICLE,
            request(PlanControlOp::STOP, 1, "", None),
            epoch_now(),
        )
        .to_bytes()
        .unwrap();
        use tokio::io::AsyncWriteExt;
        c.stream.write_all(&bytes[..bytes.len() / 2]).await.unwrap();
    }
    let mut c = TcpClient::connect(sim.tcp_addr()).await;
    wait_service(&mut c).await;
    // Garbage: random bytes, a fake sync with a bad CRC, a huge declared size.
    let mut junk: Vec<u8> = (0..5000u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    junk.extend_from_slice(&[0x54, 0xFE, 0x2F, 0x02, 0x0C, 0x00]);
    junk.extend_from_slice(&[0u8; 30]);
    junk.extend_from_slice(&[0x54, 0xFE, 0x96, 0x00, 0xFF, 0xFF]);
    use tokio::io::AsyncWriteExt;
    c.stream.write_all(&junk).await.unwrap();
    c.send(&packet_to(
        VEHICLE,
        request(PlanControlOp::STOP, 77, "", None),
        epoch_now(),
    ))
    .await;
    let r = c
        .recv_until(SECS(5), |p| matches!(&p.message, Message::PlanControl(pc) if pc.request_id == 77 && pc.r#type != PlanControlType::REQUEST))
        .await
        .expect("no reply after garbage");
    let Message::PlanControl(pc) = &r.message else {
        unreachable!()
    };
    assert_eq!(
        (pc.r#type, pc.info.to_string()),
        (
            PlanControlType::FAILURE,
            "no plan is running, request ignored".into()
        )
    );
    // Still publishing.
    assert!(
        c.recv_until(SECS(1), |p| p.message.id() == 350)
            .await
            .is_some()
    );
    sim.shutdown().await;
}

#[tokio::test]
async fn link_drop_fault_silences_the_link_for_its_duration() {
    let sim = SimHandle::spawn(&test_vehicle("lauv-drop", VEHICLE), None)
        .await
        .unwrap();
    let mut c = TcpClient::connect(sim.tcp_addr()).await;
    wait_service(&mut c).await;
    sim.inject(SimFault::LinkDrop { duration_s: 1.5 })
        .await
        .unwrap();
    assert!(!sim.snapshot().await.unwrap().link_up);
    // Frames already queued may still arrive; after 0.3 s nothing should.
    c.collect(Duration::from_millis(300)).await;
    let silent = c.collect(Duration::from_millis(900)).await;
    assert!(
        silent.is_empty(),
        "{} packets during the link drop",
        silent.len()
    );
    let back = c.recv_until(SECS(3), |p| p.message.id() == 350).await;
    assert!(back.is_some(), "link never came back");
    // A refused fault is an error and changes nothing.
    assert!(
        sim.inject(SimFault::SpeedDegradation {
            factor: 3.0,
            duration_s: None
        })
        .await
        .is_err()
    );
    sim.shutdown().await;
}

#[tokio::test]
async fn three_simulators_in_one_process_do_not_interfere() {
    let cfg = TeamConfig {
        vehicles: vec![
            test_vehicle("lauv-a", 0x00D1),
            test_vehicle("lauv-b", 0x00D2),
            test_vehicle("lauv-c", 0x00D3),
        ],
        log_dir: None,
    };
    let team = Team::start(&cfg).await.unwrap();
    assert_eq!(team.sims().len(), 3);
    let mut clients = Vec::new();
    for s in team.sims() {
        let mut c = TcpClient::connect(s.tcp_addr()).await;
        wait_service(&mut c).await;
        clients.push(c);
    }
    // Start a plan on lauv-b only, addressed to it.
    let b = team.get("lauv-b").unwrap();
    let here = b.snapshot().await.unwrap().state.position;
    let spec = goto_plan("only-b", &[offset(here, 200.0, 0.0)], 1.5);
    clients[1]
        .send(&packet_to(
            0x00D2,
            request(
                PlanControlOp::START,
                5,
                "only-b",
                Some(Message::PlanSpecification(spec.clone())),
            ),
            epoch_now(),
        ))
        .await;
    // The same request to lauv-a's socket but addressed to lauv-b: ignored by lauv-a.
    clients[0]
        .send(&packet_to(
            0x00D2,
            request(
                PlanControlOp::START,
                6,
                "only-b",
                Some(Message::PlanSpecification(spec)),
            ),
            epoch_now(),
        ))
        .await;
    assert!(
        clients[1]
            .recv_until(SECS(3), |p| is_reply(p, "goto1: executing maneuver"))
            .await
            .is_some()
    );
    for (i, c) in clients.iter_mut().enumerate() {
        let got = c.collect(Duration::from_millis(1500)).await;
        let own = [0x00D1u16, 0x00D2, 0x00D3][i];
        // Each server carries only its own vehicle's traffic (plus echoes of what its own clients sent).
        assert!(
            got.iter()
                .all(|p| p.header.src == own || p.header.src == CLIENT),
            "foreign traffic on {own:04X}"
        );
        let replies = got
            .iter()
            .filter(|p| p.header.src == own && p.message.id() == 559)
            .count();
        assert_eq!(replies, 0, "late replies on {own:04X}");
    }
    let modes: Vec<_> = {
        let mut v = Vec::new();
        for s in team.sims() {
            v.push(s.snapshot().await.unwrap().op_mode);
        }
        v
    };
    assert_eq!(
        modes,
        vec![
            VehicleStateOpMode::SERVICE,
            VehicleStateOpMode::MANEUVER,
            VehicleStateOpMode::SERVICE
        ]
    );
    // lauv-a never answered the request addressed to lauv-b.
    assert!(
        !clients[0]
            .seen
            .iter()
            .any(|p| p.header.src == 0x00D1 && p.message.id() == 559)
    );
    team.shutdown().await;
}

#[tokio::test]
async fn timed_faults_from_the_configuration_fire() {
    let mut cfg = test_vehicle("lauv-timed", VEHICLE);
    cfg.faults = vec![imc_ros2::sim::faults::TimedFault {
        at_s: 0.6,
        fault: SimFault::Error {
            entity: "GPS".into(),
            description: "no fix".into(),
            duration_s: Some(1.0),
        },
    }];
    let sim = SimHandle::spawn(&cfg, None).await.unwrap();
    let mut c = TcpClient::connect(sim.tcp_addr()).await;
    wait_service(&mut c).await;
    let err = c
        .recv_until(SECS(3), |p| matches!(&p.message, Message::VehicleState(v) if v.op_mode == VehicleStateOpMode::ERROR && v.error_ents == "GPS"))
        .await;
    assert!(err.is_some(), "timed error fault never showed up");
    let back = c
        .recv_until(SECS(3), |p| {
            op_mode_of(p) == Some(VehicleStateOpMode::SERVICE)
        })
        .await;
    assert!(back.is_some(), "error fault did not end");
    sim.shutdown().await;
}
