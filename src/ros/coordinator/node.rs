//! The `formation_coordinator` ROS node: the IO around [`Core`]. One tokio task
//! per subscription and per service forwards into one loop that owns the core,
//! the node and the publishers; the loop ticks at the loop rate (publishing
//! `/formation/status`, the heartbeat the bridges' watchdog relies on).
//!
//! Topics and services (namespace `/formation`):
//! * `status` (FormationStatus, Reliable/Volatile depth 10) at the loop rate,
//!   also when idle; `events` (FormationEvent, Reliable/Volatile depth 50);
//!   `<vehicle>/path` (nav_msgs/Path, latched) for each member; `markers`
//!   (visualization_msgs/MarkerArray, latched, every 0.5 s: see [`super::markers`]);
//! * `/tf_static`: `map -> formation` (the paths' and markers' frame), once the
//!   bridges' `/map_origin` is heard (latched, tf2_ros's QoS);
//! * `load_mission` (imc_ros_msgs/srv/LoadMission), `prepare`, `start`, `abort`,
//!   `replan` (std_srvs/Trigger), `detach`, `attach` (imc_ros_msgs/srv/TeamMember);
//! * the `run_mission` action (imc_ros_msgs/action/RunMission, see
//!   [`super::mission_action`]).
//!
//! Per member it subscribes `/<vehicle>/imc/estimated_state` (best effort, so it
//! matches any telemetry writer), `imc/vehicle_state`, `imc/plan_control_state`
//! and `link` (latched), `imc/plan_control_reply` (Reliable depth 50), and
//! publishes its requests on `/<vehicle>/imc/plan_control_request` (Reliable depth 50).

use std::collections::{HashMap, HashSet};
use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use futures::{StreamExt, pin_mut};
use ros2_client::action::GoalId;
use ros2_client::{
    ActionTypeName, Context, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher,
    ServiceMapping, ServiceTypeName,
};
use serde::Serialize;
use serde::de::DeserializeOwned;
use tokio::sync::{mpsc, oneshot};
use tracing::{info, warn};

use crate::formation::controller::Phase;
use crate::geo::Wgs84;
use crate::ros::RosType;
use crate::ros::action::{ActionHost, CancelRequest, Incoming, NewGoal, goal_hex};
use crate::ros::backoff::ReceiveBackoff;
use crate::ros::creation;
use crate::ros::msg::{
    EstimatedState, FormationEvent, FormationStatus, LinkState, LoadMissionRequest,
    LoadMissionResponse, PlanControl, PlanControlState, RunMissionFeedback, RunMissionGoal,
    RunMissionResult, TeamMemberRequest, TeamMemberResponse, VehicleState,
};
use crate::ros::qos;
use crate::ros::std_types::{NavSatFix, Path, TriggerRequest, TriggerResponse};
use crate::ros::tf::{self, FrameNames};
use crate::ros::viz_types::{MarkerArray, TFMessage};

use super::autostart::{AutoAction, Autostart, AutostartOptions};
use super::core::{Core, CoreOptions};
use super::inbox::Inbox;
use super::journal::{Outcome, Summary};
use super::markers::MarkerView;
use super::mission_action;
use super::timing::LoopTiming;
use crate::clock;

/// Namespace of the node, its topics and services.
pub const NAMESPACE: &str = "/formation";
/// Node name.
pub const NODE_NAME: &str = "formation_coordinator";

/// Errors of the node.
#[derive(Debug, thiserror::Error)]
pub enum CoordinatorError {
    /// A DDS entity could not be created.
    #[error("cannot create {what}: {reason}")]
    Create {
        /// What.
        what: String,
        /// Why.
        reason: String,
    },
    /// The start-up mission was rejected.
    #[error("mission rejected:\n  {}", .0.join("\n  "))]
    Mission(Vec<String>),
    /// The loop rate is not in (0, 100] Hz.
    #[error("loop rate must be in (0, 100] Hz, got {0}")]
    Rate(f64),
}

fn create_err(what: impl Into<String>, e: impl std::fmt::Debug) -> CoordinatorError {
    CoordinatorError::Create {
        what: what.into(),
        reason: format!("{e:?}"),
    }
}

/// How the node runs.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinatorOptions {
    /// Control loop (and status) rate, Hz (default 10; the thesis ran 5).
    pub rate_hz: f64,
    /// Request follow-up and link supervision timeouts.
    pub core: CoreOptions,
    /// A mission file's text to load at start-up.
    pub mission: Option<String>,
    /// Headless: prepare, start, run to the end, then return.
    pub autostart: Option<AutostartOptions>,
    /// After a headless run ends, keep publishing status this long so the last
    /// requests (STOPs) and events reach their subscribers, s.
    pub linger_s: f64,
    /// Prepended to the frame ids (`map`, `formation`) and to `/map_origin`;
    /// the bridges' `tf.frame_prefix`.
    pub frame_prefix: String,
    /// Length of the vehicles' trails on `/formation/markers`, s.
    pub trail_s: f64,
    /// The bridges' limits and fences; missions exceeding them are refused at
    /// load (empty: not checked).
    pub envelopes: super::Envelopes,
    /// Read-only ROS parameters mirroring the executable's other start-up
    /// flags (see [`super::params`]); the run-time ones come from the fields above.
    pub startup_params: Vec<crate::ros::params::ParamSpec>,
}

