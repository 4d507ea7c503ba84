//! Issue 12 item 4: TC1 violated/restored at the bound is debounced (hysteresis on
//! the violation itself): an error hovering at epsilon is one violation, one event.
#![allow(clippy::unwrap_used)]

mod formation_common;
use formation_common::*;

use imc_ros2::formation::controller::EventKind;

/// Slave A error alternating 7.6 m / 7.4 m (epsilon 7.5 m) every tick for 10 s,
/// then 6.0 m: (violations, restorations) events.
fn hover(restore_fraction: f64) -> (usize, usize) {
    let mut m = load("master_falls_behind.yaml"); // A (50, 0), epsilon 15 % = 7.5 m
    m.constraints.restore_fraction = restore_fraction;
    let mut r = Rig::started(m);
    for k in 0..50 {
        let s = 20.0 + 0.2 * f64::from(k);
        let right = if k % 2 == 0 { 7.6 } else { 7.4 };
        let (mp, a) = (r.on_path(0, s, 0.0), r.on_path(1, s, right));
        r.step(0.2, &[Some(mp), Some(a)]);
    }
    let s = 30.0;
    let (mp, a) = (r.on_path(0, s, 0.0), r.on_path(1, s, 6.0));
    r.step(0.2, &[Some(mp), Some(a)]);
    (
        r.count(|k| matches!(k, EventKind::Tc1Violated { .. })),
        r.count(|k| matches!(k, EventKind::Tc1Restored { .. })),
    )
}

#[test]
fn an_error_hovering_at_the_bound_is_one_violation() {
    assert_eq!(hover(0.9), (1, 1), "debounced (default)");
}

#[test]
fn the_seed_setting_chatters_as_the_thesis_did() {
    let (v, r) = hover(1.0);
    assert_eq!(v, 25, "a violation every other tick without the debounce");
    assert_eq!(r, 25);
}

#[test]
fn the_default_and_the_example_file_debounce() {
    let m = load("example.yaml");
    assert_eq!(m.constraints.restore_fraction, 0.9);
    let mut bad = m.clone();
    bad.constraints.restore_fraction = 1.5;
    assert!(bad.validate().is_err());
    bad.constraints.restore_fraction = 0.0;
    assert!(bad.validate().is_err());
}
