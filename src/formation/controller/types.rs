//! Inputs, events and status of the controller.

use crate::formation::mission::Role;
use crate::formation::request::{CommandKind, MemberId, PlanOp};
use crate::geo::Wgs84;

/// Time in seconds on the caller's monotonic clock: the crate's one core time type
/// ([`crate::clock::Time`]; virtual in tests, [`crate::clock::monotonic_now`] in the node).
pub use crate::clock::Time;

/// Mission phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Validated, planned, LOAD sent.
    Loaded,
    /// Prepare plans `[X, A]` running.
    Preparing,
    /// Every active member arrived at its first waypoint.
    Ready,
    /// Mission plans started; the control loop runs.
    Running,
    /// Every active member finished its plan.
    Done,
    /// Stopped by the operator or a fault.
    Aborted,
}

/// IMC `VehicleState.op_mode` (unknown values kept).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpMode {
    /// SERVICE (0).
    Service,
    /// CALIBRATION (1).
    Calibration,
    /// ERROR (2).
    Error,
    /// MANEUVER (3).
    Maneuver,
    /// EXTERNAL (4).
    External,
    /// BOOT (5).
    Boot,
    /// Any other value.
    Other(u8),
}

impl OpMode {
    /// From the IMC value.
    pub fn from_imc(v: u8) -> Self {
        match v {
            0 => Self::Service,
            1 => Self::Calibration,
            2 => Self::Error,
            3 => Self::Maneuver,
            4 => Self::External,
            5 => Self::Boot,
            o => Self::Other(o),
        }
    }
}

/// IMC `PlanControlState.state`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanState {
    /// BLOCKED (0).
    Blocked,
    /// READY (1).
    Ready,
    /// INITIALIZING (2).
    Initializing,
    /// EXECUTING (3).
    Executing,
    /// Any other value.
    Other(u8),
}

impl PlanState {
    /// From the IMC value.
    pub fn from_imc(v: u8) -> Self {
        match v {
            0 => Self::Blocked,
            1 => Self::Ready,
            2 => Self::Initializing,
            3 => Self::Executing,
            o => Self::Other(o),
        }
    }
}

/// IMC `PlanControlState.last_outcome`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LastOutcome {
    /// NONE (0).
    None,
    /// SUCCESS (1).
    Success,
    /// FAILURE (2).
    Failure,
}

impl LastOutcome {
    /// From the IMC value (unknown values read as NONE).
    pub fn from_imc(v: u8) -> Self {
        match v {
            1 => Self::Success,
            2 => Self::Failure,
            _ => Self::None,
        }
    }
}

/// IMC `PlanControl.type` of a reply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplyType {
    /// SUCCESS (1).
    Success,
    /// FAILURE (2); the bridge also reports a never-acknowledged request so.
    Failure,
    /// IN_PROGRESS (3).
    InProgress,
}

/// One observation of a member, with the time it refers to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Input<'a> {
    /// Position (from EstimatedState with DUNE's displace), speed and course over
    /// ground (from EstimatedState vx/vy; see [`course_over_ground`]), the vehicle's
    /// heading psi and forward speed u. Used for TC2 prediction: the ground velocity
    /// minus the vehicle's own motion is the drift a current gives it, which carries
    /// on whatever it is told to do.
    Navigation {
        /// Member.
        member: MemberId,
        /// Absolute position.
        position: Wgs84,
        /// Speed over ground, m/s.
        speed: f64,
        /// Course over ground, rad clockwise from north.
        course: f64,
        /// Heading (EstimatedState psi), rad clockwise from north.
        psi: f64,
        /// Forward speed (EstimatedState u), m/s. Where navigation reports it
        /// through the water (lauv_sim does; DUNE's simulator has no current), the
        /// ground velocity minus `u` along `psi` is the current; where it reports it
        /// over ground, that difference is still the sideways drift.
        u: f64,
    },
    /// VehicleState.
    VehicleState {
        /// Member.
        member: MemberId,
        /// op_mode.
        op_mode: OpMode,
    },
    /// PlanControlState.
    PlanControlState {
        /// Member.
        member: MemberId,
        /// state.
        state: PlanState,
        /// plan_id.
        plan_id: &'a str,
        /// plan_progress, percent (negative = unknown).
        plan_progress: f64,
        /// plan_eta, s (negative = unknown).
        plan_eta: f64,
        /// last_outcome.
        last_outcome: LastOutcome,
    },
    /// A PlanControl reply (type SUCCESS / FAILURE / IN_PROGRESS) to one of our requests.
    PlanControlReply {
        /// Member.
        member: MemberId,
        /// Echoed request id.
        request_id: u16,
        /// Reply type.
        reply: ReplyType,
        /// Human text.
        info: &'a str,
    },
    /// The member's link (bridge LinkState) went up or down.
    Link {
        /// Member.
        member: MemberId,
        /// Connected.
        up: bool,
    },
}

