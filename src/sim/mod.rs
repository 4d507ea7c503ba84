//! `lauv_sim`: a simulated LAUV that behaves like DUNE's LAUV simulator on the wire.
//!
//! Layers, from pure to IO:
//! * [`model`]: pure surface kinematics and guidance, stepped with `dt`.
//! * [`plan`], [`progress`], [`plandb`]: plan parsing, DUNE's progress/ETA, the plan store.
//! * [`engine`]: the sans-IO vehicle ([`engine::SimVehicle`]): packets in, packets out.
//! * [`profile`]: which model a vehicle flies (ideal, DUNE, realistic preset).
//! * [`faults`]: faults to inject.
//! * [`config`]: the team file (serde, unknown keys refused).
//! * [`server`]: TCP server, UDP transport and discovery (tokio; bytes only).
//! * [`team`]: running vehicles: [`team::SimHandle`] (inject faults, shut down,
//!   bound addresses) and [`team::Team`].
//!
//! See `docs/imc-protocol.md` (sections 4-8 and 12) for the DUNE behaviour copied.

pub mod config;
pub mod engine;
pub mod faults;
pub mod model;
pub mod plan;
pub mod plandb;
pub mod profile;
pub mod progress;
pub mod server;
pub mod team;
