//! manifest.json: what ran, with what, how long, and what came out; written and read here
//! alone, through one struct, so that the run, `--resume`, `aggregate` and the report agree on it.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub struct CaseCounts {
    pub total: usize,
    pub ok: usize,
    pub diverged: usize,
    pub failed: usize,
    /// Solved to the end, but outside a physical bound: marked in cases.parquet, left out of the
    /// lifetime.
    #[serde(default)]
    pub nonphysical: usize,
}

impl CaseCounts {
    /// Cases with a result of any kind.
    pub fn done(&self) -> usize {
        self.ok + self.diverged + self.failed + self.nonphysical
    }

    /// Counts a case by its status in the cases table (`ok`, `diverged at ...`, `failed: ...`,
    /// `nonphysical at ...`); false for a status no run writes.
    pub fn count_status(&mut self, status: &str) -> bool {
        let slot = if status == "ok" {
            &mut self.ok
        } else if status.starts_with("diverged") {
            &mut self.diverged
        } else if status.starts_with("failed") {
            &mut self.failed
        } else if status.starts_with("nonphysical") {
            &mut self.nonphysical
        } else {
            return false;
        };
        *slot += 1;
        true
    }

    /// Cases that are not `ok`: a run with any ends with a non-zero exit status.
    pub fn not_ok(&self) -> usize {
        self.diverged + self.failed + self.nonphysical
    }
}

/// The file's keys in the order they are written. Read back, a key the file lacks takes its
/// default (an older drivelanes, or a field added since).
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct Manifest {
    pub tool: String,
    pub version: String,
    pub study: String,
    pub scenario: String,
    pub scenario_sha256: String,
    /// SHA-256 of the run's case ids and series flags: `--resume` checks it is the same run.
    pub selection_sha256: String,
    pub overrides: Vec<String>,
    pub command: Vec<String>,
    /// `cpu`, `gpu`, or `gpu, then cpu` when a GPU failure moved the rest of a run to the CPU.
    pub backend: String,
    /// The GPU adapter the run opened, if any. Written only: the record belongs to the GPU
    /// backend, and what reads a manifest back does not need it.
    #[serde(skip_deserializing)]
    pub adapter: Option<crate::solve::gpu::AdapterRecord>,
    /// What the run said about its backend: the choice made, and any fallback.
    pub notices: Vec<String>,
    pub precision: String,
    /// This run is part `index` (1-based) of `count` of its study's cases.
    pub shard: Option<Shard>,
    pub threads: usize,
    pub cases: CaseCounts,
    pub status: String,
    pub started_utc: String,
    pub finished_utc: String,
    pub wall_s: f64,
    /// Of which the host spent this on excitation: wind synthesis, operating points, static
    /// deflections (single-threaded, before each batch's lanes run).
    pub excitation_wall_s: f64,
    pub lane_steps: u64,
    /// Lane steps per second of this process (a resumed run's own share).
    pub lane_steps_per_s: f64,
    /// Peak resident memory of the process (Linux VmHWM), bytes.
    pub peak_memory_bytes: Option<u64>,
    pub time_step_s: f64,
    pub steps_per_case: u64,
    /// With `matrix.target_ci_pct`: how the seeds grew and why they stopped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_ci: Option<TargetCi>,
    pub files: Vec<String>,
}

/// How a run with a confidence target ended.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TargetCi {
    /// The target width of every headline change's paired 95 % interval, percentage points.
    pub target_pct: f64,
    pub max_seeds: u64,
    /// Seeds the run computed.
    pub seeds: u64,
    /// `target reached` or `maximum seeds reached`.
    pub stopped: String,
    /// The widest headline interval at the end, percentage points, and its line.
    pub widest_pct: Option<f64>,
    pub widest: Option<String>,
}

impl TargetCi {
    /// The one line a run says about it.
    pub fn notice(&self) -> String {
        format!(
            "target_ci_pct {}: {} after {} of at most {} seeds (widest headline interval {})",
            self.target_pct,
            self.stopped,
            self.seeds,
            self.max_seeds,
            match (self.widest_pct, &self.widest) {
                (Some(w), Some(line)) => format!("{w:.3} points, {line}"),
                _ => "none yet".into(),
            }
        )
    }
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

/// The manifest's file name in a run folder (or a part's `_part=I/`): its leading underscore
/// keeps dataset readers off it.
pub const FILE: &str = "_manifest.json";

/// Writes the manifest through a temporary file and a rename, so that it is whole or absent.
pub fn write(dir: &Path, m: &Manifest) -> Result<()> {
    let tmp = dir.join(format!("{FILE}.partial"));
    let text = serde_json::to_string_pretty(m).map_err(|e| Error::output(&tmp, e))?;
    std::fs::write(&tmp, text + "\n").map_err(|e| Error::output(&tmp, e))?;
    std::fs::rename(&tmp, dir.join(FILE)).map_err(|e| Error::output(dir.join(FILE), e))
}

/// [`write`], or where its temporary file cannot be written (a full disk), the manifest
/// overwritten in place: a stopped run's manifest must say that it stopped and how to resume,
/// and overwriting needs no more space than the manifest it replaces.
pub fn write_even_when_full(dir: &Path, m: &Manifest) -> Result<()> {
    use std::io::Write as _;
    let Err(first) = write(dir, m) else {
        return Ok(());
    };
    let _ = std::fs::remove_file(dir.join(format!("{FILE}.partial")));
    let path = dir.join(FILE);
    let text = serde_json::to_string_pretty(m).map_err(|e| Error::output(&path, e))? + "\n";
    // The old text fits where it is: put back if the new one does not, so that the manifest is
    // never left half written.
    let old = std::fs::read(&path).map_err(|e| Error::output(&path, format!("{first}; {e}")))?;
    let write = |bytes: &[u8]| -> std::io::Result<()> {
        let mut f = std::fs::OpenOptions::new().write(true).open(&path)?;
        f.write_all(bytes)?;
        f.set_len(bytes.len() as u64)?;
        f.sync_all()
    };
    write(text.as_bytes()).map_err(|e| {
        let restored = match write(&old) {
            Ok(()) => "the previous manifest is kept",
            Err(_) => "the previous manifest could not be put back",
        };
        Error::output(&path, format!("{first}; in place: {e}; {restored}"))
    })
}

/// The manifest of run folder `dir`: None when it has none, an error naming the file when it
/// is not a manifest.
pub fn read(dir: &Path) -> std::result::Result<Option<Manifest>, String> {
    let path = dir.join(FILE);
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(None);
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_manifest_reads_back_as_written() {
        let dir = std::env::temp_dir().join(format!("drivelanes-manifest-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let m = Manifest {
            study: "s".into(),
            status: "complete".into(),
            shard: Some(Shard { index: 2, count: 3 }),
            files: vec!["cases/data.parquet".into()],
            ..Default::default()
        };
        write(&dir, &m).unwrap();
        let back = read(&dir).unwrap().expect("a manifest");
        assert_eq!(
            serde_json::to_string_pretty(&back).unwrap(),
            serde_json::to_string_pretty(&m).unwrap()
        );
        assert!(read(&dir.join("nothing")).unwrap().is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
