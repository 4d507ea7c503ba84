//! The link driver task: owns the socket, reconnects, sends Heartbeat/Announce, tracks
//! requests and publishes [`LinkSnapshot`]. Decisions live in the sans-IO parts; this file
//! only wires them to sockets and timers.
//!
//! Loop structure: `run` alternates between *waiting* (connecting, or sleeping the backoff
//! delay) and a *session* (a connected TCP stream or bound UDP socket). In both, commands
//! from handles, request deadlines and state publication are served, so nothing that a
//! caller waits for depends on the vehicle answering.

use std::future::Future;
use std::sync::Arc;

use tokio::sync::{Notify, broadcast, mpsc, watch};
use tokio::time::{Instant, sleep_until};

use crate::clock::{self, Time, epoch_now};
use crate::imc::{
    ENTITY_ANY, Header, Heartbeat, Message, Packet, PlanControl, PlanDB, SystemType, addr,
};
use crate::link::backoff::Backoff;
use crate::link::config::LinkConfig;
use crate::link::conversation::{Conversation, Pending};
use crate::link::error::LinkError;
use crate::link::handle::Command;
use crate::link::identity::{Identity, Observation};
use crate::link::liveness::Liveness;
use crate::link::session::{Received, Session};
use crate::link::state::LinkSnapshot;
use crate::link::tracker::RequestTracker;
use crate::link::udp;

/// Why a session (or the whole driver) stops.
enum Exit {
    /// Shutdown requested or every handle dropped.
    Shutdown,
    /// The session failed; reconnect.
    Session(LinkError),
}

/// Timers of one session.
struct SessionTimers {
    started: Instant,
    next_heartbeat: Instant,
    next_announce: Option<Instant>,
    got_rx: bool,
}

pub(crate) struct Driver {
    config: LinkConfig,
    commands: mpsc::Receiver<Command>,
    packets: broadcast::Sender<Packet>,
    state_tx: watch::Sender<LinkSnapshot>,
    shutdown: Arc<Notify>,
    state: LinkSnapshot,
    identity: Identity,
    liveness: Liveness,
    backoff: Backoff,
    plan_control: Pending<PlanControl>,
    plan_db: Pending<PlanDB>,
    sessions: u64,
    udp_port: u16,
    timers: Option<SessionTimers>,
    next_publish: Instant,
}

/// The core time (see [`crate::clock`]) of a tokio instant.
fn core_time(t: Instant) -> Time {
    clock::time_at(t.into_std())
}

/// The tokio instant of a core deadline (`None`: beyond any instant).
fn tokio_instant(t: Time) -> Option<Instant> {
    clock::instant_of(t).map(Instant::from_std)
}

impl Driver {
    pub fn new(
        config: LinkConfig,
        commands: mpsc::Receiver<Command>,
        packets: broadcast::Sender<Packet>,
        state_tx: watch::Sender<LinkSnapshot>,
        shutdown: Arc<Notify>,
    ) -> Self {
        let (retry, deadline) = (config.request_retry_period, config.request_deadline);
        let udp_port = match &config.url {
            crate::link::url::LinkUrl::Udp { local_port, .. } => local_port.unwrap_or(0),
            crate::link::url::LinkUrl::Tcp { .. } => 0,
        };
        let mut state = LinkSnapshot::new(config.url.clone());
        state.vehicle_imc_id = config.vehicle_imc_id;
        state.vehicle_name = config.vehicle_name.clone();
        Driver {
            identity: Identity::new(config.vehicle_imc_id, config.vehicle_name.clone()),
            liveness: Liveness::new(config.rx_timeout),
            backoff: Backoff::new(config.backoff_min, config.backoff_max),
            plan_control: Pending::new(RequestTracker::new(retry, deadline)),
            plan_db: Pending::new(RequestTracker::new(retry, deadline)),
            commands,
            packets,
            state_tx,
            shutdown,
            state,
            sessions: 0,
            udp_port,
            timers: None,
            next_publish: Instant::now(),
            config,
        }
    }

