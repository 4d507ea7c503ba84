//! Typed message definitions, grouped by concern. Written by us from the field tables
//! of the protocol notes (not generated from IMC.xml).

pub mod entity;
pub mod maneuver;
pub mod nav;
pub mod plan;
pub mod plandb;
pub mod system;
pub mod vehicle;

pub use entity::*;
pub use maneuver::*;
pub use nav::*;
pub use plan::*;
pub use plandb::*;
pub use system::*;
pub use vehicle::*;
