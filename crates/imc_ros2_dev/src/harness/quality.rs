//! The formation-quality report: every case x method variant x seeds in the
//! simulator's realistic preset, aggregated into one Markdown row each (medians
//! and ranges). Deterministic: the seeds fix every draw.
//!
//! A column is one entry of [`COLUMNS`] (header + a function of the runs), so a
//! new figure is one line.

use super::field::Case;
use super::{Metrics, Variant, run_with};
use imc_ros2::formation::FormationError;

/// The runs of one case and variant.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Scenario name.
    pub scenario: String,
    /// Method variant.
    pub variant: Variant,
    /// The mission's d_min, m.
    pub d_min: f64,
    /// One entry per seed.
    pub runs: Vec<Metrics>,
}

/// A report column.
pub struct Column {
    /// Header text.
    pub header: &'static str,
    /// Cell text from the runs.
    pub cell: fn(&Row) -> String,
}

/// Median and range of `f` over the runs, `median [min-max]`.
fn stat(r: &Row, digits: usize, f: impl Fn(&Metrics) -> Option<f64>) -> String {
    let mut v: Vec<f64> = r
        .runs
        .iter()
        .filter_map(f)
        .filter(|x| x.is_finite())
        .collect();
    if v.is_empty() {
        return "-".into();
    }
    v.sort_by(f64::total_cmp);
    let med = if v.len() % 2 == 1 {
        v[v.len() / 2]
    } else {
        (v[v.len() / 2 - 1] + v[v.len() / 2]) / 2.0
    };
    format!(
        "{med:.digits$} [{:.digits$}-{:.digits$}]",
        v[0],
        v[v.len() - 1]
    )
}

/// The columns, in order.
pub const COLUMNS: &[Column] = &[
    Column {
        header: "scenario",
        cell: |r| r.scenario.clone(),
    },
    Column {
        header: "method",
        cell: |r| r.variant.label().into(),
    },
    Column {
        header: "completed",
        cell: |r| {
            let k = r.runs.iter().filter(|m| m.completed).count();
            format!("{k}/{}", r.runs.len())
        },
    },
    Column {
        header: "time out of formation (s)",
        cell: |r| stat(r, 1, |m| Some(m.time_out)),
    },
    Column {
        header: "out of formation (% of mission)",
        cell: |r| {
            stat(r, 0, |m| {
                (m.mission_time > 0.0).then(|| 100.0 * m.time_out / m.mission_time)
            })
        },
    },
    Column {
        header: "violations",
        cell: |r| stat(r, 0, |m| Some(f64::from(m.violations))),
    },
    Column {
        header: "time out per violation (s)",
        cell: |r| stat(r, 1, |m| m.time_out_per_violation),
    },
    Column {
        header: "err after recovery (eps)",
        cell: |r| stat(r, 2, |m| m.error_after_recovery),
    },
    Column {
        header: "err at START (eps)",
        cell: |r| stat(r, 2, |m| Some(m.start_error)),
    },
    Column {
        header: "mean err (eps)",
        cell: |r| stat(r, 2, |m| Some(m.mean_error)),
    },
    Column {
        header: "p95 err (eps)",
        cell: |r| stat(r, 2, |m| Some(m.p95_error)),
    },
    Column {
        header: "max err (eps)",
        cell: |r| stat(r, 2, |m| Some(m.max_error)),
    },
    Column {
        header: "activations",
        cell: |r| stat(r, 0, |m| Some(f64::from(m.activations()))),
    },
    Column {
        header: "min sep / d_min",
        cell: |r| {
            stat(r, 2, |m| {
                (r.d_min > 0.0).then(|| m.min_separation / r.d_min)
            })
        },
    },
    Column {
        header: "finish spread (s)",
        cell: |r| stat(r, 1, |m| m.finish_spread),
    },
    Column {
        header: "mission time (s)",
        cell: |r| stat(r, 0, |m| Some(m.mission_time)),
    },
];

/// Table header (Markdown).
pub fn header() -> String {
    let h: Vec<&str> = COLUMNS.iter().map(|c| c.header).collect();
    format!("| {} |\n|{}\n", h.join(" | "), "---|".repeat(h.len()))
}

/// One row (Markdown).
pub fn format_row(r: &Row) -> String {
    let cells: Vec<String> = COLUMNS.iter().map(|c| (c.cell)(r)).collect();
    format!("| {} |\n", cells.join(" | "))
}

/// Runs `case` with `variant` for seeds `0..seeds`.
pub fn run_case(case: &Case, variant: Variant, seeds: u64) -> Result<Row, FormationError> {
    let mut runs = Vec::new();
    for seed in 0..seeds {
        let mut sc = case.scenario.clone();
        sc.knobs.seed = seed + 1;
        runs.push(run_with(&sc, variant, &case.team(seed))?.metrics);
    }
    Ok(Row {
        scenario: case.scenario.name.to_string(),
        variant,
        d_min: case.scenario.mission.constraints.d_min,
        runs,
    })
}

/// Every case with every variant, `seeds` seeds each.
pub fn rows(cases: &[Case], seeds: u64) -> Result<Vec<Row>, FormationError> {
    let mut out = Vec::new();
    for c in cases {
        for v in Variant::ALL {
            out.push(run_case(c, v, seeds)?);
        }
    }
    Ok(out)
}

/// Whether d_min held in every run of every variant of one scenario: one line per
/// scenario of `rows` (the worst run of each variant named).
pub fn d_min_lines(rows: &[Row]) -> String {
    let mut names: Vec<&str> = Vec::new();
    for r in rows {
        if !names.contains(&r.scenario.as_str()) {
            names.push(&r.scenario);
        }
    }
    let mut out = String::new();
    for name in names {
        let of: Vec<&Row> = rows.iter().filter(|r| r.scenario == name).collect();
        let d_min = of.first().map_or(0.0, |r| r.d_min);
        let worst: Vec<(Variant, f64)> = of
            .iter()
            .map(|r| {
                let sep = r
                    .runs
                    .iter()
                    .map(|m| m.min_separation)
                    .fold(f64::INFINITY, f64::min);
                (r.variant, sep)
            })
            .collect();
        out.push_str(&super::report::d_min_line(name, d_min, &worst));
    }
    out
}

/// The whole table.
pub fn table(rows: &[Row]) -> String {
    let mut s = header();
    for r in rows {
        s.push_str(&format_row(r));
    }
    s
}