impl Default for CoordinatorOptions {
    fn default() -> Self {
        CoordinatorOptions {
            rate_hz: 10.0,
            core: CoreOptions::default(),
            mission: None,
            autostart: None,
            linger_s: 1.0,
            frame_prefix: String::new(),
            trail_s: 600.0,
            envelopes: super::Envelopes::new(),
            startup_params: Vec::new(),
        }
    }
}

/// Longest wait, after a headless run ended, for the outcome of the last requests
/// (the final STOPs) before the summary is written anyway.
const SUMMARY_SETTLE: Duration = Duration::from_secs(2);

/// Result of a run that ended (headless, or on shutdown).
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// How the mission ended (`None` = no mission or not headless).
    pub outcome: Option<Outcome>,
    /// The mission summary (`None` = no mission was loaded).
    pub summary: Option<Summary>,
}

/// Most messages queued from the subscriptions (see [`Inbox`]).
pub const INBOX_CAPACITY: usize = 4096;

enum Inbound {
    Estimated(String, EstimatedState),
    Vehicle(String, VehicleState),
    PlanState(String, PlanControlState),
    Reply(String, PlanControl),
    Link(String, LinkState),
    MapOrigin(NavSatFix),
}

impl Inbound {
    /// Telemetry may be dropped under a flood (the next sample supersedes it); replies not.
    fn is_telemetry(&self) -> bool {
        !matches!(self, Inbound::Reply(..))
    }
}

#[derive(Debug, Clone, Copy)]
enum Trigger {
    Prepare,
    Start,
    Abort,
    Replan,
}

enum Op {
    Load(String, oneshot::Sender<LoadMissionResponse>),
    Trigger(Trigger, oneshot::Sender<TriggerResponse>),
    Member(bool, String, oneshot::Sender<TeamMemberResponse>),
    MissionGoal(NewGoal<RunMissionGoal>),
    MissionCancel(CancelRequest),
}

type MissionAction = ActionHost<RunMissionGoal, RunMissionResult, RunMissionFeedback>;

/// The `run_mission` goal being run.
struct MissionGoal {
    id: GoalId,
    auto: Autostart,
    last_feedback: f64,
}

struct MemberIo {
    plan_control: Publisher<PlanControl>,
    path: Publisher<Path>,
}

fn topic_name(namespace: &str, base: &str) -> Result<Name, CoordinatorError> {
    Name::new(namespace, base).map_err(|e| create_err(format!("name {namespace}/{base}"), e))
}

/// `name` after the process's `-r from:=to` rules ([`crate::ros::remap`]).
fn remapped(node: &Node, name: Name) -> Result<Name, CoordinatorError> {
    crate::ros::remap::resolve(node, &name).map_err(|e| create_err(format!("name {name}"), e))
}

fn publisher<M: Serialize + RosType>(
    node: &mut Node,
    namespace: &str,
    base: &str,
    qos: ros2_client::QosProfile,
) -> Result<Publisher<M>, CoordinatorError> {
    let name = remapped(node, topic_name(namespace, base)?)?;
    let topic = node
        .create_topic(&name, M::type_name(), &qos)
        .map_err(|e| create_err(format!("topic {namespace}/{base}"), e))?;
    node.create_publisher(&topic, Some(qos))
        .map_err(|e| create_err(format!("publisher {namespace}/{base}"), e))
}

fn subscribe<M: DeserializeOwned + RosType + Send + Sync + 'static>(
    node: &mut Node,
    vehicle: &str,
    base_ns: &str,
    base: &str,
    qos: ros2_client::QosProfile,
    tx: std::sync::Weak<Inbox<Inbound>>,
    wrap: fn(String, M) -> Inbound,
) -> Result<(), CoordinatorError> {
    let ns = if base_ns.is_empty() {
        format!("/{vehicle}")
    } else {
        format!("/{vehicle}/{base_ns}")
    };
    let name = remapped(node, topic_name(&ns, base)?)?;
    let topic = node
        .create_topic(&name, M::type_name(), &qos)
        .map_err(|e| create_err(format!("topic {ns}/{base}"), e))?;
    let sub = node
        .create_subscription::<M>(&topic, Some(qos))
        .map_err(|e| create_err(format!("subscription {ns}/{base}"), e))?;
    let vehicle = vehicle.to_owned();
    let base = base.to_owned();
    tokio::spawn(async move {
        let stream = sub.async_stream();
        pin_mut!(stream);
        let mut errors = ReceiveBackoff::default();
        while let Some(r) = stream.next().await {
            match r {
                Ok((m, _info)) => {
                    errors.reset();
                    let Some(inbox) = tx.upgrade() else {
                        return; // the node has stopped
                    };
                    if !inbox.push(wrap(vehicle.clone(), m)) && inbox.dropped().is_power_of_two() {
                        warn!(
                            "inbound flood: {} old telemetry samples dropped so far",
                            inbox.dropped()
                        );
                    }
                }
                // A sample that does not decode is dropped; the stream goes on, backing
                // off while the errors persist.
                Err(e) => {
                    warn!("{vehicle}: bad sample on {base}: {e:?}");
                    tokio::time::sleep(errors.next_delay()).await;
                }
            }
        }
    });
    Ok(())
}

/// Most operator operations (service calls) queued for the loop; more are refused.
pub const OPS_CAPACITY: usize = 16;
const BUSY: &str = "formation_coordinator: too many operations pending, try again";

fn busy_trigger() -> TriggerResponse {
    TriggerResponse {
        success: false,
        message: BUSY.into(),
    }
}