/// Cooperative strategy of method section 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// Slave behind, too far: the master waits (once per slave).
    Cs1,
    /// Master behind (slave ahead, too far): the slave waits.
    Cs2,
    /// Slave ahead, too close: the slave waits.
    Cs3,
    /// Master catches up (slave behind, too close): the master waits (once per slave).
    Cs4,
    /// The master waits: every other slave satisfying TC1 waits too.
    Cs5,
}

/// Why a member waits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WaitReason {
    /// The master waits for `slave` (CS1 or CS4) since `since`.
    MasterFor {
        /// The slave waited for.
        slave: MemberId,
        /// CS1 or CS4.
        strategy: Strategy,
        /// Start of the wait.
        since: Time,
    },
    /// A slave waits for the master (CS2 or CS3).
    SlaveAhead {
        /// CS2 or CS3.
        strategy: Strategy,
        /// Start of the wait.
        since: Time,
    },
    /// A slave waits because the master waits (CS5).
    WithMaster {
        /// Start of the wait.
        since: Time,
    },
}

/// Behaviour of a member (exactly one at a time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Behaviour {
    /// Following its path.
    PathFollowing,
    /// Formation preservation.
    Waiting(WaitReason),
    /// Collision avoidance with `other`; `yielding` = sent to a retreat point.
    CollisionAvoidance {
        /// The other vehicle of the pair.
        other: MemberId,
        /// This member retreats (lower priority) or holds.
        yielding: bool,
    },
}

/// Why a member left the team or the mission stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// VehicleState op_mode ERROR.
    VehicleError,
    /// Link down longer than the timeout.
    LinkLost,
    /// A plan request of the running mission failed (or was never acknowledged).
    CommandFailed,
    /// Seen not executing its plan (READY/BLOCKED in SERVICE, the plan neither
    /// completed nor stopped on purpose) for longer than
    /// [`PLAN_STOPPED_GRACE`](super::PLAN_STOPPED_GRACE): e.g. a restarted vehicle.
    PlanStopped,
}

/// Why the mission was aborted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AbortReason {
    /// The operator asked.
    Operator,
    /// The operator asked for a replan.
    Replan,
    /// The master failed.
    Master(Fault),
}

