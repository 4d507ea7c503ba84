//! The schema registry matches the Rust message structs byte for byte: a
//! value serialised by the `ros` structs decodes with the registry's schema
//! and re-encodes to the same bytes, for every type the project publishes.
#![allow(clippy::unwrap_used)]

use std::fmt::Debug;

use imc_ros2::bag::msgdef::parse_schema;
use imc_ros2::bag::{BagValue, SchemaRegistry, cdr};
use imc_ros2::ros::RosType;
use imc_ros2::ros::cdr::{from_cdr_bytes, to_cdr_bytes};
use imc_ros2::ros::msg::*;
use imc_ros2::ros::std_types::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

fn check<T: Serialize + DeserializeOwned + RosType + PartialEq + Debug>(value: T) -> BagValue {
    let registry = SchemaRegistry::with_known_types();
    let name = format!("{}/msg/{}", T::PACKAGE, T::NAME);
    let text = registry.schema_text(&name).unwrap();
    let schema = parse_schema(&name, &text).unwrap();
    let bytes = to_cdr_bytes(&value).unwrap();
    let decoded = cdr::decode(&schema, &bytes).unwrap();
    let again = cdr::encode(&schema, &decoded).unwrap();
    assert_eq!(again, bytes, "{name}: schema and struct disagree");
    let back: T = from_cdr_bytes(&again).unwrap();
    assert_eq!(back, value);
    // The zero value of the schema is a valid sample of the struct too.
    let zero = cdr::encode(&schema, &BagValue::zero(&schema, &name).unwrap()).unwrap();
    from_cdr_bytes::<T>(&zero).unwrap();
    decoded
}

fn header(sec: i32, frame: &str) -> RosHeader {
    RosHeader {
        stamp: Time {
            sec,
            nanosec: 250_000_000,
        },
        frame_id: frame.into(),
    }
}

#[test]
fn standard_types_match_the_structs() {
    let mut fix = NavSatFix {
        header: header(7, "wgs84"),
        latitude: 41.18,
        longitude: -8.7,
        altitude: 3.5,
        ..Default::default()
    };
    fix.status.status = -1;
    fix.status.service = 1;
    fix.position_covariance[4] = 2.0;
    fix.position_covariance_type = 2;
    let v = check(fix);
    assert_eq!(v.path("status.status"), Some(&BagValue::Int(-1)));
    assert_eq!(v.stamp_ns("header.stamp"), Some(7_250_000_000));

    let mut odom = Odometry {
        header: header(1, "lauv_1/odom"),
        child_frame_id: "lauv_1/base_link".into(),
        ..Default::default()
    };
    odom.pose.pose.position.x = 10.0;
    odom.pose.covariance[35] = 0.5;
    odom.twist.twist.linear.x = 1.2;
    let v = check(odom);
    assert_eq!(v.path("twist.twist.linear.x").unwrap().as_f64(), Some(1.2));

    let mut pose = PoseStamped {
        header: header(2, "map"),
        ..Default::default()
    };
    pose.pose.position.y = -4.0;
    check(Path {
        header: header(2, "map"),
        poses: vec![pose.clone(), pose],
    });
    check(DiagnosticArray {
        header: header(3, ""),
        status: vec![DiagnosticStatus {
            level: 2,
            name: "lauv_1: link".into(),
            message: "down".into(),
            hardware_id: "lauv-xplore-1".into(),
            values: vec![KeyValue {
                key: "rx".into(),
                value: "0".into(),
            }],
        }],
    });
}

#[test]
fn own_types_match_the_structs() {
    let registry = SchemaRegistry::with_known_types();
    let own: Vec<&str> = registry
        .type_names()
        .filter(|n| n.starts_with("imc_ros_msgs/"))
        .collect();
    assert!(
        own.len() >= 10,
        "imc_ros_msgs types in the registry: {own:?}"
    );
    let v = check(FormationStatus {
        header: header(5, "map"),
        phase: FormationStatus::PHASE_RUNNING,
        mission_id: "m1".into(),
        members: vec![
            FormationMember {
                name: "lauv_1".into(),
                role: FormationMember::ROLE_MASTER,
                progress: 12.5,
                link_ok: true,
                ..Default::default()
            },
            FormationMember {
                name: "lauv_2".into(),
                role: FormationMember::ROLE_SLAVE,
                progress: 11.0,
                distance_to_master: 27.0,
                desired_distance: 28.28,
                error: 1.28,
                epsilon: 5.66,
                link_ok: true,
                ..Default::default()
            },
        ],
        team_progress: 11.0,
        team_eta: 300.0,
    });
    let members = v.path("members").unwrap().as_array().unwrap();
    assert_eq!(members[1].path("epsilon").unwrap().as_f64(), Some(5.66));
    check(FormationEvent {
        header: header(6, ""),
        kind: FormationEvent::STRATEGY_CS1,
        vehicles: vec!["lauv_1".into(), "lauv_3".into()],
        text: "master waits".into(),
    });
    check(EstimatedState {
        header: header(1, ""),
        lat: 0.7,
        u: 1.0,
        latitude: 41.0,
        ..Default::default()
    });
    check(VehicleState {
        last_error: "x".into(),
        maneuver_eta: 3,
        ..Default::default()
    });
    check(PlanControlState {
        plan_id: "p".into(),
        plan_progress: 50.0,
        ..Default::default()
    });
    check(LinkState {
        vehicle: "lauv_1".into(),
        connected: true,
        rx_packets: 99,
        ..Default::default()
    });
    check(ImcRaw {
        mgid: 350,
        payload: vec![1, 2, 3],
        ..Default::default()
    });
    check(PlanControl::default());
}
