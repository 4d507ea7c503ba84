//! The demo's configuration (launch_scripts/demo.sh) is consistent: the
//! simulated team, the bridges' team file and the mission name the same
//! vehicles on the same ports, and the induced fault is there.
#![allow(clippy::unwrap_used)]

use imc_ros2::formation::mission::Mission;
use imc_ros2::ros::bridge::BridgeFile;
use imc_ros2::sim::config::TeamConfig;

fn path(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

#[test]
fn demo_team_bridges_and_mission_agree() {
    let team = TeamConfig::load(&path("config/demo/team.yaml")).unwrap();
    let bridges =
        BridgeFile::from_yaml(&std::fs::read_to_string(path("config/demo/vehicles.yaml")).unwrap())
            .unwrap();
    let nodes = bridges.node_settings().unwrap();
    let mission =
        Mission::from_yaml(&std::fs::read_to_string(path("config/missions/demo.yaml")).unwrap())
            .unwrap();
    mission.validate().unwrap();

    assert_eq!(team.vehicles.len(), 3);
    assert_eq!(nodes.len(), team.vehicles.len());
    assert_eq!(mission.team.len(), team.vehicles.len());
    for (sim, node) in team.vehicles.iter().zip(&nodes) {
        // Bridge names are the simulator names with '_' (ROS names).
        assert_eq!(node.name, sim.name.replace('-', "_"));
        assert!(mission.team.iter().any(|m| m.name == node.name));
    }
    for (sim, v) in team.vehicles.iter().zip(&bridges.vehicles) {
        assert_eq!(v.link, format!("tcp://127.0.0.1:{}", sim.tcp_port));
    }
    let faulty: Vec<&str> = team
        .vehicles
        .iter()
        .filter(|v| !v.faults.is_empty())
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(faulty, ["lauv-2"], "the demo induces one slave fault");
    // The figures draw odometry over the planned paths, whose frame starts at the
    // mission's first waypoint: the bridges' odom frame must start there too.
    let origin = bridges.bridge.odom_origin.as_ref().unwrap();
    let a = &mission.waypoints[0];
    assert_eq!((origin.lat_deg, origin.lon_deg), (a.lat, a.lon));
}
