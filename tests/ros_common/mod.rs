//! Shared helpers of the ROS tests: an in-process lauv_sim, a bridge on it, a raw
//! IMC tap on the simulator's TCP server (what the simulator sent), and a Rust
//! ROS peer on its own loopback-only DDS participant.
#![allow(clippy::unwrap_used, dead_code)]

use std::sync::{Arc, Mutex};
use std::time::Duration;

use imc_ros2::geo::{self, Ned, Wgs84};
use imc_ros2::imc::{Packet, StreamDecoder};
use imc_ros2::link::{self, LinkHandle};
use imc_ros2::ros::RosType;
use imc_ros2::ros::bridge::config::{BridgeDefaults, BridgeVehicle};
use imc_ros2::ros::bridge::{BridgeNode, NodeSettings};
use imc_ros2::ros::creation;
use imc_ros2::ros::msg::{
    Goto, Maneuver, PlanControlRequest, PlanControlResponse, PlanManeuver, PlanSpecification,
    PlanTransition,
};
use imc_ros2::ros::participant::{DdsSettings, create_context};
use imc_ros2::ros::qos;
use imc_ros2::ros::std_types::{TriggerRequest, TriggerResponse};
use imc_ros2::sim::config::SimTeamVehicle as SimVehicle;
use imc_ros2::sim::team::SimHandle;
use ros2_client::{
    Context, Name, Node, NodeName, NodeOptions, QosProfile, ServiceMapping, ServiceTypeName,
};
use serde::de::DeserializeOwned;
use tokio::io::AsyncReadExt;

/// The simulated vehicle's IMC address.
pub const SIM_ID: u16 = 0x00D1;
/// The bridge's IMC address.
pub const BRIDGE_ID: u16 = 0x4001;
/// Start position of the simulator (APDL, Porto).
pub const START: (f64, f64) = (41.185, -8.706);

/// A ROS domain of this test alone: leased, so no other test of any checkout meets it.
pub fn domain() -> u16 {
    crate::dds_domain::lease()
}

/// Starts a simulator on 127.0.0.1 with free ports and no UDP/announces.
pub async fn start_sim(name: &str) -> SimHandle {
    let mut cfg = SimVehicle::new(name, SIM_ID, START.0, START.1);
    cfg.tcp_port = 0;
    cfg.udp_port = None;
    cfg.discovery_port = Some(0);
    cfg.announce_ports = Vec::new();
    cfg.boot_time_s = 0.2;
    SimHandle::spawn(&cfg, None).await.unwrap()
}

/// Every packet the simulator sends to a TCP client, as received by a plain client.
#[derive(Clone, Default)]
pub struct Tap(pub Arc<Mutex<Vec<Packet>>>);

impl Tap {
    /// Connects to `addr` and records packets until the test ends.
    pub async fn connect(addr: std::net::SocketAddr) -> Tap {
        let tap = Tap::default();
        let mut stream = tokio::net::TcpStream::connect(addr).await.unwrap();
        let store = tap.0.clone();
        tokio::spawn(async move {
            let mut dec = StreamDecoder::new();
            let mut buf = vec![0u8; 65536];
            while let Ok(n) = stream.read(&mut buf).await {
                if n == 0 {
                    break;
                }
                dec.push(&buf[..n]);
                while let Some(p) = dec.next_packet() {
                    if let Ok(p) = p {
                        store.lock().unwrap().push(p);
                    }
                }
            }
        });
        tap
    }

    /// A copy of what was recorded.
    pub fn packets(&self) -> Vec<Packet> {
        self.0.lock().unwrap().clone()
    }
}

/// Node settings for a bridge of the simulator at `addr`.
pub fn bridge_settings(
    name: &str,
    addr: std::net::SocketAddr,
    f: impl FnOnce(&mut BridgeDefaults),
) -> NodeSettings {
    let mut d = BridgeDefaults::default();
    f(&mut d);
    d.node_settings(&BridgeVehicle {
        name: name.into(),
        link: format!("tcp://{addr}"),
        bridge_imc_id: BRIDGE_ID,
        vehicle_imc_id: None,
        limits: None,
        publish_raw: None,
        fence: None,
    })
    .unwrap()
}

/// A bridge node and its link, on their own participant.
pub struct Bridge {
    pub node: BridgeNode,
    pub link: LinkHandle,
    pub context: Context,
}

pub fn start_bridge(domain: u16, settings: NodeSettings) -> Bridge {
    start_bridge_on(
        create_context(DdsSettings::localhost(domain)).unwrap(),
        settings,
    )
}

