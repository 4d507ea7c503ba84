//! `imc_ros2_dev`: the test rig of [`imc_ros2`], outside the library's public API.
//!
//! Used by `imc_ros2`'s integration tests, benches and examples and by the fuzz
//! crate (`fuzz/`); no binary depends on it. Each module builds only on the
//! library's public items, so it cannot reach into (or keep alive) anything the
//! product does not expose.
//!
//! * [`harness`]: the formation controller on the simulator's sans-IO vehicles and
//!   a virtual clock, scripted faults, metrics, the comparison report
//!   (`cargo run --example formation_report`) and synthetic teams for benchmarks.
//! * [`imc_plan`]: the controller's requests as IMC messages and IMC observations
//!   as controller inputs, the shortcut the harness takes instead of the ROS path
//!   the coordinator and bridge take.
//! * [`soak`]: files, probes and statistics of the scale soak
//!   (`launch_scripts/soak.sh`, `examples/soak_probe.rs`).
//! * [`stats`]: the nearest-rank percentile of the harness metrics and the soak.
//! * [`ci`]: a test whose outside tool is missing skips, or fails under `CI=true`.
//! * [`fuzzing`]: fuzz entry points (arbitrary bytes into each input-facing
//!   function), shared by `fuzz/` (libFuzzer) and `examples/fuzz_driver.rs`.

pub mod ci;
pub mod fuzzing;
pub mod harness;
pub mod imc_plan;
pub mod soak;
pub mod stats;
