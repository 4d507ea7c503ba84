//! [`RequestTracker`]: match requests with their replies, resend, give up (pure, sans-IO).
//!
//! Generic over the request type `Q` and the reply type `P`, so it serves PlanControl and
//! PlanDB alike (one tracker per message type: request ids are per type in IMC).
//!
//! # Protocol (the driver's side)
//!
//! * [`insert`](RequestTracker::insert) a request at `now` (ids from
//!   [`allocate_id`](RequestTracker::allocate_id) or the caller's own).
//! * While the link can transmit, call [`poll_transmit`](RequestTracker::poll_transmit) until
//!   it returns `None` and send what it yields; it counts the attempt.
//! * Feed every reply with [`on_reply`](RequestTracker::on_reply), classified as
//!   [`ReplyClass`].
//! * Sleep until [`poll_timeout`](RequestTracker::poll_timeout), then call
//!   [`handle_timeout`](RequestTracker::handle_timeout).
//! * Drain [`poll_event`](RequestTracker::poll_event): each request ends exactly once, as
//!   [`TrackerEvent::Acknowledged`] or [`TrackerEvent::Failed`].
//!
//! # Invariants
//!
//! * A request is *acknowledged* by its first SUCCESS or FAILURE reply; IN_PROGRESS replies
//!   are collected but not final. After the final reply the entry is gone: later replies
//!   with the same id (DUNE's "executing maneuver", "plan completed") are not matched here
//!   (the driver still delivers them to subscribers).
//! * A request is resent every `retry_period` until *any* reply arrives (an IN_PROGRESS
//!   proves the vehicle has it) and fails at `deadline` after insertion if no final reply
//!   came. The deadline never moves, so nothing waits longer than `deadline`.
//! * Ids in flight are unique; allocated ids wrap around `1..=u16::MAX` (0 is left to
//!   "allocate for me" callers) and skip ids in flight.

use std::collections::BTreeMap;
use std::collections::VecDeque;
use std::time::Duration;

use crate::clock::{self, Time};
use crate::link::error::LinkError;

/// Most requests in flight per tracker (more: [`LinkError::QueueFull`]).
pub const MAX_IN_FLIGHT: usize = 1024;
/// Most replies kept per request (further IN_PROGRESS replies are dropped; the final one is
/// always kept).
pub const MAX_REPLIES: usize = 64;

/// What a reply says about its request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplyClass {
    /// Received and being worked on (not final).
    InProgress,
    /// Done successfully (final).
    Success,
    /// Refused or failed (final).
    Failure,
}

impl ReplyClass {
    /// SUCCESS and FAILURE are final.
    pub fn is_final(self) -> bool {
        !matches!(self, ReplyClass::InProgress)
    }
}

/// One transmission the driver must make.
#[derive(Debug, Clone, PartialEq)]
pub struct Transmit<Q> {
    /// Request id.
    pub request_id: u16,
    /// The request to send.
    pub request: Q,
    /// 1 for the first transmission, 2 for the first resend, ...
    pub attempt: u32,
}

/// How a request ended.
#[derive(Debug, Clone, PartialEq)]
pub enum TrackerEvent<P> {
    /// A final reply arrived; `replies` holds every reply seen, the final one last.
    Acknowledged {
        /// Request id.
        request_id: u16,
        /// Every reply seen, in arrival order; the last is the final one.
        replies: Vec<P>,
        /// How many times the request was sent.
        attempts: u32,
    },
    /// The deadline passed without a final reply.
    Failed {
        /// Request id.
        request_id: u16,
        /// IN_PROGRESS replies seen, if any.
        replies: Vec<P>,
        /// How many times the request was sent.
        attempts: u32,
    },
}

impl<P> TrackerEvent<P> {
    /// The request id the event is about.
    pub fn request_id(&self) -> u16 {
        match self {
            TrackerEvent::Acknowledged { request_id, .. }
            | TrackerEvent::Failed { request_id, .. } => *request_id,
        }
    }
}

#[derive(Debug)]
struct Entry<Q, P> {
    request: Q,
    attempts: u32,
    /// `None` once a reply proved the vehicle has the request.
    next_send: Option<Time>,
    deadline: Time,
    replies: Vec<P>,
}

/// Request/reply matching with resend and deadline (see the [module docs](self)).
#[derive(Debug)]
pub struct RequestTracker<Q, P> {
    retry_period: Duration,
    deadline: Duration,
    entries: BTreeMap<u16, Entry<Q, P>>,
    events: VecDeque<TrackerEvent<P>>,
    next_id: u16,
}

