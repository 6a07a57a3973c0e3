//! The one place that drives a study: load and validate, assemble each variant, expand and
//! filter the cases, then batch by batch excite, solve, reduce and write.
//!
//! `run` is the order of the stages; each room below holds one concern of it:
//! - `prepare`: the study validated against its assembled models, the cases selected, the plan;
//! - `lanes`: a case as a lane (excitation, faults, initial state), the backend, the solving;
//! - `rows`: what a solved case adds to each table of its batch;
//! - `folder`: the run folder, `--resume`, and the journal of batches merged into the tables;
//! - `rounds` and `shadow`: the seed rounds of a confidence target, the f32 shadow check;
//! - `summary` and `check`: the closing table, and `drivelanes check`'s estimate;
//! - `inject`: the fault-injection hooks of the tests.

use crate::error::{Error, Result};
use crate::fatigue::lifetime::{LifetimeTables, PRECISION_MARGIN};
use crate::output::journal;
use crate::output::journal::Journal;
use crate::output::layout::RunFolder;
use crate::output::manifest::{self, CaseCounts, Manifest};
use crate::output::utc_now;
use crate::solve::gpu::AdapterRecord;
use crate::solve::Precision;
use batches::{run_batches, RunContext, Tally};
use folder::{
    clear_folder, lock_folder, merge_batches, output_dir, peak_memory_bytes, resumable,
    run_identity, Previous,
};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use inject::kill_point;
use lanes::{backend_choice, engine_name_of};
use meta::TableMeta;
use options::worker_pool;
use rounds::Rounds;
use shadow::mark_precision;
use std::io::IsTerminal;
use std::time::Instant;
use summary::summarise;

mod batches;
mod check;
mod folder;
mod inject;
mod lanes;
mod meta;
mod options;
mod prepare;
mod rounds;
mod rows;
mod shadow;
pub mod signals;
mod summary;
mod todo;

pub use check::{check, CheckReport};
pub use lanes::{
    gather_lanes, lane_setup, solve_cases, solve_cases_on, solve_lanes, solve_lanes_on, Engine,
    LaneSetup, Progress,
};
pub use options::{Backend, RunOptions};
pub use prepare::{
    lifetime_settings, prepare, prepare_loaded, shard_cases, Prepared, VariantModel,
};
pub use summary::{RunSummary, SummaryRow};

