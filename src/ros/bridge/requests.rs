//! Request identity: the bridge owns its vehicle's IMC PlanControl request-id space (pure,
//! time is an argument).
//!
//! # Rule (also in `docs/ros-interface.md`, "Request identity")
//!
//! * Every PlanControl the bridge sends to its vehicle - from the
//!   `imc/plan_control_request` topic, the `plan_control` and `stop_plan` services, the
//!   watchdog, and any action server added later - goes out under an IMC request id
//!   [`allocate`](RequestIds::allocate)d here, never under an id chosen by a caller. So no
//!   caller can take an id another caller's request holds, and the link's tracker never
//!   refuses a request as a duplicate of someone else's.
//! * An allocated id is bound to the [`Client`] that sent the request, and stays bound
//!   for [`LINGER`] after the request ended, so the vehicle's late replies with that id
//!   (DUNE's "executing maneuver", "plan completed") still go to the same client. Ids are
//!   not reused while bound.
//! * A vehicle reply is published on `imc/plan_control_reply` [`route`](RequestIds::route)d
//!   to its client: `request_id` = the client's own id (topic clients; the IMC id for the
//!   others), `client` = its name, `client_guid` = its DDS writer GUID. A reply to a
//!   request that did not come through this bridge (another IMC system's, or an id no
//!   longer bound) has an empty `client_guid`: no ROS client can take it for its own.
//! * A reply is bound to a request only if it is addressed to the bridge and echoes the
//!   request's `op` (another IMC system talking to the same vehicle uses its own ids).
//! * A topic client may have one request per own id in flight (a second one with the same
//!   `(client_guid, request_id)` is refused: its replies could not be told apart), and the
//!   vehicle at most `limit` requests in flight from all clients together (more are
//!   refused with [`Refusal::TooMany`]; the caller answers with a FAILURE).

use std::collections::BTreeMap;
use std::time::Duration;

use crate::clock::{self, Time};

use crate::ros::msg;

/// How long a finished request's id stays bound to its client (late replies).
pub const LINGER: Duration = Duration::from_secs(120);
/// Most finished-but-bound ids kept (the oldest is unbound first beyond this).
pub const MAX_LINGERING: usize = 4096;
/// Default per-vehicle limit of requests in flight.
pub const DEFAULT_MAX_IN_FLIGHT: usize = 16;

/// Where a request came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// `/<v>/imc/plan_control_request`.
    Topic,
    /// `/<v>/plan_control` service.
    Service,
    /// `/<v>/stop_plan` service.
    StopPlan,
    /// `/<v>/abort` service (IMC Abort, not a PlanControl: audited only).
    Abort,
    /// The bridge's own watchdog (parking the vehicle).
    Watchdog,
    /// The `/<v>/execute_plan` action (goal START, cancel STOP).
    Action,
}

/// Who sent a request.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Client {
    /// Interface the request came in on.
    pub source: Source,
    /// DDS writer GUID of the request's publisher or service client, 32 lowercase hex
    /// digits; empty for the bridge itself.
    pub guid: String,
    /// A name: the topic request's `client` field, or the bridge's own name for its
    /// watchdog.
    pub name: String,
    /// The client's own request id (topic clients), echoed in replies to it.
    pub own_request_id: Option<u16>,
}

impl Client {
    /// The bridge itself (its watchdog).
    pub fn bridge(source: Source, name: &str) -> Self {
        Client {
            source,
            guid: String::new(),
            name: name.to_string(),
            own_request_id: None,
        }
    }
}

