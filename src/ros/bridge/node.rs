//! The async bridge node: creates the ROS entities of one vehicle and runs its
//! loops (telemetry, link state and diagnostics, services, coordinator channel,
//! watchdog). Every loop only moves messages; decisions are in the pure modules:
//! [`super::translate`] (packets to messages), [`super::submission`] (what may reach
//! the vehicle and how a request ended), [`super::answers`] (what each interface
//! replies), [`super::park`] (how to park), [`super::watchdog`], [`super::fence`]
//! (breach), [`super::freshness`] (replays), [`super::requests`] (ids and routing),
//! [`super::params`] (run-time changes), [`super::status`] (diagnostics).

use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use ros2_client::action::{ActionServerQosPolicies, GoalEndStatus, GoalId};
use ros2_client::{
    ActionTypeName, Context, Name, Node, NodeName, NodeOptions, Publisher, ServiceMapping,
    ServiceTypeName,
};
use serde::Serialize;
use tokio::task::JoinHandle;

use crate::clock::{self, epoch_now};
use crate::imc;
use crate::link::{self, LinkHandle};
use crate::ros::RosType;
use crate::ros::action::{ActionHost, Incoming, goal_hex};
use crate::ros::creation;
use crate::ros::imc_mirror::RequestError;
use crate::ros::msg;
use crate::ros::param_services::{self, ApplyHook};
use crate::ros::qos;
use crate::ros::std_types::{
    DiagnosticArray, NavSatFix, NavSatStatus, Odometry, RosHeader, StdString, Time, TriggerRequest,
    TriggerResponse,
};
use crate::ros::tf;
use crate::ros::viz_types::TFMessage;

use crate::ros::backoff::ReceiveBackoff;

use super::answers;
use super::audit::{self, AuditJournal, AuditRecord, Disposition, ForwardOutcome, Graph};
use super::config::NodeSettings;
use super::execute::{self, PlanFollower};
use super::fence::BreachMonitor;
use super::freshness::{self, CoordinatorClock, JUDGE_POLL, Judged};
use super::params::{self, BridgeLiveParams};
use super::park::{self, PARK_PLAN_ID, Reason};
use super::requests::{Client, Refusal, RequestIds, Source, guid_hex, participant_of};
use super::status::{self, BridgeFacts};
use super::submission::{self, Submitted};
use super::translate::{Output, Translator};
use super::validate;
use super::watchdog::Watchdog;

/// Errors creating a bridge node.
#[derive(Debug, thiserror::Error)]
pub enum BridgeError {
    /// A ROS name could not be built (bad vehicle name or topic).
    #[error("bad ROS name {name:?}: {reason}")]
    Name {
        /// The name.
        name: String,
        /// Why.
        reason: String,
    },
    /// ros2-client / RustDDS refused to create an entity.
    #[error("cannot create {what}: {reason}")]
    Create {
        /// Which entity.
        what: String,
        /// Why.
        reason: String,
    },
}

fn name(ns: &str, base: &str) -> Result<Name, BridgeError> {
    Name::new(ns, base).map_err(|e| BridgeError::Name {
        name: format!("{ns}/{base}"),
        reason: format!("{e:?}"),
    })
}

/// `n` after the process's `-r from:=to` rules ([`crate::ros::remap`]).
fn remapped(node: &Node, n: &Name) -> Result<Name, BridgeError> {
    crate::ros::remap::resolve(node, n).map_err(|reason| BridgeError::Name {
        name: n.to_string(),
        reason,
    })
}

fn create<T>(what: &str, r: Result<T, impl std::fmt::Debug>) -> Result<T, BridgeError> {
    r.map_err(|e| BridgeError::Create {
        what: what.to_string(),
        reason: format!("{e:?}"),
    })
}

fn publisher<T: RosType + Serialize>(
    node: &mut Node,
    topic: &Name,
    qos: ros2_client::QosProfile,
) -> Result<Publisher<T>, BridgeError> {
    let what = format!("topic {topic:?}");
    let topic = &remapped(node, topic)?;
    let t = create(&what, node.create_topic(topic, T::type_name(), &qos))?;
    create(&what, node.create_publisher::<T>(&t, Some(qos)))
}

fn now_header(frame_id: &str) -> RosHeader {
    RosHeader {
        stamp: Time::from_secs_f64(epoch_now()),
        frame_id: frame_id.to_string(),
    }
}

fn publish<T: Serialize + std::fmt::Debug>(p: &Publisher<T>, what: &str, m: T) {
    if let Err(e) = p.publish(m) {
        tracing::debug!("publish {what}: {e:?}");
    }
}

struct Pubs {
    estimated_state: Publisher<msg::EstimatedState>,
    vehicle_state: Publisher<msg::VehicleState>,
    plan_control_state: Publisher<msg::PlanControlState>,
    plan_control_reply: Publisher<msg::PlanControl>,
    fix: Publisher<NavSatFix>,
    odom: Publisher<Odometry>,
    link: Publisher<msg::LinkState>,
    diagnostics: Publisher<DiagnosticArray>,
    events: Publisher<msg::FormationEvent>,
    raw: Option<Publisher<msg::ImcRaw>>,
    audit: Publisher<StdString>,
    tf: Option<TfPubs>,
}

/// TF output of one bridge node (as a tf2_ros broadcaster pair of one node).
struct TfPubs {
    /// `/tf`: `<v>/odom -> <v>/base_link` with every odom message.
    dynamic: Publisher<TFMessage>,
    /// `/tf_static`: `map -> <v>/odom`, once the origin is known.
    fixed: Publisher<TFMessage>,
    /// `/<prefix>map_origin`: the origin of `map` (latched NavSatFix), so other
    /// processes (the coordinator) can place their frames in `map`.
    origin: Publisher<NavSatFix>,
}

struct Shared {
    translator: Translator,
    watchdog: Watchdog,
    breach: BreachMonitor,
    /// The vehicle's last PlanControlState: executing, plan id.
    plan_state: (bool, String),
    clock: CoordinatorClock,
    facts: BridgeFacts,
    /// The static transform and the origin were published.
    static_sent: bool,
    /// The settings `set_parameters` may change while the node runs.
    live: BridgeLiveParams,
    /// The vehicle's IMC request-id space (see [`super::requests`]).
    ids: RequestIds,
    /// ROS node names per DDS participant (for the audit trail).
    graph: Graph,
}

