//! The run journal, what `--resume` reads: every batch's tables go to `.batches/NNNNNNNN.partial/`
//! (NNNNNNNN: the index of the batch's first case in the run's case list), and the folder is
//! renamed to `.batches/NNNNNNNN/` once its tables and `batch.json` are whole. A rename is atomic,
//! so a batch folder without `.partial` is complete, whatever killed the run and when; anything
//! with `.partial` in its name is a torn write and is removed before a resumed run goes on.
//! The run's tables are the batches' row groups spliced in batch order, and the journal is
//! removed once a run is complete.
//!
//! Every file of a committed batch is covered by a checksum written after it: the tables by
//! the SHA-256s in `batch.json`, and `batch.json` by `batch.sha256`, the last file written
//! before the rename. A batch whose files, record or marker do not agree (a flipped bit, an
//! edited or truncated record, a copied folder) is named and computed again, never merged.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub const JOURNAL_DIR: &str = ".batches";
/// What the journal is renamed to while a complete run removes it.
const REMOVING: &str = ".batches.removing";

/// Removes the journal of run state folder `dir`, and what a removal cut short left of one.
pub fn finish_removal(dir: &Path) -> Result<()> {
    for name in [JOURNAL_DIR, REMOVING] {
        let p = dir.join(name);
        if p.exists() {
            std::fs::remove_dir_all(&p).map_err(|e| Error::output(&p, e))?;
        }
    }
    Ok(())
}
const RECORD: &str = "batch.json";
/// The commit marker: the SHA-256 of `batch.json`'s bytes, written last.
const MARKER: &str = "batch.sha256";

/// What a batch computed, beside its tables.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BatchRecord {
    /// Index of the batch's first case in the run's case list.
    pub first: usize,
    /// Its case ids, in the order of its rows.
    pub cases: Vec<String>,
    pub ok: usize,
    pub diverged: usize,
    pub failed: usize,
    /// Solved to the end, but outside a physical bound (scenario::GuardSection).
    #[serde(default)]
    pub nonphysical: usize,
    /// `cpu` or `gpu`.
    pub backend: String,
    pub excitation_wall_s: f64,
    /// The tables the batch wrote (`series` only where it has series cases).
    pub tables: Vec<String>,
    /// Per solved case: variant, design, and the HSS mesh force's mean and standard deviation,
    /// N, for the closing summary.
    pub hss_force_n: Vec<(String, String, f64, f64)>,
    /// False when an OpenFAST series file of the batch failed to write: its tables are in the
    /// stopped run's results, and a resumed run computes the batch again.
    pub series_files_written: bool,
    /// Each table file of the batch folder with the SHA-256 of its bytes as committed: a
    /// resumed run merges a batch only where every file still has it.
    #[serde(default)]
    pub sha256: Vec<(String, String)>,
    /// The run the batch belongs to: its scenario's and selection's SHA-256 and its precision,
    /// so that a batch of another run (a folder copied in, a journal whose manifest was lost)
    /// is never merged into this one.
    #[serde(default)]
    pub scenario_sha256: String,
    #[serde(default)]
    pub selection_sha256: String,
    #[serde(default)]
    pub precision: String,
}

impl BatchRecord {
    /// The record's case counts.
    pub fn counts(&self) -> crate::output::manifest::CaseCounts {
        crate::output::manifest::CaseCounts {
            total: self.cases.len(),
            ok: self.ok,
            diverged: self.diverged,
            failed: self.failed,
            nonphysical: self.nonphysical,
        }
    }

