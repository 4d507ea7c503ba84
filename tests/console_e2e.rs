//! formation_console end to end in a real headless browser (Debian's chromium
//! over WebDriver): a simulated three-vehicle team (lauv_sim + imc_bridge
//! nodes), formation_coordinator and the console, all on one leased loopback DDS
//! domain. The operator's mouse and keyboard: three waypoints clicked on the
//! map, a preset, the paths and lead-in points drawn with a green validation; a
//! bad d_min shown next to its field with Load disabled; Load, Prepare, Start;
//! progress on the page and on /formation/status; Abort seen on the vehicles'
//! plan state; a simulator link cut turns the light grey, shows the banner and
//! disables Start. Any JavaScript error or failed request fails the test.
//! Screenshots of every view: target/console-e2e/.
#![allow(clippy::unwrap_used)]

mod console_support;
mod dds_domain;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use console_support::*;
use futures::{StreamExt, pin_mut};
use imc_ros2::console::web::lock;
use imc_ros2::formation::Mission;
use imc_ros2::ros::RosType;
use imc_ros2::ros::console::ConsoleNode;
use imc_ros2::ros::coordinator::{Coordinator, CoordinatorOptions, SimulatedTeam};
use imc_ros2::ros::msg::{FormationStatus, PlanControlState};
use imc_ros2::ros::participant::{DdsSettings, create_context};
use imc_ros2::ros::qos;
use imc_ros2::ros::view::ViewNode;
use imc_ros2::sim::faults::SimFault;
use ros2_client::{Name, NodeName, NodeOptions};
use serde_json::json;

const LONG: Duration = Duration::from_secs(120);
const SHORT: Duration = Duration::from_secs(40);

fn artefacts() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/console-e2e")
}

/// Fails the test on any JavaScript error, failed request or severe console
/// message seen so far.
async fn assert_no_page_errors(b: &Browser) {
    let errs = b.js("return window.__consoleErrors;", json!([])).await;
    assert_eq!(errs, json!([]), "JavaScript errors or failed requests");
    let severe: Vec<_> = b
        .log()
        .await
        .into_iter()
        .filter(|e| e["level"] == "SEVERE")
        .collect();
    assert!(severe.is_empty(), "browser console errors: {severe:?}");
}

/// The console of a test: its ROS node on its own participant in domain `d`, its state
/// updated every 200 ms, and the server on a free loopback port (open access).
struct Console {
    state: Arc<Mutex<imc_ros2::console::state::ConsoleState>>,
    addr: std::net::SocketAddr,
    server: imc_ros2::console::web::Server,
    /// Keeps the console node's participant for the test's duration.
    _ctx: ros2_client::Context,
}

async fn start_console(d: u16) -> Console {
    let ctx = create_context(DdsSettings::localhost(d)).unwrap();
    let state = new_state();
    let clock: Arc<dyn Fn() -> f64 + Send + Sync> = Arc::new(unix_now);
    let commands = ConsoleNode::start(&ctx, state.clone(), clock.clone()).unwrap();
    let st = state.clone();
    tokio::spawn(async move {
        loop {
            tokio::time::sleep(Duration::from_millis(200)).await;
            lock(&st).update(unix_now());
        }
    });
    let (addr, server) = start_server(
        state.clone(),
        imc_ros2::console::auth::Access::Open,
        commands,
        clock,
        200,
    )
    .await;
    Console {
        state,
        addr,
        server,
        _ctx: ctx,
    }
}