/// Runs a study end to end and writes its results.
pub fn run(opts: &RunOptions) -> Result<RunSummary> {
    let started = Instant::now();
    let (_, started_utc) = utc_now();
    let mut prep = prepare(
        opts.scenario.as_deref(),
        &opts.overrides,
        opts.cases.as_deref(),
        opts.series.as_deref(),
    )?;
    let (pool, threads) = worker_pool(opts.threads)?;
    if opts.shard.is_some() && prep.study.base.matrix.target_ci_pct.is_some() {
        return Err(Error::Usage(
            "matrix.target_ci_pct decides after every seed from the whole study's verdict, which a shard does not hold; run it without --shard".into(),
        ));
    }
    if let Some((i, n)) = opts.shard {
        prep.cases = shard_cases(&prep, i, n);
    }
    let out = output_dir(opts, &prep.study.base.study.name, &prep.study.hash)?;
    let (mut device, precision, mut notices) = backend_choice(opts)?;
    notices.extend(prep.aliasing_notices(true));
    let identity = run_identity(&prep, precision);
    signals::check()?;
    let (lock, took_over) = lock_folder(&out)?;
    let previous = if opts.resume {
        resumable(&out, &prep, &identity)?
    } else {
        Previous::Nothing
    };
    if let Previous::Complete = previous {
        // What a kill during the journal's removal left of it goes, under the folder's lock.
        journal::finish_removal(&out.state_dir())?;
        drop(lock);
        return Ok(RunSummary::already_complete(
            out,
            prep.cases.len(),
            started.elapsed().as_secs_f64(),
        ));
    }
    if let Previous::Adopted(n) = previous {
        notices.push(format!(
            "{} has batches but no readable {}: its {n} batches whose records are of this run are checked, and those that pass are kept",
            out.describe(),
            manifest::FILE
        ));
    }
    let adapter: Option<AdapterRecord> = device.as_ref().map(|g| g.record.clone());
    if !opts.quiet {
        for n in &notices {
            eprintln!("note: {n}");
        }
    }
    clear_folder(&out, opts)?;
    kill_point("folder");
    if let Some(n) = took_over {
        if !opts.quiet {
            eprintln!("note: {n}");
        }
        notices.push(n);
    }
    let mut m = first_manifest(
        opts,
        &prep,
        &identity.selection_sha256,
        &adapter,
        &notices,
        precision,
        threads,
    );
    m.started_utc = started_utc;
    let before = match &previous {
        Previous::Stopped(counts, files) => {
            m.files = files.clone();
            counts.clone()
        }
        _ => m.cases.clone(),
    };
    if !matches!(previous, Previous::Stopped(..)) {
        // The first manifest says which study this folder runs, for a later --resume; it is
        // written before the journal exists, so that no stop leaves batches without it.
        manifest::write(&out.state_dir(), &m)?;
    }
    kill_point("start");
    let mut run = Running {
        opts,
        prep: &prep,
        out: &out,
        pool: &pool,
        precision,
        identity: &identity,
        started,
        adapter: &adapter,
        manifest: &mut m,
        notices: &mut notices,
        before,
    };
    let finished = run.batches_then_tables(&mut device);
    let summary = match finished {
        Ok(s) => s,
        Err(Stop { error, counts }) => {
            // Whatever stopped the run after its first manifest, the manifest says so and how
            // to resume: a requeued job or a user finds a stopped run, never a `running` one.
            m.cases = counts;
            m.status = run_status(opts, &out, &m.cases, Some(&error));
            m.notices = notices;
            m.finished_utc = utc_now().1;
            m.wall_s = started.elapsed().as_secs_f64();
            m.peak_memory_bytes = peak_memory_bytes();
            if let Err(e) = manifest::write_even_when_full(&out.state_dir(), &m) {
                eprintln!("error: the stopped run's manifest could not be written either: {e}");
            }
            drop(lock);
            // Said where the user looks, not only in the manifest.
            eprintln!("note: {}", m.status);
            return Err(error);
        }
    };
    drop(lock);
    if let Some(sig) = signals::caught() {
        // The signal came as the run completed: its results are whole (a resume says so), but
        // the scheduler that sent it is told the process was stopped.
        eprintln!(
            "note: {} arrived as the run completed; its results are complete in {}",
            signals::name(sig),
            out.describe()
        );
        return Err(Error::Interrupted(sig));
    }
    Ok(summary)
}

/// What stopped a run after its first manifest, with the cases its committed batches hold.
struct Stop {
    error: Error,
    counts: CaseCounts,
}

/// A run between its first manifest and its last.
struct Running<'a> {
    opts: &'a RunOptions,
    prep: &'a Prepared,
    out: &'a RunFolder,
    pool: &'a rayon::ThreadPool,
    precision: Precision,
    identity: &'a folder::RunIdentity,
    started: Instant,
    adapter: &'a Option<AdapterRecord>,
    manifest: &'a mut Manifest,
    notices: &'a mut Vec<String>,
    /// The cases the stopped run this one resumes had counted, for a stop before the journal
    /// is counted again.
    before: CaseCounts,
}

