//! The structure of an IMC plan, checked once for the bridge (which refuses a
//! malformed plan before it reaches a vehicle) and the simulator (which rejects it
//! as DUNE's plan parser does): maneuver ids unique, the start maneuver exists,
//! every transition leaves from a maneuver and leads to one (or to `_done_` /
//! `_error_`), and every maneuver but the start is reached by some transition.
//! The callers check the maneuvers themselves and word the errors for their side.

/// Where a transition leads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Next {
    /// Another maneuver (index into the plan's maneuvers).
    Maneuver(usize),
    /// Plan completed (`_done_`, or no outgoing transition).
    Done,
    /// Plan failed (`_error_`).
    Error,
}

/// A well-formed plan's graph.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlanGraph {
    /// Index of the start maneuver.
    pub start: usize,
    /// Per maneuver, where its first outgoing transition leads (DUNE follows the
    /// first one); [`Next::Done`] without one.
    pub next: Vec<Next>,
    /// Some maneuver has more than one outgoing transition.
    pub nonlinear: bool,
}

/// What is wrong with a plan's structure; indices say where.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanGraphError {
    /// Maneuver `.0` repeats the id of an earlier one.
    DuplicateManeuver(usize),
    /// The start maneuver id names no maneuver.
    InvalidStart,
    /// Transition `.0` leaves from a maneuver that does not exist.
    UnknownSource(usize),
    /// Transition `.0` leads to neither a maneuver nor `_done_` / `_error_`.
    UnknownDestination(usize),
    /// Maneuver `.0` is not the start and no transition leads to it.
    Unreachable(usize),
}

/// Checks the structure of a plan given its maneuver ids (in order), its start
/// maneuver id and its transitions as (source, destination) ids. Errors come in
/// that order: duplicates, start, transitions (source before destination), then
/// reachability.
pub fn check_plan_graph(
    maneuver_ids: &[&str],
    start_man_id: &str,
    transitions: &[(&str, &str)],
) -> Result<PlanGraph, PlanGraphError> {
    for (i, id) in maneuver_ids.iter().enumerate() {
        if maneuver_ids.iter().take(i).any(|earlier| earlier == id) {
            return Err(PlanGraphError::DuplicateManeuver(i));
        }
    }
    let index = |name: &str| maneuver_ids.iter().position(|id| *id == name);
    let start = index(start_man_id).ok_or(PlanGraphError::InvalidStart)?;
    let mut reached = vec![false; maneuver_ids.len()];
    let mut outgoing = vec![0usize; maneuver_ids.len()];
    let mut next: Vec<Option<Next>> = vec![None; maneuver_ids.len()];
    for (t, (from, to)) in transitions.iter().enumerate() {
        let src = index(from).ok_or(PlanGraphError::UnknownSource(t))?;
        let dest = match *to {
            "_done_" => Next::Done,
            "_error_" => Next::Error,
            name => {
                let dst = index(name).ok_or(PlanGraphError::UnknownDestination(t))?;
                if let Some(r) = reached.get_mut(dst) {
                    *r = true;
                }
                Next::Maneuver(dst)
            }
        };
        if let Some(n) = outgoing.get_mut(src) {
            *n = n.saturating_add(1);
        }
        if let Some(slot) = next.get_mut(src)
            && slot.is_none()
        {
            *slot = Some(dest);
        }
    }
    if let Some(i) =
        (0..maneuver_ids.len()).find(|&i| i != start && !reached.get(i).copied().unwrap_or(false))
    {
        return Err(PlanGraphError::Unreachable(i));
    }
    Ok(PlanGraph {
        start,
        next: next.into_iter().map(|n| n.unwrap_or(Next::Done)).collect(),
        nonlinear: outgoing.iter().any(|&n| n > 1),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chain_and_its_faults() {
        let g = check_plan_graph(&["a", "b"], "a", &[("a", "b"), ("b", "_done_")]);
        assert_eq!(
            g,
            Ok(PlanGraph {
                start: 0,
                next: vec![Next::Maneuver(1), Next::Done],
                nonlinear: false,
            })
        );
        let g = check_plan_graph(&["a", "b"], "b", &[("b", "a"), ("b", "_error_")]);
        assert_eq!(
            g.map(|g| (g.start, g.next, g.nonlinear)),
            Ok((1, vec![Next::Done, Next::Maneuver(0)], true))
        );
        use PlanGraphError::*;
        assert_eq!(
            check_plan_graph(&["a", "a"], "a", &[]),
            Err(DuplicateManeuver(1))
        );
        assert_eq!(check_plan_graph(&["a"], "x", &[]), Err(InvalidStart));
        assert_eq!(
            check_plan_graph(&["a"], "a", &[("x", "a")]),
            Err(UnknownSource(0))
        );
        assert_eq!(
            check_plan_graph(&["a"], "a", &[("a", "_done_"), ("a", "nowhere")]),
            Err(UnknownDestination(1))
        );
        assert_eq!(check_plan_graph(&["a", "b"], "a", &[]), Err(Unreachable(1)));
        assert_eq!(
            check_plan_graph(&[], "a", &[]),
            Err(InvalidStart),
            "an empty plan has no start (callers refuse it first)"
        );
    }
}
