//! The solver thread: recomputes the [`Solution`] off the UI thread.
//!
//! ```text
//!  UI thread                         "vtol-solver" thread
//!  ─────────                         ────────────────────
//!  submit(scenario) ─► mailbox (one slot, newest replaces older) ─► solve()
//!  poll() ◄──────────── channel of (generation, outcome, elapsed) ◄─┘  + wake()
//! ```
//!
//! Every request carries a generation number. The mailbox holds only the newest
//! request, so a burst of slider edits costs at most one solve in flight plus one
//! queued (latest wins). [`SolverHandle::poll`] applies only results newer than the
//! one on screen and drops the rest (stale). A panic inside the solve is caught with
//! `catch_unwind`, reported as [`Outcome::Panicked`], and the thread is started anew.

use crate::analysis::{self, AnalysisError, Solution};
use crate::scenario::Scenario;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The function the thread runs (the real one is [`analysis::solve`]; tests inject others).
pub type SolveFn = dyn Fn(&Scenario) -> Result<Solution, AnalysisError> + Send + Sync;
/// Called from the solver thread after each result, to wake the UI.
pub type WakeFn = dyn Fn() + Send + Sync;

/// What one solve produced.
#[derive(Clone, Debug)]
pub enum Outcome {
    Solved(Arc<Solution>),
    /// The analysis refused the scenario (its message).
    Failed(String),
    /// The solver panicked (the panic message); the thread was restarted.
    Panicked(String),
}

/// A result as it arrives on the UI side.
#[derive(Clone, Debug)]
pub struct SolveResult {
    pub generation: u64,
    pub outcome: Outcome,
    pub elapsed: Duration,
}

struct Request {
    generation: u64,
    scenario: Scenario,
}

#[derive(Default)]
struct Mailbox {
    pending: Option<Request>,
    shutdown: bool,
}

type Shared = Arc<(Mutex<Mailbox>, Condvar)>;

/// The UI thread's end of the solver thread.
pub struct SolverHandle {
    mailbox: Shared,
    results_tx: Sender<SolveResult>,
    results_rx: Receiver<SolveResult>,
    solve: Arc<SolveFn>,
    wake: Arc<WakeFn>,
    thread: Option<JoinHandle<()>>,
    /// The newest generation handed to [`Self::submit`].
    submitted: u64,
    /// The generation of the result last returned by [`Self::poll`].
    applied: u64,
    /// How many times the thread was restarted after a panic.
    pub restarts: u32,
}

impl SolverHandle {
    /// Starts the thread with the real analysis.
    pub fn spawn(wake: Arc<WakeFn>) -> Self {
        Self::with_solver(Arc::new(analysis::solve), wake)
    }

    /// Starts the thread with a given solve function.
    pub fn with_solver(solve: Arc<SolveFn>, wake: Arc<WakeFn>) -> Self {
        let (results_tx, results_rx) = channel();
        let mut h = Self {
            mailbox: Arc::new((Mutex::new(Mailbox::default()), Condvar::new())),
            results_tx,
            results_rx,
            solve,
            wake,
            thread: None,
            submitted: 0,
            applied: 0,
            restarts: 0,
        };
        h.start_thread();
        h
    }

    fn start_thread(&mut self) {
        let mailbox = self.mailbox.clone();
        let tx = self.results_tx.clone();
        let solve = self.solve.clone();
        let wake = self.wake.clone();
        let spawned = std::thread::Builder::new()
            .name("vtol-solver".into())
            .spawn(move || worker(mailbox, tx, solve, wake));
        match spawned {
            Ok(j) => self.thread = Some(j),
            Err(e) => {
                log::error!("cannot start the solver thread: {e}");
                self.thread = None;
            }
        }
    }

