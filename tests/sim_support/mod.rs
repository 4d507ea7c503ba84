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