/// Latest plan state of every vehicle (the bridges' latched topic).
fn watch_plan_states(
    ctx: &ros2_client::Context,
    names: &[String],
) -> Arc<Mutex<std::collections::HashMap<String, u8>>> {
    let out = Arc::new(Mutex::new(std::collections::HashMap::new()));
    let mut node = ctx
        .new_node(
            NodeName::new("/test", "plan_states").unwrap(),
            NodeOptions::new().enable_rosout(false),
        )
        .unwrap();
    for v in names {
        let topic = node
            .create_topic(
                &Name::new(&format!("/{v}/imc"), "plan_control_state").unwrap(),
                PlanControlState::type_name(),
                &qos::latched(),
            )
            .unwrap();
        let sub = node
            .create_subscription::<PlanControlState>(&topic, Some(qos::latched()))
            .unwrap();
        let (o, v) = (out.clone(), v.clone());
        tokio::spawn(async move {
            let stream = sub.async_stream();
            pin_mut!(stream);
            while let Some(Ok((m, _))) = stream.next().await {
                o.lock().unwrap().insert(v.clone(), m.state);
            }
        });
    }
    std::mem::forget(node); // lives for the test
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn operator_draws_loads_flies_aborts_and_sees_a_link_cut() {
    if !browser_available() {
        return;
    }
    let d = dds_domain::lease();
    let demo = Mission::from_yaml(include_str!("../config/missions/demo.yaml")).unwrap();
    // The team: three simulated LAUVs (they start at the demo's lead-in points).
    let team = SimulatedTeam::start(
        create_context(DdsSettings::localhost(d)).unwrap(),
        &demo,
        30.0,
    )
    .await
    .unwrap();
    let names: Vec<String> = team.names().to_vec();
    // The coordinator, idle (no mission): the console loads one.
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    let coord = tokio::spawn(async move {
        let ctx = create_context(DdsSettings::localhost(d)).unwrap();
        let node = Coordinator::new(&ctx, CoordinatorOptions::default()).unwrap();
        node.run(async {
            let _ = stop_rx.await;
        })
        .await
    });
    // The console: its ROS node on its own participant, the server on a free port.
    let Console {
        state,
        addr,
        server: _server,
        _ctx,
    } = start_console(d).await;
    // The ROS side as a test sees it: /formation/status and the plan states.
    let ros_ctx = create_context(DdsSettings::localhost(d)).unwrap();
    let view = ViewNode::start(&ros_ctx).unwrap();
    let plan_states = watch_plan_states(&ros_ctx, &names);
    let ros_status = || -> Option<FormationStatus> {
        view.state()
            .snapshot(imc_ros2::clock::monotonic_now())
            .0
            .status
    };

    let b = Browser::start(1400, 900).await;
    b.goto(&format!("http://{addr}/#team")).await;
    // Team view: the three vehicles found in the graph, lights green.
    b.wait_js(
        "three green vehicles",
        LONG,
        "return document.querySelectorAll('#team-table [data-light=green]').length === 3;",
    )
    .await;
    b.screenshot(&artefacts().join("1-team.png")).await;

    // Plan view: three waypoints clicked north of the master (A 20 m north of it,
    // so its lead-in point is where it is), a preset.
    b.click("#tab-plan").await;
    let clicks = b
        .js(
            r#"const v = S.snap.vehicles.find((x) => x.name === 'lauv_1');
               const r = document.getElementById('plan-map').getBoundingClientRect();
               const wps = [[0, 20], [0, 50], [30, 50]];
               // Every point on the map with a margin (a real operator zooms too).
               planMap.fit(wps.map(([e, n]) => [v.pos[0] + e, v.pos[1] + n])
                 .concat(S.snap.vehicles.map((x) => x.pos)));
               drawPlan();
               return wps.map(([e, n]) => {
                 const p = planMap.px([v.pos[0] + e, v.pos[1] + n]);
                 return [Math.round(p[0] - r.width / 2), Math.round(p[1] - r.height / 2)];
               });"#,
            json!([]),
        )
        .await;
    for c in clicks.as_array().unwrap() {
        b.click_at("#plan-map", c[0].as_i64().unwrap(), c[1].as_i64().unwrap())
            .await;
        tokio::time::sleep(Duration::from_millis(300)).await;
    }
    b.click("#preset option[value=line_abreast]").await;
    b.type_into("#f-speed", "2").await;
    let drawn = b
        .wait_js(
            "three paths, three lead-in points, validation green",
            SHORT,
            r#"const paths = document.querySelectorAll('#plan-map polyline.path').length;
               const leads = document.querySelectorAll('#plan-map circle.leadin').length;
               const wps = S.draft.waypoints.length;
               const valid = document.getElementById('validation').dataset.valid;
               return {ok: paths === 3 && leads === 3 && wps === 3 && valid === 'true', paths, leads, wps, valid,
                       text: document.getElementById('validation').textContent};"#,
        )
        .await;
    eprintln!("plan drawn: {drawn}");
    b.wait_js(
        "Load enabled",
        SHORT,
        "return !document.getElementById('btn-load').disabled;",
    )
    .await;
    b.screenshot(&artefacts().join("2-plan.png")).await;

    // A bad value: d_min larger than the 30 m spacing.
    b.type_into("#f-dmin", "40").await;
    let bad = b
        .wait_js(
            "the d_min error next to its field, Load disabled",
            SHORT,
            r#"const e = document.querySelector('[data-err-for="constraints.d_min"]').textContent;
               const load = document.getElementById('btn-load');
               return {ok: e.includes('d_min') && load.disabled && document.getElementById('f-dmin').classList.contains('bad'),
                       e, disabled: load.disabled, reason: document.getElementById('reason-load').textContent};"#,
        )
        .await;
    eprintln!("bad d_min: {bad}");
    b.screenshot(&artefacts().join("3-plan-error.png")).await;
    b.type_into("#f-dmin", "5").await;
    b.wait_js(
        "valid again",
        SHORT,
        "return document.getElementById('validation').dataset.valid === 'true' && !document.getElementById('btn-load').disabled;",
    )
    .await;

    // Load, Prepare, Start.
    b.click("#btn-load").await;
    b.wait_js(
        "LOADED",
        SHORT,
        "return document.getElementById('phase').dataset.phase === 'LOADED' && !document.getElementById('btn-prepare').disabled;",
    )
    .await;
    let s = ros_status().unwrap();
    assert_eq!(s.mission_id, "console_mission");
    assert_eq!(s.phase, FormationStatus::PHASE_LOADED);
    b.click("#tab-execute").await;
    b.click("#btn-prepare").await;
    b.wait_js(
        "PREPARED",
        Duration::from_secs(180),
        "return document.getElementById('phase').dataset.phase === 'PREPARED' && !document.getElementById('btn-start').disabled;",
    )
    .await;
    b.click("#btn-start").await;
    b.wait_js(
        "progress above 5 % on the page",
        LONG,
        "return document.getElementById('phase').dataset.phase === 'RUNNING' && +document.getElementById('team-progress').dataset.value > 5;",
    )
    .await;
    let s = ros_status().unwrap();
    assert_eq!(s.phase, FormationStatus::PHASE_RUNNING);
    assert!(
        s.team_progress > 5.0,
        "/formation/status progress {}",
        s.team_progress
    );
    let executing = plan_states.lock().unwrap().clone();
    assert!(
        names
            .iter()
            .all(|n| executing.get(n) == Some(&PlanControlState::STATE_EXECUTING)),
        "{executing:?}"
    );
    b.js("execMap.dirty = true; schedule(); return true;", json!([]))
        .await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    let exec = b
        .js(
            r#"return {targets: document.querySelectorAll('#exec-map circle.target').length,
                       eps: document.querySelectorAll('#exec-map circle.eps').length,
                       dmin: document.querySelectorAll('#exec-map circle.dmin').length,
                       trails: document.querySelectorAll('#exec-map polyline.trail').length,
                       events: document.querySelectorAll('#events div').length};"#,
            json!([]),
        )
        .await;
    eprintln!("execute view: {exec}");
    assert_eq!(exec["targets"], json!(2), "{exec}");
    assert_eq!(exec["eps"], json!(2), "{exec}");
    assert_eq!(exec["dmin"], json!(3), "{exec}");
    b.screenshot(&artefacts().join("4-execute.png")).await;

    // Abort: the page, the coordinator and the vehicles stop.
    b.click("#btn-abort").await;
    b.wait_js(
        "ABORTED on the page",
        SHORT,
        "return document.getElementById('phase').dataset.phase === 'ABORTED';",
    )
    .await;
    let t0 = std::time::Instant::now();
    loop {
        let ps = plan_states.lock().unwrap().clone();
        let stopped = names.iter().all(|n| {
            ps.get(n)
                .is_some_and(|&s| s != PlanControlState::STATE_EXECUTING)
        });
        if stopped && ros_status().is_some_and(|s| s.phase == FormationStatus::PHASE_ABORTED) {
            break;
        }
        assert!(t0.elapsed() < SHORT, "team not stopped: {ps:?}");
        tokio::time::sleep(Duration::from_millis(200)).await;
    }

    // Load again (Start possible), then a link cut of lauv_3 in the simulator.
    b.click("#btn-load").await;
    b.wait_js(
        "LOADED again with Start enabled",
        SHORT,
        "return document.getElementById('phase').dataset.phase === 'LOADED' && !document.getElementById('btn-start').disabled;",
    )
    .await;
    team.sim("lauv_3")
        .unwrap()
        .inject(SimFault::LinkDrop { duration_s: 60.0 })
        .await
        .unwrap();
    let cut = b
        .wait_js(
            "grey light, banner, Start disabled",
            SHORT,
            r#"const light = document.querySelector('#team-table tr[data-vehicle=lauv_3] [data-light]').dataset.light;
               const banner = document.getElementById('banner');
               const start = document.getElementById('btn-start');
               return {ok: light === 'grey' && !banner.hidden && banner.textContent.includes('lauv_3') && start.disabled
                           && document.getElementById('reason-start').textContent.includes('lauv_3'),
                       light, banner: banner.textContent, reason: document.getElementById('reason-start').textContent};"#,
        )
        .await;
    eprintln!("link cut: {cut}");
    b.wait_js(
        "a LINK_LOST event in the log",
        SHORT,
        "return Array.from(document.querySelectorAll('#events .k-LINK_LOST')).some((e) => e.textContent.includes('lauv_3'));",
    )
    .await;
    b.screenshot(&artefacts().join("5-execute-link-lost.png"))
        .await;
    b.click("#tab-team").await;
    b.screenshot(&artefacts().join("6-team-link-lost.png"))
        .await;
    // The commands were logged with the client's address.
    let cmds = lock(&state).snapshot(unix_now()).commands;
    assert!(
        cmds.iter()
            .any(|c| c.action == "start" && c.ok && c.client.starts_with("127.0.0.1:")),
        "{cmds:?}"
    );
    assert_no_page_errors(&b).await;
    b.quit().await;
    let _ = stop_tx.send(());
    let _ = tokio::time::timeout(Duration::from_secs(10), coord).await;
}

