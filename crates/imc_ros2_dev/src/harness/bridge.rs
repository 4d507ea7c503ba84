//! The bridge model between the controller and the simulated vehicles: IMC
//! packets both ways with a delay, random losses, link cuts, re-sends of
//! unacknowledged requests and a FAILURE "never acknowledged" after the last
//! attempt (what `imc_bridge` does on `/<vehicle>/imc/plan_control_request`).

use std::collections::VecDeque;

use rand::Rng;
use rand::rngs::SmallRng;

use super::{Knobs, T0};
use crate::imc_plan::{plan_control_reply_input, plan_control_state_input, vehicle_state_input};
use imc_ros2::formation::Controller;
use imc_ros2::formation::controller::{Input, ReplyType, course_over_ground};
use imc_ros2::formation::request::Command;
use imc_ros2::geo::{Ned, Wgs84, displace};
use imc_ros2::imc::{
    Goto, Header, Message, Packet, PlanControl, PlanControlOp, PlanControlType, SpeedUnits, ZUnits,
};
use imc_ros2::sim::engine::SimVehicle;

/// IMC address of the coordinator's bridges (CCU range).
pub const COORDINATOR_ID: u16 = 0x4001;
/// IMC address of the "other console" of [`super::Action::Rogue`].
pub const ROGUE_ID: u16 = 0x4002;

/// IMC address of simulated vehicle `i`.
pub fn vehicle_id(i: usize) -> u16 {
    0x0100u16.wrapping_add(i as u16)
}

struct Pending {
    vehicle: usize,
    request_id: u16,
    packet: Packet,
    attempts: u32,
    next_at: f64,
}

pub(super) struct Bridge {
    to_vehicles: VecDeque<(f64, usize, Packet)>,
    to_controller: VecDeque<(f64, usize, Packet)>,
    pending: Vec<Pending>,
    cut_until: Vec<Option<f64>>,
    reported_down: Vec<bool>,
}

impl Bridge {
    pub fn new(n: usize) -> Self {
        Self {
            to_vehicles: VecDeque::new(),
            to_controller: VecDeque::new(),
            pending: Vec::new(),
            cut_until: vec![None; n],
            reported_down: vec![false; n],
        }
    }

    fn is_cut(&self, v: usize, t: f64) -> bool {
        self.cut_until
            .get(v)
            .copied()
            .flatten()
            .is_some_and(|u| t < u)
    }

    fn lost(k: &Knobs, rng: &mut SmallRng) -> bool {
        k.drop > 0.0 && rng.r#gen::<f64>() < k.drop
    }

    /// Queue one attempt of a request (unless lost).
    fn attempt(&mut self, v: usize, pkt: Packet, t: f64, k: &Knobs, rng: &mut SmallRng) {
        if !self.is_cut(v, t) && !Self::lost(k, rng) {
            self.to_vehicles.push_back((t + k.cmd_delay, v, pkt));
        }
    }

    pub fn send(&mut self, cmd: &Command, t: f64, k: &Knobs, rng: &mut SmallRng) {
        let v = cmd.member;
        let packet = Packet {
            header: Header {
                timestamp: T0 + t,
                src: COORDINATOR_ID,
                src_ent: 0xFF,
                dst: vehicle_id(v),
                dst_ent: 0xFF,
            },
            message: Message::PlanControl(crate::imc_plan::plan_control(cmd)),
        };
        self.attempt(v, packet.clone(), t, k, rng);
        self.pending.push(Pending {
            vehicle: v,
            request_id: cmd.request_id,
            packet,
            attempts: 1,
            next_at: t + k.ack_timeout,
        });
    }

    pub fn deliver_commands(&mut self, vehicles: &mut [SimVehicle], t: f64) {
        while let Some((due, _, _)) = self.to_vehicles.front() {
            if *due > t + 1e-9 {
                break;
            }
            let Some((_, v, pkt)) = self.to_vehicles.pop_front() else {
                break;
            };
            if let Some(veh) = vehicles.get_mut(v) {
                veh.handle_packet(&pkt, T0 + t);
            }
        }
    }

    pub fn observe(&mut self, v: usize, pkt: Packet, t: f64, k: &Knobs, rng: &mut SmallRng) {
        let wanted = match &pkt.message {
            Message::EstimatedState(_)
            | Message::VehicleState(_)
            | Message::PlanControlState(_) => true,
            Message::PlanControl(pc) => {
                pc.r#type != PlanControlType::REQUEST && pkt.header.dst == COORDINATOR_ID
            }
            _ => false,
        };
        if !wanted || self.is_cut(v, t) || Self::lost(k, rng) {
            return;
        }
        self.to_controller.push_back((t + k.obs_delay, v, pkt));
    }

