//! A bag with several message types, written with `Rosbag2Writer` and read
//! back with the MCAP crate directly (records, schemas, channel metadata)
//! and with `BagReader` (decoded values), plus `metadata.yaml`.
#![allow(clippy::unwrap_used)]

mod bag_common;
use bag_common as common;

use imc_ros2::bag::cdr;
use imc_ros2::bag::msgdef::parse_schema;
use imc_ros2::bag::{
    BagReader, BagValue, MetadataFile, OfferedQos, Rosbag2Writer, SchemaRegistry, TopicInfo,
};

fn topic(registry: &SchemaRegistry, name: &str, ty: &str, qos: OfferedQos) -> TopicInfo {
    TopicInfo {
        name: name.into(),
        type_name: ty.into(),
        schema_text: registry.schema_text(ty).unwrap(),
        offered_qos: vec![qos],
    }
}

fn fix(registry: &SchemaRegistry, lat: f64, lon: f64, sec: i64) -> Vec<u8> {
    let schema = parse_schema(
        "sensor_msgs/msg/NavSatFix",
        &registry.schema_text("sensor_msgs/msg/NavSatFix").unwrap(),
    )
    .unwrap();
    let mut v = BagValue::zero(&schema, "sensor_msgs/msg/NavSatFix").unwrap();
    assert!(v.set_path("latitude", BagValue::Float(lat)));
    assert!(v.set_path("longitude", BagValue::Float(lon)));
    assert!(v.set_path("header.stamp.sec", BagValue::Int(sec)));
    assert!(v.set_path("header.frame_id", BagValue::String("wgs84".into())));
    cdr::encode(&schema, &v).unwrap()
}

/// Writes the test bag; returns (dir guard, bag path).
pub fn write_sample_bag() -> (tempfile::TempDir, std::path::PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run1");
    let registry = SchemaRegistry::with_known_types();
    let mut w = Rosbag2Writer::create(&dir).unwrap();
    let fix_id = w
        .add_topic(topic(
            &registry,
            "/lauv_1/fix",
            "sensor_msgs/msg/NavSatFix",
            OfferedQos::reliable(10),
        ))
        .unwrap();
    for i in 0..5 {
        let bytes = fix(&registry, 41.0 + f64::from(i) * 1e-5, -8.5, i64::from(i));
        w.write(
            fix_id,
            &bytes,
            1_000_000_000 + u64::try_from(i).unwrap() * 500_000_000,
        )
        .unwrap();
    }
    for ty in [
        "nav_msgs/msg/Odometry",
        "nav_msgs/msg/Path",
        "diagnostic_msgs/msg/DiagnosticArray",
    ] {
        let schema = parse_schema(ty, &registry.schema_text(ty).unwrap()).unwrap();
        let mut v = BagValue::zero(&schema, ty).unwrap();
        let name = match ty {
            "nav_msgs/msg/Odometry" => {
                assert!(v.set_path("pose.pose.position.x", BagValue::Float(12.5)));
                assert!(v.set_path("pose.pose.orientation.w", BagValue::Float(1.0)));
                assert!(v.set_path("child_frame_id", BagValue::String("base_link".into())));
                "/lauv_1/odom"
            }
            "nav_msgs/msg/Path" => {
                let pose_schema = &schema;
                let mut p = BagValue::zero(pose_schema, "geometry_msgs/msg/PoseStamped").unwrap();
                assert!(p.set_path("pose.position.y", BagValue::Float(-3.0)));
                assert!(v.set_path("poses", BagValue::Array(vec![p.clone(), p])));
                "/formation/lauv_1/path"
            }
            _ => {
                let mut s =
                    BagValue::zero(&schema, "diagnostic_msgs/msg/DiagnosticStatus").unwrap();
                assert!(s.set_path("name", BagValue::String("lauv_1 link".into())));
                assert!(s.set_path("level", BagValue::Uint(1)));
                let mut kv = BagValue::zero(&schema, "diagnostic_msgs/msg/KeyValue").unwrap();
                assert!(kv.set_path("key", BagValue::String("rx".into())));
                assert!(kv.set_path("value", BagValue::String("42".into())));
                assert!(s.set_path("values", BagValue::Array(vec![kv])));
                assert!(v.set_path("status", BagValue::Array(vec![s])));
                "/diagnostics"
            }
        };
        let qos = if ty == "nav_msgs/msg/Path" {
            OfferedQos::latched()
        } else {
            OfferedQos::reliable(10)
        };
        let bytes = cdr::encode(&schema, &v).unwrap();
        let id = w.add_topic(topic(&registry, name, ty, qos)).unwrap();
        w.write(id, &bytes, 2_000_000_000).unwrap();
    }
    // An own type, whose definition comes from msg/ (comments and all).
    let st = "imc_ros_msgs/msg/FormationStatus";
    let schema = parse_schema(st, &registry.schema_text(st).unwrap()).unwrap();
    let mut status = BagValue::zero(&schema, st).unwrap();
    let mut member = BagValue::zero(&schema, "imc_ros_msgs/msg/FormationMember").unwrap();
    assert!(member.set_path("name", BagValue::String("lauv_2".into())));
    assert!(member.set_path("epsilon", BagValue::Float(5.5)));
    assert!(status.set_path("members", BagValue::Array(vec![member])));
    let id = w
        .add_topic(topic(
            &registry,
            "/formation/status",
            st,
            OfferedQos::reliable(10),
        ))
        .unwrap();
    w.write(id, &cdr::encode(&schema, &status).unwrap(), 2_500_000_000)
        .unwrap();
    // The converter-style entry point.
    let s_schema = registry.schema_text("std_msgs/msg/String").unwrap();
    let schema = parse_schema("std_msgs/msg/String", &s_schema).unwrap();
    let mut v = BagValue::zero(&schema, "std_msgs/msg/String").unwrap();
    v.set_path("data", BagValue::String("hello".into()));
    let bytes = cdr::encode(&schema, &v).unwrap();
    w.write_message(
        "/note",
        "std_msgs/msg/String",
        &s_schema,
        &bytes,
        3_000_000_000,
    )
    .unwrap();
    let summary = w.finish().unwrap();
    assert_eq!(summary.message_count, 10);
    assert_eq!(summary.time_range_ns, Some((1_000_000_000, 3_000_000_000)));
    (tmp, dir)
}