/// 16 GUID bytes as 32 lowercase hex digits (the `client_guid` format).
pub fn guid_hex(bytes: &[u8]) -> String {
    use std::fmt::Write;
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// The participant part (GUID prefix, 24 hex digits) of a `client_guid`.
pub fn participant_of(guid: &str) -> String {
    guid.get(..24).unwrap_or(guid).to_string()
}

/// Why a request gets no id.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Refusal {
    /// The vehicle has `limit` requests in flight already.
    #[error("{limit} requests already in flight to this vehicle (the bridge's limit)")]
    TooMany {
        /// The limit.
        limit: usize,
    },
    /// The same client has a request with this own id in flight.
    #[error("request id {request_id} of this client is already in flight")]
    DuplicateId {
        /// The client's id.
        request_id: u16,
    },
    /// Every IMC id is bound (cannot happen with the bounds above; kept for safety).
    #[error("no free IMC request id")]
    NoFreeId,
}

#[derive(Debug, Clone)]
struct Route {
    client: Client,
    op: u8,
    /// When the request ended; `None` while in flight.
    finished: Option<Time>,
}

/// The id space of one vehicle (see the [module rule](self)).
#[derive(Debug, Clone)]
pub struct RequestIds {
    limit: usize,
    routes: BTreeMap<u16, Route>,
    next: u16,
}

impl RequestIds {
    /// At most `limit` requests in flight (at least 1).
    pub fn new(limit: usize) -> Self {
        RequestIds {
            limit: limit.max(1),
            routes: BTreeMap::new(),
            next: 1,
        }
    }

    /// Requests in flight.
    pub fn in_flight(&self) -> usize {
        self.routes
            .values()
            .filter(|r| r.finished.is_none())
            .count()
    }

    /// The limit of requests in flight.
    pub fn limit(&self) -> usize {
        self.limit
    }

    fn unbind_expired(&mut self, now: Time) {
        self.routes.retain(|_, r| {
            r.finished
                .is_none_or(|t| (now - t).max(0.0) < clock::secs(LINGER))
        });
        let lingering = self.routes.len() - self.in_flight();
        if lingering > MAX_LINGERING {
            let mut finished: Vec<(Time, u16)> = self
                .routes
                .iter()
                .filter_map(|(id, r)| r.finished.map(|t| (t, *id)))
                .collect();
            finished.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for (_, id) in finished.into_iter().take(lingering - MAX_LINGERING) {
                self.routes.remove(&id);
            }
        }
    }

    /// An IMC request id for a request `op` of `client` at `now`, bound to it.
    pub fn allocate(&mut self, client: Client, op: u8, now: Time) -> Result<u16, Refusal> {
        self.unbind_expired(now);
        if self.in_flight() >= self.limit {
            return Err(Refusal::TooMany { limit: self.limit });
        }
        if let Some(own) = client.own_request_id {
            let duplicate = self.routes.values().any(|r| {
                r.finished.is_none()
                    && r.client.source == client.source
                    && r.client.guid == client.guid
                    && r.client.own_request_id == Some(own)
            });
            if duplicate {
                return Err(Refusal::DuplicateId { request_id: own });
            }
        }
        // Bound ids are at most limit + MAX_LINGERING < u16::MAX, so this ends.
        for _ in 0..u16::MAX {
            let id = self.next;
            self.next = match self.next.wrapping_add(1) {
                0 => 1,
                n => n,
            };
            if let std::collections::btree_map::Entry::Vacant(e) = self.routes.entry(id) {
                e.insert(Route {
                    client,
                    op,
                    finished: None,
                });
                return Ok(id);
            }
        }
        Err(Refusal::NoFreeId)
    }

    /// The request under `imc_id` ended at `now` (its id stays bound for [`LINGER`]).
    pub fn finish(&mut self, imc_id: u16, now: Time) {
        if let Some(r) = self.routes.get_mut(&imc_id) {
            r.finished.get_or_insert(now);
        }
    }

    /// The client bound to `imc_id`, if any.
    pub fn client(&self, imc_id: u16) -> Option<&Client> {
        self.routes.get(&imc_id).map(|r| &r.client)
    }

