//! Every form of the ROS command line, and each malformed one rejected.

use std::ffi::OsString;
use std::path::Path;

use ros2_client::ParameterValue as V;

use super::*;

fn argv(s: &[&str]) -> Vec<OsString> {
    s.iter().map(OsString::from).collect()
}

fn ros(s: &[&str]) -> RosArgs {
    let mut full = vec!["exe", "--ros-args"];
    full.extend_from_slice(s);
    split(argv(&full)).expect("valid ROS arguments").1
}

fn ros_err(s: &[&str]) -> RosArgsError {
    let mut full = vec!["exe", "--ros-args"];
    full.extend_from_slice(s);
    split(argv(&full)).expect_err("must be rejected")
}

fn p(name: &str, value: V) -> ParamAssign {
    ParamAssign {
        name: name.into(),
        value,
    }
}

#[test]
fn split_keeps_own_arguments_around_ros_sections() {
    let (own, r) = split(argv(&[
        "imc_bridge",
        "--raw",
        "--ros-args",
        "-r",
        "__ns:=/lauv_1",
        "--",
        "--imc-id",
        "0x4002",
        "--ros-args",
        "-p",
        "link:=tcp://127.0.0.1:6006",
    ]))
    .expect("valid");
    assert_eq!(own, argv(&["imc_bridge", "--raw", "--imc-id", "0x4002"]));
    assert_eq!(
        r.remaps,
        vec![Remap {
            node: None,
            kind: RemapKind::Namespace("/lauv_1".into())
        }]
    );
    assert_eq!(
        r.params,
        vec![p("link", V::String("tcp://127.0.0.1:6006".into()))]
    );
}

#[test]
fn no_ros_args_is_empty_and_passes_everything_through() {
    let line = argv(&["exe", "--name", "x", "--", "-p", "a:=1"]);
    let (own, r) = split(line.clone()).expect("valid");
    assert_eq!(own, line);
    assert!(r.is_empty());
    // A bare --ros-args (ROS allows it) is fine too.
    assert!(ros(&[]).is_empty());
    assert!(ros(&["--"]).is_empty());
}

#[test]
fn long_forms_are_the_short_ones() {
    assert_eq!(
        ros(&["--remap", "a:=b", "--param", "x:=1"]),
        ros(&["-r", "a:=b", "-p", "x:=1"])
    );
}

#[test]
fn namespace_and_node_name() {
    let r = ros(&["-r", "__ns:=/team/lauv_1", "-r", "__node:=bridge"]);
    assert_eq!(
        r.node_name("/", "imc_bridge"),
        ("/team/lauv_1".into(), "bridge".into())
    );
    assert_eq!(r.node_fqn("/", "imc_bridge"), "/team/lauv_1/bridge");
    // __name is the older spelling; "/" is the root.
    let r = ros(&["-r", "__name:=n", "-r", "__ns:=/a"]);
    assert_eq!(r.node_fqn("/x", "old"), "/a/n");
    assert_eq!(ros(&["-r", "__ns:=/"]).node_fqn("/x", "n"), "/n");
    // Defaults stay without rules; the last rule wins.
    assert_eq!(ros(&[]).node_fqn("/formation", "c"), "/formation/c");
    assert_eq!(
        ros(&["-r", "__ns:=/a", "-r", "__ns:=/b"]).node_fqn("/", "n"),
        "/b/n"
    );
}

#[test]
fn node_prefixed_rules_apply_to_that_node_only() {
    let r = ros(&["-r", "imc_bridge:__ns:=/v1", "-r", "other:__node:=zzz"]);
    assert_eq!(r.node_fqn("/", "imc_bridge"), "/v1/imc_bridge");
    assert_eq!(r.node_fqn("/", "team_view"), "/team_view");
    let r = ros(&["-r", "team_view:status:=s2"]);
    assert_eq!(
        r.resolve_name("team_view", "/", "team_view", "status"),
        "/s2"
    );
    assert_eq!(
        r.resolve_name("imc_bridge", "/", "imc_bridge", "status"),
        "/status"
    );
}

#[test]
fn topic_remaps_match_expanded_names() {
    let r = ros(&[
        "-r",
        "fix:=gps/fix",
        "-r",
        "/diagnostics:=/diag",
        "-r",
        "~/state:=/st",
    ]);
    assert!(r.has_name_remaps());
    let res = |n: &str| r.resolve_name("imc_bridge", "/lauv_1", "imc_bridge", n);
    assert_eq!(res("fix"), "/lauv_1/gps/fix");
    assert_eq!(res("/lauv_1/fix"), "/lauv_1/gps/fix");
    assert_eq!(res("/diagnostics"), "/diag");
    assert_eq!(res("~/state"), "/st");
    assert_eq!(res("odom"), "/lauv_1/odom");
    assert_eq!(res("/odom"), "/odom");
    // In the root namespace.
    assert_eq!(r.resolve_name("n", "/", "n", "fix"), "/gps/fix");
    assert!(!ros(&["-r", "__ns:=/a"]).has_name_remaps());
}