impl Running<'_> {
    /// Replays the journal, runs the batches still to do, merges the run's tables and writes
    /// the closing manifest; what stops it on the way comes back with the cases counted so far.
    fn batches_then_tables(
        &mut self,
        device: &mut Option<crate::solve::gpu::Gpu>,
    ) -> std::result::Result<RunSummary, Stop> {
        let (opts, prep, out) = (self.opts, self.prep, self.out);
        let stop = |error: Error, counts: &CaseCounts| Stop {
            error,
            counts: counts.clone(),
        };
        let none = self.before.clone();
        let journal = Journal::open(&out.state_dir()).map_err(|e| stop(e, &none))?;
        let settings = lifetime_settings(prep);
        let baseline = baseline_design(prep);
        let meta = TableMeta::of(prep, &settings, &baseline);
        let mut tally = Tally::new(
            prep,
            settings.clone(),
            &baseline,
            self.precision,
            opts.shard.is_none(),
        )
        .map_err(|e| stop(e, &none))?;
        let mut damaged = vec![];
        let done = tally
            .replay(&journal, self.identity, &prep.cases, &mut damaged)
            .map_err(|e| stop(e, &none))?;
        for n in damaged {
            if !opts.quiet {
                eprintln!("note: {n}");
            }
            self.notices.push(n);
        }
        if !done.is_empty() {
            let n = format!(
                "resuming: {} of {} cases are already written; computing the other {}",
                done.len(),
                prep.cases.len(),
                prep.cases.len() - done.len()
            );
            if !opts.quiet {
                eprintln!("note: {n}");
            }
            self.notices.push(n);
        }
        // With a confidence target the seeds come in rounds, the first `seeds` of them, then one
        // more a round: the cases run seed by seed (in case order within a seed), and every round
        // ends with the verdict's check.
        let mut rounds = Rounds::of(&prep.study.base.matrix);
        let mut todo = todo::Todo::new(&prep.cases, done, rounds.is_some())
            .map_err(|e| stop(e, &tally.counts))?;
        let on_terminal = std::io::stderr().is_terminal();
        let progress = Progress::new(
            progress_bar(opts, on_terminal, prep.plan.steps * todo.remaining() as u64),
            opts.progress_every_s
                .filter(|_| !opts.quiet && !on_terminal)
                .map(std::time::Duration::from_secs_f64),
            todo.remaining() as u64,
            prep.plan.steps,
            prep.study.base.study.time_step_s,
        );
        let ctx = RunContext {
            opts,
            prep,
            out,
            pool: self.pool,
            precision: self.precision,
            identity: self.identity,
            journal: &journal,
            meta: &meta,
            record_s: settings.record_s,
            baseline: &baseline,
            progress: &progress,
        };
        let (stop_ticks, ticks_stopped) = std::sync::mpsc::channel::<()>();
        let failure = std::thread::scope(|scope| {
            if let Some(every) = progress.line_every() {
                let progress = &progress;
                // Lines on a clock, not only as chunks finish (a slow GPU batch finishes none).
                scope.spawn(move || {
                    while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) =
                        ticks_stopped.recv_timeout(every / 4)
                    {
                        progress.tick();
                    }
                });
            }
            let failure = run_batches(
                &ctx,
                &mut todo,
                &mut rounds,
                &mut tally,
                device,
                self.notices,
            );
            drop(stop_ticks);
            failure
        });
        progress.bar.finish_and_clear();
        let m = &mut *self.manifest;
        if let Some(r) = rounds.as_mut().filter(|_| failure.is_none()) {
            // Cases of the seeds the run did not need are not part of it.
            let matrix = prep.cases.matrix();
            tally.counts.total = prep
                .cases
                .indices()
                .filter(|&i| matrix.seed_of(i) <= r.seeds)
                .count();
            let record = r.finish(&tally.life, &baseline);
            let n = record.notice();
            if !opts.quiet {
                eprintln!("note: {n}");
            }
            self.notices.push(n);
            m.target_ci = Some(record);
        }
        let c = &tally.counts;
        let complete = failure.is_none() && c.done() == c.total;
        let lifetime = lifetime_tables(&ctx, &mut tally, complete, self.notices)
            .map_err(|e| stop(e, &tally.counts))?;
        // The lifetime accumulator is done with: its memory goes before the merge.
        let Tally {
            counts,
            hss,
            cells,
            excitation_s,
            backends_used,
            ..
        } = tally;
        // What the manifest says of the run whether it completes or stops.
        let done_steps =
            prep.plan.steps * (counts.ok + counts.diverged + counts.nonphysical) as u64;
        m.backend = if backends_used.is_empty() {
            engine_name_of(self.adapter).into()
        } else {
            backends_used.join(", then ")
        };
        m.excitation_wall_s = excitation_s;
        m.lane_steps = done_steps;
        let merged = merge_batches(
            out,
            &journal,
            prep.writes_series(),
            &meta.all,
            &meta.fatigue,
            complete
                .then_some(&lifetime)
                .filter(|_| opts.shard.is_none()),
        );
        let wall_s = self.started.elapsed().as_secs_f64();
        m.wall_s = wall_s;
        // This process's rate: steps it solved over its own wall time.
        m.lane_steps_per_s = progress.lane_steps() as f64 / wall_s.max(1e-9);
        m.peak_memory_bytes = peak_memory_bytes();
        let files = match (merged, failure) {
            (Ok(files), None) => files,
            (Ok(files), Some(error)) => {
                // The batches committed before the stop are the run's tables, readable now.
                m.files = files;
                return Err(stop(error, &counts));
            }
            (Err(e), None) => return Err(stop(e, &counts)),
            (Err(e), Some(error)) => {
                self.notices.push(format!(
                    "the committed batches' tables could not be merged either: {e}"
                ));
                return Err(stop(error, &counts));
            }
        };
        let mut files = files;
        files.extend(write_run_draws(prep, out, &meta.all).map_err(|e| stop(e, &counts))?);
        m.notices = self.notices.clone();
        m.cases = counts.clone();
        m.status = run_status(opts, out, &counts, None);
        m.finished_utc = utc_now().1;
        m.files = files;
        manifest::write(&out.state_dir(), m).map_err(|e| stop(e, &counts))?;
        // Only once the manifest says complete does the journal go: a kill from here on leaves a
        // complete run that --resume finishes tidying. A failure to remove it is said, not a
        // stop: the run's tables and manifest are whole.
        kill_point("manifest");
        if complete {
            let removed = journal.set_aside().and_then(|()| {
                kill_point("remove");
                journal::finish_removal(&out.state_dir())
            });
            if let Err(e) = removed {
                eprintln!("warning: the complete run's journal was not removed ({e}); `--resume` removes it");
            }
        }
        Ok(RunSummary {
            out: out.clone(),
            counts: counts.clone(),
            wall_s,
            lane_steps: done_steps,
            rows: summarise(&hss, &cells, &baseline, prep, opts.shard.is_none()),
            baseline,
            notices: self.notices.clone(),
            lifetime,
            already_complete: false,
        })
    }
}

