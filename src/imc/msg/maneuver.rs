//! Maneuver messages and maneuver control state.

use crate::imc::enums::{SpeedUnits, ZUnits};
use crate::imc::plaintext::Plaintext;

imc_message! {
    /// Go to a WGS-84 point at a depth/altitude/height and speed.
    Goto = 450 {
        /// Timeout.
        timeout: u16 => "s",
        /// Target latitude WGS-84.
        lat: f64 => "rad",
        /// Target longitude WGS-84.
        lon: f64 => "rad",
        /// Target z reference.
        z: f32 => "m",
        /// Units of `z`.
        z_units: ZUnits => "Enumerated",
        /// Speed reference.
        speed: f32,
        /// Units of `speed`.
        speed_units: SpeedUnits => "Enumerated",
        /// Roll (-1 = don't care).
        roll: f64 => "rad",
        /// Pitch (-1 = don't care).
        pitch: f64 => "rad",
        /// Yaw (-1 = don't care).
        yaw: f64 => "rad",
        /// `key=value;...` parameters.
        custom: Plaintext => "TupleList",
    }
}

imc_message! {
    /// Teleoperation maneuver.
    Teleoperation = 452 {
        /// `key=value;...` parameters.
        custom: Plaintext => "TupleList",
    }
}

imc_enum! {
    /// `Loiter.type`.
    LoiterType: u8 { DEFAULT = 0, CIRCULAR = 1, RACETRACK = 2, EIGHT = 3, HOVER = 4 }
}

imc_enum! {
    /// `Loiter.direction`.
    LoiterDirection: u8 { VDEP = 0, CLOCKW = 1, CCLOCKW = 2, IWINDCURR = 3 }
}

imc_message! {
    /// Loiter around a point.
    Loiter = 453 {
        /// Timeout.
        timeout: u16 => "s",
        /// Centre latitude WGS-84.
        lat: f64 => "rad",
        /// Centre longitude WGS-84.
        lon: f64 => "rad",
        /// z reference.
        z: f32 => "m",
        /// Units of `z`.
        z_units: ZUnits => "Enumerated",
        /// Duration (0 = forever).
        duration: u16 => "s",
        /// Speed reference.
        speed: f32,
        /// Units of `speed`.
        speed_units: SpeedUnits => "Enumerated",
        /// Loiter pattern.
        r#type: LoiterType => "Enumerated",
        /// Radius.
        radius: f32 => "m",
        /// Length (racetrack, eight).
        length: f32 => "m",
        /// Bearing (racetrack, eight).
        bearing: f64 => "rad",
        /// Direction.
        direction: LoiterDirection => "Enumerated",
        /// `key=value;...` parameters.
        custom: Plaintext => "TupleList",
    }
}

imc_message! {
    /// Follow a path of NED offsets from a start point.
    FollowPath = 457 {
        /// Timeout.
        timeout: u16 => "s",
        /// Start latitude WGS-84.
        lat: f64 => "rad",
        /// Start longitude WGS-84.
        lon: f64 => "rad",
        /// Start z reference.
        z: f32 => "m",
        /// Units of `z`.
        z_units: ZUnits => "Enumerated",
        /// Speed reference.
        speed: f32,
        /// Units of `speed`.
        speed_units: SpeedUnits => "Enumerated",
        /// Path points.
        points: Vec<PathPoint>,
        /// `key=value;...` parameters.
        custom: Plaintext => "TupleList",
    }
}

imc_message! {
    /// One point of a FollowPath (NED offset from the start point).
    PathPoint = 458 {
        /// North offset.
        x: f32 => "m",
        /// East offset.
        y: f32 => "m",
        /// Down offset.
        z: f32 => "m",
    }
}

imc_message! {
    /// Surface and stay within a radius of a point.
    StationKeeping = 461 {
        /// Latitude WGS-84.
        lat: f64 => "rad",
        /// Longitude WGS-84.
        lon: f64 => "rad",
        /// z reference.
        z: f32 => "m",
        /// Units of `z`.
        z_units: ZUnits => "Enumerated",
        /// Radius.
        radius: f32 => "m",
        /// Duration (0 = forever).
        duration: u16 => "s",
        /// Speed reference.
        speed: f32,
        /// Units of `speed`.
        speed_units: SpeedUnits => "Enumerated",
        /// `key=value;...` parameters.
        custom: Plaintext => "TupleList",
    }
}

imc_message! {
    /// Follow a timed trajectory of NED offsets from a start point.
    FollowTrajectory = 463 {
        /// Timeout.
        timeout: u16 => "s",
        /// Start latitude WGS-84.
        lat: f64 => "rad",
        /// Start longitude WGS-84.
        lon: f64 => "rad",
        /// Start z reference.
        z: f32 => "m",
        /// Units of `z`.
        z_units: ZUnits => "Enumerated",
        /// Speed reference.
        speed: f32,
        /// Units of `speed`.
        speed_units: SpeedUnits => "Enumerated",
        /// Trajectory points.
        points: Vec<TrajectoryPoint>,
        /// `key=value;...` parameters.
        custom: Plaintext => "TupleList",
    }
}

imc_message! {
    /// One point of a FollowTrajectory.
    TrajectoryPoint = 464 {
        /// North offset.
        x: f32 => "m",
        /// East offset.
        y: f32 => "m",
        /// Down offset.
        z: f32 => "m",
        /// Time from the start.
        t: f32 => "s",
    }
}

imc_message! {
    /// Stop the active maneuver (internal to DUNE; prefer PlanControl STOP).
    StopManeuver = 468 {}
}

imc_enum! {
    /// `ManeuverControlState.state`.
    ManeuverControlStateState: u8 { EXECUTING = 0, DONE = 1, ERROR = 2, STOPPED = 3 }
}

imc_message! {
    /// State of the running maneuver.
    ManeuverControlState = 470 {
        /// State.
        state: ManeuverControlStateState => "Enumerated",
        /// Estimated time to completion.
        eta: u16 => "s",
        /// Information text.
        info: Plaintext,
    }
}