    pub async fn run(mut self) {
        self.publish(Instant::now());
        loop {
            let open = Session::open(
                self.config.url.clone(),
                self.config.connect_timeout,
                self.udp_port,
            );
            let end = match self.serve_while(open).await {
                None => break,
                Some(Ok((mut session, port))) => {
                    self.udp_port = port;
                    self.begin_session(Instant::now());
                    let end = self.run_session(&mut session).await;
                    self.end_session(Instant::now());
                    end
                }
                Some(Err(e)) => {
                    self.state.counters.connect_failures =
                        self.state.counters.connect_failures.saturating_add(1);
                    Err(Exit::Session(e))
                }
            };
            match end {
                Ok(()) | Err(Exit::Shutdown) => break,
                Err(Exit::Session(e)) => {
                    let delay = self.backoff.next_delay();
                    tracing::warn!(url = %self.config.url, "link: {e}; retrying in {delay:?}");
                    self.state.last_error = Some(e.to_string());
                    self.publish(Instant::now());
                    if self.serve_while(tokio::time::sleep(delay)).await.is_none() {
                        break;
                    }
                }
            }
        }
        self.plan_control.close();
        self.plan_db.close();
        self.state.connected = false;
        self.publish(Instant::now());
    }

    fn begin_session(&mut self, now: Instant) {
        if self.sessions > 0 {
            self.state.counters.reconnects = self.state.counters.reconnects.saturating_add(1);
        }
        self.sessions = self.sessions.saturating_add(1);
        let udp = matches!(
            self.config.url,
            crate::link::url::LinkUrl::Udp {
                discovery: Some(_),
                ..
            }
        );
        self.timers = Some(SessionTimers {
            started: now,
            next_heartbeat: now,
            next_announce: udp.then_some(now),
            got_rx: false,
        });
        self.state.connected = true;
        tracing::info!(url = %self.config.url, "link: session {} started", self.sessions);
        self.publish(now);
    }

    fn end_session(&mut self, now: Instant) {
        self.timers = None;
        self.state.connected = false;
        self.publish(now);
    }

    /// Serve commands and timers (without a session) until `fut` completes; `None` on
    /// shutdown.
    async fn serve_while<F: Future>(&mut self, fut: F) -> Option<F::Output> {
        tokio::pin!(fut);
        let shutdown = self.shutdown.clone();
        loop {
            let wake = self.next_wake(false);
            tokio::select! {
                out = &mut fut => return Some(out),
                _ = shutdown.notified() => return None,
                cmd = self.commands.recv() => match cmd {
                    None => return None,
                    // Without a session nothing can fail here.
                    Some(cmd) => { let _ = self.on_command(cmd, None).await; }
                },
                _ = sleep_until(wake) => { let _ = self.on_timer(None).await; }
            }
        }
    }

    async fn run_session(&mut self, session: &mut Session) -> Result<(), Exit> {
        let shutdown = self.shutdown.clone();
        loop {
            self.transmit_requests(session).await?;
            let wake = self.next_wake(true);
            tokio::select! {
                _ = shutdown.notified() => return Err(Exit::Shutdown),
                cmd = self.commands.recv() => match cmd {
                    None => return Err(Exit::Shutdown),
                    Some(cmd) => self.on_command(cmd, Some(session)).await?,
                },
                rx = session.recv() => {
                    let rx = rx.map_err(Exit::Session)?;
                    self.on_received(rx, Instant::now());
                }
                _ = sleep_until(wake) => self.on_timer(Some(session)).await?,
            }
        }
    }

    /// Requests can go out: a session exists and we know whom to address.
    fn can_transmit(&self, in_session: bool) -> bool {
        in_session && self.identity.vehicle_id().is_some()
    }

    fn next_wake(&self, in_session: bool) -> Instant {
        let can_tx = self.can_transmit(in_session);
        let mut wake = self.next_publish;
        let mut consider = |t: Option<Time>| {
            if let Some(t) = t.and_then(tokio_instant) {
                wake = wake.min(t);
            }
        };
        consider(self.plan_control.tracker.poll_timeout(can_tx));
        consider(self.plan_db.tracker.poll_timeout(can_tx));
        if self.state.up {
            consider(self.liveness.down_at());
        }
        if let (true, Some(t)) = (in_session, &self.timers) {
            wake = wake.min(t.next_heartbeat);
            if let Some(a) = t.next_announce {
                wake = wake.min(a);
            }
            wake = wake.min(self.silence_deadline(t));
        }
        wake
    }

    fn silence_deadline(&self, t: &SessionTimers) -> Instant {
        let last = self
            .liveness
            .last_rx()
            .and_then(tokio_instant)
            .map_or(t.started, |rx| rx.max(t.started));
        last + self.config.silence_timeout
    }