#[test]
fn mcap_file_has_ros2_profile_schemas_and_channels() {
    let (_tmp, dir) = write_sample_bag();
    let bytes = std::fs::read(dir.join("run1_0.mcap")).unwrap();
    // Header record: profile "ros2".
    let mut profile = None;
    for record in mcap::read::LinearReader::new(&bytes).unwrap() {
        if let mcap::records::Record::Header(h) = record.unwrap() {
            profile = Some(h.profile.clone());
        }
    }
    assert_eq!(profile.as_deref(), Some("ros2"));
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("summary section");
    assert_eq!(summary.stats.as_ref().unwrap().message_count, 10);
    assert_eq!(summary.channels.len(), 6);
    assert!(!summary.chunk_indexes.is_empty(), "chunk index written");
    let fix = summary
        .channels
        .values()
        .find(|c| c.topic == "/lauv_1/fix")
        .unwrap();
    assert_eq!(fix.message_encoding, "cdr");
    let schema = fix.schema.as_ref().unwrap();
    assert_eq!(schema.name, "sensor_msgs/msg/NavSatFix");
    assert_eq!(schema.encoding, "ros2msg");
    let text = std::str::from_utf8(&schema.data).unwrap();
    let sep = format!("{}\nMSG: ", "=".repeat(80));
    for dep in [
        "std_msgs/Header",
        "builtin_interfaces/Time",
        "sensor_msgs/NavSatStatus",
    ] {
        assert!(text.contains(&format!("{sep}{dep}\n")), "{dep} in\n{text}");
    }
    assert!(text.starts_with("std_msgs/Header header\n"));
    let qos = fix.metadata.get("offered_qos_profiles").unwrap();
    let parsed: Vec<OfferedQos> = serde_yaml::from_str(qos).unwrap();
    assert_eq!(parsed, vec![OfferedQos::reliable(10)]);
    assert!(qos.contains("reliability: reliable"), "{qos}");
    // rosbag2's metadata record inside the MCAP.
    assert_eq!(summary.metadata_indexes.len(), 1);
    assert_eq!(summary.metadata_indexes[0].name, "rosbag2");
}

