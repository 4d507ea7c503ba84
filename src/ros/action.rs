//! ROS 2 action servers on ros2-client: the goal bookkeeping (pure, [`GoalTable`]) and a
//! host ([`ActionHost`]) that runs one action's three services and two topics.
//!
//! ros2-client's `AsyncActionServer` hides the goal request's DDS writer GUID (the
//! caller's identity, needed for the audit trail and request identity), answers no
//! result request for an aborted goal, and forgets finished goals after two more. The
//! host therefore drives ros2-client's plain `ActionServer` (its names, types and
//! wrappers, which rclpy's `ActionClient` talks to) with its own bookkeeping:
//!
//! * a goal is accepted or rejected by the caller of [`ActionHost::next`]; an accepted
//!   goal is executing at once (status `EXECUTING` on `_action/status`);
//! * feedback is published for one goal ([`ActionHost::feedback`]), tagged with its UUID
//!   as ROS prescribes (clients filter by it);
//! * the result is sent only to `get_result` requests for that goal, at once when the
//!   goal has ended, else when it ends; a finished goal's result stays available for
//!   [`KEEP_FINISHED`] (at most [`MAX_FINISHED`] goals), as rcl_action's result timeout;
//! * cancel requests follow `action_msgs/srv/CancelGoal`'s matching rules; the caller
//!   decides which matching goals start canceling ([`ActionHost::answer_cancel`]).

use std::collections::BTreeMap;
use std::sync::{Mutex, PoisonError};
use std::time::Duration;

use crate::clock::{self, Time};

use ros2_client::Message;
use ros2_client::action::GetResultResponse;
use ros2_client::action::{ActionServer, GoalEndStatus, GoalId, GoalInfo, GoalStatusEnum};
use ros2_client::action_msgs::{
    CancelGoalResponse, CancelGoalResponseEnum, GoalStatus, GoalStatusArray,
};
use ros2_client::builtin_interfaces::Time as RosTime;
use ros2_client::service::RmwRequestId;
use serde::{Deserialize, Serialize};

use crate::ros::backoff::ReceiveBackoff;
use crate::ros::bridge::requests::guid_hex;

/// How long a finished goal's result can still be fetched.
pub const KEEP_FINISHED: Duration = Duration::from_secs(300);
/// Most finished goals kept (the oldest is forgotten first).
pub const MAX_FINISHED: usize = 64;
/// Most goals known at once (active + finished); more goals are rejected.
pub const MAX_GOALS: usize = 256;
/// How often the host looks for goal, cancel and result requests.
pub const POLL: Duration = Duration::from_millis(20);

/// A goal UUID's 16 bytes (the table's key).
pub type GoalKey = [u8; 16];

/// The key of a goal id.
pub fn goal_key(id: &GoalId) -> GoalKey {
    *id.uuid.as_bytes()
}

/// A goal id as 32 lowercase hex digits (logs, audit trail).
pub fn goal_hex(id: &GoalId) -> String {
    guid_hex(&goal_key(id))
}

/// What a `get_result` request gets.
#[derive(Debug, Clone, PartialEq)]
pub enum ResultAnswer<R> {
    /// The goal ended: its status and result.
    Now(GoalStatusEnum, R),
    /// The goal is running: answered when it ends.
    Later,
    /// Unknown goal (never accepted, or forgotten): status UNKNOWN, empty result.
    Unknown,
}

#[derive(Debug, Clone)]
struct Goal<R> {
    id: GoalId,
    status: GoalStatusEnum,
    accepted: RosTime,
    result: Option<R>,
    waiting: Vec<RmwRequestId>,
    ended: Option<Time>,
}

/// The goals of one action server (pure: times are arguments).
#[derive(Debug, Clone)]
pub struct GoalTable<R> {
    goals: BTreeMap<GoalKey, Goal<R>>,
}

impl<R> Default for GoalTable<R> {
    fn default() -> Self {
        GoalTable {
            goals: BTreeMap::new(),
        }
    }
}

fn active(s: GoalStatusEnum) -> bool {
    matches!(
        s,
        GoalStatusEnum::Accepted | GoalStatusEnum::Executing | GoalStatusEnum::Canceling
    )
}

