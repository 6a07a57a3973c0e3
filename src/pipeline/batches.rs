//! The batches of a run: the cases still to do, batch after batch, each solved, gathered into
//! its tables' rows and committed to the journal before the next; and what the run counts of
//! the batches committed, its own and those of the run it resumes.

use super::folder::{write_batch, RunIdentity};
use super::inject::injected_gpu_loss;
use super::lanes::{gpu_batch_lanes, solve_batch, Outcome};
use super::lanes::{Engine, Progress};
use super::meta::{weight_of, TableMeta};
use super::options::{Backend, RunOptions};
use super::prepare::Prepared;
use super::rounds::Rounds;
use super::shadow::shadow_cases;
use super::signals::{caught, check, CHECK_EVERY};
use super::summary::{Cells, HssForce};
use super::todo::Todo;
use crate::error::{Error, Result};
use crate::fatigue::assess;
use crate::fatigue::assess::DamageRow;
use crate::fatigue::lifetime::{CaseWeight, Lifetime, LifetimeSettings};
use crate::output::batch::BatchRows;
use crate::output::journal::{BatchRecord, Journal};
use crate::output::layout::RunFolder;
use crate::output::manifest::CaseCounts;
use crate::output::openfast::{write_openfast_series, SeriesSampling};
use crate::output::run_damage::read_case_damage;
use crate::scenario::{Case, CaseSet};
use crate::solve::gpu::Gpu;
use crate::solve::Precision;
use std::collections::{HashMap, HashSet};
use std::time::Instant;

/// What a run has counted of its committed batches, its own and those of the run it resumes.
pub(super) struct Tally {
    pub(super) counts: CaseCounts,
    pub(super) life: Lifetime,
    /// An f32 run keeps the damage rows of its shadow cases, to solve them again in f64.
    pub(super) shadow: Vec<Case>,
    pub(super) shadow_rows: HashMap<String, Vec<DamageRow>>,
    pub(super) hss: HssForce,
    pub(super) cells: Cells,
    pub(super) safety: crate::fatigue::safety::SafetyFactors,
    pub(super) excitation_s: f64,
    pub(super) backends_used: Vec<String>,
}

impl Tally {
    pub(super) fn new(
        prep: &Prepared,
        settings: LifetimeSettings,
        baseline: &str,
        precision: Precision,
        whole: bool,
    ) -> Result<Self> {
        let mut cells = Cells::default();
        let time_factor = settings.time_factor();
        // Every case of the study, walked once: ten million of them take seconds, so the walk
        // stops short at a signal (the run then stops before its first batch).
        let life = Lifetime::expecting(
            settings,
            baseline,
            prep.cases
                .iter()
                .enumerate()
                .take_while(|(k, _)| k % CHECK_EVERY != 0 || caught().is_none())
                .map(|(_, c)| {
                    cells.add(&c);
                    weight_of(&c)
                }),
        );
        check()?;
        Ok(Tally {
            counts: CaseCounts {
                total: prep.cases.len(),
                ..Default::default()
            },
            life,
            cells,
            safety: crate::fatigue::safety::SafetyFactors::new(
                prep.variants
                    .iter()
                    .map(|v| (v.name.as_str(), &v.model, &v.study.fatigue)),
                time_factor,
            ),
            shadow: match precision {
                Precision::F32 if whole => shadow_cases(prep),
                _ => vec![],
            },
            shadow_rows: HashMap::new(),
            hss: HssForce::default(),
            excitation_s: 0.0,
            backends_used: Vec::new(),
        })
    }

    /// Cases of committed batches.
    pub(super) fn cases_done(&self) -> usize {
        self.counts.done()
    }

    /// A committed batch's counts (from its cases table), backend and HSS summary.
    pub(super) fn add_batch(&mut self, rec: &BatchRecord, batch: &CaseCounts) {
        let c = &mut self.counts;
        c.ok += batch.ok;
        c.diverged += batch.diverged;
        c.failed += batch.failed;
        c.nonphysical += batch.nonphysical;
        if !self.backends_used.contains(&rec.backend) {
            self.backends_used.push(rec.backend.clone());
        }
        self.hss.add(&rec.hss_force_n);
    }

