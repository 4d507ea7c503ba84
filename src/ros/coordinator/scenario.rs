//! Mission files: the formation mission (the formation core's YAML format) plus an
//! optional `faults:` section of timed faults for a simulated team, so that a
//! reference scenario ("stop slave B 14 s after start") runs unattended.
//!
//! The coordinator itself never injects faults (it only talks to bridges); the
//! faults are applied by whoever runs the simulated team - the in-process
//! simulated team of `formation_coordinator --simulate` and the end-to-end tests -
//! through `lauv_sim`'s fault interface at mission-relative times (seconds after
//! the START). A coordinator driving real vehicles ignores the section (and logs so).

use serde::Deserialize;

use crate::formation::Mission;
use crate::formation::validate::is_valid_name;
use crate::sim::faults::SimFault;

/// One timed fault of a scenario.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFault {
    /// Seconds after the mission START.
    pub at_s: f64,
    /// Team member (vehicle name).
    pub vehicle: String,
    /// The fault, as in the `lauv_sim` team file (`{ kind: stop, duration_s: 6 }`).
    pub fault: SimFault,
}

/// A parsed mission file.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionFile {
    /// The mission (not yet validated).
    pub mission: Mission,
    /// Timed faults for a simulated team (empty for most missions).
    pub faults: Vec<ScenarioFault>,
}

/// Most faults a scenario may hold.
pub const MAX_FAULTS: usize = 100;

/// Parses a mission file: the mission keys plus an optional `faults:` list.
/// Unknown keys are errors; fault entries are checked (time, vehicle, numbers).
/// Every problem found is returned, one line each. The mission itself is not
/// validated here (see [`check_mission_file`]).
pub fn parse_mission_file(text: &str) -> Result<MissionFile, Vec<String>> {
    let file = parse_mission_syntax(text)?;
    let errors = check_faults(&file.mission, &file.faults);
    if errors.is_empty() {
        Ok(file)
    } else {
        Err(errors)
    }
}

/// Every problem of a parsed mission file, one line each (empty = valid): the
/// mission's own checks (method section 7, all of them, not just the first),
/// the ROS names of the vehicles and the `faults:` entries. The path collision
/// check needs a valid mission and runs when the controller is built.
pub fn check_mission_file(file: &MissionFile) -> Vec<String> {
    let mut errors: Vec<String> = file
        .mission
        .validate_all()
        .iter()
        .map(ToString::to_string)
        .collect();
    errors.extend(check_ros_names(&file.mission));
    errors.extend(check_faults(&file.mission, &file.faults));
    errors
}

/// The syntax of a mission file only (YAML, mission schema, fault schema):
/// nothing is checked beyond what the parser needs.
pub fn parse_mission_syntax(text: &str) -> Result<MissionFile, Vec<String>> {
    let value: serde_yaml::Value =
        serde_yaml::from_str(text).map_err(|e| vec![format!("mission file: {e}")])?;
    let mut map = match value {
        serde_yaml::Value::Mapping(m) => m,
        _ => {
            return Err(vec![
                "mission file: expected a mapping of mission keys".into(),
            ]);
        }
    };
    let faults_value = map.remove("faults");
    let mission = if faults_value.is_none() {
        // Parse the original text so the parser's line numbers stay right.
        Mission::from_yaml(text).map_err(|e| vec![e.to_string()])
    } else {
        serde_yaml::from_value::<Mission>(serde_yaml::Value::Mapping(map))
            .map_err(|e| vec![format!("mission file: {e}")])
    };
    let faults: Result<Vec<ScenarioFault>, Vec<String>> = match faults_value {
        None | Some(serde_yaml::Value::Null) => Ok(Vec::new()),
        Some(v) => serde_yaml::from_value(v).map_err(|e| vec![format!("faults: {e}")]),
    };
    let (mission, faults) = match (mission, faults) {
        (Ok(m), Ok(f)) => (m, f),
        (m, f) => {
            let mut errors = Vec::new();
            if let Err(e) = m {
                errors.extend(e);
            }
            if let Err(e) = f {
                errors.extend(e);
            }
            return Err(errors);
        }
    };
    Ok(MissionFile { mission, faults })
}

fn check_faults(mission: &Mission, faults: &[ScenarioFault]) -> Vec<String> {
    let mut errors = Vec::new();
    if faults.len() > MAX_FAULTS {
        errors.push(format!(
            "faults: {} entries, at most {MAX_FAULTS}",
            faults.len()
        ));
        return errors;
    }
    for (i, f) in faults.iter().enumerate() {
        if !f.at_s.is_finite() || f.at_s < 0.0 {
            errors.push(format!("faults[{i}].at_s: {} must be >= 0 s", f.at_s));
        }
        if !mission.team.iter().any(|m| m.name == f.vehicle) {
            errors.push(format!(
                "faults[{i}].vehicle: {:?} is not a team member",
                f.vehicle
            ));
        }
        if let Err(e) = f.fault.validate() {
            errors.push(format!("faults[{i}].fault: {e}"));
        }
    }
    errors
}

/// ROS-name check of the vehicle names (beyond the core's rule: ROS also
/// forbids `__`, and the name becomes the namespace of the member's topics).
/// A name the core's rule already rejects is not reported again.
pub fn check_ros_names(mission: &Mission) -> Vec<String> {
    mission
        .team
        .iter()
        .enumerate()
        .filter(|(_, m)| {
            is_valid_name(&m.name)
                && ros2_client::Name::new(&format!("/{}", m.name), "path").is_err()
        })
        .map(|(i, m)| {
            format!(
                "mission field `team[{i}].name`: {:?} is not usable as a ROS namespace",
                m.name
            )
        })
        .collect()
}
