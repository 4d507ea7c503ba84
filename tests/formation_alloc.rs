//! The steady-state observe + tick loop allocates nothing (buffers are reused).
//! One test per binary: dhat allows one profiler per process.
#![allow(clippy::unwrap_used)]

use imc_ros2_dev::harness::team::{feed_formation, started_grid};

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

#[test]
fn steady_state_observe_and_tick_allocate_nothing() {
    let _profiler = dhat::Profiler::builder().testing().build();
    for n in [3, 10, 100] {
        let (mut c, starts) = started_grid(n);
        let mut now = 0.0;
        for k in 0..5 {
            now += 0.2;
            feed_formation(&mut c, &starts, 50.0 + k as f64 * 0.2, now);
            c.tick(now);
        }
        let before = dhat::HeapStats::get().total_blocks;
        for k in 0..100 {
            now += 0.2;
            feed_formation(&mut c, &starts, 51.0 + k as f64 * 0.2, now);
            c.tick(now);
        }
        let after = dhat::HeapStats::get().total_blocks;
        assert_eq!(
            after - before,
            0,
            "{n} vehicles: {} allocations",
            after - before
        );
        assert!(c.poll_command().is_none(), "still steady state");
        assert!(c.status().members.iter().all(|m| m.active));
        // The check can fail: a fresh controller allocates.
        let b0 = dhat::HeapStats::get().total_blocks;
        let _ = started_grid(n);
        assert!(dhat::HeapStats::get().total_blocks > b0);
    }
}
