//! The console's ROS node: discovery, subscriptions and service calls.

use std::collections::HashSet;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use futures::{StreamExt, pin_mut};
use ros2_client::{
    Client, Context, Name, Node, NodeName, NodeOptions, QosProfile, ServiceMapping, ServiceTypeName,
};
use serde::de::DeserializeOwned;
use tokio::sync::mpsc;

use crate::console::api::{CommandReply, RosCall};
use crate::console::state::ConsoleState;
use crate::console::web::{CommandJob, CommandQueues, lock};
use crate::formation::validate::{MAX_MEMBERS, is_valid_name};
use crate::ros::RosType;
use crate::ros::creation;
use crate::ros::msg::{
    EstimatedState, FormationEvent, FormationStatus, LinkState, LoadMissionRequest,
    LoadMissionResponse, PlanControlState, TeamMemberRequest, TeamMemberResponse, VehicleState,
};
use crate::ros::qos;
use crate::ros::std_types::{TriggerRequest, TriggerResponse};

/// Node name (namespace `/`).
pub const NODE_NAME: &str = "formation_console";
/// How often the graph is scanned for new vehicles.
pub const DISCOVERY_PERIOD: Duration = Duration::from_secs(1);
/// Longest wait for a coordinator service to be matched, s.
pub const SERVICE_WAIT: Duration = Duration::from_secs(5);
/// Longest wait for a service's reply (load_mission waits for nothing on the
/// vehicles; the coordinator answers at once), s.
pub const CALL_TIMEOUT: Duration = Duration::from_secs(20);

/// Errors of the node.
#[derive(Debug, thiserror::Error)]
pub enum ConsoleNodeError {
    /// ros2-client refused to create something.
    #[error("cannot create {what}: {reason}")]
    Create {
        /// What.
        what: String,
        /// Why.
        reason: String,
    },
}

fn create<T>(what: &str, r: Result<T, impl std::fmt::Debug>) -> Result<T, ConsoleNodeError> {
    r.map_err(|e| ConsoleNodeError::Create {
        what: what.to_string(),
        reason: format!("{e:?}"),
    })
}

/// The vehicle of a bridge's link topic in DDS form (`rt/lauv_1/link` with a
/// LinkState type), if the name is a usable vehicle name.
pub fn vehicle_of_link_topic(dds_name: &str, type_name: &str) -> Option<String> {
    let v = dds_name.strip_prefix("rt/")?.strip_suffix("/link")?;
    (type_name.contains("LinkState") && is_valid_name(v)).then(|| v.to_owned())
}

type Clock = Arc<dyn Fn() -> f64 + Send + Sync>;
type Shared = Arc<Mutex<ConsoleState>>;

struct Clients {
    load: Client<LoadMissionRequest, LoadMissionResponse>,
    prepare: Client<TriggerRequest, TriggerResponse>,
    start: Client<TriggerRequest, TriggerResponse>,
    abort: Client<TriggerRequest, TriggerResponse>,
    replan: Client<TriggerRequest, TriggerResponse>,
    detach: Client<TeamMemberRequest, TeamMemberResponse>,
    attach: Client<TeamMemberRequest, TeamMemberResponse>,
}

fn client<Q, S>(
    node: &mut Node,
    name: &str,
    ty: ServiceTypeName,
) -> Result<Client<Q, S>, ConsoleNodeError>
where
    Q: ros2_client::Message + Clone + 'static,
    S: ros2_client::Message + 'static,
{
    let n = create("service name", Name::new("/formation", name))?;
    create(
        &format!("client /formation/{name}"),
        node.create_client::<Q, S>(
            ServiceMapping::Enhanced,
            &n,
            &ty,
            qos::service(),
            qos::service(),
        ),
    )
}

/// The running node (its loops run on the tokio runtime).
pub struct ConsoleNode;

impl ConsoleNode {
    /// Creates `/formation_console` on `context`, starts its loops on the
    /// current tokio runtime and returns where to send commands.
    pub fn start(
        context: &Context,
        state: Shared,
        clock: Clock,
    ) -> Result<CommandQueues, ConsoleNodeError> {
        // Under the process's creation lock (RustDDS 0.15.1 security deadlock,
        // `creation`).
        creation::one_at_a_time(|| Self::create(context, state, clock))
    }

