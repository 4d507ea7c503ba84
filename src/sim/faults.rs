//! Faults a simulated vehicle can suffer: timed in the team file or injected at run
//! time through [`crate::sim::team::SimHandle::inject`] (or
//! [`crate::sim::engine::SimVehicle::inject`] on the sans-IO engine).

use serde::{Deserialize, Serialize};

/// One fault. Durations are seconds; `None` (omitted) = until [`SimFault::Clear`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SimFault {
    /// Propulsion lost: the vehicle halts (coasts to rest) and drifts with the
    /// current; the plan engine does not notice and keeps executing.
    Stop {
        /// How long, s.
        #[serde(default)]
        duration_s: Option<f64>,
    },
    /// Speed degradation: every commanded speed is multiplied by `factor` (0..1).
    SpeedDegradation {
        /// Speed multiplier in [0, 1].
        factor: f64,
        /// How long, s.
        #[serde(default)]
        duration_s: Option<f64>,
    },
    /// The vehicle's links carry nothing in either direction for `duration_s`
    /// (connections stay open, like a radio/acoustic outage).
    LinkDrop {
        /// How long, s.
        duration_s: f64,
    },
    /// An entity goes into error: op mode ERROR, the running plan fails (unless it
    /// was started with IGNORE_ERRORS), plans are refused until it clears.
    Error {
        /// Entity label reported in VehicleState.error_ents.
        #[serde(default = "default_error_entity")]
        entity: String,
        /// Error text (VehicleState.last_error).
        #[serde(default = "default_error_text")]
        description: String,
        /// How long, s.
        #[serde(default)]
        duration_s: Option<f64>,
    },
    /// Sets the water current, m/s towards north and east.
    Current {
        /// Towards north, m/s.
        north_mps: f64,
        /// Towards east, m/s.
        east_mps: f64,
    },
    /// Ends every active fault (the current stays as set).
    Clear,
}

fn default_error_entity() -> String {
    "Simulated Fault".into()
}

fn default_error_text() -> String {
    "injected fault".into()
}

/// Why a fault was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FaultError {
    /// A number is not finite or out of its range.
    #[error("fault {kind}: {field} must be {range}, got {value}")]
    OutOfRange {
        /// Fault kind.
        kind: &'static str,
        /// Field name.
        field: &'static str,
        /// Allowed range.
        range: &'static str,
        /// The value.
        value: f64,
    },
}

fn check(
    kind: &'static str,
    field: &'static str,
    range: &'static str,
    value: f64,
    ok: bool,
) -> Result<(), FaultError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(FaultError::OutOfRange {
            kind,
            field,
            range,
            value,
        })
    }
}

fn check_duration(kind: &'static str, d: Option<f64>) -> Result<(), FaultError> {
    match d {
        Some(v) => check(kind, "duration_s", ">= 0", v, v >= 0.0),
        None => Ok(()),
    }
}

impl SimFault {
    /// Checks the numbers of the fault.
    pub fn validate(&self) -> Result<(), FaultError> {
        match self {
            SimFault::Stop { duration_s } => check_duration("stop", *duration_s),
            SimFault::SpeedDegradation { factor, duration_s } => {
                check(
                    "speed_degradation",
                    "factor",
                    "in [0, 1]",
                    *factor,
                    (0.0..=1.0).contains(factor),
                )?;
                check_duration("speed_degradation", *duration_s)
            }
            SimFault::LinkDrop { duration_s } => check_duration("link_drop", Some(*duration_s)),
            SimFault::Error { duration_s, .. } => check_duration("error", *duration_s),
            SimFault::Current {
                north_mps,
                east_mps,
            } => {
                check(
                    "current",
                    "north_mps",
                    "in [-5, 5]",
                    *north_mps,
                    north_mps.abs() <= 5.0,
                )?;
                check(
                    "current",
                    "east_mps",
                    "in [-5, 5]",
                    *east_mps,
                    east_mps.abs() <= 5.0,
                )
            }
            SimFault::Clear => Ok(()),
        }
    }
}

/// A fault at a time after the simulator started.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimedFault {
    /// Seconds after start-up.
    pub at_s: f64,
    /// The fault.
    pub fault: SimFault,
}

/// Active fault effects with their end times (epoch seconds, `None` = until cleared).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ActiveFaults {
    /// Propulsion off until.
    pub stop: Option<Option<f64>>,
    /// Speed factor and until.
    pub speed: Option<(f64, Option<f64>)>,
    /// Links down until.
    pub link_down_until: Option<f64>,
    /// Entity error (entity, text) and until.
    pub error: Option<(String, String, Option<f64>)>,
}

impl ActiveFaults {
    /// Drops effects whose time is over.
    pub fn expire(&mut self, now: f64) {
        let over = |until: Option<f64>| until.is_some_and(|u| now >= u);
        if self.stop.is_some_and(over) {
            self.stop = None;
        }
        if self.speed.is_some_and(|(_, u)| over(u)) {
            self.speed = None;
        }
        if self.link_down_until.is_some_and(|u| now >= u) {
            self.link_down_until = None;
        }
        if self.error.as_ref().is_some_and(|(_, _, u)| over(*u)) {
            self.error = None;
        }
    }

    /// Records `fault` starting at `now` (Current is applied by the caller).
    pub fn apply(&mut self, fault: &SimFault, now: f64) {
        let until = |d: Option<f64>| d.map(|d| now + d);
        match fault {
            SimFault::Stop { duration_s } => self.stop = Some(until(*duration_s)),
            SimFault::SpeedDegradation { factor, duration_s } => {
                self.speed = Some((*factor, until(*duration_s)))
            }
            SimFault::LinkDrop { duration_s } => self.link_down_until = Some(now + duration_s),
            SimFault::Error {
                entity,
                description,
                duration_s,
            } => self.error = Some((entity.clone(), description.clone(), until(*duration_s))),
            SimFault::Current { .. } => {}
            SimFault::Clear => *self = ActiveFaults::default(),
        }
    }
}
