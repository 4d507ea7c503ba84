//! End-to-end rig: a lauv_sim team with one real `imc_bridge` node per vehicle
//! (`SimulatedTeam`, as `formation_coordinator --simulate` runs it) and the
//! coordinator, all in this process over real DDS restricted to loopback (team
//! and coordinator on separate participants), plus the scenario's timed faults
//! applied through the sims' `SimHandle` at mission-relative times.
#![allow(dead_code, clippy::unwrap_used)]

use std::sync::{Arc, Mutex};

use futures::{StreamExt, pin_mut};
use imc_ros2::ros::RosType;
use imc_ros2::ros::coordinator::{
    AutostartOptions, Coordinator, CoordinatorOptions, MissionFile, RunResult, ScenarioFault,
    SimulatedTeam, Summary, parse_mission_file,
};
use imc_ros2::ros::msg::FormationEvent;
use imc_ros2::ros::participant::{DdsSettings, create_context};
use imc_ros2::ros::qos;
use ros2_client::{Context, Name, NodeName, NodeOptions};

/// Text of a file under config/missions/.
pub fn mission_text(rel: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("config/missions")
        .join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A scenario file of config/missions/scenarios/.
pub fn scenario(name: &str) -> (String, MissionFile) {
    let text = mission_text(&format!("scenarios/{name}.yaml"));
    let file = parse_mission_file(&text).unwrap();
    (text, file)
}

/// The simulated team (real `imc_bridge` nodes) and a listener context.
pub struct Rig {
    pub team: SimulatedTeam,
    pub ctx: Context,
    pub domain: u16,
}

/// One sim + bridge per member (watchdog `watchdog_s`), on loopback DDS `domain`.
pub async fn start_team(file: &MissionFile, domain: u16, watchdog_s: f64) -> Rig {
    let team = SimulatedTeam::start(
        create_context(DdsSettings::localhost(domain)).unwrap(),
        &file.mission,
        watchdog_s,
    )
    .await
    .unwrap();
    Rig {
        team,
        ctx: create_context(DdsSettings::localhost(domain)).unwrap(),
        domain,
    }
}

impl Rig {
    /// Applies `faults` after the coordinator reports RUNNING.
    pub fn apply_faults(&self, faults: Vec<ScenarioFault>) -> tokio::task::JoinHandle<()> {
        self.team.apply_faults(faults).unwrap()
    }

    /// Collects every `/formation/events` message (bridges' included) with its
    /// arrival time.
    pub fn events(&self) -> Arc<Mutex<Vec<(tokio::time::Instant, FormationEvent)>>> {
        let out = Arc::new(Mutex::new(Vec::new()));
        let mut node = self
            .ctx
            .new_node(
                NodeName::new("/test", "event_listener").unwrap(),
                NodeOptions::new().enable_rosout(false),
            )
            .unwrap();
        let topic = node
            .create_topic(
                &Name::new("/formation", "events").unwrap(),
                FormationEvent::type_name(),
                &qos::commands(),
            )
            .unwrap();
        let sub = node
            .create_subscription::<FormationEvent>(&topic, Some(qos::commands()))
            .unwrap();
        let o = out.clone();
        tokio::spawn(async move {
            let _node = node;
            let stream = sub.async_stream();
            pin_mut!(stream);
            while let Some(Ok((e, _))) = stream.next().await {
                o.lock().unwrap().push((tokio::time::Instant::now(), e));
            }
        });
        out
    }
}

/// Coordinator options for a headless run of `text`.
pub fn headless(text: &str, time_limit: f64) -> CoordinatorOptions {
    CoordinatorOptions {
        mission: Some(text.to_owned()),
        autostart: Some(AutostartOptions {
            ready_timeout: 40.0,
            prepare_timeout: 90.0,
            time_limit: Some(time_limit),
        }),
        ..CoordinatorOptions::default()
    }
}

/// Runs the coordinator on its own participant until it ends.
pub fn spawn_coordinator(
    domain: u16,
    opts: CoordinatorOptions,
) -> (
    tokio::task::JoinHandle<RunResult>,
    tokio::sync::oneshot::Sender<()>,
) {
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let h = tokio::spawn(async move {
        let ctx = create_context(DdsSettings::localhost(domain)).unwrap();
        let node = Coordinator::new(&ctx, opts).unwrap();
        node.run(async {
            let _ = rx.await;
        })
        .await
    });
    (h, tx)
}

/// Event kinds of a summary, in order.
pub fn kinds(s: &Summary) -> Vec<String> {
    s.events.iter().map(|e| e.kind.clone()).collect()
}

/// The first event of `kind` naming `vehicle` first (its time), if any.
pub fn first(s: &Summary, kind: &str, vehicle: Option<&str>) -> Option<f64> {
    s.events
        .iter()
        .find(|e| {
            e.kind == kind
                && vehicle.is_none_or(|v| e.vehicles.first().map(String::as_str) == Some(v))
        })
        .map(|e| e.t)
}

/// Prints the summary's event log (shown when a test fails).
pub fn dump(s: &Summary) {
    eprintln!("outcome {:?}, phases {:?}", s.outcome, s.phase_times);
    for e in &s.events {
        eprintln!("{:8.2} {:>20} {}", e.t, e.kind, e.text);
    }
}