/// What happened, for `/formation/events`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// Phase change.
    Phase {
        /// Old phase.
        from: Phase,
        /// New phase.
        to: Phase,
    },
    /// A member reached the end of its prepare plan (`release: arrived`) or its
    /// hold at the lead-in point (`release: formation`).
    Arrived {
        /// Member.
        member: MemberId,
    },
    /// `release: formation`: the prepared team is ready to start; `worst` is the
    /// largest slave TC1 error then, in units of epsilon; `timed_out` when the
    /// release timeout passed before the formation was reached.
    Released {
        /// Largest slave error, epsilon.
        worst: f64,
        /// Released by the timeout, not by the formation.
        timed_out: bool,
    },
    /// Every member reported its mission plan executing; skew = latest - earliest, s.
    StartSkew {
        /// Skew, s.
        skew: f64,
    },
    /// A slave started violating TC1.
    Tc1Violated {
        /// Slave.
        slave: MemberId,
        /// Error, m.
        error: f64,
        /// Epsilon, m.
        epsilon: f64,
    },
    /// A slave satisfies TC1 again.
    Tc1Restored {
        /// Slave.
        slave: MemberId,
    },
    /// A strategy fired: `waiting` waits; `for_member` is the other vehicle.
    Strategy {
        /// CS1..CS5.
        strategy: Strategy,
        /// The member that waits.
        waiting: MemberId,
        /// The member whose violation caused it.
        for_member: MemberId,
    },
    /// A waiting or avoiding member resumes path following.
    Resumed {
        /// Member.
        member: MemberId,
        /// Waited for this long, s.
        waited: f64,
    },
    /// The master stopped waiting for `slave` after the maximum wait.
    MasterWaitTimeout {
        /// The slave.
        slave: MemberId,
    },
    /// A slave no longer makes the master wait: it is left behind.
    Lagging {
        /// The slave.
        slave: MemberId,
    },
    /// TC2 violated (or predicted to be within the horizon).
    Tc2Violated {
        /// Higher-priority member of the pair.
        holder: MemberId,
        /// Lower-priority member, sent to `retreat`.
        yielder: MemberId,
        /// Current distance, m.
        distance: f64,
        /// Violation predicted (CPA) rather than current.
        predicted: bool,
        /// Retreat point of the yielder.
        retreat: Wgs84,
    },
    /// The pair is apart again.
    Tc2Cleared {
        /// Holder.
        holder: MemberId,
        /// Yielder.
        yielder: MemberId,
    },
    /// Speed synchronisation sent a new plan speed.
    SpeedChanged {
        /// Member.
        member: MemberId,
        /// New speed, m/s.
        speed: f64,
    },
    /// A member finished its mission plan.
    Finished {
        /// Member.
        member: MemberId,
    },
    /// A member's fault (a slave is taken out; a master fault aborts).
    MemberFault {
        /// Member.
        member: MemberId,
        /// What failed.
        fault: Fault,
    },
    /// Link state change.
    Link {
        /// Member.
        member: MemberId,
        /// Up or down.
        up: bool,
    },
    /// A member was detached from the team.
    Detached {
        /// Member.
        member: MemberId,
    },
    /// A member was attached to the team.
    Attached {
        /// Member.
        member: MemberId,
    },
    /// A slave keeps violating TC1 (more than k violations or longer than T).
    Infeasible {
        /// Slave.
        slave: MemberId,
        /// Violations so far.
        violations: u32,
        /// Current continuous violation, s.
        violated_for: f64,
    },
    /// A request failed (FAILURE reply, or never acknowledged).
    CommandFailed {
        /// Member.
        member: MemberId,
        /// Request id.
        request_id: u16,
        /// Op.
        op: PlanOp,
        /// Why it was sent.
        kind: CommandKind,
    },
    /// Mission aborted.
    Aborted {
        /// Why.
        reason: AbortReason,
    },
}

/// An event with its time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// When.
    pub time: Time,
    /// What.
    pub kind: EventKind,
}

/// Outcome of a request, tracked per request id.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RequestState {
    /// Sent, no reply yet.
    Pending,
    /// Acknowledged with SUCCESS.
    Success,
    /// FAILURE reply (or never acknowledged, reported by the bridge as FAILURE).
    Failure,
}

/// Status of one member (a row of `/formation/status`).
#[derive(Debug, Clone, PartialEq)]
pub struct MemberStatus {
    /// Vehicle name.
    pub name: String,
    /// Role.
    pub role: Role,
    /// In the team (not detached, not faulty).
    pub active: bool,
    /// Behaviour.
    pub behaviour: Behaviour,
    /// Mission progress, percent.
    pub progress: f64,
    /// Distance to the master, m (NaN when unknown).
    pub distance_to_master: f64,
    /// Desired distance, m.
    pub desired_distance: f64,
    /// TC1 error, m (NaN when unknown; 0 for the master).
    pub error: f64,
    /// Epsilon, m.
    pub epsilon: f64,
    /// Link up.
    pub link_ok: bool,
    /// Finished its mission plan.
    pub finished: bool,
    /// Current plan speed, m/s.
    pub speed: f64,
}

/// Snapshot of the controller, refreshed by every tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    /// Time of the last tick.
    pub time: Time,
    /// Phase.
    pub phase: Phase,
    /// Team progress = lowest progress of the active members, percent.
    pub team_progress: f64,
    /// Team ETA = highest ETA of the active members, s.
    pub team_eta: f64,
    /// One row per member (team order).
    pub members: Vec<MemberStatus>,
}

/// Course over ground from EstimatedState's ground velocity (`vx` north, `vy` east,
/// m/s), rad clockwise from north; the heading `psi` when nearly stopped (below
/// 5 cm/s the velocity's direction is noise).
pub fn course_over_ground(vx_north: f64, vy_east: f64, psi: f64) -> f64 {
    if vx_north.hypot(vy_east) > 0.05 {
        vy_east.atan2(vx_north)
    } else {
        psi
    }
}