    /// A committed case's damage rows (none for a case that failed or diverged).
    pub(super) fn add_damage(&mut self, w: &CaseWeight, d: Option<&Vec<DamageRow>>) {
        if let Some(d) = d.filter(|_| self.shadow.iter().any(|c| c.id == w.case_id)) {
            self.shadow_rows.insert(w.case_id.clone(), d.clone());
        }
        if let Some(d) = d {
            self.safety.add(w, d);
        }
        self.life.add(w, d.map(|d| d.as_slice()));
    }

    /// The batches of the run that stopped: counted as they are, their cases not run again.
    /// Returns their cases' matrix indices. A batch that does not check out (its files against
    /// their checksums, its record against its marker, this run and its cases table, its cases
    /// against this run's and the batches before it) is removed, said why in `notices`, and its
    /// cases computed again; the batches that check out are kept.
    pub(super) fn replay(
        &mut self,
        journal: &Journal,
        run: &RunIdentity,
        cases: &CaseSet,
        notices: &mut Vec<String>,
    ) -> Result<HashSet<u64>> {
        let mut done = HashSet::new();
        for (dir, rec) in journal.batches()? {
            // Hashing every batch's files takes a while on a large journal.
            check()?;
            let label = match &rec {
                Ok(r) => format!(
                    "batch {} ({} cases from {})",
                    dir.display(),
                    r.cases.len(),
                    r.cases.first().map_or("", String::as_str)
                ),
                Err(_) => format!("batch {}", dir.display()),
            };
            let checked = rec.and_then(|rec| {
                if !rec.series_files_written {
                    return Ok(None);
                }
                run.owns(&rec)?;
                if let Some(why) = crate::output::journal::damaged(&dir, &rec) {
                    return Err(why);
                }
                let indices = batch_indices(&rec, cases, &done)?;
                let batch_file = |t: &str| dir.join(format!("{t}.parquet"));
                let damage = read_case_damage(&batch_file("cases"), &batch_file("damage"))
                    .map_err(|e| format!("its tables cannot be read ({e})"))?;
                let counts = table_counts(&rec, &damage)?;
                Ok(Some((rec, indices, counts, damage)))
            });
            match checked {
                Ok(Some((rec, indices, counts, damage))) => {
                    done.extend(indices);
                    self.add_batch(&rec, &counts);
                    self.excitation_s += rec.excitation_wall_s;
                    for (w, d) in damage.cases {
                        self.add_damage(&w, d.as_ref());
                    }
                }
                // Its tables are whole but an OpenFAST series file is not: computed again.
                Ok(None) => std::fs::remove_dir_all(&dir).map_err(|e| Error::output(&dir, e))?,
                Err(why) => {
                    notices.push(format!(
                        "{label} is damaged: {why}; its cases are computed again"
                    ));
                    std::fs::remove_dir_all(&dir).map_err(|e| Error::output(&dir, e))?;
                }
            }
        }
        Ok(done)
    }
}

/// The matrix indices of a batch's cases: each one of this run's, and in no batch before.
fn batch_indices(
    rec: &BatchRecord,
    cases: &CaseSet,
    done: &HashSet<u64>,
) -> std::result::Result<Vec<u64>, String> {
    let mut indices = Vec::with_capacity(rec.cases.len());
    let mut mine = HashSet::new();
    for id in &rec.cases {
        let index = cases
            .matrix()
            .locate(id)
            .filter(|&i| cases.contains(i))
            .ok_or_else(|| format!("it holds case {id}, which is not one of this run's cases"))?;
        if done.contains(&index) || !mine.insert(index) {
            return Err(format!("its case {id} is in another batch too"));
        }
        indices.push(index);
    }
    Ok(indices)
}

