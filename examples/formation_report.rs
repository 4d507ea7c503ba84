//! Comparison report: every formation scenario with every method variant (the
//! thesis' seed settings, stop-and-wait with our defaults, speed synchronisation),
//! on the simulator's sans-IO LAUVs and a virtual clock. Deterministic.
//!
//! `cargo run --example formation_report`
//!
//! Columns: formation error is measured on the vehicles' true positions as
//! `|p_slave - (p_master + offset)| / epsilon` for every variant; "time out of
//! formation" counts the time at least one active slave exceeds epsilon; the
//! activations are strategy events (CS1..CS5) and collision avoidances (TC2).

use imc_ros2::formation::harness::{report, scenarios};

fn main() -> anyhow::Result<()> {
    print!("{}", report::comparison_table(&scenarios::all())?);
    Ok(())
}
