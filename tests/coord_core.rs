//! The coordinator core without DDS: mission loading (every kind of invalid
//! mission rejected with the right message, nothing sent), requests held until
//! the bridge listens and failed when nobody answers, start skew from the START
//! acknowledgements, status, paths and the summary.
#![allow(clippy::unwrap_used)]

use imc_ros2::formation::controller::Phase;
use imc_ros2::ros::coordinator::{Core, CoreOptions, Outcome};
use imc_ros2::ros::msg::{FormationStatus, PlanControl};

fn text(rel: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("config/missions")
            .join(rel),
    )
    .unwrap()
}

fn base() -> String {
    text("scenarios/master_falls_behind.yaml")
}

fn edit(from: &str, to: &str) -> String {
    let b = base();
    assert!(b.contains(from), "{from}");
    b.replacen(from, to, 1)
}

const T0: f64 = 1_765_500_000.0;

#[test]
fn load_mission_rejects_each_kind_of_invalid_mission_and_sends_nothing() {
    let cases: Vec<(String, &str)> = vec![
        ("name: [unclosed".into(), "mission file"),
        (
            edit("speed: 1.0", "speed: 1.0\ncolour: red"),
            "unknown field `colour`",
        ),
        (edit("role: slave", "role: master"), "team"),
        (edit("speed: 1.0", "speed: 3.0"), "speed"),
        (edit("depth: 0.0", "depth: -2.0"), "depth"),
        (
            edit(
                "{ lat: 41.185, lon: -8.70578176 }",
                "{ lat: 41.185, lon: -8.7062 }",
            ),
            "zero-length leg",
        ),
        (
            edit(
                "{ lat: 41.185, lon: -8.70578176 }",
                "{ lat: 95.0, lon: -8.70578176 }",
            ),
            "waypoints[1]",
        ),
        (edit("d_min: 5.0", "d_min: 60.0"), "d_min"),
        (
            edit("epsilon: { percent: 15 }", "epsilon: { percent: -1 }"),
            "epsilon",
        ),
        (edit("east: 50.0", "east: 0.0"), "offset"),
        (edit("name: lauv_2", "name: lauv_1"), "more than once"),
        (edit("name: lauv_2", "name: lauv__2"), "ROS namespace"),
        (
            edit("vehicle: lauv_1", "vehicle: lauv_9"),
            "faults[0].vehicle",
        ),
        (edit("at_s: 2.0", "at_s: -1.0"), "faults[0].at_s"),
        (edit("kind: stop", "kind: explode"), "faults"),
    ];
    for (yaml, expected) in &cases {
        let mut core = Core::new(CoreOptions::default());
        let errors = core.load_mission(yaml, T0).unwrap_err();
        assert!(
            errors.iter().any(|e| e.contains(expected)),
            "expected {expected:?} in {errors:?}"
        );
        assert_eq!(core.phase(), None);
        assert!(core.poll_requests(T0, |_| true).is_empty());
        assert_eq!(core.tick(T0 + 0.1).phase, FormationStatus::PHASE_IDLE);
    }
    // A rejected load leaves the loaded mission as it was and sends nothing new.
    let mut core = Core::new(CoreOptions::default());
    core.load_mission(&base(), T0).unwrap();
    assert_eq!(core.poll_requests(T0, |_| true).len(), 2);
    let errors = core.load_mission(&cases[3].0, T0 + 1.0).unwrap_err();
    assert!(!errors.is_empty());
    assert_eq!(core.phase(), Some(Phase::Loaded));
    assert_eq!(
        core.controller().unwrap().mission().name,
        "master_falls_behind"
    );
    assert!(core.poll_requests(T0 + 1.0, |_| true).is_empty());
}

#[test]
fn several_problems_are_reported_together() {
    let yaml = edit("vehicle: lauv_1", "vehicle: lauv_9").replace("at_s: 2.0", "at_s: -3.0");
    let errors = Core::new(CoreOptions::default())
        .load_mission(&yaml, T0)
        .unwrap_err();
    assert_eq!(errors.len(), 2, "{errors:?}");
}