/// [`start_bridge`] on a context of the caller's (e.g. a secured one).
pub fn start_bridge_on(context: Context, settings: NodeSettings) -> Bridge {
    let link = link::try_spawn(settings.link.clone()).unwrap();
    let node = BridgeNode::start(&context, settings, link.clone()).unwrap();
    Bridge {
        node,
        link,
        context,
    }
}

/// A Rust ROS peer (its own participant, loopback only) with a running spinner.
pub struct Peer {
    pub node: Node,
    pub context: Context,
}

impl Peer {
    pub fn new(domain: u16) -> Peer {
        Peer::on(create_context(DdsSettings::localhost(domain)).unwrap())
    }

    /// A peer on a context of the caller's (e.g. a secured one).
    pub fn on(context: Context) -> Peer {
        // Every entity of the peer is created under the library's creation lock,
        // as the product's nodes do (RustDDS 0.15.1 security deadlock,
        // `imc_ros2::ros::creation`).
        let node = creation::one_at_a_time(|| {
            let mut node = context
                .new_node(
                    NodeName::new("/test", &format!("peer_{}", std::process::id())).unwrap(),
                    NodeOptions::new(),
                )
                .unwrap();
            let spinner = node.spinner().unwrap();
            tokio::spawn(creation::spin(spinner));
            node
        });
        Peer { node, context }
    }

    /// Subscribes `topic` (absolute name) and collects every message in the background.
    pub fn collect<T: RosType + DeserializeOwned + Send + Sync + 'static>(
        &mut self,
        topic: &str,
        qos: QosProfile,
    ) -> Collected<T> {
        let name = Name::parse(topic).unwrap();
        let sub = creation::one_at_a_time(|| {
            let t = self.node.create_topic(&name, T::type_name(), &qos).unwrap();
            self.node.create_subscription::<T>(&t, Some(qos)).unwrap()
        });
        let out = Collected(Arc::new(Mutex::new(Vec::new())));
        let store = out.0.clone();
        tokio::spawn(async move {
            loop {
                if let Ok((m, _)) = sub.async_take().await {
                    store.lock().unwrap().push(m);
                }
            }
        });
        out
    }

    pub fn publisher<T: RosType + serde::Serialize>(
        &mut self,
        topic: &str,
        qos: QosProfile,
    ) -> ros2_client::Publisher<T> {
        let name = Name::parse(topic).unwrap();
        creation::one_at_a_time(|| {
            let t = self.node.create_topic(&name, T::type_name(), &qos).unwrap();
            self.node.create_publisher::<T>(&t, Some(qos)).unwrap()
        })
    }
}

/// Messages received on a topic.
pub struct Collected<T>(pub Arc<Mutex<Vec<T>>>);

impl<T: Clone> Collected<T> {
    pub fn all(&self) -> Vec<T> {
        self.0.lock().unwrap().clone()
    }

    pub fn len(&self) -> usize {
        self.0.lock().unwrap().len()
    }

    pub fn last(&self) -> Option<T> {
        self.0.lock().unwrap().last().cloned()
    }

    /// Waits until a received message satisfies `pred`; returns it.
    pub async fn wait_for(&self, what: &str, timeout: Duration, pred: impl Fn(&T) -> bool) -> T {
        self.wait_for_after(0, what, timeout, pred).await
    }

