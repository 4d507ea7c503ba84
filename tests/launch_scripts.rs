//! launch_scripts/: the sim and bridge team files describe the same vehicles,
//! the scripts pass bash -n (and shellcheck when installed), the ROS 2 launch
//! file compiles, soak.sh explains itself and refuses bad arguments, and
//! sim_team.sh starts a team (on free loopback ports) whose bridges connect,
//! then stops it cleanly on Ctrl-C (SIGINT).

#![allow(clippy::unwrap_used)]

mod dds_domain;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use imc_ros2::link::LinkUrl;
use imc_ros2::ros::bridge::BridgeFile;
use imc_ros2::sim::config::TeamConfig;
use imc_ros2_dev::ci::skip_or_fail;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn team_and_vehicles_files_describe_the_same_vehicles() {
    let team = TeamConfig::load(&root().join("config/team.yaml")).unwrap();
    let text = std::fs::read_to_string(root().join("config/vehicles.yaml")).unwrap();
    let bridges = BridgeFile::from_yaml(&text)
        .unwrap()
        .node_settings()
        .unwrap();
    assert_eq!(team.vehicles.len(), bridges.len());
    for (sim, bridge) in team.vehicles.iter().zip(&bridges) {
        // lauv-1 (IMC system name) is /lauv_1 in ROS.
        assert_eq!(sim.name.replace('-', "_"), bridge.name);
        assert_eq!(
            bridge.link.vehicle_imc_id,
            Some(sim.imc_id),
            "{}",
            bridge.name
        );
        match &bridge.link.url {
            LinkUrl::Tcp { host, port } => {
                assert_eq!((host.as_str(), *port), ("127.0.0.1", sim.tcp_port));
            }
            other => panic!("{}: expected the sim's TCP port, got {other}", bridge.name),
        }
        assert_eq!(sim.bind.to_string(), "127.0.0.1");
    }
    let mut own: Vec<u16> = bridges.iter().map(|b| b.link.own_imc_id).collect();
    own.sort_unstable();
    own.dedup();
    assert_eq!(
        own.len(),
        bridges.len(),
        "one bridge IMC address per vehicle"
    );
}

fn scripts() -> Vec<PathBuf> {
    [
        "sim_team.sh",
        "real_team.sh",
        "hosts.sh",
        "faults.sh",
        "demo.sh",
        "demo_check.sh",
        "soak.sh",
        "colcon_check.sh",
        "secure_team.sh",
        "test_rclpy.sh",
        // Sourced by faults.sh, hosts.sh and secure_team.sh, checked on its own too.
        "lib/team.sh",
        // Sourced by demo.sh, faults.sh, secure_team.sh, soak.sh and test_rclpy.sh.
        "lib/dds_domain.sh",
    ]
    .iter()
    .map(|s| root().join("launch_scripts").join(s))
    .collect()
}

#[test]
fn shell_scripts_pass_bash_n_and_shellcheck() {
    for s in scripts() {
        let o = Command::new("bash").arg("-n").arg(&s).output().unwrap();
        assert!(
            o.status.success(),
            "{}: {}",
            s.display(),
            String::from_utf8_lossy(&o.stderr)
        );
    }
    match Command::new("shellcheck").args(scripts()).output() {
        Ok(o) => assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout)),
        Err(_) => skip_or_fail("shellcheck: not installed (apt-get install shellcheck)"),
    }
}

