//! Issue 17: TC2 holds d_min in every method, wins over TC1 and speed
//! synchronisation, and one conflict is a bounded number of events. Virtual-time
//! harness on the simulator's LAUVs; deterministic.
#![allow(clippy::unwrap_used)]

use imc_ros2::formation::controller::EventKind;
use imc_ros2_dev::harness::{Run, Scenario, Variant, field, quality, run, scenarios};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};

/// One avoidance episode: (start, end, holder, yielder), times after START.
fn episodes(r: &Run) -> Vec<(f64, f64, usize, usize)> {
    let mut out = Vec::new();
    let mut open: Vec<(f64, usize, usize)> = Vec::new();
    for (t, k) in r.events_where(|_| true) {
        match k {
            EventKind::Tc2Violated {
                holder, yielder, ..
            } => open.push((t, holder, yielder)),
            EventKind::Tc2Cleared { holder, yielder } => {
                if let Some(i) = open.iter().position(|o| o.1 == holder && o.2 == yielder) {
                    let (s, h, y) = open.remove(i);
                    out.push((s, t, h, y));
                }
            }
            _ => {}
        }
    }
    let end = r.metrics.mission_time;
    out.extend(open.into_iter().map(|(s, h, y)| (s, end, h, y)));
    out
}

fn check_d_min(sc: &Scenario, v: Variant) -> Result<Run, String> {
    let r = run(sc, v).map_err(|e| e.to_string())?;
    let d_min = sc.mission.constraints.d_min;
    if r.metrics.min_separation < d_min {
        return Err(format!(
            "{} {}: min separation {:.2} m < d_min {d_min} m (pair {:?})",
            sc.name,
            v.label(),
            r.metrics.min_separation,
            r.metrics.min_separation_at
        ));
    }
    Ok(r)
}

#[test]
fn every_method_keeps_d_min_in_every_tc2_scenario() {
    for sc in scenarios::tc2_all() {
        for v in Variant::ALL {
            let r = check_d_min(&sc, v).unwrap();
            assert!(r.metrics.completed, "{} {}", sc.name, v.label());
        }
    }
}

#[test]
fn speed_sync_keeps_d_min_in_tc2_near_collision() {
    // The case of the issue (3.6 m with d_min 5 m before the fix).
    check_d_min(&scenarios::tc2_near_collision(), Variant::SpeedSync).unwrap();
    check_d_min(&scenarios::tc2_predicted(), Variant::SpeedSync).unwrap();
}

#[test]
fn one_conflict_is_at_most_four_events_and_no_tc1_fight() {
    for sc in scenarios::tc2_all() {
        for v in Variant::ALL {
            let r = run(&sc, v).unwrap();
            let eps = episodes(&r);
            // Few episodes for one 90 s current (before the fix: up to 51), and no
            // flip-flop: a released pair is not back in conflict within 20 s (the
            // current can push the yielder back in once it is on its path again).
            assert!(eps.len() <= 3, "{} {}: {eps:?}", sc.name, v.label());
            for w in eps.windows(2) {
                assert!(
                    w[1].0 - w[0].1 >= 20.0,
                    "{} {}: {eps:?}",
                    sc.name,
                    v.label()
                );
            }
            for &(s, e, h, y) in &eps {
                let pair = |m: usize| m == h || m == y;
                // Strategy and TC2 events of the pair from the conflict to 10 s
                // after its release.
                let n = r
                    .events_where(|k| match k {
                        EventKind::Strategy {
                            waiting,
                            for_member,
                            ..
                        } => pair(*waiting) || pair(*for_member),
                        EventKind::Tc2Violated {
                            holder, yielder, ..
                        } => pair(*holder) || pair(*yielder),
                        _ => false,
                    })
                    .into_iter()
                    .filter(|(t, _)| *t >= s && *t < e + 10.0)
                    .count();
                // One violation and TC1's recovery once released (the thesis rules
                // answer a yielder left behind by a long escape with CS1 and CS5 at
                // once, then CS2).
                assert!(n <= 4, "{} {}: {n} events in {s}-{e}", sc.name, v.label());
                // While in avoidance, neither vehicle is the subject of a TC1
                // strategy nor triggers one.
                let fights = r.events_where(|k| {
                    matches!(k, EventKind::Strategy { waiting, for_member, .. }
                        if pair(*waiting) || pair(*for_member))
                });
                assert!(
                    fights.iter().all(|(t, _)| *t < s || *t >= e),
                    "{} {}: strategy during avoidance {s}-{e}: {fights:?}",
                    sc.name,
                    v.label()
                );
            }
        }
    }
}

