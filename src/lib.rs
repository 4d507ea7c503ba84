//! `imc_ros2`: LSTS IMC vehicles (LAUV/DUNE) in a ROS 2 graph.
//!
//! Layers (see `docs/architecture.md` in the README):
//!
//! * [`imc`]: the IMC protocol (packets, typed messages, sans-IO codec, logs).
//! * [`geo`]: WGS-84 geodesy and local frames.
//! * [`link`]: IMC transports (TCP, UDP) with reconnect and link state.
//! * [`formation`]: the cooperative formation method, pure logic.
//! * [`sim`]: `lauv_sim`, a LAUV that behaves like DUNE's simulator.
//! * [`ros`]: ROS 2 message structs, QoS, participant setup and the nodes.
//! * [`bag`]: rosbag2 (MCAP) bags: writer, reader, schemas, CDR codec.
//! * [`plot`]: figures of a run (SVG/PNG) from a bag or a summary.
//! * [`relay`]: a seeded link-impairment relay (delay, loss, cuts, ...) for rehearsing bad links.
//! * [`cli`]: the flags and log set-up every executable shares.

pub mod bag;
pub mod cli;
pub mod console;
pub mod formation;
pub mod geo;
pub mod imc;
pub mod link;
pub mod plot;
pub mod relay;
pub mod ros;
pub mod sim;
