//! Request/reply message types (PlanControl, PlanDB) as the tracker sees them.

use std::collections::HashMap;

use tokio::sync::oneshot;

use crate::imc::{Message, PlanControl, PlanControlType, PlanDB, PlanDBType};
use crate::link::error::LinkError;
use crate::link::tracker::{ReplyClass, RequestTracker, TrackerEvent};

/// What a request ended with: every reply seen for its id up to the final one.
#[derive(Debug, Clone, PartialEq)]
pub struct RequestOutcome<R = PlanControl> {
    /// The request id used on the wire (allocated by the link if the caller gave 0).
    pub request_id: u16,
    /// Every reply seen for this request, in arrival order (IN_PROGRESS ones, then the
    /// final one, which is also in [`final_reply`](Self::final_reply)).
    pub replies: Vec<R>,
    /// The first SUCCESS or FAILURE reply.
    pub final_reply: R,
    /// How many times the request was sent.
    pub attempts: u32,
}

/// A message type that carries requests and replies matched by `request_id`.
pub trait Conversation: Clone + Send + 'static {
    /// The request id.
    fn request_id(&self) -> u16;
    /// Set the request id.
    fn set_request_id(&mut self, id: u16);
    /// The raw `type` value.
    fn type_value(&self) -> u8;
    /// The raw `op` value.
    fn op_value(&self) -> u8;
    /// `None` for REQUEST (and unknown type values), otherwise how the reply counts.
    fn reply_class(&self) -> Option<ReplyClass>;
    /// True if this is a REQUEST.
    fn is_request(&self) -> bool;
    /// As a [`Message`].
    fn to_message(&self) -> Message;
    /// Borrow from a [`Message`] of this type.
    fn from_message(message: &Message) -> Option<&Self>;
}

fn class(value: u8) -> Option<ReplyClass> {
    // PlanControlType and PlanDBType share their values (1 SUCCESS, 2 FAILURE, 3 IN_PROGRESS).
    match value {
        1 => Some(ReplyClass::Success),
        2 => Some(ReplyClass::Failure),
        3 => Some(ReplyClass::InProgress),
        _ => None,
    }
}

/// The two IMC request/reply messages have the same shape (`request_id`, `type`, `op`;
/// a REQUEST type), so one implementation serves both.
macro_rules! conversation {
    ($msg:ident, $type:ident) => {
        impl Conversation for $msg {
            fn request_id(&self) -> u16 {
                self.request_id
            }
            fn set_request_id(&mut self, id: u16) {
                self.request_id = id;
            }
            fn type_value(&self) -> u8 {
                self.r#type.0
            }
            fn op_value(&self) -> u8 {
                self.op.0
            }
            fn reply_class(&self) -> Option<ReplyClass> {
                class(self.r#type.0)
            }
            fn is_request(&self) -> bool {
                self.r#type == $type::REQUEST
            }
            fn to_message(&self) -> Message {
                Message::$msg(self.clone())
            }
            fn from_message(message: &Message) -> Option<&Self> {
                match message {
                    Message::$msg(m) => Some(m),
                    _ => None,
                }
            }
        }
    };
}

conversation!(PlanControl, PlanControlType);
conversation!(PlanDB, PlanDBType);

/// Where a request's outcome goes.
pub(crate) type Waiter<R> = oneshot::Sender<Result<RequestOutcome<R>, LinkError>>;

/// One message type's tracker plus the callers waiting on it.
pub(crate) struct Pending<R: Conversation> {
    pub tracker: RequestTracker<R, R>,
    waiters: HashMap<u16, Waiter<R>>,
}

impl<R: Conversation> Pending<R> {
    pub fn new(tracker: RequestTracker<R, R>) -> Self {
        Pending {
            tracker,
            waiters: HashMap::new(),
        }
    }

    /// Track `request` (id 0: allocate one) at `now`; on error the caller is told at once.
    pub fn start(&mut self, mut request: R, waiter: Waiter<R>, now: crate::clock::Time) {
        if !request.is_request() {
            let _ = waiter.send(Err(LinkError::NotARequest {
                r#type: request.type_value(),
            }));
            return;
        }
        let id = match request.request_id() {
            0 => match self.tracker.allocate_id() {
                Ok(id) => id,
                Err(e) => {
                    let _ = waiter.send(Err(e));
                    return;
                }
            },
            id => id,
        };
        request.set_request_id(id);
        match self.tracker.insert(id, request, now) {
            Ok(()) => {
                self.waiters.insert(id, waiter);
            }
            Err(e) => {
                let _ = waiter.send(Err(e));
            }
        }
    }

    /// Feed a reply; true if it matched a request in flight (same id and op).
    pub fn on_reply(&mut self, reply: &R) -> bool {
        let Some(class) = reply.reply_class() else {
            return false;
        };
        let id = reply.request_id();
        match self.tracker.get(id) {
            Some(req) if req.op_value() == reply.op_value() => {
                self.tracker.on_reply(id, class, reply.clone())
            }
            _ => false,
        }
    }

    /// Resolve finished requests; returns (how many finished, how many of them failed).
    pub fn resolve(&mut self) -> (u64, u64) {
        let mut failed = 0u64;
        let mut finished = 0u64;
        while let Some(event) = self.tracker.poll_event() {
            finished = finished.saturating_add(1);
            let waiter = self.waiters.remove(&event.request_id());
            let result = match event {
                TrackerEvent::Acknowledged {
                    request_id,
                    mut replies,
                    attempts,
                } => match replies.last().cloned() {
                    Some(final_reply) => Ok(RequestOutcome {
                        request_id,
                        replies: std::mem::take(&mut replies),
                        final_reply,
                        attempts,
                    }),
                    None => Err(LinkError::Timeout {
                        request_id,
                        attempts,
                    }),
                },
                TrackerEvent::Failed {
                    request_id,
                    attempts,
                    ..
                } => {
                    failed = failed.saturating_add(1);
                    Err(LinkError::Timeout {
                        request_id,
                        attempts,
                    })
                }
            };
            if let Some(w) = waiter {
                let _ = w.send(result);
            }
        }
        (finished, failed)
    }

    /// Forget requests whose caller stopped waiting.
    pub fn drop_abandoned(&mut self) {
        let gone: Vec<u16> = self
            .waiters
            .iter()
            .filter(|(_, w)| w.is_closed())
            .map(|(id, _)| *id)
            .collect();
        for id in gone {
            self.waiters.remove(&id);
            self.tracker.cancel(id);
        }
    }

    /// Fail everything (the link is closing).
    pub fn close(&mut self) {
        for (id, w) in self.waiters.drain() {
            self.tracker.cancel(id);
            let _ = w.send(Err(LinkError::Closed));
        }
    }
}
