//! Formation reports, deterministic, one command:
//!
//! `cargo run --release --example formation_report [-- --seeds N] [--ideal-only | --field-only]`
//!
//! 1. The comparison table: every formation scenario with every method variant
//!    (`thesis-rules`: the thesis' settings; `hysteresis`: stop-and-wait with our defaults; speed
//!    synchronisation) on the simulator's ideal LAUVs.
//! 2. The formation-quality table (README "Formation quality"): the reference
//!    missions and the field-like missions of `config/missions/field/` x variant
//!    x N seeds (default 10) in the simulator's realistic preset (seeded
//!    per-vehicle imperfections, a shared slowly varying current, heavy vehicles
//!    where the mission says so): medians and [min-max] ranges.
//!
//! Columns: formation error is measured on the vehicles' true positions as
//! `|p_slave - (p_master + offset)| / epsilon` for every variant; "time out of
//! formation" counts the time at least one active slave exceeds epsilon; the
//! activations are strategy events (CS1..CS5) and collision avoidances (TC2);
//! finish spread is first to last vehicle completing its mission plan.

use imc_ros2_dev::harness::{field, quality, report, scenarios};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut seeds = 10u64;
    let mut ideal_only = false;
    let mut field_only = false;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--seeds" => {
                seeds = it
                    .next()
                    .and_then(|s| s.parse().ok())
                    .filter(|n| (1..=1000).contains(n))
                    .ok_or_else(|| anyhow::anyhow!("--seeds needs a number in 1..=1000"))?;
            }
            "--ideal-only" => ideal_only = true,
            "--field-only" => field_only = true,
            other => {
                anyhow::bail!("unknown argument '{other}' (--seeds N, --ideal-only, --field-only)")
            }
        }
    }
    if field_only {
        println!("## Realistic preset: field-like missions x method x {seeds} seeds\n");
        print!(
            "{}",
            quality::table(&quality::rows(&field::field_cases(), seeds)?)
        );
        return Ok(());
    }
    println!("## Ideal model: every scenario x method\n");
    print!("{}", report::comparison_table(&scenarios::all())?);
    if ideal_only {
        return Ok(());
    }
    println!("\n## Realistic preset: reference and field-like missions x method x {seeds} seeds\n");
    let mut cases = field::reference_cases();
    cases.extend(field::field_cases());
    print!("{}", quality::table(&quality::rows(&cases, seeds)?));
    println!("\n## Realistic preset: the TC2 scenarios x method x {seeds} seeds\n");
    let tc2 = quality::rows(&field::tc2_cases(), seeds)?;
    print!("{}", quality::table(&tc2));
    println!();
    print!("{}", quality::d_min_lines(&tc2));
    Ok(())
}
