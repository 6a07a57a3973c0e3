//! The run folder: where a run writes, whether `--resume` may continue what is there, and the
//! journal of batches, each written whole and committed, then merged into the run's tables.

use super::inject::{injected_write_error, kill_point};
use super::options::RunOptions;
use super::prepare::Prepared;
use crate::error::{Error, Result};
use crate::fatigue::lifetime::LifetimeTables;
use crate::output::batch::{run_tables, BatchRows, Metadata, Presence, BATCH_TABLES};
use crate::output::journal::{self, BatchRecord, Journal};
use crate::output::layout::{self, RunFolder};
use crate::output::lock::RunLock;
use crate::output::manifest;
use crate::output::openfast::OPENFAST_DIR;
use crate::output::{tables, utc_now, TableWriter};
use std::path::{Path, PathBuf};

/// Whether `dir` exists and holds anything.
fn non_empty(dir: &Path) -> Result<bool> {
    if !dir.exists() {
        return Ok(false);
    }
    Ok(std::fs::read_dir(dir)
        .map_err(|e| Error::output(dir, e))?
        .next()
        .is_some())
}

pub(super) fn output_dir(opts: &RunOptions, study: &str, hash: &str) -> Result<RunFolder> {
    if let Some((i, n)) = opts.shard {
        // Every part of a run writes into the same run folder: its rows as `part=I` inside each
        // table's folder, beside the others', which hive-partitioned readers then see as one
        // table.
        let root = match &opts.out {
            Some(dir) => dir.clone(),
            None => opts
                .results_root
                .join(study)
                .join(format!("sharded-{}-of-{n}", &hash[..hash.len().min(12)])),
        };
        let part = RunFolder::part(&root, i);
        // A manifest at the top is an unsharded run's, which a shard must not resume into.
        if opts.resume && root.join(manifest::FILE).exists() {
            return Err(Error::Usage(format!(
                "--resume {} --shard {i}/{n}: the folder holds an unsharded run (its {} is at the top); resume it without --shard",
                root.display(),
                manifest::FILE
            )));
        }
        if !opts.overwrite && !opts.resume && non_empty(&part.state_dir())? {
            return Err(Error::Usage(format!(
                "part {i} of {n} already has results in {}; pass --overwrite to replace them",
                part.describe()
            )));
        }
        return Ok(part);
    }
    if let (true, Some(dir)) = (opts.resume, &opts.out) {
        let parts = layout::parts(dir);
        if !parts.is_empty() {
            let names: Vec<String> = parts.iter().map(|i| format!("part {i}")).collect();
            return Err(Error::Usage(format!(
                "--resume {}: the folder holds a sharded run ({}); resume each part with its --shard I/N",
                dir.display(),
                names.join(", ")
            )));
        }
    }
    match &opts.out {
        Some(dir) => {
            if non_empty(dir)? && !opts.overwrite && !opts.resume {
                return Err(Error::Usage(format!("the output folder {} exists and is not empty; pass --overwrite to replace its results, or choose another --out", dir.display())));
            }
            Ok(RunFolder::whole(dir))
        }
        None => {
            let (stamp, _) = utc_now();
            let base = opts.results_root.join(study).join(&stamp);
            let mut dir = base.clone();
            let mut k = 2;
            while dir.exists() {
                dir = PathBuf::from(format!("{}-{k}", base.display()));
                k += 1;
            }
            Ok(RunFolder::whole(dir))
        }
    }
}

/// Creates the run folder's state folder and takes its lock; with it, a notice when the lock
/// was a dead run's. Taken before `--resume` reads the folder, so that what it finds cannot
/// change under it (a run completing between the read and the lock).
pub(super) fn lock_folder(out: &RunFolder) -> Result<(RunLock, Option<String>)> {
    let state = out.state_dir();
    std::fs::create_dir_all(&state).map_err(|e| Error::output(&state, e))?;
    RunLock::take(&state, &out.describe())
}

/// Under the folder's lock: clears a replaced run's results (only this part's, in a sharded
/// run) and removes the tables a killed run was writing when it died. The journal is opened
/// only once the first manifest is written ([`Journal::open`]), so that no stop leaves batches
/// without a manifest.
pub(super) fn clear_folder(out: &RunFolder, opts: &RunOptions) -> Result<()> {
    let state = out.state_dir();
    let tables: Vec<&str> = run_tables().chain([OPENFAST_DIR]).collect();
    if opts.overwrite && !opts.resume {
        for t in &tables {
            let _ = std::fs::remove_dir_all(out.table_dir(t));
        }
        if out.part_index().is_none() {
            // A whole run replaces a sharded one that was there, every part of it.
            for i in layout::parts(out.root()) {
                let _ = std::fs::remove_dir_all(RunFolder::part(out.root(), i).state_dir());
            }
        }
        let _ = std::fs::remove_file(state.join(manifest::FILE));
        let _ = std::fs::remove_dir_all(state.join(journal::JOURNAL_DIR));
    }
    for t in &tables {
        journal::remove_torn(&out.table_dir(t))?;
    }
    journal::remove_torn(&state)?;
    Ok(())
}

