//! The view's ROS node `/team_view`: subscribes to `/formation/status`
//! (telemetry QoS, as the coordinator publishes it) and `/formation/events`
//! (commands QoS) and keeps the latest status and the recent events in a
//! [`ViewState`] that the binary renders.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use ros2_client::{Context, Name, NodeName, NodeOptions, Subscription};

use crate::clock::{self, Time};
use crate::ros::RosType;
use crate::ros::creation;
use crate::ros::msg::{FormationEvent, FormationStatus};
use crate::ros::qos;
use crate::ros::view::render::{MAX_EVENTS, StatusSnapshot, ViewEvent};

/// Errors of the view node.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// ros2-client refused to create something.
    #[error("cannot create {what}: {reason}")]
    Create {
        /// What (node, topic, subscription).
        what: String,
        /// ros2-client's reason.
        reason: String,
    },
}

fn create<T>(what: &str, r: Result<T, impl std::fmt::Debug>) -> Result<T, ViewError> {
    r.map_err(|e| ViewError::Create {
        what: what.to_string(),
        reason: format!("{e:?}"),
    })
}

/// The latest status (with its arrival time) and the last [`MAX_EVENTS`] events.
#[derive(Debug, Default)]
pub struct ViewState {
    status: Option<(FormationStatus, Time)>,
    events: VecDeque<ViewEvent>,
    statuses_received: u64,
}

impl ViewState {
    /// Records a status received at `now`.
    pub fn on_status(&mut self, s: FormationStatus, now: Time) {
        self.status = Some((s, now));
        self.statuses_received = self.statuses_received.saturating_add(1);
    }

    /// Records an event, dropping the oldest beyond [`MAX_EVENTS`].
    pub fn on_event(&mut self, e: &FormationEvent) {
        self.events.push_back(ViewEvent::from(e));
        while self.events.len() > MAX_EVENTS {
            self.events.pop_front();
        }
    }

    /// What to render at `now`.
    pub fn snapshot(&self, now: Time) -> (StatusSnapshot, Vec<ViewEvent>) {
        let snap = match &self.status {
            None => StatusSnapshot::default(),
            Some((s, at)) => StatusSnapshot {
                status: Some(s.clone()),
                age_s: Some((now - *at).max(0.0)),
            },
        };
        (snap, self.events.iter().cloned().collect())
    }

    /// How many statuses arrived so far.
    pub fn statuses_received(&self) -> u64 {
        self.statuses_received
    }
}

/// The running view node; dropping it stops nothing by itself (the loops run
/// on the tokio runtime until the process exits).
pub struct ViewNode {
    state: Arc<Mutex<ViewState>>,
}

impl ViewNode {
    /// Creates `/team_view` on `context` and starts its loops on the current
    /// tokio runtime.
    pub fn start(context: &Context) -> Result<ViewNode, ViewError> {
        // Under the process's creation lock (RustDDS 0.15.1 security deadlock,
        // `creation`).
        creation::one_at_a_time(|| Self::create(context))
    }

    /// [`ViewNode::start`]'s body, run under the creation lock.
    fn create(context: &Context) -> Result<ViewNode, ViewError> {
        let node_name = create("node name", NodeName::new("/", "team_view"))?;
        let mut node = create("node", context.new_node(node_name, NodeOptions::new()))?;
        let spinner = create("spinner", node.spinner())?;
        let status_name = create("name", Name::new("/formation", "status"))?;
        let events_name = create("name", Name::new("/formation", "events"))?;
        // The process's `-r from:=to` rules (e.g. a replay under another name).
        let status_name = create("name", crate::ros::remap::resolve(&node, &status_name))?;
        let events_name = create("name", crate::ros::remap::resolve(&node, &events_name))?;
        let status_topic = create(
            "topic /formation/status",
            node.create_topic(
                &status_name,
                FormationStatus::type_name(),
                &qos::telemetry(),
            ),
        )?;
        let events_topic = create(
            "topic /formation/events",
            node.create_topic(&events_name, FormationEvent::type_name(), &qos::commands()),
        )?;
        let statuses: Subscription<FormationStatus> = create(
            "subscription /formation/status",
            node.create_subscription(&status_topic, Some(qos::telemetry())),
        )?;
        let events: Subscription<FormationEvent> = create(
            "subscription /formation/events",
            node.create_subscription(&events_topic, Some(qos::commands())),
        )?;
        let state = Arc::new(Mutex::new(ViewState::default()));
        tokio::spawn(async move {
            if let Err(e) = creation::spin(spinner).await {
                tracing::warn!("team_view spinner ended: {e:?}");
            }
        });
        let st = state.clone();
        tokio::spawn(async move {
            // The node must live as long as its subscriptions are read.
            let _node = node;
            loop {
                match statuses.async_take().await {
                    Ok((s, _)) => lock(&st).on_status(s, clock::monotonic_now()),
                    Err(e) => {
                        tracing::debug!("/formation/status: {e:?}");
                        tokio::time::sleep(Duration::from_millis(100)).await;
                    }
                }
            }
        });
        let st = state.clone();
        tokio::spawn(async move {
            loop {
                match events.async_take().await {
                    Ok((e, _)) => lock(&st).on_event(&e),
                    Err(e) => {
                        tracing::debug!("/formation/events: {e:?}");
                        tokio::time::sleep(Duration::from_millis(100)).await;
                    }
                }
            }
        });
        Ok(ViewNode { state })
    }

    /// The shared state (lock briefly).
    pub fn state(&self) -> MutexGuard<'_, ViewState> {
        lock(&self.state)
    }
}

/// Locks the state; a poisoned lock (a panicked loop) still holds valid data.
fn lock(m: &Mutex<ViewState>) -> MutexGuard<'_, ViewState> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn state_keeps_the_last_events_and_the_status_age() {
        let mut st = ViewState::default();
        let t0 = 1000.0;
        assert!(st.snapshot(t0).0.status.is_none());
        for i in 0..20 {
            st.on_event(&FormationEvent {
                text: format!("e{i}"),
                ..FormationEvent::default()
            });
        }
        st.on_status(FormationStatus::default(), t0);
        let (snap, events) = st.snapshot(t0 + 2.0);
        assert_eq!(events.len(), MAX_EVENTS);
        assert_eq!(events[0].text, "e12");
        assert!((snap.age_s.unwrap() - 2.0).abs() < 1e-6);
        assert_eq!(st.statuses_received(), 1);
    }
}