    /// Rewrites a vehicle reply (its `request_id` the IMC id) for the client whose request
    /// it answers; `addressed_to_bridge`: the IMC packet was addressed to the bridge (or to
    /// anyone, from the vehicle). Returns the client, `None` when the reply is no ROS
    /// client's (then `client` and `client_guid` are cleared and `request_id` stays the
    /// IMC id).
    pub fn route(
        &self,
        reply: &mut msg::PlanControl,
        addressed_to_bridge: bool,
    ) -> Option<&Client> {
        let route = self
            .routes
            .get(&reply.request_id)
            .filter(|r| addressed_to_bridge && r.op == reply.op);
        match route {
            Some(r) => {
                reply.request_id = r.client.own_request_id.unwrap_or(reply.request_id);
                reply.client = r.client.name.clone();
                reply.client_guid = r.client.guid.clone();
                Some(&r.client)
            }
            None => {
                reply.client.clear();
                reply.client_guid.clear();
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn topic(guid: &str, name: &str, own: u16) -> Client {
        Client {
            source: Source::Topic,
            guid: guid.into(),
            name: name.into(),
            own_request_id: Some(own),
        }
    }

    fn service(guid: &str) -> Client {
        Client {
            source: Source::Service,
            guid: guid.into(),
            name: String::new(),
            own_request_id: None,
        }
    }

    fn reply(imc_id: u16, op: u8) -> msg::PlanControl {
        msg::PlanControl {
            r#type: msg::PlanControl::TYPE_SUCCESS,
            op,
            request_id: imc_id,
            ..Default::default()
        }
    }

    const START: u8 = msg::PlanControl::OP_START;

    #[test]
    fn the_participant_is_the_guid_prefix() {
        assert_eq!(participant_of(&"01".repeat(16)), "01".repeat(12));
        assert_eq!(participant_of("short"), "short");
        assert_eq!(participant_of(""), "");
    }

    #[test]
    fn topic_and_service_requests_with_the_same_id_in_flight_reach_their_own_clients() {
        let t0 = 1000.0;
        let mut ids = RequestIds::new(8);
        // A service call takes IMC id 1 ...
        let service_id = ids.allocate(service("aa"), START, t0).unwrap();
        assert_eq!(service_id, 1);
        // ... and a topic client sends its own id 1 while it is in flight: accepted, under
        // another IMC id (the old bridge forwarded id 1 as is and the tracker refused it).
        let topic_id = ids
            .allocate(topic("bb", "coordinator", 1), START, t0)
            .unwrap();
        assert_ne!(topic_id, service_id);
        assert_eq!(ids.in_flight(), 2);

        // The vehicle answers both: each reply is routed to its own client only.
        let mut to_topic = reply(topic_id, START);
        assert_eq!(
            ids.route(&mut to_topic, true).unwrap().source,
            Source::Topic
        );
        assert_eq!(
            (
                to_topic.request_id,
                to_topic.client.as_str(),
                to_topic.client_guid.as_str()
            ),
            (1, "coordinator", "bb")
        );
        let mut to_service = reply(service_id, START);
        assert_eq!(
            ids.route(&mut to_service, true).unwrap().source,
            Source::Service
        );
        assert_eq!(
            (to_service.request_id, to_service.client_guid.as_str()),
            (1, "aa")
        );
        // Same request_id on the topic, but the identities differ: the topic client that
        // matches on (client_guid, request_id) takes only its own.
        assert_ne!(to_topic.client_guid, to_service.client_guid);
    }

    #[test]
    fn colliding_topic_clients_get_distinct_ids_and_own_replies() {
        let t0 = 1000.0;
        let mut ids = RequestIds::new(8);
        let a = ids.allocate(topic("aa", "x", 7), START, t0).unwrap();
        let b = ids.allocate(topic("bb", "x", 7), START, t0).unwrap();
        assert_ne!(a, b);
        let (mut ra, mut rb) = (reply(a, START), reply(b, START));
        ids.route(&mut ra, true);
        ids.route(&mut rb, true);
        assert_eq!((ra.request_id, ra.client_guid.as_str()), (7, "aa"));
        assert_eq!((rb.request_id, rb.client_guid.as_str()), (7, "bb"));
        // The same client reusing its id while in flight is refused.
        assert_eq!(
            ids.allocate(topic("aa", "x", 7), START, t0),
            Err(Refusal::DuplicateId { request_id: 7 })
        );
        ids.finish(a, t0);
        assert!(ids.allocate(topic("aa", "x", 7), START, t0).is_ok());
    }

    #[test]
    fn foreign_and_misaddressed_replies_belong_to_nobody() {
        let t0 = 1000.0;
        let mut ids = RequestIds::new(8);
        let id = ids.allocate(topic("aa", "c", 3), START, t0).unwrap();
        // Another IMC system's reply with the same id: not addressed to the bridge.
        let mut r = reply(id, START);
        r.client = "spoof".into();
        r.client_guid = "aa".into();
        assert!(ids.route(&mut r, false).is_none());
        assert_eq!(
            (r.request_id, r.client.as_str(), r.client_guid.as_str()),
            (id, "", "")
        );
        // Another op under the same id.
        let mut r = reply(id, msg::PlanControl::OP_STOP);
        assert!(ids.route(&mut r, true).is_none());
        // An id never allocated.
        let mut r = reply(id + 100, START);
        assert!(ids.route(&mut r, true).is_none());
        assert!(r.client_guid.is_empty());
    }

    #[test]
    fn late_replies_route_while_lingering_then_ids_are_reused() {
        let t0 = 1000.0;
        let mut ids = RequestIds::new(2);
        let id = ids.allocate(topic("aa", "c", 3), START, t0).unwrap();
        ids.finish(id, t0);
        assert_eq!(ids.in_flight(), 0);
        let mut late = reply(id, START);
        assert!(ids.route(&mut late, true).is_some());
        assert_eq!(late.request_id, 3);
        // Not reused while bound.
        let other = ids.allocate(service("bb"), START, t0).unwrap();
        assert_ne!(other, id);
        ids.finish(other, t0);
        // After LINGER the binding is gone.
        let later = t0 + clock::secs(LINGER);
        let _ = ids.allocate(service("cc"), START, later).unwrap();
        assert!(ids.client(id).is_none());
    }

    #[test]
    fn in_flight_limit_refuses_beyond_it() {
        let t0 = 1000.0;
        let mut ids = RequestIds::new(3);
        let taken: Vec<u16> = (0..3)
            .map(|i| ids.allocate(topic("aa", "c", i), START, t0).unwrap())
            .collect();
        assert_eq!(
            ids.allocate(service("bb"), START, t0),
            Err(Refusal::TooMany { limit: 3 })
        );
        ids.finish(taken[0], t0);
        assert!(ids.allocate(service("bb"), START, t0).is_ok());
    }

    #[test]
    fn ids_wrap_and_skip_bound_ones() {
        let t0 = 1000.0;
        let mut ids = RequestIds::new(4);
        let first = ids.allocate(service("a"), START, t0).unwrap();
        ids.next = u16::MAX;
        assert_eq!(ids.allocate(service("b"), START, t0).unwrap(), u16::MAX);
        // 0 is skipped, 1 is bound.
        assert_eq!(first, 1);
        assert_eq!(ids.allocate(service("c"), START, t0).unwrap(), 2);
    }

    #[test]
    fn lingering_ids_are_bounded() {
        let t0 = 1000.0;
        let mut ids = RequestIds::new(1);
        for i in 0..(MAX_LINGERING + 10) {
            let id = ids.allocate(service("a"), START, t0).unwrap();
            ids.finish(id, t0 + i as f64 / 1000.0);
        }
        let _ = ids.allocate(service("a"), START, t0).unwrap();
        assert!(ids.routes.len() <= MAX_LINGERING + 1);
    }

    #[test]
    fn guid_hex_is_32_lowercase_digits() {
        let g = guid_hex(&[
            0x01, 0xab, 0xff, 0x00, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x10,
        ]);
        assert_eq!(g, "01abff00000000000000000000000010");
    }
}
