//! SIGINT and SIGTERM during `pa-graph run`: the first one asks the run to stop at the next
//! tick boundary (so the recording is finalised), a second one ends the process at once.
//!
//! Built on `signal-hook`'s flags: the handlers only store to atomics (async-signal-safe), the
//! run loop polls [`Interrupt::received`] between batches of ticks.

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::flag;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// The termination signals `run` finalises its recording on.
const SIGNALS: [i32; 2] = [SIGINT, SIGTERM];

/// Which termination signal arrived, if any.
pub struct Interrupt {
    signal: Arc<AtomicUsize>,
}

impl Interrupt {
    /// Installs the handlers. A second signal exits with 128 + its number without waiting.
    /// If a handler cannot be installed the run goes on without (the error is returned).
    pub fn install() -> Result<Self, std::io::Error> {
        let signal = Arc::new(AtomicUsize::new(0));
        let armed = Arc::new(AtomicBool::new(false));
        for sig in SIGNALS {
            // Order matters: the shutdown checks `armed` before the first signal sets it.
            flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&armed))?;
            flag::register(sig, Arc::clone(&armed))?;
            flag::register_usize(sig, Arc::clone(&signal), sig as usize)?;
        }
        Ok(Self { signal })
    }

    /// The signal received so far (SIGINT = 2, SIGTERM = 15), if any.
    pub fn received(&self) -> Option<i32> {
        match self.signal.load(Ordering::Relaxed) {
            0 => None,
            s => Some(s as i32),
        }
    }
}

/// The signal's name, for messages.
pub fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT (Ctrl-C)",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}
