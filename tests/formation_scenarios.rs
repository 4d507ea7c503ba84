//! Scenario runs on the simulator's LAUVs (virtual clock): each asserts which
//! strategy fires, who waits, for how long, who resumes and who is left behind.
#![allow(clippy::unwrap_used)]

use imc_ros2::formation::controller::{AbortReason, EventKind, Fault, Phase, Strategy};
use imc_ros2::formation::request::{CommandKind, PlanOp};
use imc_ros2_dev::harness::{Run, Variant, run, scenarios};

fn strategies(r: &Run) -> Vec<(f64, Strategy, usize, usize)> {
    r.events_where(|k| matches!(k, EventKind::Strategy { .. }))
        .into_iter()
        .map(|(t, k)| match k {
            EventKind::Strategy {
                strategy,
                waiting,
                for_member,
            } => (t, strategy, waiting, for_member),
            _ => unreachable!(),
        })
        .collect()
}

fn resumed(r: &Run, member: usize) -> Vec<(f64, f64)> {
    r.events_where(|k| matches!(k, EventKind::Resumed { member: m, .. } if *m == member))
        .into_iter()
        .map(|(t, k)| match k {
            EventKind::Resumed { waited, .. } => (t, waited),
            _ => unreachable!(),
        })
        .collect()
}

fn first_violation(r: &Run, slave: usize) -> f64 {
    r.events_where(|k| matches!(k, EventKind::Tc1Violated { slave: s, .. } if *s == slave))[0].0
}

#[test]
fn slave_b_falls_behind_master_and_a_wait_30_s_b_is_left_behind() {
    let r = run(&scenarios::slave_b_falls_behind(), Variant::Hysteresis).unwrap();
    let v = first_violation(&r, 2);
    assert!(
        v > 14.0 && v < 30.0,
        "violation {v} s after B stopped at 14 s"
    );
    let s = strategies(&r);
    assert_eq!(
        s.iter().map(|x| (x.1, x.2, x.3)).collect::<Vec<_>>(),
        vec![(Strategy::Cs1, 0, 2), (Strategy::Cs5, 1, 2)]
    );
    assert_eq!(
        r.events_where(|k| *k == EventKind::MasterWaitTimeout { slave: 2 })
            .len(),
        1
    );
    assert_eq!(
        r.events_where(|k| *k == EventKind::Lagging { slave: 2 })
            .len(),
        1
    );
    for m in [0, 1] {
        let w = resumed(&r, m);
        assert_eq!(w.len(), 1, "member {m} resumes once");
        assert!((w[0].1 - 30.0).abs() < 0.3, "member {m} waited {}", w[0].1);
    }
    assert!(
        resumed(&r, 2).is_empty(),
        "B was never stopped by the controller"
    );
    assert!(r.metrics.completed, "B restarts at 74 s and finishes late");
}

#[test]
fn master_falls_behind_cs2_the_slave_waits_until_the_bound_holds() {
    let r = run(&scenarios::master_falls_behind(), Variant::Hysteresis).unwrap();
    let v = first_violation(&r, 1);
    assert!(v > 2.0 && v < 20.0, "{v}");
    let s = strategies(&r);
    assert_eq!(
        s.iter().map(|x| (x.1, x.2)).collect::<Vec<_>>(),
        vec![(Strategy::Cs2, 1)]
    );
    let w = resumed(&r, 1);
    assert_eq!(w.len(), 1);
    assert!(
        w[0].0 > 20.0,
        "resumes after the master restarted at 20 s: {}",
        w[0].0
    );
    assert!(r.metrics.completed);
    assert!(r.metrics.max_error < 2.0);
}

#[test]
fn slave_catches_up_cs3_the_slave_waits_then_resumes() {
    let r = run(&scenarios::slave_catches_up(), Variant::Hysteresis).unwrap();
    let v = first_violation(&r, 1);
    assert!(v > 17.0 && v < 35.0, "{v}");
    let s = strategies(&r);
    assert_eq!((s[0].1, s[0].2), (Strategy::Cs3, 1));
    assert!(
        resumed(&r, 1)[0].0 > 45.0,
        "after the master restarted at 45 s"
    );
    assert!(r.metrics.completed);
}

#[test]
fn master_catches_up_cs3_then_cs4_early_then_the_formation_holds() {
    let r = run(&scenarios::master_catches_up(), Variant::Hysteresis).unwrap();
    let s = strategies(&r);
    assert!(s.len() >= 2, "{s:?}");
    assert_eq!((s[0].1, s[0].2), (Strategy::Cs3, 1), "{s:?}");
    assert!(s.iter().any(|x| x.1 == Strategy::Cs4 && x.2 == 0), "{s:?}");
    assert!(s.iter().all(|x| x.0 < 30.0), "strategies only early: {s:?}");
    let late = r.events_where(|k| matches!(k, EventKind::Tc1Violated { .. }));
    assert!(
        late.iter().all(|(t, _)| *t < 60.0),
        "formation holds after 60 s: {late:?}"
    );
    assert!(r.metrics.completed);
}

