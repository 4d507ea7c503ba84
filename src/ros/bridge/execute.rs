//! The `/<v>/execute_plan` action's decisions (pure): a goal's PlanControl request,
//! whether a goal may start, following the vehicle's PlanControlState to the plan's
//! end, feedback, and the result of each ending.
//!
//! # Rules (also in `docs/ros-interface.md`, "Actions")
//!
//! * A goal is a request of its own: it goes through the bridge's single entry point
//!   (`submit`, validation, fence, request ids, in-flight limit, audit) like every
//!   other command; its audit record names the goal UUID and the client's DDS GUID.
//! * **One goal per vehicle at a time: a second goal while one runs is rejected**
//!   (no preemption - a plan is never replaced behind its client's back; cancel the
//!   first goal to run another).
//! * The goal succeeds when the vehicle reports the plan ended with outcome SUCCESS;
//!   it fails when the vehicle refuses the START, the plan ends otherwise, or the
//!   vehicle does not start it; another plan starting on the vehicle preempts it.
//! * Cancel = PlanControl STOP through the same entry point: the goal ends CANCELED
//!   when the vehicle confirms the STOP, ABORTED (outcome FAILED, saying so) when not.

use crate::ros::msg::{self, ExecutePlanFeedback, ExecutePlanGoal, ExecutePlanResult};

/// PlanControlStates after the START was confirmed without the plan showing as
/// started, after which the goal fails (the sim reports at 3 Hz, DUNE at ~1 Hz).
pub const MAX_STATES_BEFORE_START: u32 = 30;

/// The PlanControl START request of a goal, or why the goal is invalid (the full
/// validation - limits, fence - happens in `submit`).
pub fn start_request(goal: &ExecutePlanGoal) -> Result<msg::PlanControl, String> {
    let plan_id = match goal.plan_specification.as_slice() {
        [] => goal.plan_id.clone(),
        [spec] => spec.plan_id.clone(),
        _ => return Err("plan_specification: at most one element".into()),
    };
    if plan_id.is_empty() {
        return Err("plan_id: empty (give a stored plan's id or a plan_specification)".into());
    }
    Ok(msg::PlanControl {
        r#type: msg::PlanControl::TYPE_REQUEST,
        op: msg::PlanControl::OP_START,
        plan_id,
        flags: goal.flags,
        plan_specification: goal.plan_specification.clone(),
        ..Default::default()
    })
}

/// Whether a new goal may start: `Err(why)` while another goal runs (rejected).
pub fn admit(running: Option<&str>) -> Result<(), String> {
    match running {
        None => Ok(()),
        Some(goal) => Err(format!(
            "execute_plan: goal {goal} is still running on this vehicle (a second goal is \
             rejected; cancel the first)"
        )),
    }
}

/// How a plan ended, as seen in the vehicle's PlanControlState.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ending {
    /// Ended with outcome SUCCESS.
    Completed,
    /// Ended with another outcome (FAILURE, NONE), or the vehicle blocked.
    Failed(String),
    /// Another plan is executing.
    Preempted(String),
    /// The vehicle never showed the plan as started.
    NotStarted,
}

/// Follows the vehicle's PlanControlStates received after the START was confirmed.
#[derive(Debug, Clone)]
pub struct PlanFollower {
    plan_id: String,
    started: bool,
    states: u32,
}

impl PlanFollower {
    /// Follows the plan `plan_id`.
    pub fn new(plan_id: &str) -> Self {
        PlanFollower {
            plan_id: plan_id.to_string(),
            started: false,
            states: 0,
        }
    }

