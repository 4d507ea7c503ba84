//! When each operator action makes sense: the coordinator is present, every
//! member's link is up, and the phase allows it. The page greys a button out
//! with the reason; the server applies the same rules again to every command
//! it receives, so a stale page cannot send what the rules refuse.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::ros::msg::FormationStatus as S;

/// An operator action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OperatorAction {
    /// Send a mission to the coordinator (validated first); start later.
    Load,
    /// Get in formation (each member to its lead-in point, then A).
    Prepare,
    /// Start the mission.
    Start,
    /// Stop every member.
    Abort,
    /// Stop (if running) and load the edited mission again.
    Replan,
    /// Take a slave out of the formation.
    Detach,
    /// Put a detached slave back.
    Attach,
}

impl OperatorAction {
    /// Every action, in the order of the page's buttons.
    pub const ALL: [OperatorAction; 7] = [
        OperatorAction::Load,
        OperatorAction::Prepare,
        OperatorAction::Start,
        OperatorAction::Abort,
        OperatorAction::Replan,
        OperatorAction::Detach,
        OperatorAction::Attach,
    ];

    /// The action's name (as in the JSON API).
    pub fn name(self) -> &'static str {
        match self {
            OperatorAction::Load => "load",
            OperatorAction::Prepare => "prepare",
            OperatorAction::Start => "start",
            OperatorAction::Abort => "abort",
            OperatorAction::Replan => "replan",
            OperatorAction::Detach => "detach",
            OperatorAction::Attach => "attach",
        }
    }
}

/// Whether an action is possible, and why not.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Availability {
    /// The button is enabled.
    pub enabled: bool,
    /// Why it is disabled ("" when enabled).
    pub reason: String,
}

impl Availability {
    fn yes() -> Availability {
        Availability {
            enabled: true,
            reason: String::new(),
        }
    }

    fn no(reason: impl Into<String>) -> Availability {
        Availability {
            enabled: false,
            reason: reason.into(),
        }
    }
}

/// What the rules look at.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ActionInputs {
    /// The coordinator's phase (FormationStatus code); None = no fresh status.
    pub phase: Option<u8>,
    /// Team members (not detached) whose link is not up.
    pub links_down: Vec<String>,
}

fn phase_text(p: u8) -> &'static str {
    crate::ros::view::render::phase_name(p)
}

/// The availability of one action.
pub fn check(action: OperatorAction, inp: &ActionInputs) -> Availability {
    let Some(phase) = inp.phase else {
        return Availability::no("no coordinator: /formation/status is not being received");
    };
    let links = || {
        if inp.links_down.is_empty() {
            Availability::yes()
        } else {
            Availability::no(format!("link down: {}", inp.links_down.join(", ")))
        }
    };
    let active = matches!(
        phase,
        S::PHASE_LOADED | S::PHASE_PREPARING | S::PHASE_PREPARED | S::PHASE_RUNNING
    );
    match action {
        OperatorAction::Load => match phase {
            S::PHASE_IDLE | S::PHASE_LOADED | S::PHASE_DONE | S::PHASE_ABORTED => {
                Availability::yes()
            }
            p => Availability::no(format!(
                "the mission is {}: abort it or use Replan",
                phase_text(p)
            )),
        },
        OperatorAction::Prepare | OperatorAction::Start => match phase {
            S::PHASE_LOADED | S::PHASE_PREPARED => links(),
            S::PHASE_IDLE | S::PHASE_DONE | S::PHASE_ABORTED => {
                Availability::no("no mission loaded: Load one first")
            }
            p => Availability::no(format!("the mission is {}", phase_text(p))),
        },
        OperatorAction::Abort => {
            if active {
                Availability::yes()
            } else {
                Availability::no(format!("nothing to abort (phase {})", phase_text(phase)))
            }
        }
        OperatorAction::Replan => {
            if phase == S::PHASE_IDLE {
                Availability::no("no mission yet: use Load")
            } else {
                Availability::yes()
            }
        }
        OperatorAction::Detach | OperatorAction::Attach => {
            if active {
                Availability::yes()
            } else {
                Availability::no(format!("no active mission (phase {})", phase_text(phase)))
            }
        }
    }
}

/// The availability of every action, by name.
pub fn availability(inp: &ActionInputs) -> BTreeMap<&'static str, Availability> {
    OperatorAction::ALL
        .iter()
        .map(|&a| (a.name(), check(a, inp)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inp(phase: Option<u8>, down: &[&str]) -> ActionInputs {
        ActionInputs {
            phase,
            links_down: down.iter().map(|s| s.to_string()).collect(),
        }
    }

    #[test]
    fn nothing_without_a_coordinator() {
        for a in OperatorAction::ALL {
            let r = check(a, &inp(None, &[]));
            assert!(!r.enabled);
            assert!(r.reason.contains("coordinator"), "{a:?}: {}", r.reason);
        }
    }

    #[test]
    fn phases_allow_what_the_coordinator_accepts() {
        let idle = availability(&inp(Some(S::PHASE_IDLE), &[]));
        assert!(idle["load"].enabled);
        assert!(!idle["start"].enabled && idle["start"].reason.contains("Load"));
        assert!(!idle["abort"].enabled);
        let loaded = availability(&inp(Some(S::PHASE_LOADED), &[]));
        assert!(loaded["prepare"].enabled && loaded["start"].enabled && loaded["abort"].enabled);
        let running = availability(&inp(Some(S::PHASE_RUNNING), &[]));
        assert!(!running["load"].enabled && running["load"].reason.contains("RUNNING"));
        assert!(!running["start"].enabled);
        assert!(running["abort"].enabled && running["replan"].enabled);
        let done = availability(&inp(Some(S::PHASE_DONE), &[]));
        assert!(done["load"].enabled && !done["abort"].enabled);
    }

    #[test]
    fn a_lost_link_blocks_prepare_and_start_but_never_abort() {
        let r = availability(&inp(Some(S::PHASE_LOADED), &["lauv_2"]));
        assert!(!r["start"].enabled);
        assert!(
            r["start"].reason.contains("lauv_2"),
            "{}",
            r["start"].reason
        );
        assert!(!r["prepare"].enabled);
        assert!(r["abort"].enabled);
    }
}