fn busy_member() -> TeamMemberResponse {
    TeamMemberResponse {
        success: false,
        message: BUSY.into(),
    }
}

fn serve<Req, Resp, F>(
    node: &mut Node,
    name: &str,
    type_name: ServiceTypeName,
    ops: mpsc::Sender<Op>,
    make: F,
    busy: fn() -> Resp,
) -> Result<(), CoordinatorError>
where
    Req: ros2_client::Message + Clone + Send + Sync + 'static,
    Resp: ros2_client::Message + Send + Sync + 'static,
    F: Fn(Req, oneshot::Sender<Resp>) -> Op + Send + 'static,
{
    let server = node
        .create_server::<Req, Resp>(
            ServiceMapping::Enhanced,
            &remapped(node, topic_name(NAMESPACE, name)?)?,
            &type_name,
            qos::service(),
            qos::service(),
        )
        .map_err(|e| create_err(format!("service {NAMESPACE}/{name}"), e))?;
    let name = name.to_owned();
    tokio::spawn(async move {
        let mut errors = ReceiveBackoff::default();
        loop {
            let (id, req) = match server.async_receive_request().await {
                Ok(x) => {
                    errors.reset();
                    x
                }
                Err(e) => {
                    warn!("service {name}: bad request: {e:?}");
                    tokio::time::sleep(errors.next_delay()).await;
                    continue;
                }
            };
            let (tx, rx) = oneshot::channel();
            let resp = match ops.try_send(make(req, tx)) {
                Ok(()) => match rx.await {
                    Ok(resp) => resp,
                    Err(_) => return,
                },
                // Bounded: an operation beyond the queue is refused, not queued.
                Err(mpsc::error::TrySendError::Full(_)) => {
                    warn!("service {name}: refused, {OPS_CAPACITY} operations already pending");
                    busy()
                }
                Err(mpsc::error::TrySendError::Closed(_)) => return,
            };
            if let Err(e) = server.async_send_response(id, resp).await {
                warn!("service {name}: cannot send the response: {e:?}");
            }
        }
    });
    Ok(())
}

/// The running node. Build with [`Coordinator::new`], drive with [`Coordinator::run`].
pub struct Coordinator {
    node: Node,
    opts: CoordinatorOptions,
    core: Core,
    status: Publisher<FormationStatus>,
    events: Publisher<FormationEvent>,
    members: HashMap<String, MemberIo>,
    inbound: Arc<Inbox<Inbound>>,
    ops: mpsc::Receiver<Op>,
    auto: Option<Autostart>,
    seen: std::cell::RefCell<HashMap<String, tokio::time::Instant>>,
    timing: LoopTiming,
    participant: rustdds::DomainParticipant,
    viz: Viz,
    /// Run-time parameters as `set_parameters` left them.
    live: Arc<std::sync::Mutex<super::params::CoordinatorLiveParams>>,
    run_mission: Arc<MissionAction>,
    mission_goal: Option<MissionGoal>,
}

/// The TF and marker output.
struct Viz {
    frames: FrameNames,
    markers: Publisher<MarkerArray>,
    tf_static: Publisher<TFMessage>,
    view: MarkerView,
    /// The bridges' map origin, once heard.
    map_origin: Option<Wgs84>,
    /// (map origin, formation origin) of the last `/tf_static` sent.
    tf_sent: Option<(Wgs84, Wgs84)>,
    /// When the markers were last published, s.
    last_markers: f64,
}

/// Markers period, s (>= 2 Hz).
const MARKERS_PERIOD_S: f64 = 0.5;

/// Subscribes the bridges' latched map origin.
fn subscribe_map_origin(
    node: &mut Node,
    frames: &FrameNames,
    tx: std::sync::Weak<Inbox<Inbound>>,
) -> Result<(), CoordinatorError> {
    let topic_text = format!("/{}map_origin", frames.prefix);
    let name = Name::parse(&topic_text).map_err(|e| create_err(topic_text.clone(), e))?;
    let name = remapped(node, name)?;
    let topic = node
        .create_topic(&name, NavSatFix::type_name(), &qos::latched())
        .map_err(|e| create_err(topic_text.clone(), e))?;
    let sub = node
        .create_subscription::<NavSatFix>(&topic, Some(qos::latched()))
        .map_err(|e| create_err(topic_text.clone(), e))?;
    tokio::spawn(async move {
        let stream = sub.async_stream();
        pin_mut!(stream);
        while let Some(r) = stream.next().await {
            match r {
                Ok((m, _)) => {
                    let Some(inbox) = tx.upgrade() else {
                        return;
                    };
                    inbox.push(Inbound::MapOrigin(m));
                }
                Err(e) => warn!("bad sample on {topic_text}: {e:?}"),
            }
        }
    });
    Ok(())
}

/// How long a bridge's request reader must have been discovered before the
/// first request is published to it.
pub const LISTEN_SETTLE: Duration = Duration::from_millis(1000);

impl Coordinator {
    /// Creates the node in `context` with its publishers and services, and loads
    /// the start-up mission (a rejected one is an error). Must run inside a tokio
    /// runtime (it spawns the spinner and the forwarding tasks).
    pub fn new(
        context: &Context,
        opts: CoordinatorOptions,
    ) -> Result<Coordinator, CoordinatorError> {
        // Every entity, the spinner's readers too, is created under the process's
        // creation lock (RustDDS 0.15.1 security deadlock, `creation`).
        creation::one_at_a_time(|| Self::create(context, opts))
    }

