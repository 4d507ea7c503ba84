//! The formation-quality report, short version (CI): the field-like missions parse,
//! validate and plan; the report is deterministic; the realistic preset shows
//! formation errors the ideal model does not (the point of issue 12).
#![allow(clippy::unwrap_used)]

use imc_ros2::formation::plan::plan_team;
use imc_ros2_dev::harness::{Start, Variant, field, quality, run, run_with};

#[test]
fn field_missions_parse_validate_and_plan() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/missions/field");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let m = imc_ros2::formation::mission::Mission::from_yaml(&text)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        m.validate().unwrap();
        let plan = plan_team(&m).unwrap();
        assert!(plan.estimated_duration > 60.0, "{}", path.display());
        n += 1;
    }
    assert_eq!(n, 3, "L, straight and U");
    let cases = field::field_cases();
    assert_eq!(cases.len(), 3);
    for c in &cases {
        assert_eq!(c.heavy.len(), c.scenario.mission.team.len());
        // Mixed teams: each run's vehicles differ.
        let team = c.team(0);
        assert_ne!(team[0].params(), team[1].params());
    }
}

#[test]
fn short_report_is_deterministic_and_sees_what_the_ideal_model_hides() {
    let cases = field::field_cases();
    let l = &cases[0];
    let a = quality::run_case(l, Variant::Hysteresis, 2).unwrap();
    let b = quality::run_case(l, Variant::Hysteresis, 2).unwrap();
    assert_eq!(a, b, "same seeds, same figures");
    let text = quality::table(std::slice::from_ref(&a));
    eprintln!("{text}");
    assert_eq!(text.lines().count(), 3);
    assert!(
        text.contains("| field_l_two | hysteresis | 2/2 |"),
        "{text}"
    );
    assert_ne!(a.runs[0], a.runs[1], "the seed changes the team");
    // Started from the lead-in points (no common start), the ideal model flies the
    // L with centimetre errors; the realistic team does not.
    let mut sc = l.scenario.clone();
    sc.start = Start::Prepared;
    let ideal = run(&sc, Variant::Hysteresis).unwrap().metrics;
    let realistic = run_with(&sc, Variant::Hysteresis, &l.team(0))
        .unwrap()
        .metrics;
    eprintln!(
        "L from the lead-in points, mean / max error: ideal {:.3} / {:.3} eps, realistic {:.3} / {:.3} eps",
        ideal.mean_error, ideal.max_error, realistic.mean_error, realistic.max_error
    );
    assert!(ideal.max_error < 0.05, "ideal {:.3} eps", ideal.max_error);
    assert!(
        realistic.max_error > 0.2,
        "realistic {:.3} eps",
        realistic.max_error
    );
    for m in &a.runs {
        assert!(m.mission_time > 60.0, "mission time {}", m.mission_time);
        assert!(m.p95_error <= m.max_error + 1e-12);
    }
}