/// The design the others are compared against: the study's, or its first.
fn baseline_design(prep: &Prepared) -> String {
    prep.study
        .base
        .matrix
        .baseline_design
        .clone()
        .unwrap_or_else(|| prep.study.base.matrix.designs[0].clone())
}

/// The manifest of a run that starts: what runs, on what, and `running`.
fn first_manifest(
    opts: &RunOptions,
    prep: &Prepared,
    selection: &str,
    adapter: &Option<AdapterRecord>,
    notices: &[String],
    precision: Precision,
    threads: usize,
) -> Manifest {
    Manifest {
        tool: "drivelanes".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        study: prep.study.base.study.name.clone(),
        scenario: prep.study.label.clone(),
        scenario_sha256: prep.study.hash.clone(),
        selection_sha256: selection.to_string(),
        overrides: prep
            .study
            .overrides
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect(),
        command: opts.command.clone(),
        backend: engine_name_of(adapter).into(),
        adapter: adapter.clone(),
        notices: notices.to_vec(),
        shard: opts
            .shard
            .map(|(index, count)| manifest::Shard { index, count }),
        precision: precision.name().into(),
        threads,
        cases: CaseCounts {
            total: prep.cases.len(),
            ..Default::default()
        },
        status: "running".into(),
        started_utc: String::new(),
        finished_utc: String::new(),
        wall_s: 0.0,
        excitation_wall_s: 0.0,
        lane_steps: 0,
        lane_steps_per_s: 0.0,
        peak_memory_bytes: None,
        time_step_s: prep.study.base.study.time_step_s,
        steps_per_case: prep.plan.steps,
        target_ci: None,
        files: vec![],
    }
}

