//! [`LinkHandle`]: the cloneable front of a link; [`spawn`] starts its driver task.

use std::future::Future;
use std::sync::Arc;

use tokio::sync::{Notify, broadcast, mpsc, oneshot, watch};

use crate::clock::epoch_now;
use crate::imc::{Header, Message, Packet, PlanControl, PlanDB, addr};
use crate::link::config::LinkConfig;
use crate::link::conversation::{RequestOutcome, Waiter};
use crate::link::driver::Driver;
use crate::link::error::LinkError;
use crate::link::state::LinkSnapshot;

/// Commands the driver can queue before it pushes back with [`LinkError::QueueFull`].
const COMMAND_QUEUE: usize = 256;

pub(crate) enum Command {
    /// An encoded packet to write as is.
    Send(Vec<u8>),
    PlanControl(PlanControl, Waiter<PlanControl>),
    PlanDb(PlanDB, Waiter<PlanDB>),
}

/// Handle to a running link (cheap to clone; the driver stops when every handle is gone or
/// on [`shutdown`](Self::shutdown)).
#[derive(Clone, Debug)]
pub struct LinkHandle {
    commands: mpsc::Sender<Command>,
    packets: broadcast::Sender<Packet>,
    state: watch::Receiver<LinkSnapshot>,
    shutdown: Arc<Notify>,
    own_imc_id: u16,
    own_entity: u8,
}

/// Start a link driver for `config` on the current tokio runtime.
///
/// An invalid configuration (or no runtime) does not panic: the returned handle is already
/// closed (every call fails with [`LinkError::Closed`]) and the reason is in
/// `state().last_error`. Use [`try_spawn`] to get the error instead.
pub fn spawn(config: LinkConfig) -> LinkHandle {
    match try_spawn(config.clone()) {
        Ok(handle) => handle,
        Err(e) => {
            tracing::error!(url = %config.url, "link not started: {e}");
            let mut state = LinkSnapshot::new(config.url.clone());
            state.last_error = Some(e.to_string());
            let (_, state_rx) = watch::channel(state);
            let (commands, _) = mpsc::channel(1);
            let (packets, _) = broadcast::channel(1);
            LinkHandle {
                commands,
                packets,
                state: state_rx,
                shutdown: Arc::new(Notify::new()),
                own_imc_id: config.own_imc_id,
                own_entity: config.own_entity,
            }
        }
    }
}

/// Validate `config` and start its driver task (needs a tokio runtime).
pub fn try_spawn(config: LinkConfig) -> Result<LinkHandle, LinkError> {
    config.validate()?;
    let runtime = tokio::runtime::Handle::try_current().map_err(|_| LinkError::NoRuntime)?;
    let (commands, command_rx) = mpsc::channel(COMMAND_QUEUE);
    let (packets, _) = broadcast::channel(config.packet_capacity);
    let (state_tx, state) = watch::channel(LinkSnapshot::new(config.url.clone()));
    let shutdown = Arc::new(Notify::new());
    let handle = LinkHandle {
        commands,
        packets: packets.clone(),
        state,
        shutdown: shutdown.clone(),
        own_imc_id: config.own_imc_id,
        own_entity: config.own_entity,
    };
    let driver = Driver::new(config, command_rx, packets, state_tx, shutdown);
    runtime.spawn(driver.run());
    Ok(handle)
}

impl LinkHandle {
    /// Every packet from the vehicle (echoes of our own packets dropped). A receiver that
    /// falls more than `packet_capacity` packets behind gets `RecvError::Lagged`.
    pub fn subscribe(&self) -> broadcast::Receiver<Packet> {
        self.packets.subscribe()
    }

    /// The link state (updated on every change and every `state_period` while connected).
    pub fn state(&self) -> watch::Receiver<LinkSnapshot> {
        self.state.clone()
    }

    /// Our IMC address.
    pub fn own_imc_id(&self) -> u16 {
        self.own_imc_id
    }

    /// Send `message` to the vehicle now: header `src`/`src_ent` ours, `dst` the vehicle
    /// (0xFFFF while unknown), timestamp now. Fire and forget: no retry, no reply matching.
    ///
    /// Errors: [`LinkError::NotConnected`] (no session), [`LinkError::QueueFull`],
    /// [`LinkError::Closed`], [`LinkError::Encode`] (too large for IMC).
    pub fn send(&self, message: Message) -> Result<(), LinkError> {
        let dst = {
            let state = self.state.borrow();
            if !state.connected {
                return Err(if self.commands.is_closed() {
                    LinkError::Closed
                } else {
                    LinkError::NotConnected
                });
            }
            state.vehicle_imc_id.unwrap_or(addr::NULL)
        };
        let header = Header {
            timestamp: epoch_now(),
            src: self.own_imc_id,
            src_ent: self.own_entity,
            dst,
            dst_ent: crate::imc::ENTITY_ANY,
        };
        let bytes = Packet::new(header, message).to_bytes()?;
        self.push(Command::Send(bytes))
    }

    fn push(&self, command: Command) -> Result<(), LinkError> {
        self.commands.try_send(command).map_err(|e| match e {
            mpsc::error::TrySendError::Full(_) => LinkError::QueueFull,
            mpsc::error::TrySendError::Closed(_) => LinkError::Closed,
        })
    }

    /// Send a PlanControl REQUEST and wait for its outcome.
    ///
    /// `request_id` 0 means "allocate one" (unique among requests in flight, wrapping);
    /// any other id is used as given ([`LinkError::RequestIdInUse`] if it is in flight).
    /// The request is sent once the link is connected and the vehicle address is known,
    /// and resent every `request_retry_period` until a reply arrives. Resolves with every
    /// reply up to the first SUCCESS or FAILURE, or fails with [`LinkError::Timeout`]
    /// after `request_deadline`. Later replies with the same id (DUNE's
    /// `"<maneuver>: executing maneuver"`) still reach every receiver of
    /// [`subscribe`](Self::subscribe).
    ///
    /// Note: a resend repeats the request; DUNE does not deduplicate, so a resent START
    /// whose first reply was lost starts the plan again (harmless: it is the same plan).
    pub fn plan_control(
        &self,
        pc: PlanControl,
    ) -> impl Future<Output = Result<RequestOutcome<PlanControl>, LinkError>> + Send + 'static {
        let (tx, rx) = oneshot::channel();
        let queued = self.push(Command::PlanControl(pc, tx));
        async move {
            queued?;
            rx.await.map_err(|_| LinkError::Closed)?
        }
    }

    /// Send a PlanDB REQUEST and wait for its outcome (same rules as
    /// [`plan_control`](Self::plan_control); PlanDB may send IN_PROGRESS replies first).
    pub fn plan_db(
        &self,
        db: PlanDB,
    ) -> impl Future<Output = Result<RequestOutcome<PlanDB>, LinkError>> + Send + 'static {
        let (tx, rx) = oneshot::channel();
        let queued = self.push(Command::PlanDb(db, tx));
        async move {
            queued?;
            rx.await.map_err(|_| LinkError::Closed)?
        }
    }

    /// Stop the driver: the session closes, requests in flight fail with
    /// [`LinkError::Closed`]. Returns at once; await [`closed`](Self::closed) to wait.
    pub fn shutdown(&self) {
        // notify_one stores a permit, so a driver busy elsewhere still sees it.
        self.shutdown.notify_one();
    }

    /// Resolves when the driver has stopped.
    pub async fn closed(&self) {
        self.commands.closed().await;
    }
}