    /// Queues a solve of `scenario`, replacing any request not yet started.
    /// Returns its generation.
    pub fn submit(&mut self, scenario: Scenario) -> u64 {
        self.submitted += 1;
        let generation = self.submitted;
        let (lock, cv) = &*self.mailbox;
        let mut m = lock.lock().unwrap_or_else(|p| p.into_inner());
        m.pending = Some(Request {
            generation,
            scenario,
        });
        cv.notify_one();
        drop(m);
        if self.thread.as_ref().is_none_or(|t| t.is_finished()) {
            self.restart();
        }
        generation
    }

    /// Whether a submitted request has not yet produced its result.
    pub fn busy(&self) -> bool {
        self.applied < self.submitted
    }

    pub fn submitted(&self) -> u64 {
        self.submitted
    }

    /// The newest result not older than the last applied one, if any arrived; older
    /// (stale) results are dropped. Restarts the thread after a panic.
    pub fn poll(&mut self) -> Option<SolveResult> {
        let mut newest: Option<SolveResult> = None;
        let mut panicked = false;
        while let Ok(r) = self.results_rx.try_recv() {
            panicked |= matches!(r.outcome, Outcome::Panicked(_));
            if is_fresh(
                self.applied,
                newest.as_ref().map(|n| n.generation),
                r.generation,
            ) {
                newest = Some(r);
            }
        }
        if panicked {
            self.restart();
        }
        if let Some(r) = &newest {
            self.applied = r.generation;
        }
        newest
    }

    /// Blocks until a result newer than the applied one arrives (tests, `--frames`).
    pub fn wait(&mut self, timeout: Duration) -> Option<SolveResult> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(r) = self.poll() {
                return Some(r);
            }
            if Instant::now() >= deadline {
                return None;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    fn restart(&mut self) {
        // Called only for a worker that has finished or is about to (it returns right
        // after reporting a panic), so the join does not block for long.
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        self.restarts += 1;
        log::warn!("restarting the solver thread");
        self.start_thread();
    }
}

/// Latest wins: a result counts only if it is newer than the one on screen and than
/// any other result drained in the same poll.
pub fn is_fresh(applied: u64, best_so_far: Option<u64>, generation: u64) -> bool {
    generation > applied && best_so_far.is_none_or(|b| generation > b)
}

impl Drop for SolverHandle {
    fn drop(&mut self) {
        let (lock, cv) = &*self.mailbox;
        if let Ok(mut m) = lock.lock() {
            m.shutdown = true;
            m.pending = None;
        }
        cv.notify_all();
        // The worker finishes the solve in progress (milliseconds) and exits; no join,
        // so closing the window never waits on it.
        self.thread.take();
    }
}

fn worker(mailbox: Shared, tx: Sender<SolveResult>, solve: Arc<SolveFn>, wake: Arc<WakeFn>) {
    let (lock, cv) = &*mailbox;
    loop {
        let req = {
            let mut m = lock.lock().unwrap_or_else(|p| p.into_inner());
            loop {
                if m.shutdown {
                    return;
                }
                if let Some(r) = m.pending.take() {
                    break r;
                }
                m = cv.wait(m).unwrap_or_else(|p| p.into_inner());
            }
        };
        let t0 = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| solve(&req.scenario)));
        let elapsed = t0.elapsed();
        let (outcome, exit) = match result {
            Ok(Ok(sol)) => (Outcome::Solved(Arc::new(sol)), false),
            Ok(Err(e)) => (Outcome::Failed(e.to_string()), false),
            Err(payload) => (Outcome::Panicked(panic_message(payload.as_ref())), true),
        };
        let sent = tx.send(SolveResult {
            generation: req.generation,
            outcome,
            elapsed,
        });
        wake();
        if sent.is_err() || exit {
            return;
        }
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::files::default_scenario;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn no_wake() -> Arc<WakeFn> {
        Arc::new(|| {})
    }

    #[test]
    fn solves_and_reports_elapsed() {
        let mut h = SolverHandle::spawn(no_wake());
        let g = h.submit(default_scenario());
        assert!(h.busy());
        let r = h.wait(Duration::from_secs(20)).expect("a result");
        assert_eq!(r.generation, g);
        assert!(matches!(r.outcome, Outcome::Solved(ref s) if !s.is_empty()));
        assert!(!h.busy());
    }

