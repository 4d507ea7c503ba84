//! Prints one JSON line per ROS message type the crate mirrors: the ROS type
//! name, a sample value with every field set (as JSON) and the CDR bytes the
//! bridge sends for it (hex). `tests/python/test_cdr.py` builds the same value
//! in rclpy, serialises it with rclpy and compares the bytes.
//!
//! `ros_cdr_samples --decode TYPE HEX` decodes rclpy's bytes with the Rust struct
//! and prints the value as JSON (the other direction).

use anyhow::{Context, bail};
use imc_ros2::ros::cdr::{from_cdr_bytes, to_cdr_bytes};
use imc_ros2::ros::msg::*;
use imc_ros2::ros::std_types::*;
use imc_ros2::ros::viz_types::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

fn header(sec: i32, frame: &str) -> RosHeader {
    RosHeader {
        stamp: Time {
            sec,
            nanosec: 123_456_789,
        },
        frame_id: frame.to_string(),
    }
}

fn goto() -> Goto {
    Goto {
        timeout: 1000,
        lat: 0.7188,
        lon: -0.1519,
        z: 2.5,
        z_units: Goto::Z_UNITS_DEPTH,
        speed: 1.2,
        speed_units: Goto::SPEED_UNITS_METERS_PS,
        roll: -1.0,
        pitch: 0.25,
        yaw: 3.1,
        custom: "a=1;b=2".into(),
    }
}

fn loiter() -> Loiter {
    Loiter {
        timeout: 600,
        lat: 0.71881,
        lon: -0.15195,
        z: 3.0,
        z_units: Loiter::Z_UNITS_ALTITUDE,
        duration: 120,
        speed: 50.0,
        speed_units: Loiter::SPEED_UNITS_PERCENTAGE,
        r#type: Loiter::TYPE_RACETRACK,
        radius: 20.0,
        length: 60.5,
        bearing: 1.5,
        direction: Loiter::DIRECTION_CCLOCKW,
        custom: "k=v".into(),
    }
}

fn station_keeping() -> StationKeeping {
    StationKeeping {
        lat: 0.7189,
        lon: -0.1518,
        z: 0.0,
        z_units: StationKeeping::Z_UNITS_DEPTH,
        radius: 15.0,
        duration: 0,
        speed: 1000.0,
        speed_units: StationKeeping::SPEED_UNITS_RPM,
        custom: String::new(),
    }
}

fn plan_specification() -> PlanSpecification {
    PlanSpecification {
        plan_id: "formation_lauv_1".into(),
        description: "two legs".into(),
        start_man_id: "wp1".into(),
        maneuvers: vec![
            PlanManeuver {
                maneuver_id: "wp1".into(),
                data: Maneuver::goto(goto()),
            },
            PlanManeuver {
                maneuver_id: "wp2".into(),
                data: Maneuver::loiter(loiter()),
            },
            PlanManeuver {
                maneuver_id: "park".into(),
                data: Maneuver::station_keeping(station_keeping()),
            },
        ],
        transitions: vec![
            PlanTransition {
                source_man: "wp1".into(),
                dest_man: "wp2".into(),
                conditions: "ManeuverIsDone".into(),
            },
            PlanTransition {
                source_man: "wp2".into(),
                dest_man: "park".into(),
                conditions: "ManeuverIsDone".into(),
            },
        ],
    }
}

fn plan_control() -> PlanControl {
    PlanControl {
        header: header(1_765_500_000, "lauv_1"),
        r#type: PlanControl::TYPE_SUCCESS,
        op: PlanControl::OP_START,
        request_id: 4242,
        plan_id: "formation_lauv_1".into(),
        flags: PlanControl::FLG_IGNORE_ERRORS,
        plan_specification: vec![plan_specification()],
        maneuver: vec![Maneuver::goto(goto())],
        arg_name: "PlanStatistics".into(),
        info: "wp1: executing maneuver".into(),
        client: "formation_coordinator".into(),
        client_guid: "0110a1b2c3d4e5f60718293a00000103".into(),
    }
}

fn covariance(scale: f64) -> [f64; 36] {
    let mut c = [0.0; 36];
    for (i, v) in c.iter_mut().enumerate() {
        *v = scale * i as f64;
    }
    c
}

