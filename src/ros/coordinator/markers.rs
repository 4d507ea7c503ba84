//! `/formation/markers` (visualization_msgs/MarkerArray): the mission as the
//! thesis's map view, for RViz and Foxglove. Pure: the node feeds telemetry and
//! the controller in, and publishes what [`MarkerView::build`] returns.
//!
//! Every array starts with a `DELETEALL` and then holds the whole picture, in the
//! `formation` frame (ENU at the master's first waypoint, tied to `map` on
//! `/tf_static`), stamped zero ("the latest transform"). Namespaces:
//!
//! | ns | what |
//! |---|---|
//! | `vehicles` | an arrow per member at its position and heading, coloured by behaviour |
//! | `names` | its name and behaviour as text above it |
//! | `targets`, `epsilon` | each slave's desired place (master + offset) and its TC1 epsilon circle |
//! | `d_min` | the TC2 circle of radius d_min around every member |
//! | `paths`, `waypoints`, `lead_in` | each member's planned path, its waypoints, its lead-in point X |
//! | `trails` | each member's track over the last [`MarkerView::trail_s`] seconds |
//!
//! Colours: running (path following) green, waiting (formation preservation)
//! yellow, violating TC1 orange, collision avoidance magenta, faulty or
//! detached red, idle or done grey.

use std::collections::{BTreeMap, VecDeque};

use crate::formation::Controller;
use crate::formation::controller::{Behaviour, MemberStatus};
use crate::formation::mission::{PathModel, Role};
use crate::geo::{Wgs84, destination, displacement, offset_ellipsoidal};
use crate::ros::msg::EstimatedState;
use crate::ros::std_types::{Point, Pose, Quaternion, RosHeader, Vector3};
use crate::ros::viz_types::{ColorRGBA, Marker, MarkerArray};

/// What a member is doing, for its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Look {
    /// Following its path.
    Running,
    /// Formation preservation.
    Waiting,
    /// A slave outside its epsilon.
    Violating,
    /// Collision avoidance.
    Avoiding,
    /// Out of the team (fault, detached).
    Faulty,
    /// No mission running for it (idle, done).
    Idle,
}

impl Look {
    /// The look of a member's status row.
    pub fn of(m: &MemberStatus, running: bool) -> Look {
        if !m.active {
            return Look::Faulty;
        }
        if !running || m.finished {
            return Look::Idle;
        }
        if m.role == Role::Slave && m.error.is_finite() && m.error > m.epsilon {
            return Look::Violating;
        }
        match m.behaviour {
            Behaviour::PathFollowing => Look::Running,
            Behaviour::Waiting(_) => Look::Waiting,
            Behaviour::CollisionAvoidance { .. } => Look::Avoiding,
        }
    }

    /// Its colour.
    pub fn color(self) -> ColorRGBA {
        let (r, g, b) = match self {
            Look::Running => (0.1, 0.8, 0.2),
            Look::Waiting => (0.95, 0.85, 0.1),
            Look::Violating => (1.0, 0.5, 0.0),
            Look::Avoiding => (0.85, 0.2, 0.85),
            Look::Faulty => (0.9, 0.1, 0.1),
            Look::Idle => (0.6, 0.6, 0.6),
        };
        ColorRGBA { r, g, b, a: 1.0 }
    }

    /// A word for the label.
    pub fn word(self) -> &'static str {
        match self {
            Look::Running => "running",
            Look::Waiting => "waiting",
            Look::Violating => "violating",
            Look::Avoiding => "avoiding",
            Look::Faulty => "faulty",
            Look::Idle => "idle",
        }
    }
}

/// A member's last pose and its trail.
#[derive(Debug, Clone, Default)]
struct Track {
    /// Absolute position and heading (rad, clockwise from north).
    last: Option<(Wgs84, f64)>,
    /// (time, position), oldest first.
    trail: VecDeque<(f64, Wgs84)>,
}

/// Trail points closer than this to the previous one are not kept, m.
const TRAIL_STEP_M: f64 = 1.0;
/// Most trail points per member (bounds memory whatever the rate).
const TRAIL_MAX_POINTS: usize = 5000;

/// The marker builder: positions and trails of the members.
#[derive(Debug, Clone)]
pub struct MarkerView {
    /// Trail length, s.
    pub trail_s: f64,
    /// The `formation` frame id (with the prefix).
    pub frame: String,
    tracks: BTreeMap<String, Track>,
}

