//! Synthetic teams for benchmarks and allocation tests: a master and `n - 1`
//! slaves on a grid, heading north, fed positions in perfect formation.

use imc_ros2::formation::Controller;
use imc_ros2::formation::controller::Input;
use imc_ros2::formation::mission::{MemberSpec, Mission, Role};
use imc_ros2::geo::{Wgs84, destination};

use super::scenarios::ten_vehicle_mission;

/// A mission with `n` members (n >= 2): slaves on a 10 m grid behind the master.
pub fn grid_mission(n: usize) -> Mission {
    let mut m = ten_vehicle_mission();
    m.name = format!("grid_{n}");
    m.team.truncate(1);
    let per_row = 10usize;
    for i in 1..n.max(2) {
        let row = (i - 1) / per_row;
        let col = (i - 1) % per_row;
        m.team.push(MemberSpec {
            name: format!("auv_{i}"),
            role: Role::Slave,
            east: (col as f64 - 4.5) * 10.0,
            north: -10.0 * (row as f64 + 1.0),
        });
    }
    m.constraints.d_min = 3.0;
    m
}

/// A started controller for `grid_mission(n)` and a function giving every
/// member's position `s` metres along its path (perfect formation).
pub fn started_grid(n: usize) -> (Controller, Vec<Wgs84>) {
    let mut c =
        Controller::new(grid_mission(n), 0.0).unwrap_or_else(|e| panic!("grid mission: {e}"));
    let _ = c.start(0.0);
    while c.poll_command().is_some() {}
    while c.poll_event().is_some() {}
    let starts = (0..c.member_count())
        .filter_map(|i| {
            c.member_path(i)
                .and_then(|p| p.waypoints().first().copied())
        })
        .collect();
    (c, starts)
}

/// Feed every member its position `s` metres north of its first waypoint.
pub fn feed_formation(c: &mut Controller, starts: &[Wgs84], s: f64, now: f64) {
    for (i, a) in starts.iter().enumerate() {
        c.handle_input(
            Input::Navigation {
                member: i,
                position: destination(*a, 0.0, s),
                speed: 1.0,
                course: 0.0,
                psi: 0.0,
                u: 1.0,
            },
            now,
        );
    }
}
