//! DDS entities (nodes, topics, readers, writers, services, actions) are created
//! one at a time in a process.
//!
//! Why: RustDDS 0.15.1 with its `security` feature takes two locks in opposite
//! orders. `DomainParticipant::create_topic` holds the participant and then takes
//! the security plugins (the access-control check); `create_datareader` and
//! `create_datawriter` take the plugins and then the participant. Two threads
//! creating entities of one participant at once can so deadlock for good, before
//! the process has sent a message (`docs/security.md`). The ros2-client spinner
//! creates two readers of its own when it starts, on whichever tokio worker polls
//! it first, so a node is never safe by ordering alone: a bridge process with
//! several vehicles, a coordinator loading a mission, a recorder subscribing a new
//! topic all create entities while some spinner may be starting.
//!
//! [`one_at_a_time`] runs a block of creations under one process-wide lock; it
//! nests (a node's start-up calls helpers that lock again). [`spin`] runs a
//! spinner whose first poll, where it creates its readers, holds the same lock.
//! Creating an entity takes well under a millisecond to a few milliseconds, so the
//! lock costs nothing that matters; without security it changes nothing but the
//! order.

use std::cell::Cell;
use std::future::Future;
use std::pin::Pin;
use std::sync::Mutex;
use std::task::{Context, Poll};

/// The process-wide lock of entity creation.
static GATE: Mutex<()> = Mutex::new(());

thread_local! {
    /// This thread holds [`GATE`] (so a nested [`one_at_a_time`] runs at once).
    static HELD: Cell<bool> = const { Cell::new(false) };
}

/// Clears [`HELD`] when the outermost block ends, on return or unwind.
struct Release;

impl Drop for Release {
    fn drop(&mut self) {
        HELD.with(|h| h.set(false));
    }
}

/// Runs `create` while no other thread of this process creates DDS entities.
///
/// Nested calls on the same thread run at once. `create` must not wait on another
/// thread that creates entities (it would wait for ever); plain entity creation
/// does not.
pub fn one_at_a_time<T>(create: impl FnOnce() -> T) -> T {
    if held_here() {
        return create();
    }
    // A panic inside a block poisons nothing we rely on: the lock guards no data.
    let _guard = GATE.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    HELD.with(|h| h.set(true));
    let _release = Release;
    create()
}

/// Whether this thread is inside [`one_at_a_time`].
pub fn held_here() -> bool {
    HELD.with(Cell::get)
}

/// Runs a ros2-client spinner: its first poll, where it creates its
/// `ros_discovery_info` and `/clock` readers, holds the creation lock.
pub async fn spin(spinner: ros2_client::Spinner) -> ros2_client::CreateResult<()> {
    FirstPollAlone::new(spinner.spin()).await
}

/// A future whose first poll runs inside [`one_at_a_time`]; later polls run freely
/// (holding the lock while a long-lived loop waits would be pointless).
pub struct FirstPollAlone<F> {
    inner: Pin<Box<F>>,
    polled: bool,
}

impl<F: Future> FirstPollAlone<F> {
    /// Wraps `inner`.
    pub fn new(inner: F) -> Self {
        FirstPollAlone {
            inner: Box::pin(inner),
            polled: false,
        }
    }
}

impl<F: Future> Future for FirstPollAlone<F> {
    type Output = F::Output;

    fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<F::Output> {
        // `inner` is boxed, so `Self` is `Unpin` and its fields can be reached.
        if self.polled {
            return self.inner.as_mut().poll(cx);
        }
        self.polled = true;
        let inner = &mut self.inner;
        one_at_a_time(|| inner.as_mut().poll(cx))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn blocks_of_two_threads_never_overlap() {
        let inside = Arc::new(AtomicUsize::new(0));
        let most = Arc::new(AtomicUsize::new(0));
        let threads: Vec<_> = (0..4)
            .map(|_| {
                let (inside, most) = (inside.clone(), most.clone());
                std::thread::spawn(move || {
                    for _ in 0..50 {
                        one_at_a_time(|| {
                            let n = inside.fetch_add(1, Ordering::SeqCst) + 1;
                            most.fetch_max(n, Ordering::SeqCst);
                            std::thread::sleep(std::time::Duration::from_micros(200));
                            inside.fetch_sub(1, Ordering::SeqCst);
                        });
                    }
                })
            })
            .collect();
        for t in threads {
            t.join().unwrap();
        }
        assert_eq!(most.load(Ordering::SeqCst), 1, "two blocks ran at once");
    }

    #[test]
    fn a_nested_block_runs_at_once_and_the_lock_is_released_after() {
        assert!(!held_here());
        let v = one_at_a_time(|| {
            assert!(held_here());
            one_at_a_time(|| {
                assert!(held_here());
                7
            })
        });
        assert_eq!(v, 7);
        assert!(!held_here());
        // Another thread can take it now.
        std::thread::spawn(|| one_at_a_time(|| ())).join().unwrap();
    }

    #[test]
    fn a_panicking_block_releases_the_lock() {
        let r = std::thread::spawn(|| one_at_a_time(|| panic!("boom"))).join();
        assert!(r.is_err());
        let done = std::thread::spawn(|| one_at_a_time(held_here))
            .join()
            .unwrap();
        assert!(done);
    }

    #[test]
    fn only_the_first_poll_holds_the_lock() {
        struct Probe {
            seen: Vec<bool>,
        }
        impl Future for Probe {
            type Output = Vec<bool>;
            fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Vec<bool>> {
                let h = held_here();
                self.seen.push(h);
                if self.seen.len() < 3 {
                    cx.waker().wake_by_ref();
                    Poll::Pending
                } else {
                    Poll::Ready(std::mem::take(&mut self.seen))
                }
            }
        }
        let rt = tokio::runtime::Builder::new_current_thread()
            .build()
            .unwrap();
        let seen = rt.block_on(FirstPollAlone::new(Probe { seen: Vec::new() }));
        assert_eq!(seen, vec![true, false, false]);
    }
}