impl<R: Clone> GoalTable<R> {
    /// Records an accepted goal, executing from now. `false` (nothing changed) if the
    /// id is known already or the table is full.
    pub fn accept(&mut self, id: GoalId, stamp: RosTime, now: Time) -> bool {
        self.prune(now);
        let key = goal_key(&id);
        if self.goals.contains_key(&key) || self.goals.len() >= MAX_GOALS {
            return false;
        }
        self.goals.insert(
            key,
            Goal {
                id,
                status: GoalStatusEnum::Executing,
                accepted: stamp,
                result: None,
                waiting: Vec::new(),
                ended: None,
            },
        );
        true
    }

    /// The goal is known (active or finished).
    pub fn contains(&self, id: &GoalId) -> bool {
        self.goals.contains_key(&goal_key(id))
    }

    /// Status of a goal, if known.
    pub fn status(&self, id: &GoalId) -> Option<GoalStatusEnum> {
        self.goals.get(&goal_key(id)).map(|g| g.status)
    }

    /// Ids of the goals not yet ended.
    pub fn active_goals(&self) -> Vec<GoalId> {
        self.goals
            .values()
            .filter(|g| active(g.status))
            .map(|g| g.id)
            .collect()
    }

    /// The active goals a cancel request for `info` names (CancelGoal's rules: zero id
    /// and zero stamp = all; zero id = all accepted at or before the stamp; an id = that
    /// goal, plus those accepted at or before a non-zero stamp).
    pub fn cancel_targets(&self, info: &CancelInfo) -> Vec<GoalId> {
        let zero_id = info.goal_id == [0; 16];
        let zero_stamp = info.stamp.sec == 0 && info.stamp.nanosec == 0;
        let stamp = RosTime::new(info.stamp.sec, info.stamp.nanosec);
        self.goals
            .iter()
            .filter(|(_, g)| {
                matches!(
                    g.status,
                    GoalStatusEnum::Accepted | GoalStatusEnum::Executing
                )
            })
            .filter(|(k, g)| {
                let by_id = !zero_id && **k == info.goal_id;
                let by_stamp = !zero_stamp && g.accepted <= stamp;
                (zero_id && zero_stamp) || by_id || by_stamp
            })
            .map(|(_, g)| g.id)
            .collect()
    }

    /// Marks the goals canceling; returns their GoalInfos (for the cancel response).
    pub fn set_canceling(&mut self, ids: &[GoalId]) -> Vec<GoalInfo> {
        ids.iter()
            .filter_map(|id| {
                let g = self.goals.get_mut(&goal_key(id))?;
                if !matches!(
                    g.status,
                    GoalStatusEnum::Accepted | GoalStatusEnum::Executing
                ) {
                    return None;
                }
                g.status = GoalStatusEnum::Canceling;
                Some(GoalInfo {
                    goal_id: g.id,
                    stamp: g.accepted,
                })
            })
            .collect()
    }

    /// Ends an active goal with `status` and `result`; returns the `get_result` requests
    /// waiting for it (empty if the goal is unknown or ended already).
    pub fn finish(
        &mut self,
        id: &GoalId,
        status: GoalEndStatus,
        result: R,
        now: Time,
    ) -> Vec<RmwRequestId> {
        let Some(g) = self.goals.get_mut(&goal_key(id)) else {
            return Vec::new();
        };
        if !active(g.status) {
            return Vec::new();
        }
        g.status = match status {
            GoalEndStatus::Succeeded => GoalStatusEnum::Succeeded,
            GoalEndStatus::Aborted => GoalStatusEnum::Aborted,
            GoalEndStatus::Canceled => GoalStatusEnum::Canceled,
        };
        g.result = Some(result);
        g.ended = Some(now);
        std::mem::take(&mut g.waiting)
    }

    /// A `get_result` request `req` for goal `id` arrived.
    pub fn result_request(&mut self, id: &GoalId, req: RmwRequestId) -> ResultAnswer<R> {
        match self.goals.get_mut(&goal_key(id)) {
            None => ResultAnswer::Unknown,
            Some(g) => match &g.result {
                Some(r) => ResultAnswer::Now(g.status, r.clone()),
                None => {
                    if g.waiting.len() < 16 {
                        g.waiting.push(req);
                    }
                    ResultAnswer::Later
                }
            },
        }
    }

    /// `_action/status`: every known goal with its status.
    pub fn status_array(&self) -> GoalStatusArray {
        GoalStatusArray {
            status_list: self
                .goals
                .values()
                .map(|g| GoalStatus {
                    goal_info: GoalInfo {
                        goal_id: g.id,
                        stamp: g.accepted,
                    },
                    status: g.status,
                })
                .collect(),
        }
    }

