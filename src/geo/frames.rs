//! Position and offset types: one type per frame.

use std::f64::consts::{FRAC_PI_2, PI};

/// Errors of the geodesy layer: only construction from untrusted numbers can fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeoError {
    /// Latitude not finite or outside [-90, 90] degrees.
    #[error("latitude {lat_deg} deg is not a finite value in [-90, 90]")]
    Latitude {
        /// The offending latitude, degrees.
        lat_deg: f64,
    },
    /// Longitude not finite or outside [-180, 180] degrees.
    #[error("longitude {lon_deg} deg is not a finite value in [-180, 180]")]
    Longitude {
        /// The offending longitude, degrees.
        lon_deg: f64,
    },
    /// Height not finite.
    #[error("height {height} m is not finite")]
    Height {
        /// The offending height, metres.
        height: f64,
    },
}

/// A WGS-84 geodetic position.
///
/// # Units
/// `lat` and `lon` in radians, `height` in metres above the ellipsoid.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wgs84 {
    /// Geodetic latitude, radians, positive north.
    pub lat: f64,
    /// Longitude, radians, positive east.
    pub lon: f64,
    /// Height above the WGS-84 ellipsoid, metres.
    pub height: f64,
}

impl Wgs84 {
    /// Position from radians and metres (no validation).
    pub const fn new(lat: f64, lon: f64, height: f64) -> Self {
        Self { lat, lon, height }
    }

    /// Position from latitude and longitude in degrees and height in metres (no
    /// validation; see [`Wgs84::try_from_degrees`] for untrusted input).
    pub fn from_degrees(lat_deg: f64, lon_deg: f64, height: f64) -> Self {
        Self {
            lat: lat_deg.to_radians(),
            lon: lon_deg.to_radians(),
            height,
        }
    }

    /// Validated position from degrees: finite latitude in [-90, 90], longitude in
    /// [-180, 180], finite height.
    pub fn try_from_degrees(lat_deg: f64, lon_deg: f64, height: f64) -> Result<Self, GeoError> {
        if !lat_deg.is_finite() || !(-90.0..=90.0).contains(&lat_deg) {
            return Err(GeoError::Latitude { lat_deg });
        }
        if !lon_deg.is_finite() || !(-180.0..=180.0).contains(&lon_deg) {
            return Err(GeoError::Longitude { lon_deg });
        }
        if !height.is_finite() {
            return Err(GeoError::Height { height });
        }
        Ok(Self::from_degrees(lat_deg, lon_deg, height))
    }

    /// True when latitude is in [-pi/2, pi/2], longitude in [-pi, pi] and all are finite.
    pub fn is_valid(&self) -> bool {
        self.lat.is_finite()
            && self.lon.is_finite()
            && self.height.is_finite()
            && (-FRAC_PI_2..=FRAC_PI_2).contains(&self.lat)
            && (-PI..=PI).contains(&self.lon)
    }

    /// Latitude in degrees.
    pub fn lat_deg(&self) -> f64 {
        self.lat.to_degrees()
    }

    /// Longitude in degrees.
    pub fn lon_deg(&self) -> f64 {
        self.lon.to_degrees()
    }
}

/// A local North-East-Down offset, metres (IMC EstimatedState x, y, z).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ned {
    /// Metres north.
    pub north: f64,
    /// Metres east.
    pub east: f64,
    /// Metres down.
    pub down: f64,
}

impl Ned {
    /// Offset from north, east, down metres.
    pub const fn new(north: f64, east: f64, down: f64) -> Self {
        Self { north, east, down }
    }

    /// Horizontal length `sqrt(north^2 + east^2)`, metres.
    pub fn horizontal_norm(&self) -> f64 {
        self.north.hypot(self.east)
    }

    /// Same offset in East-North-Up.
    pub fn to_enu(self) -> Enu {
        Enu {
            east: self.east,
            north: self.north,
            up: -self.down,
        }
    }
}

/// A local East-North-Up offset, metres (the ROS REP-103 convention).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Enu {
    /// Metres east.
    pub east: f64,
    /// Metres north.
    pub north: f64,
    /// Metres up.
    pub up: f64,
}

impl Enu {
    /// Offset from east, north, up metres.
    pub const fn new(east: f64, north: f64, up: f64) -> Self {
        Self { east, north, up }
    }

    /// Same offset in North-East-Down.
    pub fn to_ned(self) -> Ned {
        Ned {
            north: self.north,
            east: self.east,
            down: -self.up,
        }
    }
}

impl From<Ned> for Enu {
    fn from(n: Ned) -> Self {
        n.to_enu()
    }
}

impl From<Enu> for Ned {
    fn from(e: Enu) -> Self {
        e.to_ned()
    }
}
