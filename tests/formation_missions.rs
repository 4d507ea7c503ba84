//! Every mission file in config/missions parses, validates and plans; every
//! invalid field is a clear error naming it.
#![allow(clippy::unwrap_used)]

use imc_ros2::formation::controller::Controller;
use imc_ros2::formation::mission::{Epsilon, Method, Mission, ProgressSource};
use imc_ros2::formation::plan::plan_team;
use imc_ros2::formation::{FormationError, Invalid};
use imc_ros2::ros::coordinator::parse_mission_file;

fn missions_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/missions")
}

fn load(name: &str) -> Mission {
    let text = std::fs::read_to_string(missions_dir().join(name)).unwrap();
    Mission::from_yaml(&text).unwrap()
}

#[test]
fn every_mission_file_parses_validates_and_plans() {
    let mut count = 0;
    for entry in std::fs::read_dir(missions_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("yaml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let m = Mission::from_yaml(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        m.validate()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let plan = plan_team(&m).unwrap();
        assert_eq!(plan.members.len(), m.team.len());
        assert!(plan.estimated_duration > 0.0);
        count += 1;
    }
    assert!(
        count >= 5,
        "expected the 4 reference missions and the example, got {count}"
    );
}

#[test]
fn example_sets_every_option() {
    let m = load("example.yaml");
    assert_eq!(m.constraints.epsilon, Epsilon::Percent(20.0));
    assert_eq!(m.method.kind, Method::StopAndWait);
    assert_eq!(m.method.progress_source, ProgressSource::Continuous);
    // Every key of the schema appears in the example: re-serialising the parsed
    // mission yields no key the example lacks.
    let text = std::fs::read_to_string(missions_dir().join("example.yaml")).unwrap();
    let value = serde_yaml::to_value(&m).unwrap();
    fn keys(v: &serde_yaml::Value, out: &mut Vec<String>) {
        match v {
            serde_yaml::Value::Mapping(map) => {
                for (k, v) in map {
                    if let Some(k) = k.as_str() {
                        out.push(k.to_string());
                    }
                    keys(v, out);
                }
            }
            serde_yaml::Value::Sequence(s) => s.iter().for_each(|v| keys(v, out)),
            serde_yaml::Value::Tagged(t) => keys(&t.value, out),
            _ => {}
        }
    }
    let mut all = Vec::new();
    keys(&value, &mut all);
    for k in all {
        assert!(
            text.contains(&format!("{k}:")),
            "example.yaml lacks option `{k}`"
        );
    }
}

#[test]
fn reference_epsilons_match_the_method_document() {
    // 20 % of 28.28 m = 5.7 m; 15 % of 50 m = 7.5 m; 15 % of 28.28 m = 4.2 m.
    for (file, eps) in [
        ("slave_b_falls_behind.yaml", 5.66),
        ("master_falls_behind.yaml", 7.5),
        ("slave_catches_up.yaml", 4.24),
        ("master_catches_up.yaml", 4.24),
    ] {
        let plan = plan_team(&load(file)).unwrap();
        for m in plan.members.iter().filter(|m| m.epsilon > 0.0) {
            assert!((m.epsilon - eps).abs() < 0.01, "{file}: {}", m.epsilon);
        }
    }
}

#[test]
fn unknown_keys_are_rejected() {
    let text = std::fs::read_to_string(missions_dir().join("master_catches_up.yaml")).unwrap();
    let bad = text.replace("d_min: 5.0", "d_min: 5.0\n  dmin: 3.0");
    let err = Mission::from_yaml(&bad).unwrap_err();
    assert!(err.to_string().contains("dmin"), "{err}");
    let bad = text.replace("speed: 1.0", "speed: 1.0\nsped: 2");
    assert!(Mission::from_yaml(&bad).is_err());
}

/// Apply `edit` to a valid mission and expect an error naming `field`.
fn expect_field(edit: impl FnOnce(&mut Mission), field: &str) {
    let mut m = load("slave_b_falls_behind.yaml");
    m.validate().unwrap();
    edit(&mut m);
    match m.validate() {
        Err(FormationError::InvalidField { field: f, reason }) => {
            assert_eq!(f, field, "{reason}");
            let text = FormationError::InvalidField { field: f, reason }.to_string();
            assert!(text.contains(field), "{text}");
        }
        other => panic!("expected an error on {field}, got {other:?}"),
    }
}

#[test]
fn validation_names_each_invalid_field() {
    expect_field(|m| m.waypoints[1].lat = 91.0, "waypoints[1].lat");
    expect_field(|m| m.waypoints[0].lat = f64::NAN, "waypoints[0].lat");
    expect_field(|m| m.waypoints[2].lon = -180.5, "waypoints[2].lon");
    expect_field(|m| m.waypoints.truncate(1), "waypoints");
    expect_field(|m| m.waypoints[1] = m.waypoints[0], "waypoints[1]");
    expect_field(|m| m.speed = 0.3, "speed");
    expect_field(|m| m.speed = 2.5, "speed");
    expect_field(|m| m.speed = f64::INFINITY, "speed");
    expect_field(|m| m.depth = -1.0, "depth");
    expect_field(|m| m.depth = 150.0, "depth");
    expect_field(
        |m| m.constraints.epsilon = Epsilon::Percent(0.0),
        "constraints.epsilon.percent",
    );
    expect_field(
        |m| m.constraints.epsilon = Epsilon::Metres(-1.0),
        "constraints.epsilon.metres",
    );
    expect_field(|m| m.constraints.d_min = -0.1, "constraints.d_min");
    expect_field(|m| m.constraints.d_min = 28.3, "constraints.d_min");
    expect_field(
        |m| m.constraints.resume_fraction = 1.5,
        "constraints.resume_fraction",
    );
    expect_field(
        |m| m.constraints.resume_fraction = 0.0,
        "constraints.resume_fraction",
    );
    expect_field(
        |m| m.constraints.master_wait_max = 0.0,
        "constraints.master_wait_max",
    );
    expect_field(
        |m| m.constraints.link_timeout = f64::NAN,
        "constraints.link_timeout",
    );
    expect_field(|m| m.team[2].name = "lauv_2".into(), "team[2].name");
    expect_field(|m| m.team[1].name = "bad name".into(), "team[1].name");
    expect_field(
        |m| m.team[1].role = imc_ros2::formation::mission::Role::Master,
        "team",
    );
    expect_field(
        |m| m.team[0].role = imc_ros2::formation::mission::Role::Slave,
        "team",
    );
    expect_field(|m| m.team.truncate(1), "team");
    expect_field(|m| m.team[1].east = f64::NAN, "team[1].east");
    expect_field(
        |m| {
            m.team[2].east = 0.0;
            m.team[2].north = 0.0
        },
        "team[2]",
    );
    expect_field(|m| m.team[0].east = 3.0, "team[0]");
    expect_field(|m| m.method.retreat_factor = 1.0, "method.retreat_factor");
    expect_field(
        |m| m.method.prediction_horizon = -1.0,
        "method.prediction_horizon",
    );
    expect_field(
        |m| m.method.station_keeping_radius = 0.0,
        "method.station_keeping_radius",
    );
    expect_field(|m| m.speed_limits.min = 0.0, "speed_limits.min");
    expect_field(|m| m.name = "".into(), "name");
    expect_field(|m| m.name = "-lead".into(), "name");
    expect_field(|m| m.name = "a/b".into(), "name");
    expect_field(|m| m.name = "a b".into(), "name");
    expect_field(|m| m.name = "x".repeat(65), "name");
    // Vehicle names become ROS namespaces: no '-' or '.' there.
    expect_field(|m| m.team[1].name = "lauv-2".into(), "team[1].name");
}

#[test]
fn mission_names_take_what_imc_plan_ids_take() {
    use imc_ros2::formation::request::mission_plan_id;
    for name in ["thesis-2018-U", "survey.v2", "2018_run", "a", "A-b.c_d"] {
        let mut m = load("slave_b_falls_behind.yaml");
        m.name = name.into();
        m.validate()
            .unwrap_or_else(|e| panic!("{name:?} refused: {e}"));
        // The coordinator's file check (ROS names of the members) passes too,
        // and the controller's LOADs carry `<mission>_<vehicle>` plan ids.
        let file = format!("{}\n", serde_yaml::to_string(&m).unwrap());
        parse_mission_file(&file).unwrap_or_else(|e| panic!("{name:?}: {e:?}"));
        let vehicles: Vec<String> = m.team.iter().map(|v| v.name.clone()).collect();
        let mut controller = Controller::new(m, 0.0).unwrap();
        let mut ids = Vec::new();
        while let Some(command) = controller.poll_command() {
            ids.push(command.plan_id);
        }
        assert_eq!(ids.len(), vehicles.len(), "{ids:?}");
        for v in &vehicles {
            assert!(ids.contains(&mission_plan_id(name, v)), "{ids:?}");
        }
    }
    let mut m = load("slave_b_falls_behind.yaml");
    m.name = "thesis 2018".into();
    let text = m.validate().unwrap_err().to_string();
    assert!(text.contains("' '") && text.contains("'-'"), "{text}");
}

#[test]
fn d_min_is_checked_against_slave_slave_distances_too() {
    let mut m = load("slave_b_falls_behind.yaml");
    // A and B 4 m apart: d_min 5 is larger than that pair's desired distance.
    m.team[2].east = 16.0;
    match m.validate() {
        Err(FormationError::InvalidField {
            field,
            reason: Invalid::DminTooLarge { a, b, .. },
        }) => {
            assert_eq!(field, "constraints.d_min");
            assert_eq!((a.as_str(), b.as_str()), ("lauv_2", "lauv_3"));
        }
        other => panic!("{other:?}"),
    }
}
