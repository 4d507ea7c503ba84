//! Geodesy for the formation method and the bridge: typed WGS-84 positions, local
//! NED/ENU offsets, DUNE's displace (exact), spherical great-circle helpers and the
//! path geometry the formation method needs (lead-in point, path length, closest
//! point of a path).
//!
//! # Units and conventions
//!
//! * [`Wgs84`] holds latitude and longitude in **radians** (as IMC carries them) and
//!   the height in **metres above the WGS-84 ellipsoid**. Degrees exist only at the
//!   edges: [`Wgs84::from_degrees`], [`Wgs84::lat_deg`], [`Wgs84::lon_deg`].
//! * [`Ned`] is a local offset in metres: x north, y east, z down (IMC's
//!   EstimatedState convention). [`Enu`] is the ROS convention: east, north, up.
//! * Bearings are radians clockwise from true north, in `(-pi, pi]` when returned.
//! * Spherical functions ([`haversine_distance`], [`destination`], [`bearing`]) use a
//!   sphere of radius [`EARTH_RADIUS`] = 6 371 000 m, as the formation method's seed
//!   mode does. [`displace`] and [`displacement`] use the WGS-84 ellipsoid exactly as
//!   DUNE does (see `docs/imc-protocol.md` section 3).
//! * Longitudes produced by this module are normalised into `[-pi, pi]`.

mod ellipsoid;
mod frames;
mod path;
mod sphere;

pub use ellipsoid::{displace, displacement, ecef, offset_ellipsoidal};
pub use frames::{Enu, GeoError, Ned, Wgs84};
pub use path::{ClosestPoint, WaypointPath, interpolate, lead_in_point, path_length};
pub use sphere::{EARTH_RADIUS, bearing, destination, haversine_distance, normalize_lon};