    /// [`ConsoleNode::start`]'s body, run under the creation lock.
    fn create(
        context: &Context,
        state: Shared,
        clock: Clock,
    ) -> Result<CommandQueues, ConsoleNodeError> {
        let node_name = create("node name", NodeName::new("/", NODE_NAME))?;
        let mut node = create("node", context.new_node(node_name, NodeOptions::new()))?;
        let spinner = create("spinner", node.spinner())?;
        watch::<FormationStatus>(
            &mut node,
            "/formation",
            "status",
            qos::telemetry(),
            &state,
            &clock,
            String::new(),
            |st, _, m, now| st.on_status(m, now),
        )?;
        watch::<FormationEvent>(
            &mut node,
            "/formation",
            "events",
            qos::commands(),
            &state,
            &clock,
            String::new(),
            |st, _, m, now| st.on_event(&m, now),
        )?;
        let trigger = || ServiceTypeName::new("std_srvs", "Trigger");
        let member = || ServiceTypeName::new(crate::ros::msg::PACKAGE, "TeamMember");
        let clients = Arc::new(Clients {
            load: client(
                &mut node,
                "load_mission",
                ServiceTypeName::new(crate::ros::msg::PACKAGE, "LoadMission"),
            )?,
            prepare: client(&mut node, "prepare", trigger())?,
            start: client(&mut node, "start", trigger())?,
            abort: client(&mut node, "abort", trigger())?,
            replan: client(&mut node, "replan", trigger())?,
            detach: client(&mut node, "detach", member())?,
            attach: client(&mut node, "attach", member())?,
        });
        tokio::spawn(async move {
            if let Err(e) = creation::spin(spinner).await {
                tracing::warn!("formation_console spinner ended: {e:?}");
            }
        });
        let (abort_tx, abort_rx) = mpsc::channel::<CommandJob>(16);
        tokio::spawn(abort_loop(clients.clone(), abort_rx));
        let (tx, mut rx) = mpsc::channel::<CommandJob>(16);
        let context = context.clone();
        tokio::spawn(async move {
            let mut subscribed: HashSet<String> = HashSet::new();
            let mut tick = tokio::time::interval(DISCOVERY_PERIOD);
            loop {
                tokio::select! {
                    _ = tick.tick() => {
                        // New vehicles' topics, under the creation lock (`creation`).
                        creation::one_at_a_time(|| {
                            discover(&context, &mut node, &mut subscribed, &state, &clock)
                        });
                    }
                    job = rx.recv() => {
                        let Some(job) = job else { return };
                        // The web side gave up on it and told the operator it failed:
                        // it must not run late.
                        if job.reply.is_closed() {
                            tracing::warn!(client = %job.client, "command dropped: its caller stopped waiting");
                            continue;
                        }
                        let reply = execute(&node, &clients, &job.plan.calls).await;
                        tracing::info!(client = %job.client, ok = reply.ok, "{}", reply.message);
                        let _ = job.reply.send(reply);
                    }
                }
            }
        });
        Ok(CommandQueues {
            normal: tx,
            abort: abort_tx,
        })
    }
}

/// Carries out Abort jobs as they come, beside the loop that runs the other
/// commands one at a time (an Abort never waits behind one of them). No wait for
/// discovery: `/formation/abort` was found long before, or the call times out
/// with a message.
async fn abort_loop(clients: Arc<Clients>, mut rx: mpsc::Receiver<CommandJob>) {
    while let Some(job) = rx.recv().await {
        if job.reply.is_closed() {
            continue;
        }
        let reply = match tokio::time::timeout(
            CALL_TIMEOUT,
            clients.abort.async_call_service(TriggerRequest::default()),
        )
        .await
        {
            Ok(Ok(r)) => CommandReply {
                ok: r.success,
                message: r.message,
                errors: Vec::new(),
            },
            Ok(Err(e)) => CommandReply::refused(format!("/formation/abort: {e:?}")),
            Err(_) => CommandReply::refused("/formation/abort: no reply in time"),
        };
        tracing::info!(client = %job.client, ok = reply.ok, "abort: {}", reply.message);
        let _ = job.reply.send(reply);
    }
}

fn discover(
    context: &Context,
    node: &mut Node,
    subscribed: &mut HashSet<String>,
    state: &Shared,
    clock: &Clock,
) {
    for t in context.discovered_topics() {
        let Some(v) = vehicle_of_link_topic(&t.name, &t.type_name) else {
            continue;
        };
        if subscribed.contains(&v) || subscribed.len() >= MAX_MEMBERS {
            continue;
        }
        match subscribe_vehicle(node, &v, state, clock) {
            Ok(()) => {
                tracing::info!("vehicle {v} found");
                lock(state).add_vehicle(&v);
                subscribed.insert(v);
            }
            Err(e) => tracing::warn!("vehicle {v}: {e}"),
        }
    }
}