/// What every batch of this run carries: the scenario's SHA-256, that of the run's case list
/// and series selection, and the precision. A resumed run must be the same run.
pub(super) fn run_identity(prep: &Prepared, precision: crate::solve::Precision) -> RunIdentity {
    let m = prep.cases.matrix();
    RunIdentity {
        scenario_sha256: prep.study.hash.clone(),
        selection_sha256: prep.cases.digest(|i| prep.series.matches_index(m, i)),
        precision: precision.name().into(),
    }
}

/// Peak resident memory of this process (Linux VmHWM), bytes.
pub(super) fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// A SHA-256's first 12 hex digits, for messages that compare two.
pub(super) fn short(h: &str) -> &str {
    &h[..h.len().min(12)]
}

/// What `--resume` found in the run folder.
pub(super) enum Previous {
    /// Nothing there yet: the run starts from the beginning.
    Nothing,
    /// A run of this study that stopped: its committed batches are kept. With the cases its
    /// manifest counted and the files it listed, for a stop before they are counted again.
    Stopped(manifest::CaseCounts, Vec<String>),
    /// Batches of this run without a manifest (lost, or written by a drivelanes that wrote the
    /// journal first): they are checked and kept as a stopped run's.
    Adopted(usize),
    /// A run of this study that completed; nothing to do.
    Complete,
}

/// Checks that `run` holds a run of the same study, cases and precision.
pub(super) fn resumable(
    run: &RunFolder,
    prep: &Prepared,
    identity: &RunIdentity,
) -> Result<Previous> {
    let (selection, precision) = (&identity.selection_sha256, &identity.precision);
    let state = run.state_dir();
    let journal = state.join(journal::JOURNAL_DIR);
    let m = match manifest::read(&state) {
        Ok(Some(m)) => m,
        // Lost, or cut short by a full disk: the journal is what the run holds.
        Ok(None) | Err(_) if journal.exists() => return adopt(run, identity),
        Ok(None) => return Ok(Previous::Nothing),
        Err(e) => return Err(Error::Usage(format!("--resume: {e}"))),
    };
    if m.scenario_sha256 != prep.study.hash {
        return Err(Error::Usage(format!(
            "--resume: {} is a run of study `{}` (scenario sha256 {}), but this command gives `{}` (sha256 {}); resume with the same scenario file and --set options",
            run.describe(),
            m.study,
            short(&m.scenario_sha256),
            prep.study.base.study.name,
            short(&prep.study.hash)
        )));
    }
    if m.selection_sha256 != *selection {
        return Err(Error::Usage(format!(
            "--resume: {} ran another selection of cases or series (selection sha256 {} against {}); resume with the same --cases, --series and --shard",
            run.describe(),
            short(&m.selection_sha256),
            short(selection)
        )));
    }
    if m.precision != *precision {
        return Err(Error::Usage(format!(
            "--resume: {} ran in {}, this command in {precision}; pass --precision {} (and a backend that has it)",
            run.describe(),
            m.precision,
            m.precision
        )));
    }
    if m.status.starts_with("complete") {
        // The manifest is written complete before the journal goes: a run killed while it
        // removed its journal is complete (`run` removes the rest).
        return Ok(Previous::Complete);
    }
    Ok(Previous::Stopped(m.cases, m.files))
}

/// A journal without a manifest, adopted where every batch whose record can be read is of this
/// run (the rest are recomputed as damaged); refused where one is of another run, which a
/// resume must not remove.
fn adopt(run: &RunFolder, identity: &RunIdentity) -> Result<Previous> {
    let journal = Journal::existing(&run.state_dir());
    let mut n = 0;
    for (dir, rec) in journal.batches()? {
        if let Ok(rec) = rec {
            if let Err(why) = identity.owns(&rec) {
                return Err(Error::Usage(format!(
                    "--resume: {} has no {} and its batch {} is not of this run: {why}; resume with the study that wrote it, or run again with --overwrite",
                    run.describe(),
                    manifest::FILE,
                    dir.display()
                )));
            }
            n += 1;
        }
    }
    Ok(Previous::Adopted(n))
}

