//! Shared by the bag tests: running tests/python/check_bag.py.
#![allow(clippy::unwrap_used, dead_code)]

use std::path::{Path, PathBuf};

/// A Python with `rosbags` and `mcap_ros2`: `$IMC_BAG_PYTHON`, else the
/// repository's `.venv-bag/` or `.venv-ros/` if they have both packages.
pub fn bag_python() -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let candidates: Vec<PathBuf> = std::env::var_os("IMC_BAG_PYTHON")
        .map(Into::into)
        .into_iter()
        .chain([
            root.join(".venv-bag/bin/python"),
            root.join(".venv-ros/bin/python"),
        ])
        .collect();
    candidates.into_iter().find(|p| {
        std::process::Command::new(p)
            .args(["-c", "import rosbags, mcap_ros2"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// Runs check_bag.py on `bag`; returns its stdout, or None (with the reason
/// printed) when no suitable Python is available.
pub fn python_check(bag: &Path) -> Option<String> {
    let Some(python) = bag_python() else {
        // CI installs the readers (.ci/run): there a missing Python fails the test.
        imc_ros2_dev::ci::skip_or_fail(
            "the Python readers: no Python with rosbags and mcap-ros2-support \
             (set IMC_BAG_PYTHON, or: python3 -m venv .venv-bag && \
             .venv-bag/bin/pip install rosbags mcap-ros2-support)",
        );
        return None;
    };
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/check_bag.py");
    let out = std::process::Command::new(&python)
        .arg(&script)
        .arg(bag)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "check_bag.py failed:\n{stdout}\n{stderr}"
    );
    Some(stdout)
}