    /// The next PlanControlState; `Some` when the goal is over.
    pub fn on_state(&mut self, s: &msg::PlanControlState) -> Option<Ending> {
        use msg::PlanControlState as P;
        self.states = self.states.saturating_add(1);
        let ours = s.plan_id == self.plan_id;
        let running = s.state == P::STATE_EXECUTING || s.state == P::STATE_INITIALIZING;
        if running {
            if ours {
                self.started = true;
                return None;
            }
            return Some(Ending::Preempted(s.plan_id.clone()));
        }
        // READY or BLOCKED: ended if it had started, or if the vehicle reports an outcome
        // for our plan (a plan so short it ended between two states).
        if self.started || (ours && s.last_outcome != P::LPO_NONE) {
            return Some(match s.last_outcome {
                P::LPO_SUCCESS if s.state == P::STATE_READY => Ending::Completed,
                P::LPO_SUCCESS | P::LPO_NONE if s.state == P::STATE_BLOCKED => {
                    Ending::Failed("the vehicle's plan engine is blocked".into())
                }
                P::LPO_FAILURE => Ending::Failed("the vehicle reports the plan failed".into()),
                _ => Ending::Failed("the plan ended without an outcome".into()),
            });
        }
        (self.states >= MAX_STATES_BEFORE_START).then_some(Ending::NotStarted)
    }
}

/// Feedback of the vehicle's state.
pub fn feedback(s: &msg::PlanControlState) -> ExecutePlanFeedback {
    ExecutePlanFeedback {
        state: s.state,
        plan_id: s.plan_id.clone(),
        progress: s.plan_progress,
        eta: s.plan_eta,
        man_id: s.man_id.clone(),
        man_type: s.man_type,
    }
}

/// The result of an ending of plan `plan_id` started under `request_id`; `info` = the
/// vehicle's last reply text.
pub fn ending_result(e: &Ending, plan_id: &str, request_id: u16, info: &str) -> ExecutePlanResult {
    let (outcome, info) = match e {
        Ending::Completed => (
            ExecutePlanResult::OUTCOME_SUCCEEDED,
            if info.is_empty() {
                "plan completed".to_string()
            } else {
                info.to_string()
            },
        ),
        Ending::Failed(why) => (ExecutePlanResult::OUTCOME_FAILED, joined(why, info)),
        Ending::Preempted(other) => (
            ExecutePlanResult::OUTCOME_PREEMPTED,
            format!("plan {other:?} started on the vehicle instead"),
        ),
        Ending::NotStarted => (
            ExecutePlanResult::OUTCOME_FAILED,
            format!(
                "the vehicle confirmed the START but did not show the plan as started in \
                 {MAX_STATES_BEFORE_START} plan states"
            ),
        ),
    };
    ExecutePlanResult {
        outcome,
        info,
        plan_id: plan_id.to_string(),
        request_id,
    }
}

fn joined(why: &str, info: &str) -> String {
    if info.is_empty() {
        why.to_string()
    } else {
        format!("{why} ({info})")
    }
}

