//! A simulated team in this process: one `lauv_sim` vehicle and one `imc_bridge`
//! node per mission member, so `formation_coordinator --simulate` runs a whole
//! mission alone, and the end-to-end tests drive the same pieces.
//!
//! Each vehicle starts at its lead-in point X heading for its first waypoint (so
//! the prepare phase is short), on an ephemeral loopback TCP port (no UDP, no
//! Announce: several teams can run at once). The bridges share one DDS
//! participant (as `imc_bridge --vehicles` does); the coordinator has its own.
//!
//! Scenario faults (a mission file's `faults:`) are applied here - the
//! coordinator never injects faults - through each sim's [`SimHandle::inject`],
//! at `at_s` seconds after `/formation/status` first reports the mission RUNNING.

use std::sync::Arc;
use std::time::Duration;

use futures::{StreamExt, pin_mut};
use ros2_client::{Context, Name, NodeName, NodeOptions};
use tokio::task::JoinHandle;
use tracing::{info, warn};

use crate::formation::Mission;
use crate::formation::plan::plan_team;
use crate::geo::bearing;
use crate::link;
use crate::ros::RosType;
use crate::ros::bridge::config::BridgeFile;
use crate::ros::bridge::{BridgeNode, NodeSettings};
use crate::ros::creation;
use crate::ros::msg::FormationStatus;
use crate::ros::qos;
use crate::sim::config::SimTeamVehicle;
use crate::sim::team::SimHandle;

use super::scenario::ScenarioFault;

/// Errors of the simulated team.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// The mission cannot be planned.
    #[error("mission: {0}")]
    Mission(String),
    /// A simulator could not start.
    #[error("lauv_sim {vehicle}: {reason}")]
    Sim {
        /// Vehicle.
        vehicle: String,
        /// Why.
        reason: String,
    },
    /// A bridge could not start.
    #[error("imc_bridge {vehicle}: {reason}")]
    Bridge {
        /// Vehicle.
        vehicle: String,
        /// Why.
        reason: String,
    },
}

/// First IMC address of the simulated vehicles (DUNE's lauv-simulator-1).
pub const FIRST_SIM_ID: u16 = 0x00D1;
/// First IMC address of the bridges (CCU range).
pub const FIRST_BRIDGE_ID: u16 = 0x4001;

/// The running simulated team. See the module documentation.
pub struct SimulatedTeam {
    context: Context,
    sims: Arc<Vec<SimHandle>>,
    names: Vec<String>,
    settings: Vec<NodeSettings>,
    bridges: Vec<Option<BridgeNode>>,
}

impl SimulatedTeam {
    /// Starts a sim and a bridge for each member of `mission` on `context`, the
    /// bridges' watchdog parking after `watchdog_timeout_s` without status.
    pub async fn start(
        context: Context,
        mission: &Mission,
        watchdog_timeout_s: f64,
    ) -> Result<SimulatedTeam, SimulateError> {
        let team = plan_team(mission).map_err(|e| SimulateError::Mission(e.to_string()))?;
        let mut sims = Vec::with_capacity(team.members.len());
        let mut names = Vec::with_capacity(team.members.len());
        let mut yaml =
            format!("bridge:\n  watchdog:\n    timeout_s: {watchdog_timeout_s}\nvehicles:\n");
        for (i, m) in team.members.iter().enumerate() {
            let offset = u16::try_from(i).unwrap_or(u16::MAX);
            let a = m.path.waypoints().first().copied().unwrap_or(m.lead_in);
            let mut c = SimTeamVehicle::new(
                &format!("lauv-sim-{}", m.name),
                FIRST_SIM_ID.saturating_add(offset),
                m.lead_in.lat_deg(),
                m.lead_in.lon_deg(),
            );
            c.heading_deg = bearing(m.lead_in, a).to_degrees();
            c.tcp_port = 0;
            c.udp_port = None;
            c.announce_ports = Vec::new();
            c.boot_time_s = 0.5;
            let sim = SimHandle::spawn(&c, None)
                .await
                .map_err(|e| SimulateError::Sim {
                    vehicle: m.name.clone(),
                    reason: e.to_string(),
                })?;
            yaml.push_str(&format!(
                "  - name: {}\n    link: tcp://{}\n    bridge_imc_id: {}\n    vehicle_imc_id: {}\n",
                m.name,
                sim.tcp_addr(),
                FIRST_BRIDGE_ID.saturating_add(offset),
                sim.imc_id()
            ));
            info!(
                "simulated {} (lauv_sim at {}) starts at its lead-in point",
                m.name,
                sim.tcp_addr()
            );
            sims.push(sim);
            names.push(m.name.clone());
        }
        let settings = BridgeFile::from_yaml(&yaml)
            .and_then(|f| f.node_settings())
            .map_err(|e| SimulateError::Bridge {
                vehicle: "team".into(),
                reason: e.to_string(),
            })?;
        let mut t = SimulatedTeam {
            context,
            sims: Arc::new(sims),
            names,
            bridges: Vec::new(),
            settings,
        };
        for i in 0..t.names.len() {
            let b = t.spawn_bridge(i)?;
            t.bridges.push(Some(b));
        }
        Ok(t)
    }

