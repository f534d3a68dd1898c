//! Cancellation of runs in any thread: Ctrl-C and interpreter shutdown.
//!
//! Python handles signals in the main thread only, so a run executing in a worker thread
//! (`ThreadPoolExecutor`, `threading.Thread`) never saw Ctrl-C, and the interpreter could not
//! exit until the run ended (it joins non-daemon threads first). Two process-wide signals now
//! stop runs in every thread, each checked every few thousand steps (with the GIL held):
//!
//! * **Ctrl-C.** At import, and again when a run starts, the module puts a C-level SIGINT
//!   handler in front of Python's (Unix only; nothing is installed while SIGINT is ignored or
//!   at its default, or handled by a C handler other than Python's). It increments [`epoch`]
//!   and then calls Python's handler, so Python code and `signal.getsignal` see no difference:
//!   the main thread still gets `KeyboardInterrupt` (or runs the Python-level handler set with
//!   `signal.signal`). A run notes the epoch when it starts and stops when it has changed.
//!   `signal.signal` puts Python's C handler back; the next run chains in front of it again.
//! * **Exit after Ctrl-C.** Once Ctrl-C was pressed (or [`request`] called), a run in a thread
//!   other than the main one also stops while the interpreter shuts down
//!   (`threading._shutdown` has begun), even one that started after the Ctrl-C, such as a task
//!   still queued in a `ThreadPoolExecutor`, which the exiting interpreter would otherwise wait
//!   for. Without a Ctrl-C, an exiting interpreter waits for runs in non-daemon threads as
//!   Python always does (a script may end while its threads finish their work).
//!
//! [`request`] (Python: `stratotrack._core.cancel_runs()`) stops every run in progress the same
//! way, from any thread.

use std::sync::atomic::{AtomicU64, Ordering};

use pyo3::prelude::*;

static EPOCH: AtomicU64 = AtomicU64::new(0);

/// Number of cancellation requests so far (Ctrl-C presses and [`request`] calls).
pub fn epoch() -> u64 {
    EPOCH.load(Ordering::SeqCst)
}

/// Ask every run in progress, in every thread, to stop (they end with `KeyboardInterrupt`).
pub fn request() {
    EPOCH.fetch_add(1, Ordering::SeqCst);
}

/// Whether the interpreter's shutdown (`threading._shutdown`) has begun.
fn shutting_down(py: Python<'_>) -> bool {
    py.import("threading")
        .and_then(|m| m.getattr("_SHUTTING_DOWN"))
        .and_then(|v| v.is_truthy())
        .unwrap_or(false)
}

/// Whether the calling thread is Python's main thread.
fn in_main_thread(py: Python<'_>) -> bool {
    let check = || -> PyResult<bool> {
        let threading = py.import("threading")?;
        let main = threading.getattr("main_thread")?.call0()?;
        let current = threading.getattr("current_thread")?.call0()?;
        Ok(main.is(&current))
    };
    check().unwrap_or(true)
}

/// What a run notes when it starts, to tell later whether it must stop.
#[derive(Debug, Clone, Copy)]
pub struct Token {
    epoch: u64,
    main_thread: bool,
}

impl Token {
    /// Take the token at the start of a run (with the GIL).
    pub fn new(py: Python<'_>) -> Self {
        install_sigint_handler();
        Token {
            epoch: epoch(),
            main_thread: in_main_thread(py),
        }
    }

    /// Whether the run must stop: a cancellation (Ctrl-C, [`request`]) since the token was
    /// taken, or, in a thread other than the main one, an interpreter exiting after one.
    pub fn cancelled(&self, py: Python<'_>) -> bool {
        let now = epoch();
        now != self.epoch || (!self.main_thread && now > 0 && shutting_down(py))
    }
}

/// Chain the SIGINT handler in front of Python's, unless it is there already; see the module
/// documentation.
pub fn install_sigint_handler() {
    #[cfg(unix)]
    sigint::install();
}

#[cfg(unix)]
mod sigint {
    use std::sync::OnceLock;

    use libc::{c_int, c_void, sigaction, siginfo_t, SA_SIGINFO, SIGINT, SIG_DFL, SIG_IGN};

    /// Python's handler, as found at the first installation; called after counting the signal.
    static PYTHON: OnceLock<sigaction> = OnceLock::new();

    extern "C" fn on_sigint(sig: c_int, info: *mut siginfo_t, ctx: *mut c_void) {
        // Async-signal-safe: an atomic increment, a lock-free read, a call.
        super::request();
        let Some(prev) = PYTHON.get() else { return };
        let h = prev.sa_sigaction;
        if prev.sa_flags & SA_SIGINFO != 0 {
            // SAFETY: with SA_SIGINFO the kernel would have called `h` with this signature.
            let f: extern "C" fn(c_int, *mut siginfo_t, *mut c_void) =
                unsafe { std::mem::transmute(h) };
            f(sig, info, ctx);
        } else if h != SIG_DFL && h != SIG_IGN {
            // SAFETY: without SA_SIGINFO a handler (other than DFL/IGN) takes the signal only.
            let f: extern "C" fn(c_int) = unsafe { std::mem::transmute(h) };
            f(sig);
        }
    }

    pub fn install() {
        let ours = on_sigint as *const () as usize;
        // SAFETY: plain sigaction calls on zero-initialised structs (valid for the C type).
        unsafe {
            let mut cur: sigaction = std::mem::zeroed();
            if libc::sigaction(SIGINT, std::ptr::null(), &mut cur) != 0 {
                return;
            }
            let h = cur.sa_sigaction;
            if h == ours || h == SIG_DFL || h == SIG_IGN {
                return; // in place; or Ctrl-C kills the process / is ignored on purpose
            }
            let python = PYTHON.get_or_init(|| cur);
            if python.sa_sigaction != h {
                return; // a C handler that is not Python's: leave it alone
            }
            let mut new: sigaction = std::mem::zeroed();
            new.sa_sigaction = ours;
            new.sa_flags = python.sa_flags | SA_SIGINFO;
            new.sa_mask = python.sa_mask;
            libc::sigaction(SIGINT, &new, std::ptr::null_mut());
        }
    }
}
