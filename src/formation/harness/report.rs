//! The comparison table of `cargo run --example formation_report`.

use super::{Metrics, Scenario, Variant, run};
use crate::formation::error::FormationError;

/// Table header (Markdown).
pub fn header() -> String {
    "| scenario | method | completed | mission time (s) | mean err (eps) | max err (eps) | time out of formation (s) | activations (CS1/CS2/CS3/CS4/CS5/TC2) | speed changes | min separation (m) | start skew (s) |\n|---|---|---|---|---|---|---|---|---|---|---|\n".to_string()
}

/// One table row.
pub fn row(scenario: &str, variant: Variant, m: &Metrics) -> String {
    let s = m.strategies;
    format!(
        "| {} | {} | {} | {:.1} | {:.2} | {:.2} | {:.1} | {} ({}/{}/{}/{}/{}/{}) | {} | {:.1} | {} |\n",
        scenario,
        variant.label(),
        if m.completed { "yes" } else { "no" },
        m.mission_time,
        m.mean_error,
        m.max_error,
        m.time_out,
        m.activations(),
        s[0],
        s[1],
        s[2],
        s[3],
        s[4],
        m.tc2,
        m.speed_changes,
        m.min_separation,
        m.start_skew.map_or("-".to_string(), |k| format!("{k:.2}")),
    )
}

/// Run every scenario with every variant and format the table.
pub fn comparison_table(scenarios: &[Scenario]) -> Result<String, FormationError> {
    let mut out = header();
    for sc in scenarios {
        for v in Variant::ALL {
            let r = run(sc, v)?;
            out.push_str(&row(sc.name, v, &r.metrics));
        }
    }
    Ok(out)
}
