//! End-to-end rig: a lauv_sim team, one bridge per vehicle and the coordinator,
//! all in this process over real DDS restricted to loopback (each on its own
//! participant), plus the scenario's timed faults applied through the sims'
//! `SimHandle` at mission-relative times.
#![allow(dead_code, clippy::unwrap_used)]

pub mod fake_bridge;

use std::sync::Arc;
use std::time::Duration;

use futures::{StreamExt, pin_mut};
use imc_ros2::formation::plan::plan_team;
use imc_ros2::geo::bearing;
use imc_ros2::ros::RosType;
use imc_ros2::ros::coordinator::{
    AutostartOptions, Coordinator, CoordinatorOptions, MissionFile, RunResult, ScenarioFault,
    Summary, parse_mission_file,
};
use imc_ros2::ros::msg::FormationStatus;
use imc_ros2::ros::participant::{DdsSettings, create_context};
use imc_ros2::ros::qos;
use imc_ros2::sim::config::VehicleConfig;
use imc_ros2::sim::team::SimHandle;
use ros2_client::{Context, Name, NodeName, NodeOptions};

use fake_bridge::FakeBridge;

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

/// The simulated team and its bridges.
pub struct Rig {
    pub sims: Arc<Vec<SimHandle>>,
    pub names: Vec<String>,
    pub bridges: Vec<Option<FakeBridge>>,
    pub ctx: Context,
    pub domain: u16,
}

/// One sim per member, placed at its lead-in point X heading for A (so
/// prepare is short), on ephemeral loopback ports; one bridge each.
pub async fn start_team(file: &MissionFile, domain: u16) -> Rig {
    let team = plan_team(&file.mission).unwrap();
    let mut sims = Vec::new();
    let mut names = Vec::new();
    for (i, m) in team.members.iter().enumerate() {
        let a = m.path.waypoints()[0];
        let mut c = VehicleConfig::new(
            &format!("lauv-sim-{}", m.name),
            0x00D1 + i as u16,
            m.lead_in.lat_deg(),
            m.lead_in.lon_deg(),
        );
        c.heading_deg = bearing(m.lead_in, a).to_degrees();
        c.tcp_port = 0;
        c.udp_port = None;
        c.announce_ports = vec![];
        c.boot_time_s = 0.2;
        sims.push(SimHandle::spawn(&c, None).await.unwrap());
        names.push(m.name.clone());
    }
    let ctx = create_context(DdsSettings::localhost(domain)).unwrap();
    let bridges = names
        .iter()
        .zip(&sims)
        .enumerate()
        .map(|(i, (n, s))| Some(FakeBridge::spawn(&ctx, n, s, 0x4101 + i as u16)))
        .collect();
    Rig {
        sims: Arc::new(sims),
        names,
        bridges,
        ctx,
        domain,
    }
}

impl Rig {
    /// Restart the bridge of member `i` (drop it, wait, start a new one).
    pub async fn restart_bridge(&mut self, i: usize, down: Duration) {
        self.bridges[i] = None;
        tokio::time::sleep(down).await;
        self.bridges[i] = Some(FakeBridge::spawn(
            &self.ctx,
            &self.names[i],
            &self.sims[i],
            0x4101 + i as u16,
        ));
    }

    /// Applies `faults` at their times after the coordinator's status first
    /// shows the mission RUNNING.
    pub fn apply_faults(&self, faults: Vec<ScenarioFault>) -> tokio::task::JoinHandle<()> {
        let sims = self.sims.clone();
        let names = self.names.clone();
        let mut node = self
            .ctx
            .new_node(
                NodeName::new("/test", "fault_injector").unwrap(),
                NodeOptions::new().enable_rosout(false),
            )
            .unwrap();
        let topic = node
            .create_topic(
                &Name::new("/formation", "status").unwrap(),
                FormationStatus::type_name(),
                &qos::telemetry(),
            )
            .unwrap();
        let sub = node
            .create_subscription::<FormationStatus>(&topic, Some(qos::telemetry()))
            .unwrap();
        tokio::spawn(async move {
            let _node = node;
            {
                let stream = sub.async_stream();
                pin_mut!(stream);
                while let Some(Ok((s, _))) = stream.next().await {
                    if s.phase == FormationStatus::PHASE_RUNNING {
                        break;
                    }
                }
            }
            let t0 = tokio::time::Instant::now();
            let mut faults = faults;
            faults.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
            for f in faults {
                tokio::time::sleep_until(t0 + Duration::from_secs_f64(f.at_s)).await;
                let i = names.iter().position(|n| *n == f.vehicle).unwrap();
                sims[i].inject(f.fault.clone()).await.unwrap();
            }
        })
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
