//! formation_console's HTTP/JSON API over a real socket (no browser, no DDS):
//! the embedded page, the state, the preview with field errors, import, the
//! access token on every request and on the WebSocket, and commands - refused
//! ones send nothing, accepted ones reach the ROS side (here the test) once,
//! with the client's address, and the reply goes back to that client.
#![allow(clippy::unwrap_used)]

mod console_support;

use std::sync::Arc;
use std::time::Duration;

use console_support::*;
use imc_ros2::console::api::{CommandReply, RosCall};
use imc_ros2::console::auth::Access;
use imc_ros2::console::web::{CommandQueues, lock};
use imc_ros2::formation::Mission;
use imc_ros2::ros::msg::{EstimatedState, FormationMember, FormationStatus, LinkState};
use serde_json::{Value, json};
use tokio::sync::mpsc;

const DEMO: &str = include_str!("../config/missions/demo.yaml");
const TOKEN: &str = "test-token-0123456789";

fn demo_json() -> Value {
    serde_json::to_value(Mission::from_yaml(DEMO).unwrap()).unwrap()
}

/// A state where the demo team is up and the coordinator in `phase`.
fn feed(state: &std::sync::Mutex<imc_ros2::console::state::ConsoleState>, phase: u8) {
    let now = unix_now();
    let mut st = lock(state);
    let mut members = Vec::new();
    for (i, v) in ["lauv_1", "lauv_2", "lauv_3"].iter().enumerate() {
        st.add_vehicle(v);
        st.on_link(
            v,
            &LinkState {
                up: true,
                vehicle_imc_id: 0xd1 + i as u16,
                ..LinkState::default()
            },
            now,
        );
        st.on_estimated_state(
            v,
            &EstimatedState {
                latitude: 41.185,
                longitude: -8.7062 + 0.0003 * i as f64,
                ..EstimatedState::default()
            },
            now,
        );
        members.push(FormationMember {
            name: v.to_string(),
            role: if i == 0 {
                FormationMember::ROLE_MASTER
            } else {
                FormationMember::ROLE_SLAVE
            },
            link_ok: true,
            ..FormationMember::default()
        });
    }
    st.on_status(
        FormationStatus {
            phase,
            members,
            ..FormationStatus::default()
        },
        now,
    );
}