/// The progress bar of a run: drawn on a terminal unless quiet.
fn progress_bar(opts: &RunOptions, on_terminal: bool, total_lane_steps: u64) -> ProgressBar {
    let bar = if opts.quiet || !on_terminal {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(total_lane_steps), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {percent:>3}% {msg} eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// The lifetime tables, only of a whole run: a stopped one would weight an incomplete climate,
/// and a shard holds part of it (`aggregate` weights the parts together). An f32 run's rows are
/// marked with what its shadow cases say f32 resolves.
fn lifetime_tables(
    ctx: &RunContext,
    tally: &mut Tally,
    complete: bool,
    notices: &mut Vec<String>,
) -> Result<LifetimeTables> {
    let mut lifetime = if complete && ctx.opts.shard.is_none() {
        let mut t = tally.life.tables();
        t.safety = tally.safety.rows();
        t
    } else {
        LifetimeTables::default()
    };
    if complete && !tally.shadow.is_empty() {
        let n = mark_precision(
            ctx.prep,
            &tally.shadow,
            &tally.shadow_rows,
            ctx.baseline,
            &mut lifetime,
        )?;
        // A signal cuts the shadow cases' solves short, as it does a batch's: their marks
        // would be wrong, so the run stops before writing them.
        signals::check()?;
        let c = &tally.shadow[0];
        notices.push(format!(
            "precision f32: {n} shadow cases (seed {}, {} m/s, every design and variant) solved again in f64 on the CPU; changes within {PRECISION_MARGIN} times what f32 made of them there are marked not resolved",
            c.seed, c.wind_speed_mps
        ));
    }
    if complete && ctx.opts.shard.is_none() && !ctx.prep.draws.is_empty() {
        with_uncertainty(ctx.prep, ctx.baseline, &mut lifetime);
    }
    Ok(lifetime)
}

/// Every paired change's sensitivity to the draws of the seeds the lifetime holds.
fn with_uncertainty(prep: &prepare::Prepared, baseline: &str, lifetime: &mut LifetimeTables) {
    lifetime.sensitivity = uncertain_meta(prep).rate(lifetime, baseline, &prep.draws);
}

/// The uncertain keys as draws.parquet's metadata carries them.
fn uncertain_meta(prep: &prepare::Prepared) -> crate::output::tables::UncertainMeta {
    use crate::output::tables::{UncertainKeyMeta, UncertainMeta};
    UncertainMeta {
        keys: prep
            .study
            .uncertain
            .iter()
            .zip(&prep.uncertain_enters)
            .map(|(k, enters)| {
                let (low, high) = k.distribution.ends();
                UncertainKeyMeta {
                    key: k.key.clone(),
                    unit: k.unit.clone(),
                    low,
                    high,
                    enters: enters.clone(),
                }
            })
            .collect(),
        bootstrap_stream: crate::scenario::stream_seed(
            prep.study.base.study.seed,
            "sensitivity/bootstrap",
        ),
    }
}

/// draws.parquet of a run whose tables are merged: the draws of the seeds its cases have (a
/// part's, for a shard); nothing without uncertain keys.
fn write_run_draws(
    prep: &prepare::Prepared,
    out: &RunFolder,
    metadata: &[(String, String)],
) -> Result<Vec<String>> {
    if prep.draws.is_empty() {
        return Ok(vec![]);
    }
    let matrix = prep.cases.matrix();
    let seeds: std::collections::BTreeSet<u64> =
        prep.cases.indices().map(|i| matrix.seed_of(i)).collect();
    let draws: Vec<_> = prep
        .draws
        .iter()
        .filter(|d| seeds.contains(&d.seed))
        .cloned()
        .collect();
    Ok(vec![crate::output::tables::write_draws(
        out,
        &draws,
        &uncertain_meta(prep),
        metadata,
    )?])
}
/// The manifest's `status` at the end of a run.
fn run_status(
    opts: &RunOptions,
    out: &RunFolder,
    counts: &CaseCounts,
    failure: Option<&Error>,
) -> String {
    match failure {
        Some(Error::Interrupted(sig)) => format!(
            "interrupted by {} after {} of {} cases; `{}` computes the rest",
            signals::name(*sig),
            counts.done(),
            counts.total,
            resume_command(opts, out)
        ),
        Some(e) => format!(
            "stopped after {} of {} cases: {e}; `{}` computes the rest",
            counts.done(),
            counts.total,
            resume_command(opts, out)
        ),
        None if counts.not_ok() == 0 => "complete".into(),
        None => format!(
            "complete with {} failed, {} diverged and {} nonphysical cases (the cases table's status says why)",
            counts.failed, counts.diverged, counts.nonphysical
        ),
    }
}

/// The command line that resumes this run: the run's own, without --out, --overwrite or an
/// earlier --resume, with `--resume RUN`; arguments with spaces or quotes quoted for a POSIX
/// shell.
fn resume_command(opts: &RunOptions, out: &RunFolder) -> String {
    let mut args: Vec<String> = vec![];
    let mut skip_value = false;
    for (i, a) in opts.command.iter().enumerate() {
        if i == 0 {
            args.push("drivelanes".into());
            continue;
        }
        if std::mem::take(&mut skip_value) {
            continue;
        }
        match a.as_str() {
            "--out" | "--resume" => skip_value = true,
            "--overwrite" => {}
            s if s.starts_with("--out=") || s.starts_with("--resume=") => {}
            _ => args.push(a.clone()),
        }
    }
    if args.is_empty() {
        args.push("drivelanes".into());
        args.push("run".into());
    }
    args.push("--resume".into());
    args.push(out.root().display().to_string());
    let quote = |a: &String| {
        if a.is_empty() || a.chars().any(|c| " '\"$`\\*?[]{}()<>|&;#~".contains(c)) {
            format!("'{}'", a.replace('\'', "'\\''"))
        } else {
            a.clone()
        }
    };
    args.iter().map(quote).collect::<Vec<_>>().join(" ")
}
