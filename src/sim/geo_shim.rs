//! Temporary stand-in for `crate::geo` until the geodesy module lands on main
//! (same names and signatures). Removed at the merge.
#![allow(missing_docs)]

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wgs84 {
    pub lat: f64,
    pub lon: f64,
    pub height: f64,
}

impl Wgs84 {
    pub fn from_degrees(lat_deg: f64, lon_deg: f64, height: f64) -> Self {
        Self {
            lat: lat_deg.to_radians(),
            lon: lon_deg.to_radians(),
            height,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ned {
    pub north: f64,
    pub east: f64,
    pub down: f64,
}

const A: f64 = 6378137.0;
const E2: f64 = 0.00669437999013;

fn n_radius(lat: f64) -> f64 {
    A / (1.0 - E2 * lat.sin().powi(2)).sqrt()
}

pub fn displace(origin: Wgs84, offset: Ned) -> Wgs84 {
    // Flat ellipsoidal approximation; good enough until the real module lands.
    let m = A * (1.0 - E2) / (1.0 - E2 * origin.lat.sin().powi(2)).powf(1.5);
    let n = n_radius(origin.lat);
    Wgs84 {
        lat: origin.lat + offset.north / m,
        lon: origin.lon + offset.east / (n * origin.lat.cos()),
        height: origin.height - offset.down,
    }
}

pub fn displacement(origin: Wgs84, point: Wgs84) -> Ned {
    let m = A * (1.0 - E2) / (1.0 - E2 * origin.lat.sin().powi(2)).powf(1.5);
    let n = n_radius(origin.lat);
    Ned {
        north: (point.lat - origin.lat) * m,
        east: (point.lon - origin.lon) * n * origin.lat.cos(),
        down: origin.height - point.height,
    }
}

impl Ned {
    pub fn horizontal_norm(&self) -> f64 {
        self.north.hypot(self.east)
    }
}
