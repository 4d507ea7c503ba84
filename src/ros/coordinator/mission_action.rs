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
//! * The result carries the summary `--summary` writes (compact JSON), as of the end,
//!   within [`MAX_RESULT_SUMMARY`] bytes: beyond, its `events` list and then its
//!   per-vehicle part are left out (and counted in `events_omitted` /
//!   `vehicles_omitted`). Why: rustdds 0.15.1 sends fragmented samples that rclpy
//!   (Fast DDS) never delivers - a 5 KB result did not arrive in 60 s - so the result
//!   must fit one datagram. The full summary is the headless run's `--summary`.

use ros2_client::action::GoalEndStatus;

use crate::formation::controller::Phase;
use crate::ros::msg::{FormationStatus, RunMissionFeedback, RunMissionResult};

use super::journal::{Outcome, Summary};

/// Longest `summary_json` in a result, bytes (the result must fit one unfragmented
/// DDS datagram of ~1.4 KB, see the module documentation).
pub const MAX_RESULT_SUMMARY: usize = 900;

/// The summary as compact JSON of at most `limit` bytes: whole if it fits, else
/// without `events`, else without `vehicles` too (each replaced by its count).
pub fn summary_text(summary: &Summary, limit: usize) -> String {
    let Ok(mut v) = serde_json::to_value(summary) else {
        return String::new();
    };
    let text = |v: &serde_json::Value| serde_json::to_string(v).unwrap_or_default();
    for key in ["events", "vehicles", "loop_timing"] {
        let t = text(&v);
        if t.len() <= limit {
            return t;
        }
        if let Some(obj) = v.as_object_mut()
            && let Some(removed) = obj.remove(key)
        {
            let n = removed.as_array().map_or(1, Vec::len);
            obj.insert(format!("{key}_omitted"), serde_json::Value::from(n));
        }
    }
    let t = text(&v);
    if t.len() <= limit { t } else { String::new() }
}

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
        .map(|s| summary_text(s, MAX_RESULT_SUMMARY))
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
    fn the_result_summary_fits_and_says_what_it_left_out() {
        use super::super::journal::Journal;
        let mut j = Journal::new("m", 0.0);
        let small = j.summary(None, Outcome::Done, 1.0);
        let whole = summary_text(&small, MAX_RESULT_SUMMARY);
        let v: serde_json::Value = serde_json::from_str(&whole).unwrap();
        assert_eq!(v["mission"], "m");
        assert!(v.get("events").is_some() && v.get("events_omitted").is_none());
        for i in 0..100 {
            let e = crate::ros::msg::FormationEvent {
                text: format!("event number {i} with some words"),
                ..Default::default()
            };
            j.event("phase_change", &e, f64::from(i));
        }
        let big = j.summary(None, Outcome::Done, 200.0);
        assert!(serde_json::to_string(&big).unwrap().len() > MAX_RESULT_SUMMARY);
        let cut = summary_text(&big, MAX_RESULT_SUMMARY);
        assert!(cut.len() <= MAX_RESULT_SUMMARY, "{}", cut.len());
        let v: serde_json::Value = serde_json::from_str(&cut).unwrap();
        assert_eq!(
            (v["outcome"].as_str(), v["events_omitted"].as_u64()),
            (Some("done"), Some(100))
        );
        assert!(v.get("events").is_none());
        assert_eq!(summary_text(&big, 10), "");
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