#[test]
fn malformed_remaps_are_rejected() {
    for rule in [
        "nothing",
        "a=b",
        ":=b",
        "a:=",
        "a b:=c",
        "1a:=b",
        "a//b:=c",
        "a/:=b",
        "a:=b/",
        "__ns:=relative",
        "__ns:=/a/",
        "__ns:=//",
        "__ns:=/bad-name",
        "__ns:=",
        "__node:=a/b",
        "__node:=",
        "__nope:=x",
        "bad-node:a:=b",
        ":a:=b",
    ] {
        assert!(
            matches!(ros_err(&["-r", rule]), RosArgsError::Remap { .. }),
            "{rule} must be rejected"
        );
    }
}

#[test]
fn parameter_values_are_typed_like_ros() {
    let r = ros(&[
        "-p",
        "i:=3",
        "-p",
        "neg:=-4",
        "-p",
        "d:=3.5",
        "-p",
        "e:=1e3",
        "-p",
        "b:=true",
        "-p",
        "s:=hello",
        "-p",
        "q:='7'",
        "-p",
        "url:=tcp://127.0.0.1:6006",
        "-p",
        "ia:=[1, 2]",
        "-p",
        "da:=[1.5, 2.0]",
        "-p",
        "ba:=[true, false]",
        "-p",
        "sa:=[a, b]",
        "-p",
        "watchdog.timeout_s:=2.5",
    ]);
    assert_eq!(
        r.params,
        vec![
            p("i", V::Integer(3)),
            p("neg", V::Integer(-4)),
            p("d", V::Double(3.5)),
            p("e", V::Double(1000.0)),
            p("b", V::Boolean(true)),
            p("s", V::String("hello".into())),
            p("q", V::String("7".into())),
            p("url", V::String("tcp://127.0.0.1:6006".into())),
            p("ia", V::IntegerArray(vec![1, 2])),
            p("da", V::DoubleArray(vec![1.5, 2.0])),
            p("ba", V::BooleanArray(vec![true, false])),
            p("sa", V::StringArray(vec!["a".into(), "b".into()])),
            p("watchdog.timeout_s", V::Double(2.5)),
        ]
    );
}

#[test]
fn malformed_parameters_are_rejected() {
    for rule in [
        "noassign",
        "x=1",
        ":=1",
        "x:=",
        "bad name:=1",
        "a..b:=1",
        "a.:=1",
        "1x:=1",
        "x:=~",
        "x:=[]",
        "x:=[1, a]",
        "x:=[[1]]",
        "x:={a: 1}",
        "x:=[1, 2",
        "x:=99999999999999999999",
        "node:x:=1",
    ] {
        assert!(
            matches!(ros_err(&["-p", rule]), RosArgsError::Param { .. }),
            "{rule} must be rejected"
        );
    }
}

#[test]
fn log_levels() {
    let r = ros(&["--log-level", "DEBUG"]);
    assert_eq!(r.log_level, Some(LogSeverity::Debug));
    assert_eq!(r.log_filter().as_deref(), Some("debug,rustdds=error"));
    let r = ros(&["--log-level", "warn", "--log-level", "rustdds:=fatal"]);
    assert_eq!(r.log_filter().as_deref(), Some("warn,rustdds=error"));
    let r = ros(&["--log-level", "imc_ros2.link:=debug"]);
    assert_eq!(
        r.log_filter().as_deref(),
        Some("info,rustdds=error,imc_ros2::link=debug")
    );
    assert_eq!(ros(&[]).log_filter(), None);
    for bad in ["verbose", "", "x:=loud", ":=info", "a b:=info"] {
        assert!(
            matches!(
                ros_err(&["--log-level", bad]),
                RosArgsError::LogLevel { .. }
            ),
            "{bad:?} must be rejected"
        );
    }
}