/// A batch's case counts from its cases table, which must list the record's cases in its
/// order and agree with its counts: what the run reports is what its tables hold.
fn table_counts(
    rec: &BatchRecord,
    table: &crate::output::run_damage::FolderDamage,
) -> std::result::Result<CaseCounts, String> {
    let ids = table.cases.iter().map(|(w, _)| &w.case_id);
    if table.cases.len() != rec.cases.len() || !ids.eq(rec.cases.iter()) {
        return Err(format!(
            "its cases table holds {} cases, not the {} of its record",
            table.cases.len(),
            rec.cases.len()
        ));
    }
    let mut counts = CaseCounts::default();
    for s in &table.statuses {
        if !counts.count_status(s) {
            return Err(format!(
                "its cases table has the status `{s}`, which no run writes"
            ));
        }
    }
    let recorded = (rec.ok, rec.diverged, rec.failed, rec.nonphysical);
    let counted = (
        counts.ok,
        counts.diverged,
        counts.failed,
        counts.nonphysical,
    );
    if recorded != counted {
        return Err(format!(
            "its record counts {recorded:?} ok, diverged, failed and nonphysical cases, its cases table {counted:?}"
        ));
    }
    Ok(counts)
}

/// What every batch of a run shares.
pub(super) struct RunContext<'a> {
    pub(super) opts: &'a RunOptions,
    pub(super) prep: &'a Prepared,
    pub(super) out: &'a RunFolder,
    pub(super) pool: &'a rayon::ThreadPool,
    pub(super) precision: Precision,
    pub(super) identity: &'a RunIdentity,
    pub(super) journal: &'a Journal,
    pub(super) meta: &'a TableMeta,
    /// The record length a case's damage is rated over, s.
    pub(super) record_s: f64,
    pub(super) baseline: &'a str,
    pub(super) progress: &'a Progress,
}

/// Runs the cases still to do, batch after batch, each committed before the next; with a
/// confidence target, round by round until the target is reached. Returns what stopped the
/// run early, if anything did.
pub(super) fn run_batches(
    ctx: &RunContext,
    todo: &mut Todo,
    rounds: &mut Option<Rounds>,
    tally: &mut Tally,
    device: &mut Option<Gpu>,
    notices: &mut Vec<String>,
) -> Option<Error> {
    let prep = ctx.prep;
    let cpu_size = sized_batch_lanes(prep);
    let mut gpu_batches = 0usize;
    let mut batches_run = 0usize;
    'batches: while let Some(next_seed) = todo.next_seed() {
        if let Some(sig) = caught() {
            // Between batches: every batch so far is committed, none is half done.
            return Some(Error::Interrupted(sig));
        }
        if let Some(r) = rounds.as_mut() {
            // Seeds are numbered from 1, so a round of n seeds is the cases of seed <= n.
            while next_seed > r.seeds {
                if r.target_reached(&tally.life, ctx.baseline) {
                    break 'batches;
                }
                r.seeds += 1;
            }
        }
        let engine = match &*device {
            Some(g) => Engine::Gpu(g),
            None => Engine::Cpu,
        };
        let size = match engine {
            Engine::Cpu => cpu_size,
            Engine::Gpu(g) => gpu_batch_lanes(g, prep, ctx.precision),
        };
        // A batch stays within its round.
        let (first, batch) = todo.take(size, rounds.as_ref().map(|r| r.seeds));
        let t0 = Instant::now();
        if let Engine::Gpu(g) = engine {
            gpu_batches += 1;
            if injected_gpu_loss(gpu_batches) {
                g.lose_device();
            }
        }
        let mut batch_excitation_s = 0.0;
        let outcomes = match solve_batch(
            &mut batch_excitation_s,
            prep,
            &batch,
            ctx.pool,
            ctx.precision,
            ctx.progress,
            engine,
        ) {
            Ok(o) => o,
            Err(why) => {
                // The device failed: nothing of this batch is written. Every batch before it
                // is; `auto` carries on with this batch on the CPU, `gpu` stops here.
                let done_now = tally.cases_done();
                if ctx.opts.backend == Backend::Auto {
                    let n = format!("the GPU failed after {done_now} of {} cases ({why}); the remaining cases run on the CPU", prep.cases.len());
                    if !ctx.opts.quiet {
                        ctx.progress.bar.suspend(|| eprintln!("note: {n}"));
                    }
                    notices.push(n);
                    // The precision stays, so that the two parts of the run stay comparable.
                    *device = None;
                    todo.untake();
                    continue;
                }
                return Some(Error::Backend(format!(
                    "the GPU failed after {done_now} of {} cases were written: {why}",
                    prep.cases.len()
                )));
            }
        };
        if ctx.progress.take_cut() {
            // A signal cut the batch short: nothing of it is written, its cases are computed
            // again on resume, and the batches before it are the run's.
            return Some(Error::Interrupted(
                caught().unwrap_or(super::signals::SIGTERM),
            ));
        }
        tally.excitation_s += batch_excitation_s;
        batches_run += 1;
        let share = t0.elapsed().as_secs_f64() / batch.len() as f64;
        let mut solved = SolvedBatch::new(
            first,
            &batch,
            engine.name(),
            batch_excitation_s,
            ctx.identity,
        );
        let series_failure = solved.collect(ctx, &batch, &outcomes, engine.name(), share);
        // A failed OpenFAST series file stops the run after this batch; the batch's tables are
        // kept, marked for a resumed run to compute again.
        solved.rec.series_files_written = series_failure.is_none();
        let written = write_batch(
            ctx.journal,
            &mut solved.rec,
            &mut solved.rows,
            &ctx.meta.all,
            &ctx.meta.fatigue,
            batches_run,
        );
        match written {
            Ok(()) => {
                // Counted only once the batch is committed: what the run reports is on disk.
                let counts = solved.rec.counts();
                tally.add_batch(&solved.rec, &counts);
                for (w, d) in &solved.damage {
                    tally.add_damage(w, d.as_ref());
                }
                if series_failure.is_some() {
                    return series_failure;
                }
            }
            // Stop here, but keep every batch already committed: the run's tables are merged
            // from them and the manifest says where the run stopped.
            Err(e) => return Some(e),
        }
    }
    None
}