impl<Q: Clone, P> RequestTracker<Q, P> {
    /// Resend every `retry_period`; fail `deadline` after insertion.
    pub fn new(retry_period: Duration, deadline: Duration) -> Self {
        RequestTracker {
            retry_period,
            deadline,
            entries: BTreeMap::new(),
            events: VecDeque::new(),
            next_id: 1,
        }
    }

    /// A fresh request id: wraps around `1..=u16::MAX`, skips ids in flight.
    pub fn allocate_id(&mut self) -> Result<u16, LinkError> {
        if self.entries.len() >= MAX_IN_FLIGHT {
            return Err(LinkError::QueueFull);
        }
        // At most MAX_IN_FLIGHT ids are taken, so this ends within MAX_IN_FLIGHT + 1 steps.
        loop {
            let id = self.next_id;
            self.next_id = match self.next_id.wrapping_add(1) {
                0 => 1,
                n => n,
            };
            if !self.entries.contains_key(&id) {
                return Ok(id);
            }
        }
    }

    /// Start tracking `request` under `request_id` at `now`; its first transmission is due
    /// at once.
    pub fn insert(&mut self, request_id: u16, request: Q, now: Time) -> Result<(), LinkError> {
        if self.entries.contains_key(&request_id) {
            return Err(LinkError::RequestIdInUse { request_id });
        }
        if self.entries.len() >= MAX_IN_FLIGHT {
            return Err(LinkError::QueueFull);
        }
        let deadline = now + clock::secs(self.deadline);
        self.entries.insert(
            request_id,
            Entry {
                request,
                attempts: 0,
                next_send: Some(now),
                deadline,
                replies: Vec::new(),
            },
        );
        Ok(())
    }

    /// The next transmission due at `now`, counted as made. Call only when the link can
    /// actually send (otherwise the attempt is lost, but the deadline still holds).
    pub fn poll_transmit(&mut self, now: Time) -> Option<Transmit<Q>> {
        let retry = self.retry_period;
        let (id, entry) = self
            .entries
            .iter_mut()
            .filter(|(_, e)| e.deadline > now)
            .find(|(_, e)| e.next_send.is_some_and(|t| t <= now))?;
        entry.attempts = entry.attempts.saturating_add(1);
        entry.next_send = Some(now + clock::secs(retry));
        Some(Transmit {
            request_id: *id,
            request: entry.request.clone(),
            attempt: entry.attempts,
        })
    }

    /// The request in flight under `request_id`, if any (for the driver's own matching
    /// checks, e.g. that a reply echoes the request's `op`).
    pub fn get(&self, request_id: u16) -> Option<&Q> {
        self.entries.get(&request_id).map(|e| &e.request)
    }

    /// A reply for `request_id`. Returns true if it matched a request in flight.
    pub fn on_reply(&mut self, request_id: u16, class: ReplyClass, reply: P) -> bool {
        let Some(entry) = self.entries.get_mut(&request_id) else {
            return false;
        };
        entry.next_send = None;
        if class.is_final() {
            if let Some(mut entry) = self.entries.remove(&request_id) {
                entry.replies.push(reply);
                self.events.push_back(TrackerEvent::Acknowledged {
                    request_id,
                    replies: entry.replies,
                    attempts: entry.attempts,
                });
            }
        } else if entry.replies.len() < MAX_REPLIES.saturating_sub(1) {
            entry.replies.push(reply);
        }
        true
    }

    /// Fail every request whose deadline is at or before `now`.
    pub fn handle_timeout(&mut self, now: Time) {
        let expired: Vec<u16> = self
            .entries
            .iter()
            .filter(|(_, e)| e.deadline <= now)
            .map(|(id, _)| *id)
            .collect();
        for request_id in expired {
            if let Some(entry) = self.entries.remove(&request_id) {
                self.events.push_back(TrackerEvent::Failed {
                    request_id,
                    replies: entry.replies,
                    attempts: entry.attempts,
                });
            }
        }
    }

    /// Stop tracking `request_id` without an event (the caller gave up). True if it was in
    /// flight.
    pub fn cancel(&mut self, request_id: u16) -> bool {
        self.entries.remove(&request_id).is_some()
    }

    /// When the driver must call [`handle_timeout`](Self::handle_timeout) or
    /// [`poll_transmit`](Self::poll_transmit) next. Resend times count only if
    /// `can_transmit` (so a disconnected driver does not spin on overdue resends).
    pub fn poll_timeout(&self, can_transmit: bool) -> Option<Time> {
        self.entries.values().fold(None, |soonest, e| {
            let send = if can_transmit { e.next_send } else { None };
            clock::earliest(clock::earliest(soonest, Some(e.deadline)), send)
        })
    }

    /// The next finished request.
    pub fn poll_event(&mut self) -> Option<TrackerEvent<P>> {
        self.events.pop_front()
    }