    /// [`Coordinator::new`]'s body, run under the creation lock.
    fn create(
        context: &Context,
        opts: CoordinatorOptions,
    ) -> Result<Coordinator, CoordinatorError> {
        if !(opts.rate_hz > 0.0 && opts.rate_hz <= 100.0) {
            return Err(CoordinatorError::Rate(opts.rate_hz));
        }
        let node_name =
            NodeName::new(NAMESPACE, NODE_NAME).map_err(|e| create_err("node name", e))?;
        let mut node = context
            .new_node(
                node_name,
                // Our own parameter services (descriptions, ranges, refusals).
                NodeOptions::new()
                    .enable_rosout(true)
                    .start_parameter_services(false),
            )
            .map_err(|e| create_err("node", e))?;
        let spinner = node.spinner().map_err(|e| create_err("spinner", e))?;
        let live = super::params::spawn(&mut node, &opts)
            .map_err(|e| create_err("parameter services", e))?;
        let status = publisher(&mut node, NAMESPACE, "status", qos::telemetry())?;
        let events = publisher(&mut node, NAMESPACE, "events", qos::commands())?;
        let (ops_tx, ops) = mpsc::channel(OPS_CAPACITY);
        let trigger = |t: Trigger| move |_: TriggerRequest, tx| Op::Trigger(t, tx);
        let std_trigger = || ServiceTypeName::new("std_srvs", "Trigger");
        serve(
            &mut node,
            "load_mission",
            ServiceTypeName::new(crate::ros::msg::PACKAGE, "LoadMission"),
            ops_tx.clone(),
            |r: LoadMissionRequest, tx| Op::Load(r.mission_yaml, tx),
            || LoadMissionResponse {
                success: false,
                errors: vec![BUSY.into()],
            },
        )?;
        serve(
            &mut node,
            "prepare",
            std_trigger(),
            ops_tx.clone(),
            trigger(Trigger::Prepare),
            busy_trigger,
        )?;
        serve(
            &mut node,
            "start",
            std_trigger(),
            ops_tx.clone(),
            trigger(Trigger::Start),
            busy_trigger,
        )?;
        serve(
            &mut node,
            "abort",
            std_trigger(),
            ops_tx.clone(),
            trigger(Trigger::Abort),
            busy_trigger,
        )?;
        serve(
            &mut node,
            "replan",
            std_trigger(),
            ops_tx.clone(),
            trigger(Trigger::Replan),
            busy_trigger,
        )?;
        let member_type = || ServiceTypeName::new(crate::ros::msg::PACKAGE, "TeamMember");
        serve(
            &mut node,
            "detach",
            member_type(),
            ops_tx.clone(),
            |r: TeamMemberRequest, tx| Op::Member(false, r.vehicle, tx),
            busy_member,
        )?;
        serve(
            &mut node,
            "attach",
            member_type(),
            ops_tx.clone(),
            |r: TeamMemberRequest, tx| Op::Member(true, r.vehicle, tx),
            busy_member,
        )?;
        let run_mission = run_mission_server(&mut node, ops_tx)?;
        let inbound = Arc::new(Inbox::new(INBOX_CAPACITY, Inbound::is_telemetry));
        tf::check_prefix(&opts.frame_prefix).map_err(|e| create_err("frame prefix", e))?;
        let frames = FrameNames::new(&opts.frame_prefix);
        subscribe_map_origin(&mut node, &frames, Arc::downgrade(&inbound))?;
        let viz = Viz {
            markers: publisher(&mut node, NAMESPACE, "markers", qos::latched())?,
            tf_static: publisher(&mut node, "/", "tf_static", qos::tf_static())?,
            view: MarkerView::new(&frames.formation(), opts.trail_s),
            frames,
            map_origin: None,
            tf_sent: None,
            last_markers: f64::NEG_INFINITY,
        };
        let timing = LoopTiming::new(1.0 / opts.rate_hz);
        let mut c = Coordinator {
            node,
            core: {
                let mut core = Core::new(opts.core);
                core.set_envelopes(opts.envelopes.clone());
                core
            },
            opts,
            status,
            events,
            members: HashMap::new(),
            inbound,
            ops,
            auto: None,
            seen: std::cell::RefCell::new(HashMap::new()),
            timing,
            participant: context.domain_participant(),
            viz,
            live,
            run_mission,
            mission_goal: None,
        };
        if let Some(text) = c.opts.mission.clone() {
            let now = clock::monotonic_now();
            c.load(&text, now).map_err(CoordinatorError::Mission)?;
            if let Some(a) = c.opts.autostart {
                c.auto = Some(Autostart::new(a, now));
            }
        }
        tokio::spawn(creation::spin(spinner));
        info!(
            "{NODE_NAME} up: {NAMESPACE}/status at {} Hz (the bridges' watchdog heartbeat)",
            c.opts.rate_hz
        );
        Ok(c)
    }

    fn load(&mut self, text: &str, now: f64) -> Result<String, Vec<String>> {
        let r = self.core.load_mission(text, now);
        match &r {
            Ok(_) => {
                if let Err(e) = self.ensure_members() {
                    warn!("{e}");
                }
                self.viz.view.clear();
                self.publish_viz(now, true);
                for (v, mut p) in self.core.paths(now) {
                    let frame = self.viz.frames.formation();
                    p.header.frame_id.clone_from(&frame);
                    for pose in &mut p.poses {
                        pose.header.frame_id.clone_from(&frame);
                    }
                    if let Some(io) = self.members.get(&v)
                        && let Err(e) = io.path.publish(p)
                    {
                        warn!("{v}: cannot publish the path: {e:?}");
                    }
                }
                if !self.core.faults().is_empty() {
                    info!(
                        "mission has {} scenario fault(s): applied only by a simulated team \
                         harness (--simulate), never by the coordinator",
                        self.core.faults().len()
                    );
                }
            }
            Err(errors) => {
                for e in errors {
                    warn!("load_mission rejected: {e}");
                }
            }
        }
        self.flush(now);
        r
    }

