//! Cancellation of runs in any thread: Ctrl-C and interpreter shutdown.
//!
//! Python handles signals in the main thread only, so a run executing in a worker thread
//! (`ThreadPoolExecutor`, `threading.Thread`) never saw Ctrl-C, and the interpreter could not
//! exit until the run ended (it joins non-daemon threads first). Two process-wide signals now
//! stop runs in every thread, each checked every few thousand steps (with the GIL held):
//!
//! * **Ctrl-C.** At import the module puts a C-level SIGINT handler in front of the one Python
//!   installed (Unix only; nothing is installed when SIGINT is ignored or left at its default).
//!   It increments [`epoch`] and then calls Python's handler, so Python code and
//!   `signal.getsignal` see no difference: the main thread still gets `KeyboardInterrupt`. A run
//!   notes the epoch when it starts and stops when it has changed. A handler installed later
//!   with `signal.signal(SIGINT, ...)` replaces this one; then only the main thread's runs see
//!   Ctrl-C, as before.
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

/// Chain the SIGINT handler (once per process); see the module documentation.
pub fn install_sigint_handler() {
    #[cfg(unix)]
    sigint::install();
}

#[cfg(unix)]
mod sigint {
    use std::sync::{Once, OnceLock};

    use libc::{c_int, c_void, sigaction, siginfo_t, SA_SIGINFO, SIGINT, SIG_DFL, SIG_IGN};

    /// The handler found at installation (Python's), called after counting the signal.
    static PREVIOUS: OnceLock<sigaction> = OnceLock::new();
    static INSTALL: Once = Once::new();

    extern "C" fn on_sigint(sig: c_int, info: *mut siginfo_t, ctx: *mut c_void) {
        // Async-signal-safe: an atomic increment, a lock-free read, a call.
        super::request();
        let Some(prev) = PREVIOUS.get() else { return };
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
        INSTALL.call_once(|| {
            // SAFETY: plain sigaction calls on zero-initialised structs (valid for the C type).
            unsafe {
                let mut old: sigaction = std::mem::zeroed();
                if libc::sigaction(SIGINT, std::ptr::null(), &mut old) != 0 {
                    return;
                }
                if old.sa_sigaction == SIG_DFL || old.sa_sigaction == SIG_IGN {
                    return; // Ctrl-C kills the process, or is ignored on purpose: keep that
                }
                if PREVIOUS.set(old).is_err() {
                    return;
                }
                let mut new: sigaction = std::mem::zeroed();
                new.sa_sigaction = on_sigint as *const () as usize;
                new.sa_flags = old.sa_flags | SA_SIGINFO;
                new.sa_mask = old.sa_mask;
                libc::sigaction(SIGINT, &new, std::ptr::null_mut());
            }
        });
    }
}