    /// Why the record cannot be what a batch committed, if it cannot: its counts against its
    /// cases, and a checksum for every table it lists.
    fn inconsistency(&self) -> Option<String> {
        let counted = self.ok + self.diverged + self.failed + self.nonphysical;
        if self.cases.is_empty() || counted != self.cases.len() {
            return Some(format!(
                "its record counts {counted} cases ({} ok, {} diverged, {} failed, {} nonphysical) for {} case ids",
                self.ok,
                self.diverged,
                self.failed,
                self.nonphysical,
                self.cases.len()
            ));
        }
        if self.hss_force_n.len() != self.ok {
            return Some(format!(
                "its record has {} HSS summaries for {} ok cases",
                self.hss_force_n.len(),
                self.ok
            ));
        }
        let always = crate::output::batch::BATCH_TABLES
            .iter()
            .filter(|t| t.presence == crate::output::batch::Presence::Always);
        for t in always {
            if !self.tables.iter().any(|n| n == t.name) {
                return Some(format!("its record lists no {} table", t.name));
            }
        }
        for t in &self.tables {
            let file = format!("{t}.parquet");
            if !self.sha256.iter().any(|(name, _)| *name == file) {
                return Some(format!("its record lists {file} without a checksum"));
            }
        }
        if self.sha256.len() != self.tables.len() {
            return Some(format!(
                "its record has {} checksums for {} tables",
                self.sha256.len(),
                self.tables.len()
            ));
        }
        None
    }
}

/// The SHA-256 of a file's bytes, hex.
pub fn file_sha256(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::output(path, e))?;
    Ok(sha256_hex(&bytes))
}

fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Why a committed batch's files are not what it committed, if they are not.
pub fn damaged(dir: &Path, rec: &BatchRecord) -> Option<String> {
    for (name, want) in &rec.sha256 {
        let p = dir.join(name);
        match file_sha256(&p) {
            Err(_) => return Some(format!("{name} is missing or unreadable")),
            Ok(got) if got != *want => {
                return Some(format!(
                    "{name} does not match the checksum it was committed with"
                ))
            }
            Ok(_) => {}
        }
    }
    None
}

pub struct Journal {
    dir: PathBuf,
}

/// Removes every `*.partial` file or folder directly in `dir`: torn writes of a killed run.
pub fn remove_torn(dir: &Path) -> Result<usize> {
    let mut n = 0;
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(0);
    };
    for e in entries.filter_map(|e| e.ok()) {
        if e.file_name().to_string_lossy().ends_with(".partial") {
            let p = e.path();
            let r = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            r.map_err(|err| Error::output(&p, err))?;
            n += 1;
        }
    }
    Ok(n)
}

impl Journal {
    /// Opens (creating) the journal of run folder `run`, removing torn batches.
    pub fn open(run: &Path) -> Result<Journal> {
        let removing = run.join(REMOVING);
        if removing.exists() {
            std::fs::remove_dir_all(&removing).map_err(|e| Error::output(&removing, e))?;
        }
        let dir = run.join(JOURNAL_DIR);
        std::fs::create_dir_all(&dir).map_err(|e| Error::output(&dir, e))?;
        remove_torn(&dir)?;
        Ok(Journal { dir })
    }

    /// The journal of run state folder `run` as it is, for reading: nothing created or removed.
    pub fn existing(run: &Path) -> Journal {
        Journal {
            dir: run.join(JOURNAL_DIR),
        }
    }

    /// The complete batches with their records, in case order, each record read and checked
    /// as it is reached (a million cases' 3,907 records held at once took 150 MB): a record
    /// that is unreadable, does not match its commit marker, names another first case than its
    /// folder, or does not add up is the reason it cannot be merged.
    pub fn batches(
        &self,
    ) -> Result<impl Iterator<Item = (PathBuf, std::result::Result<BatchRecord, String>)>> {
        Ok(self.batch_dirs()?.into_iter().map(|(first, p)| {
            let rec = read_record(&p).and_then(|r| match first {
                Some(f) if f == r.first => Ok(r),
                Some(f) => Err(format!(
                    "its record is of the batch from case {} (a copied folder?), not {f}",
                    r.first
                )),
                None => Err("its folder's name is not a batch's".into()),
            });
            (p, rec)
        }))
    }

