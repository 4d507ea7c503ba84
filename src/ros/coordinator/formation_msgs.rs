//! Pure translations between the formation core's domain types and the ROS
//! messages of the coordinator: commands out as `imc_ros_msgs/PlanControl`
//! requests, bridge telemetry in as controller inputs, the status as
//! `FormationStatus`, planned paths as `nav_msgs/Path`. Events as
//! `FormationEvent`, with the text the operator reads, are in
//! [`super::mission_log`].

use crate::formation::controller::{
    Behaviour, EventKind, Input, LastOutcome, OpMode, Phase, PlanState, ReplyType, Status,
    Strategy, course_over_ground,
};
use crate::formation::mission::Role;
use crate::formation::request::MANEUVER_IS_DONE;
use crate::formation::request::{
    Command, CommandKind, FormationManeuver, MemberId, PlanOp, PlanSpec,
};
use crate::geo::{Wgs84, displacement};
use crate::ros::msg::Maneuver as RosManeuver;
use crate::ros::msg::{
    EstimatedState, FormationMember, FormationStatus, Goto, PlanControl, PlanControlState,
    PlanManeuver, PlanSpecification, PlanTransition, StationKeeping, VehicleState,
};
use crate::ros::std_types::{Path, Point, Pose, PoseStamped, Quaternion, RosHeader, Time};

/// Frame of the published paths: ENU metres with its origin at the master's first
/// waypoint (A) on the surface (x east, y north, z up).
pub const PATH_FRAME: &str = "formation";

/// A ROS header stamped `now` (s since the Unix epoch).
pub fn header(now: f64, frame_id: &str) -> RosHeader {
    RosHeader {
        stamp: Time::from_secs_f64(now),
        frame_id: frame_id.to_owned(),
    }
}

/// The IMC maneuver of a plan step as its ROS mirror (depth as z DEPTH, m/s,
/// roll/pitch/yaw "don't care").
pub fn maneuver_to_ros(m: &FormationManeuver) -> RosManeuver {
    match *m {
        FormationManeuver::Goto {
            target,
            depth,
            speed,
        } => RosManeuver::goto(Goto {
            timeout: 0,
            lat: target.lat,
            lon: target.lon,
            z: depth as f32,
            z_units: Goto::Z_UNITS_DEPTH,
            speed: speed as f32,
            speed_units: Goto::SPEED_UNITS_METERS_PS,
            roll: -1.0,
            pitch: -1.0,
            yaw: -1.0,
            custom: String::new(),
        }),
        FormationManeuver::StationKeeping {
            center,
            depth,
            radius,
            duration,
            speed,
        } => RosManeuver::station_keeping(StationKeeping {
            lat: center.lat,
            lon: center.lon,
            z: depth as f32,
            z_units: StationKeeping::Z_UNITS_DEPTH,
            radius: radius as f32,
            duration,
            speed: speed as f32,
            speed_units: StationKeeping::SPEED_UNITS_METERS_PS,
            custom: String::new(),
        }),
    }
}

/// A plan as `imc_ros_msgs/PlanSpecification`: maneuvers in order chained by
/// `ManeuverIsDone` transitions, the first is the start maneuver.
pub fn plan_to_ros(p: &PlanSpec) -> PlanSpecification {
    PlanSpecification {
        plan_id: p.plan_id.clone(),
        description: p.description.clone(),
        start_man_id: p
            .maneuvers
            .first()
            .map(|(id, _)| id.clone())
            .unwrap_or_default(),
        maneuvers: p
            .maneuvers
            .iter()
            .map(|(id, m)| PlanManeuver {
                maneuver_id: id.clone(),
                data: maneuver_to_ros(m),
            })
            .collect(),
        transitions: p
            .maneuvers
            .windows(2)
            .map(|w| PlanTransition {
                source_man: w[0].0.clone(),
                dest_man: w[1].0.clone(),
                conditions: MANEUVER_IS_DONE.to_owned(),
            })
            .collect(),
    }
}

/// What a command is for, in the operator's words (also the request's `info`).
pub fn command_purpose(kind: CommandKind) -> String {
    match kind {
        CommandKind::Load => "load mission plan".into(),
        CommandKind::Prepare => "get in formation (X, A)".into(),
        CommandKind::Mission => "start mission plan".into(),
        CommandKind::Resume { from_wp } => format!("resume from WP {from_wp}"),
        CommandKind::Wait => "wait for the formation".into(),
        CommandKind::Retreat => "collision avoidance retreat".into(),
        CommandKind::SpeedChange { from_wp } => format!("speed change from WP {from_wp}"),
        CommandKind::SafeStop => "safe stop".into(),
    }
}