    /// Requests in flight.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// No request in flight.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Ids of the requests in flight, ascending.
    pub fn in_flight(&self) -> impl Iterator<Item = u16> + '_ {
        self.entries.keys().copied()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// A second, as the tracker is configured and as its clock counts.
    const D: Duration = Duration::from_secs(1);
    const S: Time = 1.0;

    fn tracker() -> RequestTracker<&'static str, &'static str> {
        RequestTracker::new(2 * D, 5 * D)
    }

    #[test]
    fn first_transmit_is_immediate_then_every_retry_period() {
        let t0: Time = 1000.0;
        let mut t = tracker();
        t.insert(7, "start", t0).unwrap();
        assert_eq!(t.poll_timeout(true), Some(t0));
        let tx = t.poll_transmit(t0).unwrap();
        assert_eq!((tx.request_id, tx.request, tx.attempt), (7, "start", 1));
        assert_eq!(t.poll_transmit(t0), None);
        assert_eq!(t.poll_timeout(true), Some(t0 + 2.0 * S));
        assert_eq!(t.poll_transmit(t0 + S), None);
        assert_eq!(t.poll_transmit(t0 + 2.0 * S).unwrap().attempt, 2);
        assert_eq!(t.poll_transmit(t0 + 4.0 * S).unwrap().attempt, 3);
        // Deadline at 5 s comes before the next resend at 6 s.
        assert_eq!(t.poll_timeout(true), Some(t0 + 5.0 * S));
    }

    #[test]
    fn in_progress_stops_resends_success_acknowledges() {
        let t0: Time = 1000.0;
        let mut t = tracker();
        t.insert(1, "db set", t0).unwrap();
        t.poll_transmit(t0).unwrap();
        assert!(t.on_reply(1, ReplyClass::InProgress, "working"));
        assert_eq!(t.poll_transmit(t0 + 3.0 * S), None);
        assert_eq!(t.poll_event(), None);
        assert_eq!(t.poll_timeout(true), Some(t0 + 5.0 * S));
        assert!(t.on_reply(1, ReplyClass::Success, "done"));
        assert_eq!(
            t.poll_event(),
            Some(TrackerEvent::Acknowledged {
                request_id: 1,
                replies: vec!["working", "done"],
                attempts: 1
            })
        );
        assert!(t.is_empty());
        // A later reply with the same id (e.g. "executing maneuver") no longer matches.
        assert!(!t.on_reply(1, ReplyClass::Success, "executing"));
        assert_eq!(t.poll_event(), None);
    }

    #[test]
    fn failure_is_final() {
        let t0: Time = 1000.0;
        let mut t = tracker();
        t.insert(3, "start", t0).unwrap();
        t.poll_transmit(t0);
        t.poll_transmit(t0 + 2.0 * S);
        t.on_reply(3, ReplyClass::Failure, "undefined plan");
        assert_eq!(
            t.poll_event(),
            Some(TrackerEvent::Acknowledged {
                request_id: 3,
                replies: vec!["undefined plan"],
                attempts: 2
            })
        );
        assert_eq!(t.poll_timeout(true), None);
    }

    #[test]
    fn deadline_fails_with_attempt_count() {
        let t0: Time = 1000.0;
        let mut t = tracker();
        t.insert(9, "start", t0).unwrap();
        let mut now = t0;
        while let Some(when) = t.poll_timeout(true) {
            now = when;
            t.handle_timeout(now);
            while t.poll_transmit(now).is_some() {}
        }
        assert_eq!(now, t0 + 5.0 * S);
        assert_eq!(
            t.poll_event(),
            Some(TrackerEvent::Failed {
                request_id: 9,
                replies: vec![],
                attempts: 3
            })
        );
        assert!(t.is_empty());
    }

    #[test]
    fn no_transmit_without_link_but_deadline_holds() {
        let t0: Time = 1000.0;
        let mut t = tracker();
        t.insert(1, "start", t0).unwrap();
        // Disconnected: the only wake-up is the deadline.
        assert_eq!(t.poll_timeout(false), Some(t0 + 5.0 * S));
        t.handle_timeout(t0 + 5.0 * S);
        assert!(matches!(
            t.poll_event(),
            Some(TrackerEvent::Failed { attempts: 0, .. })
        ));
        // A late transmit after the deadline yields nothing.
        t.insert(2, "x", t0).unwrap();
        assert_eq!(t.poll_transmit(t0 + 6.0 * S), None);
    }

