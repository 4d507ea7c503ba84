//! A thin stand-in for `imc_bridge` built from the link layer: the topics the
//! coordinator needs (estimated_state, vehicle_state, plan_control_state, link,
//! plan_control_reply) from one lauv_sim over TCP, and requests on
//! `imc/plan_control` forwarded with the link's retries (FAILURE published when
//! the vehicle never acknowledged). No watchdog: that is the real bridge's.
#![allow(dead_code, clippy::unwrap_used)]

use std::time::Duration;

use futures::{StreamExt, pin_mut};
use imc_ros2::geo::{Ned, Wgs84, displace};
use imc_ros2::imc::{
    self, Message, PlanControlFlags, PlanControlOp, PlanControlType, SpeedUnits, ZUnits,
};
use imc_ros2::link::{self, LinkConfig, LinkHandle};
use imc_ros2::ros::RosType;
use imc_ros2::ros::msg::{
    EstimatedState, LinkState, Maneuver, PlanControl, PlanControlState, PlanSpecification,
    VehicleState,
};
use imc_ros2::ros::qos;
use imc_ros2::ros::std_types::{Header, Time};
use imc_ros2::sim::team::SimHandle;
use ros2_client::{Context, Name, Node, NodeName, NodeOptions, Publisher};
use serde::Serialize;
use tokio::task::JoinHandle;

fn pub_on<M: Serialize + RosType>(
    node: &mut Node,
    ns: &str,
    base: &str,
    q: ros2_client::QosProfile,
) -> Publisher<M> {
    let t = node
        .create_topic(&Name::new(ns, base).unwrap(), M::type_name(), &q)
        .unwrap();
    node.create_publisher(&t, Some(q)).unwrap()
}

fn hdr(t: f64) -> Header {
    Header {
        stamp: Time::from_secs_f64(t),
        frame_id: String::new(),
    }
}

fn maneuver_to_imc(m: &Maneuver) -> Option<Message> {
    match m.maneuver_type {
        Maneuver::GOTO => {
            let g = &m.goto_maneuver;
            Some(Message::Goto(imc::Goto {
                timeout: g.timeout,
                lat: g.lat,
                lon: g.lon,
                z: g.z,
                z_units: ZUnits(g.z_units),
                speed: g.speed,
                speed_units: SpeedUnits(g.speed_units),
                roll: g.roll,
                pitch: g.pitch,
                yaw: g.yaw,
                custom: g.custom.as_str().into(),
            }))
        }
        Maneuver::STATION_KEEPING => {
            let s = &m.station_keeping;
            Some(Message::StationKeeping(imc::StationKeeping {
                lat: s.lat,
                lon: s.lon,
                z: s.z,
                z_units: ZUnits(s.z_units),
                radius: s.radius,
                duration: s.duration,
                speed: s.speed,
                speed_units: SpeedUnits(s.speed_units),
                custom: s.custom.as_str().into(),
            }))
        }
        _ => None,
    }
}

fn spec_to_imc(p: &PlanSpecification) -> imc::PlanSpecification {
    imc::PlanSpecification {
        plan_id: p.plan_id.as_str().into(),
        description: p.description.as_str().into(),
        start_man_id: p.start_man_id.as_str().into(),
        maneuvers: p
            .maneuvers
            .iter()
            .map(|m| imc::PlanManeuver {
                maneuver_id: m.maneuver_id.as_str().into(),
                data: maneuver_to_imc(&m.data).map(Box::new),
                ..Default::default()
            })
            .collect(),
        transitions: p
            .transitions
            .iter()
            .map(|t| imc::PlanTransition {
                source_man: t.source_man.as_str().into(),
                dest_man: t.dest_man.as_str().into(),
                conditions: t.conditions.as_str().into(),
                ..Default::default()
            })
            .collect(),
        ..Default::default()
    }
}

fn request_to_imc(pc: &PlanControl) -> imc::PlanControl {
    imc::PlanControl {
        r#type: PlanControlType::REQUEST,
        op: PlanControlOp(pc.op),
        request_id: pc.request_id,
        plan_id: pc.plan_id.as_str().into(),
        flags: PlanControlFlags(pc.flags),
        arg: pc
            .plan_specification
            .first()
            .map(|s| Box::new(Message::PlanSpecification(spec_to_imc(s)))),
        info: "".into(),
    }
}

fn reply_to_ros(pc: &imc::PlanControl, t: f64) -> PlanControl {
    PlanControl {
        header: hdr(t),
        r#type: pc.r#type.0,
        op: pc.op.0,
        request_id: pc.request_id,
        plan_id: pc.plan_id.to_string_lossy().into_owned(),
        flags: pc.flags.0,
        info: pc.info.to_string_lossy().into_owned(),
        ..Default::default()
    }
}

/// A running fake bridge; dropping it stops it (its node leaves the graph).
pub struct FakeBridge {
    tasks: Vec<JoinHandle<()>>,
    link: LinkHandle,
}

impl Drop for FakeBridge {
    fn drop(&mut self) {
        for t in &self.tasks {
            t.abort();
        }
        self.link.shutdown();
    }
}