    /// Forgets finished goals older than [`KEEP_FINISHED`] and beyond [`MAX_FINISHED`].
    pub fn prune(&mut self, now: Time) {
        self.goals.retain(|_, g| {
            g.ended
                .is_none_or(|t| (now - t).max(0.0) < clock::secs(KEEP_FINISHED))
        });
        let mut finished: Vec<(Time, GoalKey)> = self
            .goals
            .iter()
            .filter_map(|(k, g)| g.ended.map(|t| (t, *k)))
            .collect();
        if finished.len() > MAX_FINISHED {
            finished.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for (_, k) in finished.iter().take(finished.len() - MAX_FINISHED) {
                self.goals.remove(k);
            }
        }
    }
}

/// The `goal_info` of a cancel request (`action_msgs/srv/CancelGoal` request), read
/// from ros2-client's request through its CDR bytes (its fields are private there).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CancelInfo {
    /// UUID bytes (all zero = any goal).
    pub goal_id: GoalKey,
    /// Acceptance stamp bound (zero = none).
    pub stamp: crate::ros::std_types::Time,
}

impl CancelInfo {
    /// From ros2-client's request (same CDR layout: `uint8[16]` + Time).
    pub fn of(req: &ros2_client::action::CancelGoalRequest) -> Option<CancelInfo> {
        let bytes = crate::ros::cdr::to_cdr_bytes(req).ok()?;
        crate::ros::cdr::from_cdr_bytes(&bytes).ok()
    }
}

/// A goal request the host received: accept or reject it.
#[derive(Debug)]
pub struct NewGoal<G> {
    /// The goal's UUID.
    pub goal_id: GoalId,
    /// The goal.
    pub goal: G,
    /// DDS writer GUID of the client's goal request (32 hex digits).
    pub client_guid: String,
    req_id: RmwRequestId,
}

/// A cancel request the host received: answer it with [`ActionHost::answer_cancel`].
#[derive(Debug)]
pub struct CancelRequest {
    /// The active goals it names.
    pub goals: Vec<GoalId>,
    /// DDS writer GUID of the client's cancel request.
    pub client_guid: String,
    req_id: RmwRequestId,
}

/// What [`ActionHost::next`] returns.
#[derive(Debug)]
pub enum Incoming<G> {
    /// A new goal.
    Goal(NewGoal<G>),
    /// A cancel request.
    Cancel(CancelRequest),
}

/// One action server: ros2-client's services and topics plus a [`GoalTable`].
pub struct ActionHost<G, R, F>
where
    G: Message + Clone,
    R: Message + Clone,
    F: Message,
{
    server: ActionServer<G, R, F>,
    table: Mutex<GoalTable<R>>,
    what: String,
}

