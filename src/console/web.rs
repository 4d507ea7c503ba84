//! The console's HTTP and WebSocket server (axum on tokio): the embedded page,
//! the JSON API and the live state. IO only: every decision is made by the
//! pure modules ([`super::api`], [`super::preview`], [`super::actions`]).
//!
//! Routes:
//! * `GET /`, `/app.js`, `/style.css`: the page (embedded, no CDN, works offline);
//! * `GET /api/state`, `/api/history`: the [`Snapshot`](super::state::Snapshot)
//!   and [`ConsoleHistory`](super::state::ConsoleHistory) as JSON;
//! * `POST /api/preview`, `/api/import`, `/api/command`: see [`super::api`];
//! * `GET /ws`: the live state - a `hello` message (snapshot, history, page
//!   config) then an `update` (snapshot and new events) every push period.
//!
//! Every `/api` request and the WebSocket present the access token when one is
//! required ([`Access`]); every command is logged with the client's address and
//! its reply goes back to that client alone.

use std::net::SocketAddr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use axum::Router;
use axum::body::Bytes;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{ConnectInfo, RawQuery, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use serde::Serialize;
use tokio::sync::{mpsc, oneshot};

use super::api::{
    CommandReply, CommandRequest, ImportReply, ImportRequest, MissionRequest, Plan, plan_command,
};
use super::auth::{Access, presented_token};
use super::preview::{mission_from_yaml, preview_json};
use super::state::{CommandRecord, ConsoleState};

const INDEX_HTML: &str = include_str!("assets/index.html");
const APP_JS: &str = include_str!("assets/app.js");
const STYLE_CSS: &str = include_str!("assets/style.css");

/// Largest request body accepted, bytes (a mission with 1000 waypoints is
/// about 60 kB of JSON).
pub const MAX_BODY: usize = 1 << 20;
/// Longest wait for the ROS side to carry out a command, s.
pub const COMMAND_TIMEOUT_S: u64 = 90;

/// A checked command for the ROS side, with where its reply goes.
#[derive(Debug)]
pub struct CommandJob {
    /// What to call.
    pub plan: Plan,
    /// Who sent it (`ip:port`).
    pub client: String,
    /// The reply, to that client alone.
    pub reply: oneshot::Sender<CommandReply>,
}

/// Where checked commands go: Abort on a queue of its own, so that it never waits
/// behind another command the ROS side is still carrying out (a `load_mission` or
/// `prepare` can take seconds, a coordinator that does not answer up to its
/// timeout).
#[derive(Debug, Clone)]
pub struct CommandQueues {
    /// Every command but Abort, carried out one at a time, in order.
    pub normal: mpsc::Sender<CommandJob>,
    /// Abort, carried out at once.
    pub abort: mpsc::Sender<CommandJob>,
}

impl CommandQueues {
    /// One queue for every command (a test that reads the commands itself).
    pub fn single(tx: mpsc::Sender<CommandJob>) -> CommandQueues {
        CommandQueues {
            normal: tx.clone(),
            abort: tx,
        }
    }

    /// The queue of `action`.
    pub fn of(&self, action: super::actions::OperatorAction) -> &mpsc::Sender<CommandJob> {
        if action == super::actions::OperatorAction::Abort {
            &self.abort
        } else {
            &self.normal
        }
    }
}

/// What the page is told once (`hello`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PageConfig {
    /// Optional map tile URL template (`{z}/{x}/{y}`); None = no tiles (default).
    pub tile_url: Option<String>,
    /// Period of the live updates, ms.
    pub push_ms: u64,
    /// Version of the console.
    pub version: &'static str,
}

/// The server's shared parts.
#[derive(Clone)]
pub struct Server {
    state: Arc<Mutex<ConsoleState>>,
    access: Arc<Access>,
    commands: CommandQueues,
    clock: Arc<dyn Fn() -> f64 + Send + Sync>,
    config: Arc<PageConfig>,
    ws_bytes: Arc<AtomicU64>,
}

