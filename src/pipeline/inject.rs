//! Test hooks that inject faults into a run (a lost GPU, a SIGKILL at a chosen point), so that
//! tests can see every kind of interruption resumed.

/// Test hook: `DRIVELANES_FAULT_GPU_LOST_AT_BATCH=N` destroys the device before the N-th GPU
/// batch (1-based), so that tests see a real device loss end the GPU part of a run.
pub(super) fn injected_gpu_loss(batch: usize) -> bool {
    std::env::var("DRIVELANES_FAULT_GPU_LOST_AT_BATCH")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        == Some(batch)
}

/// Test hook: `DRIVELANES_FAULT_KILL=POINT` kills the process with SIGKILL at that point (no
/// destructor, no flush: what a scheduler's kill or a power cut leaves), so that tests can
/// resume from every kind of interruption. Points: `start` (after the first manifest),
/// `write:N` (batch N's first table written, the rest not), `finalize` (the run's first table
/// merged, the others not); `steps:N` in `Progress` (N lane steps solved, mid-batch).
pub(super) fn kill_point(point: &str) {
    if std::env::var("DRIVELANES_FAULT_KILL").ok().as_deref() == Some(point) {
        sigkill_self();
    }
}

pub(super) fn sigkill_self() -> ! {
    let _ = std::process::Command::new("kill")
        .args(["-KILL", &std::process::id().to_string()])
        .status();
    loop {
        std::thread::sleep(std::time::Duration::from_secs(1));
    }
}