/// What a cancel's STOP came to: the result, and whether the goal ends CANCELED
/// (`true`) or ABORTED (the STOP was not confirmed: the plan may still run).
pub fn cancel_result(
    stop_confirmed: bool,
    stop_info: &str,
    plan_id: &str,
    request_id: u16,
) -> (ExecutePlanResult, bool) {
    let (outcome, info) = if stop_confirmed {
        (
            ExecutePlanResult::OUTCOME_CANCELED,
            joined("canceled: STOP confirmed by the vehicle", stop_info),
        )
    } else {
        (
            ExecutePlanResult::OUTCOME_FAILED,
            format!("cancel: the STOP was not confirmed, the plan may still run: {stop_info}"),
        )
    };
    (
        ExecutePlanResult {
            outcome,
            info,
            plan_id: plan_id.to_string(),
            request_id,
        },
        stop_confirmed,
    )
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use msg::PlanControlState as P;

    fn pcs(state: u8, plan: &str, outcome: u8) -> P {
        P {
            state,
            plan_id: plan.into(),
            last_outcome: outcome,
            plan_progress: 40.0,
            plan_eta: 12,
            man_id: "m1".into(),
            man_type: 450,
            ..Default::default()
        }
    }

    #[test]
    fn start_request_from_a_plan_or_a_stored_id() {
        let stored = ExecutePlanGoal {
            plan_id: "survey".into(),
            ..Default::default()
        };
        let r = start_request(&stored).unwrap();
        assert_eq!(
            (r.op, r.plan_id.as_str()),
            (msg::PlanControl::OP_START, "survey")
        );
        assert!(r.plan_specification.is_empty());
        let given = ExecutePlanGoal {
            plan_id: "ignored".into(),
            plan_specification: vec![msg::PlanSpecification {
                plan_id: "p1".into(),
                ..Default::default()
            }],
            flags: 2,
        };
        let r = start_request(&given).unwrap();
        assert_eq!(
            (r.plan_id.as_str(), r.flags, r.plan_specification.len()),
            ("p1", 2, 1)
        );
        assert!(start_request(&ExecutePlanGoal::default()).is_err());
        let two = ExecutePlanGoal {
            plan_specification: vec![given.plan_specification[0].clone(); 2],
            ..Default::default()
        };
        assert!(start_request(&two).unwrap_err().contains("at most one"));
    }

    #[test]
    fn a_second_goal_is_rejected() {
        assert!(admit(None).is_ok());
        assert!(admit(Some("ab12")).unwrap_err().contains("ab12"));
    }

    #[test]
    fn follower_sees_completion_failure_and_preemption() {
        let mut f = PlanFollower::new("p");
        assert_eq!(
            f.on_state(&pcs(P::STATE_INITIALIZING, "p", P::LPO_NONE)),
            None
        );
        assert_eq!(f.on_state(&pcs(P::STATE_EXECUTING, "p", P::LPO_NONE)), None);
        assert_eq!(
            f.on_state(&pcs(P::STATE_READY, "p", P::LPO_SUCCESS)),
            Some(Ending::Completed)
        );
        let mut f = PlanFollower::new("p");
        f.on_state(&pcs(P::STATE_EXECUTING, "p", P::LPO_NONE));
        assert!(matches!(
            f.on_state(&pcs(P::STATE_READY, "p", P::LPO_FAILURE)),
            Some(Ending::Failed(_))
        ));
        let mut f = PlanFollower::new("p");
        f.on_state(&pcs(P::STATE_EXECUTING, "p", P::LPO_NONE));
        assert_eq!(
            f.on_state(&pcs(P::STATE_EXECUTING, "other", P::LPO_NONE)),
            Some(Ending::Preempted("other".into()))
        );
    }

    #[test]
    fn follower_waits_for_the_start_then_gives_up() {
        let mut f = PlanFollower::new("p");
        // A previous plan's READY state is not our plan's end.
        for _ in 1..MAX_STATES_BEFORE_START {
            assert_eq!(
                f.on_state(&pcs(P::STATE_READY, "old", P::LPO_SUCCESS)),
                None
            );
        }
        assert_eq!(
            f.on_state(&pcs(P::STATE_READY, "old", P::LPO_SUCCESS)),
            Some(Ending::NotStarted)
        );
        // A plan that ended between two states still counts as completed.
        let mut f = PlanFollower::new("p");
        assert_eq!(
            f.on_state(&pcs(P::STATE_READY, "p", P::LPO_SUCCESS)),
            Some(Ending::Completed)
        );
    }

    #[test]
    fn feedback_and_results() {
        let fb = feedback(&pcs(P::STATE_EXECUTING, "p", P::LPO_NONE));
        assert_eq!(
            (fb.progress, fb.eta, fb.man_id.as_str(), fb.man_type),
            (40.0, 12, "m1", 450)
        );
        let r = ending_result(&Ending::Completed, "p", 9, "");
        assert_eq!(
            (r.outcome, r.request_id),
            (ExecutePlanResult::OUTCOME_SUCCEEDED, 9)
        );
        let r = ending_result(&Ending::Preempted("x".into()), "p", 9, "");
        assert_eq!(r.outcome, ExecutePlanResult::OUTCOME_PREEMPTED);
        let (r, canceled) = cancel_result(true, "plan stopped", "p", 3);
        assert!(canceled);
        assert_eq!(r.outcome, ExecutePlanResult::OUTCOME_CANCELED);
        assert!(r.info.contains("plan stopped"));
        let (r, canceled) = cancel_result(false, "timeout", "p", 3);
        assert!(!canceled);
        assert_eq!(r.outcome, ExecutePlanResult::OUTCOME_FAILED);
    }
}