/// The work a CPU batch holds at most, in DOF-steps (lanes x steps x the largest variant's
/// DOFs): about a minute on two cores of the machines these figures came from (DT1, 13 DOFs,
/// at 1e7 lane-steps/s). A signal abandons the batch in flight, and its work is what a stop
/// loses. Counted, not timed, so that a study's batches, and its files' row groups, are the same
/// on every run and thread count.
pub(super) const BATCH_DOF_STEPS: f64 = 8e9;

/// Lanes of a CPU batch: `run.batch_lanes`, fewer where they would hold more than
/// `BATCH_DOF_STEPS`, in multiples of 32 lanes (the widest block) and at least 32. The
/// batches' sizes do not change a number of the results.
pub(super) fn sized_batch_lanes(prep: &Prepared) -> usize {
    let asked = prep.study.base.run.batch_lanes as usize;
    let dofs = prep
        .variants
        .iter()
        .map(|v| v.model.program.dofs.len())
        .max()
        .unwrap_or(1)
        .max(1);
    let fit = BATCH_DOF_STEPS / (prep.plan.steps.max(1) as f64 * dofs as f64);
    let fit = (fit.min(asked as f64) as usize / 32 * 32).max(32);
    asked.min(fit)
}

/// A solved batch before it is written: its rows, its journal record, and each case's damage.
struct SolvedBatch {
    rows: BatchRows,
    rec: BatchRecord,
    damage: Vec<(CaseWeight, Option<Vec<DamageRow>>)>,
}

impl SolvedBatch {
    pub(super) fn new(
        first: usize,
        batch: &[Case],
        backend: &str,
        excitation_wall_s: f64,
        run: &RunIdentity,
    ) -> Self {
        SolvedBatch {
            rows: BatchRows::default(),
            rec: BatchRecord {
                first,
                cases: batch.iter().map(|c| c.id.clone()).collect(),
                ok: 0,
                diverged: 0,
                failed: 0,
                nonphysical: 0,
                backend: backend.into(),
                excitation_wall_s,
                tables: vec![],
                hss_force_n: vec![],
                series_files_written: true,
                sha256: vec![],
                scenario_sha256: run.scenario_sha256.clone(),
                selection_sha256: run.selection_sha256.clone(),
                precision: run.precision.clone(),
            },
            damage: vec![],
        }
    }