    #[test]
    fn latest_request_wins_and_older_ones_are_skipped() {
        let calls = Arc::new(AtomicUsize::new(0));
        let c = calls.clone();
        let slow: Arc<SolveFn> = Arc::new(move |s: &Scenario| {
            c.fetch_add(1, Ordering::SeqCst);
            std::thread::sleep(Duration::from_millis(30));
            Ok(Solution {
                name: s.name.clone(),
                ..Default::default()
            })
        });
        let mut h = SolverHandle::with_solver(slow, no_wake());
        let mut last = 0;
        for i in 0..20 {
            let mut s = default_scenario();
            s.name = format!("edit {i}");
            last = h.submit(s);
        }
        // Drain until the last generation is applied.
        let deadline = Instant::now() + Duration::from_secs(10);
        let mut seen = Vec::new();
        while h.busy() && Instant::now() < deadline {
            if let Some(r) = h.poll() {
                seen.push(r.generation);
                if r.generation == last {
                    let Outcome::Solved(s) = r.outcome else {
                        panic!("expected a solution")
                    };
                    assert_eq!(s.name, "edit 19");
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(seen.last(), Some(&last));
        // One in flight plus the newest: far fewer solves than requests.
        let n = calls.load(Ordering::SeqCst);
        assert!(n <= 3, "{n} solves for 20 requests");
        assert!(seen.windows(2).all(|w| w[0] < w[1]), "{seen:?}");
    }

    #[test]
    fn stale_results_are_dropped() {
        assert!(is_fresh(3, None, 4));
        assert!(!is_fresh(3, None, 3));
        assert!(!is_fresh(3, None, 2));
        assert!(!is_fresh(0, Some(5), 4));
        assert!(is_fresh(0, Some(5), 6));
        // Through the handle: a late result of an old generation injected into the channel.
        let mut h = SolverHandle::spawn(no_wake());
        h.submit(default_scenario());
        let r = h.wait(Duration::from_secs(20)).unwrap();
        h.results_tx
            .send(SolveResult {
                generation: r.generation - 1,
                outcome: Outcome::Failed("old".into()),
                elapsed: Duration::ZERO,
            })
            .unwrap();
        assert!(h.poll().is_none());
    }

    #[test]
    fn invalid_scenario_reports_the_analysis_error() {
        let mut h = SolverHandle::spawn(no_wake());
        let mut s = default_scenario();
        s.time.samples = 1;
        h.submit(s);
        let r = h.wait(Duration::from_secs(20)).unwrap();
        match r.outcome {
            Outcome::Failed(m) => assert!(m.contains("samples"), "{m}"),
            other => panic!("expected an error, got {other:?}"),
        }
    }

    #[test]
    fn a_panic_is_reported_and_the_thread_restarts() {
        let wakes = Arc::new(AtomicUsize::new(0));
        let w = wakes.clone();
        let solve: Arc<SolveFn> = Arc::new(|s: &Scenario| {
            if s.name == "boom" {
                panic!("solver exploded");
            }
            Ok(Solution::default())
        });
        let mut h = SolverHandle::with_solver(
            solve,
            Arc::new(move || {
                w.fetch_add(1, Ordering::SeqCst);
            }),
        );
        let mut s = default_scenario();
        s.name = "boom".into();
        h.submit(s);
        let r = h.wait(Duration::from_secs(10)).unwrap();
        match r.outcome {
            Outcome::Panicked(m) => assert!(m.contains("solver exploded"), "{m}"),
            other => panic!("expected a panic report, got {other:?}"),
        }
        assert_eq!(h.restarts, 1);
        // The new thread serves the next request.
        h.submit(default_scenario());
        let r = h.wait(Duration::from_secs(10)).unwrap();
        assert!(matches!(r.outcome, Outcome::Solved(_)));
        assert!(wakes.load(Ordering::SeqCst) >= 2);
    }
}
