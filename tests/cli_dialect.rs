//! One CLI dialect: every executable that joins a ROS 2 graph takes the same
//! DDS flags (`--domain-id`, `--localhost` and `--localhost-only`) and names
//! the same ROS variables in its `--help`; every executable keeps the DDS
//! stack's logs at `warn` under `RUST_LOG=info`.
#![allow(clippy::unwrap_used)]

mod dds_domain;

use std::process::{Command, Output};

/// (executable, arguments before the flags under test).
const DDS_EXECUTABLES: [(&str, &[&str]); 5] = [
    (env!("CARGO_BIN_EXE_imc_bridge"), &[]),
    (env!("CARGO_BIN_EXE_formation_coordinator"), &[]),
    (env!("CARGO_BIN_EXE_team_view"), &[]),
    (env!("CARGO_BIN_EXE_imc_bag"), &["record"]),
    (env!("CARGO_BIN_EXE_formation_console"), &[]),
];

fn run(exe: &str, args: &[&str]) -> Output {
    Command::new(exe)
        .args(args)
        .env_remove("ROS_DOMAIN_ID")
        .env_remove("ROS_AUTOMATIC_DISCOVERY_RANGE")
        .env_remove("ROS_LOCALHOST_ONLY")
        .output()
        .unwrap()
}

#[test]
fn every_dds_executable_documents_the_shared_flags_and_variables() {
    for (exe, sub) in DDS_EXECUTABLES {
        let mut args = sub.to_vec();
        args.push("--help");
        let out = run(exe, &args);
        assert!(out.status.success(), "{exe} {args:?}");
        let help = String::from_utf8_lossy(&out.stdout);
        for needle in [
            "--domain-id <N>",
            "--localhost",
            "--localhost-only",
            "ROS_DOMAIN_ID",
            "ROS_AUTOMATIC_DISCOVERY_RANGE",
            "ROS_LOCALHOST_ONLY",
        ] {
            assert!(
                help.contains(needle),
                "{exe} {sub:?} --help lacks {needle}:\n{help}"
            );
        }
    }
}

#[test]
fn every_dds_executable_accepts_both_spellings() {
    // Domain 233 is out of range, so each executable parses its command line,
    // then stops at the DDS settings before it creates any participant.
    for (exe, sub) in DDS_EXECUTABLES {
        let mut base: Vec<&str> = sub.to_vec();
        if exe.ends_with("imc_bridge") {
            base.extend(["--name", "lauv_1", "--link", "tcp://127.0.0.1:9"]);
        }
        if exe.ends_with("imc_bag") {
            base.extend(["-o", "/nonexistent/never-created", "--all"]);
        }
        for flag in ["--localhost", "--localhost-only"] {
            let mut args = base.clone();
            args.extend([flag, "--domain-id", "233"]);
            let out = run(exe, &args);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{exe} {args:?}");
            assert!(
                err.contains("0..=232") && !err.contains("unexpected argument"),
                "{exe} {args:?}: {err}"
            );
        }
    }
}

/// What `team_view --once` (1 s, on loopback in `domain`) writes to stderr under
/// `RUST_LOG=rust_log`.
fn team_view_once_stderr(domain: &str, rust_log: &str) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_team_view"))
        .args([
            "--once",
            "--timeout",
            "1",
            "--localhost",
            "--domain-id",
            domain,
        ])
        .env("RUST_LOG", rust_log)
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn rust_log_info_keeps_the_dds_stack_at_warn() {
    let domain = dds_domain::lease().to_string();
    let err = team_view_once_stderr(&domain, "info");
    let chatter: Vec<&str> = err
        .lines()
        .filter(|l| {
            (l.contains("rustdds") || l.contains("ros2_client"))
                && (l.contains("INFO") || l.contains("DEBUG"))
        })
        .collect();
    assert!(
        chatter.is_empty(),
        "{} lines, first: {:?}",
        chatter.len(),
        chatter.first()
    );
    // Naming rustdds brings its logs back (so the filter really is the one applied).
    let err = team_view_once_stderr(&domain, "warn,rustdds=info");
    assert!(
        err.lines()
            .any(|l| l.contains("rustdds") && l.contains("INFO")),
        "{err}"
    );
}
