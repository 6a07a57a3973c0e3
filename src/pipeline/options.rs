//! What a run is asked to do: the study, the folder, the backend and the threads.

use crate::error::{Error, Result};
use crate::solve::Precision;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    Cpu,
    Gpu,
    Auto,
}

pub struct RunOptions {
    pub scenario: Option<String>,
    pub out: Option<PathBuf>,
    pub overwrite: bool,
    pub backend: Backend,
    /// A software or specific adapter, by (part of) its name, e.g. `llvmpipe`.
    pub adapter: Option<String>,
    /// None: f64 on the CPU, f32 on a GPU.
    pub precision: Option<Precision>,
    pub threads: Option<usize>,
    pub cases: Option<String>,
    pub series: Option<String>,
    pub overrides: Vec<(String, String)>,
    pub quiet: bool,
    /// Off a terminal, a progress line at most this often (seconds; 0: at every update); None:
    /// no lines. On a terminal the bar shows progress instead.
    pub progress_every_s: Option<f64>,
    pub command: Vec<String>,
    pub results_root: PathBuf,
    /// Run the I-th (1-based) of N parts of the case matrix, into `part=I/` of the run folder.
    pub shard: Option<(u32, u32)>,
    /// `out` is a run to resume: its committed batches are kept and the rest computed.
    pub resume: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            scenario: None,
            out: None,
            overwrite: false,
            backend: Backend::Auto,
            adapter: None,
            precision: None,
            threads: None,
            cases: None,
            series: None,
            overrides: vec![],
            quiet: true,
            progress_every_s: None,
            command: vec![],
            results_root: PathBuf::from("results"),
            shard: None,
            resume: false,
        }
    }
}

/// More threads than this per core only add switching, and a slip like `--threads 100000`
/// would start that many (tens of GB of stacks): refused.
const MAX_THREADS_PER_CORE: usize = 4;

/// The worker threads of a run or a check (all cores unless told) and their count.
pub(super) fn worker_pool(threads: Option<usize>) -> Result<(rayon::ThreadPool, usize)> {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let threads = threads.unwrap_or(cores);
    let most = MAX_THREADS_PER_CORE * cores;
    if threads == 0 || threads > most {
        return Err(Error::Usage(format!(
            "--threads {threads}: this machine has {cores} cores; give 1 to {most} (more threads than cores only add switching)"
        )));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Backend(format!("cannot start {threads} worker threads: {e}")))?;
    Ok((pool, threads))
}
