//! The plans as IMC messages (method section 3): Goto chains with ManeuverIsDone
//! transitions, z DEPTH, speed m/s; they encode and decode as IMC packets.
#![allow(clippy::unwrap_used)]

use imc_ros2::formation::Controller;
use imc_ros2::formation::controller::{Input, LastOutcome, OpMode, PlanState, ReplyType};
use imc_ros2::formation::mission::Mission;
use imc_ros2::formation::request::{CommandKind, PlanOp};
use imc_ros2::imc::{
    Header, Message, Packet, PlanControl, PlanControlOp, PlanControlState, PlanControlStateState,
    PlanControlType, SpeedUnits, VehicleState, VehicleStateOpMode, ZUnits, decode_packet,
};
use imc_ros2_dev::imc_plan::{
    plan_control_reply_input, plan_control_state_input, plan_to_imc, vehicle_state_input,
};

fn mission() -> Mission {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("config/missions/slave_b_falls_behind.yaml");
    Mission::from_yaml(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn load_commands_carry_a_goto_plan_with_transitions() {
    let mut c = Controller::new(mission(), 0.0).unwrap();
    let cmd = c.poll_command().unwrap();
    assert_eq!(
        (cmd.op, cmd.kind, cmd.member),
        (PlanOp::Load, CommandKind::Load, 0)
    );
    let pc = imc_ros2_dev::imc_plan::plan_control(&cmd);
    assert_eq!(pc.r#type, PlanControlType::REQUEST);
    assert_eq!(pc.op, PlanControlOp::LOAD);
    assert_eq!(pc.request_id, cmd.request_id);
    assert_eq!(pc.plan_id.as_str(), Some("slave_b_falls_behind_lauv_1"));
    let Some(arg) = pc.arg.as_deref() else {
        panic!("no arg")
    };
    let Message::PlanSpecification(spec) = arg else {
        panic!("{arg:?}")
    };
    assert_eq!(spec.plan_id, pc.plan_id);
    assert_eq!(spec.maneuvers.len(), 3);
    assert_eq!(spec.start_man_id, spec.maneuvers[0].maneuver_id);
    assert_eq!(spec.transitions.len(), 2);
    for (t, w) in spec.transitions.iter().zip(spec.maneuvers.windows(2)) {
        assert_eq!(t.source_man, w[0].maneuver_id);
        assert_eq!(t.dest_man, w[1].maneuver_id);
        assert_eq!(t.conditions.as_str(), Some("ManeuverIsDone"));
    }
    let Some(Message::Goto(g)) = spec.maneuvers[1].data.as_deref() else {
        panic!()
    };
    assert_eq!(g.z_units, ZUnits::DEPTH);
    assert_eq!(g.z, 0.0);
    assert_eq!(g.speed_units, SpeedUnits::METERS_PS);
    assert_eq!(g.speed, 1.0);
    let wp = c.member_path(0).unwrap().waypoints()[1];
    assert_eq!((g.lat, g.lon), (wp.lat, wp.lon));

    // The whole request encodes as an IMC packet and decodes back equal.
    let pkt = Packet::new(Header::default(), Message::PlanControl(pc.clone()));
    let bytes = pkt.to_bytes().unwrap();
    let (back, used) = decode_packet(&bytes).unwrap();
    assert_eq!(used, bytes.len());
    assert_eq!(back.message, Message::PlanControl(pc));
}

#[test]
fn stop_and_station_keeping_requests() {
    let mut c = Controller::new(mission(), 0.0).unwrap();
    while c.poll_command().is_some() {}
    c.start(1.0).unwrap();
    while c.poll_command().is_some() {}
    c.abort(2.0).unwrap();
    let stop = imc_ros2_dev::imc_plan::plan_control(&c.poll_command().unwrap());
    assert_eq!(stop.op, PlanControlOp::STOP);
    assert!(stop.arg.is_none());
    let spec = imc_ros2::formation::request::wait_plan(
        "m_v",
        imc_ros2::geo::Wgs84::from_degrees(41.0, -8.0, 0.0),
        2.0,
        3.0,
        1.0,
    );
    let imc = plan_to_imc(&spec);
    assert!(imc.transitions.is_empty());
    let Some(Message::StationKeeping(sk)) = imc.maneuvers[0].data.as_deref() else {
        panic!()
    };
    assert_eq!(
        (sk.radius, sk.duration, sk.z, sk.z_units),
        (3.0, 0, 2.0, ZUnits::DEPTH)
    );
}

#[test]
fn imc_observations_become_inputs() {
    let vs = VehicleState {
        op_mode: VehicleStateOpMode::ERROR,
        ..Default::default()
    };
    assert_eq!(
        vehicle_state_input(2, &vs),
        Input::VehicleState {
            member: 2,
            op_mode: OpMode::Error
        }
    );
    let pcs = PlanControlState {
        state: PlanControlStateState::EXECUTING,
        plan_id: "p".into(),
        plan_progress: 42.5,
        plan_eta: 17,
        ..Default::default()
    };
    match plan_control_state_input(1, &pcs) {
        Input::PlanControlState {
            member,
            state,
            plan_id,
            plan_progress,
            plan_eta,
            last_outcome,
        } => {
            assert_eq!((member, state, plan_id), (1, PlanState::Executing, "p"));
            assert_eq!(
                (plan_progress, plan_eta, last_outcome),
                (42.5, 17.0, LastOutcome::None)
            );
        }
        other => panic!("{other:?}"),
    }
    let mut pc = PlanControl {
        r#type: PlanControlType::FAILURE,
        request_id: 9,
        ..Default::default()
    };
    assert!(matches!(
        plan_control_reply_input(0, &pc),
        Some(Input::PlanControlReply {
            request_id: 9,
            reply: ReplyType::Failure,
            ..
        })
    ));
    pc.r#type = PlanControlType::REQUEST;
    assert!(
        plan_control_reply_input(0, &pc).is_none(),
        "our own echoed request is not a reply"
    );
}
