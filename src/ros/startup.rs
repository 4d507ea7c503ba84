//! A start-up deadline: a process whose DDS set-up has not finished in time says
//! so and exits, instead of hanging silently with no node in the graph.
//!
//! Why: a DDS library deadlock at start-up (RustDDS 0.15.1 has one under DDS
//! Security, `docs/security.md`; [`super::creation`] avoids the one we know)
//! leaves a process alive at 0 % CPU that never announces its node. A supervisor
//! (systemd, `ros2 launch` with respawn) restarts a process that exits, not one that
//! hangs.

use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::Duration;

/// How long the bridge and the coordinator give their DDS set-up (participant,
/// nodes, every topic and service) before they give up. It normally takes well
/// under 5 s, DDS Security included.
pub const STARTUP_LIMIT: Duration = Duration::from_secs(60);

/// Exit code of a process whose start-up did not finish within its limit.
pub const EXIT_STARTUP_TIMEOUT: u8 = 5;

/// Watches one start-up: `on_timeout` runs on a thread of its own if
/// [`StartupDeadline::met`] is not called within the limit. Dropping the deadline
/// without `met` (a start-up that failed with an error) disarms it too.
pub struct StartupDeadline {
    done: Option<mpsc::Sender<()>>,
    watcher: Option<JoinHandle<()>>,
}

impl StartupDeadline {
    /// Arms a deadline `limit` from now.
    pub fn arm(limit: Duration, on_timeout: impl FnOnce() + Send + 'static) -> StartupDeadline {
        let (done, wait) = mpsc::channel::<()>();
        let watcher = std::thread::Builder::new()
            .name("startup deadline".into())
            .spawn(move || {
                if let Err(mpsc::RecvTimeoutError::Timeout) = wait.recv_timeout(limit) {
                    on_timeout();
                }
            })
            .ok();
        StartupDeadline {
            done: Some(done),
            watcher,
        }
    }

    /// The start-up finished: `on_timeout` will not run.
    pub fn met(mut self) {
        self.disarm();
    }

    fn disarm(&mut self) {
        if let Some(done) = self.done.take() {
            let _ = done.send(());
        }
        if let Some(w) = self.watcher.take() {
            let _ = w.join();
        }
    }
}

impl Drop for StartupDeadline {
    fn drop(&mut self) {
        self.disarm();
    }
}

/// The deadline of a product binary: on timeout it logs what did not finish and
/// where to look, then exits with [`EXIT_STARTUP_TIMEOUT`].
pub fn exit_unless_started(what: &str) -> StartupDeadline {
    let what = what.to_owned();
    StartupDeadline::arm(STARTUP_LIMIT, move || {
        let msg = format!(
            "{what}: start-up did not finish within {} s (the DDS set-up is stuck; \
             under DDS Security see docs/security.md); exiting so a supervisor can restart it",
            STARTUP_LIMIT.as_secs()
        );
        tracing::error!("{msg}");
        eprintln!("{msg}");
        std::process::exit(i32::from(EXIT_STARTUP_TIMEOUT));
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};

    fn flag() -> (Arc<AtomicBool>, impl FnOnce() + Send + 'static) {
        let f = Arc::new(AtomicBool::new(false));
        let g = f.clone();
        (f, move || g.store(true, Ordering::SeqCst))
    }

    #[test]
    fn a_start_up_that_is_not_met_in_time_fires() {
        let (fired, on) = flag();
        let d = StartupDeadline::arm(Duration::from_millis(20), on);
        std::thread::sleep(Duration::from_millis(300));
        assert!(fired.load(Ordering::SeqCst));
        d.met();
    }

    #[test]
    fn a_met_or_dropped_deadline_never_fires() {
        let (fired, on) = flag();
        StartupDeadline::arm(Duration::from_millis(100), on).met();
        let (dropped, on) = flag();
        drop(StartupDeadline::arm(Duration::from_millis(100), on));
        std::thread::sleep(Duration::from_millis(300));
        assert!(!fired.load(Ordering::SeqCst));
        assert!(!dropped.load(Ordering::SeqCst));
    }
}
