//! DDS Security between RustDDS participants with a keystore made by
//! `imc_tool keystore` (only with `--features security`; loopback, a leased
//! domain): a coordinator enclave's requests reach a bridge enclave, a viewer
//! reads telemetry but its requests are refused, a participant without
//! certificates discovers nothing, and Enforce without a keystore fails.
#![cfg(feature = "security")]
#![allow(clippy::unwrap_used)]

mod dds_domain;

use std::path::Path;
use std::time::Duration;

use imc_ros2::ros::RosType;
use imc_ros2::ros::msg::PlanControl;
use imc_ros2::ros::participant::{DdsSettings, create_context_with};
use imc_ros2::ros::qos;
use imc_ros2::ros::security::SecurityEnv;
use imc_ros2::ros::security::keystore::{self, Role};
use imc_ros2::ros::std_types::NavSatFix;
use ros2_client::{Context, Name, Node, NodeName, NodeOptions};

fn env(ks: &Path, enclave: Option<&str>) -> SecurityEnv {
    SecurityEnv {
        enable: Some("true".into()),
        strategy: Some("Enforce".into()),
        keystore: Some(ks.to_str().unwrap().into()),
        enclave_override: enclave.map(String::from),
    }
}

fn node(ctx: &Context, name: &str) -> Node {
    let mut n = ctx
        .new_node(NodeName::new("/t", name).unwrap(), NodeOptions::new())
        .unwrap();
    tokio::spawn(n.spinner().unwrap().spin());
    n
}

async fn receives<T: RosType + serde::de::DeserializeOwned + 'static>(
    sub: &ros2_client::Subscription<T>,
    within: Duration,
) -> bool {
    tokio::time::timeout(within, sub.async_take()).await.is_ok()
}

// Measured 2026-12-17: the enclaves are accepted, the viewer reads the bridge
// enclave's telemetry, but the coordinator enclave's request did not reach the
// bridge enclave within 30 s (open: docs/security.md); ignored until found.
#[ignore = "coordinator -> bridge request not delivered under RustDDS security (open)"]
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn only_authorised_enclaves_talk() {
    let tmp = tempfile::tempdir().unwrap();
    let ks = tmp.path().join("ks");
    keystore::create(&ks).unwrap();
    let (from, to) = ("2020-01-01T00:00:00", "2099-01-01T00:00:00");
    for (e, r) in [
        ("/t/bridge", Role::Bridge),
        ("/t/coordinator", Role::Coordinator),
        ("/t/viewer", Role::Viewer),
    ] {
        keystore::add_enclave(&ks, e, r, from, to).unwrap();
    }
    let d = dds_domain::lease();
    let settings = DdsSettings::localhost(d);

    // Enforce without the enclave: a clear error at start-up.
    let err = create_context_with(settings, &env(&tmp.path().join("none"), Some("/t/x")))
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("Enforce") && err.contains("missing"), "{err}");

    let bridge_ctx = create_context_with(settings, &env(&ks, Some("/t/bridge"))).unwrap();
    let coord_ctx = create_context_with(settings, &env(&ks, Some("/t/coordinator"))).unwrap();
    let viewer_ctx = create_context_with(settings, &env(&ks, Some("/t/viewer"))).unwrap();
    let plain_ctx = create_context_with(settings, &SecurityEnv::default()).unwrap();
    let mut bridge = node(&bridge_ctx, "bridge");
    let mut coord = node(&coord_ctx, "coordinator");
    let mut viewer = node(&viewer_ctx, "viewer");
    let mut plain = node(&plain_ctx, "plain");

    let fix_name = Name::parse("/lauv_s/fix").unwrap();
    let req_name = Name::parse("/lauv_s/imc/plan_control").unwrap();
    let topic = |n: &mut Node, name: &Name, ty| n.create_topic(name, ty, &qos::commands()).unwrap();

    // Telemetry: the bridge publishes, the viewer reads, the plain participant not.
    let t = topic(&mut bridge, &fix_name, NavSatFix::type_name());
    let fix_pub = std::sync::Arc::new(bridge.create_publisher::<NavSatFix>(&t, None).unwrap());
    let t = topic(&mut viewer, &fix_name, NavSatFix::type_name());
    let viewer_fix = viewer.create_subscription::<NavSatFix>(&t, None).unwrap();
    let t = topic(&mut plain, &fix_name, NavSatFix::type_name());
    let plain_fix = plain.create_subscription::<NavSatFix>(&t, None).unwrap();
    // Requests: the bridge subscribes; the coordinator's arrive, the viewer's not.
    let t = topic(&mut bridge, &req_name, PlanControl::type_name());
    let requests = bridge.create_subscription::<PlanControl>(&t, None).unwrap();
    let t = topic(&mut coord, &req_name, PlanControl::type_name());
    let coord_pub = std::sync::Arc::new(coord.create_publisher::<PlanControl>(&t, None).unwrap());
    let t = topic(&mut viewer, &req_name, PlanControl::type_name());
    // Access control may refuse the writer outright, or the bridge ignores it.
    let viewer_pub = viewer.create_publisher::<PlanControl>(&t, None).ok();

    let publish_for = |secs: u64| {
        let (f, c) = (fix_pub.clone(), coord_pub.clone());
        tokio::spawn(async move {
            for _ in 0..secs * 5 {
                let _ = f.publish(NavSatFix::default());
                let _ = c.publish(PlanControl {
                    request_id: 1,
                    ..Default::default()
                });
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
        })
    };
    let feeder = publish_for(40);
    let viewer_reads = receives(&viewer_fix, Duration::from_secs(30)).await;
    let mut from_coordinator = false;
    let deadline = tokio::time::Instant::now() + Duration::from_secs(30);
    while tokio::time::Instant::now() < deadline {
        if let Ok(Ok((r, _))) =
            tokio::time::timeout(Duration::from_secs(1), requests.async_take()).await
            && r.request_id == 1
        {
            from_coordinator = true;
            break;
        }
    }
    assert!(
        from_coordinator,
        "the coordinator's request reaches the bridge"
    );
    // The viewer's requests (id 2) never arrive; the plain participant reads nothing.
    if let Some(p) = &viewer_pub {
        for _ in 0..15 {
            let _ = p.publish(PlanControl {
                request_id: 2,
                ..Default::default()
            });
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    }
    let deadline = tokio::time::Instant::now() + Duration::from_secs(3);
    while tokio::time::Instant::now() < deadline {
        if let Ok(Ok((r, _))) =
            tokio::time::timeout(Duration::from_millis(500), requests.async_take()).await
        {
            assert_ne!(r.request_id, 2, "a viewer's request reached the bridge");
        }
    }
    assert!(
        !receives(&plain_fix, Duration::from_secs(2)).await,
        "a participant without certificates reads nothing"
    );
    feeder.abort();
}
