//! The mission preview the plan view draws while the operator edits: the same
//! checks the coordinator runs before it accepts a mission
//! ([`check_mission_file`]: every field, the ROS names; then the path collision
//! check of [`plan_team`](crate::formation::plan::plan_team)), each error keyed by the field it concerns, and the
//! generated paths and lead-in points in the map frame. Also the mission's
//! YAML (export) and its parsing (import). Pure.

use serde::Serialize;

use crate::formation::plan::{check_path_collisions, plan_members};
use crate::formation::{FormationError, Mission};
use crate::ros::coordinator::{MissionFile, check_mission_file, parse_mission_syntax};

use super::state::Projection;

/// Field of an error that concerns the whole mission.
pub const MISSION_FIELD: &str = "mission";

/// A validation error and the field it concerns (`constraints.d_min`,
/// `team[1].east`, `waypoints[0].lat`, ... or `mission`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FieldError {
    /// Path of the field in the mission (as in the YAML file).
    pub field: String,
    /// What is wrong.
    pub message: String,
}

/// The plan of one member, drawn on the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MemberPreview {
    /// Vehicle name.
    pub name: String,
    /// `master` or `slave`.
    pub role: &'static str,
    /// The path's waypoints in the map frame, (east, north) m.
    pub path: Vec<[f64; 2]>,
    /// The lead-in point X, (east, north) m.
    pub lead_in: [f64; 2],
    /// TC1 epsilon, m (0 for the master).
    pub epsilon: f64,
    /// Desired distance to the master, m.
    pub desired_distance: f64,
    /// Path length, m.
    pub length: f64,
}

/// The result of a preview.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Preview {
    /// No errors: the coordinator would accept it.
    pub valid: bool,
    /// Every error, in field order.
    pub errors: Vec<FieldError>,
    /// Paths (empty when the geometry itself is unusable: too few or
    /// out-of-range waypoints, non-finite offsets).
    pub members: Vec<MemberPreview>,
    /// Estimated duration (master path / speed), s.
    pub estimated_duration: Option<f64>,
    /// The mission as the project's YAML (what Load sends, what Export saves).
    pub yaml: String,
}

/// Splits the coordinator's error text into (field, message): its field errors
/// read "mission field `F`: M"; the collision check concerns `constraints.d_min`.
fn field_error(e: &str) -> FieldError {
    if let Some(rest) = e.strip_prefix("mission field `")
        && let Some((field, msg)) = rest.split_once("`: ")
    {
        return FieldError {
            field: field.to_owned(),
            message: msg.to_owned(),
        };
    }
    FieldError {
        field: MISSION_FIELD.to_owned(),
        message: e.to_owned(),
    }
}

fn geometry_usable(m: &Mission) -> bool {
    m.waypoints.len() >= 2
        && m.waypoints.len() <= crate::formation::validate::MAX_WAYPOINTS
        && m.team.len() <= crate::formation::validate::MAX_MEMBERS
        && m.waypoints.iter().all(|w| {
            w.lat.is_finite()
                && w.lon.is_finite()
                && (-90.0..=90.0).contains(&w.lat)
                && (-180.0..=180.0).contains(&w.lon)
        })
        && m.team
            .iter()
            .all(|t| t.east.is_finite() && t.north.is_finite() && t.east.hypot(t.north) < 1e6)
        && m.method.lead_in.is_finite()
        && m.method.lead_in.abs() < 1e6
}

/// The preview of `mission` in the frame `proj`.
pub fn preview(mission: &Mission, proj: &Projection) -> Preview {
    let file = MissionFile {
        mission: mission.clone(),
        faults: Vec::new(),
    };
    let mut errors: Vec<FieldError> = check_mission_file(&file)
        .iter()
        .map(|e| field_error(e))
        .collect();
    let mut members = Vec::new();
    let mut estimated_duration = None;
    if geometry_usable(mission) {
        let plans = plan_members(mission);
        // The coordinator runs the collision check once every field passed.
        if errors.is_empty()
            && let Err(e) = check_path_collisions(&plans, mission.constraints.d_min)
        {
            errors.push(FieldError {
                field: "constraints.d_min".into(),
                message: e.to_string(),
            });
        }
        let local = |w: &crate::geo::Wgs84| proj.to_local(w.lat_deg(), w.lon_deg());
        members = plans
            .iter()
            .map(|p| MemberPreview {
                name: p.name.clone(),
                role: match p.role {
                    crate::formation::mission::Role::Master => "master",
                    crate::formation::mission::Role::Slave => "slave",
                },
                path: p.path.waypoints().iter().map(local).collect(),
                lead_in: local(&p.lead_in),
                epsilon: p.epsilon,
                desired_distance: p.desired_distance,
                length: p.path.length(),
            })
            .collect();
        if let Some(m) = mission.master_index().and_then(|i| plans.get(i))
            && mission.speed.is_finite()
            && mission.speed > 0.0
        {
            estimated_duration = Some(m.path.length() / mission.speed);
        }
    }
    Preview {
        valid: errors.is_empty(),
        errors,
        members,
        estimated_duration,
        yaml: mission_to_yaml(mission),
    }
}

