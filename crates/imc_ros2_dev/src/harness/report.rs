//! The comparison table of `cargo run --example formation_report`.

use super::{Metrics, Scenario, Variant, run};
use imc_ros2::formation::FormationError;

/// Table header (Markdown).
pub fn header() -> String {
    "| scenario | method | completed | mission time (s) | mean err (eps) | max err (eps) | time out of formation (s) | activations (CS1/CS2/CS3/CS4/CS5/TC2) | speed changes | min separation (m) | min separation / d_min | start skew (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n".to_string()
}

/// One table row; `d_min` of the scenario's mission, m.
pub fn row(scenario: &str, variant: Variant, m: &Metrics, d_min: f64) -> String {
    let s = m.strategies;
    format!(
        "| {} | {} | {} | {:.1} | {:.2} | {:.2} | {:.1} | {} ({}/{}/{}/{}/{}/{}) | {} | {:.1} | {:.2} | {} |\n",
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
        m.min_separation / d_min,
        m.start_skew.map_or("-".to_string(), |k| format!("{k:.2}")),
    )
}

/// Whether every variant kept `d_min` in one scenario: (label, min separation, held).
pub fn d_min_line(scenario: &str, d_min: f64, per_variant: &[(Variant, f64)]) -> String {
    let held = per_variant.iter().all(|(_, sep)| *sep >= d_min);
    let parts: Vec<String> = per_variant
        .iter()
        .map(|(v, sep)| {
            let mark = if *sep >= d_min { "held" } else { "VIOLATED" };
            format!("{} {:.1} m {mark}", v.label(), sep)
        })
        .collect();
    format!(
        "* {scenario}: d_min {d_min} m {} ({})\n",
        if held {
            "held in every method"
        } else {
            "NOT held"
        },
        parts.join(", ")
    )
}

/// Run every scenario with every variant and format the table, then one line per
/// scenario saying whether d_min held in every method.
pub fn comparison_table(scenarios: &[Scenario]) -> Result<String, FormationError> {
    let mut out = header();
    let mut lines = String::new();
    for sc in scenarios {
        let d_min = sc.mission.constraints.d_min;
        let mut seps = Vec::with_capacity(Variant::ALL.len());
        for v in Variant::ALL {
            let r = run(sc, v)?;
            out.push_str(&row(sc.name, v, &r.metrics, d_min));
            seps.push((v, r.metrics.min_separation));
        }
        lines.push_str(&d_min_line(sc.name, d_min, &seps));
    }
    out.push_str("\nTC2 (minimum separation against d_min, true positions, every method):\n\n");
    out.push_str(&lines);
    Ok(out)
}