    fn spawn_bridge(&self, i: usize) -> Result<BridgeNode, SimulateError> {
        let s = self.settings.get(i).cloned().ok_or(SimulateError::Bridge {
            vehicle: format!("#{i}"),
            reason: "no such member".into(),
        })?;
        let vehicle = s.name.clone();
        let handle = link::spawn(s.link.clone());
        BridgeNode::start(&self.context, s, handle).map_err(|e| SimulateError::Bridge {
            vehicle,
            reason: e.to_string(),
        })
    }

    /// Vehicle names, in team order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The simulator of a member.
    pub fn sim(&self, vehicle: &str) -> Option<&SimHandle> {
        let i = self.names.iter().position(|n| n == vehicle)?;
        self.sims.get(i)
    }

    /// Stops the bridge of `vehicle` (its node leaves the graph).
    pub fn stop_bridge(&mut self, vehicle: &str) {
        if let Some(i) = self.names.iter().position(|n| n == vehicle)
            && let Some(b) = self.bridges.get_mut(i)
        {
            *b = None;
        }
    }

    /// Starts the bridge of `vehicle` again (after [`Self::stop_bridge`]).
    pub fn start_bridge(&mut self, vehicle: &str) -> Result<(), SimulateError> {
        let Some(i) = self.names.iter().position(|n| n == vehicle) else {
            return Err(SimulateError::Bridge {
                vehicle: vehicle.into(),
                reason: "not a member".into(),
            });
        };
        let b = self.spawn_bridge(i)?;
        if let Some(slot) = self.bridges.get_mut(i) {
            *slot = Some(b);
        }
        Ok(())
    }

    /// Applies `faults` at their times after `/formation/status` first reports
    /// the mission RUNNING (the task ends after the last one).
    pub fn apply_faults(
        &self,
        faults: Vec<ScenarioFault>,
    ) -> Result<JoinHandle<()>, SimulateError> {
        let err = |e: &dyn std::fmt::Debug| SimulateError::Bridge {
            vehicle: "fault injector".into(),
            reason: format!("{e:?}"),
        };
        // Under the process's creation lock (RustDDS 0.15.1 security deadlock,
        // `ros::creation`).
        let (node, sub) = creation::one_at_a_time(|| {
            let mut node = self
                .context
                .new_node(
                    NodeName::new("/formation", "scenario_faults").map_err(|e| err(&e))?,
                    NodeOptions::new().enable_rosout(false),
                )
                .map_err(|e| err(&e))?;
            let topic = node
                .create_topic(
                    &Name::new("/formation", "status").map_err(|e| err(&e))?,
                    FormationStatus::type_name(),
                    &qos::telemetry(),
                )
                .map_err(|e| err(&e))?;
            let sub = node
                .create_subscription::<FormationStatus>(&topic, Some(qos::telemetry()))
                .map_err(|e| err(&e))?;
            Ok::<_, SimulateError>((node, sub))
        })?;
        let sims = self.sims.clone();
        let names = self.names.clone();
        let mut faults = faults;
        faults.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        Ok(tokio::spawn(async move {
            let _node = node;
            if faults.is_empty() {
                return;
            }
            {
                let stream = sub.async_stream();
                pin_mut!(stream);
                while let Some(r) = stream.next().await {
                    if matches!(r, Ok((ref s, _)) if s.phase == FormationStatus::PHASE_RUNNING) {
                        break;
                    }
                }
            }
            let t0 = tokio::time::Instant::now();
            for f in faults {
                tokio::time::sleep_until(t0 + Duration::from_secs_f64(f.at_s.max(0.0))).await;
                let Some(sim) = names
                    .iter()
                    .position(|n| *n == f.vehicle)
                    .and_then(|i| sims.get(i))
                else {
                    continue;
                };
                match sim.inject(f.fault.clone()).await {
                    Ok(()) => info!(
                        "scenario fault at +{:.1} s: {} {:?}",
                        f.at_s, f.vehicle, f.fault
                    ),
                    Err(e) => warn!("scenario fault on {} refused: {e}", f.vehicle),
                }
            }
        }))
    }
}
