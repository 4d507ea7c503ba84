//! One controller tick (steady state: a team in formation, nothing to do but the
//! checks; TC2 is pairwise) for 3, 10, 50 and 100 vehicles.
// criterion_group! generates undocumented items.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, black_box, criterion_group, criterion_main};
use imc_ros2_dev::harness::team::{feed_formation, started_grid};

fn tick(c: &mut Criterion) {
    let mut g = c.benchmark_group("formation_tick");
    for n in [3usize, 10, 50, 100] {
        let (mut ctl, starts) = started_grid(n);
        let mut now = 0.0;
        feed_formation(&mut ctl, &starts, 50.0, now);
        ctl.tick(now);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                now += 0.2;
                ctl.tick(black_box(now));
            })
        });
        // The team stayed in steady state: no command was produced.
        assert!(ctl.poll_command().is_none(), "steady state broken for {n}");
    }
    g.finish();
    let mut g = c.benchmark_group("formation_observe_and_tick");
    for n in [10usize, 100] {
        let (mut ctl, starts) = started_grid(n);
        let mut now = 0.0;
        let mut s = 50.0;
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                now += 0.2;
                s += 0.2;
                feed_formation(&mut ctl, &starts, s, now);
                ctl.tick(black_box(now));
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1))
        .sample_size(20);
    targets = tick
}
criterion_main!(benches);