#[test]
fn every_validation_error_of_a_mission_comes_back_at_once() {
    // Eight independent mistakes, in different sections of the file.
    let mistakes = [
        ("name: lauv_2", "name: lauv__2", "`team[1].name`"),
        (
            "{ lat: 41.185, lon: -8.70578176 }",
            "{ lat: 95.0, lon: -8.70578176 }",
            "`waypoints[1].lat`",
        ),
        ("speed: 1.0", "speed: 3.0", "`speed`"),
        ("depth: 0.0", "depth: -2.0", "`depth`"),
        (
            "epsilon: { percent: 15 }",
            "epsilon: { percent: -1 }",
            "`constraints.epsilon.percent`",
        ),
        ("d_min: 5.0", "d_min: 60.0", "`constraints.d_min`"),
        ("lead_in: 10.0", "lead_in: -5.0", "`method.lead_in`"),
        ("vehicle: lauv_1", "vehicle: lauv_9", "faults[0].vehicle"),
    ];
    let mut yaml = base();
    for (from, to, _) in &mistakes {
        assert!(yaml.contains(from), "{from}");
        yaml = yaml.replacen(from, to, 1);
    }
    let mut core = Core::new(CoreOptions::default());
    let errors = core.load_mission(&yaml, T0).unwrap_err();
    for (_, _, field) in &mistakes {
        assert_eq!(
            errors.iter().filter(|e| e.contains(field)).count(),
            1,
            "{field} once in {errors:#?}"
        );
    }
    assert_eq!(errors.len(), mistakes.len(), "{errors:#?}");
    assert_eq!(core.phase(), None);
    assert!(core.poll_requests(T0, |_| true).is_empty());
    // Each mistake alone is the only error.
    for (from, to, field) in &mistakes {
        let errors = Core::new(CoreOptions::default())
            .load_mission(&edit(from, to), T0)
            .unwrap_err();
        assert_eq!(errors.len(), 1, "{field}: {errors:#?}");
        assert!(errors[0].contains(field), "{field}: {errors:#?}");
    }
}

fn reply(req: &PlanControl, t: u8) -> PlanControl {
    PlanControl {
        r#type: t,
        op: req.op,
        request_id: req.request_id,
        plan_id: req.plan_id.clone(),
        // The bridge echoes the sender's client name (and GUID) in replies to it.
        client: req.client.clone(),
        ..Default::default()
    }
}

