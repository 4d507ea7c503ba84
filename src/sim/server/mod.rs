//! IO for one simulated vehicle: a TCP server like DUNE's `Transports.TCP.Server`
//! (BackSeat, 6006), a UDP transport like `Transports.UDP` (6002) with DUNE's
//! announce rule, and the discovery / announce sockets (30100-30104).
//!
//! These tasks only move bytes and packets. Everything received goes to the
//! vehicle driver (in [`crate::sim::team`]); everything on the vehicle's bus (its own
//! output and, like DUNE's `Loopback Internal Messages`, what peers sent) goes out to
//! every client whose transport forwards that message type.

pub mod tcp;
pub mod udp;

use std::sync::Arc;

use crate::imc::Packet;

/// One encoded frame on a vehicle's bus.
#[derive(Debug, Clone)]
pub struct BusFrame {
    /// IMC message id.
    pub id: u16,
    /// Source system.
    pub src: u16,
    /// Source entity (rate limiters are per id and entity, as in DUNE).
    pub src_ent: u8,
    /// The whole frame.
    pub bytes: Arc<[u8]>,
}

impl BusFrame {
    /// Encodes `pkt`; `None` if it cannot be encoded (too large).
    pub fn encode(pkt: &Packet) -> Option<Self> {
        let mut out = Vec::with_capacity(128);
        pkt.encode(&mut out).ok()?;
        Some(BusFrame {
            id: pkt.message.id(),
            src: pkt.header.src,
            src_ent: pkt.header.src_ent,
            bytes: out.into(),
        })
    }
}

/// Message ids DUNE's LAUV BackSeat TCP server (6006) forwards (those this simulator
/// can produce or receive): Announce, Abort, EstimatedState, GpsFix, PathControlState,
/// FollowRefState, PlanControl, PlanControlState, PlanDB, TextMessage, VehicleState.
/// Not Heartbeat, EntityState, EntityList, LogBookEntry.
pub const TCP_FORWARD: &[u16] = &[151, 550, 350, 253, 410, 480, 559, 560, 556, 160, 500];

/// Message ids DUNE's UDP transport forwards (subset): EntityState, EntityList,
/// SimulatedState, LogBookEntry, Heartbeat, TextMessage, GpsFix, EstimatedState,
/// DesiredSpeed, PathControlState, FollowRefState, VehicleState, PlanSpecification,
/// PlanDB, PlanControl, PlanControlState, PlanGeneration. Not Announce, not Abort.
pub const UDP_FORWARD: &[u16] = &[
    1, 5, 50, 103, 150, 160, 253, 350, 402, 410, 480, 500, 551, 556, 559, 560, 562,
];

/// DUNE's UDP rate limiters, Hz per (message id, source entity).
pub const UDP_RATE_LIMITS: &[(u16, f64)] = &[(350, 2.0), (50, 0.5), (1, 1.0)];

/// What a transport received: the packet and where it came from (for logs).
#[derive(Debug, Clone)]
pub struct Inbound {
    /// The packet.
    pub packet: Packet,
    /// Transport name ("tcp", "udp", "discovery").
    pub via: &'static str,
}