fn point(origin: Wgs84, p: Wgs84) -> Point {
    let e = displacement(origin, p).to_enu();
    Point {
        x: e.east,
        y: e.north,
        z: e.up,
    }
}

fn circle(center: Point, radius: f64) -> Vec<Point> {
    (0..=36)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::TAU / 36.0;
            Point {
                x: center.x + radius * a.cos(),
                y: center.y + radius * a.sin(),
                z: center.z,
            }
        })
        .collect()
}

impl MarkerView {
    /// A builder drawing in `frame` with trails of `trail_s` seconds.
    pub fn new(frame: &str, trail_s: f64) -> MarkerView {
        MarkerView {
            trail_s,
            frame: frame.to_owned(),
            tracks: BTreeMap::new(),
        }
    }

    /// A member's telemetry (absolute position, heading) at `now`.
    pub fn on_estimated_state(&mut self, vehicle: &str, es: &EstimatedState, now: f64) {
        if !(es.latitude.is_finite() && es.longitude.is_finite() && es.psi.is_finite()) {
            return;
        }
        let Ok(p) = Wgs84::try_from_degrees(es.latitude, es.longitude, es.absolute_height) else {
            return;
        };
        let t = self.tracks.entry(vehicle.to_owned()).or_default();
        t.last = Some((p, f64::from(es.psi)));
        let far = t.trail.back().is_none_or(|(_, q)| {
            let d = displacement(*q, p);
            d.north.hypot(d.east) >= TRAIL_STEP_M
        });
        if far {
            t.trail.push_back((now, p));
        }
        while t.trail.len() > TRAIL_MAX_POINTS
            || t.trail.front().is_some_and(|(s, _)| now - s > self.trail_s)
        {
            t.trail.pop_front();
        }
    }

    /// Forgets every track (a new mission).
    pub fn clear(&mut self) {
        self.tracks.clear();
    }

    fn marker(&self, ns: &str, id: usize, r#type: i32, color: ColorRGBA) -> Marker {
        Marker {
            header: RosHeader {
                stamp: Default::default(),
                frame_id: self.frame.clone(),
            },
            ns: ns.to_owned(),
            id: i32::try_from(id).unwrap_or(i32::MAX),
            r#type,
            action: Marker::ADD,
            pose: Pose::default(),
            scale: Vector3 {
                x: 1.0,
                y: 1.0,
                z: 1.0,
            },
            color,
            ..Default::default()
        }
    }

