//! Navigation state and low-level references.

use crate::imc::enums::SpeedUnits;

imc_message! {
    /// Vehicle navigation state: reference point plus a local NED offset, attitude and
    /// velocities (see the protocol notes, section 3, for the position algorithm).
    EstimatedState = 350 {
        /// Reference latitude WGS-84.
        lat: f64 => "rad",
        /// Reference longitude WGS-84.
        lon: f64 => "rad",
        /// Reference height above the ellipsoid.
        height: f32 => "m",
        /// North offset.
        x: f32 => "m",
        /// East offset.
        y: f32 => "m",
        /// Down offset.
        z: f32 => "m",
        /// Roll.
        phi: f32 => "rad",
        /// Pitch.
        theta: f32 => "rad",
        /// Yaw.
        psi: f32 => "rad",
        /// Body-frame surge velocity.
        u: f32 => "m/s",
        /// Body-frame sway velocity.
        v: f32 => "m/s",
        /// Body-frame heave velocity.
        w: f32 => "m/s",
        /// Ground velocity north.
        vx: f32 => "m/s",
        /// Ground velocity east.
        vy: f32 => "m/s",
        /// Ground velocity down.
        vz: f32 => "m/s",
        /// Roll rate.
        p: f32 => "rad/s",
        /// Pitch rate.
        q: f32 => "rad/s",
        /// Yaw rate.
        r: f32 => "rad/s",
        /// Depth (negative when invalid).
        depth: f32 => "m",
        /// Altitude above the seabed (negative when invalid).
        alt: f32 => "m",
    }
}

imc_message! {
    /// Speed reference for DUNE's own control chain.
    DesiredSpeed = 402 {
        /// Speed value.
        value: f64,
        /// Units of `value`.
        speed_units: SpeedUnits => "Enumerated",
    }
}