    /// Every case's outcome into the rows, the record and the damage; `share` is each case's
    /// share of the batch's wall time. Returns the first OpenFAST series file that failed.
    fn collect(
        &mut self,
        ctx: &RunContext,
        batch: &[Case],
        outcomes: &[Outcome],
        backend: &str,
        share: f64,
    ) -> Option<Error> {
        let prep = ctx.prep;
        let dt = prep.study.base.study.time_step_s;
        let mut series_failure = None;
        for (case, outcome) in batch.iter().zip(outcomes) {
            let mut dmg: Option<Vec<DamageRow>> = None;
            let (status, diverged_at_s, nonphysical_at_s) = match outcome {
                Outcome::Solved(r) => match (r.diverged_at_step, r.nonphysical_at_step()) {
                    (Some(s), _) => {
                        self.rec.diverged += 1;
                        (
                            format!(
                                "diverged at t = {:.6} s (a state became non-finite)",
                                s as f64 * dt
                            ),
                            Some(s as f64 * dt),
                            None,
                        )
                    }
                    (None, Some((g, s))) => {
                        // Its tables are written, for a look at what went wrong, but no seed
                        // of the lifetime counts it: its loads belong to no turbine.
                        self.rec.nonphysical += 1;
                        self.solved_case(ctx, case, r, false, &mut series_failure);
                        let v = prep.model_of(case);
                        (
                            format!(
                                "nonphysical at t = {:.6} s: {}",
                                s as f64 * dt,
                                v.model.guards[g].bound
                            ),
                            None,
                            Some(s as f64 * dt),
                        )
                    }
                    (None, None) => {
                        self.rec.ok += 1;
                        dmg = self.solved_case(ctx, case, r, true, &mut series_failure);
                        ("ok".to_string(), None, None)
                    }
                },
                Outcome::Failed(why) => {
                    self.rec.failed += 1;
                    (format!("failed: {why}"), None, None)
                }
            };
            self.rows.add_case(
                case,
                prep,
                &status,
                [diverged_at_s, nonphysical_at_s],
                share,
                (backend, ctx.precision),
            );
            self.damage.push((weight_of(case), dmg));
        }
        series_failure
    }

    /// A case solved to the end: its results' rows, its damage (none where its rainflow count
    /// broke), its OpenFAST series file while none has failed, and its HSS summary.
    fn solved_case(
        &mut self,
        ctx: &RunContext,
        case: &Case,
        r: &crate::reduce::LaneResult,
        physical: bool,
        series_failure: &mut Option<Error>,
    ) -> Option<Vec<DamageRow>> {
        let prep = ctx.prep;
        let v = prep.model_of(case);
        self.rows.add_results(prep, v, case, r);
        let d = if r.rainflow_broken || !physical {
            None
        } else {
            Some(assess::case_damage(
                &v.model,
                &v.study.fatigue,
                &v.rainflow,
                r,
                ctx.record_s,
            ))
        };
        if let Some(d) = &d {
            self.rows
                .damage
                .extend(d.iter().map(|x| (case.id.clone(), x.clone())));
        }
        let formats = &prep.study.base.series;
        if (formats.openfast || formats.openfast_binary) && series_failure.is_none() {
            let desc = format!(
                "drivelanes study {} case {} (scenario sha256 {}); {}",
                prep.study.base.study.name,
                case.id,
                prep.study.hash,
                prep.series_sampling()
            );
            let sampling = SeriesSampling {
                series_every: prep.plan.series_every,
                time_step_s: prep.study.base.study.time_step_s,
                keep: &prep.study.base.series.channels,
                text: formats.openfast,
                binary: formats.openfast_binary,
            };
            *series_failure =
                write_openfast_series(ctx.out, &case.id, &desc, &v.model.channels, r, &sampling)
                    .err();
        }
        if !physical {
            return None;
        }
        let ch = v
            .model
            .channel_index("hss_mesh_force_n")
            .expect("every model has the HSS mesh");
        self.rec.hss_force_n.push((
            case.variant.to_string(),
            case.design.to_string(),
            r.stats[ch].mean,
            r.stats[ch].std(),
        ));
        d
    }
}
