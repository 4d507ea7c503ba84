//! Figures from a synthetic formation run written as a bag with the
//! project's own message structs: "slave B falls behind" (master and slave A
//! go north at 1 m/s, slave B stops at 14 s; the master waits).
#![allow(clippy::unwrap_used)]

use std::path::Path;

use imc_ros2::bag::{OfferedQos, Rosbag2Writer, SchemaRegistry, TopicInfo};
use imc_ros2::plot::{self, RunData};
use imc_ros2::ros::RosType;
use imc_ros2::ros::cdr::to_cdr_bytes;
use imc_ros2::ros::msg::{FormationEvent, FormationMember, FormationStatus};
use imc_ros2::ros::std_types::{Odometry, Path as RosPath, PoseStamped, RosHeader, Time};
use serde::Serialize;

const T0: u64 = 1_700_000_000_000_000_000;

struct Bag {
    w: Rosbag2Writer,
    registry: SchemaRegistry,
}

impl Bag {
    fn put<T: Serialize + RosType>(&mut self, topic: &str, value: &T, t_s: f64, qos: OfferedQos) {
        let ty = format!("{}/msg/{}", T::PACKAGE, T::NAME);
        let id = self
            .w
            .add_topic(TopicInfo {
                name: topic.into(),
                type_name: ty.clone(),
                schema_text: self.registry.schema_text(&ty).unwrap(),
                offered_qos: vec![qos],
            })
            .unwrap();
        let ns = T0 + (t_s * 1e9) as u64;
        self.w.write(id, &to_cdr_bytes(value).unwrap(), ns).unwrap();
    }
}

fn header(t: f64) -> RosHeader {
    RosHeader {
        stamp: Time::from_secs_f64(1_700_000_000.0 + t),
        frame_id: "map".into(),
    }
}

const OFFSETS: [(&str, f64, f64); 3] = [
    ("lauv_1", 0.0, 0.0),
    ("lauv_2", 20.0, -20.0),
    ("lauv_3", -20.0, -20.0),
];

/// Writes the run; returns the bag folder.
fn write_run(dir: &Path) -> std::path::PathBuf {
    let bag_dir = dir.join("run");
    let mut bag = Bag {
        w: Rosbag2Writer::create(&bag_dir).unwrap(),
        registry: SchemaRegistry::with_known_types(),
    };
    for (name, east, north) in OFFSETS {
        let poses = [0.0, 100.0]
            .iter()
            .map(|n| {
                let mut p = PoseStamped {
                    header: header(0.0),
                    ..Default::default()
                };
                p.pose.position.x = east;
                p.pose.position.y = north + n;
                p
            })
            .collect();
        bag.put(
            &format!("/formation/{name}/path"),
            &RosPath {
                header: header(0.0),
                poses,
            },
            0.0,
            OfferedQos::latched(),
        );
    }
    let mut pos = [0.0f64; 3]; // distance travelled north
    for step in 0..120 {
        let t = f64::from(step) * 0.5;
        // Slave B stops at 14 s; the master (and A, CS5) wait from 26 s to 56 s.
        let speeds = [
            if (26.0..56.0).contains(&t) { 0.0 } else { 1.0 },
            if (26.0..56.0).contains(&t) { 0.0 } else { 1.0 },
            if t >= 14.0 { 0.0 } else { 1.0 },
        ];
        let mut members = Vec::new();
        for (i, (name, east, north)) in OFFSETS.iter().enumerate() {
            pos[i] += speeds[i] * 0.5;
            let mut odom = Odometry {
                header: header(t),
                child_frame_id: format!("{name}/base_link"),
                ..Default::default()
            };
            odom.pose.pose.position.x = *east;
            odom.pose.pose.position.y = north + pos[i];
            odom.twist.twist.linear.x = speeds[i];
            bag.put(&format!("/{name}/odom"), &odom, t, OfferedQos::reliable(10));
            let d = (east.powi(2) + (north + pos[i] - pos[0]).powi(2)).sqrt();
            members.push(FormationMember {
                name: (*name).into(),
                role: if i == 0 { 0 } else { 1 },
                progress: (pos[i] as f32).min(100.0),
                distance_to_master: if i == 0 { 0.0 } else { d },
                desired_distance: if i == 0 { 0.0 } else { 28.28 },
                epsilon: if i == 0 { 0.0 } else { 5.66 },
                link_ok: true,
                ..Default::default()
            });
        }
        bag.put(
            "/formation/status",
            &FormationStatus {
                header: header(t),
                phase: FormationStatus::PHASE_RUNNING,
                members,
                ..Default::default()
            },
            t,
            OfferedQos::reliable(10),
        );
    }
    for (t, kind, vehicles) in [
        (0.0, FormationEvent::PHASE_CHANGE, vec![]),
        (25.5, FormationEvent::CONSTRAINT_VIOLATION, vec!["lauv_3"]),
        (26.0, FormationEvent::STRATEGY_CS1, vec!["lauv_1", "lauv_3"]),
        (26.0, FormationEvent::STRATEGY_CS5, vec!["lauv_2"]),
        (56.0, FormationEvent::RESUME, vec!["lauv_1", "lauv_2"]),
        (57.0, FormationEvent::INFO, vec!["lauv_2"]),
    ] {
        bag.put(
            "/formation/events",
            &FormationEvent {
                header: header(t),
                kind,
                vehicles: vehicles.into_iter().map(String::from).collect(),
                text: String::new(),
            },
            t,
            OfferedQos::reliable(10),
        );
    }
    bag.w.finish().unwrap();
    bag_dir
}