#[test]
fn the_ros2_launch_file_is_valid_python() {
    let tmp = tempfile::tempdir().unwrap();
    // py_compile writes into the cache prefix, never into the repository.
    let o = match Command::new("python3")
        .env("PYTHONPYCACHEPREFIX", tmp.path())
        .args(["-m", "py_compile"])
        .arg(root().join("launch_scripts/team.launch.py"))
        .output()
    {
        Ok(o) => o,
        Err(_) => return skip_or_fail("python3: not installed"),
    };
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A fake rclpy-suite module (no rclpy needed) that counts its runs in $FAKE_DIR: its
/// first `setup_fails` set-ups and first `test_fails` runs of `test_it` fail.
fn fake_module(dir: &Path, name: &str, setup_fails: u32, test_fails: u32) {
    let text = format!(
        r#"import os
def _count(what):
    path = os.path.join(os.environ["FAKE_DIR"], "{name}." + what)
    n = int(open(path).read()) if os.path.exists(path) else 0
    open(path, "w").write(str(n + 1))
    return n
def setup_module():
    assert _count("setup") >= {setup_fails}, "set-up fails"
def test_it():
    assert _count("test") >= {test_fails}, "test fails"
def test_fine():
    pass
"#
    );
    std::fs::write(dir.join(format!("{name}.py")), text).unwrap();
}

/// Runs tests/python/run.py on the fake `module`: (success, stdout).
fn run_suite(dir: &Path, module: &str) -> Option<(bool, String)> {
    let o = Command::new("python3")
        .arg(root().join("tests/python/run.py"))
        .arg(module)
        .env("PYTHONPATH", dir)
        .env("FAKE_DIR", dir)
        .env("PYTHONPYCACHEPREFIX", dir.join("pycache"))
        .env("TMPDIR", dir)
        .output()
        .ok()?;
    Some((
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
    ))
}

#[test]
fn the_rclpy_runner_reruns_a_failed_module_once_and_fails_what_fails_twice() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    fake_module(dir, "fake_flaky", 0, 1);
    fake_module(dir, "fake_broken", 0, 2);
    fake_module(dir, "fake_setup", 2, 0);
    let Some((ok, out)) = run_suite(dir, "fake_flaky") else {
        return skip_or_fail("python3: not installed");
    };
    // One failed attempt, then a whole fresh run that passes: the suite passes, and
    // says so.
    assert!(ok, "{out}");
    assert!(out.contains("FAIL fake_flaky.test_it"), "{out}");
    assert!(
        out.contains("rerun: fake_flaky (attempt 1 failed: fake_flaky.test_it)"),
        "{out}"
    );
    assert!(out.ends_with("2 passed, 0 failed\n"), "{out}");
    // A test that fails twice fails the suite.
    let (ok, out) = run_suite(dir, "fake_broken").unwrap();
    assert!(!ok, "{out}");
    assert!(out.contains("rerun 1 of 1"), "{out}");
    assert!(out.ends_with("1 passed, 1 failed\n"), "{out}");
    let runs = std::fs::read_to_string(dir.join("fake_broken.test")).unwrap();
    assert_eq!(runs, "2", "the broken test ran once and was rerun once");
    // A set-up that fails is started again, and the tests then run once.
    let (ok, out) = run_suite(dir, "fake_setup").unwrap();
    assert!(ok, "{out}");
    assert!(out.contains("set-up failed (attempt 2 of 4)"), "{out}");
    assert!(!out.contains("rerun:"), "{out}");
}

#[test]
fn soak_sh_explains_its_usage_and_refuses_bad_arguments() {
    let script = root().join("launch_scripts/soak.sh");
    let o = Command::new(&script).arg("--help").output().unwrap();
    assert!(o.status.success(), "{o:?}");
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(
        help.contains("--vehicles") && help.contains("--duration"),
        "{help}"
    );
    // Refused before anything is built or started.
    for bad in [
        &["--vehicles", "1"][..],
        &["--vehicles", "3 x"],
        &["--duration", "soon"],
        &["--bogus"],
    ] {
        let o = Command::new(&script).args(bad).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {o:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("soak.sh:"),
            "{bad:?}"
        );
    }
}

#[test]
fn real_team_sh_without_a_file_explains_its_usage() {
    let o = Command::new(root().join("launch_scripts/real_team.sh"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stdout).contains("real_team.sh config/vehicles.yaml"));
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// An ESTABLISHED TCP connection to 127.0.0.1:`port` exists (Linux /proc/net/tcp).
fn established_to(port: u16) -> bool {
    let table = std::fs::read_to_string("/proc/net/tcp").unwrap();
    let remote = format!("0100007F:{port:04X}");
    table.lines().skip(1).any(|l| {
        let cols: Vec<&str> = l.split_whitespace().collect();
        cols.get(2) == Some(&remote.as_str()) && cols.get(3) == Some(&"01")
    })
}

/// Kills the script and what it started if the test fails half-way (a panic
/// must not leave simulators and bridges running behind it).
struct KillOnDrop {
    script: std::process::Child,
    pids_file: PathBuf,
}

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        // Only on failure: after a clean stop the pids are gone (and may be reused).
        if !std::thread::panicking() {
            return;
        }
        let pids = std::fs::read_to_string(&self.pids_file).unwrap_or_default();
        for pid in pids.lines().filter_map(|l| l.split_whitespace().nth(1)) {
            let _ = Command::new("kill").args(["-KILL", pid]).status();
        }
        let _ = self.script.kill();
        let _ = self.script.wait();
    }
}