#[test]
fn metadata_yaml_describes_the_bag() {
    let (_tmp, dir) = write_sample_bag();
    let text = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
    let yaml: serde_yaml::Value = serde_yaml::from_str(&text).unwrap();
    let info = &yaml["rosbag2_bagfile_information"];
    assert_eq!(info["version"].as_u64(), Some(9));
    assert_eq!(info["storage_identifier"].as_str(), Some("mcap"));
    assert_eq!(info["relative_file_paths"][0].as_str(), Some("run1_0.mcap"));
    assert_eq!(info["message_count"].as_u64(), Some(10));
    assert_eq!(
        info["duration"]["nanoseconds"].as_u64(),
        Some(2_000_000_000)
    );
    assert_eq!(
        info["starting_time"]["nanoseconds_since_epoch"].as_u64(),
        Some(1_000_000_000)
    );
    assert_eq!(info["files"][0]["path"].as_str(), Some("run1_0.mcap"));
    assert_eq!(info["files"][0]["message_count"].as_u64(), Some(10));
    let topics = info["topics_with_message_count"].as_sequence().unwrap();
    assert_eq!(topics.len(), 6);
    let fix = topics
        .iter()
        .find(|t| t["topic_metadata"]["name"].as_str() == Some("/lauv_1/fix"))
        .unwrap();
    assert_eq!(fix["message_count"].as_u64(), Some(5));
    let md = &fix["topic_metadata"];
    assert_eq!(md["type"].as_str(), Some("sensor_msgs/msg/NavSatFix"));
    assert_eq!(md["serialization_format"].as_str(), Some("cdr"));
    assert_eq!(
        md["offered_qos_profiles"][0]["durability"].as_str(),
        Some("volatile")
    );
    let path = topics
        .iter()
        .find(|t| t["topic_metadata"]["name"].as_str() == Some("/formation/lauv_1/path"))
        .unwrap();
    assert_eq!(
        path["topic_metadata"]["offered_qos_profiles"][0]["durability"].as_str(),
        Some("transient_local")
    );
    // And our own typed parse agrees.
    let parsed = MetadataFile::from_yaml(&text).unwrap();
    assert_eq!(parsed.rosbag2_bagfile_information.message_count, 10);
}

#[test]
fn reader_decodes_every_message_back() {
    let (_tmp, dir) = write_sample_bag();
    let bag = BagReader::open(&dir).unwrap();
    let msgs = bag.decoded_messages().unwrap();
    assert_eq!(msgs.len(), 10);
    let fixes: Vec<_> = msgs.iter().filter(|m| m.topic == "/lauv_1/fix").collect();
    assert_eq!(fixes.len(), 5);
    let lat = fixes[3].value.path("latitude").unwrap().as_f64().unwrap();
    assert!((lat - 41.00003).abs() < 1e-12);
    assert_eq!(fixes[3].value.stamp_ns("header.stamp"), Some(3_000_000_000));
    assert_eq!(
        fixes[0].value.path("header.frame_id").unwrap().as_str(),
        Some("wgs84")
    );
    let odom = msgs.iter().find(|m| m.topic == "/lauv_1/odom").unwrap();
    assert_eq!(
        odom.value.path("pose.pose.position.x").unwrap().as_f64(),
        Some(12.5)
    );
    assert_eq!(
        odom.value
            .path("pose.covariance")
            .unwrap()
            .as_array()
            .unwrap()
            .len(),
        36
    );
    let path = msgs
        .iter()
        .find(|m| m.topic == "/formation/lauv_1/path")
        .unwrap();
    let poses = path.value.path("poses").unwrap().as_array().unwrap();
    assert_eq!(poses.len(), 2);
    assert_eq!(
        poses[1].path("pose.position.y").unwrap().as_f64(),
        Some(-3.0)
    );
    let diag = msgs.iter().find(|m| m.topic == "/diagnostics").unwrap();
    let status = &diag.value.path("status").unwrap().as_array().unwrap()[0];
    assert_eq!(status.path("name").unwrap().as_str(), Some("lauv_1 link"));
    let status = msgs
        .iter()
        .find(|m| m.topic == "/formation/status")
        .unwrap();
    let member = &status.value.path("members").unwrap().as_array().unwrap()[0];
    assert_eq!(member.path("epsilon").unwrap().as_f64(), Some(5.5));
    let note = msgs.iter().find(|m| m.topic == "/note").unwrap();
    assert_eq!(note.value.path("data").unwrap().as_str(), Some("hello"));
    // A single .mcap file opens too, without metadata.
    let single = BagReader::open(&dir.join("run1_0.mcap")).unwrap();
    assert!(single.metadata.is_none());
    assert_eq!(single.raw_messages().unwrap().len(), 10);
}