#[test]
fn bag_fills_the_run_data() {
    let tmp = tempfile::tempdir().unwrap();
    let data = plot::load(&write_run(tmp.path())).unwrap();
    let names: Vec<&str> = data.vehicles.iter().map(|t| t.vehicle.as_str()).collect();
    assert_eq!(names, ["lauv_1", "lauv_2", "lauv_3"]);
    let b = data.track("lauv_3").unwrap();
    assert_eq!(b.samples.len(), 120);
    // Slave B stopped at 14 s: 28 half-second steps at 1 m/s from -20 m.
    let last = b.samples.last().unwrap();
    assert!((last.north - (-20.0 + 14.0)).abs() < 1e-9, "{last:?}");
    assert_eq!(last.speed, Some(0.0));
    assert_eq!(data.paths.len(), 3);
    assert_eq!(data.paths[1].points, vec![[20.0, -20.0], [20.0, 80.0]]);
    let kinds: Vec<&str> = data.events.iter().map(|e| e.kind.as_str()).collect();
    assert_eq!(
        kinds,
        [
            "PHASE_CHANGE",
            "CONSTRAINT_VIOLATION",
            "STRATEGY_CS1",
            "STRATEGY_CS5",
            "RESUME",
            "INFO"
        ]
    );
    assert!((data.events[2].t - 26.0).abs() < 1e-9);
    let slave_b = data.members.iter().find(|m| m.vehicle == "lauv_3").unwrap();
    assert!(!slave_b.master);
    assert!(
        data.members
            .iter()
            .find(|m| m.vehicle == "lauv_1")
            .unwrap()
            .master
    );
    let s = slave_b.samples.last().unwrap();
    assert_eq!(s.epsilon, 5.66);
    assert!(
        s.distance_to_master > s.desired_distance + s.epsilon,
        "violated"
    );
}

fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

#[test]
fn figures_are_written_as_svg_and_png() {
    let tmp = tempfile::tempdir().unwrap();
    let data = plot::load(&write_run(tmp.path())).unwrap();
    let out = tmp.path().join("figures");
    let files = plot::render_all(&data, &out).unwrap();
    assert_eq!(files.len(), 8);
    if let Some(keep) = std::env::var_os("IMC_PLOT_KEEP") {
        for f in &files {
            std::fs::copy(f, Path::new(&keep).join(f.file_name().unwrap())).unwrap();
        }
    }
    for stem in ["trajectories", "distance_to_master", "speed", "progress"] {
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{stem}");
        assert!(svg.contains("lauv_"), "{stem} names vehicles");
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        let (w, h) = png_size(&png);
        assert!(w >= 500 && h >= 400, "{stem}: {w}x{h}");
    }
    let traj = std::fs::read_to_string(out.join("trajectories.svg")).unwrap();
    assert!(
        traj.contains("CS1") && traj.contains("CS5"),
        "event markers"
    );
    assert!(traj.contains("East [m]") && traj.contains("North [m]"));
    let dist = std::fs::read_to_string(out.join("distance_to_master.svg")).unwrap();
    assert!(
        dist.contains("lauv_2") && dist.contains("lauv_3"),
        "one panel per slave"
    );
    assert!(!dist.contains(">lauv_1<"), "no panel for the master");
    assert!(
        dist.contains("CS5") && dist.contains("RESUME"),
        "the slaves' events are marked"
    );
    assert!(!dist.contains("INFO"), "INFO events are not marked");
    // Two slaves make the figure taller than one would: per slave a distance panel
    // and its TC1 error / epsilon panel (460 px together).
    let (_, h) = png_size(&std::fs::read(out.join("distance_to_master.png")).unwrap());
    assert_eq!(h, 60 + 2 * 460);
}

#[test]
fn json_run_data_round_trips_and_rejects_unknown_keys() {
    let tmp = tempfile::tempdir().unwrap();
    let data = plot::load(&write_run(tmp.path())).unwrap();
    let json = serde_json::to_string(&data).unwrap();
    assert_eq!(plot::parse_json(&json).unwrap(), data);
    let summary = format!("{{\"mission\": \"m\", \"run_data\": {json}}}");
    assert_eq!(plot::parse_json(&summary).unwrap(), data);
    assert!(plot::parse_json("{\"vehicles\": [], \"colour\": 1}").is_err());
    // Empty data still draws (with notes), nothing panics.
    let files = plot::render_all(&RunData::default(), &tmp.path().join("empty")).unwrap();
    assert_eq!(files.len(), 8);
}