    /// The whole picture for `controller` (None: only a `DELETEALL`).
    pub fn build(&self, controller: Option<&Controller>) -> MarkerArray {
        let mut markers = vec![Marker {
            action: Marker::DELETEALL,
            header: RosHeader {
                stamp: Default::default(),
                frame_id: self.frame.clone(),
            },
            ..Default::default()
        }];
        let Some(c) = controller else {
            return MarkerArray { markers };
        };
        let plan = c.team_plan();
        let Some(origin) = plan
            .members
            .get(c.master())
            .and_then(|m| m.path.waypoints().first().copied())
            .map(|a| Wgs84 { height: 0.0, ..a })
        else {
            return MarkerArray { markers };
        };
        let status = c.status();
        let running = matches!(
            status.phase,
            crate::formation::controller::Phase::Running
                | crate::formation::controller::Phase::Preparing
        );
        let d_min = c.mission().constraints.d_min;
        let model = c.mission().method.path_model;
        let master_pos = plan
            .members
            .get(c.master())
            .and_then(|m| self.tracks.get(&m.name))
            .and_then(|t| t.last)
            .map(|(p, _)| p);
        let grey = Look::Idle.color();
        for (i, m) in plan.members.iter().enumerate() {
            let row = status.members.iter().find(|r| r.name == m.name);
            let look = row.map_or(Look::Idle, |r| Look::of(r, running));
            let color = look.color();
            // Planned path, waypoints, lead-in.
            let wps: Vec<Point> = m
                .path
                .waypoints()
                .iter()
                .map(|w| point(origin, Wgs84 { height: 0.0, ..*w }))
                .collect();
            let lead_in = point(
                origin,
                Wgs84 {
                    height: 0.0,
                    ..m.lead_in
                },
            );
            let mut path = self.marker(
                "paths",
                i,
                Marker::LINE_STRIP,
                ColorRGBA { a: 0.6, ..color },
            );
            path.scale.x = 0.5;
            path.points = std::iter::once(lead_in)
                .chain(wps.iter().copied())
                .collect();
            markers.push(path);
            let mut wp = self.marker(
                "waypoints",
                i,
                Marker::SPHERE_LIST,
                ColorRGBA { a: 0.8, ..grey },
            );
            wp.scale = Vector3 {
                x: 2.0,
                y: 2.0,
                z: 2.0,
            };
            wp.points = wps;
            markers.push(wp);
            let mut x = self.marker("lead_in", i, Marker::CUBE, ColorRGBA { a: 0.8, ..grey });
            x.pose.position = lead_in;
            x.scale = Vector3 {
                x: 2.0,
                y: 2.0,
                z: 2.0,
            };
            markers.push(x);
            // The vehicle, its label, its d_min circle and trail.
            let track = self.tracks.get(&m.name);
            if let Some((p, psi)) = track.and_then(|t| t.last) {
                let at = point(origin, p);
                let yaw = std::f64::consts::FRAC_PI_2 - psi;
                let mut arrow = self.marker("vehicles", i, Marker::ARROW, color);
                arrow.pose = Pose {
                    position: at,
                    orientation: Quaternion {
                        x: 0.0,
                        y: 0.0,
                        z: (yaw / 2.0).sin(),
                        w: (yaw / 2.0).cos(),
                    },
                };
                arrow.scale = Vector3 {
                    x: 6.0,
                    y: 1.5,
                    z: 1.5,
                };
                markers.push(arrow);
                let mut text = self.marker("names", i, Marker::TEXT_VIEW_FACING, color);
                text.pose.position = Point {
                    z: at.z + 4.0,
                    ..at
                };
                text.scale.z = 3.0;
                text.text = format!("{} ({})", m.name, look.word());
                markers.push(text);
                let mut ring =
                    self.marker("d_min", i, Marker::LINE_STRIP, ColorRGBA { a: 0.5, ..grey });
                ring.scale.x = 0.3;
                ring.points = circle(at, d_min);
                markers.push(ring);
            }
            if let Some(t) = track
                && t.trail.len() >= 2
            {
                let mut trail = self.marker(
                    "trails",
                    i,
                    Marker::LINE_STRIP,
                    ColorRGBA { a: 0.7, ..color },
                );
                trail.scale.x = 0.3;
                trail.points = t.trail.iter().map(|(_, p)| point(origin, *p)).collect();
                markers.push(trail);
            }
            // A slave's desired place and epsilon.
            if m.role == Role::Slave
                && let Some(mp) = master_pos
            {
                let desired = match model {
                    PathModel::Spherical => {
                        destination(mp, m.east.atan2(m.north), m.desired_distance)
                    }
                    PathModel::Ellipsoidal => offset_ellipsoidal(mp, m.north, m.east),
                };
                let at = point(origin, desired);
                let mut target =
                    self.marker("targets", i, Marker::SPHERE, ColorRGBA { a: 0.8, ..color });
                target.pose.position = at;
                target.scale = Vector3 {
                    x: 1.5,
                    y: 1.5,
                    z: 1.5,
                };
                markers.push(target);
                let mut eps = self.marker(
                    "epsilon",
                    i,
                    Marker::LINE_STRIP,
                    ColorRGBA { a: 0.8, ..color },
                );
                eps.scale.x = 0.3;
                eps.points = circle(at, m.epsilon);
                markers.push(eps);
            }
        }
        MarkerArray { markers }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::formation::Mission;

    fn controller() -> Controller {
        let m = Mission::from_yaml(include_str!("../../../config/missions/demo.yaml")).unwrap();
        Controller::new(m, 0.0).unwrap()
    }

    fn state_at(p: Wgs84, psi: f32) -> EstimatedState {
        EstimatedState {
            latitude: p.lat_deg(),
            longitude: p.lon_deg(),
            psi,
            ..Default::default()
        }
    }

    fn of_ns<'a>(a: &'a MarkerArray, ns: &str) -> Vec<&'a Marker> {
        a.markers.iter().filter(|m| m.ns == ns).collect()
    }

    #[test]
    fn without_a_mission_only_delete_all() {
        let a = MarkerView::new("formation", 60.0).build(None);
        assert_eq!(a.markers.len(), 1);
        assert_eq!(a.markers[0].action, Marker::DELETEALL);
    }

    #[test]
    fn a_loaded_mission_shows_paths_vehicles_targets_and_trails() {
        let c = controller();
        let plan = c.team_plan();
        let n = plan.members.len();
        let mut v = MarkerView::new("formation", 60.0);
        // Before telemetry: paths, waypoints, lead-ins only.
        let a = v.build(Some(&c));
        assert_eq!(of_ns(&a, "paths").len(), n);
        assert!(of_ns(&a, "vehicles").is_empty());
        let first = &plan.members[0];
        let p = of_ns(&a, "paths")[0];
        assert_eq!(
            p.points.len(),
            first.path.waypoints().len() + 1,
            "X then A..Z"
        );
        assert_eq!(p.header.frame_id, "formation");
        // The master's first waypoint is the frame's origin.
        let master_path = of_ns(&a, "paths")[c.master()];
        let a0 = master_path.points[1];
        assert!(a0.x.abs() < 1e-6 && a0.y.abs() < 1e-6, "{a0:?}");
        // Every member at its lead-in, moving north for a while.
        for (k, t) in [(0.0, 0.0), (1.0, 5.0), (2.0, 10.0)] {
            for m in &plan.members {
                let p = offset_ellipsoidal(m.lead_in, t, 0.0);
                v.on_estimated_state(&m.name, &state_at(p, 0.0), k);
            }
        }
        let a = v.build(Some(&c));
        let arrows = of_ns(&a, "vehicles");
        assert_eq!(arrows.len(), n);
        // Heading north = ENU yaw 90 degrees.
        let q = arrows[0].pose.orientation;
        assert!((q.z - q.w).abs() < 1e-9 && q.z > 0.0, "{q:?}");
        assert_eq!(of_ns(&a, "names").len(), n);
        assert!(
            of_ns(&a, "names")[0]
                .text
                .starts_with(&plan.members[0].name)
        );
        assert_eq!(of_ns(&a, "d_min").len(), n);
        let slaves = plan
            .members
            .iter()
            .filter(|m| m.role == Role::Slave)
            .count();
        assert_eq!(of_ns(&a, "targets").len(), slaves);
        assert_eq!(of_ns(&a, "epsilon").len(), slaves);
        let trail = of_ns(&a, "trails");
        assert_eq!(trail.len(), n);
        assert_eq!(trail[0].points.len(), 3);
        // A slave's epsilon circle has the slave's epsilon as radius.
        let (i, slave) = plan
            .members
            .iter()
            .enumerate()
            .find(|(_, m)| m.role == Role::Slave)
            .unwrap();
        let target = of_ns(&a, "targets")
            .into_iter()
            .find(|m| m.id == i as i32)
            .unwrap();
        let eps = of_ns(&a, "epsilon")
            .into_iter()
            .find(|m| m.id == i as i32)
            .unwrap();
        let r = (eps.points[0].x - target.pose.position.x)
            .hypot(eps.points[0].y - target.pose.position.y);
        assert!((r - slave.epsilon).abs() < 1e-9, "{r} vs {}", slave.epsilon);
        // Old trail points go.
        let m0 = &plan.members[0];
        let far = offset_ellipsoidal(m0.lead_in, 50.0, 0.0);
        v.on_estimated_state(&m0.name, &state_at(far, 0.0), 100.0);
        let a = v.build(Some(&c));
        assert!(
            of_ns(&a, "trails").iter().all(|t| t.id != 0),
            "one point left: no line"
        );
    }

    #[test]
    fn colours_follow_the_behaviour() {
        let row = |active, behaviour, error| MemberStatus {
            name: "s".into(),
            role: Role::Slave,
            active,
            behaviour,
            progress: 0.0,
            distance_to_master: 10.0,
            desired_distance: 10.0,
            error,
            epsilon: 2.0,
            link_ok: true,
            finished: false,
            speed: 1.0,
        };
        assert_eq!(
            Look::of(&row(true, Behaviour::PathFollowing, 0.5), true),
            Look::Running
        );
        assert_eq!(
            Look::of(&row(true, Behaviour::PathFollowing, 3.0), true),
            Look::Violating
        );
        assert_eq!(
            Look::of(&row(false, Behaviour::PathFollowing, 0.0), true),
            Look::Faulty
        );
        assert_eq!(
            Look::of(&row(true, Behaviour::PathFollowing, 0.0), false),
            Look::Idle
        );
        let waiting =
            Behaviour::Waiting(crate::formation::controller::WaitReason::WithMaster { since: 0.0 });
        assert_eq!(Look::of(&row(true, waiting, 0.0), true), Look::Waiting);
        assert_ne!(Look::Running.color(), Look::Faulty.color());
    }
}
