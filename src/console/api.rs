//! The JSON API's request and reply types, and the pure decision of what a
//! command does: [`plan_command`] checks the action against the rules of
//! [`super::actions`] and the mission against the coordinator's own validation,
//! and yields the ROS calls to make ([`RosCall`]) - or the refusal, in which
//! case nothing is sent anywhere.

use serde::{Deserialize, Serialize};

use crate::formation::Mission;

use super::actions::{OperatorAction, check};
use super::preview::{FieldError, MISSION_FIELD, mission_errors, mission_to_yaml};
use super::state::ConsoleState;

/// `POST /api/command`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandRequest {
    /// The action.
    pub action: OperatorAction,
    /// The mission (Load, Replan), as the page's JSON draft.
    #[serde(default)]
    pub mission: Option<serde_json::Value>,
    /// The member (Detach, Attach).
    #[serde(default)]
    pub vehicle: Option<String>,
}

/// The reply to a command: to the client that sent it only.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CommandReply {
    /// The command was carried out and the coordinator accepted it.
    pub ok: bool,
    /// What happened.
    pub message: String,
    /// Mission errors (Load, Replan), by field.
    pub errors: Vec<FieldError>,
}

impl CommandReply {
    /// A refusal with a message.
    pub fn refused(message: impl Into<String>) -> CommandReply {
        CommandReply {
            ok: false,
            message: message.into(),
            errors: Vec::new(),
        }
    }
}

/// `POST /api/preview` and `POST /api/export`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionRequest {
    /// The page's draft.
    pub mission: serde_json::Value,
}

/// `POST /api/import`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImportRequest {
    /// A mission file's text.
    pub yaml: String,
}

/// The reply to an import.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImportReply {
    /// The mission (None when the text is not a mission file).
    pub mission: Option<Mission>,
    /// Parse errors.
    pub errors: Vec<FieldError>,
    /// Remarks (parts of the file that were not imported).
    pub notes: Vec<String>,
}

/// One call to the coordinator's services.
#[derive(Debug, Clone, PartialEq)]
pub enum RosCall {
    /// `/formation/load_mission` with this YAML.
    LoadMission(String),
    /// A `std_srvs/Trigger` service of `/formation` (prepare, start, abort, replan).
    Trigger(&'static str),
    /// `/formation/detach`.
    Detach(String),
    /// `/formation/attach`.
    Attach(String),
}

/// What a command does once checked: calls in order, stopping at the first
/// that fails; `mission` is remembered as the last loaded when all succeed.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The action.
    pub action: OperatorAction,
    /// The calls.
    pub calls: Vec<RosCall>,
    /// The mission sent (Load, Replan).
    pub mission: Option<Mission>,
}

fn mission_of(
    req: &CommandRequest,
    state: &ConsoleState,
    now: f64,
) -> Result<Mission, CommandReply> {
    let Some(v) = req.mission.clone() else {
        return Err(CommandReply::refused(format!(
            "{} needs a mission",
            req.action.name()
        )));
    };
    let m: Mission = serde_json::from_value(v).map_err(|e| CommandReply {
        ok: false,
        message: "the mission does not fit the schema".into(),
        errors: vec![FieldError {
            field: MISSION_FIELD.into(),
            message: e.to_string(),
        }],
    })?;
    let errors = mission_errors(&m);
    if !errors.is_empty() {
        return Err(CommandReply {
            ok: false,
            message: format!("the mission has {} errors; nothing was sent", errors.len()),
            errors,
        });
    }
    let names: Vec<String> = m.team.iter().map(|t| t.name.clone()).collect();
    let down = state.links_not_up(&names, now);
    if !down.is_empty() {
        return Err(CommandReply::refused(format!(
            "link not up: {}; nothing was sent",
            down.join(", ")
        )));
    }
    Ok(m)
}

/// The mission file to load, or the refusal when it cannot be written.
fn yaml_of(m: &Mission) -> Result<String, CommandReply> {
    mission_to_yaml(m).map_err(CommandReply::refused)
}

