//! SIGINT, SIGTERM and SIGHUP stop a run cleanly: the stages stop, staging output is removed,
//! and the process exits with 128 + the signal number.
//!
//! Handlers are installed explicitly (as PID 1 in a container the default action of these
//! signals is to ignore them). A handler only raises flags; the simulation polls its cancel
//! flag, fails with `Error::Cancelled`, and the staging directories are dropped on the way out.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The flags the handlers raise.
#[derive(Debug, Clone)]
pub struct Signals {
    /// Raised by any of the handled signals: the run's cancel flag.
    pub cancel: Arc<AtomicBool>,
    interrupt: Arc<AtomicBool>,
    terminate: Arc<AtomicBool>,
    hangup: Arc<AtomicBool>,
}

impl Signals {
    pub fn install() -> std::io::Result<Signals> {
        let s = Signals {
            cancel: Arc::new(AtomicBool::new(false)),
            interrupt: Arc::new(AtomicBool::new(false)),
            terminate: Arc::new(AtomicBool::new(false)),
            hangup: Arc::new(AtomicBool::new(false)),
        };
        use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
        for (signal, flag) in [
            (SIGINT, &s.interrupt),
            (SIGTERM, &s.terminate),
            (SIGHUP, &s.hangup),
        ] {
            // A second signal while the first is being handled ends the process at once.
            signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, flag.clone())?;
            signal_hook::flag::register(signal, flag.clone())?;
            signal_hook::flag::register(signal, s.cancel.clone())?;
        }
        Ok(s)
    }

    /// The exit code for the signal that stopped the run, if one did.
    pub fn exit_code(&self) -> Option<u8> {
        if self.interrupt.load(Ordering::Relaxed) {
            Some(130)
        } else if self.terminate.load(Ordering::Relaxed) {
            Some(143)
        } else if self.hangup.load(Ordering::Relaxed) {
            Some(129)
        } else {
            None
        }
    }
}
