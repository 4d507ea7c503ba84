//! The bridge's geofence against lauv_sim, seen by a Rust ROS peer (loopback,
//! a leased DDS domain): a plan leaving the operating area or starting too far
//! from the vehicle is rejected with the maneuver named and never reaches the
//! vehicle; a vehicle driven out of its area by another IMC client (as Neptus
//! could) is parked once, with a GEOFENCE_BREACH event.
#![allow(clippy::unwrap_used)]

mod dds_domain;
mod ros_common;

use std::time::Duration;

use imc_ros2::imc::{self, Message};
use imc_ros2::link::{self, LinkConfig};
use imc_ros2::ros::bridge::fence::{AreaConfig, CircleConfig, FenceConfig};
use imc_ros2::ros::msg::*;
use imc_ros2::ros::qos;
use imc_ros2::ros::std_types::*;
use ros_common::*;

const WAIT: Duration = Duration::from_secs(30);

fn goto(north_m: f64, east_m: f64) -> Maneuver {
    goto_near_start(north_m, east_m, 1.5)
}

/// A circle whose centre is 100 m south of the start and whose edge is 5 m
/// north of it: the vehicle starts just inside.
fn fence() -> FenceConfig {
    let c = near_start(-100.0, 0.0);
    FenceConfig {
        area: Some(AreaConfig {
            circle: Some(CircleConfig {
                lat_deg: c.lat_deg(),
                lon_deg: c.lon_deg(),
                radius_m: 105.0,
            }),
            polygon: None,
        }),
        max_first_waypoint_distance_m: Some(150.0),
        breach_margin_m: 2.0,
        park_on_breach: true,
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn plans_leaving_the_area_are_rejected_and_a_vehicle_outside_is_parked() {
    let d = domain();
    let sim = start_sim("lauv-sim-fence").await;
    let tap = Tap::connect(sim.tcp_addr()).await;
    let _bridge = start_bridge(
        d,
        bridge_settings("lauv_f", sim.tcp_addr(), |b| b.fence = fence()),
    );
    let mut peer = Peer::new(d);
    let pcs = peer.collect::<PlanControlState>("/lauv_f/imc/plan_control_state", qos::latched());
    let events = peer.collect::<FormationEvent>("/formation/events", qos::commands());
    let replies = peer.collect::<PlanControl>("/lauv_f/imc/plan_control_reply", qos::commands());
    let requests =
        peer.publisher::<PlanControl>("/lauv_f/imc/plan_control_request", qos::commands());
    let client = pc_client(&mut peer, "lauv_f");
    let fixes = peer.collect::<NavSatFix>("/lauv_f/fix", qos::telemetry());
    pcs.wait_for("vehicle ready", WAIT, |s| {
        s.state == PlanControlState::STATE_READY
    })
    .await;
    fixes.wait_for("a position", WAIT, |_| true).await;

    // Service: the second maneuver is 200 m north, outside.
    let spec = two_maneuver_plan("out", goto(-50.0, 0.0), goto(200.0, 0.0));
    let r = call(
        &peer,
        &client,
        PlanControlRequest {
            op: PlanControl::OP_START,
            plan_id: "out".into(),
            plan_specification: vec![spec],
            ..Default::default()
        },
    )
    .await;
    assert_eq!(r.error, PlanControlResponse::ERROR_REJECTED, "{r:?}");
    assert!(
        r.info.contains("maneuvers[1]")
            && r.info.contains("\"wp2\"")
            && r.info.contains("outside the operating area"),
        "{}",
        r.info
    );
    // Service: inside the area, but 190 m from the vehicle (at most 150).
    let r = call(
        &peer,
        &client,
        PlanControlRequest {
            op: PlanControl::OP_START,
            plan_id: "far".into(),
            maneuver: vec![goto(-190.0, 0.0)],
            ..Default::default()
        },
    )
    .await;
    assert_eq!(r.error, PlanControlResponse::ERROR_REJECTED, "{r:?}");
    assert!(r.info.contains("from the vehicle"), "{}", r.info);
    // Topic: the coordinator's channel gets a FAILURE reply naming the maneuver.
    tokio::time::timeout(WAIT, requests.wait_for_subscription(&peer.node))
        .await
        .unwrap();
    requests
        .publish(PlanControl {
            request_id: 900,
            plan_id: "north".into(),
            maneuver: vec![goto(60.0, 0.0)],
            ..Default::default()
        })
        .unwrap();
    let f = replies
        .wait_for("FAILURE for 900", WAIT, |r| r.request_id == 900)
        .await;
    assert_eq!(f.r#type, PlanControl::TYPE_FAILURE);
    assert!(f.info.contains("outside the operating area"), "{}", f.info);
    // None of these reached the vehicle (its server echoes requests to the tap).
    tokio::time::sleep(Duration::from_secs(1)).await;
    let from_bridge = |pk: &&imc::Packet| {
        pk.header.src == BRIDGE_ID && matches!(pk.message, Message::PlanControl(_))
    };
    assert_eq!(tap.packets().iter().filter(from_bridge).count(), 0);

    // Another IMC client (not the bridge) sends the vehicle north, out of the area.
    let mut other = LinkConfig::new(
        format!("tcp://{}", sim.tcp_addr()).parse().unwrap(),
        0x4077,
        "other-ccu",
    );
    other.vehicle_imc_id = Some(SIM_ID);
    let other = link::try_spawn(other).unwrap();
    let out = imc::PlanControl {
        r#type: imc::PlanControlType::REQUEST,
        op: imc::PlanControlOp::START,
        plan_id: "rogue".into(),
        arg: Some(Box::new(imc::Message::try_from(&goto(300.0, 0.0)).unwrap())),
        ..Default::default()
    };
    let o = tokio::time::timeout(WAIT, other.plan_control(out))
        .await
        .unwrap()
        .unwrap();
    assert_eq!(o.final_reply.r#type, imc::PlanControlType::SUCCESS);
    let e = events
        .wait_for("GEOFENCE_BREACH", Duration::from_secs(60), |e| {
            e.kind == FormationEvent::GEOFENCE_BREACH
        })
        .await;
    assert_eq!(e.vehicles, vec!["lauv_f".to_string()]);
    assert!(
        e.text.contains("outside its operating area") && e.text.contains("station keeping"),
        "{}",
        e.text
    );
    let parked = pcs
        .wait_for("parked", WAIT, |s| {
            s.plan_id == "imc_bridge_park" && s.state == PlanControlState::STATE_EXECUTING
        })
        .await;
    assert_eq!(parked.man_type, imc::StationKeeping::ID);
    // Parked outside: no second event while it stays out.
    tokio::time::sleep(Duration::from_secs(2)).await;
    let breaches = events
        .all()
        .iter()
        .filter(|e| e.kind == FormationEvent::GEOFENCE_BREACH)
        .count();
    assert_eq!(breaches, 1, "{:?}", events.all());
    sim.shutdown().await;
}