#[test]
fn requests_wait_for_the_bridge_and_fail_when_nobody_answers() {
    let opts = CoreOptions {
        bridge_timeout: 5.0,
        reply_timeout: 8.0,
        telemetry_timeout: 3.0,
    };
    let mut core = Core::new(opts);
    core.load_mission(&base(), T0).unwrap();
    // lauv_2's bridge is not listening: only lauv_1's LOAD goes out.
    let out = core.poll_requests(T0, |v| v == "lauv_1");
    assert_eq!(out.len(), 1);
    assert_eq!(out[0].vehicle, "lauv_1");
    assert_eq!(out[0].message.op, PlanControl::OP_LOAD);
    assert_eq!(out[0].message.r#type, PlanControl::TYPE_REQUEST);
    let spec = &out[0].message.plan_specification[0];
    assert_eq!(spec.plan_id, "master_falls_behind_lauv_1");
    assert_eq!(spec.maneuvers.len(), 3);
    assert_eq!(spec.transitions.len(), 2);
    // lauv_2's LOAD is held, then failed after the bridge timeout.
    core.tick(T0 + 4.0);
    assert!(core.poll_requests(T0 + 4.0, |v| v == "lauv_1").is_empty());
    core.tick(T0 + 6.0);
    assert!(core.poll_requests(T0 + 6.0, |_| true).is_empty());
    // lauv_1's LOAD was never answered: failed after the reply timeout.
    core.tick(T0 + 9.0);
    let s = core.summary(Outcome::Running, T0 + 9.0).unwrap();
    assert_eq!(s.requests.sent, 1);
    assert_eq!(s.requests.failed, 2);
    assert_eq!(
        s.events
            .iter()
            .filter(|e| e.kind == "command_failed")
            .count(),
        2
    );
}

#[test]
fn the_core_wakes_at_each_requests_timeout() {
    let opts = CoreOptions {
        bridge_timeout: 5.0,
        reply_timeout: 8.0,
        telemetry_timeout: 3.0,
    };
    let mut core = Core::new(opts);
    assert_eq!(core.poll_timeout(), None, "no mission, no timer");
    core.load_mission(&base(), T0).unwrap();
    // Held LOAD of lauv_2 (since T0); the sent one of lauv_1 (at T0 + 1).
    core.poll_requests(T0 + 1.0, |v| v == "lauv_1");
    let held = core.poll_timeout().unwrap();
    assert!((held - (T0 + 5.0)).abs() < 1e-6, "{held}");
    // Just before the bridge timeout nothing fails; at the deadline the held one does.
    core.tick(held - 0.01);
    assert_eq!(
        core.summary(Outcome::Running, held)
            .unwrap()
            .requests
            .failed,
        0
    );
    core.tick(held);
    assert_eq!(
        core.summary(Outcome::Running, held)
            .unwrap()
            .requests
            .failed,
        1
    );
    // Next: the sent LOAD's reply timeout.
    let sent = core.poll_timeout().unwrap();
    assert!((sent - (T0 + 9.0)).abs() < 1e-6, "{sent}");
    core.tick(sent);
    assert_eq!(
        core.summary(Outcome::Running, sent)
            .unwrap()
            .requests
            .failed,
        2
    );
    assert_eq!(core.poll_timeout(), None);
}

#[test]
fn start_skew_is_the_spread_of_the_start_acknowledgements() {
    let mut core = Core::new(CoreOptions::default());
    core.load_mission(&base(), T0).unwrap();
    for r in core.poll_requests(T0, |_| true) {
        let v = r.vehicle.clone();
        core.on_plan_control_reply(&v, &reply(&r.message, PlanControl::TYPE_SUCCESS), T0 + 0.1);
    }
    core.start(T0 + 1.0).unwrap();
    let starts = core.poll_requests(T0 + 1.0, |_| true);
    assert_eq!(starts.len(), 2);
    assert!(starts.iter().all(|r| r.message.op == PlanControl::OP_START));
    // A reply to somebody else's request (unknown id) changes nothing.
    let mut other = reply(&starts[0].message, PlanControl::TYPE_FAILURE);
    other.request_id = 999;
    core.on_plan_control_reply("lauv_1", &other, T0 + 1.05);
    core.on_plan_control_reply(
        "lauv_1",
        &reply(&starts[0].message, PlanControl::TYPE_IN_PROGRESS),
        T0 + 1.1,
    );
    core.on_plan_control_reply(
        "lauv_1",
        &reply(&starts[0].message, PlanControl::TYPE_SUCCESS),
        T0 + 1.2,
    );
    core.on_plan_control_reply(
        "lauv_2",
        &reply(&starts[1].message, PlanControl::TYPE_SUCCESS),
        T0 + 1.45,
    );
    let s = core.summary(Outcome::Running, T0 + 2.0).unwrap();
    assert!(
        (s.start_skew_s.unwrap() - 0.25).abs() < 1e-6,
        "{:?}",
        s.start_skew_s
    );
    assert_eq!(s.requests.failed, 0);
    assert_eq!(core.phase(), Some(Phase::Running));
    assert!(s.events.iter().any(|e| e.kind == "start_ack_skew"));
    let json = serde_json::to_value(&s).unwrap();
    for k in [
        "outcome",
        "phase_times",
        "start_skew_s",
        "vehicles",
        "events",
        "requests",
    ] {
        assert!(json.get(k).is_some(), "{k}");
    }
    assert_eq!(json["outcome"], "running");
}

#[test]
fn status_and_paths_of_a_loaded_mission() {
    let mut core = Core::new(CoreOptions::default());
    assert_eq!(core.tick(T0).phase, FormationStatus::PHASE_IDLE);
    core.load_mission(&base(), T0).unwrap();
    let st = core.tick(T0 + 0.1);
    assert_eq!(st.phase, FormationStatus::PHASE_LOADED);
    assert_eq!(st.mission_id, "master_falls_behind");
    assert_eq!(st.members.len(), 2);
    assert_eq!(st.members[1].name, "lauv_2");
    assert!((st.members[1].desired_distance - 50.0).abs() < 1e-9);
    assert!((st.members[1].epsilon - 7.5).abs() < 1e-9);
    let paths = core.paths(T0);
    assert_eq!(paths.len(), 2);
    let (name, p) = &paths[1];
    assert_eq!(name, "lauv_2");
    assert_eq!(p.header.frame_id, "formation");
    assert_eq!(p.poses.len(), 4); // X, then three waypoints
    let a = p.poses[1].pose.position;
    let x = p.poses[0].pose.position;
    // lauv_2 is 50 m east of the master's A (the frame's origin); X is 10 m before A.
    // (spherical path model vs the WGS-84 ENU frame: a few decimetres at 50 m)
    assert!((a.x - 50.0).abs() < 0.5 && a.y.abs() < 0.1, "{a:?}");
    assert!(((a.x - x.x).hypot(a.y - x.y) - 10.0).abs() < 0.1);
    // Operator actions in the wrong phase are refused with a reason.
    assert!(core.abort(T0).is_ok());
    let e = core.start(T0 + 1.0).unwrap_err();
    assert!(e.contains("start"), "{e}");
}

#[test]
fn a_foreign_reply_with_one_of_our_ids_is_not_taken_for_ours() {
    let mut core = Core::new(CoreOptions::default());
    core.set_request_writer("lauv_1", "01".repeat(16));
    core.set_request_writer("lauv_2", "02".repeat(16));
    core.load_mission(&base(), T0).unwrap();
    let loads = core.poll_requests(T0, |_| true);
    assert_eq!(loads.len(), 2);
    let ours = |r: &imc_ros2::ros::coordinator::core::OutRequest, t: u8| {
        let mut p = reply(&r.message, t);
        p.client_guid = if r.vehicle == "lauv_1" { "01" } else { "02" }.repeat(16);
        p
    };
    // Another client on lauv_1 used the same request id and name: its FAILURE (routed to
    // it by the bridge, so carrying its GUID) must not fail our LOAD.
    let mut foreign = reply(&loads[0].message, PlanControl::TYPE_FAILURE);
    foreign.client_guid = "ff".repeat(16);
    foreign.info = "someone else's plan failed".into();
    core.on_plan_control_reply(&loads[0].vehicle, &foreign, T0 + 0.1);
    // A reply to no ROS client (empty GUID, e.g. another IMC system's) neither.
    let mut nobody = reply(&loads[0].message, PlanControl::TYPE_FAILURE);
    nobody.client.clear();
    core.on_plan_control_reply(&loads[0].vehicle, &nobody, T0 + 0.1);
    let s = core.summary(Outcome::Running, T0 + 0.2).unwrap();
    assert_eq!(s.requests.failed, 0, "{:?}", s.events);
    assert_eq!(core.outstanding_requests(), 2);
    // Our own replies are taken: the mission proceeds to PREPARED-able state.
    for r in &loads {
        core.on_plan_control_reply(&r.vehicle, &ours(r, PlanControl::TYPE_SUCCESS), T0 + 0.3);
    }
    assert_eq!(core.outstanding_requests(), 0);
    let s = core.summary(Outcome::Running, T0 + 0.4).unwrap();
    assert_eq!(s.requests.failed, 0);
}

#[test]
fn an_oversized_mission_is_rejected_before_parsing() {
    let mut core = Core::new(CoreOptions::default());
    let limit = imc_ros2::ros::coordinator::core::MAX_MISSION_BYTES;
    // A valid mission padded with a YAML comment past the limit.
    let mut text = base();
    text.push_str("\n# ");
    text.push_str(&"x".repeat(limit));
    let errors = core.load_mission(&text, T0).unwrap_err();
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(errors[0].contains("limit"), "{errors:?}");
    assert_eq!(core.phase(), None);
    assert!(core.poll_requests(T0, |_| true).is_empty());
    // The same mission within the limit loads.
    core.load_mission(&base(), T0).unwrap();
}

#[test]
fn navigation_carries_course_over_ground_heading_and_forward_speed() {
    use imc_ros2::formation::controller::Input;
    use imc_ros2::ros::coordinator::formation_msgs::navigation_input;
    use imc_ros2::ros::msg::EstimatedState;
    // Heading north at 1 m/s through the water, set east by a 1 m/s current: the
    // ground velocity is north-east, and TC2's prediction needs all three.
    let es = EstimatedState {
        latitude: 41.185,
        longitude: -8.706,
        psi: 0.0,
        u: 1.0,
        vx: 1.0,
        vy: 1.0,
        ..Default::default()
    };
    let Some(Input::Navigation {
        member,
        speed,
        course,
        psi,
        u,
        ..
    }) = navigation_input(2, &es)
    else {
        panic!("no navigation input from a valid EstimatedState");
    };
    assert_eq!(member, 2);
    assert!((speed - 2f64.sqrt()).abs() < 1e-6, "speed {speed}");
    assert!(
        (course - std::f64::consts::FRAC_PI_4).abs() < 1e-6,
        "course {course}"
    );
    assert_eq!((psi, u), (0.0, 1.0));
    // Nearly stopped: the velocity's direction is noise, the heading stands in.
    let still = EstimatedState {
        vx: 0.01,
        vy: -0.02,
        psi: 1.0,
        ..es
    };
    let Some(Input::Navigation { course, .. }) = navigation_input(0, &still) else {
        panic!("no navigation input");
    };
    assert_eq!(course, 1.0);
}