impl Server {
    /// A server over `state`; commands go to `commands`; `clock` gives the time
    /// (Unix seconds) the state is read at.
    pub fn new(
        state: Arc<Mutex<ConsoleState>>,
        access: Access,
        commands: CommandQueues,
        clock: Arc<dyn Fn() -> f64 + Send + Sync>,
        config: PageConfig,
    ) -> Server {
        Server {
            state,
            access: Arc::new(access),
            commands,
            clock,
            config: Arc::new(config),
            ws_bytes: Arc::new(AtomicU64::new(0)),
        }
    }

    /// Bytes sent over all WebSockets so far (for the benchmark).
    pub fn ws_bytes(&self) -> Arc<AtomicU64> {
        self.ws_bytes.clone()
    }

    /// The router.
    pub fn router(self) -> Router {
        Router::new()
            .route("/", get(index))
            .route("/app.js", get(app_js))
            .route("/style.css", get(style_css))
            .route("/api/state", get(api_state))
            .route("/api/history", get(api_history))
            .route("/api/preview", post(api_preview))
            .route("/api/import", post(api_import))
            .route("/api/command", post(api_command))
            .route("/ws", get(ws))
            .fallback(not_found)
            .with_state(self)
    }

    /// Serves on `listener` until `stop` resolves.
    pub async fn serve(
        self,
        listener: tokio::net::TcpListener,
        stop: impl std::future::Future<Output = ()> + Send + 'static,
    ) -> std::io::Result<()> {
        axum::serve(
            listener,
            self.router()
                .into_make_service_with_connect_info::<SocketAddr>(),
        )
        .with_graceful_shutdown(stop)
        .await
    }

    fn lock(&self) -> MutexGuard<'_, ConsoleState> {
        lock(&self.state)
    }

    fn now(&self) -> f64 {
        (self.clock)()
    }

    fn authorised(&self, headers: &HeaderMap, query: Option<&str>) -> bool {
        let text = |name| {
            headers
                .get(name)
                .and_then(|v: &header::HeaderValue| v.to_str().ok())
        };
        // Cross-site pages and DNS-rebound names first (see `auth::same_origin`).
        if !super::auth::same_origin(&self.access, text(header::HOST), text(header::ORIGIN)) {
            return false;
        }
        self.access
            .allows(presented_token(text(header::AUTHORIZATION), query))
    }
}

/// Locks the state; a poisoned lock (a panicked task) still holds valid data.
pub fn lock(m: &Mutex<ConsoleState>) -> MutexGuard<'_, ConsoleState> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

fn asset(kind: &'static str, body: &'static str) -> Response {
    (
        [
            (header::CONTENT_TYPE, kind),
            (header::CACHE_CONTROL, "no-store"),
        ],
        body,
    )
        .into_response()
}

async fn index() -> Response {
    asset("text/html; charset=utf-8", INDEX_HTML)
}

async fn app_js() -> Response {
    asset("text/javascript; charset=utf-8", APP_JS)
}

async fn style_css() -> Response {
    asset("text/css; charset=utf-8", STYLE_CSS)
}

async fn not_found() -> Response {
    error(StatusCode::NOT_FOUND, "no such page")
}

fn error(code: StatusCode, message: &str) -> Response {
    (code, axum::Json(serde_json::json!({ "error": message }))).into_response()
}

fn unauthorised() -> Response {
    error(
        StatusCode::UNAUTHORIZED,
        "access token required (Authorization: Bearer TOKEN or ?token=TOKEN)",
    )
}

fn json<T: Serialize>(v: &T) -> Response {
    axum::Json(v).into_response()
}

fn parse_body<T: serde::de::DeserializeOwned>(body: &Bytes) -> Result<T, Response> {
    if body.len() > MAX_BODY {
        return Err(error(
            StatusCode::PAYLOAD_TOO_LARGE,
            "request body too large",
        ));
    }
    serde_json::from_slice(body)
        .map_err(|e| error(StatusCode::BAD_REQUEST, &format!("bad request: {e}")))
}