    async fn on_command(
        &mut self,
        cmd: Command,
        session: Option<&mut Session>,
    ) -> Result<(), Exit> {
        let now = core_time(Instant::now());
        match cmd {
            Command::Send(bytes) => {
                // No session: the caller was told NotConnected unless it raced a disconnect;
                // the packet is then dropped, like one lost on the wire.
                if let Some(session) = session {
                    self.write_bytes(session, &bytes).await?;
                }
            }
            Command::PlanControl(pc, waiter) => self.plan_control.start(pc, waiter, now),
            Command::PlanDb(db, waiter) => self.plan_db.start(db, waiter, now),
        }
        Ok(())
    }

    async fn on_timer(&mut self, session: Option<&mut Session>) -> Result<(), Exit> {
        let now = Instant::now();
        let std_now = core_time(now);
        self.plan_control.drop_abandoned();
        self.plan_db.drop_abandoned();
        self.plan_control.tracker.handle_timeout(std_now);
        self.plan_db.tracker.handle_timeout(std_now);
        self.resolve_requests();
        if let Some(session) = session {
            self.session_timers(session, now).await?;
        }
        let up = self.state.connected && self.liveness.is_up(std_now);
        if now >= self.next_publish || up != self.state.up {
            self.publish(now);
        }
        Ok(())
    }

    async fn session_timers(&mut self, session: &mut Session, now: Instant) -> Result<(), Exit> {
        let Some(t) = &self.timers else {
            return Ok(());
        };
        let announce_due = t.next_announce.is_some_and(|a| a <= now);
        let heartbeat_due = t.next_heartbeat <= now;
        let silence = self.silence_deadline(t);
        if silence <= now {
            let idle = now.saturating_duration_since(silence) + self.config.silence_timeout;
            return Err(Exit::Session(LinkError::Silent { idle }));
        }
        // Announce first: DUNE drops traffic from systems it has not seen announce.
        if announce_due {
            if let Some(t) = &mut self.timers {
                t.next_announce = Some(now + self.config.announce_period);
            }
            self.send_announce(session).await;
        }
        if heartbeat_due {
            if let Some(t) = &mut self.timers {
                t.next_heartbeat = now + self.config.heartbeat_period;
            }
            self.write_message(session, Message::Heartbeat(Heartbeat {}))
                .await?;
        }
        Ok(())
    }

    fn header(&self) -> Header {
        Header {
            timestamp: epoch_now(),
            src: self.config.own_imc_id,
            src_ent: self.config.own_entity,
            dst: self.identity.vehicle_id().unwrap_or(addr::NULL),
            dst_ent: ENTITY_ANY,
        }
    }

    async fn send_announce(&mut self, session: &mut Session) {
        let Some(services) = session.services() else {
            return;
        };
        let announce = udp::announce(&self.config.own_name, services);
        let header = Header {
            dst: addr::NULL,
            ..self.header()
        };
        match Packet::new(header, announce).to_bytes() {
            Ok(bytes) => {
                let sent = session.send_announce(&bytes).await;
                self.count_tx(sent, bytes.len());
            }
            Err(e) => tracing::warn!("link: announce not encodable: {e}"),
        }
    }

    async fn write_message(&mut self, session: &mut Session, message: Message) -> Result<(), Exit> {
        match Packet::new(self.header(), message).to_bytes() {
            Ok(bytes) => self.write_bytes(session, &bytes).await,
            Err(e) => {
                // Per packet: this one is not sent, the link goes on.
                tracing::warn!("link: packet not encodable: {e}");
                Ok(())
            }
        }
    }

    async fn write_bytes(&mut self, session: &mut Session, bytes: &[u8]) -> Result<(), Exit> {
        session
            .send(bytes, self.config.write_timeout)
            .await
            .map_err(Exit::Session)?;
        self.count_tx(1, bytes.len());
        Ok(())
    }

    fn count_tx(&mut self, packets: usize, bytes_each: usize) {
        let c = &mut self.state.counters;
        let packets = packets as u64;
        c.tx_packets = c.tx_packets.saturating_add(packets);
        c.tx_bytes = c
            .tx_bytes
            .saturating_add(packets.saturating_mul(bytes_each as u64));
    }

