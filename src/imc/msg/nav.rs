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

imc_enum! {
    /// `GpsFix.type`: how the fix was obtained.
    GpsFixType: u8 {
        STANDALONE = 0,
        DIFFERENTIAL = 1,
        DEAD_RECKONING = 2,
        MANUAL_INPUT = 3,
        SIMULATION = 4,
    }
}

imc_bitfield! {
    /// `GpsFix.validity`: which fields hold valid data.
    GpsFixValidity: u16 {
        VALID_DATE = 0x0001,
        VALID_TIME = 0x0002,
        VALID_POS = 0x0004,
        VALID_COG = 0x0008,
        VALID_SOG = 0x0010,
        VALID_HACC = 0x0020,
        VALID_VACC = 0x0040,
        VALID_HDOP = 0x0080,
        VALID_VDOP = 0x0100,
    }
}

imc_message! {
    /// A GNSS receiver's fix (DUNE's simulator sends one per second, invalid while
    /// the vehicle is submerged).
    GpsFix = 253 {
        /// Which fields are valid.
        validity: GpsFixValidity => "Bitfield",
        /// How the fix was obtained.
        r#type: GpsFixType => "Enumerated",
        /// UTC year.
        utc_year: u16,
        /// UTC month.
        utc_month: u8,
        /// UTC day.
        utc_day: u8,
        /// UTC time of day.
        utc_time: f32 => "s",
        /// Latitude WGS-84.
        lat: f64 => "rad",
        /// Longitude WGS-84.
        lon: f64 => "rad",
        /// Height above the ellipsoid.
        height: f32 => "m",
        /// Satellites in use.
        satellites: u8,
        /// Course over ground.
        cog: f32 => "rad",
        /// Speed over ground.
        sog: f32 => "m/s",
        /// Horizontal dilution of precision.
        hdop: f32,
        /// Vertical dilution of precision.
        vdop: f32,
        /// Horizontal accuracy estimate.
        hacc: f32 => "m",
        /// Vertical accuracy estimate.
        vacc: f32 => "m",
    }
}

imc_message! {
    /// Variances of the navigation estimate that goes with EstimatedState.
    NavigationUncertainty = 354 {
        /// Variance of the north offset.
        x: f32 => "m^2",
        /// Variance of the east offset.
        y: f32 => "m^2",
        /// Variance of the down offset.
        z: f32 => "m^2",
        /// Variance of the roll.
        phi: f32 => "rad^2",
        /// Variance of the pitch.
        theta: f32 => "rad^2",
        /// Variance of the yaw.
        psi: f32 => "rad^2",
        /// Variance of the roll rate.
        p: f32 => "(rad/s)^2",
        /// Variance of the pitch rate.
        q: f32 => "(rad/s)^2",
        /// Variance of the yaw rate.
        r: f32 => "(rad/s)^2",
        /// Variance of the surge velocity.
        u: f32 => "(m/s)^2",
        /// Variance of the sway velocity.
        v: f32 => "(m/s)^2",
        /// Variance of the heave velocity.
        w: f32 => "(m/s)^2",
        /// Variance of the yaw bias.
        bias_psi: f32 => "rad^2",
        /// Variance of the yaw-rate bias.
        bias_r: f32 => "(rad/s)^2",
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