/// IMC name of a PlanControl op.
pub fn op_name(op: PlanOp) -> &'static str {
    match op {
        PlanOp::Start => "START",
        PlanOp::Stop => "STOP",
        PlanOp::Load => "LOAD",
    }
}

/// The `imc_ros_msgs/PlanControl` REQUEST for a controller command, stamped `now`.
pub fn plan_control_request(cmd: &Command, now: f64) -> PlanControl {
    PlanControl {
        header: header(now, ""),
        r#type: PlanControl::TYPE_REQUEST,
        op: match cmd.op {
            PlanOp::Start => PlanControl::OP_START,
            PlanOp::Stop => PlanControl::OP_STOP,
            PlanOp::Load => PlanControl::OP_LOAD,
        },
        request_id: cmd.request_id,
        plan_id: cmd.plan_id.clone(),
        flags: 0,
        plan_specification: cmd.arg.iter().map(plan_to_ros).collect(),
        maneuver: Vec::new(),
        arg_name: if cmd.arg.is_some() {
            "PlanSpecification".into()
        } else {
            String::new()
        },
        info: command_purpose(cmd.kind),
        client: CLIENT_NAME.into(),
        // Ignored in requests: the bridge reads the writer GUID from DDS.
        client_guid: String::new(),
    }
}

/// The coordinator's `client` name in its requests (replies to it echo it; it matches
/// them on its publishers' GUIDs, see `core`).
pub const CLIENT_NAME: &str = "formation_coordinator";

/// Navigation input from the bridge's EstimatedState (absolute position from the
/// degrees fields; speed and course over ground from vx/vy; heading psi; forward
/// speed u). `None` when the
/// position is not a valid latitude/longitude.
pub fn navigation_input(member: MemberId, es: &EstimatedState) -> Option<Input<'static>> {
    let position = Wgs84::try_from_degrees(es.latitude, es.longitude, 0.0).ok()?;
    Some(Input::Navigation {
        member,
        position,
        speed: f64::from(es.vx).hypot(f64::from(es.vy)),
        course: course_over_ground(f64::from(es.vx), f64::from(es.vy), f64::from(es.psi)),
        psi: f64::from(es.psi),
        u: f64::from(es.u),
    })
}

/// Input from the bridge's VehicleState.
pub fn vehicle_state_input(member: MemberId, vs: &VehicleState) -> Input<'static> {
    Input::VehicleState {
        member,
        op_mode: OpMode::from_imc(vs.op_mode),
    }
}

/// Input from the bridge's PlanControlState.
pub fn plan_control_state_input(member: MemberId, pcs: &PlanControlState) -> Input<'_> {
    Input::PlanControlState {
        member,
        state: PlanState::from_imc(pcs.state),
        plan_id: &pcs.plan_id,
        plan_progress: f64::from(pcs.plan_progress),
        plan_eta: f64::from(pcs.plan_eta),
        last_outcome: LastOutcome::from_imc(pcs.last_outcome),
    }
}

/// Reply type of a message on `imc/plan_control_reply`; `None` for a REQUEST
/// (nothing to follow) or an unknown type.
pub fn reply_type(pc: &PlanControl) -> Option<ReplyType> {
    match pc.r#type {
        PlanControl::TYPE_SUCCESS => Some(ReplyType::Success),
        PlanControl::TYPE_FAILURE => Some(ReplyType::Failure),
        PlanControl::TYPE_IN_PROGRESS => Some(ReplyType::InProgress),
        _ => None,
    }
}

/// `FormationStatus.phase` of a controller phase.
pub fn phase_code(p: Phase) -> u8 {
    match p {
        Phase::Loaded => FormationStatus::PHASE_LOADED,
        Phase::Preparing => FormationStatus::PHASE_PREPARING,
        Phase::Ready => FormationStatus::PHASE_PREPARED,
        Phase::Running => FormationStatus::PHASE_RUNNING,
        Phase::Done => FormationStatus::PHASE_DONE,
        Phase::Aborted => FormationStatus::PHASE_ABORTED,
    }
}

/// Lower-case name of a phase (logs, summary).
pub fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::Loaded => "loaded",
        Phase::Preparing => "preparing",
        Phase::Ready => "ready",
        Phase::Running => "running",
        Phase::Done => "done",
        Phase::Aborted => "aborted",
    }
}