/// Benchmark (run by hand, not a timed test: nothing is asserted on speed):
/// 20 simulated vehicles flying a formation with the coordinator's status at
/// 10 Hz; one browser on the Execute view. Prints the WebSocket bytes per second
/// to that client (yardstick: the /formation/status CDR bytes per second the
/// same run publishes) and the page's frame time from the Performance API
/// (yardstick: the 16.7 ms budget of a 60 Hz display).
///
/// `cargo test --test console_e2e -- --ignored --nocapture bench_`
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
#[ignore = "benchmark: run by hand"]
async fn bench_20_vehicles_websocket_bytes_and_frame_time() {
    use imc_ros2::ros::coordinator::AutostartOptions;
    if !browser_available() {
        return;
    }
    let d = dds_domain::lease();
    let mut yaml = String::from("name: bench20\nteam:\n  - { name: lauv_1, role: master }\n");
    for i in 2..=20 {
        let k = (i / 2) as f64 * 20.0;
        let east = if i % 2 == 0 { k } else { -k };
        yaml += &format!("  - {{ name: lauv_{i}, role: slave, east: {east}, north: 0.0 }}\n");
    }
    yaml += "waypoints:\n  - { lat: 41.18518, lon: -8.7062 }\n  - { lat: 41.18608, lon: -8.7062 }\n\
             speed: 1.0\nconstraints:\n  epsilon: { metres: 8.0 }\n  d_min: 5.0\n";
    let mission = Mission::from_yaml(&yaml).unwrap();
    mission.validate().unwrap();
    let _team = SimulatedTeam::start(
        create_context(DdsSettings::localhost(d)).unwrap(),
        &mission,
        30.0,
    )
    .await
    .unwrap();
    let y = yaml.clone();
    let coord = tokio::spawn(async move {
        let ctx = create_context(DdsSettings::localhost(d)).unwrap();
        let opts = CoordinatorOptions {
            mission: Some(y),
            autostart: Some(AutostartOptions {
                ready_timeout: 120.0,
                prepare_timeout: 240.0,
                time_limit: Some(400.0),
            }),
            ..CoordinatorOptions::default()
        };
        Coordinator::new(&ctx, opts)
            .unwrap()
            .run(std::future::pending())
            .await
    });
    let Console {
        addr, server, _ctx, ..
    } = start_console(d).await;
    let ros_ctx = create_context(DdsSettings::localhost(d)).unwrap();
    let view = ViewNode::start(&ros_ctx).unwrap();
    let b = Browser::start(1400, 900).await;
    b.goto(&format!("http://{addr}/#execute")).await;
    b.wait_js(
        "RUNNING with 20 vehicles",
        Duration::from_secs(400),
        "return document.getElementById('phase').dataset.phase === 'RUNNING' && S.snap.vehicles.length === 20;",
    )
    .await;
    let bytes = server.ws_bytes();
    let window = Duration::from_secs(30);
    let stats0 = b
        .js(
            "return Object.assign({}, window.__consoleStats, {rafGaps: []});",
            json!([]),
        )
        .await;
    let b0 = bytes.load(std::sync::atomic::Ordering::Relaxed);
    let s0 = view.state().statuses_received();
    let t0 = std::time::Instant::now();
    b.js(
        "window.__consoleStats.rafGaps = []; return true;",
        json!([]),
    )
    .await;
    tokio::time::sleep(window).await;
    let dt = t0.elapsed().as_secs_f64();
    let b1 = bytes.load(std::sync::atomic::Ordering::Relaxed);
    let s1 = view.state().statuses_received();
    let stats1 = b.js("return window.__consoleStats;", json!([])).await;
    b.screenshot(&artefacts().join("bench-20-vehicles.png"))
        .await;
    let status = view
        .state()
        .snapshot(imc_ros2::clock::monotonic_now())
        .0
        .status
        .unwrap();
    let status_cdr = cdr_encoding::to_vec::<_, byteorder::LittleEndian>(&status)
        .unwrap()
        .len() as f64;
    let status_hz = (s1 - s0) as f64 / dt;
    let ws_bps = (b1 - b0) as f64 / dt;
    let frames = stats1["frames"].as_f64().unwrap() - stats0["frames"].as_f64().unwrap();
    let render = stats1["renderMs"].as_f64().unwrap() - stats0["renderMs"].as_f64().unwrap();
    let mut gaps: Vec<f64> = stats1["rafGaps"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|v| v.as_f64())
        .collect();
    gaps.sort_by(f64::total_cmp);
    let p95 = gaps.get(gaps.len() * 95 / 100).copied().unwrap_or(f64::NAN);
    println!(
        "BENCH console 20 vehicles, {dt:.1} s window, phase {}:\n  \
         WebSocket to one client: {:.1} kB/s ({:.1} updates/s); yardstick /formation/status: \
         {:.1} kB/s ({status_hz:.1} Hz x {status_cdr:.0} B CDR) -> ratio {:.1}\n  \
         page frame (render) time: mean {:.2} ms, max {:.2} ms over {frames:.0} frames \
         ({:.1} frames/s); yardstick 16.7 ms (60 Hz) -> mean/budget {:.2}; rAF interval p95 {p95:.1} ms",
        status.phase,
        ws_bps / 1000.0,
        (stats1["updates"].as_f64().unwrap() - stats0["updates"].as_f64().unwrap()) / dt,
        status_hz * status_cdr / 1000.0,
        ws_bps / (status_hz * status_cdr),
        render / frames.max(1.0),
        stats1["renderMsMax"].as_f64().unwrap(),
        frames / dt,
        render / frames.max(1.0) / 16.7,
    );
    assert_no_page_errors(&b).await;
    b.quit().await;
    coord.abort();
}