    fn ensure_members(&mut self) -> Result<(), CoordinatorError> {
        // A mission's topics are created while the process runs (`creation`).
        creation::one_at_a_time(|| self.create_members())
    }

    /// Creates the topics of the members that have none yet.
    fn create_members(&mut self) -> Result<(), CoordinatorError> {
        for v in self.core.vehicles() {
            if self.members.contains_key(&v) {
                continue;
            }
            let node = &mut self.node;
            let tx = &Arc::downgrade(&self.inbound);
            subscribe::<EstimatedState>(
                node,
                &v,
                "imc",
                "estimated_state",
                estimated_state_qos(),
                tx.clone(),
                Inbound::Estimated,
            )?;
            subscribe::<VehicleState>(
                node,
                &v,
                "imc",
                "vehicle_state",
                qos::latched(),
                tx.clone(),
                Inbound::Vehicle,
            )?;
            subscribe::<PlanControlState>(
                node,
                &v,
                "imc",
                "plan_control_state",
                qos::latched(),
                tx.clone(),
                Inbound::PlanState,
            )?;
            subscribe::<PlanControl>(
                node,
                &v,
                "imc",
                "plan_control_reply",
                qos::commands(),
                tx.clone(),
                Inbound::Reply,
            )?;
            subscribe::<LinkState>(
                node,
                &v,
                "",
                "link",
                qos::latched(),
                tx.clone(),
                Inbound::Link,
            )?;
            let plan_control = publisher(
                node,
                &format!("/{v}/imc"),
                "plan_control_request",
                qos::commands(),
            )?;
            let path = publisher(node, &format!("{NAMESPACE}/{v}"), "path", qos::latched())?;
            // Replies to us are the ones the bridge routes to this writer (request identity).
            let gid = ros2_client::Gid::from(plan_control.guid());
            let bytes = gid.as_bytes();
            self.core.set_request_writer(
                &v,
                crate::ros::bridge::requests::guid_hex(&bytes[..bytes.len().min(16)]),
            );
            self.members.insert(v, MemberIo { plan_control, path });
        }
        Ok(())
    }

    /// The bridge of `vehicle` listens: its `imc/plan_control_request` reader has been
    /// discovered for at least [`LISTEN_SETTLE`] (a reader is announced before
    /// the reliable match completes; a request published in between is lost).
    /// DDS names of the topics that have a discovered reader, from one scan of
    /// the discovery database. (`Node::subscription_count` copies the whole
    /// database on every call; called once per member and tick it made the
    /// tick of a 50-vehicle team take ~15 ms.)
    fn read_topics(participant: &rustdds::DomainParticipant) -> HashSet<String> {
        participant
            .discovered_readers()
            .into_iter()
            .map(|r| r.subscription_topic_data.topic_name)
            .collect()
    }

    /// The bridge of `vehicle` reads its request topic, and has for
    /// [`LISTEN_SETTLE`]. `topics`: see [`Self::read_topics`], taken at most
    /// once per call site.
    fn listening(
        topics: &std::cell::OnceCell<HashSet<String>>,
        participant: &rustdds::DomainParticipant,
        seen: &std::cell::RefCell<HashMap<String, tokio::time::Instant>>,
        vehicle: &str,
    ) -> bool {
        let present = topics
            .get_or_init(|| Self::read_topics(participant))
            .contains(&format!("rt/{vehicle}/imc/plan_control_request"));
        let mut seen = seen.borrow_mut();
        if !present {
            seen.remove(vehicle);
            return false;
        }
        let now = tokio::time::Instant::now();
        let first = *seen.entry(vehicle.to_owned()).or_insert(now);
        now.duration_since(first) >= LISTEN_SETTLE
    }

    /// Publishes what the core produced: requests whose bridge listens, events,
    /// and the operator log lines.
    fn flush(&mut self, now: f64) {
        let (participant, seen) = (&self.participant, &self.seen);
        let topics = std::cell::OnceCell::new();
        for r in self
            .core
            .poll_requests(now, |v| Self::listening(&topics, participant, seen, v))
        {
            info!(
                "-> {}: request {} {} {}",
                r.vehicle,
                r.message.request_id,
                match r.message.op {
                    PlanControl::OP_START => "START",
                    PlanControl::OP_STOP => "STOP",
                    PlanControl::OP_LOAD => "LOAD",
                    _ => "?",
                },
                if r.message.plan_id.is_empty() {
                    String::new()
                } else {
                    format!("{:?} ({})", r.message.plan_id, r.message.info)
                }
            );
            if let Some(io) = self.members.get(&r.vehicle)
                && let Err(e) = io.plan_control.publish(r.message)
            {
                warn!("{}: cannot publish the request: {e:?}", r.vehicle);
            }
        }
        for n in self.core.take_notes() {
            if n.warn {
                warn!("{}", n.text);
            } else {
                info!("{}", n.text);
            }
        }
        for e in self.core.take_events() {
            if let Err(err) = self.events.publish(e) {
                warn!("cannot publish an event: {err:?}");
            }
        }
    }