/// One line: type name, value as JSON, CDR as hex.
fn line<T: Serialize>(ros_type: &str, value: &T) -> anyhow::Result<String> {
    let cdr = to_cdr_bytes(value)?;
    let hex: String = cdr.iter().map(|b| format!("{b:02x}")).collect();
    Ok(serde_json::json!({ "type": ros_type, "value": value, "cdr": hex }).to_string())
}

fn samples() -> anyhow::Result<Vec<String>> {
    Ok(vec![
        line(
            "imc_ros_msgs/msg/EstimatedState",
            &EstimatedState {
                header: header(1_765_500_001, "lauv_1/ned"),
                lat: 0.718_813_9,
                lon: -0.151_948_1,
                height: 0.5,
                x: 10.25,
                y: -3.5,
                z: 1.75,
                phi: 0.01,
                theta: -0.02,
                psi: 1.57,
                u: 1.2,
                v: 0.1,
                w: -0.05,
                vx: 1.1,
                vy: 0.4,
                vz: 0.02,
                p: 0.001,
                q: 0.002,
                r: 0.003,
                depth: 1.75,
                alt: 18.5,
                latitude: 41.185_092_1,
                longitude: -8.706_041_3,
                absolute_height: 0.487,
            },
        )?,
        line(
            "imc_ros_msgs/msg/VehicleState",
            &VehicleState {
                header: header(1_765_500_002, "lauv_1"),
                op_mode: VehicleState::OP_MODE_MANEUVER,
                error_count: 2,
                error_ents: "GPS,Depth Sensor".into(),
                maneuver_type: 450,
                maneuver_stime: 1_765_499_990.25,
                maneuver_eta: 37,
                control_loops: 0x8000_00c9,
                flags: VehicleState::VFLG_MANEUVER_DONE,
                last_error: "GPS: no fix".into(),
                last_error_time: 1_765_499_000.5,
            },
        )?,
        line(
            "imc_ros_msgs/msg/PlanControlState",
            &PlanControlState {
                header: header(1_765_500_003, "lauv_1"),
                state: PlanControlState::STATE_EXECUTING,
                plan_id: "formation_lauv_1".into(),
                plan_eta: 321,
                plan_progress: 42.5,
                man_id: "wp1".into(),
                man_type: 450,
                man_eta: 65535,
                last_outcome: PlanControlState::LPO_FAILURE,
            },
        )?,
        line("imc_ros_msgs/msg/Goto", &goto())?,
        line("imc_ros_msgs/msg/Loiter", &loiter())?,
        line("imc_ros_msgs/msg/StationKeeping", &station_keeping())?,
        line("imc_ros_msgs/msg/Maneuver", &Maneuver::loiter(loiter()))?,
        line(
            "imc_ros_msgs/msg/PlanManeuver",
            &PlanManeuver {
                maneuver_id: "x".into(),
                data: Maneuver::goto(goto()),
            },
        )?,
        line(
            "imc_ros_msgs/msg/PlanTransition",
            &PlanTransition {
                source_man: "a".into(),
                dest_man: "_done_".into(),
                conditions: "c".into(),
            },
        )?,
        line("imc_ros_msgs/msg/PlanSpecification", &plan_specification())?,
        line("imc_ros_msgs/msg/PlanControl", &plan_control())?,
        line("imc_ros_msgs/msg/PlanControl", &PlanControl::default())?,
        line(
            "imc_ros_msgs/msg/LinkState",
            &LinkState {
                header: header(1_765_500_004, ""),
                vehicle: "lauv_1".into(),
                url: "tcp://127.0.0.1:6006".into(),
                connected: true,
                up: false,
                vehicle_name: "lauv-simulator-1".into(),
                vehicle_imc_id: 0x00d1,
                bridge_imc_id: 0x4001,
                last_rx_age: 0.75,
                rx_packets: 1_000_000_000_001,
                tx_packets: 17,
                crc_errors: 3,
                resync_bytes: 99,
                reconnects: 1,
                retries: 2,
            },
        )?,
        line(
            "imc_ros_msgs/msg/ImcRaw",
            &ImcRaw {
                header: header(1_765_500_005, "lauv_1"),
                mgid: 350,
                timestamp: 1_765_500_005.123_456_7,
                src: 0x00d1,
                src_ent: 7,
                dst: 0xffff,
                dst_ent: 0xff,
                payload: vec![0, 1, 2, 0xfe, 0x54, 0xff],
            },
        )?,
        line(
            "imc_ros_msgs/msg/FormationMember",
            &FormationMember {
                name: "lauv_2".into(),
                role: FormationMember::ROLE_SLAVE,
                behaviour: FormationMember::BEHAVIOUR_FORMATION_PRESERVATION,
                progress: 33.25,
                distance_to_master: 27.9,
                desired_distance: 28.28,
                error: 1.5,
                epsilon: 5.66,
                link_ok: true,
            },
        )?,
        line(
            "imc_ros_msgs/msg/FormationStatus",
            &FormationStatus {
                header: header(1_765_500_006, "map"),
                phase: FormationStatus::PHASE_RUNNING,
                mission_id: "triangle".into(),
                members: vec![
                    FormationMember {
                        name: "lauv_1".into(),
                        role: FormationMember::ROLE_MASTER,
                        behaviour: FormationMember::BEHAVIOUR_PATH_FOLLOWING,
                        progress: 35.0,
                        link_ok: true,
                        ..FormationMember::default()
                    },
                    FormationMember {
                        name: "lauv_2".into(),
                        role: FormationMember::ROLE_SLAVE,
                        behaviour: FormationMember::BEHAVIOUR_COLLISION_AVOIDANCE,
                        progress: -1.0,
                        distance_to_master: 3.5,
                        desired_distance: 20.0,
                        error: 16.5,
                        epsilon: 4.0,
                        link_ok: false,
                    },
                ],
                team_progress: -1.0,
                team_eta: 812.5,
            },
        )?,
        line(
            "imc_ros_msgs/msg/FormationEvent",
            &FormationEvent {
                header: header(1_765_500_007, ""),
                kind: FormationEvent::STRATEGY_CS5,
                vehicles: vec!["lauv_1".into(), "lauv_3".into()],
                text: "master waits for lauv_2; lauv_3 waits too".into(),
            },
        )?,
        line(
            "imc_ros_msgs/srv/PlanControl_Request",
            &PlanControlRequest {
                op: PlanControl::OP_LOAD,
                plan_id: "p".into(),
                flags: PlanControl::FLG_CALIBRATE,
                plan_specification: vec![plan_specification()],
                maneuver: vec![],
                timeout: 2.5,
            },
        )?,
        line(
            "imc_ros_msgs/srv/PlanControl_Response",
            &PlanControlResponse {
                success: false,
                error: PlanControlResponse::ERROR_TIMEOUT,
                r#type: PlanControl::TYPE_FAILURE,
                info: "no reply after 3 attempts".into(),
                request_id: 7,
                attempts: 3,
                replies: vec![plan_control()],
            },
        )?,
        line(
            "imc_ros_msgs/srv/LoadMission_Request",
            &LoadMissionRequest {
                mission_yaml: "name: t\nteam: []\n".into(),
            },
        )?,
        line(
            "imc_ros_msgs/srv/LoadMission_Response",
            &LoadMissionResponse {
                success: false,
                errors: vec!["speed: must be > 0".into(), "x".into()],
            },
        )?,
        line(
            "imc_ros_msgs/srv/TeamMember_Request",
            &TeamMemberRequest {
                vehicle: "lauv_3".into(),
            },
        )?,
        line(
            "imc_ros_msgs/srv/TeamMember_Response",
            &TeamMemberResponse {
                success: false,
                message: "detach: the master cannot be detached".into(),
            },
        )?,
        line(
            "sensor_msgs/msg/NavSatFix",
            &NavSatFix {
                header: header(1_765_500_008, "lauv_1/base_link"),
                status: NavSatStatus {
                    status: NavSatStatus::STATUS_FIX,
                    service: NavSatStatus::SERVICE_GPS,
                },
                latitude: 41.185_092_1,
                longitude: -8.706_041_3,
                altitude: 0.487,
                position_covariance: [1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.5],
                position_covariance_type: NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN,
            },
        )?,
        line(
            "nav_msgs/msg/Odometry",
            &Odometry {
                header: header(1_765_500_009, "lauv_1/odom"),
                child_frame_id: "lauv_1/base_link".into(),
                pose: PoseWithCovariance {
                    pose: Pose {
                        position: Point {
                            x: 1.5,
                            y: -2.25,
                            z: -3.0,
                        },
                        orientation: Quaternion {
                            x: 0.1,
                            y: 0.2,
                            z: 0.3,
                            w: 0.927_361_8,
                        },
                    },
                    covariance: covariance(0.5),
                },
                twist: TwistWithCovariance {
                    twist: Twist {
                        linear: Vector3 {
                            x: 1.0,
                            y: 0.5,
                            z: -0.25,
                        },
                        angular: Vector3 {
                            x: 0.01,
                            y: -0.02,
                            z: 0.03,
                        },
                    },
                    covariance: covariance(-0.25),
                },
            },
        )?,
        line(
            "nav_msgs/msg/Path",
            &Path {
                header: header(1_765_500_010, "map"),
                poses: vec![
                    PoseStamped {
                        header: header(1, "map"),
                        pose: Pose::default(),
                    },
                    PoseStamped {
                        header: header(2, "map"),
                        pose: Pose {
                            position: Point {
                                x: 10.0,
                                y: 20.0,
                                z: 0.0,
                            },
                            orientation: Quaternion::default(),
                        },
                    },
                ],
            },
        )?,
        line(
            "diagnostic_msgs/msg/DiagnosticArray",
            &DiagnosticArray {
                header: header(1_765_500_011, ""),
                status: vec![DiagnosticStatus {
                    level: DiagnosticStatus::WARN,
                    name: "imc_bridge: lauv_1 link".into(),
                    message: "no data for 3.2 s".into(),
                    hardware_id: "lauv-simulator-1 (0x00d1)".into(),
                    values: vec![
                        KeyValue {
                            key: "rx_packets".into(),
                            value: "100".into(),
                        },
                        KeyValue {
                            key: "url".into(),
                            value: "tcp://127.0.0.1:6006".into(),
                        },
                    ],
                }],
            },
        )?,
        line(
            "tf2_msgs/msg/TFMessage",
            &TFMessage {
                transforms: vec![
                    TransformStamped {
                        header: header(1_765_500_012, "map"),
                        child_frame_id: "lauv_1/odom".into(),
                        transform: Transform {
                            translation: Vector3 {
                                x: 12.5,
                                y: -3.25,
                                z: 0.125,
                            },
                            rotation: Quaternion {
                                x: 0.0,
                                y: 0.0,
                                z: 0.6,
                                w: 0.8,
                            },
                        },
                    },
                    TransformStamped {
                        header: header(1_765_500_013, "lauv_1/odom"),
                        child_frame_id: "lauv_1/base_link".into(),
                        transform: Transform::default(),
                    },
                ],
            },
        )?,
        line(
            "visualization_msgs/msg/MarkerArray",
            &MarkerArray {
                markers: vec![
                    Marker {
                        header: header(0, "formation"),
                        action: Marker::DELETEALL,
                        ..Default::default()
                    },
                    Marker {
                        header: header(1_765_500_014, "formation"),
                        ns: "paths".into(),
                        id: 2,
                        r#type: Marker::LINE_STRIP,
                        action: Marker::ADD,
                        pose: Pose {
                            position: Point {
                                x: 1.0,
                                y: 2.0,
                                z: 3.0,
                            },
                            orientation: Quaternion::default(),
                        },
                        scale: Vector3 {
                            x: 0.5,
                            y: 0.25,
                            z: 4.0,
                        },
                        color: ColorRGBA {
                            r: 0.1,
                            g: 0.8,
                            b: 0.2,
                            a: 0.6,
                        },
                        lifetime: Duration {
                            sec: 3,
                            nanosec: 500,
                        },
                        frame_locked: true,
                        points: vec![
                            Point {
                                x: -1.5,
                                y: 0.5,
                                z: 0.0,
                            },
                            Point {
                                x: 10.0,
                                y: 20.0,
                                z: -2.0,
                            },
                        ],
                        colors: vec![ColorRGBA {
                            r: 1.0,
                            g: 0.5,
                            b: 0.0,
                            a: 1.0,
                        }],
                        texture_resource: "file:///t.png".into(),
                        texture: CompressedImage {
                            header: header(5, "cam"),
                            format: "png".into(),
                            data: vec![1, 2, 3],
                        },
                        uv_coordinates: vec![UVCoordinate { u: 0.25, v: 0.75 }],
                        text: "lauv_2 (waiting)".into(),
                        mesh_resource: "package://m/x.dae".into(),
                        mesh_file: MeshFile {
                            filename: "x.stl".into(),
                            data: vec![9, 8],
                        },
                        mesh_use_embedded_materials: true,
                    },
                ],
            },
        )?,
        line(
            "std_msgs/msg/String",
            &StdString {
                data: r#"{"time":1765500000.5,"vehicle":"lauv_1","action":"forwarded"}"#.into(),
            },
        )?,
        line("std_srvs/srv/Trigger_Request", &TriggerRequest::default())?,
        line(
            "std_srvs/srv/Trigger_Response",
            &TriggerResponse {
                success: true,
                message: "plan stopped".into(),
            },
        )?,
    ])
}