/// The read-only API's shape: 401 unless authorised, else the JSON `respond` makes.
fn authorised_json<T: Serialize>(
    s: &Server,
    headers: &HeaderMap,
    query: Option<&str>,
    respond: impl FnOnce(&Server) -> T,
) -> Response {
    if !s.authorised(headers, query) {
        return unauthorised();
    }
    json(&respond(s))
}

/// [`authorised_json`] for a request with a JSON body: 401, then 413/400 for a body that
/// is too large or not a `B`, else the JSON `respond` makes of it.
fn authorised_body_json<B: serde::de::DeserializeOwned, T: Serialize>(
    s: &Server,
    headers: &HeaderMap,
    query: Option<&str>,
    body: &Bytes,
    respond: impl FnOnce(&Server, B) -> T,
) -> Response {
    if !s.authorised(headers, query) {
        return unauthorised();
    }
    match parse_body(body) {
        Ok(req) => json(&respond(s, req)),
        Err(e) => e,
    }
}

async fn api_state(State(s): State<Server>, headers: HeaderMap, RawQuery(q): RawQuery) -> Response {
    authorised_json(&s, &headers, q.as_deref(), |s| {
        let now = s.now();
        s.lock().snapshot(now)
    })
}

async fn api_history(
    State(s): State<Server>,
    headers: HeaderMap,
    RawQuery(q): RawQuery,
) -> Response {
    authorised_json(&s, &headers, q.as_deref(), |s| s.lock().history())
}

async fn api_preview(
    State(s): State<Server>,
    headers: HeaderMap,
    RawQuery(q): RawQuery,
    body: Bytes,
) -> Response {
    authorised_body_json(
        &s,
        &headers,
        q.as_deref(),
        &body,
        |s, req: MissionRequest| {
            let origin = s.lock().origin();
            preview_json(req.mission, &origin)
        },
    )
}

async fn api_import(
    State(s): State<Server>,
    headers: HeaderMap,
    RawQuery(q): RawQuery,
    body: Bytes,
) -> Response {
    authorised_body_json(
        &s,
        &headers,
        q.as_deref(),
        &body,
        |_, req: ImportRequest| import_reply(&req.yaml),
    )
}

/// The answer to an import: the mission, or every error of the file.
fn import_reply(yaml: &str) -> ImportReply {
    match mission_from_yaml(yaml) {
        Ok((m, notes)) => ImportReply {
            mission: Some(m),
            errors: Vec::new(),
            notes,
        },
        Err(errors) => ImportReply {
            mission: None,
            errors,
            notes: Vec::new(),
        },
    }
}