/// The preview of a mission given as JSON (the page's draft). A draft that does
/// not fit the mission schema is one `mission` error and draws nothing.
pub fn preview_json(value: serde_json::Value, proj: &Projection) -> Preview {
    match serde_json::from_value::<Mission>(value) {
        Ok(m) => preview(&m, proj),
        Err(e) => Preview {
            valid: false,
            errors: vec![FieldError {
                field: MISSION_FIELD.into(),
                message: format!("mission does not fit the schema: {e}"),
            }],
            members: Vec::new(),
            estimated_duration: None,
            yaml: String::new(),
        },
    }
}

/// The mission as YAML in the project's mission format (what
/// `config/missions/*.yaml` hold and `load_mission` takes).
pub fn mission_to_yaml(m: &Mission) -> String {
    let body = serde_yaml::to_string(m).unwrap_or_default();
    format!("# Formation mission written by formation_console.\n{body}")
}

/// Parses a mission file (import). A `faults:` section (simulated faults of a
/// scenario) is not a mission's: it is reported and dropped.
pub fn mission_from_yaml(text: &str) -> Result<(Mission, Vec<String>), Vec<FieldError>> {
    match parse_mission_syntax(text) {
        Ok(f) => {
            let notes = if f.faults.is_empty() {
                Vec::new()
            } else {
                vec![format!(
                    "{} simulated faults of the file were not imported",
                    f.faults.len()
                )]
            };
            Ok((f.mission, notes))
        }
        Err(errs) => Err(errs.iter().map(|e| field_error(e)).collect()),
    }
}

/// The errors the coordinator itself would report for `mission` (the gate of
/// Load: nothing is sent unless this is empty).
pub fn mission_errors(mission: &Mission) -> Vec<FieldError> {
    let p = preview(mission, &Projection::at(0.0, 0.0));
    if p.valid {
        return Vec::new();
    }
    p.errors
}

impl From<&FormationError> for FieldError {
    fn from(e: &FormationError) -> FieldError {
        field_error(&e.to_string())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    const DEMO: &str = include_str!("../../config/missions/demo.yaml");

    fn demo() -> Mission {
        Mission::from_yaml(DEMO).unwrap()
    }

    fn proj() -> Projection {
        Projection::at(41.18518, -8.7062)
    }

    #[test]
    fn a_valid_mission_gives_every_path_and_lead_in_point() {
        let p = preview(&demo(), &proj());
        assert!(p.valid, "{:?}", p.errors);
        assert_eq!(p.members.len(), 3);
        // Master's A at the origin; lauv_2 30 m east of it; lead-in 20 m before A.
        let m = &p.members[0];
        assert!(m.path[0][0].abs() < 1e-6 && m.path[0][1].abs() < 1e-6);
        assert!((m.lead_in[1] + 20.0).abs() < 0.1, "{:?}", m.lead_in);
        let s = &p.members[1];
        // Spherical displacement (the thesis path model) seen on the ellipsoid: within 0.3 %.
        assert!((s.path[0][0] - 30.0).abs() < 0.1, "{:?}", s.path[0]);
        assert!((s.epsilon - 6.0).abs() < 1e-9);
        assert!(p.estimated_duration.unwrap() > 60.0);
    }

    #[test]
    fn d_min_above_the_spacing_is_an_error_of_that_field_and_paths_still_show() {
        let mut m = demo();
        m.constraints.d_min = 40.0;
        let p = preview(&m, &proj());
        assert!(!p.valid);
        assert!(
            p.errors.iter().any(|e| e.field == "constraints.d_min"),
            "{:?}",
            p.errors
        );
        assert_eq!(p.members.len(), 3, "the operator still sees the paths");
    }

    #[test]
    fn errors_name_their_fields() {
        let mut m = demo();
        m.speed = 5.0;
        m.waypoints[1].lat = f64::NAN;
        m.team[1].name = "2bad".into();
        let p = preview(&m, &proj());
        let fields: Vec<&str> = p.errors.iter().map(|e| e.field.as_str()).collect();
        assert!(fields.contains(&"speed"), "{fields:?}");
        assert!(fields.contains(&"waypoints[1].lat"), "{fields:?}");
        assert!(fields.contains(&"team[1].name"), "{fields:?}");
        assert!(p.members.is_empty(), "a NaN waypoint draws nothing");
    }

    #[test]
    fn yaml_export_imports_back_to_the_same_mission() {
        let m = demo();
        let yaml = preview(&m, &proj()).yaml;
        let (back, notes) = mission_from_yaml(&yaml).unwrap();
        assert_eq!(back, m);
        assert!(notes.is_empty());
        // The coordinator's own parser takes it as well.
        assert!(parse_mission_syntax(&yaml).is_ok());
    }

    #[test]
    fn json_drafts_that_do_not_fit_are_one_mission_error() {
        let p = preview_json(serde_json::json!({"name": "x", "bogus": 1}), &proj());
        assert!(!p.valid);
        assert_eq!(p.errors[0].field, "mission");
        let v = serde_json::to_value(demo()).unwrap();
        assert!(preview_json(v, &proj()).valid);
        let bad = mission_from_yaml("name: [").unwrap_err();
        assert_eq!(bad[0].field, "mission");
    }
}
