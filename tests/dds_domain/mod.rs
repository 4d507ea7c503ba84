//! DDS domain ids for tests that no other test can share, in this checkout or any other.
//!
//! A test takes a [`lease`]: the first domain in [`RANGE`] whose lock file
//! (`$TMPDIR/imc_ros2-dds-domains/<id>.lock`) this process could lock exclusively. The lock
//! is an OS file lock, so it is released when the process ends however it ends, and two
//! `cargo test` runs of two checkouts at once (or two test binaries, or two threads) never
//! meet on one domain. The rclpy suite (`launch_scripts/test_rclpy.sh`) takes its domain
//! from the same folder with `flock`, so it cannot meet a Rust test either.

#![allow(dead_code)]

use std::fs::{File, OpenOptions};
use std::path::PathBuf;
use std::sync::Mutex;

/// The domains Rust tests lease (the rclpy suite leases from the same pool, the demo picks at random
/// above 20 unless told).
pub const RANGE: std::ops::RangeInclusive<u16> = 1..=99;

/// Locks held by this process: a leased domain stays leased until the process exits
/// (a test binary leases a handful).
static HELD: Mutex<Vec<File>> = Mutex::new(Vec::new());

fn lock_dir() -> PathBuf {
    let dir = std::env::temp_dir().join("imc_ros2-dds-domains");
    std::fs::create_dir_all(&dir).expect("cannot create the DDS domain lock folder");
    dir
}

/// A DDS domain id that no other process (and no other lease of this one) holds.
///
/// Panics (failing the test, with the reason) when every domain of [`RANGE`] is taken.
pub fn lease() -> u16 {
    let dir = lock_dir();
    let mut held = HELD.lock().unwrap_or_else(|e| e.into_inner());
    // Start at a per-process offset so that parallel processes rarely try the same file.
    let span = RANGE.end() - RANGE.start() + 1;
    let offset = (std::process::id() % u32::from(span)) as u16;
    for k in 0..span {
        let id = RANGE.start() + (offset + k) % span;
        let path = dir.join(format!("{id}.lock"));
        let Ok(file) = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
        else {
            continue;
        };
        if file.try_lock().is_ok() {
            held.push(file);
            return id;
        }
    }
    panic!(
        "every DDS test domain {RANGE:?} is locked by other processes (lock files in {})",
        dir.display()
    );
}