fn alive(pid: &str) -> bool {
    Command::new("kill")
        .args(["-0", pid])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn sim_team_sh_starts_a_team_and_stops_it_on_ctrl_c() {
    let tmp = tempfile::tempdir().unwrap();
    let ports: Vec<u16> = (0..2).map(|_| free_port()).collect();
    let mut team = String::from("vehicles:\n");
    let mut vehicles = String::from("dds:\n  localhost_only: true\nvehicles:\n");
    for (i, port) in ports.iter().enumerate() {
        let n = i + 1;
        team += &format!(
            "  - {{name: lauv-{n}, imc_id: 0x00D{n}, lat_deg: 41.185, lon_deg: -8.706, \
             tcp_port: {port}, udp_port: null, announce_ports: []}}\n"
        );
        vehicles += &format!(
            "  - {{name: lauv_{n}, link: 'tcp://127.0.0.1:{port}', bridge_imc_id: 0x400{n}, \
             vehicle_imc_id: 0x00D{n}}}\n"
        );
    }
    let (team_file, vehicles_file, logs) = (
        tmp.path().join("team.yaml"),
        tmp.path().join("vehicles.yaml"),
        tmp.path().join("logs"),
    );
    std::fs::write(&team_file, team).unwrap();
    std::fs::write(&vehicles_file, vehicles).unwrap();
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_lauv_sim")).parent().unwrap();
    assert!(bin_dir.join("imc_bridge").exists());
    let console_port = free_port();
    // Through `env --default-signal=INT`: a test runner started in the background
    // of a non-interactive shell (as CI may be) hands its children SIGINT ignored,
    // and bash can neither trap nor reset a signal ignored at entry, so the script's
    // Ctrl-C trap would never run. A terminal's Ctrl-C reaches a default handler.
    let child = Command::new("env")
        .arg("--default-signal=INT")
        .arg(root().join("launch_scripts/sim_team.sh"))
        .args([
            "--no-build",
            "--console",
            &format!("127.0.0.1:{console_port}"),
        ])
        .arg("--team")
        .arg(&team_file)
        .arg("--vehicles")
        .arg(&vehicles_file)
        .arg("--log-dir")
        .arg(&logs)
        .env("IMC_ROS2_BIN", bin_dir)
        .env("ROS_DOMAIN_ID", dds_domain::lease().to_string())
        .env_remove("ROS_AUTOMATIC_DISCOVERY_RANGE")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut guard = KillOnDrop {
        script: child,
        pids_file: logs.join("pids"),
    };
    let child = &mut guard.script;

    // Both bridges connect to their simulated vehicle (a TCP connection to
    // each sim port is established). Generous: a loaded machine right after a
    // build starts debug binaries slowly, and the bridges back off between tries.
    let deadline = Instant::now() + Duration::from_secs(90);
    loop {
        if ports.iter().all(|p| established_to(*p)) {
            break;
        }
        let log = std::fs::read_to_string(logs.join("imc_bridge.log")).unwrap_or_default();
        assert!(Instant::now() < deadline, "bridges did not connect:\n{log}");
        assert!(
            child.try_wait().unwrap().is_none(),
            "sim_team.sh ended early: {log}"
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    let sim_log = std::fs::read_to_string(logs.join("lauv_sim.log")).unwrap();
    assert!(
        sim_log.contains(&format!("tcp://127.0.0.1:{}", ports[1])),
        "{sim_log}"
    );
    std::thread::sleep(Duration::from_secs(3));

    // Ctrl-C: the script and every process it started end, status 0.
    let pids = std::fs::read_to_string(logs.join("pids")).unwrap();
    let pids: Vec<String> = pids
        .lines()
        .filter_map(|l| l.split_whitespace().nth(1).map(String::from))
        .collect();
    assert_eq!(pids.len(), 3, "sims, bridges, console: {pids:?}");
    // The operator console serves on the address given and printed its URL.
    let console_log = std::fs::read_to_string(logs.join("formation_console.log")).unwrap();
    assert!(
        console_log.contains(&format!("open http://127.0.0.1:{console_port}/")),
        "{console_log}"
    );
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    // The script gives its processes 10 s, then kills them; the rest is slack
    // for a loaded machine.
    let deadline = Instant::now() + Duration::from_secs(45);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let log =
                std::fs::read_to_string(logs.join("formation_console.log")).unwrap_or_default();
            panic!("sim_team.sh did not stop within 45 s of SIGINT; console log:\n{log}");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(status.success(), "{status:?}");
    for p in &pids {
        assert!(!alive(p), "pid {p} still running");
    }
    // The simulated vehicles wrote their DUNE-like logs into the log folder.
    assert!(logs.join("lsf").read_dir().unwrap().next().is_some());
}