impl<G, R, F> ActionHost<G, R, F>
where
    G: Message + Clone + 'static,
    R: Message + Clone + Default + 'static,
    F: Message + 'static,
{
    /// Wraps a server made by `Node::create_action_server`; `what` names it in logs.
    pub fn new(server: ActionServer<G, R, F>, what: &str) -> Self {
        ActionHost {
            server,
            table: Mutex::new(GoalTable::default()),
            what: what.to_string(),
        }
    }

    fn table(&self) -> std::sync::MutexGuard<'_, GoalTable<R>> {
        self.table.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn publish_status(&self) {
        let array = self.table().status_array();
        if let Err(e) = self.server.send_goal_statuses(array) {
            tracing::debug!("{}: status: {e:?}", self.what);
        }
    }

    /// The next goal or cancel request (result requests are answered inside).
    pub async fn next(&self) -> Incoming<G> {
        let mut errors = ReceiveBackoff::default();
        loop {
            let mut failed = false;
            match self.server.receive_goal() {
                Ok(Some((req_id, req))) => {
                    return Incoming::Goal(NewGoal {
                        goal_id: req.goal_id,
                        goal: req.goal,
                        client_guid: gid_hex(req_id.writer_gid),
                        req_id,
                    });
                }
                Ok(None) => {}
                Err(e) => {
                    tracing::warn!("{}: goal request: {e:?}", self.what);
                    failed = true;
                }
            }
            match self.server.receive_cancel_request() {
                Ok(Some((req_id, req))) => {
                    let goals = match CancelInfo::of(&req) {
                        Some(info) => self.table().cancel_targets(&info),
                        None => Vec::new(),
                    };
                    return Incoming::Cancel(CancelRequest {
                        goals,
                        client_guid: gid_hex(req_id.writer_gid),
                        req_id,
                    });
                }
                Ok(None) => {}
                Err(e) => {
                    tracing::warn!("{}: cancel request: {e:?}", self.what);
                    failed = true;
                }
            }
            match self.server.receive_result_request() {
                Ok(Some((req_id, req))) => {
                    let answer = self.table().result_request(&req.goal_id, req_id);
                    match answer {
                        ResultAnswer::Now(status, result) => {
                            self.send_result(req_id, status, result)
                        }
                        ResultAnswer::Unknown => {
                            self.send_result(req_id, GoalStatusEnum::Unknown, R::default())
                        }
                        ResultAnswer::Later => {}
                    }
                    continue;
                }
                Ok(None) => {}
                Err(e) => {
                    tracing::warn!("{}: result request: {e:?}", self.what);
                    failed = true;
                }
            }
            if failed {
                tokio::time::sleep(errors.next_delay()).await;
            } else {
                errors.reset();
                tokio::time::sleep(POLL).await;
            }
        }
    }

    fn send_result(&self, req_id: RmwRequestId, status: GoalStatusEnum, result: R) {
        if let Err(e) = self
            .server
            .send_result(req_id, GetResultResponse { status, result })
        {
            tracing::warn!("{}: result response: {e:?}", self.what);
        }
    }

    /// Accepts the goal (it executes from now). `false` if it could not be recorded
    /// (duplicate UUID, table full): then it was rejected instead.
    pub fn accept(&self, goal: &NewGoal<G>) -> bool {
        let stamp = RosTime::now();
        let ok = self
            .table()
            .accept(goal.goal_id, stamp, clock::monotonic_now());
        let resp = ros2_client::action::SendGoalResponse {
            accepted: ok,
            stamp,
        };
        if ok {
            self.publish_status();
        }
        if let Err(e) = self.server.send_goal_response(goal.req_id, resp) {
            tracing::warn!("{}: goal response: {e:?}", self.what);
        }
        ok
    }

    /// Rejects the goal (the client is told; nothing else happens).
    pub fn reject(&self, goal: NewGoal<G>) {
        let resp = ros2_client::action::SendGoalResponse {
            accepted: false,
            stamp: RosTime::now(),
        };
        if let Err(e) = self.server.send_goal_response(goal.req_id, resp) {
            tracing::warn!("{}: goal response: {e:?}", self.what);
        }
    }

    /// Answers a cancel request: `canceling` (a subset of its goals) start canceling.
    pub fn answer_cancel(&self, req: CancelRequest, canceling: &[GoalId]) {
        let infos = self.table().set_canceling(canceling);
        let return_code = if !infos.is_empty() {
            CancelGoalResponseEnum::None
        } else if req.goals.is_empty() {
            CancelGoalResponseEnum::UnknownGoal
        } else {
            CancelGoalResponseEnum::Rejected
        };
        if !infos.is_empty() {
            self.publish_status();
        }
        let resp = CancelGoalResponse {
            return_code,
            goals_canceling: infos,
        };
        if let Err(e) = self.server.send_cancel_response(req.req_id, resp) {
            tracing::warn!("{}: cancel response: {e:?}", self.what);
        }
    }

    /// Feedback for one goal.
    pub fn feedback(&self, goal_id: GoalId, feedback: F) {
        if let Err(e) = self.server.send_feedback(goal_id, feedback) {
            tracing::debug!("{}: feedback: {e}", self.what);
        }
    }

    /// Ends a goal: its result goes to its waiting `get_result` requests (and later ones).
    pub fn finish(&self, goal_id: &GoalId, status: GoalEndStatus, result: R) {
        let waiting = self
            .table()
            .finish(goal_id, status, result.clone(), clock::monotonic_now());
        let end = self
            .table()
            .status(goal_id)
            .unwrap_or(GoalStatusEnum::Aborted);
        self.publish_status();
        for req_id in waiting {
            self.send_result(req_id, end, result.clone());
        }
    }

    /// Status of a goal, if known.
    pub fn status(&self, goal_id: &GoalId) -> Option<GoalStatusEnum> {
        self.table().status(goal_id)
    }
}