fn subscribe_vehicle(
    node: &mut Node,
    v: &str,
    state: &Shared,
    clock: &Clock,
) -> Result<(), ConsoleNodeError> {
    let ns = format!("/{v}");
    let imc = format!("/{v}/imc");
    watch::<LinkState>(
        node,
        &ns,
        "link",
        qos::latched(),
        state,
        clock,
        v.to_owned(),
        |st, v, m, now| st.on_link(v, &m, now),
    )?;
    watch::<VehicleState>(
        node,
        &imc,
        "vehicle_state",
        qos::latched(),
        state,
        clock,
        v.to_owned(),
        |st, v, m, _| st.on_vehicle_state(v, &m),
    )?;
    watch::<PlanControlState>(
        node,
        &imc,
        "plan_control_state",
        qos::latched(),
        state,
        clock,
        v.to_owned(),
        |st, v, m, _| st.on_plan_state(v, &m),
    )?;
    // Best effort matches any telemetry writer, as the coordinator does.
    watch::<EstimatedState>(
        node,
        &imc,
        "estimated_state",
        qos::telemetry().reliability_best_effort(),
        state,
        clock,
        v.to_owned(),
        |st, v, m, now| st.on_estimated_state(v, &m, now),
    )?;
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn watch<M: DeserializeOwned + RosType + Send + Sync + 'static>(
    node: &mut Node,
    ns: &str,
    base: &str,
    qos: QosProfile,
    state: &Shared,
    clock: &Clock,
    vehicle: String,
    apply: fn(&mut ConsoleState, &str, M, f64),
) -> Result<(), ConsoleNodeError> {
    let what = format!("{ns}/{base}");
    let name = create(&what, Name::new(ns, base))?;
    let topic = create(&what, node.create_topic(&name, M::type_name(), &qos))?;
    let sub = create(&what, node.create_subscription::<M>(&topic, Some(qos)))?;
    let state = state.clone();
    let clock = clock.clone();
    tokio::spawn(async move {
        let stream = sub.async_stream();
        pin_mut!(stream);
        while let Some(r) = stream.next().await {
            match r {
                Ok((m, _)) => {
                    let now = clock();
                    apply(&mut lock(&state), &vehicle, m, now);
                }
                // A sample that does not decode is dropped; the stream goes on.
                Err(e) => tracing::debug!("{what}: bad sample: {e:?}"),
            }
        }
    });
    Ok(())
}

async fn call<Q, S>(node: &Node, c: &Client<Q, S>, name: &str, req: Q) -> Result<S, String>
where
    Q: ros2_client::Message + Clone + 'static,
    S: ros2_client::Message + 'static,
{
    if tokio::time::timeout(SERVICE_WAIT, c.wait_for_service(node))
        .await
        .is_err()
    {
        return Err(format!(
            "/formation/{name} is not available (is the coordinator running?)"
        ));
    }
    match tokio::time::timeout(CALL_TIMEOUT, c.async_call_service(req)).await {
        Ok(Ok(r)) => Ok(r),
        Ok(Err(e)) => Err(format!("/formation/{name}: {e:?}")),
        Err(_) => Err(format!("/formation/{name}: no reply in time")),
    }
}

/// Carries out `calls` in order, stopping at the first failure.
async fn execute(node: &Node, c: &Clients, calls: &[RosCall]) -> CommandReply {
    let mut done = Vec::new();
    for rc in calls {
        let r = match rc {
            RosCall::LoadMission(yaml) => call(
                node,
                &c.load,
                "load_mission",
                LoadMissionRequest {
                    mission_yaml: yaml.clone(),
                },
            )
            .await
            .map(|r| {
                if r.success {
                    (true, "mission loaded".to_owned())
                } else {
                    (false, format!("rejected: {}", r.errors.join("; ")))
                }
            }),
            RosCall::Trigger(name) => {
                let client = match *name {
                    "prepare" => &c.prepare,
                    "start" => &c.start,
                    "abort" => &c.abort,
                    "replan" => &c.replan,
                    other => {
                        return CommandReply {
                            ok: false,
                            message: format!("console: no such coordinator trigger {other:?}"),
                            errors: Vec::new(),
                        };
                    }
                };
                call(node, client, name, TriggerRequest::default())
                    .await
                    .map(|r| (r.success, r.message))
            }
            RosCall::Detach(v) | RosCall::Attach(v) => {
                let (client, name) = if matches!(rc, RosCall::Detach(_)) {
                    (&c.detach, "detach")
                } else {
                    (&c.attach, "attach")
                };
                call(node, client, name, TeamMemberRequest { vehicle: v.clone() })
                    .await
                    .map(|r| (r.success, format!("{name} {v}: {}", r.message)))
            }
        };
        match r {
            Ok((true, msg)) => done.push(msg),
            Ok((false, msg)) | Err(msg) => {
                done.push(msg);
                return CommandReply {
                    ok: false,
                    message: done.join("; "),
                    errors: Vec::new(),
                };
            }
        }
    }
    CommandReply {
        ok: true,
        message: done.join("; "),
        errors: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vehicles_come_from_bridge_link_topics_only() {
        let lt = "imc_ros_msgs::msg::dds_::LinkState_";
        assert_eq!(
            vehicle_of_link_topic("rt/lauv_1/link", lt),
            Some("lauv_1".into())
        );
        assert_eq!(vehicle_of_link_topic("rt/lauv_1/fix", lt), None);
        assert_eq!(
            vehicle_of_link_topic("rt/lauv_1/link", "std_msgs::msg::dds_::String_"),
            None
        );
        assert_eq!(vehicle_of_link_topic("rt/a/b/link", lt), None);
        assert_eq!(vehicle_of_link_topic("rq/x/link", lt), None);
    }
}
