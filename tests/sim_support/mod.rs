//! Builders shared by the simulator tests.
#![allow(dead_code, clippy::unwrap_used)]

use imc_ros2::geo::{Ned, Wgs84, displace};
use imc_ros2::imc::{
    Goto, Header, Message, Packet, PlanControl, PlanControlOp, PlanControlType, PlanManeuver,
    PlanSpecification, PlanTransition, SpeedUnits, ZUnits,
};

/// Address of the simulated vehicle in the tests.
pub const VEHICLE: u16 = 0x00D1;
/// Address of the test client (CCU range).
pub const CLIENT: u16 = 0x4001;

pub fn origin() -> Wgs84 {
    Wgs84::from_degrees(41.185, -8.7062, 0.0)
}

pub fn offset(from: Wgs84, north: f64, east: f64) -> Wgs84 {
    displace(
        from,
        Ned {
            north,
            east,
            down: 0.0,
        },
    )
}

pub fn goto(p: Wgs84, speed: f32) -> Goto {
    Goto {
        timeout: 1000,
        lat: p.lat,
        lon: p.lon,
        z: 0.0,
        z_units: ZUnits::DEPTH,
        speed,
        speed_units: SpeedUnits::METERS_PS,
        roll: -1.0,
        pitch: -1.0,
        yaw: -1.0,
        ..Default::default()
    }
}

pub fn maneuver(id: &str, m: impl Into<Message>) -> PlanManeuver {
    PlanManeuver {
        maneuver_id: id.into(),
        data: Some(Box::new(m.into())),
        ..Default::default()
    }
}

pub fn transition(from: &str, to: &str) -> PlanTransition {
    PlanTransition {
        source_man: from.into(),
        dest_man: to.into(),
        conditions: "ManeuverIsDone".into(),
        ..Default::default()
    }
}

/// A plan of Gotos `goto1 -> goto2 -> ...` through `points`.
pub fn goto_plan(plan_id: &str, points: &[Wgs84], speed: f32) -> PlanSpecification {
    let ids: Vec<String> = (1..=points.len()).map(|i| format!("goto{i}")).collect();
    PlanSpecification {
        plan_id: plan_id.into(),
        start_man_id: ids.first().map(|s| s.as_str()).unwrap_or("").into(),
        maneuvers: ids
            .iter()
            .zip(points)
            .map(|(id, p)| maneuver(id, goto(*p, speed)))
            .collect(),
        transitions: ids.windows(2).map(|w| transition(&w[0], &w[1])).collect(),
        ..Default::default()
    }
}

pub fn request(
    op: PlanControlOp,
    request_id: u16,
    plan_id: &str,
    arg: Option<Message>,
) -> PlanControl {
    PlanControl {
        r#type: PlanControlType::REQUEST,
        op,
        request_id,
        plan_id: plan_id.into(),
        arg: arg.map(Box::new),
        ..Default::default()
    }
}

pub fn packet_to(dst: u16, m: impl Into<Message>, now: f64) -> Packet {
    Packet::new(
        Header {
            timestamp: now,
            src: CLIENT,
            src_ent: 0xFF,
            dst,
            dst_ent: 0xFF,
        },
        m,
    )
}

/// PlanControl replies in `pkts` (type, request id, info).
pub fn replies(pkts: &[Packet]) -> Vec<(PlanControlType, u16, String)> {
    pkts.iter()
        .filter_map(|p| match &p.message {
            Message::PlanControl(pc) if pc.r#type != PlanControlType::REQUEST => {
                Some((pc.r#type, pc.request_id, pc.info.to_string()))
            }
            _ => None,
        })
        .collect()
}

// ---- loopback clients for the running simulator ----

use std::time::{Duration, Instant};

use imc_ros2::imc::StreamDecoder;
use imc_ros2::sim::config::SimTeamVehicle;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// A vehicle on 127.0.0.1 with ephemeral ports, fast boot, no announces to the
/// shared discovery ports.
pub fn test_vehicle(name: &str, imc_id: u16) -> SimTeamVehicle {
    let mut v = SimTeamVehicle::new(name, imc_id, 41.185, -8.7062);
    v.tcp_port = 0;
    v.udp_port = Some(0);
    v.discovery_port = Some(0);
    v.announce_ports = Vec::new();
    v.boot_time_s = 0.2;
    v.udp_contact_refresh_s = 0.2;
    v
}

/// Plain TCP client: a tokio stream and the IMC stream decoder.
pub struct TcpClient {
    pub stream: TcpStream,
    pub decoder: StreamDecoder,
    pub seen: Vec<Packet>,
}

impl TcpClient {
    pub async fn connect(addr: std::net::SocketAddr) -> Self {
        TcpClient {
            stream: TcpStream::connect(addr).await.unwrap(),
            decoder: StreamDecoder::new(),
            seen: Vec::new(),
        }
    }

    pub async fn send(&mut self, p: &Packet) {
        let bytes = p.to_bytes().unwrap();
        self.stream.write_all(&bytes).await.unwrap();
    }

    /// Reads packets until `f` matches one (returned) or `timeout` passes.
    pub async fn recv_until(
        &mut self,
        timeout: Duration,
        mut f: impl FnMut(&Packet) -> bool,
    ) -> Option<Packet> {
        let end = Instant::now() + timeout;
        let mut buf = vec![0u8; 65536];
        loop {
            while let Some(r) = self.decoder.next_packet() {
                let Ok(p) = r else { continue };
                self.seen.push(p.clone());
                if f(&p) {
                    return Some(p);
                }
            }
            let left = end.checked_duration_since(Instant::now())?;
            match tokio::time::timeout(left, self.stream.read(&mut buf)).await {
                Ok(Ok(0)) | Ok(Err(_)) | Err(_) => return None,
                Ok(Ok(n)) => self.decoder.push(&buf[..n]),
            }
        }
    }

    /// Collects everything for `d`.
    pub async fn collect(&mut self, d: Duration) -> Vec<Packet> {
        let start = self.seen.len();
        self.recv_until(d, |_| false).await;
        self.seen[start..].to_vec()
    }
}

pub fn is_reply(p: &Packet, info: &str) -> bool {
    matches!(&p.message, Message::PlanControl(pc) if pc.r#type != PlanControlType::REQUEST && pc.info == info)
}

pub fn op_mode_of(p: &Packet) -> Option<imc_ros2::imc::VehicleStateOpMode> {
    match &p.message {
        Message::VehicleState(v) => Some(v.op_mode),
        _ => None,
    }
}