struct Inner {
    name: String,
    /// rosout, so ROS tools see the bridge's warnings too.
    logger: ros2_client::NodeLoggingHandle,
    settings: NodeSettings,
    link: LinkHandle,
    pubs: Pubs,
    shared: Mutex<Shared>,
    journal: Mutex<AuditJournal>,
    /// The vehicle's last PlanControlState (the `execute_plan` goals follow it).
    plan_control_state: tokio::sync::watch::Sender<Option<msg::PlanControlState>>,
}

impl Inner {
    fn shared(&self) -> std::sync::MutexGuard<'_, Shared> {
        // A panic while holding the lock cannot leave Shared inconsistent in a
        // harmful way (plain values), so keep going.
        self.shared.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// A running bridge node; dropping it stops its loops.
pub struct BridgeNode {
    name: String,
    tasks: Vec<JoinHandle<()>>,
    _node: Node,
}

impl Drop for BridgeNode {
    fn drop(&mut self) {
        for t in &self.tasks {
            t.abort();
        }
    }
}

impl BridgeNode {
    /// Creates the node `/<vehicle>/imc_bridge` on `context` and starts its loops
    /// on the current tokio runtime. `link` is the vehicle's IMC link.
    pub fn start(
        context: &Context,
        settings: NodeSettings,
        link: LinkHandle,
    ) -> Result<BridgeNode, BridgeError> {
        // Every entity of the node is created under the process's creation lock,
        // and the spinner's own readers too (RustDDS 0.15.1 security deadlock,
        // `creation`).
        creation::one_at_a_time(|| Self::create(context, settings, link))
    }

    /// [`BridgeNode::start`]'s body, run under the creation lock.
    fn create(
        context: &Context,
        settings: NodeSettings,
        link: LinkHandle,
    ) -> Result<BridgeNode, BridgeError> {
        let vname = settings.name.clone();
        let ns = format!("/{vname}");
        let node_name = NodeName::new(&ns, &settings.node_name).map_err(|e| BridgeError::Name {
            name: ns.clone(),
            reason: format!("{e:?}"),
        })?;
        let mut node = create(
            "node",
            context.new_node(
                node_name,
                // Our own parameter services (descriptions, ranges, refusals).
                NodeOptions::new()
                    .enable_rosout(true)
                    .start_parameter_services(false),
            ),
        )?;
        let spinner = create("spinner", node.spinner())?;

        let pubs = Pubs {
            estimated_state: publisher(
                &mut node,
                &name("imc", "estimated_state")?,
                qos::telemetry(),
            )?,
            vehicle_state: publisher(&mut node, &name("imc", "vehicle_state")?, qos::latched())?,
            plan_control_state: publisher(
                &mut node,
                &name("imc", "plan_control_state")?,
                qos::latched(),
            )?,
            plan_control_reply: publisher(
                &mut node,
                &name("imc", "plan_control_reply")?,
                qos::commands(),
            )?,
            fix: publisher(&mut node, &name("", "fix")?, qos::telemetry())?,
            odom: publisher(&mut node, &name("", "odom")?, qos::telemetry())?,
            link: publisher(&mut node, &name("", "link")?, qos::latched())?,
            diagnostics: publisher(&mut node, &name("/", "diagnostics")?, qos::telemetry())?,
            events: publisher(&mut node, &name("/formation", "events")?, qos::commands())?,
            audit: publisher(&mut node, &name("imc", "audit")?, qos::commands())?,
            raw: if settings.publish_raw {
                Some(publisher(
                    &mut node,
                    &name("imc", "raw")?,
                    qos::telemetry(),
                )?)
            } else {
                None
            },
            tf: if settings.publish_tf {
                let origin_topic = format!("/{}map_origin", settings.frames.prefix);
                let origin_name = Name::parse(&origin_topic).map_err(|e| BridgeError::Name {
                    name: origin_topic.clone(),
                    reason: format!("{e:?}"),
                })?;
                Some(TfPubs {
                    dynamic: publisher(&mut node, &name("/", "tf")?, qos::tf())?,
                    fixed: publisher(&mut node, &name("/", "tf_static")?, qos::tf_static())?,
                    origin: publisher(&mut node, &origin_name, qos::latched())?,
                })
            } else {
                None
            },
        };

        let request_topic = create(
            "topic imc/plan_control_request",
            node.create_topic(
                &remapped(&node, &name("imc", "plan_control_request")?)?,
                msg::PlanControl::type_name(),
                &qos::commands(),
            ),
        )?;
        let requests = create(
            "subscription imc/plan_control_request",
            node.create_subscription::<msg::PlanControl>(&request_topic, Some(qos::commands())),
        )?;
        let status_name =
            Name::parse(&settings.watchdog.status_topic).map_err(|e| BridgeError::Name {
                name: settings.watchdog.status_topic.clone(),
                reason: format!("{e:?}"),
            })?;
        let status_topic = create(
            "topic formation status",
            node.create_topic(
                &remapped(&node, &status_name)?,
                msg::FormationStatus::type_name(),
                &qos::telemetry(),
            ),
        )?;
        let statuses = create(
            "subscription formation status",
            node.create_subscription::<msg::FormationStatus>(&status_topic, Some(qos::telemetry())),
        )?;

        let pc_server = create(
            "service plan_control",
            node.create_server::<msg::PlanControlRequest, msg::PlanControlResponse>(
                ServiceMapping::Enhanced,
                &remapped(&node, &name("", "plan_control")?)?,
                &ServiceTypeName::new(msg::PACKAGE, "PlanControl"),
                qos::service(),
                qos::service(),
            ),
        )?;
        let trigger = |node: &mut Node, base: &str| {
            let n = remapped(node, &name("", base)?)?;
            create(
                &format!("service {base}"),
                node.create_server::<TriggerRequest, TriggerResponse>(
                    ServiceMapping::Enhanced,
                    &n,
                    &ServiceTypeName::new("std_srvs", "Trigger"),
                    qos::service(),
                    qos::service(),
                ),
            )
        };
        // Remapped like every topic and service (`-r execute_plan:=...`).
        let execute_plan_name = remapped(&node, &name("", "execute_plan")?)?;
        let execute_plan = create(
            "action execute_plan",
            node.create_action_server::<
                msg::ExecutePlanGoal,
                msg::ExecutePlanResult,
                msg::ExecutePlanFeedback,
            >(
                ServiceMapping::Enhanced,
                &execute_plan_name,
                &ActionTypeName::new(msg::PACKAGE, "ExecutePlan"),
                action_qos(),
            ),
        )?;
        let abort_server = trigger(&mut node, "abort")?;
        let stop_server = trigger(&mut node, "stop_plan")?;

        let journal = AuditJournal::open(settings.audit_journal.as_deref()).map_err(|e| {
            BridgeError::Create {
                what: format!(
                    "audit journal {}",
                    settings
                        .audit_journal
                        .as_deref()
                        .unwrap_or(std::path::Path::new(""))
                        .display()
                ),
                reason: e.to_string(),
            }
        })?;
        let graph_events = node.status_receiver();
        let timeout = Duration::try_from_secs_f64(settings.watchdog.timeout_s)
            .unwrap_or(Duration::from_secs(5));
        let table = Arc::new(Mutex::new(params::table(&settings)));
        let inner = Arc::new(Inner {
            name: vname.clone(),
            logger: node.logging_handle(),
            shared: Mutex::new(Shared {
                translator: Translator::sharing(
                    &vname,
                    settings.origin.clone(),
                    settings.frames.clone(),
                    settings.publish_raw,
                ),
                watchdog: Watchdog::new(vname.clone(), timeout),
                breach: BreachMonitor::default(),
                plan_state: (false, String::new()),
                clock: CoordinatorClock::default(),
                facts: BridgeFacts::default(),
                static_sent: false,
                live: BridgeLiveParams::from_settings(&settings),
                ids: RequestIds::new(settings.max_in_flight),
                graph: Graph::default(),
            }),
            journal: Mutex::new(journal),
            plan_control_state: tokio::sync::watch::Sender::new(None),
            settings,
            link,
            pubs,
        });

        let mut tasks = vec![tokio::spawn(async move {
            if let Err(e) = creation::spin(spinner).await {
                tracing::warn!("spinner ended: {e:?}");
            }
        })];
        let hook_inner = inner.clone();
        let apply: ApplyHook = Arc::new(move |batch| apply_parameters(&hook_inner, batch));
        tasks.extend(param_services::spawn(&mut node, table, apply).map_err(|e| {
            BridgeError::Create {
                what: "parameter services".into(),
                reason: e,
            }
        })?);
        tasks.push(tokio::spawn(telemetry_loop(inner.clone())));
        if let Some(events) = graph_events {
            tasks.push(tokio::spawn(graph_loop(inner.clone(), events)));
        }
        tasks.push(tokio::spawn(link_loop(inner.clone())));
        tasks.push(tokio::spawn(coordinator_loop(inner.clone(), requests)));
        tasks.push(tokio::spawn(status_loop(inner.clone(), statuses)));
        tasks.push(tokio::spawn(plan_control_service(inner.clone(), pc_server)));
        tasks.push(tokio::spawn(execute_plan_loop(
            inner.clone(),
            Arc::new(ActionHost::new(
                execute_plan,
                &execute_plan_name.to_string(),
            )),
        )));
        tasks.push(tokio::spawn(trigger_service(
            inner.clone(),
            abort_server,
            Trigger::Abort,
        )));
        tasks.push(tokio::spawn(trigger_service(
            inner,
            stop_server,
            Trigger::StopPlan,
        )));
        tracing::info!("imc_bridge {ns}: started");
        Ok(BridgeNode {
            name: vname,
            tasks,
            _node: node,
        })
    }