    fn handle_inbound(&mut self, m: Inbound, now: f64) {
        match m {
            Inbound::Estimated(v, es) => {
                self.viz.view.on_estimated_state(&v, &es, now);
                self.core.on_estimated_state(&v, &es, now)
            }
            Inbound::MapOrigin(fix) => {
                match Wgs84::try_from_degrees(fix.latitude, fix.longitude, fix.altitude) {
                    Ok(o) => match self.viz.map_origin {
                        None => {
                            info!(
                                "map origin {:.7}, {:.7} (from /map_origin)",
                                fix.latitude, fix.longitude
                            );
                            self.viz.map_origin = Some(o);
                            self.publish_viz(now, true);
                        }
                        Some(known) if known != o => warn!(
                            "another bridge process announces a different map origin ({:.7}, {:.7}): \
                             give every bridge of the team the same odom_origin; keeping the first",
                            fix.latitude, fix.longitude
                        ),
                        Some(_) => {}
                    },
                    Err(e) => warn!("bad map origin: {e}"),
                }
            }
            Inbound::Vehicle(v, vs) => self.core.on_vehicle_state(&v, &vs, now),
            Inbound::PlanState(v, pcs) => self.core.on_plan_control_state(&v, &pcs, now),
            Inbound::Reply(v, pc) => self.core.on_plan_control_reply(&v, &pc, now),
            Inbound::Link(v, ls) => self.core.on_link_state(&v, &ls, now),
        }
    }

    fn handle_op(&mut self, op: Op, now: f64) {
        match op {
            Op::Load(text, tx) => {
                let resp = match self.load(&text, now) {
                    Ok(_) => LoadMissionResponse {
                        success: true,
                        errors: Vec::new(),
                    },
                    Err(errors) => LoadMissionResponse {
                        success: false,
                        errors,
                    },
                };
                let _ = tx.send(resp);
            }
            Op::Trigger(t, tx) => {
                let r = self.trigger(t, now);
                let _ = tx.send(trigger_response(r));
            }
            Op::Member(attach, vehicle, tx) => {
                let r = if attach {
                    self.core.attach(&vehicle, now)
                } else {
                    self.core.detach(&vehicle, now)
                };
                if let Err(e) = &r {
                    warn!("{e}");
                }
                let (success, message) = match r {
                    Ok(m) => (true, m),
                    Err(m) => (false, m),
                };
                let _ = tx.send(TeamMemberResponse { success, message });
            }
            Op::MissionGoal(g) => self.mission_goal_received(g, now),
            Op::MissionCancel(c) => self.mission_cancel_received(c, now),
        }
        self.flush(now);
    }

    /// A `run_mission` goal: rejected while one runs (see [`mission_action`]), else
    /// accepted, its mission loaded and driven like a headless run.
    fn mission_goal_received(&mut self, g: NewGoal<RunMissionGoal>, now: f64) {
        let hex = goal_hex(&g.goal_id);
        if let Err(why) = mission_action::admit(self.mission_goal.is_some(), self.core.phase()) {
            warn!(
                "run_mission goal {hex} of {} rejected: {why}",
                g.client_guid
            );
            self.run_mission.reject(g);
            return;
        }
        if !self.run_mission.accept(&g) {
            return;
        }
        info!("run_mission goal {hex} of {} accepted", g.client_guid);
        match self.load(&g.goal.mission_yaml, now) {
            Ok(_) => {
                let opts = self.opts.autostart.unwrap_or_default();
                self.mission_goal = Some(MissionGoal {
                    id: g.goal_id,
                    auto: Autostart::new(opts, now),
                    last_feedback: f64::NEG_INFINITY,
                });
            }
            Err(errors) => {
                let (status, result) = mission_action::rejected(errors);
                self.run_mission.finish(&g.goal_id, status, result);
            }
        }
    }

    /// A cancel of the running `run_mission` goal aborts the team.
    fn mission_cancel_received(&mut self, c: CancelRequest, now: f64) {
        let Some(goal) = self.mission_goal.take_if(|m| c.goals.contains(&m.id)) else {
            self.run_mission.answer_cancel(c, &[]);
            return;
        };
        info!(
            "run_mission goal {}: canceled by {}",
            goal_hex(&goal.id),
            c.client_guid
        );
        self.run_mission.answer_cancel(c, &[goal.id]);
        let _ = self.trigger(Trigger::Abort, now);
        let summary = self.core.summary(Outcome::Aborted, now);
        let (status, result) = mission_action::result(Outcome::Aborted, summary.as_ref(), true);
        self.run_mission.finish(&goal.id, status, result);
    }

    /// Drives the running `run_mission` goal one tick: prepare, start, feedback, end.
    fn tick_mission_goal(&mut self, now: f64, status: &FormationStatus) {
        let Some(phase) = self.core.phase() else {
            return;
        };
        let (participant, seen) = (&self.participant, &self.seen);
        let topics = std::cell::OnceCell::new();
        let ready = self
            .core
            .team_ready(now, |v| Self::listening(&topics, participant, seen, v));
        let Some(goal) = self.mission_goal.as_mut() else {
            return;
        };
        if now - goal.last_feedback >= mission_action::FEEDBACK_PERIOD_S {
            goal.last_feedback = now;
            self.run_mission
                .feedback(goal.id, mission_action::feedback(status));
        }
        let action = goal.auto.poll(now, phase, ready);
        let id = goal.id;
        if let AutoAction::Finish { .. } = action {
            // The goal is over either way: cleared before any abort goes out.
            self.mission_goal = None;
        }
        if let Some(outcome) = self.autostart_step(action, now) {
            let summary = self.core.summary(outcome, now);
            let (status, result) = mission_action::result(outcome, summary.as_ref(), false);
            info!(
                "run_mission goal {} ended: {}",
                goal_hex(&id),
                result.outcome
            );
            self.run_mission.finish(&id, status, result);
        }
    }