async fn api_command(
    State(s): State<Server>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    headers: HeaderMap,
    RawQuery(q): RawQuery,
    body: Bytes,
) -> Response {
    let client = peer.to_string();
    if !s.authorised(&headers, q.as_deref()) {
        tracing::warn!(%client, "command refused: no valid access token");
        return unauthorised();
    }
    // A JSON content type cannot be sent cross-site without a CORS preflight
    // (which this server never grants), unlike a form or text/plain post.
    let json_body = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|t| {
            t.trim_start()
                .to_ascii_lowercase()
                .starts_with("application/json")
        });
    if !json_body {
        tracing::warn!(%client, "command refused: content type is not application/json");
        return error(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "commands must be sent as application/json",
        );
    }
    let req: CommandRequest = match parse_body(&body) {
        Ok(r) => r,
        Err(e) => {
            tracing::warn!(%client, "bad command request");
            return e;
        }
    };
    let action = req.action.name();
    let now = s.now();
    let planned = plan_command(&req, &s.lock(), now);
    let reply = match planned {
        Err(refusal) => refusal,
        Ok(plan) => {
            tracing::info!(%client, action, "command: {:?}", plan.calls);
            let mission = plan.mission.clone();
            let vehicle = req.vehicle.clone();
            let (tx, rx) = oneshot::channel();
            let job = CommandJob {
                plan,
                client: client.clone(),
                reply: tx,
            };
            let reply = if s.commands.of(req.action).send(job).await.is_err() {
                CommandReply::refused("the ROS side has stopped")
            } else {
                match tokio::time::timeout(Duration::from_secs(COMMAND_TIMEOUT_S), rx).await {
                    Ok(Ok(r)) => r,
                    Ok(Err(_)) => CommandReply::refused("the ROS side dropped the command"),
                    Err(_) => CommandReply::refused("no answer from the ROS side in time"),
                }
            };
            if reply.ok {
                let mut st = s.lock();
                if let Some(m) = mission {
                    st.set_last_mission(m);
                }
                match (req.action, vehicle) {
                    (super::actions::OperatorAction::Detach, Some(v)) => st.set_detached(&v, true),
                    (super::actions::OperatorAction::Attach, Some(v)) => st.set_detached(&v, false),
                    _ => {}
                }
            }
            reply
        }
    };
    tracing::info!(%client, action, ok = reply.ok, "command result: {}", reply.message);
    s.lock().record_command(CommandRecord {
        t: s.now(),
        client,
        action: action.to_owned(),
        ok: reply.ok,
        message: reply.message.clone(),
    });
    json(&reply)
}

async fn ws(
    State(s): State<Server>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    headers: HeaderMap,
    RawQuery(q): RawQuery,
    upgrade: WebSocketUpgrade,
) -> Response {
    if !s.authorised(&headers, q.as_deref()) {
        tracing::warn!(client = %peer, "WebSocket refused: no valid access token");
        return unauthorised();
    }
    upgrade.on_upgrade(move |socket| live(s, socket, peer))
}

/// The `hello` message.
pub fn hello_message(state: &ConsoleState, config: &PageConfig, now: f64) -> String {
    serde_json::json!({
        "type": "hello",
        "snapshot": state.snapshot(now),
        "history": state.history(),
        "config": config,
    })
    .to_string()
}

/// An `update` message with the events after `after`; returns the newest event
/// number sent.
pub fn update_message(state: &ConsoleState, after: u64, now: f64) -> (String, u64) {
    let snap = state.snapshot(now);
    let events = state.events_after(after);
    let last = snap.last_event;
    (
        serde_json::json!({ "type": "update", "snapshot": snap, "events": events }).to_string(),
        last,
    )
}

async fn live(s: Server, mut socket: WebSocket, peer: SocketAddr) {
    tracing::info!(client = %peer, "WebSocket open");
    let (hello, mut cursor) = {
        let now = s.now();
        let st = s.lock();
        (
            hello_message(&st, &s.config, now),
            st.snapshot(now).last_event,
        )
    };
    if send(&s, &mut socket, hello).await.is_err() {
        return;
    }
    let mut tick = tokio::time::interval(Duration::from_millis(s.config.push_ms.max(20)));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    loop {
        tokio::select! {
            _ = tick.tick() => {
                let now = s.now();
                let (msg, last) = update_message(&s.lock(), cursor, now);
                cursor = last;
                if send(&s, &mut socket, msg).await.is_err() {
                    break;
                }
            }
            m = socket.recv() => match m {
                // The page sends nothing that matters; commands go by POST.
                Some(Ok(Message::Close(_))) | None | Some(Err(_)) => break,
                Some(Ok(_)) => {}
            },
        }
    }
    tracing::info!(client = %peer, "WebSocket closed");
}

async fn send(s: &Server, socket: &mut WebSocket, text: String) -> Result<(), axum::Error> {
    s.ws_bytes.fetch_add(text.len() as u64, Ordering::Relaxed);
    socket.send(Message::Text(text.into())).await
}
