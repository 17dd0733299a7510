//! SIGINT and SIGTERM (Ctrl-C, `timeout`, a Slurm time limit) ask a training to stop: it
//! finishes its vector step, writes a resumable checkpoint and exits 130 or 143 (128 + the
//! signal). A second signal while that checkpoint is written exits at once; the previous
//! checkpoint stays valid because every checkpoint write is atomic.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result};
use signal_hook::consts::{SIGINT, SIGTERM};

/// The stop flag and the signal that set it.
pub struct StopSignals {
    stop: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

impl StopSignals {
    /// Installs the handlers (process-wide; call once).
    pub fn install() -> Result<Self> {
        let stop = Arc::new(AtomicBool::new(false));
        let signal = Arc::new(AtomicUsize::new(0));
        for sig in [SIGINT, SIGTERM] {
            // registration order matters: the shutdown check must see the flag before this
            // signal sets it
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, stop.clone())
                .and_then(|_| signal_hook::flag::register_usize(sig, signal.clone(), sig as usize))
                .and_then(|_| signal_hook::flag::register(sig, stop.clone()))
                .context("installing the SIGINT/SIGTERM handlers")?;
        }
        Ok(StopSignals { stop, signal })
    }

    /// The flag the trainer polls.
    pub fn flag(&self) -> Arc<AtomicBool> {
        self.stop.clone()
    }

    /// The signal seen (name, exit code 128 + number); SIGINT if none was.
    pub fn seen(&self) -> (&'static str, u8) {
        match self.signal.load(Ordering::SeqCst) as i32 {
            SIGTERM => ("SIGTERM", 143),
            _ => ("SIGINT", 130),
        }
    }
}