    pub fn deliver_observations(&mut self, c: &mut Controller, t: f64) {
        while let Some((due, _, _)) = self.to_controller.front() {
            if *due > t + 1e-9 {
                break;
            }
            let Some((_, v, pkt)) = self.to_controller.pop_front() else {
                break;
            };
            match &pkt.message {
                Message::EstimatedState(es) => {
                    let origin = Wgs84::new(es.lat, es.lon, f64::from(es.height));
                    let p = displace(
                        origin,
                        Ned::new(f64::from(es.x), f64::from(es.y), f64::from(es.z)),
                    );
                    // Ground velocity (vx north, vy east): course over ground, which
                    // differs from the heading psi in a current.
                    let (vn, ve) = (f64::from(es.vx), f64::from(es.vy));
                    c.handle_input(
                        Input::Navigation {
                            member: v,
                            position: p,
                            speed: vn.hypot(ve),
                            course: course_over_ground(vn, ve, f64::from(es.psi)),
                            psi: f64::from(es.psi),
                            u: f64::from(es.u),
                        },
                        t,
                    );
                }
                Message::VehicleState(vs) => c.handle_input(vehicle_state_input(v, vs), t),
                Message::PlanControlState(pcs) => {
                    c.handle_input(plan_control_state_input(v, pcs), t)
                }
                Message::PlanControl(pc) => {
                    self.pending
                        .retain(|p| !(p.vehicle == v && p.request_id == pc.request_id));
                    if let Some(input) = plan_control_reply_input(v, pc) {
                        c.handle_input(input, t);
                    }
                }
                _ => {}
            }
        }
    }

    /// Re-send what was not acknowledged; after the last attempt report FAILURE.
    pub fn bridge_timeouts(&mut self, c: &mut Controller, t: f64, k: &Knobs, rng: &mut SmallRng) {
        let mut i = 0;
        while i < self.pending.len() {
            if self.pending[i].next_at > t {
                i += 1;
                continue;
            }
            if self.pending[i].attempts < k.attempts {
                self.pending[i].attempts += 1;
                self.pending[i].next_at = t + k.ack_timeout;
                let (v, pkt) = (self.pending[i].vehicle, self.pending[i].packet.clone());
                self.attempt(v, pkt, t, k, rng);
                i += 1;
            } else {
                let p = self.pending.remove(i);
                c.handle_input(
                    Input::PlanControlReply {
                        member: p.vehicle,
                        request_id: p.request_id,
                        reply: ReplyType::Failure,
                        info: "never acknowledged",
                    },
                    t,
                );
            }
        }
    }

    pub fn cut(&mut self, v: usize, t: f64, duration: f64) {
        if let Some(c) = self.cut_until.get_mut(v) {
            *c = Some(t + duration);
        }
    }

    /// Link state changes the bridges report (LinkState), in vehicle order.
    pub fn link_changes(&mut self, t: f64) -> Vec<(usize, bool)> {
        let mut out = Vec::new();
        for v in 0..self.cut_until.len() {
            let down = self.is_cut(v, t);
            if down != self.reported_down[v] {
                self.reported_down[v] = down;
                out.push((v, !down));
            }
        }
        out
    }
}

/// A plan from another console: one Goto to `target` at 1.5 m/s.
pub(super) fn send_rogue(v: &mut SimVehicle, target: Wgs84, t: f64) {
    let pc = PlanControl {
        r#type: PlanControlType::REQUEST,
        op: PlanControlOp::START,
        request_id: 60_000,
        plan_id: "rogue".into(),
        arg: Some(Box::new(Message::Goto(Goto {
            lat: target.lat,
            lon: target.lon,
            z: 0.0,
            z_units: ZUnits::DEPTH,
            speed: 1.5,
            speed_units: SpeedUnits::METERS_PS,
            roll: -1.0,
            pitch: -1.0,
            yaw: -1.0,
            ..Default::default()
        }))),
        ..Default::default()
    };
    let pkt = Packet {
        header: Header {
            timestamp: T0 + t,
            src: ROGUE_ID,
            src_ent: 0xFF,
            dst: v.imc_id(),
            dst_ent: 0xFF,
        },
        message: Message::PlanControl(pc),
    };
    v.handle_packet(&pkt, T0 + t);
}