/// Decides what `req` does in `state` at `now`: the ROS calls, or why not.
pub fn plan_command(
    req: &CommandRequest,
    state: &ConsoleState,
    now: f64,
) -> Result<Plan, CommandReply> {
    let avail = check(req.action, &state.action_inputs(now));
    if !avail.enabled {
        return Err(CommandReply::refused(format!(
            "{} is not possible now: {}",
            req.action.name(),
            avail.reason
        )));
    }
    let member = || -> Result<String, CommandReply> {
        let v = req.vehicle.clone().unwrap_or_default();
        let in_team = state
            .snapshot(now)
            .status
            .is_some_and(|s| s.members.iter().any(|m| m.name == v));
        if in_team {
            Ok(v)
        } else {
            Err(CommandReply::refused(format!(
                "{v:?} is not a member of the team"
            )))
        }
    };
    let (calls, mission) = match req.action {
        OperatorAction::Load => {
            let m = mission_of(req, state, now)?;
            (vec![RosCall::LoadMission(yaml_of(&m)?)], Some(m))
        }
        OperatorAction::Replan => {
            let m = mission_of(req, state, now)?;
            // Stop first when the team is busy; a finished or aborted mission
            // only needs the new one loaded.
            let busy = matches!(
                state.phase(now),
                Some(crate::ros::msg::FormationStatus::PHASE_LOADED)
                    | Some(crate::ros::msg::FormationStatus::PHASE_PREPARING)
                    | Some(crate::ros::msg::FormationStatus::PHASE_PREPARED)
                    | Some(crate::ros::msg::FormationStatus::PHASE_RUNNING)
            );
            let mut calls = Vec::new();
            if busy {
                calls.push(RosCall::Trigger("replan"));
            }
            calls.push(RosCall::LoadMission(yaml_of(&m)?));
            (calls, Some(m))
        }
        OperatorAction::Prepare => (vec![RosCall::Trigger("prepare")], None),
        OperatorAction::Start => (vec![RosCall::Trigger("start")], None),
        OperatorAction::Abort => (vec![RosCall::Trigger("abort")], None),
        OperatorAction::Detach => (vec![RosCall::Detach(member()?)], None),
        OperatorAction::Attach => (vec![RosCall::Attach(member()?)], None),
    };
    Ok(Plan {
        action: req.action,
        calls,
        mission,
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::console::state::Projection;
    use crate::ros::msg::{EstimatedState, FormationMember, FormationStatus, LinkState};

    const T0: f64 = 2_000_000.0;
    const DEMO: &str = include_str!("../../config/missions/demo.yaml");

    fn team_state(phase: u8) -> ConsoleState {
        let mut st = ConsoleState::new(Projection::at(41.18518, -8.7062));
        let mut members = Vec::new();
        for v in ["lauv_1", "lauv_2", "lauv_3"] {
            st.on_link(
                v,
                &LinkState {
                    up: true,
                    ..LinkState::default()
                },
                T0,
            );
            st.on_estimated_state(
                v,
                &EstimatedState {
                    latitude: 41.185,
                    longitude: -8.7062,
                    ..EstimatedState::default()
                },
                T0,
            );
            members.push(FormationMember {
                name: v.into(),
                link_ok: true,
                ..FormationMember::default()
            });
        }
        st.on_status(
            FormationStatus {
                phase,
                members,
                ..FormationStatus::default()
            },
            T0,
        );
        st
    }

    fn req(action: OperatorAction, mission: Option<serde_json::Value>) -> CommandRequest {
        CommandRequest {
            action,
            mission,
            vehicle: None,
        }
    }

    fn demo_json() -> serde_json::Value {
        serde_json::to_value(Mission::from_yaml(DEMO).unwrap()).unwrap()
    }

    #[test]
    fn load_sends_the_validated_mission_yaml() {
        let st = team_state(FormationStatus::PHASE_IDLE);
        let p = plan_command(&req(OperatorAction::Load, Some(demo_json())), &st, T0).unwrap();
        let [RosCall::LoadMission(yaml)] = p.calls.as_slice() else {
            panic!("{:?}", p.calls)
        };
        assert_eq!(
            Mission::from_yaml(yaml).unwrap(),
            Mission::from_yaml(DEMO).unwrap()
        );
    }

    #[test]
    fn an_invalid_mission_sends_nothing_and_names_the_field() {
        let st = team_state(FormationStatus::PHASE_IDLE);
        let mut m = demo_json();
        m["constraints"]["d_min"] = serde_json::json!(40.0);
        let r = plan_command(&req(OperatorAction::Load, Some(m)), &st, T0).unwrap_err();
        assert!(!r.ok);
        assert!(
            r.errors.iter().any(|e| e.field == "constraints.d_min"),
            "{r:?}"
        );
        let r = plan_command(&req(OperatorAction::Load, None), &st, T0).unwrap_err();
        assert!(r.message.contains("needs a mission"));
        let r = plan_command(
            &req(OperatorAction::Load, Some(serde_json::json!({"x": 1}))),
            &st,
            T0,
        )
        .unwrap_err();
        assert_eq!(r.errors[0].field, "mission");
    }

    #[test]
    fn a_member_with_no_link_blocks_load_and_start() {
        let mut st = team_state(FormationStatus::PHASE_IDLE);
        st.on_link(
            "lauv_3",
            &LinkState {
                up: false,
                ..LinkState::default()
            },
            T0,
        );
        let r = plan_command(&req(OperatorAction::Load, Some(demo_json())), &st, T0).unwrap_err();
        assert!(r.message.contains("lauv_3"), "{}", r.message);
        let mut st = team_state(FormationStatus::PHASE_LOADED);
        st.on_link(
            "lauv_2",
            &LinkState {
                up: false,
                ..LinkState::default()
            },
            T0,
        );
        let r = plan_command(&req(OperatorAction::Start, None), &st, T0).unwrap_err();
        assert!(r.message.contains("lauv_2"), "{}", r.message);
        // Abort goes through whatever the links.
        let p = plan_command(&req(OperatorAction::Abort, None), &st, T0).unwrap();
        assert_eq!(p.calls, vec![RosCall::Trigger("abort")]);
    }

    #[test]
    fn wrong_phase_is_refused_and_replan_stops_first() {
        let st = team_state(FormationStatus::PHASE_RUNNING);
        let r = plan_command(&req(OperatorAction::Load, Some(demo_json())), &st, T0).unwrap_err();
        assert!(r.message.contains("RUNNING"), "{}", r.message);
        let p = plan_command(&req(OperatorAction::Replan, Some(demo_json())), &st, T0).unwrap();
        assert_eq!(p.calls[0], RosCall::Trigger("replan"));
        assert!(matches!(p.calls[1], RosCall::LoadMission(_)));
        let done = team_state(FormationStatus::PHASE_DONE);
        let p = plan_command(&req(OperatorAction::Replan, Some(demo_json())), &done, T0).unwrap();
        assert_eq!(p.calls.len(), 1);
        // Without a coordinator nothing goes.
        let r = plan_command(&req(OperatorAction::Abort, None), &st, T0 + 60.0).unwrap_err();
        assert!(r.message.contains("coordinator"));
    }

    #[test]
    fn detach_needs_a_team_member() {
        let st = team_state(FormationStatus::PHASE_RUNNING);
        let mut r = req(OperatorAction::Detach, None);
        r.vehicle = Some("lauv_9".into());
        assert!(plan_command(&r, &st, T0).is_err());
        r.vehicle = Some("lauv_2".into());
        assert_eq!(
            plan_command(&r, &st, T0).unwrap().calls,
            vec![RosCall::Detach("lauv_2".into())]
        );
    }

    #[test]
    fn requests_parse_strictly() {
        let r: CommandRequest = serde_json::from_str(r#"{"action":"start"}"#).unwrap();
        assert_eq!(r.action, OperatorAction::Start);
        assert!(serde_json::from_str::<CommandRequest>(r#"{"action":"launch"}"#).is_err());
        assert!(serde_json::from_str::<CommandRequest>(r#"{"action":"start","x":1}"#).is_err());
    }
}