#[test]
fn unsuccessful_mission_slaves_wait_again_when_the_master_falls_behind_again() {
    for variant in [Variant::ThesisRules, Variant::Hysteresis] {
        let r = run(&scenarios::unsuccessful_mission(), variant).unwrap();
        let s = strategies(&r);
        for slave in [1, 2] {
            let waits: Vec<_> = s
                .iter()
                .filter(|x| x.2 == slave && matches!(x.1, Strategy::Cs2 | Strategy::Cs3))
                .collect();
            assert!(
                waits.iter().any(|x| x.0 > 10.0 && x.0 < 45.0),
                "{variant:?} first stop, slave {slave}: {s:?}"
            );
            assert!(
                waits.iter().any(|x| x.0 > 90.0 && x.0 < 115.0),
                "{variant:?} second stop, slave {slave}: {s:?}"
            );
        }
        assert!(r.metrics.completed);
    }
}

#[test]
fn tc2_near_collision_b_yields_a_holds_and_they_stay_apart() {
    let r = run(&scenarios::tc2_near_collision(), Variant::Hysteresis).unwrap();
    let tc2 = r.events_where(|k| matches!(k, EventKind::Tc2Violated { .. }));
    assert!(!tc2.is_empty());
    assert!(
        tc2.iter().all(|(_, k)| matches!(
            k,
            EventKind::Tc2Violated {
                holder: 1,
                yielder: 2,
                ..
            }
        )),
        "{tc2:?}"
    );
    assert!(tc2[0].0 > 30.0, "only after the current started");
    let retreats: Vec<_> = r
        .commands
        .iter()
        .filter(|(_, c)| c.kind == CommandKind::Retreat)
        .collect();
    assert!(retreats.iter().all(|(_, c)| c.member == 2));
    assert!(
        !r.events_where(|k| matches!(
            k,
            EventKind::Tc2Cleared {
                holder: 1,
                yielder: 2
            }
        ))
        .is_empty()
    );
    let d_min = scenarios::tc2_near_collision().mission.constraints.d_min;
    assert!(
        r.metrics.min_separation >= d_min,
        "d_min held: {}",
        r.metrics.min_separation
    );
    assert!(r.metrics.completed);
}

#[test]
fn tc2_with_prediction_acts_before_d_min_is_reached() {
    let r = run(&scenarios::tc2_predicted(), Variant::Hysteresis).unwrap();
    let predicted = r.events_where(|k| {
        matches!(
            k,
            EventKind::Tc2Violated {
                predicted: true,
                ..
            }
        )
    });
    assert!(!predicted.is_empty());
    let d_min = scenarios::tc2_predicted().mission.constraints.d_min;
    assert!(
        r.metrics.min_separation > d_min,
        "{}",
        r.metrics.min_separation
    );
    let plain = run(&scenarios::tc2_near_collision(), Variant::Hysteresis).unwrap();
    assert!(r.metrics.min_separation > plain.metrics.min_separation);
}

#[test]
fn master_error_aborts_and_stops_everyone() {
    let r = run(&scenarios::master_error(), Variant::Hysteresis).unwrap();
    assert_eq!(r.phase, Phase::Aborted);
    let ab = r.events_where(|k| {
        *k == EventKind::Aborted {
            reason: AbortReason::Master(Fault::VehicleError),
        } || *k
            == EventKind::Aborted {
                reason: AbortReason::Master(Fault::CommandFailed),
            }
    });
    assert_eq!(ab.len(), 1);
    assert!(ab[0].0 >= 30.0 && ab[0].0 < 31.5, "{}", ab[0].0);
    let s0 = r.start_time.unwrap();
    let stops: Vec<usize> = r
        .commands
        .iter()
        .filter(|(t, c)| *t - s0 >= 30.0 && c.op == PlanOp::Stop)
        .map(|(_, c)| c.member)
        .collect();
    assert_eq!(stops, vec![0, 1, 2]);
    assert!(!r.metrics.completed);
}