fn decode<T: DeserializeOwned + Serialize>(bytes: &[u8]) -> anyhow::Result<String> {
    let v: T = from_cdr_bytes(bytes)?;
    Ok(serde_json::to_string(&v)?)
}

fn decode_any(ros_type: &str, bytes: &[u8]) -> anyhow::Result<String> {
    match ros_type {
        "imc_ros_msgs/msg/EstimatedState" => decode::<EstimatedState>(bytes),
        "imc_ros_msgs/msg/VehicleState" => decode::<VehicleState>(bytes),
        "imc_ros_msgs/msg/PlanControlState" => decode::<PlanControlState>(bytes),
        "imc_ros_msgs/msg/Goto" => decode::<Goto>(bytes),
        "imc_ros_msgs/msg/Loiter" => decode::<Loiter>(bytes),
        "imc_ros_msgs/msg/StationKeeping" => decode::<StationKeeping>(bytes),
        "imc_ros_msgs/msg/Maneuver" => decode::<Maneuver>(bytes),
        "imc_ros_msgs/msg/PlanManeuver" => decode::<PlanManeuver>(bytes),
        "imc_ros_msgs/msg/PlanTransition" => decode::<PlanTransition>(bytes),
        "imc_ros_msgs/msg/PlanSpecification" => decode::<PlanSpecification>(bytes),
        "imc_ros_msgs/msg/PlanControl" => decode::<PlanControl>(bytes),
        "imc_ros_msgs/msg/LinkState" => decode::<LinkState>(bytes),
        "imc_ros_msgs/msg/ImcRaw" => decode::<ImcRaw>(bytes),
        "imc_ros_msgs/msg/FormationMember" => decode::<FormationMember>(bytes),
        "imc_ros_msgs/msg/FormationStatus" => decode::<FormationStatus>(bytes),
        "imc_ros_msgs/msg/FormationEvent" => decode::<FormationEvent>(bytes),
        "imc_ros_msgs/srv/PlanControl_Request" => decode::<PlanControlRequest>(bytes),
        "imc_ros_msgs/srv/PlanControl_Response" => decode::<PlanControlResponse>(bytes),
        "imc_ros_msgs/srv/LoadMission_Request" => decode::<LoadMissionRequest>(bytes),
        "imc_ros_msgs/srv/LoadMission_Response" => decode::<LoadMissionResponse>(bytes),
        "imc_ros_msgs/srv/TeamMember_Request" => decode::<TeamMemberRequest>(bytes),
        "imc_ros_msgs/srv/TeamMember_Response" => decode::<TeamMemberResponse>(bytes),
        "sensor_msgs/msg/NavSatFix" => decode::<NavSatFix>(bytes),
        "nav_msgs/msg/Odometry" => decode::<Odometry>(bytes),
        "nav_msgs/msg/Path" => decode::<Path>(bytes),
        "diagnostic_msgs/msg/DiagnosticArray" => decode::<DiagnosticArray>(bytes),
        "tf2_msgs/msg/TFMessage" => decode::<TFMessage>(bytes),
        "visualization_msgs/msg/MarkerArray" => decode::<MarkerArray>(bytes),
        "std_msgs/msg/String" => decode::<StdString>(bytes),
        "std_srvs/srv/Trigger_Request" => decode::<TriggerRequest>(bytes),
        "std_srvs/srv/Trigger_Response" => decode::<TriggerResponse>(bytes),
        other => bail!("unknown type {other}"),
    }
}

fn unhex(s: &str) -> anyhow::Result<Vec<u8>> {
    let s = s.trim();
    if !s.len().is_multiple_of(2) {
        bail!("odd hex length");
    }
    (0..s.len())
        .step_by(2)
        .map(|i| {
            let pair = s.get(i..i + 2).context("hex")?;
            u8::from_str_radix(pair, 16).context("bad hex digit")
        })
        .collect()
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => {
            for l in samples()? {
                println!("{l}");
            }
        }
        [flag, ros_type, hex] if flag == "--decode" => {
            println!("{}", decode_any(ros_type, &unhex(hex)?)?)
        }
        _ => bail!("usage: ros_cdr_samples [--decode TYPE HEX]"),
    }
    Ok(())
}