#[test]
fn unknown_unsupported_and_incomplete_arguments_are_errors() {
    assert_eq!(
        ros_err(&["--frobnicate"]),
        RosArgsError::Unknown("--frobnicate".into())
    );
    assert_eq!(ros_err(&["lauv_1"]), RosArgsError::Unknown("lauv_1".into()));
    assert!(
        ros_err(&["--frobnicate"])
            .to_string()
            .contains("unknown ROS argument")
    );
    for flag in [
        "-e",
        "--enclave",
        "--log-config-file",
        "--disable-rosout-logs",
    ] {
        assert_eq!(ros_err(&[flag]), RosArgsError::Unsupported(flag.into()));
    }
    for flag in [
        "-r",
        "--remap",
        "-p",
        "--param",
        "--params-file",
        "--log-level",
    ] {
        assert_eq!(ros_err(&[flag]), RosArgsError::MissingValue(flag.into()));
        assert_eq!(
            ros_err(&[flag, "--"]),
            RosArgsError::MissingValue(flag.into())
        );
    }
}

#[test]
fn node_keys_with_wildcards() {
    let m = node_key_matches;
    assert!(m("/lauv_1/imc_bridge", "/lauv_1/imc_bridge"));
    assert!(m("/**", "/lauv_1/imc_bridge"));
    assert!(m("/**", "/team_view"));
    assert!(m("/**/imc_bridge", "/lauv_1/imc_bridge"));
    assert!(m("/**/imc_bridge", "/imc_bridge"));
    assert!(m("/*/imc_bridge", "/lauv_1/imc_bridge"));
    assert!(m("/lauv_*x", "/lauv_*x"));
    assert!(m("team_view", "/team_view"));
    assert!(m("/a/**/c", "/a/b1/b2/c"));
    assert!(!m("/*/imc_bridge", "/imc_bridge"));
    assert!(!m("/*/imc_bridge", "/a/b/imc_bridge"));
    assert!(!m("/lauv_2/imc_bridge", "/lauv_1/imc_bridge"));
    assert!(!m("imc_bridge", "/lauv_1/imc_bridge"));
    assert!(!m("/**/team_view", "/lauv_1/imc_bridge"));
}

#[test]
fn long_wildcard_keys_match_in_polynomial_time() {
    // 40 `**` in a row against a 40-token name that ends differently: a
    // backtracking matcher tries every split of the name among the `**` (about
    // C(80, 40) ways) and never returns; the table takes 40 x 40 steps. Run in a
    // thread so the old behaviour fails the test instead of hanging it.
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let key = format!("{}/x", "/**".repeat(40));
        let fqn = format!("{}/y", "/a".repeat(40));
        let miss = node_key_matches(&key, &fqn);
        let hit = node_key_matches(&key, &format!("{}/x", "/a".repeat(40)));
        let star = node_key_matches(&format!("{}/**", "/*".repeat(40)), &fqn);
        let file = format!("{key}:\n  ros__parameters:\n    p: 1\n");
        let from_file = params_file(&file, &fqn).map(|v| v.len());
        let _ = tx.send((miss, hit, star, from_file));
    });
    let got = rx
        .recv_timeout(std::time::Duration::from_secs(20))
        .expect("matching a 40-`**` key took more than 20 s");
    assert_eq!(got, (false, true, true, Ok(0)));
}

