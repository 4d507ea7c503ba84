//! The distance figure shows what the coordinator checks: with
//! `tc1_check: position_error` a slave can violate TC1 while its distance to the
//! master is inside the band; the figure shades the violation and draws the
//! TC1 error against epsilon.
#![allow(clippy::unwrap_used)]

use imc_ros2::plot::{MemberSeries, RunData, StatusSample};

fn data(error_peak: f64) -> RunData {
    RunData {
        members: vec![MemberSeries {
            vehicle: "lauv_2".into(),
            master: false,
            // Distance to the master always 30 m (band 24-36 m); the TC1 error is
            // 2 m except 40-56 s, where it is `error_peak` (the slave is beside its
            // place: right distance, wrong bearing).
            samples: (0..100)
                .map(|i| StatusSample {
                    t: f64::from(i),
                    progress: f64::from(i),
                    distance_to_master: 30.0,
                    desired_distance: 30.0,
                    epsilon: 6.0,
                    error: if (40..56).contains(&i) {
                        error_peak
                    } else {
                        2.0
                    },
                })
                .collect(),
        }],
        ..RunData::default()
    }
}

fn svg(d: &RunData) -> String {
    // render_all registers the bundled font, then writes every figure.
    let dir = tempfile::tempdir().unwrap();
    imc_ros2::plot::render_all(d, dir.path()).unwrap();
    std::fs::read_to_string(dir.path().join("distance_to_master.svg")).unwrap()
}

#[test]
fn a_violation_inside_the_distance_band_is_shown() {
    let bad = svg(&data(8.0));
    assert!(
        bad.contains("TC1 violated (error &gt; epsilon)")
            || bad.contains("TC1 violated (error > epsilon)"),
        "no violation legend"
    );
    assert!(bad.contains("TC1 error / epsilon"), "no error panel");
    let ok = svg(&data(5.0));
    assert!(
        !ok.contains("TC1 violated"),
        "a violation drawn where TC1 holds"
    );
    assert!(ok.contains("TC1 error / epsilon"));
    // Files without the error (older summaries) still draw, with a note.
    let mut old = data(8.0);
    for s in &mut old.members[0].samples {
        s.error = f64::NAN;
    }
    let o = svg(&old);
    assert!(o.contains("no TC1 error in this run"));
    assert!(!o.contains("TC1 violated"));
}

#[test]
fn the_png_renders() {
    let dir = tempfile::tempdir().unwrap();
    let files = imc_ros2::plot::render_all(&data(8.0), dir.path()).unwrap();
    let png = files
        .iter()
        .find(|f| f.ends_with("distance_to_master.png"))
        .unwrap();
    assert!(std::fs::metadata(png).unwrap().len() > 10_000);
    if let Ok(keep) = std::env::var("KEEP_PNG") {
        std::fs::copy(png, keep).unwrap();
    }
}