/// Writes one batch's tables into a fresh journal folder and commits it: every table of
/// `BATCH_TABLES` that is always written or has rows.
pub(super) fn write_batch(
    journal: &Journal,
    rec: &mut BatchRecord,
    rows: &mut BatchRows,
    meta: &[(String, String)],
    fatigue_meta: &[(String, String)],
    batch_number: usize,
) -> Result<()> {
    let dir = journal.begin(rec.first)?;
    let kill_after = format!("write:{batch_number}");
    let written = (|| {
        for t in BATCH_TABLES {
            if t.presence != Presence::Always && (t.is_empty)(rows) {
                continue;
            }
            let cols = (t.columns)(rows);
            let md = match t.metadata {
                Metadata::Run => meta,
                Metadata::Fatigue => fatigue_meta,
            };
            let path = dir.join(t.file_name());
            if let Some(e) = injected_write_error(&kill_after) {
                return Err(Error::output(&path, e));
            }
            let mut w = TableWriter::create(&path, t.name, t.schema, md)?;
            w.write(&cols)?;
            let file = w.finish()?;
            rec.sha256
                .push((t.file_name(), journal::file_sha256(&file)?));
            rec.tables.push(t.name.into());
            kill_point(&kill_after);
        }
        journal.commit(&dir, rec)
    })();
    if written.is_err() {
        // A batch that could not be written whole (a full disk, say) leaves nothing behind.
        let _ = std::fs::remove_dir_all(&dir);
    }
    written.map(|_| ())
}

/// Batches spliced into one file of a table: a writer holds each row group's metadata until
/// its footer is written (about 16 kB a batch measured), so a file of 1,000,000 cases' 3,907
/// batches would hold some 60 MB; a table of more batches continues in `data_00001.parquet`...
pub(super) const BATCHES_PER_FILE: usize = 256;

/// Removes a table folder's continuation files (`data_NNNNN.parquet`).
fn remove_continuations(dir: &std::path::Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for e in entries.filter_map(|e| e.ok()) {
        if crate::output::layout::is_continuation(&e.file_name().to_string_lossy()) {
            std::fs::remove_file(e.path()).map_err(|err| Error::output(&e.path(), err))?;
        }
    }
    Ok(())
}

/// The run's tables from its committed batches, spliced in case order, and the lifetime tables
/// when given; returns their files, relative to the run folder. A signal does not stop it: a
/// merge cut short would leave tables of two states, and the run acts on the signal once the
/// merge is whole.
pub(super) fn merge_batches(
    out: &RunFolder,
    journal: &Journal,
    any_series: bool,
    meta: &[(String, String)],
    fatigue_meta: &[(String, String)],
    lifetime: Option<&LifetimeTables>,
) -> Result<Vec<String>> {
    let batches = journal.batch_tables()?;
    let mut files = vec![];
    if let Some(l) = lifetime {
        files.extend(tables::write_lifetime(out, l, fatigue_meta)?);
    }
    for t in BATCH_TABLES {
        let written = || {
            batches
                .iter()
                .any(|(_, names)| names.iter().any(|n| n == t.name))
        };
        let present = match t.presence {
            Presence::Always => true,
            Presence::SeriesCases => any_series,
            Presence::SeriesRows => any_series && written(),
        };
        if !present {
            continue;
        }
        let md = match t.metadata {
            Metadata::Run => meta,
            Metadata::Fatigue => fatigue_meta,
        };
        // Continuation files of an earlier merge that a kill interrupted go first.
        remove_continuations(&out.table_dir(t.name))?;
        if let Some(e) = injected_write_error("merge") {
            return Err(Error::output(out.table_file(t.name, 0), e));
        }
        let mut n = 0;
        let mut w = TableWriter::create(&out.table_file(t.name, n), t.name, t.schema, md)?;
        let mut in_file = 0;
        for (dir, names) in &batches {
            if names.iter().any(|n| n == t.name) {
                if in_file == BATCHES_PER_FILE {
                    w.finish()?;
                    files.push(out.relative_file(t.name, n));
                    n += 1;
                    w = TableWriter::create(&out.table_file(t.name, n), t.name, t.schema, md)?;
                    in_file = 0;
                }
                w.append_file(&dir.join(t.file_name()))?;
                in_file += 1;
            }
        }
        w.finish()?;
        files.push(out.relative_file(t.name, n));
        kill_point("finalize");
    }
    Ok(files)
}

/// What a batch must carry to be one of this run's.
pub(super) struct RunIdentity {
    pub(super) scenario_sha256: String,
    pub(super) selection_sha256: String,
    pub(super) precision: String,
}

impl RunIdentity {
    /// Refuses a batch of another study, selection or precision.
    pub(super) fn owns(&self, rec: &BatchRecord) -> std::result::Result<(), String> {
        if rec.scenario_sha256 != self.scenario_sha256 {
            return Err(format!(
                "it is of another study (scenario sha256 {} against {})",
                short(&rec.scenario_sha256),
                short(&self.scenario_sha256)
            ));
        }
        if rec.selection_sha256 != self.selection_sha256 {
            return Err(format!(
                "it is of another selection of cases (selection sha256 {} against {})",
                short(&rec.selection_sha256),
                short(&self.selection_sha256)
            ));
        }
        if rec.precision != self.precision {
            return Err(format!(
                "it ran in {}, this run in {}",
                rec.precision, self.precision
            ));
        }
        Ok(())
    }
}
