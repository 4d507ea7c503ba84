//! Run-time state of one member.

use super::types::{Behaviour, Fault, OpMode, Time};
use crate::formation::plan::MemberPlan;
use crate::formation::request::CommandKind;
use crate::geo::Wgs84;

/// The plan a member was last told to run.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CurrentPlan {
    pub plan_id: String,
    pub kind: CommandKind,
    /// First waypoint (0-based) of a path plan.
    pub from_wp: usize,
    pub request_id: u16,
}

impl CurrentPlan {
    /// A plan along the member's own path (mission, resume, speed change).
    pub fn is_path_plan(&self) -> bool {
        matches!(
            self.kind,
            CommandKind::Mission | CommandKind::Resume { .. } | CommandKind::SpeedChange { .. }
        )
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Member {
    pub plan: MemberPlan,
    /// Mission plan id `<mission>_<vehicle>`, the base of all its plan ids.
    pub base: String,
    pub active: bool,
    pub fault: Option<Fault>,
    // Observations.
    pub position: Option<Wgs84>,
    /// Speed over ground, m/s.
    pub speed: f64,
    /// Course over ground, rad clockwise from north.
    pub course: f64,
    /// Heading (psi), rad clockwise from north.
    pub psi: f64,
    /// Forward speed (EstimatedState u), m/s.
    pub u: f64,
    pub op_mode: OpMode,
    pub link_up: bool,
    pub link_down_since: Option<Time>,
    pub vehicle_progress: f64,
    pub vehicle_eta: f64,
    // Derived each tick.
    /// Local flat coordinates (east, north), m, relative to the mission origin.
    pub xy: [f64; 2],
    /// Ground velocity (east, north), m/s.
    pub vxy: [f64; 2],
    pub arc: f64,
    /// The path prepared for continuous progress, and the leg of the last query.
    pub track: crate::formation::progress::CornerProgress,
    pub leg: usize,
    pub progress: f64,
    pub next_wp: usize,
    pub distance_to_master: f64,
    pub error: f64,
    pub too_far: bool,
    pub violated: bool,
    pub tc1_known: bool,
    // Behaviour.
    pub behaviour: Behaviour,
    pub current: Option<CurrentPlan>,
    pub arrived: bool,
    pub finished: bool,
    /// The vehicle reported its current plan completed.
    pub plan_done: bool,
    pub executing_at: Option<Time>,
    /// Since when the vehicle has reported its plan engine READY/BLOCKED while
    /// `current` is a plan it has not completed (cleared by every new request
    /// and by any report of a running plan).
    pub idle_since: Option<Time>,
    pub master_waits_used: u32,
    pub lagging: bool,
    pub violations: u32,
    pub violated_since: Option<Time>,
    pub infeasible_reported: bool,
    pub plan_speed: f64,
    pub last_speed_send: Time,
    pub join_pending: bool,
    /// The yielder's collision-avoidance manoeuvre, when it was commanded and when
    /// it was last reconsidered.
    pub avoid: Option<super::tc2::Avoidance>,
    /// Since when the avoiding pair has been apart enough to be released.
    pub apart_since: Option<Time>,
    /// Released from an avoidance with this member and not yet well apart.
    pub caution: Option<super::super::request::MemberId>,
}

impl Member {
    pub fn new(plan: MemberPlan, base: String, speed: f64) -> Self {
        let track = crate::formation::progress::CornerProgress::new(&plan.path);
        Self {
            track,
            leg: 0,
            plan,
            base,
            active: true,
            fault: None,
            position: None,
            speed: 0.0,
            course: 0.0,
            psi: 0.0,
            u: 0.0,
            op_mode: OpMode::Boot,
            link_up: true,
            link_down_since: None,
            vehicle_progress: -1.0,
            vehicle_eta: -1.0,
            xy: [0.0; 2],
            vxy: [0.0; 2],
            arc: 0.0,
            progress: 0.0,
            next_wp: 0,
            distance_to_master: f64::NAN,
            error: f64::NAN,
            too_far: false,
            violated: false,
            tc1_known: false,
            behaviour: Behaviour::PathFollowing,
            current: None,
            arrived: false,
            finished: false,
            plan_done: false,
            executing_at: None,
            idle_since: None,
            master_waits_used: 0,
            lagging: false,
            violations: 0,
            violated_since: None,
            infeasible_reported: false,
            plan_speed: speed,
            last_speed_send: f64::NEG_INFINITY,
            join_pending: false,
            avoid: None,
            apart_since: None,
            caution: None,
        }
    }

    /// Usable for the control loop: in the team, position known, link up.
    pub fn usable(&self) -> bool {
        self.active && self.link_up && self.position.is_some()
    }

    /// Plan id of the current plan if it is a path plan.
    pub fn path_plan(&self) -> Option<&CurrentPlan> {
        self.current.as_ref().filter(|c| c.is_path_plan())
    }
}