fn gid_hex(gid: ros2_client::Gid) -> String {
    let bytes = gid.as_bytes();
    guid_hex(&bytes[..bytes.len().min(16)])
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn id(n: u8) -> GoalId {
        let info = CancelInfo {
            goal_id: [n; 16],
            stamp: Default::default(),
        };
        // GoalId from bytes through the same CDR layout (uuid crate not a dependency).
        let bytes = crate::ros::cdr::to_cdr_bytes(&info.goal_id).unwrap();
        crate::ros::cdr::from_cdr_bytes(&bytes).unwrap()
    }

    fn t(sec: i64) -> RosTime {
        RosTime::from_nanos(sec * 1_000_000_000)
    }

    fn cancel(goal: u8, sec: i32) -> CancelInfo {
        CancelInfo {
            goal_id: [goal; 16],
            stamp: crate::ros::std_types::Time { sec, nanosec: 0 },
        }
    }

    #[test]
    fn cancel_matching_follows_cancel_goal_rules() {
        let now: Time = 1000.0;
        let mut table: GoalTable<u8> = GoalTable::default();
        assert!(table.accept(id(1), t(10), now));
        assert!(table.accept(id(2), t(20), now));
        assert!(!table.accept(id(2), t(30), now), "duplicate UUID");
        let keys = |v: Vec<GoalId>| v.iter().map(goal_key).collect::<Vec<_>>();
        assert_eq!(keys(table.cancel_targets(&cancel(0, 0))).len(), 2);
        assert_eq!(keys(table.cancel_targets(&cancel(2, 0))), vec![[2; 16]]);
        assert_eq!(keys(table.cancel_targets(&cancel(0, 15))), vec![[1; 16]]);
        assert_eq!(keys(table.cancel_targets(&cancel(2, 15))).len(), 2);
        assert!(table.cancel_targets(&cancel(9, 0)).is_empty());
        // A finished goal cannot be canceled.
        table.finish(&id(1), GoalEndStatus::Succeeded, 7, now);
        assert_eq!(keys(table.cancel_targets(&cancel(0, 0))), vec![[2; 16]]);
    }

    #[test]
    fn results_go_to_waiting_requests_and_stay_for_late_ones() {
        let now: Time = 1000.0;
        let mut table: GoalTable<u8> = GoalTable::default();
        table.accept(id(1), t(1), now);
        let r1 = RmwRequestId::default();
        assert_eq!(table.result_request(&id(1), r1), ResultAnswer::Later);
        assert_eq!(table.result_request(&id(3), r1), ResultAnswer::Unknown);
        let waiting = table.finish(&id(1), GoalEndStatus::Canceled, 5, now);
        assert_eq!(waiting, vec![r1]);
        assert!(
            table
                .finish(&id(1), GoalEndStatus::Succeeded, 6, now)
                .is_empty(),
            "ends once"
        );
        assert_eq!(
            table.result_request(&id(1), r1),
            ResultAnswer::Now(GoalStatusEnum::Canceled, 5)
        );
        table.prune(now + clock::secs(KEEP_FINISHED));
        assert_eq!(table.result_request(&id(1), r1), ResultAnswer::Unknown);
    }

    #[test]
    fn finished_goals_are_bounded() {
        let now: Time = 1000.0;
        let mut table: GoalTable<u8> = GoalTable::default();
        for n in 0..(MAX_FINISHED as u8 + 5) {
            let g = id(n);
            assert!(table.accept(g, t(1), now));
            table.finish(&g, GoalEndStatus::Succeeded, n, now + f64::from(n) / 1000.0);
        }
        table.prune(now);
        assert_eq!(table.status_array().status_list.len(), MAX_FINISHED);
        assert!(!table.contains(&id(0)), "the oldest went first");
        assert!(table.contains(&id(MAX_FINISHED as u8 + 4)));
    }

    #[test]
    fn canceling_only_active_goals() {
        let now: Time = 1000.0;
        let mut table: GoalTable<u8> = GoalTable::default();
        table.accept(id(1), t(1), now);
        table.accept(id(2), t(1), now);
        table.finish(&id(2), GoalEndStatus::Aborted, 0, now);
        let infos = table.set_canceling(&[id(1), id(2)]);
        assert_eq!(infos.len(), 1);
        assert_eq!(table.status(&id(1)), Some(GoalStatusEnum::Canceling));
        assert_eq!(table.active_goals().len(), 1);
    }
}
