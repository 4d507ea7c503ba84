//! `lauv_sim`: a simulated LAUV that behaves like DUNE's LAUV simulator on the wire.
//!
//! Layers, from pure to IO:
//! * [`model`]: pure surface kinematics and guidance, stepped with `dt`.
//!
//! See `docs/imc-protocol.md` (sections 4-8 and 12) for the DUNE behaviour copied.

#[doc(hidden)]
pub mod geo_shim;
use geo_shim as geo;

pub mod model;
