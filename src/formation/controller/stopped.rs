//! A member that stopped executing its plan on its own (method section 3: a
//! vehicle that no longer does what it was told is a faulty member).
//!
//! The case it catches: a vehicle (DUNE or `lauv_sim`) restarted mid-mission comes
//! back with its link up, in SERVICE, its plan engine READY and its plan gone.
//! Nothing else would notice: its link is up and it is not in ERROR.

use super::types::{OpMode, PlanState, Time};

/// How long a member may be seen not executing the plan it was told to run
/// before it counts as stopped, s. Long enough for a plan switch (a START
/// acknowledged before the vehicle reports EXECUTING, a stale READY sample), short
/// next to a mission.
pub const PLAN_STOPPED_GRACE: Time = 10.0;

/// Plan engine state that means "not executing anything": READY or BLOCKED.
pub(crate) fn idle_state(state: PlanState) -> bool {
    matches!(state, PlanState::Ready | PlanState::Blocked)
}

/// What the rule looks at for one member.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StoppedView {
    /// The mission is running.
    pub running: bool,
    /// In the team, not finished.
    pub in_mission: bool,
    /// It was told to run a plan (a path, a retreat, a station-keeping wait) that
    /// it has not reported completed; `false` while it waits stopped on purpose.
    pub plan_expected: bool,
    /// The START of that plan was acknowledged (SUCCESS, or its record is gone).
    /// A pending START is still in flight; a failed one is a fault of its own.
    pub start_acknowledged: bool,
    /// Link up (a link down is the link-loss rule's business).
    pub link_up: bool,
    /// Last op mode.
    pub op_mode: OpMode,
    /// Since when it has been seen READY/BLOCKED while that plan was expected.
    pub idle_since: Option<Time>,
}

/// True when the member has been seen not executing its plan, in SERVICE, for
/// longer than `grace` at `now`.
pub(crate) fn stopped(v: &StoppedView, now: Time, grace: Time) -> bool {
    v.running
        && v.in_mission
        && v.plan_expected
        && v.start_acknowledged
        && v.link_up
        && v.op_mode == OpMode::Service
        && v.idle_since.is_some_and(|s| now - s > grace)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn restarted() -> StoppedView {
        StoppedView {
            running: true,
            in_mission: true,
            plan_expected: true,
            start_acknowledged: true,
            link_up: true,
            op_mode: OpMode::Service,
            idle_since: Some(100.0),
        }
    }

    #[test]
    fn a_member_idle_in_service_past_the_grace_has_stopped() {
        let v = restarted();
        assert!(!stopped(&v, 105.0, 10.0));
        assert!(
            !stopped(&v, 110.0, 10.0),
            "exactly the grace is not past it"
        );
        assert!(stopped(&v, 110.1, 10.0));
    }

    #[test]
    fn each_condition_is_needed() {
        let now = 200.0;
        type Change = fn(&mut StoppedView);
        let cases: [(&str, Change); 8] = [
            ("not running", |v| v.running = false),
            ("finished or out", |v| v.in_mission = false),
            ("waiting stopped on purpose", |v| v.plan_expected = false),
            ("START in flight", |v| v.start_acknowledged = false),
            ("link down", |v| v.link_up = false),
            ("in ERROR", |v| v.op_mode = OpMode::Error),
            ("in MANEUVER", |v| v.op_mode = OpMode::Maneuver),
            ("seen executing", |v| v.idle_since = None),
        ];
        assert!(stopped(&restarted(), now, 10.0));
        for (why, f) in cases {
            let mut v = restarted();
            f(&mut v);
            assert!(!stopped(&v, now, 10.0), "{why}");
        }
    }

    #[test]
    fn only_ready_and_blocked_are_idle() {
        assert!(idle_state(PlanState::Ready));
        assert!(idle_state(PlanState::Blocked));
        assert!(!idle_state(PlanState::Executing));
        assert!(!idle_state(PlanState::Initializing));
        assert!(!idle_state(PlanState::Other(7)));
    }
}
