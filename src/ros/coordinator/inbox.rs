//! [`Inbox`]: the coordinator's bounded inbound queue (what its subscriptions received).
//!
//! Bounded work: a flood on a telemetry topic (or a participant publishing fake
//! EstimatedStates as fast as it can) must not grow the coordinator's memory without
//! bound nor starve the replies. At `capacity` the oldest *droppable* item (telemetry:
//! the next sample supersedes it) is dropped to make room; non-droppable items
//! (PlanControl replies) are dropped only when nothing droppable is queued, oldest first.
//! Every drop is counted.

use std::collections::VecDeque;
use std::sync::Mutex;

use tokio::sync::Notify;

/// A bounded multi-producer, single-consumer queue with drop-oldest overflow.
#[derive(Debug)]
pub struct Inbox<T> {
    state: Mutex<State<T>>,
    notify: Notify,
    droppable: fn(&T) -> bool,
}

#[derive(Debug)]
struct State<T> {
    queue: VecDeque<T>,
    capacity: usize,
    dropped: u64,
}

impl<T> Inbox<T> {
    /// At most `capacity` (>= 1) items queued; `droppable` says which may be dropped first.
    pub fn new(capacity: usize, droppable: fn(&T) -> bool) -> Self {
        Inbox {
            state: Mutex::new(State {
                queue: VecDeque::new(),
                capacity: capacity.max(1),
                dropped: 0,
            }),
            notify: Notify::new(),
            droppable,
        }
    }

    fn state(&self) -> std::sync::MutexGuard<'_, State<T>> {
        self.state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Queues `item`; returns false if an older item was dropped to make room.
    pub fn push(&self, item: T) -> bool {
        let kept = {
            let mut s = self.state();
            let mut kept = true;
            if s.queue.len() >= s.capacity {
                let victim = s
                    .queue
                    .iter()
                    .position(|x| (self.droppable)(x))
                    .unwrap_or(0);
                s.queue.remove(victim);
                s.dropped = s.dropped.saturating_add(1);
                kept = false;
            }
            s.queue.push_back(item);
            kept
        };
        self.notify.notify_one();
        kept
    }

    /// The next item without waiting.
    pub fn try_recv(&self) -> Option<T> {
        self.state().queue.pop_front()
    }

    /// The next item, waiting for one.
    pub async fn recv(&self) -> Option<T> {
        loop {
            if let Some(x) = self.try_recv() {
                return Some(x);
            }
            self.notify.notified().await;
        }
    }

    /// Items dropped so far.
    pub fn dropped(&self) -> u64 {
        self.state().dropped
    }

    /// Items queued.
    pub fn len(&self) -> usize {
        self.state().queue.len()
    }

    /// Nothing queued.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Even numbers are "telemetry", odd ones "replies".
    fn even(x: &u32) -> bool {
        x.is_multiple_of(2)
    }

    #[test]
    fn a_flood_drops_the_oldest_telemetry_and_keeps_replies() {
        let inbox = Inbox::new(4, even);
        assert!(inbox.push(1)); // a reply
        for t in [2, 4, 6] {
            assert!(inbox.push(t));
        }
        // Full: a flood of telemetry pushes out the oldest telemetry, never the reply.
        for t in [8, 10, 12, 14, 16] {
            assert!(!inbox.push(t));
        }
        assert_eq!(inbox.dropped(), 5);
        assert_eq!(inbox.len(), 4);
        let got: Vec<u32> = std::iter::from_fn(|| inbox.try_recv()).collect();
        assert_eq!(got, vec![1, 12, 14, 16]);
    }

    #[test]
    fn without_telemetry_queued_the_oldest_goes() {
        let inbox = Inbox::new(2, even);
        inbox.push(1);
        inbox.push(3);
        assert!(!inbox.push(5));
        let got: Vec<u32> = std::iter::from_fn(|| inbox.try_recv()).collect();
        assert_eq!(got, vec![3, 5]);
    }

    #[tokio::test]
    async fn recv_waits_for_a_push() {
        let inbox = std::sync::Arc::new(Inbox::new(8, even));
        let i2 = inbox.clone();
        let h = tokio::spawn(async move { i2.recv().await });
        tokio::task::yield_now().await;
        inbox.push(7);
        assert_eq!(h.await.ok().flatten(), Some(7));
    }
}
