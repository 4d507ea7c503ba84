//! The bridges' envelopes as the coordinator knows them: from the bridges' own
//! team file (`formation_coordinator --bridges config/vehicles.yaml`), the same
//! file `imc_bridge --vehicles` reads, so the two cannot disagree. A mission is
//! checked against them at load: its `speed_limits.max` and `speed` within
//! every member's `max_speed_mps`, its depth within `max_depth_m`, and every
//! member's path (waypoints and legs) inside the member's operating area. A
//! mission the bridges would refuse plan by plan is refused whole, before a
//! vehicle moves. Pure.

use std::collections::BTreeMap;

use crate::formation::Mission;
use crate::geo::WaypointPath;
use crate::ros::bridge::config::{BridgeFile, Limits};
use crate::ros::bridge::fence::Fence;

/// One bridge's limits and fence.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// Request limits.
    pub limits: Limits,
    /// Geofence.
    pub fence: Fence,
}

/// Envelopes by vehicle (ROS) name.
pub type Envelopes = BTreeMap<String, Envelope>;

/// The envelopes of every vehicle of a bridges' team file (checked as the
/// bridge checks it).
pub fn envelopes_of(file: &BridgeFile) -> Result<Envelopes, String> {
    let nodes = file.node_settings().map_err(|e| e.to_string())?;
    Ok(nodes
        .into_iter()
        .map(|n| {
            (
                n.name,
                Envelope {
                    limits: n.limits,
                    fence: n.fence,
                },
            )
        })
        .collect())
}

/// Every problem of `mission` against `envelopes`; `paths` are the members'
/// planned paths (name, path) as the controller built them.
pub fn check_mission(
    mission: &Mission,
    paths: &[(String, WaypointPath)],
    envelopes: &Envelopes,
) -> Vec<String> {
    let mut errors = Vec::new();
    if envelopes.is_empty() {
        return errors;
    }
    for m in &mission.team {
        let Some(env) = envelopes.get(&m.name) else {
            errors.push(format!(
                "team: {} has no bridge in the bridges' file (its limits are unknown)",
                m.name
            ));
            continue;
        };
        // Compared in f32, as the bridge compares the plans' speeds and depths.
        let max = env.limits.max_speed_mps;
        if mission.speed_limits.max as f32 > max {
            errors.push(format!(
                "speed_limits.max: {} m/s exceeds {}'s bridge limit max_speed_mps {max} m/s",
                mission.speed_limits.max, m.name
            ));
        }
        if mission.speed as f32 > max {
            errors.push(format!(
                "speed: {} m/s exceeds {}'s bridge limit max_speed_mps {max} m/s",
                mission.speed, m.name
            ));
        }
        let depth = env.limits.max_depth_m;
        if mission.depth as f32 > depth {
            errors.push(format!(
                "depth: {} m exceeds {}'s bridge limit max_depth_m {depth} m",
                mission.depth, m.name
            ));
        }
        let (Some(area), Some((_, path))) =
            (&env.fence.area, paths.iter().find(|(n, _)| *n == m.name))
        else {
            continue;
        };
        let wps = path.waypoints();
        if let Some(k) = wps.iter().position(|w| !area.contains(*w)) {
            errors.push(format!(
                "waypoints[{k}]: {}'s waypoint at {:.6}, {:.6} is outside its operating area",
                m.name,
                wps[k].lat_deg(),
                wps[k].lon_deg()
            ));
        } else if let Some(k) = wps.windows(2).position(|w| !area.leg_inside(w[0], w[1])) {
            errors.push(format!(
                "waypoints[{k}]: {}'s leg from waypoint {k} to {} leaves its operating area",
                m.name,
                k + 1
            ));
        }
    }
    errors
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const BRIDGES: &str = "\
bridge:
  limits: { max_speed_mps: 1.8, max_depth_m: 20.0 }
  fence:
    area:
      circle: { lat_deg: 41.1855, lon_deg: -8.7060, radius_m: 400.0 }
vehicles:
  - { name: lauv_1, link: tcp://127.0.0.1:6006, bridge_imc_id: 0x4001 }
  - { name: lauv_2, link: tcp://127.0.0.1:6007, bridge_imc_id: 0x4002 }
";

    fn mission(max: f64, depth: f64) -> Mission {
        let yaml = include_str!("../../../config/missions/demo.yaml");
        let mut m = crate::ros::coordinator::parse_mission_file(yaml)
            .unwrap()
            .mission;
        m.speed_limits.max = max;
        m.depth = depth;
        m.team.truncate(2);
        m
    }

    fn paths(m: &Mission, north_shift_deg: f64) -> Vec<(String, WaypointPath)> {
        m.team
            .iter()
            .map(|t| {
                let wps = m
                    .waypoints
                    .iter()
                    .map(|w| crate::geo::Wgs84::from_degrees(w.lat + north_shift_deg, w.lon, 0.0))
                    .collect();
                (t.name.clone(), WaypointPath::new(wps))
            })
            .collect()
    }

    #[test]
    fn speed_depth_and_area_are_checked_against_every_member() {
        let env = envelopes_of(&BridgeFile::from_yaml(BRIDGES).unwrap()).unwrap();
        let ok = mission(1.8, 0.0);
        assert_eq!(
            check_mission(&ok, &paths(&ok, 0.0), &env),
            Vec::<String>::new()
        );
        let fast = mission(2.0, 0.0);
        let e = check_mission(&fast, &paths(&fast, 0.0), &env);
        assert_eq!(e.len(), 2, "{e:?}");
        assert!(
            e[0].starts_with("speed_limits.max: 2 m/s exceeds lauv_1's"),
            "{e:?}"
        );
        let deep = mission(1.8, 30.0);
        assert!(check_mission(&deep, &paths(&deep, 0.0), &env)[0].starts_with("depth:"));
        // The whole track 0.01 deg (1.1 km) north: outside.
        let e = check_mission(&ok, &paths(&ok, 0.01), &env);
        assert!(e[0].starts_with("waypoints[0]: lauv_1's waypoint"), "{e:?}");
        // A member without a bridge.
        let mut lone = mission(1.8, 0.0);
        lone.team[1].name = "lauv_9".into();
        let e = check_mission(&lone, &paths(&lone, 0.0), &env);
        assert!(e[0].contains("lauv_9 has no bridge"), "{e:?}");
        // No bridges' file: nothing checked.
        assert!(check_mission(&fast, &[], &Envelopes::new()).is_empty());
    }

    #[test]
    fn the_core_refuses_a_mission_faster_than_the_bridges_at_load() {
        use crate::ros::coordinator::Core;
        let yaml = include_str!("../../../config/missions/demo.yaml");
        let mut env = envelopes_of(&BridgeFile::from_yaml(BRIDGES).unwrap()).unwrap();
        let lauv_1 = env["lauv_1"].clone();
        env.insert("lauv_3".into(), lauv_1);
        let mut core = Core::new(Default::default());
        core.load_mission(yaml, 0.0).unwrap();
        let mut core = Core::new(Default::default());
        core.set_envelopes(env.clone());
        // demo.yaml: speed_limits.max 2.0 > 1.8 for all three members.
        let e = core.load_mission(yaml, 0.0).unwrap_err();
        assert_eq!(e.len(), 3, "{e:?}");
        assert!(core.controller().is_none(), "nothing loaded");
        let slower = yaml.replace("max: 2.0", "max: 1.8");
        assert_ne!(slower, yaml);
        core.load_mission(&slower, 0.0).unwrap();
    }
}
