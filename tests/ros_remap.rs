//! `--ros-args -r from:=to` applied by a running bridge: with the process's
//! rules installed, its estimated state is published under a new name (a
//! relative rule, expanded in the vehicle's namespace), its vehicle state under
//! an absolute one (a rule for `imc_bridge:` nodes), a rule for another node
//! changes nothing, its stop_plan service answers under a new name and its
//! execute_plan action is served under one; seen by
//! a Rust ROS peer on loopback. One test: the rules are per process.
#![allow(clippy::unwrap_used)]

mod dds_domain;
mod ros_common;

use std::time::Duration;

use imc_ros2::ros::msg::*;
use imc_ros2::ros::qos;
use imc_ros2::ros::std_types::{TriggerRequest, TriggerResponse};
use ros_common::*;
use ros2_client::{Name, ServiceMapping, ServiceTypeName};

const WAIT: Duration = Duration::from_secs(30);

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_remapped_topic_is_published_under_its_new_name() {
    let (_, ros) = imc_ros2::ros::args::split(
        [
            "imc_bridge",
            "--ros-args",
            "-r",
            "imc/estimated_state:=nav/state",
            "-r",
            "imc_bridge:imc/vehicle_state:=/elsewhere/vehicle_state",
            "-r",
            "other_node:link:=/not_for_the_bridge",
            "-r",
            "stop_plan:=halt",
            "-r",
            "execute_plan:=run_plan",
        ]
        .map(std::ffi::OsString::from),
    )
    .unwrap();
    imc_ros2::ros::remap::install(&ros).unwrap();
    let domain = domain();
    let sim = start_sim("lauv-remap").await;
    let bridge = start_bridge(domain, bridge_settings("lauv_rm", sim.tcp_addr(), |_| {}));
    let mut peer = Peer::new(domain);
    let state = peer.collect::<EstimatedState>("/lauv_rm/nav/state", qos::telemetry());
    let vehicle = peer.collect::<VehicleState>("/elsewhere/vehicle_state", qos::latched());
    let link = peer.collect::<LinkState>("/lauv_rm/link", qos::latched());
    state
        .wait_for("estimated state under /lauv_rm/nav/state", WAIT, |_| true)
        .await;
    vehicle
        .wait_for("vehicle state under /elsewhere/vehicle_state", WAIT, |_| {
            true
        })
        .await;
    // A rule for another node leaves the bridge's own name alone.
    link.wait_for("link state under its own name", WAIT, |_| true)
        .await;
    // Services are remapped too: stop_plan answers as /lauv_rm/halt.
    let halt = peer
        .node
        .create_client::<TriggerRequest, TriggerResponse>(
            ServiceMapping::Enhanced,
            &Name::new("/lauv_rm", "halt").unwrap(),
            &ServiceTypeName::new("std_srvs", "Trigger"),
            qos::service(),
            qos::service(),
        )
        .unwrap();
    tokio::time::timeout(WAIT, halt.wait_for_service(&peer.node))
        .await
        .expect("stop_plan not served as /lauv_rm/halt");
    tokio::time::timeout(
        Duration::from_secs(40),
        halt.async_call_service(TriggerRequest::default()),
    )
    .await
    .expect("the remapped service did not answer")
    .unwrap();
    // Actions too: execute_plan's feedback topic is under /lauv_rm/run_plan.
    tokio::time::timeout(
        WAIT,
        peer.node
            .wait_for_publisher("/lauv_rm/run_plan/_action/feedback"),
    )
    .await
    .expect("execute_plan not served as /lauv_rm/run_plan");
    drop(bridge);
}
