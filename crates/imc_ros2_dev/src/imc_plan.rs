//! The IMC side of the method: plans and requests built as IMC messages
//! (PlanControl / PlanSpecification / PlanManeuver / PlanTransition / Goto /
//! StationKeeping), and IMC observations turned into controller inputs.

use imc_ros2::formation::controller::{Input, LastOutcome, OpMode, PlanState, ReplyType};
use imc_ros2::formation::request::{
    Command, FormationManeuver, MANEUVER_IS_DONE, MemberId, PlanOp, PlanSpec,
};
use imc_ros2::imc::{
    Goto, Message, PlanControl, PlanControlFlags, PlanControlOp, PlanControlState, PlanControlType,
    PlanManeuver, PlanSpecification, PlanTransition, SpeedUnits, StationKeeping, VehicleState,
    ZUnits,
};

/// The IMC maneuver message: depth as `z` with `z_units` DEPTH, speed in m/s,
/// roll/pitch/yaw "don't care" (-1).
pub fn maneuver_to_imc(m: &FormationManeuver) -> Message {
    match *m {
        FormationManeuver::Goto {
            target,
            depth,
            speed,
        } => Message::Goto(Goto {
            timeout: 0,
            lat: target.lat,
            lon: target.lon,
            z: depth as f32,
            z_units: ZUnits::DEPTH,
            speed: speed as f32,
            speed_units: SpeedUnits::METERS_PS,
            roll: -1.0,
            pitch: -1.0,
            yaw: -1.0,
            custom: "".into(),
        }),
        FormationManeuver::StationKeeping {
            center,
            depth,
            radius,
            duration,
            speed,
        } => Message::StationKeeping(StationKeeping {
            lat: center.lat,
            lon: center.lon,
            z: depth as f32,
            z_units: ZUnits::DEPTH,
            radius: radius as f32,
            duration,
            speed: speed as f32,
            speed_units: SpeedUnits::METERS_PS,
            custom: "".into(),
        }),
    }
}

/// The IMC PlanSpecification: maneuvers in order, the first is the start
/// maneuver, each chained to the next by a `ManeuverIsDone` transition (the last
/// has none: the plan completes when it is done).
pub fn plan_to_imc(p: &PlanSpec) -> PlanSpecification {
    let maneuvers = p
        .maneuvers
        .iter()
        .map(|(id, m)| PlanManeuver {
            maneuver_id: id.as_str().into(),
            data: Some(Box::new(maneuver_to_imc(m))),
            start_actions: Vec::new(),
            end_actions: Vec::new(),
        })
        .collect();
    let transitions = p
        .maneuvers
        .windows(2)
        .map(|w| PlanTransition {
            source_man: w[0].0.as_str().into(),
            dest_man: w[1].0.as_str().into(),
            conditions: MANEUVER_IS_DONE.into(),
            actions: Vec::new(),
        })
        .collect();
    PlanSpecification {
        plan_id: p.plan_id.as_str().into(),
        description: p.description.as_str().into(),
        vnamespace: "".into(),
        variables: Vec::new(),
        start_man_id: p
            .maneuvers
            .first()
            .map(|(id, _)| id.as_str())
            .unwrap_or("")
            .into(),
        maneuvers,
        transitions,
        start_actions: Vec::new(),
        end_actions: Vec::new(),
    }
}

/// The IMC PlanControl REQUEST for a command (flags 0; the caller fills the
/// header with the vehicle's address).
pub fn plan_control(cmd: &Command) -> PlanControl {
    {
        PlanControl {
            r#type: PlanControlType::REQUEST,
            op: match cmd.op {
                PlanOp::Start => PlanControlOp::START,
                PlanOp::Stop => PlanControlOp::STOP,
                PlanOp::Load => PlanControlOp::LOAD,
            },
            request_id: cmd.request_id,
            plan_id: cmd.plan_id.as_str().into(),
            flags: PlanControlFlags::default(),
            arg: cmd
                .arg
                .as_ref()
                .map(|a| Box::new(Message::PlanSpecification(plan_to_imc(a)))),
            info: "".into(),
        }
    }
}

/// Controller input from an IMC VehicleState.
pub fn vehicle_state_input(member: MemberId, vs: &VehicleState) -> Input<'static> {
    Input::VehicleState {
        member,
        op_mode: OpMode::from_imc(vs.op_mode.0),
    }
}

/// Controller input from an IMC PlanControlState (a non-UTF-8 plan id reads as
/// empty, which matches none of ours).
pub fn plan_control_state_input(member: MemberId, pcs: &PlanControlState) -> Input<'_> {
    Input::PlanControlState {
        member,
        state: PlanState::from_imc(pcs.state.0),
        plan_id: pcs.plan_id.as_str().unwrap_or(""),
        plan_progress: f64::from(pcs.plan_progress),
        plan_eta: f64::from(pcs.plan_eta),
        last_outcome: LastOutcome::from_imc(pcs.last_outcome.0),
    }
}

/// Controller input from an IMC PlanControl reply; `None` for a REQUEST (an echo)
/// or an unknown type.
pub fn plan_control_reply_input(member: MemberId, pc: &PlanControl) -> Option<Input<'_>> {
    let reply = match pc.r#type {
        PlanControlType::SUCCESS => ReplyType::Success,
        PlanControlType::FAILURE => ReplyType::Failure,
        PlanControlType::IN_PROGRESS => ReplyType::InProgress,
        _ => return None,
    };
    Some(Input::PlanControlReply {
        member,
        request_id: pc.request_id,
        reply,
        info: pc.info.as_str().unwrap_or(""),
    })
}