    #[test]
    fn ids_unique_wrapping_and_skip_in_flight() {
        let t0: Time = 1000.0;
        let mut t = tracker();
        assert_eq!(t.allocate_id().unwrap(), 1);
        t.insert(2, "caller chose 2", t0).unwrap();
        assert_eq!(t.allocate_id().unwrap(), 3);
        assert!(matches!(
            t.insert(2, "again", t0),
            Err(LinkError::RequestIdInUse { request_id: 2 })
        ));
        t.next_id = u16::MAX;
        assert_eq!(t.allocate_id().unwrap(), u16::MAX);
        assert_eq!(t.allocate_id().unwrap(), 1);
        assert_eq!(t.allocate_id().unwrap(), 3);
    }

    #[test]
    fn bounded_in_flight() {
        let t0: Time = 1000.0;
        let mut t = tracker();
        for _ in 0..MAX_IN_FLIGHT {
            let id = t.allocate_id().unwrap();
            t.insert(id, "r", t0).unwrap();
        }
        assert!(matches!(t.allocate_id(), Err(LinkError::QueueFull)));
        assert!(matches!(t.insert(0, "r", t0), Err(LinkError::QueueFull)));
        assert!(t.cancel(1));
        let id = t.allocate_id().unwrap();
        assert_eq!(id, MAX_IN_FLIGHT as u16 + 1);
        t.insert(id, "r", t0).unwrap();
    }

    #[test]
    fn replies_are_bounded_final_kept() {
        let t0: Time = 1000.0;
        let mut t = tracker();
        t.insert(1, "r", t0).unwrap();
        for _ in 0..1000 {
            t.on_reply(1, ReplyClass::InProgress, "p");
        }
        t.on_reply(1, ReplyClass::Success, "final");
        match t.poll_event() {
            Some(TrackerEvent::Acknowledged { replies, .. }) => {
                assert_eq!(replies.len(), MAX_REPLIES);
                assert_eq!(replies.last(), Some(&"final"));
            }
            other => panic!("{other:?}"),
        }
    }

    #[derive(Debug, Clone)]
    enum Step {
        Insert,
        Reply(u16, u8),
        Advance(u16),
        Transmit,
    }

    fn step() -> impl proptest::strategy::Strategy<Value = Step> {
        use proptest::prelude::*;
        prop_oneof![
            Just(Step::Insert),
            (1u16..12, 0u8..3).prop_map(|(id, c)| Step::Reply(id, c)),
            (0u16..3000).prop_map(Step::Advance),
            Just(Step::Transmit),
        ]
    }

    proptest::proptest! {
        /// Whatever happens, every request ends exactly once, never after its deadline,
        /// and an acknowledged one ends with a final reply.
        #[test]
        fn every_request_ends_exactly_once_by_its_deadline(
            steps in proptest::collection::vec(step(), 0..200)
        ) {
            let t0: Time = 1000.0;
            let mut now = t0;
            let mut t: RequestTracker<u16, ReplyClass> = RequestTracker::new(2 * D, 5 * D);
            let mut started = std::collections::HashMap::new();
            let mut ended = std::collections::HashMap::new();
            let drain = |t: &mut RequestTracker<u16, ReplyClass>,
                         ended: &mut std::collections::HashMap<u16, u32>| {
                while let Some(e) = t.poll_event() {
                    if let TrackerEvent::Acknowledged { replies, .. } = &e {
                        proptest::prop_assert!(replies.last().is_some_and(|c| c.is_final()));
                    }
                    *ended.entry(e.request_id()).or_insert(0) += 1;
                }
                Ok(())
            };
            for s in steps {
                match s {
                    Step::Insert => {
                        if let Ok(id) = t.allocate_id() {
                            t.insert(id, id, now).unwrap();
                            proptest::prop_assert!(started.insert(id, now).is_none());
                        }
                    }
                    Step::Reply(id, c) => {
                        let class = [ReplyClass::InProgress, ReplyClass::Success, ReplyClass::Failure][c as usize];
                        t.on_reply(id, class, class);
                    }
                    Step::Advance(ms) => {
                        now += f64::from(ms) / 1000.0;
                        t.handle_timeout(now);
                    }
                    Step::Transmit => while t.poll_transmit(now).is_some() {},
                }
                drain(&mut t, &mut ended)?;
                // The clock only moves with handle_timeout, so nothing in flight is past
                // its deadline.
                for id in t.in_flight() {
                    proptest::prop_assert!(started[&id] + 5.0 * S > now);
                }
            }
            // Run the clock out: everything ends.
            now += 6.0 * S;
            t.handle_timeout(now);
            drain(&mut t, &mut ended)?;
            proptest::prop_assert!(t.is_empty());
            proptest::prop_assert_eq!(ended.len(), started.len());
            proptest::prop_assert!(ended.values().all(|&n| n == 1));
        }
    }

    #[test]
    fn unknown_reply_is_not_matched() {
        let mut t = tracker();
        assert!(!t.on_reply(5, ReplyClass::Success, "x"));
        assert_eq!(t.poll_event(), None);
    }
}