    /// Carries out what an autostart (headless or a `run_mission` goal) asked for;
    /// `Some(outcome)` when it says the run is over (after aborting if it asked to).
    fn autostart_step(&mut self, action: AutoAction, now: f64) -> Option<Outcome> {
        match action {
            AutoAction::Wait => None,
            AutoAction::Prepare => {
                let _ = self.trigger(Trigger::Prepare, now);
                None
            }
            AutoAction::Start => {
                let _ = self.trigger(Trigger::Start, now);
                None
            }
            AutoAction::Finish { outcome, abort } => {
                if abort {
                    let _ = self.trigger(Trigger::Abort, now);
                }
                Some(outcome)
            }
        }
    }

    fn trigger(&mut self, t: Trigger, now: f64) -> Result<String, String> {
        let r = match t {
            Trigger::Prepare => self.core.prepare(now),
            Trigger::Start => self.core.start(now),
            Trigger::Abort => self.core.abort(now),
            Trigger::Replan => self.core.replan(now),
        };
        if let Err(e) = &r {
            warn!("{e}");
        }
        // START requests go out in this same call: concurrently to every member.
        self.flush(now);
        r
    }

    /// Publishes `map -> formation` when it changed and the markers when due
    /// (or `force`d).
    fn publish_viz(&mut self, now: f64, force: bool) {
        let formation_origin = self.core.controller().and_then(|c| {
            c.team_plan()
                .members
                .get(c.master())
                .and_then(|m| m.path.waypoints().first().copied())
                .map(|a| Wgs84 { height: 0.0, ..a })
        });
        if let (Some(map), Some(a)) = (self.viz.map_origin, formation_origin)
            && self.viz.tf_sent != Some((map, a))
        {
            let t = tf::static_transform(
                crate::ros::std_types::Time::from_secs_f64(now),
                &self.viz.frames.map(),
                map,
                &self.viz.frames.formation(),
                a,
            );
            match self.viz.tf_static.publish(TFMessage {
                transforms: vec![t],
            }) {
                Ok(()) => self.viz.tf_sent = Some((map, a)),
                Err(e) => warn!("cannot publish /tf_static: {e:?}"),
            }
        }
        if force || now - self.viz.last_markers >= MARKERS_PERIOD_S {
            self.viz.last_markers = now;
            let array = self.viz.view.build(self.core.controller());
            if let Err(e) = self.viz.markers.publish(array) {
                warn!("cannot publish the markers: {e:?}");
            }
        }
    }

    /// [`Self::tick`] now, its duration recorded in the loop timing.
    fn timed_tick(&mut self, loop_start: std::time::Instant) -> Option<Outcome> {
        let start = loop_start.elapsed().as_secs_f64();
        let finished = self.tick(clock::monotonic_now());
        let took = loop_start.elapsed().as_secs_f64() - start;
        self.timing.record(start, took);
        finished
    }

    fn tick(&mut self, now: f64) -> Option<Outcome> {
        let status = self.core.tick(now);
        self.tick_mission_goal(now, &status);
        if let Err(e) = self.status.publish(status) {
            warn!("cannot publish the status: {e:?}");
        }
        self.publish_viz(now, false);
        let mut finished = None;
        if let Some(auto) = self.auto.as_mut()
            && let Some(phase) = self.core.phase()
        {
            let (participant, seen) = (&self.participant, &self.seen);
            let topics = std::cell::OnceCell::new();
            let ready = self
                .core
                .team_ready(now, |v| Self::listening(&topics, participant, seen, v));
            let action = auto.poll(now, phase, ready);
            if let Some(outcome) = self.autostart_step(action, now) {
                info!("headless run over: {outcome:?}");
                finished = Some(outcome);
            }
        }
        self.flush(now);
        finished
    }

    /// Takes in the run-time parameters; `Some(period)` when the rate changed.
    fn take_live(&mut self) -> Option<Duration> {
        let l = *self
            .live
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        self.core.set_timeouts(l.reply_timeout, l.telemetry_timeout);
        self.opts.core.reply_timeout = l.reply_timeout;
        self.opts.core.telemetry_timeout = l.telemetry_timeout;
        self.opts.trail_s = l.trail_s;
        self.viz.view.trail_s = l.trail_s;
        if l.rate_hz == self.opts.rate_hz {
            return None;
        }
        self.opts.rate_hz = l.rate_hz;
        self.timing.set_period(1.0 / l.rate_hz);
        info!("{NAMESPACE}/status now at {} Hz", l.rate_hz);
        Some(Duration::from_secs_f64(1.0 / l.rate_hz))
    }

