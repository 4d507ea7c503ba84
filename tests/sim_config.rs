//! The example team files parse and validate; bad files are refused with a reason.
#![allow(clippy::unwrap_used)]

use imc_ros2::sim::config::TeamConfig;
use imc_ros2::sim::faults::SimFault;
use imc_ros2::sim::model::ModelParams;
use imc_ros2::sim::profile::VehicleProfile;

fn load(name: &str) -> TeamConfig {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("config")
        .join(name);
    TeamConfig::load(&path).unwrap()
}

#[test]
fn example_files_parse() {
    let team = load("team.yaml");
    assert_eq!(team.vehicles.len(), 3);
    assert_eq!(team.vehicles[0].imc_id, 0x00D1);
    assert_eq!(team.vehicles[2].tcp_port, 6008);
    let full = load("sim-full.yaml");
    let v = &full.vehicles[0];
    assert_eq!(v.discovery_port, None);
    assert_eq!(v.faults.len(), 6);
    assert_eq!(
        v.faults[1].fault,
        SimFault::Stop {
            duration_s: Some(30.0)
        }
    );
    assert_eq!(v.model.min_turn_radius_m, Some(12.0));
    match v.profile {
        VehicleProfile::Realistic(r) => {
            assert_eq!((r.seed, r.current_seed, r.heavy), (7, 1, false));
            assert_eq!(r.slow_start, 0.6);
        }
        other => panic!("sim-full.yaml profile {other:?}"),
    }
    // No profile: the ideal model (what the unit tests fly).
    assert_eq!(team.vehicles[0].profile, VehicleProfile::Ideal);
    assert_eq!(
        team.vehicles[0].to_engine().unwrap().model,
        ModelParams::ideal()
    );
    let single = load("sim-single.yaml");
    assert_eq!(single.vehicles[0].tcp_port, 6006);
    assert_eq!(single.vehicles[0].udp_port, Some(6002));
    assert_eq!(single.vehicles[0].bind.to_string(), "127.0.0.1");
}

#[test]
fn bad_files_are_refused_with_a_reason() {
    let base = "vehicles:\n  - name: a\n    imc_id: 0x00D1\n    lat_deg: 41.0\n    lon_deg: -8.0\n";
    assert!(TeamConfig::from_yaml(base).is_ok());
    let cases = [
        (format!("{base}    colour: red\n"), "unknown field"),
        (base.replace("41.0", "91.0"), "latitude"),
        (base.replace("0x00D1", "0xFFFF"), "reserved"),
        (
            format!("{base}    model: {{ acceptance_radius_m: -1 }}\n"),
            "acceptance_radius_m",
        ),
        (
            format!(
                "{base}    faults: [{{ at_s: 1, fault: {{ kind: speed_degradation, factor: 2 }} }}]\n"
            ),
            "factor",
        ),
        (
            format!("{base}    faults: [{{ at_s: 1, fault: {{ kind: meteor }} }}]\n"),
            "meteor",
        ),
        (
            format!(
                "{base}  - name: a\n    imc_id: 0x00D2\n    lat_deg: 41.0\n    lon_deg: -8.0\n    tcp_port: 7000\n    udp_port: 7001\n"
            ),
            "name also used",
        ),
        (
            format!(
                "{base}  - name: b\n    imc_id: 0x00D2\n    lat_deg: 41.0\n    lon_deg: -8.0\n"
            ),
            "port also used",
        ),
        ("vehicles: []\n".to_string(), "no vehicles"),
        (
            format!("{base}    profile: {{ kind: perfect }}\n"),
            "perfect",
        ),
        (
            format!("{base}    profile: {{ kind: realistic, seed: 1, slow_start: 2 }}\n"),
            "slow_start",
        ),
        (
            format!("{base}    profile: {{ kind: realistic, seed: 1, wobble: 1 }}\n"),
            "wobble",
        ),
    ];
    for (text, why) in cases {
        let err = TeamConfig::from_yaml(&text).unwrap_err().to_string();
        assert!(err.contains(why), "expected '{why}' in '{err}'");
    }
}