const FILE: &str = r#"
/**:
  ros__parameters:
    request_timeout_s: 10
    publish_raw: false
/lauv_1/imc_bridge:
  ros__parameters:
    link: tcp://127.0.0.1:6006
    watchdog:
      timeout_s: 2.5
      action: stop
    limits: {max_depth_m: 20.0}
/lauv_2/imc_bridge:
  ros__parameters:
    link: tcp://127.0.0.1:6007
"#;

#[test]
fn params_file_matches_flattens_and_keeps_file_order() {
    let got = params_file(FILE, "/lauv_1/imc_bridge").expect("valid file");
    assert_eq!(
        got,
        vec![
            p("request_timeout_s", V::Integer(10)),
            p("publish_raw", V::Boolean(false)),
            p("link", V::String("tcp://127.0.0.1:6006".into())),
            p("watchdog.timeout_s", V::Double(2.5)),
            p("watchdog.action", V::String("stop".into())),
            p("limits.max_depth_m", V::Double(20.0)),
        ]
    );
    let other = params_file(FILE, "/lauv_2/imc_bridge").expect("valid file");
    assert_eq!(other.len(), 3);
    assert_eq!(
        other[2],
        p("link", V::String("tcp://127.0.0.1:6007".into()))
    );
    assert_eq!(params_file(FILE, "/team_view").expect("valid").len(), 2);
}

#[test]
fn malformed_params_files_are_rejected() {
    for (text, why) in [
        ("[1, 2]", "not a map"),
        ("/n: {ros__parameters: {a: 1}, extra: 2}", "extra key"),
        ("/n: {params: {a: 1}}", "no ros__parameters"),
        ("/n: 3", "body not a map"),
        ("/n: {ros__parameters: [1]}", "parameters not a map"),
        ("/n: {ros__parameters: {a: []}}", "empty list"),
        ("/n: {ros__parameters: {a: ~}}", "null"),
        ("/n: {ros__parameters: {bad-name: 1}}", "bad parameter name"),
        ("/bad-node: {ros__parameters: {a: 1}}", "bad node key"),
        ("/n: {ros__parameters: {a: 1}", "YAML syntax"),
        // Errors count even in entries for other nodes: the file is wrong.
        (
            "/other: {ros__parameters: {a: [1, x]}}",
            "mixed list elsewhere",
        ),
    ] {
        assert!(params_file(text, "/n").is_err(), "{why}: must be rejected");
    }
}

#[test]
fn precedence_files_in_order_then_p() {
    let r = ros(&[
        "--params-file",
        "one.yaml",
        "-p",
        "a:=3",
        "--params-file",
        "two.yaml",
    ]);
    let read = |path: &Path| -> std::io::Result<String> {
        match path.to_str() {
            Some("one.yaml") => Ok("/**: {ros__parameters: {a: 1, b: 1}}".into()),
            Some("two.yaml") => Ok("/n: {ros__parameters: {a: 2, c: 2}}".into()),
            _ => Err(std::io::Error::other("no such file")),
        }
    };
    let all = r.parameters("/n", read).expect("readable");
    assert_eq!(
        last_wins(all),
        vec![
            p("a", V::Integer(3)),
            p("b", V::Integer(1)),
            p("c", V::Integer(2)),
        ]
    );
    let missing = ros(&["--params-file", "nope.yaml"]).parameters("/n", read);
    assert!(matches!(missing, Err(RosArgsError::ParamsFile { .. })));
}

#[test]
fn parameters_become_long_flags() {
    let flags = vec![
        ("imc-id".to_string(), false),
        ("raw".to_string(), true),
        ("rate".to_string(), false),
        ("localhost".to_string(), true),
        ("topic".to_string(), false),
    ];
    let mut own = argv(&["exe"]);
    let rest = append_flags(
        &mut own,
        vec![
            p("imc_id", V::Integer(16386)),
            p("raw", V::Boolean(true)),
            p("localhost", V::Boolean(false)),
            p("rate", V::Double(5.0)),
            p("rate", V::Double(2.5)),
            p("watchdog.timeout_s", V::Double(3.0)),
            p("topic", V::StringArray(vec!["/a".into(), "/b".into()])),
        ],
        &flags,
    )
    .expect("valid");
    assert_eq!(
        own,
        argv(&[
            "exe",
            "--imc-id=16386",
            "--raw",
            "--rate=2.5",
            "--topic=/a",
            "--topic=/b"
        ])
    );
    assert_eq!(rest, vec![p("watchdog.timeout_s", V::Double(3.0))]);
    let bad = append_flags(&mut own, vec![p("raw", V::Integer(1))], &flags);
    assert!(matches!(bad, Err(RosArgsError::Param { .. })));
}

#[test]
fn clap_flags_and_flag_values() {
    let cmd = clap::Command::new("x")
        .arg(clap::Arg::new("name").long("name"))
        .arg(
            clap::Arg::new("raw")
                .long("raw")
                .action(clap::ArgAction::SetTrue),
        );
    let flags = clap_flags(&cmd);
    assert!(flags.contains(&("name".into(), false)));
    assert!(flags.contains(&("raw".into(), true)));
    assert!(!flags.iter().any(|(f, _)| f == "help"));
    let own = argv(&["exe", "--name", "a", "--name=b"]);
    assert_eq!(flag_value(&own, "name").as_deref(), Some("b"));
    assert_eq!(
        flag_value(&argv(&["exe", "--name", "a"]), "name").as_deref(),
        Some("a")
    );
    assert_eq!(flag_value(&argv(&["exe", "--raw"]), "name"), None);
}

#[test]
fn overlay_sets_nested_keys() {
    let base: serde_yaml::Value =
        serde_yaml::from_str("{a: 1, w: {t: 5.0, on: true}}").expect("yaml");
    let out = overlay(
        base,
        &[
            p("w.t", V::Double(2.0)),
            p("n.deep.x", V::String("s".into())),
            p("a", V::IntegerArray(vec![1, 2])),
        ],
    )
    .expect("overlay");
    let want: serde_yaml::Value =
        serde_yaml::from_str("{a: [1, 2], w: {t: 2.0, on: true}, n: {deep: {x: s}}}")
            .expect("yaml");
    assert_eq!(out, want);
    let base: serde_yaml::Value = serde_yaml::from_str("{a: 1}").expect("yaml");
    assert!(overlay(base, &[p("a.b", V::Integer(1))]).is_err());
}