#[tokio::test]
async fn page_state_preview_import_and_commands_over_http() {
    let state = new_state();
    let (tx, mut rx) = mpsc::channel(4);
    let (addr, _s) = start_server(
        state.clone(),
        Access::Open,
        CommandQueues::single(tx),
        Arc::new(unix_now),
        100,
    )
    .await;
    // The embedded page and its assets.
    let (code, html) = http(addr, "GET", "/", &[], None).await;
    assert_eq!(code, 200);
    assert!(html.contains("app.js") && html.contains("btn-load"));
    for p in ["/app.js", "/style.css"] {
        let (code, body) = http(addr, "GET", p, &[], None).await;
        assert_eq!(code, 200, "{p}");
        assert!(body.len() > 1000, "{p}");
    }
    assert_eq!(http(addr, "GET", "/nope", &[], None).await.0, 404);

    // No coordinator yet: the state says so and every action is off.
    let (code, snap) = http_json(addr, "GET", "/api/state", &[], None).await;
    assert_eq!(code, 200);
    assert_eq!(snap["coordinator_present"], json!(false));
    assert_eq!(snap["actions"]["load"]["enabled"], json!(false));
    let (_, r) = http_json(
        addr,
        "POST",
        "/api/command",
        &[],
        Some(&json!({"action": "abort"})),
    )
    .await;
    assert_eq!(r["ok"], json!(false));
    assert!(
        r["message"].as_str().unwrap().contains("coordinator"),
        "{r}"
    );

    feed(&state, FormationStatus::PHASE_IDLE);
    let (_, snap) = http_json(addr, "GET", "/api/state", &[], None).await;
    assert_eq!(snap["vehicles"].as_array().unwrap().len(), 3);
    assert_eq!(snap["vehicles"][0]["light"], json!("green"));
    assert_eq!(snap["vehicles"][1]["imc_id"], json!(0xd2));
    assert_eq!(snap["actions"]["load"]["enabled"], json!(true));
    assert_eq!(snap["actions"]["start"]["enabled"], json!(false));

    // Preview: valid demo; d_min above the spacing names its field.
    let (_, p) = http_json(
        addr,
        "POST",
        "/api/preview",
        &[],
        Some(&json!({ "mission": demo_json() })),
    )
    .await;
    assert_eq!(p["valid"], json!(true), "{p}");
    assert_eq!(p["members"].as_array().unwrap().len(), 3);
    let mut bad = demo_json();
    bad["constraints"]["d_min"] = json!(40.0);
    let (_, p) = http_json(
        addr,
        "POST",
        "/api/preview",
        &[],
        Some(&json!({ "mission": bad.clone() })),
    )
    .await;
    assert_eq!(p["valid"], json!(false));
    assert!(
        p["errors"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e["field"] == "constraints.d_min"),
        "{p}"
    );
    // Malformed JSON: a clear 400, nothing else.
    let (code, e) = http_json(addr, "POST", "/api/preview", &[], None).await;
    assert_eq!(code, 400);
    assert!(e["error"].as_str().unwrap().contains("bad request"));
    let (code, _) = http(addr, "POST", "/api/command", &[], Some("{\"action\":")).await;
    assert_eq!(code, 400);

    // Import: the demo file; garbage is an error, not a crash.
    let (_, imp) = http_json(
        addr,
        "POST",
        "/api/import",
        &[],
        Some(&json!({ "yaml": DEMO })),
    )
    .await;
    assert_eq!(imp["mission"]["name"], json!("demo"));
    let (_, imp) = http_json(
        addr,
        "POST",
        "/api/import",
        &[],
        Some(&json!({ "yaml": "name: [" })),
    )
    .await;
    assert_eq!(imp["mission"], Value::Null);
    assert_eq!(imp["errors"][0]["field"], json!("mission"));

    // An invalid mission is refused here: nothing reaches the ROS side.
    let (_, r) = http_json(
        addr,
        "POST",
        "/api/command",
        &[],
        Some(&json!({"action": "load", "mission": bad})),
    )
    .await;
    assert_eq!(r["ok"], json!(false));
    assert!(
        rx.try_recv().is_err(),
        "a refused command reached the ROS side"
    );

    // A page of another site (the browser says so in Origin) is refused, even
    // on loopback without a token, and nothing reaches the ROS side.
    let (code, _) = http_json(
        addr,
        "POST",
        "/api/command",
        &[("Origin", "http://evil.example")],
        Some(&json!({"action": "load", "mission": demo_json()})),
    )
    .await;
    assert_eq!(code, 401);
    assert!(
        rx.try_recv().is_err(),
        "a cross-site command reached the ROS side"
    );
    let own = format!("http://{addr}");
    let (code, _) = http_json(addr, "GET", "/api/state", &[("Origin", own.as_str())], None).await;
    assert_eq!(code, 200, "the console's own page is refused");

    // A valid Load reaches it once, with the client's address; its reply
    // comes back to this client.
    let ros = tokio::spawn(async move {
        let job = rx.recv().await.unwrap();
        let calls = job.plan.calls.clone();
        let client = job.client.clone();
        job.reply
            .send(CommandReply {
                ok: true,
                message: "mission loaded".into(),
                errors: Vec::new(),
            })
            .unwrap();
        (calls, client, rx)
    });
    let (_, r) = http_json(
        addr,
        "POST",
        "/api/command",
        &[],
        Some(&json!({"action": "load", "mission": demo_json()})),
    )
    .await;
    assert_eq!(r["ok"], json!(true), "{r}");
    assert_eq!(r["message"], json!("mission loaded"));
    let (calls, client, _rx) = tokio::time::timeout(Duration::from_secs(5), ros)
        .await
        .unwrap()
        .unwrap();
    let [RosCall::LoadMission(yaml)] = calls.as_slice() else {
        panic!("{calls:?}")
    };
    assert_eq!(
        Mission::from_yaml(yaml).unwrap(),
        Mission::from_yaml(DEMO).unwrap()
    );
    assert!(client.starts_with("127.0.0.1:"), "{client}");
    // The command log and the last mission (for Replan) are shared state.
    let (_, h) = http_json(addr, "GET", "/api/history", &[], None).await;
    assert_eq!(h["last_mission"]["name"], json!("demo"));
    let (_, snap) = http_json(addr, "GET", "/api/state", &[], None).await;
    let cmds = snap["commands"].as_array().unwrap();
    assert_eq!(cmds.len(), 3, "{cmds:?}"); // abort, refused load, load
    assert_eq!(cmds[2]["action"], json!("load"));
    assert_eq!(cmds[1]["ok"], json!(false));
    assert_eq!(cmds[2]["ok"], json!(true));
}