#[test]
fn every_method_keeps_d_min_with_realistic_vehicles() {
    // The TC2 scenarios with every member in lauv_sim's realistic preset (seeded speed
    // bias and fluctuation, slow start, a shared current): 3 seeds per method.
    for case in field::tc2_cases() {
        let d_min = case.scenario.mission.constraints.d_min;
        for v in Variant::ALL {
            let row = quality::run_case(&case, v, 3).unwrap();
            for (seed, m) in row.runs.iter().enumerate() {
                assert!(
                    m.min_separation >= d_min,
                    "{} {v:?} seed {}: {:.2} m < d_min {d_min} m",
                    case.scenario.name,
                    seed + 1,
                    m.min_separation
                );
            }
        }
    }
}

#[test]
fn a_vehicle_setup_is_applied_to_every_vehicle() {
    use imc_ros2_dev::harness::VehicleSetup;
    use std::sync::{Arc, Mutex};
    let seen = Arc::new(Mutex::new(Vec::new()));
    let log = seen.clone();
    let sc = scenarios::tc2_near_collision().with_setup(VehicleSetup::new(move |i, seed, cfg| {
        log.lock().unwrap().push((i, seed));
        // A slow, wide-turning vehicle B.
        if i == 2 {
            cfg.model.speed_time_constant_s = 6.0;
            cfg.model.min_turn_radius_m = 20.0;
        }
    }));
    let r = check_d_min(&sc, Variant::Hysteresis).unwrap();
    let plain = run(&scenarios::tc2_near_collision(), Variant::Hysteresis).unwrap();
    assert_eq!(*seen.lock().unwrap(), vec![(0, 1), (1, 1), (2, 1)]);
    assert_ne!(r.metrics, plain.metrics, "the set-up changed the run");
}

#[test]
fn speed_sync_sends_no_plan_to_a_yielder_during_its_avoidance() {
    for sc in scenarios::tc2_all() {
        let r = run(&sc, Variant::SpeedSync).unwrap();
        let s0 = r.start_time.unwrap();
        for (s, e, _, y) in episodes(&r) {
            let undo: Vec<_> = r
                .commands
                .iter()
                .filter(|(t, c)| {
                    let t = *t - s0;
                    c.member == y
                        && t > s
                        && t < e
                        && c.kind != imc_ros2::formation::request::CommandKind::Retreat
                })
                .collect();
            assert!(undo.is_empty(), "{}: {undo:?}", sc.name);
        }
    }
}

/// Offsets, cross current and its timing from one seed: A east of the master
/// line, B west of it (4-20 m each, 20 m behind), a 0.2-1.0 m/s current on B
/// towards A for 20-120 s. The guarantee's limit: currents up to the plan speed
/// (1 m/s); past it (1.15 m/s and more) a pair was seen within d_min.
fn random_case(seed: u64) -> (Scenario, String) {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    let a: f64 = rng.gen_range(4.0..20.0);
    let b: f64 = -rng.gen_range(4.0..20.0);
    let current: f64 = rng.gen_range(0.2..1.0);
    let at: f64 = rng.gen_range(10.0..80.0);
    let duration: f64 = rng.gen_range(20.0..120.0);
    (
        scenarios::tc2_cross_current(a, b, current, at, duration),
        format!(
            "seed {seed}: A east {a:.1} m, B east {b:.1} m, current {current:.2} m/s at {at:.0} s for {duration:.0} s"
        ),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn no_cross_current_and_offsets_break_d_min(seed in any::<u64>()) {
        let (sc, what) = random_case(seed);
        for v in Variant::ALL {
            if let Err(e) = check_d_min(&sc, v) {
                panic!("{what}: {e}");
            }
        }
    }
}