#[test]
fn slave_error_takes_it_out_the_mission_completes() {
    let r = run(&scenarios::slave_error(), Variant::Hysteresis).unwrap();
    let f = r.events_where(|k| matches!(k, EventKind::MemberFault { member: 2, .. }));
    assert_eq!(f.len(), 1);
    assert!(f[0].0 >= 30.0 && f[0].0 < 31.5);
    assert!(
        r.commands
            .iter()
            .any(|(_, c)| c.member == 2 && c.kind == CommandKind::SafeStop)
    );
    assert!(r.metrics.completed);
    let finished: Vec<_> = r.events_where(|k| matches!(k, EventKind::Finished { .. }));
    assert_eq!(finished.len(), 2);
}

#[test]
fn master_link_loss_aborts_after_the_timeout_a_blip_is_tolerated() {
    let r = run(&scenarios::master_link_loss(), Variant::Hysteresis).unwrap();
    assert!(
        r.events_where(|k| matches!(k, EventKind::MemberFault { member: 1, .. }))
            .is_empty()
    );
    assert_eq!(
        r.events_where(|k| *k
            == EventKind::Link {
                member: 1,
                up: false
            })
        .len(),
        1
    );
    let ab = r.events_where(|k| {
        *k == EventKind::Aborted {
            reason: AbortReason::Master(Fault::LinkLost),
        }
    });
    assert_eq!(ab.len(), 1);
    assert!(ab[0].0 > 40.0 && ab[0].0 < 41.0, "{}", ab[0].0);
}

#[test]
fn detach_mid_mission_nobody_waits_for_the_detached_member() {
    let r = run(&scenarios::detach_mid_mission(), Variant::Hysteresis).unwrap();
    assert_eq!(
        r.events_where(|k| *k == EventKind::Detached { member: 2 })
            .len(),
        1
    );
    assert!(strategies(&r).iter().all(|x| x.3 != 2 && x.2 != 2));
    assert!(r.metrics.completed, "completes without B, which is stopped");
}

#[test]
fn lossy_network_same_strategy_and_completion() {
    let r = run(&scenarios::lossy_network(), Variant::Hysteresis).unwrap();
    let s = strategies(&r);
    assert_eq!((s[0].1, s[0].2), (Strategy::Cs2, 1));
    assert!(r.metrics.completed);
}

#[test]
fn ten_vehicles_master_waits_once_for_the_stopped_slave_others_wait_with_it() {
    let r = run(&scenarios::ten_vehicles(), Variant::Hysteresis).unwrap();
    let s = strategies(&r);
    let cs1: Vec<_> = s
        .iter()
        .filter(|x| matches!(x.1, Strategy::Cs1 | Strategy::Cs4))
        .collect();
    assert_eq!(cs1.len(), 1);
    assert_eq!((cs1[0].2, cs1[0].3), (0, 7));
    let cs5: Vec<_> = s.iter().filter(|x| x.1 == Strategy::Cs5).collect();
    assert_eq!(cs5.len(), 8, "every other slave waits with the master");
    let w = resumed(&r, 0);
    assert!(
        w[0].1 < 30.0,
        "the slave came back before the 30 s limit: {}",
        w[0].1
    );
    assert!(
        r.events_where(|k| matches!(k, EventKind::Lagging { .. }))
            .is_empty()
    );
    assert!(r.metrics.completed);
}

#[test]
fn hysteresis_unglues_the_formation_compared_with_the_seed() {
    // The thesis observed the distance glued to the violated bound after a
    // recovery; with resume_fraction 0.5 it is not.
    let sc = scenarios::slave_catches_up();
    let thesis = run(&sc, Variant::ThesisRules).unwrap();
    let hysteresis = run(&sc, Variant::Hysteresis).unwrap();
    assert!(
        hysteresis.metrics.time_out < thesis.metrics.time_out / 2.0,
        "{} vs {}",
        hysteresis.metrics.time_out,
        thesis.metrics.time_out
    );
    assert!(hysteresis.metrics.mean_error < thesis.metrics.mean_error);
}

#[test]
fn runs_are_deterministic() {
    for sc in scenarios::all() {
        for v in Variant::ALL {
            let a = run(&sc, v).unwrap();
            let b = run(&sc, v).unwrap();
            assert_eq!(a, b, "{} {:?}", sc.name, v);
        }
    }
}

#[test]
fn the_comparison_table_is_deterministic_and_covers_every_variant() {
    let sc = [
        scenarios::master_falls_behind(),
        scenarios::slave_catches_up(),
    ];
    let a = imc_ros2_dev::harness::report::comparison_table(&sc).unwrap();
    let b = imc_ros2_dev::harness::report::comparison_table(&sc).unwrap();
    assert_eq!(a, b);
    for label in ["thesis-rules", "hysteresis", "speed-sync"] {
        assert_eq!(a.matches(&format!("| {label} |")).count(), 2, "{a}");
    }
}