/// The status message: `None` controller = idle (no mission).
pub fn status_message(now: f64, mission_id: &str, status: Option<&Status>) -> FormationStatus {
    let Some(s) = status else {
        return FormationStatus {
            header: header(now, ""),
            phase: FormationStatus::PHASE_IDLE,
            mission_id: String::new(),
            members: Vec::new(),
            team_progress: -1.0,
            team_eta: -1.0,
        };
    };
    let running = matches!(s.phase, Phase::Running | Phase::Done);
    FormationStatus {
        header: header(now, ""),
        phase: phase_code(s.phase),
        mission_id: mission_id.to_owned(),
        members: s
            .members
            .iter()
            .map(|m| FormationMember {
                name: m.name.clone(),
                role: match m.role {
                    Role::Master => FormationMember::ROLE_MASTER,
                    Role::Slave => FormationMember::ROLE_SLAVE,
                },
                behaviour: if m.finished {
                    FormationMember::BEHAVIOUR_DONE
                } else if !m.active || !running {
                    FormationMember::BEHAVIOUR_IDLE
                } else {
                    match m.behaviour {
                        Behaviour::PathFollowing => FormationMember::BEHAVIOUR_PATH_FOLLOWING,
                        Behaviour::Waiting(_) => FormationMember::BEHAVIOUR_FORMATION_PRESERVATION,
                        Behaviour::CollisionAvoidance { .. } => {
                            FormationMember::BEHAVIOUR_COLLISION_AVOIDANCE
                        }
                    }
                },
                progress: if m.progress.is_finite() {
                    m.progress as f32
                } else {
                    -1.0
                },
                distance_to_master: m.distance_to_master,
                desired_distance: m.desired_distance,
                error: m.error,
                epsilon: m.epsilon,
                link_ok: m.link_ok,
            })
            .collect(),
        team_progress: if s.team_progress.is_finite() {
            s.team_progress as f32
        } else {
            -1.0
        },
        team_eta: if s.team_eta.is_finite() {
            s.team_eta
        } else {
            -1.0
        },
    }
}

/// Short name of a strategy ("CS1".."CS5").
pub fn strategy_name(s: Strategy) -> &'static str {
    match s {
        Strategy::Cs1 => "CS1",
        Strategy::Cs2 => "CS2",
        Strategy::Cs3 => "CS3",
        Strategy::Cs4 => "CS4",
        Strategy::Cs5 => "CS5",
    }
}

/// Stable short name of an event kind (summary JSON, tests).
pub fn event_name(k: &EventKind) -> &'static str {
    match k {
        EventKind::Phase { .. } => "phase",
        EventKind::Arrived { .. } => "arrived",
        EventKind::Released { .. } => "released",
        EventKind::StartSkew { .. } => "start_skew",
        EventKind::Tc1Violated { .. } => "tc1_violated",
        EventKind::Tc1Restored { .. } => "tc1_restored",
        EventKind::Strategy { strategy, .. } => match strategy {
            Strategy::Cs1 => "cs1",
            Strategy::Cs2 => "cs2",
            Strategy::Cs3 => "cs3",
            Strategy::Cs4 => "cs4",
            Strategy::Cs5 => "cs5",
        },
        EventKind::Resumed { .. } => "resumed",
        EventKind::MasterWaitTimeout { .. } => "master_wait_timeout",
        EventKind::Lagging { .. } => "lagging",
        EventKind::Tc2Violated { .. } => "tc2",
        EventKind::Tc2Cleared { .. } => "tc2_cleared",
        EventKind::SpeedChanged { .. } => "speed_changed",
        EventKind::Finished { .. } => "finished",
        EventKind::MemberFault { .. } => "fault",
        EventKind::Link { .. } => "link",
        EventKind::Detached { .. } => "detached",
        EventKind::Attached { .. } => "attached",
        EventKind::Infeasible { .. } => "infeasible",
        EventKind::CommandFailed { .. } => "command_failed",
        EventKind::Aborted { .. } => "aborted",
    }
}

/// A member's planned path (lead-in X first, then its waypoints) as
/// `nav_msgs/Path` in [`PATH_FRAME`] with origin `origin`.
pub fn path_message(now: f64, origin: Wgs84, lead_in: Wgs84, waypoints: &[Wgs84]) -> Path {
    let poses = std::iter::once(&lead_in)
        .chain(waypoints.iter())
        .map(|p| {
            let ned = displacement(origin, Wgs84 { height: 0.0, ..*p });
            PoseStamped {
                header: header(now, PATH_FRAME),
                pose: Pose {
                    position: Point {
                        x: ned.east,
                        y: ned.north,
                        z: -ned.down,
                    },
                    orientation: Quaternion::default(),
                },
            }
        })
        .collect();
    Path {
        header: header(now, PATH_FRAME),
        poses,
    }
}
