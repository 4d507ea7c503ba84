//! The one error enum of the formation layer.

use super::controller::Phase;

/// Why a field is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Invalid {
    /// A number that must be finite is NaN or infinite.
    #[error("{value} is not finite")]
    NotFinite {
        /// The value.
        value: f64,
    },
    /// A number outside its allowed range.
    #[error("{value} is outside [{min}, {max}]")]
    OutOfRange {
        /// The value.
        value: f64,
        /// Lowest allowed.
        min: f64,
        /// Highest allowed.
        max: f64,
    },
    /// A number that must be strictly positive.
    #[error("{value} must be > 0")]
    NotPositive {
        /// The value.
        value: f64,
    },
    /// Too few or too many entries.
    #[error("{count} entries, allowed {min}..={max}")]
    Count {
        /// Entries given.
        count: usize,
        /// Fewest allowed.
        min: usize,
        /// Most allowed.
        max: usize,
    },
    /// Two consecutive waypoints coincide.
    #[error("zero-length leg")]
    ZeroLengthLeg,
    /// A name used twice.
    #[error("name {name:?} is used more than once")]
    Duplicate {
        /// The repeated name.
        name: String,
    },
    /// A mission name that cannot be the base of an IMC plan id.
    #[error(
        "{name:?} is not a valid mission name: {reason} (a mission name may hold letters, \
         digits, '_', '-' and '.', as IMC plan ids in DUNE and Neptus, starting with a \
         letter or digit, at most 64)"
    )]
    BadMissionName {
        /// The name.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A name with characters a ROS name or IMC plan id cannot hold.
    #[error(
        "{name:?} is not a valid name (letters, digits and '_', starting with a letter, at most 64)"
    )]
    BadName {
        /// The name.
        name: String,
    },
    /// Not exactly one master.
    #[error("{count} masters, exactly one required")]
    MasterCount {
        /// Masters found.
        count: usize,
    },
    /// A slave with a zero offset.
    #[error("offset (0, 0): a slave needs a non-zero offset from the master")]
    ZeroOffset,
    /// A master with an offset.
    #[error("the master has no offset (east and north must be 0)")]
    MasterOffset,
    /// `d_min` not below a desired pairwise distance.
    #[error(
        "d_min {d_min} m is not smaller than the desired distance {distance:.3} m between {a} and {b}"
    )]
    DminTooLarge {
        /// d_min, m.
        d_min: f64,
        /// Desired distance of the pair, m.
        distance: f64,
        /// First vehicle.
        a: String,
        /// Second vehicle.
        b: String,
    },
    /// A value outside the speed limits.
    #[error("speed {speed} m/s outside the vehicle limits [{min}, {max}] m/s")]
    SpeedOutsideLimits {
        /// Speed.
        speed: f64,
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },
}

/// Errors of the formation layer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FormationError {
    /// A mission field failed validation; `field` is its path (e.g. `team[2].east`).
    #[error("mission field `{field}`: {reason}")]
    InvalidField {
        /// Path of the field in the mission file.
        field: String,
        /// What is wrong with it.
        reason: Invalid,
    },
    /// The path collision check failed.
    #[error(
        "path collision check: {a} and {b} come within {closest:.2} m on leg {leg} (d_min {d_min} m)"
    )]
    PathCollision {
        /// First vehicle.
        a: String,
        /// Second vehicle.
        b: String,
        /// Leg index (leg k goes from waypoint k to waypoint k+1).
        leg: usize,
        /// Closest distance found, m.
        closest: f64,
        /// The required minimum, m.
        d_min: f64,
    },
    /// The mission file is not valid YAML or does not fit the mission schema.
    #[error("mission file: {message}")]
    Yaml {
        /// The parser's message (line and column included).
        message: String,
    },
    /// An operator action not allowed in the current phase.
    #[error("{action} is not allowed in phase {phase:?}")]
    WrongPhase {
        /// The action.
        action: &'static str,
        /// The current phase.
        phase: Phase,
    },
    /// A member name or id that is not in the team.
    #[error("no team member {name:?}")]
    UnknownMember {
        /// The name asked for.
        name: String,
    },
    /// The master cannot be detached (the team would have no reference).
    #[error("the master cannot be detached; abort the mission instead")]
    DetachMaster,
    /// Attaching a member that is already active.
    #[error("{name} is already in the team")]
    AlreadyAttached {
        /// Member name.
        name: String,
    },
}

impl FormationError {
    /// Shorthand for [`FormationError::InvalidField`].
    pub fn field(field: impl Into<String>, reason: Invalid) -> Self {
        Self::InvalidField {
            field: field.into(),
            reason,
        }
    }
}
