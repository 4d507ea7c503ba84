//! The `/formation/run_mission` action's decisions (pure): whether a goal may start,
//! its feedback and its result.
//!
//! # Rules (also in `docs/ros-interface.md`, "Actions")
//!
//! * A goal loads its mission (the `load_mission` YAML and size limit), prepares the
//!   team once every member is heard from, starts it once in formation and follows it
//!   to the end - the same driver as the headless `--autostart` run
//!   ([`super::autostart`]), with its timeouts.
//! * **A second goal while one runs is rejected**, and so is a goal while a mission
//!   started through the services is preparing or running (it would replace it).
//! * A mission that does not load is accepted and ends at once ABORTED with outcome
//!   `rejected` and the validation errors (a rejected goal could not say why).
//! * Cancel = abort the team (every member's plan stopped); the goal ends CANCELED.
//! * The result carries the same summary as `--summary` writes (JSON), as of the end.

use ros2_client::action::GoalEndStatus;

use crate::formation::controller::Phase;
use crate::ros::msg::{FormationStatus, RunMissionFeedback, RunMissionResult};

use super::journal::{Outcome, Summary};

/// Feedback period, s (the task asks for at least 1 Hz).
pub const FEEDBACK_PERIOD_S: f64 = 0.5;

/// Whether a new goal may start: `Err(why)` (rejected) while a goal runs or a mission
/// is preparing or running.
pub fn admit(goal_running: bool, phase: Option<Phase>) -> Result<(), String> {
    if goal_running {
        return Err("run_mission: a mission goal is still running (cancel it first)".into());
    }
    match phase {
        Some(p @ (Phase::Preparing | Phase::Ready | Phase::Running)) => Err(format!(
            "run_mission: the loaded mission is {p:?} (started through the services; abort it first)"
        )),
        _ => Ok(()),
    }
}

/// Feedback from the coordinator's status of this tick.
pub fn feedback(s: &FormationStatus) -> RunMissionFeedback {
    RunMissionFeedback {
        phase: s.phase,
        team_progress: s.team_progress,
        team_eta: s.team_eta,
        members: s.members.clone(),
    }
}

fn outcome_name(o: Outcome) -> &'static str {
    match o {
        Outcome::Done => "completed",
        Outcome::Aborted => "aborted",
        Outcome::TimeLimit | Outcome::NotReady | Outcome::Running => "failed",
    }
}

/// The goal's end and result for a mission that ended with `outcome` (`canceled` =
/// by the goal's cancel).
pub fn result(
    outcome: Outcome,
    summary: Option<&Summary>,
    canceled: bool,
) -> (GoalEndStatus, RunMissionResult) {
    let summary_json = summary
        .and_then(|s| serde_json::to_string_pretty(s).ok())
        .unwrap_or_default();
    let (status, name) = if canceled {
        (GoalEndStatus::Canceled, "canceled")
    } else if outcome.success() {
        (GoalEndStatus::Succeeded, outcome_name(outcome))
    } else {
        (GoalEndStatus::Aborted, outcome_name(outcome))
    };
    (
        status,
        RunMissionResult {
            success: outcome.success() && !canceled,
            outcome: name.into(),
            summary_json,
            errors: Vec::new(),
        },
    )
}

/// The result of a goal whose mission did not load.
pub fn rejected(errors: Vec<String>) -> (GoalEndStatus, RunMissionResult) {
    (
        GoalEndStatus::Aborted,
        RunMissionResult {
            success: false,
            outcome: "rejected".into(),
            summary_json: String::new(),
            errors,
        },
    )
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn second_goal_and_service_missions_are_rejected() {
        assert!(admit(false, None).is_ok());
        assert!(admit(false, Some(Phase::Done)).is_ok());
        assert!(admit(false, Some(Phase::Loaded)).is_ok());
        assert!(admit(true, None).is_err());
        assert!(
            admit(false, Some(Phase::Running))
                .unwrap_err()
                .contains("Running")
        );
        assert!(admit(false, Some(Phase::Preparing)).is_err());
    }

    #[test]
    fn results_by_outcome() {
        let (s, r) = result(Outcome::Done, None, false);
        assert_eq!(
            (s, r.success, r.outcome.as_str()),
            (GoalEndStatus::Succeeded, true, "completed")
        );
        let (s, r) = result(Outcome::Aborted, None, true);
        assert_eq!(
            (s, r.success, r.outcome.as_str()),
            (GoalEndStatus::Canceled, false, "canceled")
        );
        let (s, r) = result(Outcome::NotReady, None, false);
        assert_eq!((s, r.outcome.as_str()), (GoalEndStatus::Aborted, "failed"));
        let (s, r) = rejected(vec!["speed: bad".into()]);
        assert_eq!(
            (s, r.outcome.as_str(), r.errors.len()),
            (GoalEndStatus::Aborted, "rejected", 1)
        );
    }

    #[test]
    fn feedback_copies_the_status() {
        let s = FormationStatus {
            phase: FormationStatus::PHASE_RUNNING,
            team_progress: 12.5,
            team_eta: 40.0,
            members: vec![Default::default(), Default::default()],
            ..Default::default()
        };
        let f = feedback(&s);
        assert_eq!(
            (f.phase, f.team_progress, f.team_eta, f.members.len()),
            (4, 12.5, 40.0, 2)
        );
    }
}
