//! `imc_bag plot` and `imc_bag info` from the command line.
#![allow(clippy::unwrap_used)]

use std::process::Command;

use imc_ros2::plot::{
    MemberSeries, PlannedPath, RunData, RunEvent, StatusSample, Track, TrackSample,
};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_imc_bag"))
}

fn summary_json() -> String {
    let samples = |east: f64| {
        (0..20)
            .map(|i| TrackSample {
                t: f64::from(i),
                east,
                north: f64::from(i),
                speed: Some(1.0),
            })
            .collect()
    };
    let data = RunData {
        origin_deg: Some([41.18, -8.7]),
        vehicles: vec![
            Track {
                vehicle: "lauv_1".into(),
                samples: samples(0.0),
            },
            Track {
                vehicle: "lauv_2".into(),
                samples: samples(50.0),
            },
        ],
        paths: vec![PlannedPath {
            vehicle: "lauv_2".into(),
            points: vec![[50.0, 0.0], [50.0, 100.0]],
        }],
        events: vec![RunEvent {
            t: 9.0,
            kind: "STRATEGY_CS2".into(),
            vehicles: vec!["lauv_2".into()],
            text: "slave waits".into(),
        }],
        members: vec![MemberSeries {
            vehicle: "lauv_2".into(),
            master: false,
            samples: (0..20)
                .map(|i| StatusSample {
                    t: f64::from(i),
                    progress: f64::from(i),
                    distance_to_master: 50.0 + f64::from(i % 3),
                    desired_distance: 50.0,
                    epsilon: 7.5,
                    error: f64::from(i % 3),
                })
                .collect(),
        }],
    };
    format!(
        "{{\"mission\": \"master falls behind\", \"run_data\": {}}}",
        serde_json::to_string(&data).unwrap()
    )
}

#[test]
fn plots_a_summary_json() {
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("summary.json");
    std::fs::write(&input, summary_json()).unwrap();
    let out = tmp.path().join("figs");
    let o = bin()
        .arg("plot")
        .arg(&input)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "trajectories.svg",
        "trajectories.png",
        "distance_to_master.svg",
        "distance_to_master.png",
        "speed.png",
        "progress.svg",
        "run_data.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.lines().count(), 9, "{stdout}");
    let svg = std::fs::read_to_string(out.join("trajectories.svg")).unwrap();
    assert!(svg.contains("CS2"));
}

#[test]
fn bad_inputs_fail_with_a_message() {
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.json");
    std::fs::write(&bad, "{\"vehicles\": 3}").unwrap();
    let o = bin()
        .arg("plot")
        .arg(&bad)
        .arg("-o")
        .arg(tmp.path().join("x"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("not run data"));
    let o = bin()
        .arg("info")
        .arg(tmp.path().join("missing"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let o = bin()
        .args(["record", "-o"])
        .arg(tmp.path().join("r"))
        .args(["--all", "--duration", "nan"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        !tmp.path().join("r").exists(),
        "nothing created on a bad command line"
    );
}
