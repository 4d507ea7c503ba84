//! Planning (method section 2) and the plan requests (section 3 and 5).
#![allow(clippy::unwrap_used)]

use imc_ros2::formation::FormationError;
use imc_ros2::formation::mission::{Mission, PathModel};
use imc_ros2::formation::plan::{check_path_collisions, displaced_waypoints, plan_team};
use imc_ros2::formation::request::{
    FormationManeuver, prepare_plan, resume_plan, retreat_plan, wait_plan,
};
use imc_ros2::geo::{WaypointPath, Wgs84, bearing, destination, haversine_distance};

fn load(name: &str) -> Mission {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("config/missions")
        .join(name);
    Mission::from_yaml(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn slave_waypoints_are_the_master_waypoints_displaced_by_the_offset() {
    let m = load("slave_b_falls_behind.yaml");
    let plan = plan_team(&m).unwrap();
    let master = &plan.members[plan.master];
    for s in plan.members.iter().filter(|s| s.epsilon > 0.0) {
        for (a, b) in master.path.waypoints().iter().zip(s.path.waypoints()) {
            // Distance d_ms and bearing atan2(east, north) from each master waypoint.
            assert!((haversine_distance(*a, *b) - s.desired_distance).abs() < 1e-6);
            let expected = s.east.atan2(s.north);
            assert!((bearing(*a, *b) - expected).abs() < 1e-6);
        }
        // Translated path: same length.
        assert!((s.path.length() - master.path.length()).abs() < 0.01);
    }
}

#[test]
fn spherical_and_ellipsoidal_paths_agree_to_centimetres() {
    let m = load("master_falls_behind.yaml");
    let wps: Vec<Wgs84> = m
        .waypoints
        .iter()
        .map(|w| Wgs84::from_degrees(w.lat, w.lon, 0.0))
        .collect();
    let s = displaced_waypoints(&wps, 50.0, 0.0, PathModel::Spherical);
    let e = displaced_waypoints(&wps, 50.0, 0.0, PathModel::Ellipsoidal);
    for (a, b) in s.iter().zip(&e) {
        let gap = haversine_distance(*a, *b);
        assert!(gap < 0.15, "{gap}");
        assert!(gap > 0.0, "the two models are distinct computations");
    }
}

#[test]
fn lead_in_points_are_20_m_before_a_on_the_first_leg_extended() {
    let m = load("slave_catches_up.yaml");
    let plan = plan_team(&m).unwrap();
    for mp in &plan.members {
        let w = mp.path.waypoints();
        assert!((haversine_distance(mp.lead_in, w[0]) - 20.0).abs() < 0.05);
        assert!(
            (haversine_distance(mp.lead_in, w[1]) - haversine_distance(w[0], w[1]) - 20.0).abs()
                < 0.05
        );
    }
    let mut m2 = m.clone();
    m2.method.lead_in = 35.0;
    let p2 = plan_team(&m2).unwrap();
    assert!(
        (haversine_distance(p2.members[0].lead_in, p2.members[0].path.waypoints()[0]) - 35.0).abs()
            < 0.05
    );
}

#[test]
fn estimated_duration_is_path_length_over_speed() {
    let mut m = load("slave_b_falls_behind.yaml");
    let plan = plan_team(&m).unwrap();
    assert!(
        (plan.estimated_duration - 300.0).abs() < 0.1,
        "{}",
        plan.estimated_duration
    );
    m.speed = 1.5;
    let plan = plan_team(&m).unwrap();
    assert!((plan.estimated_duration - 200.0).abs() < 0.1);
}

#[test]
fn path_collision_check_reports_pair_leg_and_closest_distance() {
    let m = load("slave_b_falls_behind.yaml");
    let mut plan = plan_team(&m).unwrap();
    check_path_collisions(&plan.members, 5.0).unwrap();
    // Make lauv_3's second leg cross lauv_2's: its last waypoint moves 40 m east,
    // so at mid-leg the two paths meet.
    let w = plan.members[2].path.waypoints().to_vec();
    let moved = destination(w[2], std::f64::consts::FRAC_PI_2, 80.0);
    plan.members[2].path = WaypointPath::new(vec![w[0], w[1], moved]);
    match check_path_collisions(&plan.members, 5.0) {
        Err(FormationError::PathCollision {
            a,
            b,
            leg,
            closest,
            d_min,
        }) => {
            assert_eq!((a.as_str(), b.as_str(), leg), ("lauv_2", "lauv_3", 1));
            assert!(closest < 1.0, "{closest}");
            assert_eq!(d_min, 5.0);
        }
        other => panic!("{other:?}"),
    }
    // The strict bound: d > d_min is required, so d_min = desired distance fails.
    let plan = plan_team(&m).unwrap();
    assert!(check_path_collisions(&plan.members, 28.29).is_err());
    assert!(check_path_collisions(&plan.members, 28.0).is_ok());
}

#[test]
fn plan_builders_follow_the_method() {
    let m = load("slave_b_falls_behind.yaml");
    let plan = plan_team(&m).unwrap();
    let mp = &plan.members[1];
    let w = mp.path.waypoints();
    let prep = prepare_plan("x_lauv_2", mp.lead_in, w[0], 0.0, 1.0);
    assert_eq!(prep.plan_id, "x_lauv_2_prepare");
    assert_eq!(prep.maneuvers.len(), 2);
    assert!(
        matches!(prep.maneuvers[0].1, FormationManeuver::Goto { target, .. } if target == mp.lead_in)
    );
    assert!(
        matches!(prep.maneuvers[1].1, FormationManeuver::Goto { target, .. } if target == w[0])
    );
    let res = resume_plan("x_lauv_2", w, 1, 0.0, 1.2);
    assert_eq!(res.plan_id, "x_lauv_2 from WP 1");
    assert_eq!(res.maneuvers.len(), w.len() - 1);
    assert_eq!(res.maneuvers[0].0, "wp1");
    assert!(
        matches!(res.maneuvers[0].1, FormationManeuver::Goto { target, speed, .. } if target == w[1] && speed == 1.2)
    );
    let wait = wait_plan("x_lauv_2", w[0], 0.0, 3.0, 1.0);
    assert!(
        matches!(wait.maneuvers[0].1, FormationManeuver::StationKeeping { radius, duration: 0, .. } if radius == 3.0)
    );
    let r = retreat_plan("x_lauv_2", w[1], 0.0, 1.0);
    assert_eq!(r.plan_id, "x_lauv_2_retreat");
}