#[test]
fn writer_refuses_bad_input_and_existing_folders() {
    let tmp = tempfile::tempdir().unwrap();
    assert!(
        Rosbag2Writer::create(tmp.path()).is_err(),
        "existing folder"
    );
    let registry = SchemaRegistry::with_known_types();
    let mut w = Rosbag2Writer::create(&tmp.path().join("b")).unwrap();
    let mut t = topic(
        &registry,
        "no_slash",
        "std_msgs/msg/String",
        OfferedQos::reliable(1),
    );
    assert!(w.add_topic(t.clone()).is_err());
    t.name = "/ok".into();
    t.type_name = "std_msgs/String/x".into();
    assert!(w.add_topic(t.clone()).is_err());
    t.type_name = "std_msgs/msg/String".into();
    t.schema_text = "unknown_pkg/Thing thing\n".into();
    assert!(w.add_topic(t.clone()).is_err(), "schema must be complete");
    t.schema_text = registry.schema_text("std_msgs/msg/String").unwrap();
    let id = w.add_topic(t.clone()).unwrap();
    assert_eq!(w.add_topic(t.clone()).unwrap(), id);
    t.type_name = "sensor_msgs/msg/NavSatFix".into();
    t.schema_text = registry.schema_text("sensor_msgs/msg/NavSatFix").unwrap();
    assert!(w.add_topic(t).is_err(), "second type on a topic");
    assert!(w.write(id, &[0, 1], 5).is_err(), "no encapsulation header");
    assert_eq!(w.message_count(id), 0);
}

#[test]
fn registry_knows_the_standard_types_and_refuses_unknown_ones() {
    let registry = SchemaRegistry::with_known_types();
    for ty in [
        "std_msgs/msg/Header",
        "builtin_interfaces/msg/Time",
        "sensor_msgs/msg/NavSatFix",
        "nav_msgs/msg/Odometry",
        "nav_msgs/msg/Path",
        "diagnostic_msgs/msg/DiagnosticArray",
    ] {
        let text = registry.schema_text(ty).unwrap();
        parse_schema(ty, &text).unwrap();
    }
    let odom = registry.schema_text("nav_msgs/Odometry").unwrap();
    for dep in [
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/TwistWithCovariance",
        "geometry_msgs/Pose",
        "geometry_msgs/Point",
        "geometry_msgs/Quaternion",
        "geometry_msgs/Twist",
        "geometry_msgs/Vector3",
    ] {
        assert_eq!(
            odom.matches(&format!("MSG: {dep}\n")).count(),
            1,
            "{dep} once"
        );
    }
    assert!(registry.schema_text("foo_msgs/msg/Bar").is_err());
    let mut r = SchemaRegistry::empty();
    r.register("a/Outer", "a/Inner inner\n").unwrap();
    assert!(r.schema_text("a/msg/Outer").is_err(), "missing dependency");
    r.register("a/msg/Inner", "uint8 x\n").unwrap();
    assert!(
        r.schema_text("a/Outer")
            .unwrap()
            .contains("MSG: a/Inner\nuint8 x")
    );
    assert!(r.register("a/Bad", "uint8\n").is_err());
}

#[test]
fn python_readers_decode_every_message() {
    let (_tmp, dir) = write_sample_bag();
    if let Some(stdout) = common::python_check(&dir) {
        assert!(stdout.contains("ok: 10 messages on 6 topics"), "{stdout}");
    }
}
