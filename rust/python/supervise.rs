//! Servicing Python while Rust runs with the GIL released, for every kind of run (RK4 and the
//! adaptive integrator, single runs and batches): Ctrl-C (in any thread, through
//! [`super::cancel`]), `cancel_runs()` and the progress callback.
//!
//! * A single run calls [`RunHook::check`] from its step loop every few thousand steps.
//! * A batch runs on worker threads while [`run_supervised`] polls from the calling thread every
//!   20 ms; whatever stops it sets the batch's `cancel` flag, and [`raise_with_results`] raises
//!   with every result (finished runs complete, the others partial) on the exception's
//!   `results`.
//! * [`best_wall_time`] times repeated runs for the benchmark helpers.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyList;

use super::cancel::Token;
use super::errors::{internal, panic_text, to_pyerr};
use crate::error::SimError;

/// Ctrl-C and `cancel_runs()` (as `KeyboardInterrupt`), then `progress(done, n)` when `due`.
fn service(
    py: Python<'_>,
    token: &Token,
    progress: Option<&Py<PyAny>>,
    done: usize,
    n: usize,
    due: bool,
) -> PyResult<()> {
    py.check_signals()?;
    if token.cancelled(py) {
        return Err(PyKeyboardInterrupt::new_err("cancelled"));
    }
    match progress {
        Some(cb) if due => cb.call1(py, (done, n)).map(|_| ()),
        _ => Ok(()),
    }
}

/// The hook of one run: the cancellation token taken at its start, the progress callback
/// (about 100 calls per run) and the Python error that stopped it.
pub struct RunHook {
    token: Token,
    progress: Option<Py<PyAny>>,
    every: usize,
    next: usize,
    /// Why the run was stopped from Python, if it was.
    pub err: Option<PyErr>,
}

impl RunHook {
    /// For a run of `total` units (steps or samples); take it with the GIL, before detaching.
    pub fn new(py: Python<'_>, total: usize, progress: Option<Py<PyAny>>) -> Self {
        let every = (total / 100).max(1);
        RunHook {
            token: Token::new(py),
            progress,
            every,
            next: every,
            err: None,
        }
    }

    /// Service Python after `done` of `n` units (attaches to the interpreter); a stop becomes
    /// `SimError::Interrupted` at `t_s`, its Python error kept in [`RunHook::err`].
    pub fn check(&mut self, done: usize, n: usize, t_s: f64) -> Result<(), SimError> {
        let due = done >= self.next || done == n;
        if due {
            self.next = done + self.every;
        }
        Python::attach(|py| service(py, &self.token, self.progress.as_ref(), done, n, due)).map_err(
            |e| {
                self.err = Some(e);
                SimError::Interrupted { t_s }
            },
        )
    }
}

/// `threads` of a batch: `None` for every core, else 1..=1024.
pub fn threads_arg(py: Python<'_>, threads: Option<i64>) -> PyResult<Option<usize>> {
    match threads {
        None => Ok(None),
        Some(n) if (1..=1024).contains(&n) => Ok(Some(n as usize)),
        Some(n) => Err(to_pyerr(
            py,
            &SimError::config(
                "threads",
                n,
                "must be between 1 and 1024 (or None for all cores)",
            ),
        )),
    }
}

/// Run `work` (a batch of `total` runs, given a `cancel` flag to stop at and a counter of
/// finished runs to advance) on a worker thread with the GIL released, while this thread services
/// Ctrl-C, `cancel_runs()` and `progress(done, total)` every 20 ms; any of them sets `cancel`.
/// Returns what `work` returned (its error, or a panic, raised) and the Python error that
/// stopped it.
pub fn run_supervised<T: Send>(
    py: Python<'_>,
    total: usize,
    progress: Option<&Py<PyAny>>,
    work: impl FnOnce(&AtomicBool, &AtomicUsize) -> Result<T, SimError> + Send,
) -> PyResult<(T, Option<PyErr>)> {
    let (cancel, done) = (&AtomicBool::new(false), &AtomicUsize::new(0));
    let token = Token::new(py);
    let mut py_err: Option<PyErr> = None;
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(cancel, done)))
            });
            let mut reported = usize::MAX;
            loop {
                let finished = worker.is_finished();
                Python::attach(|py| {
                    if py_err.is_some() {
                        return;
                    }
                    let n = done.load(Ordering::Relaxed);
                    let due = n != reported;
                    reported = n;
                    if let Err(e) = service(py, &token, progress, n, total, due) {
                        py_err = Some(e);
                        cancel.store(true, Ordering::Relaxed);
                    }
                });
                if finished {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            worker.join().unwrap_or_else(Err)
        })
    });
    match outcome {
        Err(p) => Err(internal(py, &panic_text(p.as_ref()))),
        Ok(Err(e)) => Err(to_pyerr(py, &e)),
        Ok(Ok(r)) => Ok((r, py_err)),
    }
}

/// The shortest wall time (s) of `repeats` (1..=1000) calls of `run`, with the GIL released
/// (the benchmark helpers).
pub fn best_wall_time<R>(
    py: Python<'_>,
    repeats: i64,
    run: impl Fn() -> R + Send + Sync,
) -> PyResult<f64> {
    if !(1..=1000).contains(&repeats) {
        return Err(to_pyerr(
            py,
            &SimError::config("repeats", repeats, "must be between 1 and 1000"),
        ));
    }
    py.detach(|| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut best = f64::INFINITY;
            for _ in 0..repeats {
                let t0 = std::time::Instant::now();
                let r = run();
                best = best.min(t0.elapsed().as_secs_f64());
                // Dropped (the record freed) outside the timed part.
                std::hint::black_box(r);
            }
            best
        }))
    })
    .map_err(|p| internal(py, &panic_text(p.as_ref())))
}

/// How many runs of a batch were not interrupted (finished, or stopped by an error of their
/// own), from their errors.
pub fn not_interrupted<'a>(errors: impl Iterator<Item = &'a Option<SimError>>) -> usize {
    errors
        .filter(|e| !matches!(e, Some(SimError::Interrupted { .. })))
        .count()
}

/// The error that stopped a batch, with every result (`items`, in input order) on its
/// `results` attribute; a `KeyboardInterrupt` says how many of the `total` runs had finished.
pub fn raise_with_results<'py, T, U>(
    py: Python<'py>,
    e: PyErr,
    items: impl IntoIterator<Item = T, IntoIter = U>,
    finished: usize,
    total: usize,
) -> PyErr
where
    T: IntoPyObject<'py>,
    U: ExactSizeIterator<Item = T>,
{
    let e = if e.is_instance_of::<PyKeyboardInterrupt>(py) {
        PyKeyboardInterrupt::new_err(format!(
            "batch interrupted: {finished} of {total} runs had finished (their results are on .partial)"
        ))
    } else {
        e
    };
    // An exception type that refuses new attributes is raised without the results.
    if let Ok(list) = PyList::new(py, items) {
        let _ = e.value(py).setattr("results", list);
    }
    e
}
