//! Test hooks that inject faults into a run (a lost GPU, a SIGKILL at a chosen point), so that
//! tests can see every kind of interruption resumed. They read environment variables, so they
//! are compiled only with the `fault-injection` feature (on for the crate's own tests, see
//! Cargo.toml); without it each hook is a no-op and a release binary holds none of them.

/// Test hook: `DRIVELANES_FAULT_GPU_LOST_AT_BATCH=N` destroys the device before the N-th GPU
/// batch (1-based), so that tests see a real device loss end the GPU part of a run.
#[cfg(feature = "fault-injection")]
pub(super) fn injected_gpu_loss(batch: usize) -> bool {
    std::env::var("DRIVELANES_FAULT_GPU_LOST_AT_BATCH")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        == Some(batch)
}

#[cfg(not(feature = "fault-injection"))]
pub(super) fn injected_gpu_loss(_batch: usize) -> bool {
    false
}

/// Test hook: `DRIVELANES_FAULT_ENOSPC=POINT` fails a write with ENOSPC, as a full disk does,
/// where a file system cannot be filled: `write:N` (batch N's tables), `merge` (the run's
/// tables from the batches).
#[cfg(feature = "fault-injection")]
pub(super) fn injected_write_error(point: &str) -> Option<std::io::Error> {
    (std::env::var("DRIVELANES_FAULT_ENOSPC").ok().as_deref() == Some(point))
        .then(|| std::io::Error::from_raw_os_error(28))
}

#[cfg(not(feature = "fault-injection"))]
pub(super) fn injected_write_error(_point: &str) -> Option<std::io::Error> {
    None
}

/// Test hook: `DRIVELANES_FAULT_KILL=POINT` kills the process with SIGKILL at that point (no
/// destructor, no flush: what a scheduler's kill or a power cut leaves), so that tests can
/// resume from every kind of interruption. Points: `folder` (the run folder locked, before the
/// first manifest), `start` (after the first manifest),
/// `write:N` (batch N's first table written, the rest not), `finalize` (the run's first table
/// merged, the others not); `steps:N` in `Progress` (N lane steps solved, mid-batch).
#[cfg(feature = "fault-injection")]
pub(super) fn kill_point(point: &str) {
    if std::env::var("DRIVELANES_FAULT_KILL").ok().as_deref() == Some(point) {
        sigkill_self();
    }
}

#[cfg(not(feature = "fault-injection"))]
pub(super) fn kill_point(_point: &str) {}

/// Test hook `DRIVELANES_FAULT_KILL=steps:N`: the lane steps after which `kill_after_steps`
/// kills the process.
#[cfg(feature = "fault-injection")]
pub(super) fn kill_at_steps() -> Option<u64> {
    std::env::var("DRIVELANES_FAULT_KILL")
        .ok()
        .and_then(|v| v.strip_prefix("steps:").and_then(|n| n.parse().ok()))
}

#[cfg(not(feature = "fault-injection"))]
pub(super) fn kill_at_steps() -> Option<u64> {
    None
}

/// SIGKILL once `done` lane steps reach `kill_at` (from `kill_at_steps`).
pub(super) fn kill_after_steps(kill_at: Option<u64>, done: u64) {
    #[cfg(feature = "fault-injection")]
    if kill_at.is_some_and(|n| done >= n) {
        sigkill_self();
    }
    #[cfg(not(feature = "fault-injection"))]
    let _ = (kill_at, done);
}

#[cfg(feature = "fault-injection")]
fn sigkill_self() -> ! {
    let _ = std::process::Command::new("kill")
        .args(["-KILL", &std::process::id().to_string()])
        .status();
    loop {
        std::thread::sleep(std::time::Duration::from_secs(1));
    }
}
