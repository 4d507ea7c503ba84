//! The operator's mission log: each controller event as a `FormationEvent`, with
//! its kind code, the vehicles concerned and the sentence the operator reads
//! (`team_view`, the console, `ros2 topic echo /formation/events`). Pure text
//! building; the codes and names shared with the status are in
//! [`super::formation_msgs`].

use super::formation_msgs::{command_purpose, header, op_name, phase_name, strategy_name};
use crate::formation::controller::{AbortReason, Event, EventKind, Fault, Strategy};
use crate::formation::request::MemberId;
use crate::ros::msg::FormationEvent;

/// An event as `FormationEvent`: kind code, vehicles concerned and the text the
/// operator reads in the mission log. `name` maps member ids to vehicle names.
pub fn event_message<'a>(e: &Event, name: impl Fn(MemberId) -> &'a str) -> FormationEvent {
    let n = |id: MemberId| name(id).to_owned();
    let (kind, vehicles, text) = match e.kind {
        EventKind::Phase { from, to } => (
            FormationEvent::PHASE_CHANGE,
            vec![],
            format!("phase {} -> {}", phase_name(from), phase_name(to)),
        ),
        EventKind::Arrived { member } => (
            FormationEvent::INFO,
            vec![n(member)],
            format!("{} arrived at its start point (in formation)", n(member)),
        ),
        EventKind::Released { worst, timed_out } => (
            FormationEvent::INFO,
            vec![],
            if timed_out {
                format!(
                    "release timeout: ready although a slave is {worst:.2} epsilon out of place"
                )
            } else {
                format!("team in formation at its lead-in points (worst {worst:.2} epsilon): ready")
            },
        ),
        EventKind::StartSkew { skew } => (
            FormationEvent::INFO,
            vec![],
            format!("every member executing its mission plan; start skew {skew:.3} s"),
        ),
        EventKind::Tc1Violated {
            slave,
            error,
            epsilon,
        } => (
            FormationEvent::CONSTRAINT_VIOLATION,
            vec![n(slave)],
            format!(
                "TC1 violated by {}: error {error:.1} m > epsilon {epsilon:.1} m",
                n(slave)
            ),
        ),
        EventKind::Tc1Restored { slave } => (
            FormationEvent::INFO,
            vec![n(slave)],
            format!("TC1 holds again for {}", n(slave)),
        ),
        EventKind::Strategy {
            strategy,
            waiting,
            for_member,
        } => {
            let why = match strategy {
                Strategy::Cs1 => "slave fell behind",
                Strategy::Cs2 => "master fell behind",
                Strategy::Cs3 => "slave caught up with the master",
                Strategy::Cs4 => "master caught up with the slave",
                Strategy::Cs5 => "the master waits",
            };
            (
                strategy_code(strategy),
                vec![n(waiting), n(for_member)],
                format!(
                    "{}: {} waits for {} ({why})",
                    strategy_name(strategy),
                    n(waiting),
                    n(for_member)
                ),
            )
        }
        EventKind::Resumed { member, waited } => (
            FormationEvent::RESUME,
            vec![n(member)],
            format!("{} resumes path following after {waited:.1} s", n(member)),
        ),
        EventKind::MasterWaitTimeout { slave } => (
            FormationEvent::INFO,
            vec![n(slave)],
            format!(
                "master stops waiting for {} (maximum wait reached)",
                n(slave)
            ),
        ),
        EventKind::Lagging { slave } => (
            FormationEvent::LAGGING,
            vec![n(slave)],
            format!(
                "{} is left behind: it no longer makes the master wait",
                n(slave)
            ),
        ),
        EventKind::Tc2Violated {
            holder,
            yielder,
            distance,
            predicted,
            ..
        } => (
            FormationEvent::STRATEGY_TC2,
            vec![n(holder), n(yielder)],
            format!(
                "TC2{}: {} and {} {distance:.1} m apart; {} retreats, {} holds",
                if predicted { " (predicted)" } else { "" },
                n(holder),
                n(yielder),
                n(yielder),
                n(holder)
            ),
        ),
        EventKind::Tc2Cleared { holder, yielder } => (
            FormationEvent::RESUME,
            vec![n(holder), n(yielder)],
            format!("TC2 cleared: {} and {} apart again", n(holder), n(yielder)),
        ),
        EventKind::SpeedChanged { member, speed } => (
            FormationEvent::INFO,
            vec![n(member)],
            format!("{} plan speed now {speed:.2} m/s", n(member)),
        ),
        EventKind::Finished { member } => (
            FormationEvent::INFO,
            vec![n(member)],
            format!("{} finished its mission plan", n(member)),
        ),
        EventKind::MemberFault { member, fault } => (
            FormationEvent::FAULT,
            vec![n(member)],
            format!("fault on {}: {}", n(member), fault_text(fault)),
        ),
        EventKind::Link { member, up } => (
            if up {
                FormationEvent::INFO
            } else {
                FormationEvent::FAULT
            },
            vec![n(member)],
            format!("link to {} {}", n(member), if up { "up" } else { "down" }),
        ),
        EventKind::Detached { member } => (
            FormationEvent::INFO,
            vec![n(member)],
            format!("{} detached from the team", n(member)),
        ),
        EventKind::Attached { member } => (
            FormationEvent::INFO,
            vec![n(member)],
            format!("{} attached to the team", n(member)),
        ),
        EventKind::Infeasible {
            slave,
            violations,
            violated_for,
        } => (
            FormationEvent::INFEASIBLE,
            vec![n(slave)],
            format!(
                "mission infeasible for {}: {violations} violations, {violated_for:.0} s in violation",
                n(slave)
            ),
        ),
        EventKind::CommandFailed {
            member,
            request_id,
            op,
            kind,
        } => (
            FormationEvent::FAULT,
            vec![n(member)],
            format!(
                "request {request_id} to {} failed: {} ({})",
                n(member),
                op_name(op),
                command_purpose(kind)
            ),
        ),
        EventKind::Aborted { reason } => (
            FormationEvent::PHASE_CHANGE,
            vec![],
            match reason {
                AbortReason::Operator => "mission aborted by the operator".to_owned(),
                AbortReason::Replan => "mission stopped for a replan".to_owned(),
                AbortReason::Master(f) => {
                    format!("mission aborted: master fault ({})", fault_text(f))
                }
            },
        ),
    };
    FormationEvent {
        header: header(e.time, ""),
        kind,
        vehicles,
        text,
    }
}

fn strategy_code(s: Strategy) -> u8 {
    match s {
        Strategy::Cs1 => FormationEvent::STRATEGY_CS1,
        Strategy::Cs2 => FormationEvent::STRATEGY_CS2,
        Strategy::Cs3 => FormationEvent::STRATEGY_CS3,
        Strategy::Cs4 => FormationEvent::STRATEGY_CS4,
        Strategy::Cs5 => FormationEvent::STRATEGY_CS5,
    }
}

fn fault_text(f: Fault) -> &'static str {
    match f {
        Fault::VehicleError => "vehicle in ERROR",
        Fault::LinkLost => "link lost",
        Fault::CommandFailed => "plan request failed",
        Fault::PlanStopped => "stopped executing its plan (restarted?)",
    }
}