    /// The vehicle name (namespace without the slash).
    pub fn name(&self) -> &str {
        &self.name
    }
}

// ---------------------------------------------------------------- audit

/// Follows `ros_discovery_info`: which ROS nodes each DDS participant holds.
async fn graph_loop(
    inner: Arc<Inner>,
    events: impl futures::Stream<Item = ros2_client::NodeEvent>,
) {
    use futures::StreamExt;
    let mut events = std::pin::pin!(events);
    while let Some(e) = events.next().await {
        if let ros2_client::NodeEvent::ParticipantEntities(p) = e {
            let gid = p.gid();
            let bytes = gid.as_bytes();
            let participant = guid_hex(&bytes[..bytes.len().min(12)]);
            let nodes = p.nodes().iter().map(|n| n.fully_qualified_name()).collect();
            inner.shared().graph.update(participant, nodes);
        }
    }
}

/// The audit record of a command of `client` (completed by the caller).
fn audit_base(
    inner: &Inner,
    client: &Client,
    op: String,
    plan_id: &str,
    received: f64,
) -> AuditRecord {
    let nodes = inner.shared().graph.nodes(&participant_of(&client.guid));
    AuditRecord::arrived(&inner.name, client, nodes, op, plan_id, received)
}

/// Appends `r` to the journal and publishes it on `imc/audit`.
fn audit(inner: &Inner, mut r: AuditRecord) {
    r.time = epoch_now();
    let line = r.to_line();
    let written = inner
        .journal
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .append(&line);
    if let Err(e) = written {
        tracing::error!("{}: audit journal: {e}", inner.name);
    }
    publish(&inner.pubs.audit, "imc/audit", StdString { data: line });
}

// ---------------------------------------------------------------- telemetry

/// Makes accepted `set_parameters` values take effect, all of them or none (the
/// table checked their types and ranges); refuses a batch that breaks a
/// cross-check.
fn apply_parameters(
    inner: &Inner,
    batch: &[(String, ros2_client::ParameterValue)],
) -> Result<(), String> {
    let mut sh = inner.shared();
    let (live, timeout) = sh.live.changed(batch, &inner.settings)?;
    sh.watchdog.set_timeout(timeout);
    sh.live = live;
    for (name, value) in batch {
        tracing::info!("{}: parameter {name} set to {value:?}", inner.name);
    }
    Ok(())
}

async fn telemetry_loop(inner: Arc<Inner>) {
    let mut rx = inner.link.subscribe();
    loop {
        match rx.recv().await {
            Ok(pkt) => on_packet(&inner, &pkt),
            Err(tokio::sync::broadcast::error::RecvError::Lagged(n)) => {
                tracing::warn!("{}: telemetry lagged, {n} packets skipped", inner.name);
            }
            Err(tokio::sync::broadcast::error::RecvError::Closed) => break,
        }
    }
}

fn on_packet(inner: &Arc<Inner>, pkt: &imc::Packet) {
    // Through DUNE's TCP server other systems' packets arrive too: once the
    // vehicle is known, only its own packets are the vehicle's state.
    let vehicle = inner.link.state().borrow().vehicle_imc_id;
    let outputs = inner.shared().translator.translate(pkt, vehicle);
    let p = &inner.pubs;
    for o in outputs {
        match o {
            Output::EstimatedState(m) => {
                publish(&p.estimated_state, "estimated_state", m);
                fence_check(inner);
            }
            Output::Fix(m) => publish(&p.fix, "fix", m),
            Output::Odom(m) => {
                if let Some(t) = &p.tf {
                    publish_static_once(inner, t, m.header.stamp);
                    let transforms = vec![tf::odom_transform(&m)];
                    publish(&t.dynamic, "/tf", TFMessage { transforms });
                }
                publish(&p.odom, "odom", *m)
            }
            Output::VehicleState(m) => publish(&p.vehicle_state, "vehicle_state", m),
            Output::PlanControlState(m) => {
                inner.shared().plan_state = (
                    m.state == msg::PlanControlState::STATE_EXECUTING,
                    m.plan_id.clone(),
                );
                inner.plan_control_state.send_replace(Some(m.clone()));
                publish(&p.plan_control_state, "plan_control_state", m);
            }
            Output::PlanControlReply(mut m) => {
                // Rewritten for the client whose request it answers (request identity).
                let to_us =
                    answers::addressed_to_bridge(&pkt.header, inner.link.own_imc_id(), vehicle);
                inner.shared().ids.route(&mut m, to_us);
                publish(&p.plan_control_reply, "plan_control_reply", m)
            }
            Output::Raw(m) => {
                if let Some(raw) = &p.raw {
                    publish(raw, "imc/raw", m);
                }
            }
        }
    }
}

/// Publishes `map -> <v>/odom` on `/tf_static` and the map origin, once: when
/// the first odom message shows the origin is known. (Latched: late joiners
/// get them from the DDS history, as from tf2_ros's static broadcaster.)
fn publish_static_once(inner: &Inner, t: &TfPubs, stamp: Time) {
    let (origin, frames) = {
        let mut sh = inner.shared();
        if sh.static_sent {
            return;
        }
        let Some(o) = sh.translator.odom_origin() else {
            return;
        };
        sh.static_sent = true;
        (o, sh.translator.frames().clone())
    };
    let names = &inner.settings.frames;
    // The odom origin is the map origin (one per process): the transform is
    // the identity, computed rather than assumed.
    let transform = tf::static_transform(stamp, &names.map(), origin, &frames.odom, origin);
    publish(
        &t.fixed,
        "/tf_static",
        TFMessage {
            transforms: vec![transform],
        },
    );
    publish(
        &t.origin,
        "map_origin",
        NavSatFix {
            header: RosHeader {
                stamp,
                frame_id: names.map(),
            },
            status: NavSatStatus {
                status: NavSatStatus::STATUS_NO_FIX,
                service: 0,
            },
            latitude: origin.lat_deg(),
            longitude: origin.lon_deg(),
            altitude: origin.height,
            position_covariance: [0.0; 9],
            position_covariance_type: NavSatFix::COVARIANCE_TYPE_UNKNOWN,
        },
    );
    tracing::info!(
        "{}: TF {} -> {} published; map origin {:.7}, {:.7}, {:.2} m",
        inner.name,
        names.map(),
        frames.odom,
        origin.lat_deg(),
        origin.lon_deg(),
        origin.height
    );
}

// ---------------------------------------------------------- link + diagnostics

async fn link_loop(inner: Arc<Inner>) {
    let mut state_rx = inner.link.state();
    let mut last = state_rx.borrow().clone();
    publish_link(&inner, &last);
    let mut diag_tick = tokio::time::interval(Duration::from_secs(1));
    let mut watchdog_tick = tokio::time::interval(Duration::from_millis(100));
    loop {
        tokio::select! {
            changed = state_rx.changed() => {
                if changed.is_err() {
                    break;
                }
                let now = state_rx.borrow_and_update().clone();
                if status::significant_change(&last, &now) {
                    publish_link(&inner, &now);
                    if last.connected != now.connected || last.up != now.up {
                        tracing::info!("{}: link connected={} up={}", inner.name, now.connected, now.up);
                        let level = if now.up { ros2_client::ros2::LogLevel::Info } else { ros2_client::ros2::LogLevel::Warn };
                        ros2_client::rosout!(inner.logger, level, "link to the vehicle: connected={} up={}", now.connected, now.up);
                    }
                }
                last = now;
            }
            _ = diag_tick.tick() => {
                let s = state_rx.borrow().clone();
                publish_link(&inner, &s);
                let facts = {
                    let sh = inner.shared();
                    BridgeFacts { watchdog_armed: sh.watchdog.armed(), ..sh.facts.clone() }
                };
                publish(&inner.pubs.diagnostics, "/diagnostics", DiagnosticArray {
                    header: now_header(""),
                    status: vec![status::diagnostic_status(&inner.name, &s, &facts)],
                });
            }
            _ = watchdog_tick.tick() => {
                let trip = {
                    let mut sh = inner.shared();
                    if sh.live.watchdog_enabled { sh.watchdog.poll(clock::monotonic_now()) } else { None }
                };
                if let Some(trip) = trip {
                    let reason = Reason::CoordinatorLost {
                        status_topic: inner.settings.watchdog.status_topic.clone(),
                        silent_for_s: trip.silent_for_s,
                    };
                    park(&inner, &reason);
                }
            }
        }
    }
}

fn publish_link(inner: &Inner, s: &link::LinkSnapshot) {
    let m = status::link_state(&inner.name, inner.link.own_imc_id(), s, now_header(""));
    publish(&inner.pubs.link, "link", m);
}

/// The vehicle's new position against its operating area: park it once per
/// excursion outside while it executes a plan (not the bridge's park plan).
fn fence_check(inner: &Arc<Inner>) {
    let breach = {
        let mut sh = inner.shared();
        let Some(p) = sh.translator.position() else {
            return;
        };
        let (executing, plan_id) = sh.plan_state.clone();
        sh.breach
            .on_position(&inner.settings.fence, p, executing, &plan_id, PARK_PLAN_ID)
    };
    if let Some(b) = breach {
        park(inner, &Reason::GeofenceBreach(b));
    }
}

/// Parks the vehicle (the watchdog's action, decided by [`park::decide`]) and says why:
/// log, rosout, event, diagnostics.
fn park(inner: &Arc<Inner>, reason: &Reason) {
    let position = inner.shared().translator.position();
    let park::Park {
        request,
        text,
        event_kind: kind,
    } = park::decide(reason, &inner.settings.watchdog, position, now_header(""));
    tracing::warn!("{}: {text}", inner.name);
    ros2_client::rosout!(inner.logger, ros2_client::ros2::LogLevel::Warn, "{text}");
    inner.shared().facts.parked = Some(text.clone());
    publish(
        &inner.pubs.events,
        "/formation/events",
        msg::FormationEvent {
            header: now_header(""),
            kind,
            vehicles: vec![inner.name.clone()],
            text,
        },
    );
    let inner = inner.clone();
    tokio::spawn(async move {
        let client = Client::bridge(Source::Watchdog, "imc_bridge/watchdog");
        let wait = service_wait(&inner, 0.0);
        match submit(&inner, client, &request, wait).await {
            Submitted::Replied(o) => tracing::warn!(
                "{}: park request answered: {}",
                inner.name,
                o.final_reply.info.to_string_lossy()
            ),
            other => tracing::error!("{}: park request failed: {}", inner.name, other.info()),
        }
    });
}

// ------------------------------------------------- the one command entry point

/// **The** way a PlanControl reaches this bridge's vehicle: submits `request` on behalf of
/// `client` and waits at most `wait` for its final reply.
///
/// Every source goes through here - the `imc/plan_control_request` topic, the
/// `plan_control` and `stop_plan` services, the watchdog, and any ROS action server added
/// later (it must use this function, not the link). It validates the request (nothing
/// invalid reaches the vehicle), allocates the IMC request id from the vehicle's id space
/// (never the caller's id, see [`super::requests`]), binds it to `client` so the vehicle's
/// replies published on `imc/plan_control_reply` carry the client's own id and identity,
/// enforces the per-vehicle limit of requests in flight, and forwards the request with
/// acknowledgement and retries. The caller turns the result into its interface's answer
/// ([`super::answers`]). The decisions are [`super::submission`]'s; this is their order.
///
/// Every submission is recorded in the audit trail ([`super::audit`]) when it ends.
async fn submit(
    inner: &Inner,
    client: Client,
    request: &msg::PlanControl,
    wait: Duration,
) -> Submitted {
    let mut record = audit_base(
        inner,
        &client,
        audit::op_name(request.op),
        &request.plan_id,
        epoch_now(),
    );
    let (result, imc_id) = forward(inner, client, request, wait).await;
    result.audit(&mut record, imc_id);
    audit(inner, record);
    result
}

/// [`submit`] without the audit: the result, and the IMC id if one was allocated.
async fn forward(
    inner: &Inner,
    client: Client,
    request: &msg::PlanControl,
    wait: Duration,
) -> (Submitted, Option<u16>) {
    if let Err(refusal) = submission::check_client_name(&client) {
        inner.shared().facts.rejected_requests += 1;
        return (refusal, None);
    }
    let mut imc_pc = match checked(inner, request, submission::fenced(client.source)) {
        Ok(p) => p,
        Err(e) => return (submission::invalid(&e), None),
    };
    if !inner.link.state().borrow().connected {
        return (submission::not_connected(), None);
    }
    let imc_id = {
        let mut sh = inner.shared();
        match sh.ids.allocate(client, request.op, clock::monotonic_now()) {
            Ok(id) => id,
            Err(refusal) => {
                sh.facts.rejected_requests += 1;
                drop(sh);
                if matches!(refusal, Refusal::TooMany { .. }) {
                    ros2_client::rosout!(
                        inner.logger,
                        ros2_client::ros2::LogLevel::Warn,
                        "request refused: {refusal}"
                    );
                }
                return (submission::refused(&refusal), None);
            }
        }
    };
    imc_pc.request_id = imc_id;
    let result = tokio::time::timeout(wait, inner.link.plan_control(imc_pc)).await;
    inner.shared().ids.finish(imc_id, clock::monotonic_now());
    (
        submission::from_link(result.ok(), imc_id, wait),
        Some(imc_id),
    )
}

/// [`submission::check_request`] on the live limits and the vehicle's last position;
/// a refusal is counted and said on rosout.
fn checked(
    inner: &Inner,
    pc: &msg::PlanControl,
    fenced: bool,
) -> Result<imc::PlanControl, RequestError> {
    let (limits, position) = {
        let sh = inner.shared();
        (sh.live.limits.clone(), sh.translator.position())
    };
    submission::check_request(pc, &limits, &inner.settings.fence, position, fenced).inspect_err(
        |e| {
            inner.shared().facts.rejected_requests += 1;
            ros2_client::rosout!(
                inner.logger,
                ros2_client::ros2::LogLevel::Warn,
                "request rejected: {e}"
            );
        },
    )
}

/// A DDS GUID as `client_guid` text.
fn gid_hex(gid: ros2_client::Gid) -> String {
    let bytes = gid.as_bytes();
    guid_hex(&bytes[..bytes.len().min(16)])
}

// ------------------------------------------------- coordinator channel + status

/// Most topic requests waiting (freshness judgement or reply) at once; beyond, a request
/// is refused at once (bounded work for a flood).
const MAX_TOPIC_PENDING: usize = 64;

async fn coordinator_loop(
    inner: Arc<Inner>,
    requests: ros2_client::Subscription<msg::PlanControl>,
) {
    let pending = Arc::new(tokio::sync::Semaphore::new(MAX_TOPIC_PENDING));
    let mut errors = ReceiveBackoff::default();
    loop {
        match requests.async_take().await {
            Ok((pc, info)) => {
                errors.reset();
                let client = Client {
                    source: Source::Topic,
                    guid: gid_hex(info.publisher_gid()),
                    name: pc.client.clone(),
                    own_request_id: Some(pc.request_id),
                };
                let Ok(permit) = pending.clone().try_acquire_owned() else {
                    let text = format!(
                        "rejected by imc_bridge: {MAX_TOPIC_PENDING} topic requests already pending"
                    );
                    let mut r = audit_base(
                        &inner,
                        &client,
                        audit::op_name(pc.op),
                        &pc.plan_id,
                        epoch_now(),
                    );
                    r.reason = text.clone();
                    audit(&inner, r);
                    publish_failure(&inner, &pc, &client, text);
                    continue;
                };
                let inner = inner.clone();
                tokio::spawn(async move {
                    coordinator_request(&inner, pc, client).await;
                    drop(permit);
                });
            }
            Err(e) => {
                let delay = errors.next_delay();
                tracing::warn!(
                    "{}: imc/plan_control_request: {e:?} (retrying in {} ms)",
                    inner.name,
                    delay.as_millis()
                );
                tokio::time::sleep(delay).await;
            }
        }
    }
}

fn publish_failure(inner: &Inner, req: &msg::PlanControl, client: &Client, info: String) {
    tracing::warn!(
        "{}: imc/plan_control_request {} of {:?} failed: {info}",
        inner.name,
        req.request_id,
        client.name
    );
    let reply = answers::bridge_failure(req, client, 0, info, now_header(""));
    publish(&inner.pubs.plan_control_reply, "plan_control_reply", reply);
}

/// `Err(why)` for a request replayed from the coordinator's DDS history to this
/// (restarted) bridge: it is dropped without a reply (see [`super::freshness`]).
async fn fresh(inner: &Inner, pc: &msg::PlanControl) -> Result<(), String> {
    let stamp = pc.header.stamp.as_secs_f64();
    let arrived_at = Instant::now();
    let arrived = clock::time_at(arrived_at);
    loop {
        let verdict = inner.shared().clock.judge(stamp, arrived);
        match freshness::decide(verdict, arrived_at.elapsed(), pc.request_id) {
            Judged::Forward => return Ok(()),
            Judged::Wait => tokio::time::sleep(JUDGE_POLL).await,
            Judged::Drop(text) => {
                tracing::warn!("{}: {text}", inner.name);
                ros2_client::rosout!(inner.logger, ros2_client::ros2::LogLevel::Warn, "{text}");
                return Err(text);
            }
        }
    }
}

async fn coordinator_request(inner: &Inner, pc: msg::PlanControl, client: Client) {
    let received = epoch_now();
    if let Err(why) = fresh(inner, &pc).await {
        let mut r = audit_base(inner, &client, audit::op_name(pc.op), &pc.plan_id, received);
        r.action = Disposition::Dropped;
        r.reason = why;
        audit(inner, r);
        return;
    }
    if validate::check_plan_control(&pc, &inner.settings.limits).is_ok() {
        // Only a valid request is the coordinator's (it arms the watchdog for its sender).
        let mut sh = inner.shared();
        sh.watchdog
            .on_coordinator_request(clock::monotonic_now(), &participant_of(&client.guid));
        sh.facts.parked = None;
    }
    let wait = service_wait(inner, 0.0);
    let s = submit(inner, client.clone(), &pc, wait).await;
    if !matches!(s, Submitted::Replied(_) | Submitted::TimedOut { .. }) {
        tracing::warn!(
            "{}: imc/plan_control_request {} of {:?} failed: {}",
            inner.name,
            pc.request_id,
            client.name,
            s.info()
        );
    }
    // The vehicle's replies were published (routed to the client) by the telemetry loop.
    if let Some(reply) = answers::topic_answer(&pc, &client, &s, now_header("")) {
        publish(&inner.pubs.plan_control_reply, "plan_control_reply", reply);
    }
}

async fn status_loop(inner: Arc<Inner>, statuses: ros2_client::Subscription<msg::FormationStatus>) {
    let mut errors = ReceiveBackoff::default();
    loop {
        match statuses.async_take().await {
            Ok((s, info)) => {
                errors.reset();
                let now = clock::monotonic_now();
                let from = participant_of(&gid_hex(info.publisher_gid()));
                let stamp = s.header.stamp.as_secs_f64();
                let mut sh = inner.shared();
                if let Err(ahead_s) = sh.clock.on_status(stamp, now, epoch_now()) {
                    drop(sh);
                    tracing::warn!(
                        "{}: formation status ignored: stamped {ahead_s:.1} s in the future",
                        inner.name
                    );
                    continue;
                }
                if !sh.watchdog.on_status(&s, now, &from) {
                    tracing::debug!(
                        "{}: formation status of participant {from} ignored by the watchdog \
                         (not the coordinator of the mission)",
                        inner.name
                    );
                }
            }
            Err(e) => {
                let delay = errors.next_delay();
                tracing::debug!("{}: formation status: {e:?}", inner.name);
                tokio::time::sleep(delay).await;
            }
        }
    }
}

// ------------------------------------------------------------------ services

type PcServer = ros2_client::Server<msg::PlanControlRequest, msg::PlanControlResponse>;
type TriggerServer = ros2_client::Server<TriggerRequest, TriggerResponse>;

async fn plan_control_service(inner: Arc<Inner>, server: PcServer) {
    let server = Arc::new(server);
    let mut errors = ReceiveBackoff::default();
    loop {
        match server.async_receive_request().await {
            Ok((id, req)) => {
                errors.reset();
                let (inner, server) = (inner.clone(), server.clone());
                let client = Client {
                    source: Source::Service,
                    guid: gid_hex(id.writer_gid),
                    name: String::new(),
                    own_request_id: None,
                };
                tokio::spawn(async move {
                    let resp = plan_control_call(&inner, req, client).await;
                    if let Err(e) = server.async_send_response(id, resp).await {
                        tracing::warn!("{}: plan_control response: {e:?}", inner.name);
                    }
                });
            }
            Err(e) => {
                let delay = errors.next_delay();
                tracing::warn!("{}: plan_control request: {e:?}", inner.name);
                tokio::time::sleep(delay).await;
            }
        }
    }
}

fn service_wait(inner: &Inner, timeout: f64) -> Duration {
    submission::wait_for(timeout, inner.shared().live.request_timeout_s)
}

/// Runs one `plan_control` service call; always returns (never hangs).
async fn plan_control_call(
    inner: &Inner,
    req: msg::PlanControlRequest,
    client: Client,
) -> msg::PlanControlResponse {
    if let Err(refusal) = answers::check_service_timeout(req.timeout) {
        inner.shared().facts.rejected_requests += 1;
        return refusal;
    }
    let wait = service_wait(inner, req.timeout);
    let pc = answers::plan_control_of(req, now_header(""));
    response_of(
        inner,
        &pc,
        &client,
        submit(inner, client.clone(), &pc, wait).await,
    )
}

/// The service answer for a submission (a timeout is also published on the reply topic,
/// addressed to the caller, as before).
fn response_of(
    inner: &Inner,
    pc: &msg::PlanControl,
    client: &Client,
    s: Submitted,
) -> msg::PlanControlResponse {
    if let Submitted::Rejected(info) = &s {
        tracing::warn!("{}: plan_control rejected: {info}", inner.name);
    }
    let (response, reply) = answers::service_answer(pc, client, &s, now_header(""));
    if let Some(reply) = reply {
        publish(&inner.pubs.plan_control_reply, "plan_control_reply", reply);
    }
    response
}

#[derive(Clone, Copy)]
enum Trigger {
    Abort,
    StopPlan,
}

async fn trigger_service(inner: Arc<Inner>, server: TriggerServer, kind: Trigger) {
    let server = Arc::new(server);
    let mut errors = ReceiveBackoff::default();
    loop {
        match server.async_receive_request().await {
            Ok((id, _)) => {
                errors.reset();
                let (inner, server) = (inner.clone(), server.clone());
                let guid = gid_hex(id.writer_gid);
                tokio::spawn(async move {
                    let resp = match kind {
                        Trigger::Abort => abort_call(&inner, guid),
                        Trigger::StopPlan => stop_call(&inner, guid).await,
                    };
                    if let Err(e) = server.async_send_response(id, resp).await {
                        tracing::warn!("{}: trigger response: {e:?}", inner.name);
                    }
                });
            }
            Err(e) => {
                let delay = errors.next_delay();
                tracing::warn!("{}: trigger request: {e:?}", inner.name);
                tokio::time::sleep(delay).await;
            }
        }
    }
}

fn abort_call(inner: &Inner, guid: String) -> TriggerResponse {
    let client = Client {
        source: Source::Abort,
        guid,
        name: String::new(),
        own_request_id: None,
    };
    let mut r = audit_base(inner, &client, "ABORT".into(), "", epoch_now());
    let resp = send_abort(inner);
    if resp.success {
        r.action = Disposition::Forwarded;
        r.outcome = Some(ForwardOutcome::Success);
        r.info = resp.message.clone();
    } else {
        r.reason = resp.message.clone();
    }
    audit(inner, r);
    resp
}

fn send_abort(inner: &Inner) -> TriggerResponse {
    // IMC Abort has no reply: success means it was handed to a connected link
    // (VehicleState then shows ERROR, PlanControlState BLOCKED).
    let (connected, known) = {
        let s = inner.link.state();
        let s = s.borrow();
        (s.connected, s.vehicle_imc_id.is_some())
    };
    if let Err(refusal) = answers::check_abort(connected, known) {
        return refusal;
    }
    match inner.link.send(imc::Message::Abort(imc::Abort {})) {
        Ok(()) => {
            tracing::warn!("{}: Abort sent", inner.name);
            TriggerResponse {
                success: true,
                message: "Abort sent to the vehicle".into(),
            }
        }
        Err(e) => TriggerResponse {
            success: false,
            message: format!("imc_bridge: {e}"),
        },
    }
}

async fn stop_call(inner: &Inner, guid: String) -> TriggerResponse {
    let pc = msg::PlanControl {
        op: msg::PlanControl::OP_STOP,
        header: now_header(""),
        ..Default::default()
    };
    let client = Client {
        source: Source::StopPlan,
        guid,
        name: String::new(),
        own_request_id: None,
    };
    let wait = service_wait(inner, 0.0);
    let s = submit(inner, client.clone(), &pc, wait).await;
    let r = response_of(inner, &pc, &client, s);
    TriggerResponse {
        success: r.success,
        message: r.info,
    }
}

// ------------------------------------------------------------- execute_plan action

/// QoS of this project's action servers, as rcl_action's defaults: services and feedback Reliable +
/// Volatile, status Reliable + TransientLocal depth 1.
pub fn action_qos() -> ActionServerQosPolicies {
    ActionServerQosPolicies {
        goal_service: qos::service(),
        result_service: qos::service(),
        cancel_service: qos::service(),
        feedback_publisher: qos::telemetry(),
        status_publisher: qos::latched(),
    }
}

type PlanAction =
    ActionHost<msg::ExecutePlanGoal, msg::ExecutePlanResult, msg::ExecutePlanFeedback>;

/// The goal running on this vehicle, and how to cancel it (the canceling client).
struct RunningGoal {
    goal_id: GoalId,
    hex: String,
    cancel: Option<tokio::sync::oneshot::Sender<Client>>,
}

/// The running-goal slot (plain values behind the lock: a poisoned lock is consistent).
fn lock(r: &Mutex<Option<RunningGoal>>) -> std::sync::MutexGuard<'_, Option<RunningGoal>> {
    r.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Feedback period of a running goal (the task asks for at least 1 Hz).
const FEEDBACK_PERIOD: Duration = Duration::from_millis(500);

/// `/<v>/execute_plan`: one goal at a time (a second one is rejected, see
/// [`execute`]); every goal's START and every cancel's STOP go through [`submit`].
async fn execute_plan_loop(inner: Arc<Inner>, host: Arc<PlanAction>) {
    let running: Arc<Mutex<Option<RunningGoal>>> = Arc::new(Mutex::new(None));
    loop {
        match host.next().await {
            Incoming::Goal(g) => {
                let hex = goal_hex(&g.goal_id);
                let client = Client {
                    source: Source::Action,
                    guid: g.client_guid.clone(),
                    name: format!("execute_plan/{hex}"),
                    own_request_id: None,
                };
                let busy = lock(&running).as_ref().map(|r| r.hex.clone());
                let admitted = execute::admit(busy.as_deref())
                    .and_then(|()| execute::start_request(&g.goal))
                    .and_then(|mut pc| {
                        pc.header = now_header("");
                        checked(&inner, &pc, true)
                            .map(|_| pc)
                            .map_err(|e| format!("rejected by imc_bridge: {e}"))
                    });
                let pc = match admitted {
                    Ok(pc) => pc,
                    Err(why) => {
                        tracing::warn!("{}: execute_plan goal {hex} rejected: {why}", inner.name);
                        let plan = execute::start_request(&g.goal)
                            .map(|p| p.plan_id)
                            .unwrap_or_default();
                        let mut r = audit_base(&inner, &client, "START".into(), &plan, epoch_now());
                        r.reason = why;
                        audit(&inner, r);
                        host.reject(g);
                        continue;
                    }
                };
                if !host.accept(&g) {
                    continue;
                }
                let (cancel_tx, cancel_rx) = tokio::sync::oneshot::channel();
                *lock(&running) = Some(RunningGoal {
                    goal_id: g.goal_id,
                    hex: hex.clone(),
                    cancel: Some(cancel_tx),
                });
                let (inner, host, running) = (inner.clone(), host.clone(), running.clone());
                tokio::spawn(async move {
                    let (status, result) =
                        run_plan_goal(&inner, &host, g.goal_id, pc, client, cancel_rx).await;
                    tracing::info!(
                        "{}: execute_plan goal {hex} ended {status:?}: {}",
                        inner.name,
                        result.info
                    );
                    {
                        let mut r = lock(&running);
                        if r.as_ref().is_some_and(|r| r.goal_id == g.goal_id) {
                            *r = None;
                        }
                    }
                    host.finish(&g.goal_id, status, result);
                });
            }
            Incoming::Cancel(c) => {
                let canceler = Client {
                    source: Source::Action,
                    guid: c.client_guid.clone(),
                    name: "execute_plan/cancel".into(),
                    own_request_id: None,
                };
                let mut canceling = Vec::new();
                if let Some(r) = lock(&running).as_mut()
                    && c.goals.contains(&r.goal_id)
                    && let Some(tx) = r.cancel.take()
                    && tx.send(canceler).is_ok()
                {
                    canceling.push(r.goal_id);
                }
                host.answer_cancel(c, &canceling);
            }
        }
    }
}

/// Runs one accepted goal to its end: START, then the vehicle's plan state until the
/// plan ends or the goal is canceled (STOP). Returns the goal's end and result.
async fn run_plan_goal(
    inner: &Inner,
    host: &PlanAction,
    goal_id: GoalId,
    start: msg::PlanControl,
    client: Client,
    mut cancel: tokio::sync::oneshot::Receiver<Client>,
) -> (GoalEndStatus, msg::ExecutePlanResult) {
    let plan_id = start.plan_id.clone();
    let fail = |outcome: u8, info: String, request_id: u16| {
        let r = msg::ExecutePlanResult {
            outcome,
            info,
            plan_id: plan_id.clone(),
            request_id,
        };
        (GoalEndStatus::Aborted, r)
    };
    let mut states = inner.plan_control_state.subscribe();
    let wait = service_wait(inner, 0.0);
    let (request_id, start_info) = match submit(inner, client, &start, wait).await {
        Submitted::Replied(o) if o.final_reply.r#type == imc::PlanControlType::SUCCESS => (
            o.request_id,
            o.final_reply.info.to_string_lossy().into_owned(),
        ),
        Submitted::Replied(o) => {
            let info = o.final_reply.info.to_string_lossy().into_owned();
            return fail(msg::ExecutePlanResult::OUTCOME_FAILED, info, o.request_id);
        }
        Submitted::Rejected(why) => {
            return fail(msg::ExecutePlanResult::OUTCOME_REJECTED, why, 0);
        }
        Submitted::TimedOut {
            request_id, info, ..
        } => return fail(msg::ExecutePlanResult::OUTCOME_LINK, info, request_id),
        Submitted::Link(why) => return fail(msg::ExecutePlanResult::OUTCOME_LINK, why, 0),
    };
    // Only states received after the vehicle confirmed the START tell the plan's fate.
    states.borrow_and_update();
    let mut follower = PlanFollower::new(&plan_id);
    let mut tick = tokio::time::interval(FEEDBACK_PERIOD);
    loop {
        tokio::select! {
            changed = states.changed() => {
                if changed.is_err() {
                    return fail(msg::ExecutePlanResult::OUTCOME_LINK, "bridge stopping".into(), request_id);
                }
                let Some(s) = states.borrow_and_update().clone() else { continue };
                if let Some(ending) = follower.on_state(&s) {
                    host.feedback(goal_id, execute::feedback(&s));
                    let r = execute::ending_result(&ending, &plan_id, request_id, &start_info);
                    let status = if ending == execute::Ending::Completed {
                        GoalEndStatus::Succeeded
                    } else {
                        GoalEndStatus::Aborted
                    };
                    return (status, r);
                }
            }
            _ = tick.tick() => {
                let fb = states.borrow().as_ref().map(execute::feedback).unwrap_or_else(|| {
                    msg::ExecutePlanFeedback {
                        plan_id: plan_id.clone(),
                        progress: -1.0,
                        eta: -1,
                        man_type: msg::PlanControlState::MAN_TYPE_NONE,
                        ..Default::default()
                    }
                });
                host.feedback(goal_id, fb);
            }
            canceler = &mut cancel => {
                let Ok(canceler) = canceler else { continue };
                let stop = msg::PlanControl {
                    r#type: msg::PlanControl::TYPE_REQUEST,
                    op: msg::PlanControl::OP_STOP,
                    plan_id: plan_id.clone(),
                    header: now_header(""),
                    ..Default::default()
                };
                let s = submit(inner, canceler, &stop, wait).await;
                let confirmed = matches!(&s, Submitted::Replied(o)
                    if o.final_reply.r#type == imc::PlanControlType::SUCCESS);
                let (r, canceled) = execute::cancel_result(confirmed, &s.info(), &plan_id, request_id);
                let status = if canceled { GoalEndStatus::Canceled } else { GoalEndStatus::Aborted };
                return (status, r);
            }
        }
    }
}
