//! SIGINT, SIGTERM and SIGHUP (Ctrl-C, a scheduler's stop or requeue, a closed terminal) end a
//! run within seconds, in a state it resumes from: the handler only records the signal; the
//! loops that enumerate a study's cases test it every [`CHECK_EVERY`] cases, the kernels at
//! every chunk (a batch in flight is abandoned, its lanes computed again on resume), and the
//! batch loop before each batch. The run then merges what it committed and writes its manifest
//! as interrupted, with the command that resumes it. A second signal takes the default action
//! (the handler restores it), so an impatient user still stops the process at once.

use std::sync::atomic::{AtomicI32, Ordering};

static CAUGHT: AtomicI32 = AtomicI32::new(0);

pub const SIGHUP: i32 = 1;
pub const SIGINT: i32 = 2;
pub const SIGTERM: i32 = 15;

#[cfg(unix)]
extern "C" {
    fn signal(signum: i32, handler: usize) -> usize;
}

#[cfg(unix)]
extern "C" fn on_signal(sig: i32) {
    CAUGHT.store(sig, Ordering::SeqCst);
    // SAFETY: signal(2) is async-signal-safe; the next such signal ends the process.
    unsafe {
        signal(sig, 0);
    }
}

/// Records SIGINT, SIGTERM and SIGHUP from now on, for [`caught`].
pub fn install() {
    #[cfg(unix)]
    for sig in [SIGHUP, SIGINT, SIGTERM] {
        // SAFETY: installs a handler that only stores to an atomic and calls signal(2).
        unsafe {
            signal(sig, on_signal as extern "C" fn(i32) as usize);
        }
    }
}

/// The signal that asked the run to stop, if one did.
pub fn caught() -> Option<i32> {
    match CAUGHT.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

pub use crate::error::signal_name as name;

/// Cases a loop over a study's cases handles between two tests of [`caught`]: 10^7 cases are
/// walked in seconds, so a test every 2^16 is well within a second.
pub const CHECK_EVERY: usize = 1 << 16;

/// `Error::Interrupted` once a signal asked the run to stop.
pub fn check() -> crate::error::Result<()> {
    match caught() {
        Some(sig) => Err(crate::error::Error::Interrupted(sig)),
        None => Ok(()),
    }
}
