//! Plan requests addressed to vehicles: the content of an IMC `PlanControl`
//! request (op, plan id, argument) in domain form, plus the builders of every plan
//! the method sends (method sections 3 and 5). The coordinator turns them into
//! ROS requests for the bridges ([`crate::ros::coordinator::formation_msgs`]).

use crate::geo::Wgs84;

/// Index of a team member (its position in the mission's team list; members
/// attached at run time get the next index).
pub type MemberId = usize;

/// IMC `PlanControl.op` of a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanOp {
    /// START (0): run the plan in `arg`.
    Start,
    /// STOP (1): stop whatever plan runs.
    Stop,
    /// LOAD (2): parse and keep the plan in `arg`, run nothing.
    Load,
}

/// One maneuver of a plan (IMC `Goto` or `StationKeeping`, surface or depth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FormationManeuver {
    /// IMC Goto: go to `target` at `depth` (z DEPTH) and `speed` (m/s).
    Goto {
        /// Target (radians).
        target: Wgs84,
        /// Depth, m (z, z_units DEPTH).
        depth: f64,
        /// Speed, m/s (speed_units METERS_PS).
        speed: f64,
    },
    /// IMC StationKeeping: stay within `radius` of `center` for `duration` s (0 = forever).
    StationKeeping {
        /// Station (radians).
        center: Wgs84,
        /// Depth, m.
        depth: f64,
        /// Radius, m.
        radius: f64,
        /// Duration, s (0 = until told otherwise).
        duration: u16,
        /// Transit speed, m/s.
        speed: f64,
    },
}

/// A plan: maneuvers chained in order by `ManeuverIsDone` transitions, the first
/// one is the start maneuver.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSpec {
    /// IMC plan id.
    pub plan_id: String,
    /// Human description.
    pub description: String,
    /// (maneuver id, maneuver) in execution order.
    pub maneuvers: Vec<(String, FormationManeuver)>,
}

/// Transition condition text Neptus writes between maneuvers (DUNE ignores it);
/// the coordinator writes it into every plan it sends.
pub const MANEUVER_IS_DONE: &str = "ManeuverIsDone";

/// Why the controller sends a request (for events, logs and the harness).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandKind {
    /// LOAD of the mission plan (phase Load).
    Load,
    /// The two-waypoint prepare plan `[X, A]`.
    Prepare,
    /// START of the full mission plan.
    Mission,
    /// Resume: START of the remaining waypoints from waypoint `from_wp` (0-based).
    Resume {
        /// First waypoint of the resumed plan (0 = A).
        from_wp: usize,
    },
    /// Wait (formation preservation or holding in collision avoidance).
    Wait,
    /// Collision-avoidance retreat.
    Retreat,
    /// Speed synchronisation: the remaining plan at a new speed.
    SpeedChange {
        /// First waypoint of the plan (0 = A).
        from_wp: usize,
    },
    /// Safe state (abort, fault).
    SafeStop,
}

/// A command for the coordinator to send as an IMC `PlanControl` REQUEST on
/// `/<vehicle>/imc/plan_control_request`, with this `request_id`.
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    /// Addressed member.
    pub member: MemberId,
    /// Request id the reply will echo.
    pub request_id: u16,
    /// PlanControl op.
    pub op: PlanOp,
    /// PlanControl plan_id (empty for STOP).
    pub plan_id: String,
    /// PlanControl arg (a PlanSpecification for START and LOAD).
    pub arg: Option<PlanSpec>,
    /// Why.
    pub kind: CommandKind,
}

/// Plan id of a member's mission plan: `<mission>_<vehicle>`.
pub fn mission_plan_id(mission: &str, vehicle: &str) -> String {
    format!("{mission}_{vehicle}")
}

/// Goto maneuvers along `waypoints[from..]`, ids `wp<k>` with `k` the 0-based
/// waypoint index in the full path (so ids stay the same in a resumed plan).
pub fn goto_plan(
    plan_id: String,
    description: String,
    waypoints: &[Wgs84],
    from: usize,
    depth: f64,
    speed: f64,
) -> PlanSpec {
    let maneuvers = waypoints
        .iter()
        .enumerate()
        .skip(from)
        .map(|(k, &w)| {
            (
                format!("wp{k}"),
                FormationManeuver::Goto {
                    target: w,
                    depth,
                    speed,
                },
            )
        })
        .collect();
    PlanSpec {
        plan_id,
        description,
        maneuvers,
    }
}

/// Prepare plan `[X, A]`, id `<mission>_<vehicle>_prepare`.
pub fn prepare_plan(base: &str, lead_in: Wgs84, first: Wgs84, depth: f64, speed: f64) -> PlanSpec {
    goto_plan(
        format!("{base}_prepare"),
        "get in formation: lead-in X then A".into(),
        &[lead_in, first],
        0,
        depth,
        speed,
    )
}

/// Prepare plan with a hold, id `<mission>_<vehicle>_prepare`: a Goto to the
/// approach point `approach` (on the first leg's extension, behind X), a Goto to
/// the lead-in point X, then StationKeeping at X (forever) until the team is
/// released: the vehicle comes to rest at X heading along its first leg.
pub fn prepare_hold_plan(
    base: &str,
    approach: Wgs84,
    lead_in: Wgs84,
    depth: f64,
    radius: f64,
    speed: f64,
) -> PlanSpec {
    let goto = |target| FormationManeuver::Goto {
        target,
        depth,
        speed,
    };
    PlanSpec {
        plan_id: format!("{base}_prepare"),
        description: "get in formation: approach, lead-in X, hold there until released".into(),
        maneuvers: vec![
            ("approach".into(), goto(approach)),
            ("lead_in".into(), goto(lead_in)),
            (
                "hold".into(),
                FormationManeuver::StationKeeping {
                    center: lead_in,
                    depth,
                    radius,
                    duration: 0,
                    speed,
                },
            ),
        ],
    }
}

/// Resume plan `"<plan> from WP k"` holding waypoints `k..` of the full path.
pub fn resume_plan(
    base: &str,
    waypoints: &[Wgs84],
    from: usize,
    depth: f64,
    speed: f64,
) -> PlanSpec {
    goto_plan(
        format!("{base} from WP {from}"),
        format!("remaining waypoints from WP {from}"),
        waypoints,
        from,
        depth,
        speed,
    )
}

/// Station keeping at `center` (forever), id `<plan>_wait`.
pub fn wait_plan(base: &str, center: Wgs84, depth: f64, radius: f64, speed: f64) -> PlanSpec {
    PlanSpec {
        plan_id: format!("{base}_wait"),
        description: "formation preservation: station keeping".into(),
        maneuvers: vec![(
            "wait".into(),
            FormationManeuver::StationKeeping {
                center,
                depth,
                radius,
                duration: 0,
                speed,
            },
        )],
    }
}

/// Retreat: one Goto to `point`, id `<plan>_retreat`.
pub fn retreat_plan(base: &str, point: Wgs84, depth: f64, speed: f64) -> PlanSpec {
    PlanSpec {
        plan_id: format!("{base}_retreat"),
        description: "collision avoidance: retreat".into(),
        maneuvers: vec![(
            "retreat".into(),
            FormationManeuver::Goto {
                target: point,
                depth,
                speed,
            },
        )],
    }
}