    /// Like [`Collected::wait_for`], but only looks at messages received after the
    /// first `skip` ones (so an old sample cannot satisfy a wait for a new state).
    pub async fn wait_for_after(
        &self,
        skip: usize,
        what: &str,
        timeout: Duration,
        pred: impl Fn(&T) -> bool,
    ) -> T {
        let deadline = tokio::time::Instant::now() + timeout;
        loop {
            // Snapshot first: `pred` may look at the collection itself.
            let now = self.all();
            if let Some(m) = now.iter().skip(skip).find(|m| pred(m)) {
                return m.clone();
            }
            if tokio::time::Instant::now() > deadline {
                panic!("timed out waiting for {what}");
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
}

/// A point `north_m`, `east_m` from the simulator's start, at the surface.
pub fn near_start(north_m: f64, east_m: f64) -> Wgs84 {
    geo::displace(
        Wgs84::from_degrees(START.0, START.1, 0.0),
        Ned::new(north_m, east_m, 0.0),
    )
}

/// A Goto to [`near_start`]`(north_m, east_m)` at `speed` m/s, at the surface.
pub fn goto_near_start(north_m: f64, east_m: f64, speed: f32) -> Maneuver {
    let p = near_start(north_m, east_m);
    Maneuver::goto(Goto {
        timeout: 600,
        lat: p.lat,
        lon: p.lon,
        z: 0.0,
        z_units: Goto::Z_UNITS_DEPTH,
        speed,
        speed_units: Goto::SPEED_UNITS_METERS_PS,
        roll: -1.0,
        pitch: -1.0,
        yaw: -1.0,
        custom: String::new(),
    })
}

/// Plan `plan_id`: maneuver `wp1` (`first`), then `wp2` (`second`) when it is done.
pub fn two_maneuver_plan(plan_id: &str, first: Maneuver, second: Maneuver) -> PlanSpecification {
    PlanSpecification {
        plan_id: plan_id.into(),
        start_man_id: "wp1".into(),
        maneuvers: vec![
            PlanManeuver {
                maneuver_id: "wp1".into(),
                data: first,
            },
            PlanManeuver {
                maneuver_id: "wp2".into(),
                data: second,
            },
        ],
        transitions: vec![PlanTransition {
            source_man: "wp1".into(),
            dest_man: "wp2".into(),
            conditions: "ManeuverIsDone".into(),
        }],
        ..Default::default()
    }
}

/// A client of a bridge's `plan_control` service.
pub type PcClient = ros2_client::Client<PlanControlRequest, PlanControlResponse>;
/// A client of a bridge's `abort` / `stop_plan` service.
pub type TriggerClient = ros2_client::Client<TriggerRequest, TriggerResponse>;

/// How long a service waits to be discovered.
pub const SERVICE_DISCOVERY: Duration = Duration::from_secs(30);
/// How long a discovered service call may take at most.
pub const SERVICE_CALL: Duration = Duration::from_secs(40);
/// How long a call waits after the service is discovered. `wait_for_service` sees
/// discovery from the client's side only (its request writer matched the server's
/// reader, its reply reader the server's writer); the server may learn of the
/// client's reply reader a little later, and a reply sent before that is lost
/// (Volatile). The likely cause of a hang seen once in a fresh-clone `.ci/run` on
/// 2026-12-18: an `abort` call on a client made just before it never got its reply.
pub const SERVICE_SETTLE: Duration = Duration::from_secs(2);

/// A client of `/<vehicle>/plan_control`.
pub fn pc_client(peer: &mut Peer, vehicle: &str) -> PcClient {
    creation::one_at_a_time(|| {
        peer.node
            .create_client::<PlanControlRequest, PlanControlResponse>(
                ServiceMapping::Enhanced,
                &Name::new(&format!("/{vehicle}"), "plan_control").unwrap(),
                &ServiceTypeName::new("imc_ros_msgs", "PlanControl"),
                qos::service(),
                qos::service(),
            )
            .unwrap()
    })
}

/// A client of `/<vehicle>/<service>` (`std_srvs/Trigger`).
pub fn trigger_client(peer: &mut Peer, vehicle: &str, service: &str) -> TriggerClient {
    creation::one_at_a_time(|| {
        peer.node
            .create_client::<TriggerRequest, TriggerResponse>(
                ServiceMapping::Enhanced,
                &Name::new(&format!("/{vehicle}"), service).unwrap(),
                &ServiceTypeName::new("std_srvs", "Trigger"),
                qos::service(),
                qos::service(),
            )
            .unwrap()
    })
}

/// Calls a service once it is discovered; panics if it is not, or the call hangs.
pub async fn call<Q: ros2_client::Message + Clone + 'static, S: ros2_client::Message + 'static>(
    peer: &Peer,
    client: &ros2_client::Client<Q, S>,
    req: Q,
) -> S {
    tokio::time::timeout(SERVICE_DISCOVERY, client.wait_for_service(&peer.node))
        .await
        .expect("service not discovered");
    tokio::time::sleep(SERVICE_SETTLE).await;
    tokio::time::timeout(SERVICE_CALL, client.async_call_service(req))
        .await
        .expect("service call hung")
        .unwrap()
}

/// A PlanControl REQUEST as a ROS peer sends it on `plan_control_request`,
/// stamped now.
pub fn plan_control_request(
    op: u8,
    request_id: u16,
    client: &str,
) -> imc_ros2::ros::msg::PlanControl {
    imc_ros2::ros::msg::PlanControl {
        header: imc_ros2::ros::std_types::RosHeader {
            stamp: imc_ros2::ros::std_types::Time::from_secs_f64(imc_ros2::clock::epoch_now()),
            frame_id: String::new(),
        },
        op,
        request_id,
        client: client.into(),
        ..Default::default()
    }
}
