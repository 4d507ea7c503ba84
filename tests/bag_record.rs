//! The recorder against a live publisher on loopback: a latched path
//! published before recording starts and a fix stream, recorded into a bag
//! that decodes (and, when a Python with rosbags/mcap-ros2-support is
//! available, passes tests/python/check_bag.py).
#![allow(clippy::unwrap_used)]

mod bag_common;
mod dds_domain;

use std::time::Duration;

use imc_ros2::bag::record::{RecordOptions, record};
use imc_ros2::bag::topics::Selection;
use imc_ros2::bag::{BagReader, SchemaRegistry};
use imc_ros2::ros::RosType;
use imc_ros2::ros::participant::{DdsSettings, create_context};
use imc_ros2::ros::qos;
use imc_ros2::ros::std_types::{NavSatFix, Path, PoseStamped};
use ros2_client::{Name, NodeName, NodeOptions};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn records_a_live_topic_and_a_latched_one() {
    // A domain of its own, so parallel test runs do not hear each other.
    let domain = dds_domain::lease();
    let settings = DdsSettings::localhost(domain);
    let pub_ctx = create_context(settings).unwrap();
    let mut node = pub_ctx
        .new_node(
            NodeName::new("/", "bag_test_pub").unwrap(),
            NodeOptions::new().enable_rosout(false),
        )
        .unwrap();
    let fix_topic = node
        .create_topic(
            &Name::new("/lauv_9", "fix").unwrap(),
            NavSatFix::type_name(),
            &qos::telemetry(),
        )
        .unwrap();
    let fix_pub = node
        .create_publisher::<NavSatFix>(&fix_topic, None)
        .unwrap();
    let path_topic = node
        .create_topic(
            &Name::new("/formation/lauv_9", "path").unwrap(),
            Path::type_name(),
            &qos::latched(),
        )
        .unwrap();
    let path_pub = node.create_publisher::<Path>(&path_topic, None).unwrap();
    let spinner = node.spinner().unwrap();
    tokio::spawn(imc_ros2::ros::creation::spin(spinner));
    let mut pose = PoseStamped::default();
    pose.pose.position.x = 42.0;
    path_pub
        .publish(Path {
            poses: vec![pose],
            ..Default::default()
        })
        .unwrap();
    let publishing = tokio::spawn(async move {
        for i in 0..400u32 {
            let fix = NavSatFix {
                latitude: 41.0 + f64::from(i) * 1e-6,
                longitude: -8.0,
                ..Default::default()
            };
            let _ = fix_pub.publish(fix);
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    });

    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("live");
    let rec_ctx = create_context(settings).unwrap();
    let mut reports = 0;
    let summary = record(
        rec_ctx.domain_participant(),
        RecordOptions {
            output: out.clone(),
            selection: Selection::Topics(vec![
                "/lauv_9/fix".into(),
                "/formation/lauv_9/path".into(),
            ]),
            duration: Some(Duration::from_secs(5)),
            registry: SchemaRegistry::with_known_types(),
        },
        std::future::pending(),
        |_| reports += 1,
    )
    .await
    .unwrap();
    publishing.abort();
    assert!(reports >= 3, "progress reported about once a second");
    let fixes = summary.per_topic.get("/lauv_9/fix").copied().unwrap_or(0);
    assert!(fixes >= 50, "fixes recorded: {summary:?}");
    assert_eq!(summary.per_topic.get("/formation/lauv_9/path"), Some(&1));

    let bag = BagReader::open(&out).unwrap();
    let msgs = bag.decoded_messages().unwrap();
    let lats: Vec<f64> = msgs
        .iter()
        .filter(|m| m.topic == "/lauv_9/fix")
        .map(|m| m.value.path("latitude").unwrap().as_f64().unwrap())
        .collect();
    assert_eq!(u64::try_from(lats.len()).unwrap(), fixes);
    assert!(
        lats.windows(2).all(|w| w[1] > w[0]),
        "in order, none twisted"
    );
    let path = msgs
        .iter()
        .find(|m| m.topic == "/formation/lauv_9/path")
        .unwrap();
    let poses = path.value.path("poses").unwrap().as_array().unwrap();
    assert_eq!(
        poses[0].path("pose.position.x").unwrap().as_f64(),
        Some(42.0)
    );
    let meta = bag.metadata.as_ref().unwrap();
    let path_meta = meta
        .rosbag2_bagfile_information
        .topics_with_message_count
        .iter()
        .find(|t| t.topic_metadata.name == "/formation/lauv_9/path")
        .unwrap();
    let yaml = serde_yaml::to_string(&path_meta.topic_metadata.offered_qos_profiles).unwrap();
    assert!(yaml.contains("transient_local"), "{yaml}");
    if let Some(keep) = std::env::var_os("IMC_BAG_KEEP") {
        let _ = std::process::Command::new("cp")
            .arg("-r")
            .arg(&out)
            .arg(keep)
            .status();
    }
    // Bytes exactly as RustDDS delivered them, read by independent decoders.
    if let Some(stdout) = bag_common::python_check(&out) {
        assert!(stdout.contains("ok: "), "{stdout}");
    }
}