    /// Runs until `shutdown` resolves or, headless, until the mission ends.
    pub async fn run(mut self, shutdown: impl Future<Output = ()>) -> RunResult {
        let period = Duration::from_secs_f64(1.0 / self.opts.rate_hz);
        let mut ticker = tokio::time::interval(period);
        ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        let loop_start = std::time::Instant::now();
        pin_mut!(shutdown);
        let mut outcome = None;
        loop {
            // Between loop ticks, sleep until the core's earliest deadline (a link
            // timeout, the end of a master wait, ...) rather than waiting for the next
            // tick to notice it.
            let deadline = self
                .core
                .poll_timeout()
                .and_then(clock::instant_of)
                .map(tokio::time::Instant::from_std);
            tokio::select! {
                _ = &mut shutdown => break,
                Some(m) = self.inbound.recv() => {
                    let now = clock::monotonic_now();
                    self.handle_inbound(m, now);
                    self.flush(now);
                }
                Some(op) = self.ops.recv() => self.handle_op(op, clock::monotonic_now()),
                _ = ticker.tick() => {
                    if let Some(period) = self.take_live() {
                        ticker = tokio::time::interval(period);
                        ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
                    }
                    if let Some(o) = self.timed_tick(loop_start) {
                        outcome = Some(o);
                        break;
                    }
                }
                _ = sleep_until_some(deadline) => {
                    if let Some(o) = self.timed_tick(loop_start) {
                        outcome = Some(o);
                        break;
                    }
                }
            }
        }
        let summary_outcome = outcome.unwrap_or(match self.core.phase() {
            Some(Phase::Done) => Outcome::Done,
            Some(Phase::Aborted) => Outcome::Aborted,
            _ => Outcome::Running,
        });
        let mut summary = None;
        if outcome.is_some() {
            // Keep answering and publishing: the last STOPs and events must reach
            // the bridges before the participant goes away (linger), and the
            // summary waits (bounded) until every request has an outcome, so that
            // its counts add up (sent = succeeded + failed).
            let start = tokio::time::Instant::now();
            let linger_until = start + Duration::from_secs_f64(self.opts.linger_s.max(0.0));
            let settle_until = start + SUMMARY_SETTLE;
            loop {
                let t = tokio::time::Instant::now();
                if summary.is_none() && (self.core.outstanding_requests() == 0 || t >= settle_until)
                {
                    summary = Some(self.core.summary(summary_outcome, clock::monotonic_now()));
                }
                if summary.is_some() && t >= linger_until {
                    break;
                }
                let until = if summary.is_none() {
                    settle_until
                } else {
                    linger_until
                };
                tokio::select! {
                    _ = tokio::time::sleep_until(until) => {}
                    Some(m) = self.inbound.recv() => {
                        let now = clock::monotonic_now();
                        self.handle_inbound(m, now);
                        self.flush(now);
                    }
                    _ = ticker.tick() => { self.tick(clock::monotonic_now()); }
                }
            }
        }
        let mut summary =
            summary.unwrap_or_else(|| self.core.summary(summary_outcome, clock::monotonic_now()));
        if let Some(s) = summary.as_mut() {
            s.loop_timing = Some(self.timing.summary());
        }
        RunResult { outcome, summary }
    }
}

/// Sleeps until `deadline`; never wakes without one.
async fn sleep_until_some(deadline: Option<tokio::time::Instant>) {
    match deadline {
        Some(d) => tokio::time::sleep_until(d).await,
        None => std::future::pending().await,
    }
}

fn trigger_response(r: Result<String, String>) -> TriggerResponse {
    match r {
        Ok(message) => TriggerResponse {
            success: true,
            message,
        },
        Err(message) => TriggerResponse {
            success: false,
            message,
        },
    }
}

/// Best effort, depth 10: matches any EstimatedState writer (reliable or not);
/// a lost sample is replaced by the next one 50 ms later.
fn estimated_state_qos() -> ros2_client::QosProfile {
    qos::telemetry().reliability_best_effort()
}

/// Creates `/formation/run_mission` and the task that forwards its goal and cancel
/// requests to the loop (bounded: beyond [`OPS_CAPACITY`] a goal is rejected and a
/// cancel refused at once).
fn run_mission_server(
    node: &mut Node,
    ops: mpsc::Sender<Op>,
) -> Result<Arc<MissionAction>, CoordinatorError> {
    // Remapped like every topic and service (`-r /formation/run_mission:=...`).
    let name = remapped(node, topic_name(NAMESPACE, "run_mission")?)?;
    let server = node
        .create_action_server::<RunMissionGoal, RunMissionResult, RunMissionFeedback>(
            ServiceMapping::Enhanced,
            &name,
            &ActionTypeName::new(crate::ros::msg::PACKAGE, "RunMission"),
            crate::ros::bridge::node::action_qos(),
        )
        .map_err(|e| create_err(format!("action {name}"), e))?;
    let host = Arc::new(ActionHost::new(server, &name.to_string()));
    let h = host.clone();
    tokio::spawn(async move {
        loop {
            let op = match h.next().await {
                Incoming::Goal(g) => Op::MissionGoal(g),
                Incoming::Cancel(c) => Op::MissionCancel(c),
            };
            match ops.try_send(op) {
                Ok(()) => {}
                Err(mpsc::error::TrySendError::Full(op)) => {
                    warn!("run_mission: refused, {OPS_CAPACITY} operations already pending");
                    match op {
                        Op::MissionGoal(g) => h.reject(g),
                        Op::MissionCancel(c) => h.answer_cancel(c, &[]),
                        _ => {}
                    }
                }
                Err(mpsc::error::TrySendError::Closed(_)) => return,
            }
        }
    });
    Ok(host)
}

/// The ROS type name of a message (for the docs of custom tools).
pub fn type_name<M: RosType>() -> MessageTypeName {
    M::type_name()
}