impl FakeBridge {
    /// Bridges `sim` as `/<vehicle>` with its own IMC id `own_id`.
    pub fn spawn(ctx: &Context, vehicle: &str, sim: &SimHandle, own_id: u16) -> FakeBridge {
        let url = format!("tcp://{}", sim.tcp_addr()).parse().unwrap();
        let mut cfg = LinkConfig::new(url, own_id, format!("fake-bridge-{vehicle}"));
        cfg.backoff_min = Duration::from_millis(50);
        cfg.backoff_max = Duration::from_millis(400);
        cfg.request_retry_period = Duration::from_millis(500);
        cfg.request_deadline = Duration::from_secs(5);
        let link = link::spawn(cfg);
        let ns = format!("/{vehicle}");
        let ns_imc = format!("/{vehicle}/imc");
        let mut node = ctx
            .new_node(
                NodeName::new(&ns, "imc_bridge").unwrap(),
                NodeOptions::new().enable_rosout(false),
            )
            .unwrap();
        let es_pub: Publisher<EstimatedState> =
            pub_on(&mut node, &ns_imc, "estimated_state", qos::telemetry());
        let vs_pub: Publisher<VehicleState> =
            pub_on(&mut node, &ns_imc, "vehicle_state", qos::latched());
        let pcs_pub: Publisher<PlanControlState> =
            pub_on(&mut node, &ns_imc, "plan_control_state", qos::latched());
        let reply_pub: Publisher<PlanControl> =
            pub_on(&mut node, &ns_imc, "plan_control_reply", qos::commands());
        let link_pub: Publisher<LinkState> = pub_on(&mut node, &ns, "link", qos::latched());
        let req_topic = node
            .create_topic(
                &Name::new(&ns_imc, "plan_control").unwrap(),
                PlanControl::type_name(),
                &qos::commands(),
            )
            .unwrap();
        let req_sub = node
            .create_subscription::<PlanControl>(&req_topic, Some(qos::commands()))
            .unwrap();
        let spinner = node.spinner().unwrap();
        let mut tasks = vec![tokio::spawn(async move {
            let _ = spinner.spin().await;
        })];
        let (reply_tx, mut reply_rx) = tokio::sync::mpsc::unbounded_channel::<PlanControl>();
        // IMC in -> topics.
        let mut rx = link.subscribe();
        let vehicle_name = vehicle.to_owned();
        let reply_tx2 = reply_tx.clone();
        tasks.push(tokio::spawn(async move {
            let _node = node; // keep the node (and its graph entry) alive
            loop {
                let p = match rx.recv().await {
                    Ok(p) => p,
                    Err(tokio::sync::broadcast::error::RecvError::Lagged(_)) => continue,
                    Err(_) => return,
                };
                let t = p.header.timestamp;
                match &p.message {
                    Message::EstimatedState(e) => {
                        let abs = displace(
                            Wgs84::new(e.lat, e.lon, f64::from(e.height)),
                            Ned::new(f64::from(e.x), f64::from(e.y), f64::from(e.z)),
                        );
                        let _ = es_pub.publish(EstimatedState {
                            header: hdr(t),
                            lat: e.lat,
                            lon: e.lon,
                            height: e.height,
                            x: e.x,
                            y: e.y,
                            z: e.z,
                            psi: e.psi,
                            u: e.u,
                            vx: e.vx,
                            vy: e.vy,
                            latitude: abs.lat.to_degrees(),
                            longitude: abs.lon.to_degrees(),
                            absolute_height: abs.height,
                            ..Default::default()
                        });
                    }
                    Message::VehicleState(v) => {
                        let _ = vs_pub.publish(VehicleState {
                            header: hdr(t),
                            op_mode: v.op_mode.0,
                            error_count: v.error_count,
                            error_ents: v.error_ents.to_string_lossy().into_owned(),
                            last_error: v.last_error.to_string_lossy().into_owned(),
                            ..Default::default()
                        });
                    }
                    Message::PlanControlState(s) => {
                        let _ = pcs_pub.publish(PlanControlState {
                            header: hdr(t),
                            state: s.state.0,
                            plan_id: s.plan_id.to_string_lossy().into_owned(),
                            plan_eta: s.plan_eta,
                            plan_progress: s.plan_progress,
                            man_id: s.man_id.to_string_lossy().into_owned(),
                            man_type: s.man_type,
                            man_eta: s.man_eta,
                            last_outcome: s.last_outcome.0,
                        });
                    }
                    Message::PlanControl(pc) if pc.r#type != PlanControlType::REQUEST => {
                        let _ = reply_tx2.send(reply_to_ros(pc, t));
                    }
                    _ => {}
                }
            }
        }));
        // Replies (vehicle's and our own FAILUREs) -> imc/plan_control_reply.
        tasks.push(tokio::spawn(async move {
            while let Some(r) = reply_rx.recv().await {
                let _ = reply_pub.publish(r);
            }
        }));
        // Link state, 1 Hz.
        let mut state = link.state();
        tasks.push(tokio::spawn(async move {
            loop {
                let s = state.borrow_and_update().clone();
                let _ = link_pub.publish(LinkState {
                    header: hdr(imc_ros2::sim::team::epoch_now()),
                    vehicle: vehicle_name.clone(),
                    connected: s.connected,
                    up: s.up,
                    ..Default::default()
                });
                let _ = tokio::time::timeout(Duration::from_secs(1), state.changed()).await;
            }
        }));
        // imc/plan_control -> vehicle, retried by the link; FAILURE if never acked.
        let l = link.clone();
        tasks.push(tokio::spawn(async move {
            let stream = req_sub.async_stream();
            pin_mut!(stream);
            while let Some(Ok((req, _))) = stream.next().await {
                if req.r#type != PlanControl::TYPE_REQUEST {
                    continue;
                }
                let fut = l.plan_control(request_to_imc(&req));
                let tx = reply_tx.clone();
                tokio::spawn(async move {
                    if let Err(e) = fut.await {
                        let _ = tx.send(PlanControl {
                            header: hdr(imc_ros2::sim::team::epoch_now()),
                            r#type: PlanControl::TYPE_FAILURE,
                            op: req.op,
                            request_id: req.request_id,
                            plan_id: req.plan_id.clone(),
                            info: format!("bridge: {e}"),
                            ..Default::default()
                        });
                    }
                });
            }
        }));
        FakeBridge { tasks, link }
    }
}
