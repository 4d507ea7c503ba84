//! The IMC side of the method: plans and requests built as IMC messages
//! (PlanControl / PlanSpecification / PlanManeuver / PlanTransition / Goto /
//! StationKeeping), and IMC observations turned into controller inputs.

use imc_ros2::formation::controller::{Input, LastOutcome, OpMode, PlanState, ReplyType};
use imc_ros2::formation::request::{Command, FormationManeuver, MemberId, PlanSpec};
use imc_ros2::imc::{
    Message, PlanControl, PlanControlState, PlanControlType, PlanSpecification, VehicleState,
};
use imc_ros2::ros::coordinator::formation_msgs::{
    maneuver_to_ros, plan_control_request, plan_to_ros,
};

// The requests are built the way they reach a vehicle in the product: the coordinator's
// ROS request (`formation_msgs`), then the bridge's ROS -> IMC conversion (`imc_mirror`).
// So the harness flies exactly what the ROS path sends, and there is one mapping only.

/// The IMC maneuver message: depth as `z` with `z_units` DEPTH, speed in m/s,
/// roll/pitch/yaw "don't care" (-1).
pub fn maneuver_to_imc(m: &FormationManeuver) -> Message {
    Message::try_from(&maneuver_to_ros(m))
        .expect("a Goto or StationKeeping mirror always converts to IMC")
}

/// The IMC PlanSpecification of a plan: maneuvers in order, chained by
/// `ManeuverIsDone` transitions; the first is the start maneuver.
pub fn plan_to_imc(p: &PlanSpec) -> PlanSpecification {
    PlanSpecification::try_from(&plan_to_ros(p))
        .expect("a plan of Goto and StationKeeping mirrors always converts to IMC")
}

/// The IMC PlanControl REQUEST for a command (flags 0, `info` the command's purpose;
/// the caller fills the header with the vehicle's address).
pub fn plan_control(cmd: &Command) -> PlanControl {
    PlanControl::try_from(&plan_control_request(cmd, 0.0))
        .expect("the coordinator's requests always convert to IMC")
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