#[tokio::test]
async fn a_token_is_required_on_every_request_and_the_websocket() {
    let state = new_state();
    feed(&state, FormationStatus::PHASE_LOADED);
    let (tx, mut rx) = mpsc::channel(4);
    let access = Access::for_bind("0.0.0.0:0".parse().unwrap(), Some(TOKEN.into())).unwrap();
    let (addr, _s) = start_server(
        state,
        access,
        CommandQueues::single(tx),
        Arc::new(unix_now),
        100,
    )
    .await;
    // The page itself holds no data and loads without the token.
    assert_eq!(http(addr, "GET", "/", &[], None).await.0, 200);
    for (method, path, body) in [
        ("GET", "/api/state", None),
        ("GET", "/api/history", None),
        ("POST", "/api/preview", Some(r#"{"mission":{}}"#)),
        ("POST", "/api/command", Some(r#"{"action":"start"}"#)),
    ] {
        assert_eq!(http(addr, method, path, &[], body).await.0, 401, "{path}");
        let wrong = [("Authorization", "Bearer test-token-wrong-000000")];
        assert_eq!(
            http(addr, method, path, &wrong, body).await.0,
            401,
            "{path}"
        );
    }
    assert!(
        rx.try_recv().is_err(),
        "an unauthorised command reached the ROS side"
    );
    let bearer = format!("Bearer {TOKEN}");
    let ok = [("Authorization", bearer.as_str())];
    assert_eq!(http(addr, "GET", "/api/state", &ok, None).await.0, 200);
    let q = format!("/api/state?token={TOKEN}");
    assert_eq!(http(addr, "GET", &q, &[], None).await.0, 200);
    // The WebSocket upgrade: refused without the token, switched with it.
    let upgrade = [
        ("Upgrade", "websocket"),
        ("Connection", "Upgrade"),
        ("Sec-WebSocket-Version", "13"),
        ("Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ=="),
    ];
    let (code, _) = ws_handshake(addr, "/ws", &upgrade).await;
    assert_eq!(code, 401);
    let (code, first) = ws_handshake(addr, &format!("/ws?token={TOKEN}"), &upgrade).await;
    assert_eq!(code, 101);
    assert!(first.contains("\"hello\""), "first frame: {first}");
}

/// Sends a WebSocket upgrade request; returns the status and whatever text
/// arrived in the first read after the headers (the `hello` frame).
async fn ws_handshake(
    addr: std::net::SocketAddr,
    path: &str,
    headers: &[(&str, &str)],
) -> (u16, String) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
    let mut req = format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\n");
    for (k, v) in headers {
        req.push_str(&format!("{k}: {v}\r\n"));
    }
    req.push_str("\r\n");
    s.write_all(req.as_bytes()).await.unwrap();
    let mut buf = vec![0u8; 65536];
    let mut got = Vec::new();
    let t0 = std::time::Instant::now();
    while t0.elapsed() < Duration::from_secs(5) {
        let n = match tokio::time::timeout(Duration::from_millis(500), s.read(&mut buf)).await {
            Ok(Ok(0)) | Err(_) => break,
            Ok(Ok(n)) => n,
            Ok(Err(_)) => break,
        };
        got.extend_from_slice(&buf[..n]);
        if String::from_utf8_lossy(&got).contains("\"hello\"") {
            break;
        }
    }
    let text = String::from_utf8_lossy(&got).to_string();
    let code = text
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    (code, text)
}

#[tokio::test]
async fn abort_does_not_wait_behind_a_command_in_progress() {
    let state = new_state();
    feed(&state, FormationStatus::PHASE_LOADED);
    let (normal, mut normal_rx) = mpsc::channel(4);
    let (abort, mut abort_rx) = mpsc::channel(4);
    let queues = CommandQueues { normal, abort };
    let (addr, _s) = start_server(state, Access::Open, queues, Arc::new(unix_now), 100).await;
    // A Prepare the ROS side has taken and not answered yet.
    let prepare = tokio::spawn(async move {
        http_json(
            addr,
            "POST",
            "/api/command",
            &[],
            Some(&json!({"action": "prepare"})),
        )
        .await
    });
    let pending = tokio::time::timeout(Duration::from_secs(5), normal_rx.recv())
        .await
        .expect("the prepare never reached the ROS side")
        .unwrap();
    // The Abort comes on its own queue and is answered while the Prepare waits.
    let ros = tokio::spawn(async move {
        let job = abort_rx.recv().await.unwrap();
        let calls = job.plan.calls.clone();
        job.reply
            .send(CommandReply {
                ok: true,
                message: "aborted".into(),
                errors: Vec::new(),
            })
            .unwrap();
        calls
    });
    let (_, r) = tokio::time::timeout(
        Duration::from_secs(5),
        http_json(
            addr,
            "POST",
            "/api/command",
            &[],
            Some(&json!({"action": "abort"})),
        ),
    )
    .await
    .expect("the abort waited behind the prepare");
    assert_eq!(r["ok"], json!(true), "{r}");
    let calls = ros.await.unwrap();
    assert!(
        matches!(calls.as_slice(), [RosCall::Trigger("abort")]),
        "{calls:?}"
    );
    assert!(
        normal_rx.try_recv().is_err(),
        "the abort went to the normal queue"
    );
    // The Prepare is still the ROS side's; once answered its caller hears.
    assert!(!prepare.is_finished());
    pending
        .reply
        .send(CommandReply {
            ok: true,
            message: "prepared".into(),
            errors: Vec::new(),
        })
        .unwrap();
    let (_, p) = prepare.await.unwrap();
    assert_eq!(p["message"], json!("prepared"), "{p}");
}
