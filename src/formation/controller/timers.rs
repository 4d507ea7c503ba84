//! The controller's timers: when it must be ticked next although no observation
//! arrived ([`Controller::poll_timeout`](super::Controller::poll_timeout)).
//!
//! Between observations the derived quantities (progress, TC1 error) do not change:
//! only these timers can make a tick act. Each is the earliest time at which its rule,
//! as written in the tick, holds - `now - since > limit` (strict) or `>= limit` - found
//! exactly in floating point, so that a tick at the deadline acts and one before it
//! does not.

use super::Controller;
use super::stopped::PLAN_STOPPED_GRACE;
use super::tc2::{RELEASE_DWELL, REPLAN_PERIOD};
use super::types::{Behaviour, Phase, Time, WaitReason};
use crate::formation::mission::{Method, Role};

/// The first `t` with `t - since > limit` (`strict`) or `t - since >= limit`; `None`
/// if that is not a finite time. (Also the coordinator core's timers.)
pub(crate) fn due(since: Time, limit: f64, strict: bool) -> Option<Time> {
    let holds = |t: Time| {
        if strict {
            t - since > limit
        } else {
            t - since >= limit
        }
    };
    let mut t = since + limit;
    if !t.is_finite() {
        return None;
    }
    // Rounding of `since + limit` is a few ulps at most: step up to the exact first
    // time, and down if an earlier one already holds (bounded: never a hang).
    for _ in 0..64 {
        if holds(t) {
            break;
        }
        t = t.next_up();
    }
    for _ in 0..64 {
        if !holds(t.next_down()) {
            break;
        }
        t = t.next_down();
    }
    Some(t)
}

/// Every running timer's deadline (in no order; some may be past).
fn deadlines(c: &Controller) -> impl Iterator<Item = Time> + '_ {
    let k = &c.mission.constraints;
    let running = c.phase == Phase::Running;
    let method = c.mission.method.kind;
    let speed_sync = c.mission.method.speed_sync;
    c.members.iter().flat_map(move |m| {
        let active = m.active;
        // Link lost for longer than the link timeout: a fault (every phase).
        let link = m
            .link_down_since
            .filter(|_| active)
            .and_then(|s| due(s, k.link_timeout, true));
        // A member that stopped executing its plan: a fault after the grace.
        let stopped = m
            .idle_since
            .filter(|_| running && active)
            .and_then(|s| due(s, PLAN_STOPPED_GRACE, true));
        // The master's wait for a slave ends at `master_wait_max`.
        let master_wait = match m.behaviour {
            Behaviour::Waiting(WaitReason::MasterFor { since, .. })
                if running && method == Method::StopAndWait =>
            {
                due(since, k.master_wait_max, false)
            }
            _ => None,
        };
        // A speed change may be re-sent `min_interval` after the last one.
        let speed = (running && active && method == Method::SpeedSync && !m.finished)
            .then(|| due(m.last_speed_send, speed_sync.min_interval, false))
            .flatten();
        // Violated for longer than the infeasibility duration: one event.
        let infeasible = m
            .violated_since
            .filter(|_| running && active && !m.infeasible_reported && m.plan.role == Role::Slave)
            .and_then(|s| due(s, k.infeasible_duration, true));
        // TC2: released after the dwell apart; the manoeuvre re-chosen every period.
        let released = m
            .apart_since
            .filter(|_| running)
            .and_then(|s| due(s, RELEASE_DWELL, false));
        let replan = m
            .avoid
            .filter(|_| running)
            .and_then(|a| due(a.reconsidered, REPLAN_PERIOD, false));
        [
            link,
            stopped,
            master_wait,
            speed,
            infeasible,
            released,
            replan,
        ]
        .into_iter()
        .flatten()
    })
}

/// The earliest deadline after the last tick at `last_tick`, if any.
pub(super) fn poll_timeout(c: &Controller, last_tick: Option<Time>) -> Option<Time> {
    if matches!(c.phase, Phase::Done | Phase::Aborted) {
        return None;
    }
    deadlines(c)
        .filter(|&t| last_tick.is_none_or(|l| t > l))
        .min_by(f64::total_cmp)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn deadlines_are_the_first_time_the_rule_holds() {
        for (since, limit) in [(0.1, 0.2), (1_765_500_000.3, 10.0), (7.0, 5.0), (0.7, 0.1)] {
            let strict = due(since, limit, true).unwrap();
            assert!(strict - since > limit);
            assert!(strict.next_down() - since <= limit);
            let at = due(since, limit, false).unwrap();
            assert!(at - since >= limit);
            assert!(at.next_down() - since < limit);
            assert!(at <= strict);
        }
        assert_eq!(due(0.0, f64::INFINITY, false), None);
    }
}
