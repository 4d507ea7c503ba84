//! team_view's node against a fake coordinator on DDS loopback: a published
//! status and event reach the view's state and show in the rendered frame.
#![allow(clippy::unwrap_used)]

mod dds_domain;
mod ros_common;

use std::time::{Duration, Instant};

use imc_ros2::ros::msg::{FormationEvent, FormationMember, FormationStatus};
use imc_ros2::ros::participant::{DdsSettings, create_context};
use imc_ros2::ros::qos;
use imc_ros2::ros::view::{ViewNode, render};
use ros_common::Peer;

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn the_view_shows_a_fake_coordinators_status_and_events() {
    // A domain of its own, leased.
    let domain = dds_domain::lease();
    let mut peer = Peer::new(domain);
    let status_pub = peer.publisher::<FormationStatus>("/formation/status", qos::telemetry());
    let event_pub = peer.publisher::<FormationEvent>("/formation/events", qos::commands());
    let ctx = create_context(DdsSettings::localhost(domain)).unwrap();
    let view = ViewNode::start(&ctx).unwrap();

    let status = FormationStatus {
        phase: FormationStatus::PHASE_RUNNING,
        mission_id: "fake_mission".into(),
        members: vec![FormationMember {
            name: "lauv_9".into(),
            role: FormationMember::ROLE_SLAVE,
            error: 3.0,
            epsilon: 6.0,
            link_ok: true,
            ..FormationMember::default()
        }],
        team_progress: 12.0,
        team_eta: 60.0,
        ..FormationStatus::default()
    };
    let event = FormationEvent {
        kind: FormationEvent::STRATEGY_CS1,
        vehicles: vec!["lauv_9".into()],
        text: "master waits for lauv_9".into(),
        ..FormationEvent::default()
    };
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut sent_event = false;
    loop {
        status_pub.publish(status.clone()).unwrap();
        // Events are volatile: publish once the view's reader is matched.
        if !sent_event && view.state().statuses_received() > 0 {
            event_pub.publish(event.clone()).unwrap();
            sent_event = true;
        }
        let (snap, events) = view.state().snapshot(imc_ros2::clock::monotonic_now());
        if snap.status.is_some() && !events.is_empty() {
            let frame = render(&snap, &events, 120);
            assert!(frame.contains("phase RUNNING"), "{frame}");
            assert!(frame.contains("fake_mission"));
            assert!(frame.contains("0.5 eps"), "{frame}");
            assert!(frame.contains("master waits for lauv_9"));
            assert_eq!(events.len(), 1);
            return;
        }
        assert!(
            Instant::now() < deadline,
            "the view got no status/event: {snap:?} {events:?}"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}