    async fn transmit_requests(&mut self, session: &mut Session) -> Result<(), Exit> {
        if !self.can_transmit(true) {
            return Ok(());
        }
        let now = core_time(Instant::now());
        let mut out: Vec<(Message, u32)> = Vec::new();
        while let Some(tx) = self.plan_control.tracker.poll_transmit(now) {
            out.push((tx.request.to_message(), tx.attempt));
        }
        while let Some(tx) = self.plan_db.tracker.poll_transmit(now) {
            out.push((tx.request.to_message(), tx.attempt));
        }
        for (message, attempt) in out {
            if attempt > 1 {
                self.state.counters.retries = self.state.counters.retries.saturating_add(1);
            }
            self.write_message(session, message).await?;
        }
        Ok(())
    }

    fn resolve_requests(&mut self) {
        let (a_done, a_failed) = self.plan_control.resolve();
        let (b_done, b_failed) = self.plan_db.resolve();
        let c = &mut self.state.counters;
        c.requests_failed = c
            .requests_failed
            .saturating_add(a_failed)
            .saturating_add(b_failed);
        if a_done > 0 || b_done > 0 {
            // Callers look at the counters right after their request resolved.
            self.publish(Instant::now());
        }
    }

    fn on_received(&mut self, rx: Received, now: Instant) {
        let c = &mut self.state.counters;
        c.rx_bytes = c.rx_bytes.saturating_add(rx.bytes as u64);
        c.crc_errors = c.crc_errors.saturating_add(rx.crc_errors);
        c.resync_bytes = c.resync_bytes.saturating_add(rx.resync_bytes);
        c.decode_errors = c.decode_errors.saturating_add(rx.decode_errors);
        for packet in rx.packets {
            self.on_packet(packet, now);
        }
        self.resolve_requests();
    }

    fn on_packet(&mut self, packet: Packet, now: Instant) {
        let std_now = core_time(now);
        let c = &mut self.state.counters;
        c.rx_packets = c.rx_packets.saturating_add(1);
        let was_up = self.liveness.is_up(std_now);
        self.liveness.on_rx(std_now);
        if let Some(t) = &mut self.timers
            && !t.got_rx
        {
            // The connection works end to end: start the next outage from backoff_min.
            t.got_rx = true;
            self.backoff.reset();
        }
        let h = packet.header;
        if h.src == self.config.own_imc_id {
            let c = &mut self.state.counters;
            c.echoes_dropped = c.echoes_dropped.saturating_add(1);
            return;
        }
        let changed = match &packet.message {
            Message::Announce(a) => {
                let name = a.sys_name.to_string_lossy();
                self.identity.observe(Observation::Announce {
                    src: h.src,
                    sys_name: &name,
                    is_ccu: a.sys_type == SystemType::CCU,
                })
            }
            Message::EstimatedState(_) => self
                .identity
                .observe(Observation::EstimatedState { src: h.src }),
            _ => false,
        };
        if changed {
            self.on_identity_change();
        }
        if self.is_reply_for_us(&h) {
            if let Some(pc) = PlanControl::from_message(&packet.message) {
                self.plan_control.on_reply(pc);
            } else if let Some(db) = PlanDB::from_message(&packet.message) {
                self.plan_db.on_reply(db);
            }
        }
        // No subscriber is not an error: packets are simply not kept.
        let _ = self.packets.send(packet);
        if !was_up {
            self.publish(now);
        }
    }

    /// Replies are addressed to us; accept also "to anyone" from the vehicle itself.
    fn is_reply_for_us(&self, h: &Header) -> bool {
        h.dst == self.config.own_imc_id
            || ((h.dst == addr::NULL || h.dst == addr::BROADCAST)
                && self.identity.vehicle_id() == Some(h.src))
    }

    fn on_identity_change(&mut self) {
        let mismatch = self.identity.mismatch().map(str::to_owned);
        if mismatch.is_some() && mismatch != self.state.identity_mismatch {
            tracing::warn!(
                url = %self.config.url,
                "link: identity mismatch: {}",
                mismatch.as_deref().unwrap_or_default()
            );
        }
        self.state.identity_mismatch = mismatch;
        self.state.vehicle_imc_id = self.identity.vehicle_id();
        self.state.vehicle_name = self.identity.vehicle_name().map(str::to_owned);
        self.publish(Instant::now());
    }

    fn publish(&mut self, now: Instant) {
        let std_now = core_time(now);
        self.state.up = self.state.connected && self.liveness.is_up(std_now);
        self.state.last_rx = self.liveness.last_rx();
        self.state.last_rx_age_s = self.liveness.age(std_now).map(|a| a.as_secs_f64());
        self.state_tx.send_replace(self.state.clone());
        self.next_publish = now + self.config.state_period;
    }
}