    /// The committed batches' folders, in case order, with the first case their name gives:
    /// anything else in the journal comes last, without one.
    fn batch_dirs(&self) -> Result<Vec<(Option<usize>, PathBuf)>> {
        let mut out = vec![];
        let entries = std::fs::read_dir(&self.dir).map_err(|e| Error::output(&self.dir, e))?;
        for e in entries.filter_map(|e| e.ok()) {
            let p = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            if !p.is_dir() || name.ends_with(".partial") {
                continue;
            }
            out.push((name.parse::<usize>().ok(), p));
        }
        out.sort_by_key(|(first, p)| (first.is_none(), *first, p.clone()));
        Ok(out)
    }

    /// The complete batches' folders and tables, in case order: what merging needs, without
    /// holding every batch's case list. A batch that does not check out is an error here: the
    /// run's resume removed every such batch before.
    pub fn batch_tables(&self) -> Result<Vec<(PathBuf, Vec<String>)>> {
        self.batches()?
            .map(|(p, r)| match r {
                Ok(r) => Ok((p, r.tables)),
                Err(why) => Err(Error::output(&p, format!("a damaged batch: {why}"))),
            })
            .collect()
    }

    /// A fresh folder for the batch starting at case `first`.
    pub fn begin(&self, first: usize) -> Result<PathBuf> {
        let p = self.dir.join(format!("{first:08}.partial"));
        if p.exists() {
            std::fs::remove_dir_all(&p).map_err(|e| Error::output(&p, e))?;
        }
        std::fs::create_dir_all(&p).map_err(|e| Error::output(&p, e))?;
        Ok(p)
    }

    /// Writes the batch's record and then its commit marker into its folder, and renames the
    /// folder complete.
    pub fn commit(&self, partial: &Path, record: &BatchRecord) -> Result<PathBuf> {
        let rec_path = partial.join(RECORD);
        let text = serde_json::to_string(record).map_err(|e| Error::output(&rec_path, e))?;
        std::fs::write(&rec_path, &text).map_err(|e| Error::output(&rec_path, e))?;
        let marker = partial.join(MARKER);
        std::fs::write(&marker, sha256_hex(text.as_bytes()) + "\n")
            .map_err(|e| Error::output(&marker, e))?;
        let done = self.dir.join(format!("{:08}", record.first));
        std::fs::rename(partial, &done).map_err(|e| Error::output(&done, e))?;
        Ok(done)
    }

    /// The first step of removing the journal of a complete run (its batches are in the run's
    /// tables): a rename out of the way, atomic, so that a kill during the removal leaves no
    /// journal that looks like batches to merge, only a `.batches.removing` that
    /// [`finish_removal`] (or the next open) clears.
    pub fn set_aside(self) -> Result<()> {
        let parent = self.dir.parent().unwrap_or(Path::new("."));
        let gone = parent.join(REMOVING);
        std::fs::rename(&self.dir, &gone).map_err(|e| Error::output(&self.dir, e))
    }
}

/// A committed batch's record, checked against its commit marker and for consistency; the
/// reason where it is not one.
fn read_record(batch: &Path) -> std::result::Result<BatchRecord, String> {
    let bytes = std::fs::read(batch.join(RECORD))
        .map_err(|e| format!("its record {RECORD} is missing or unreadable ({e})"))?;
    let marker = std::fs::read_to_string(batch.join(MARKER))
        .map_err(|e| format!("its commit marker {MARKER} is missing or unreadable ({e})"))?;
    if marker.trim() != sha256_hex(&bytes) {
        return Err(format!(
            "its record {RECORD} does not match the checksum it was committed with"
        ));
    }
    let rec: BatchRecord = serde_json::from_slice(&bytes)
        .map_err(|e| format!("its record {RECORD} is unreadable ({e})"))?;
    match rec.inconsistency() {
        Some(why) => Err(why),
        None => Ok(rec),
    }
}
