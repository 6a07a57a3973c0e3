//! The batches of a run: the cases still to do, batch after batch, each solved, gathered into
//! its tables' rows and committed to the journal before the next; and what the run counts of
//! the batches committed, its own and those of the run it resumes.

use super::folder::{count_batch, write_batch};
use super::inject::injected_gpu_loss;
use super::lanes::{gpu_batch_lanes, solve_batch, Outcome};
use super::rounds::Rounds;
use super::shadow::shadow_cases;
use super::summary::{Cells, HssForce};
use super::todo::Todo;
use super::{weight_of, Backend, Engine, Prepared, Progress, RunOptions, TableMeta};
use crate::aggregate::read_case_damage;
use crate::error::{Error, Result};
use crate::fatigue::assess;
use crate::fatigue::assess::DamageRow;
use crate::fatigue::lifetime::{CaseWeight, Lifetime, LifetimeSettings};
use crate::output::batch::BatchRows;
use crate::output::journal::{BatchRecord, Journal};
use crate::output::layout::RunFolder;
use crate::output::manifest::CaseCounts;
use crate::output::openfast::{write_openfast_series, SeriesSampling};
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
    ) -> Self {
        let mut cells = Cells::default();
        let time_factor = settings.time_factor();
        let life = Lifetime::expecting(
            settings,
            baseline,
            prep.cases.iter().map(|c| {
                cells.add(&c);
                weight_of(&c)
            }),
        );
        Tally {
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
        }
    }

    /// Cases of committed batches.
    pub(super) fn cases_done(&self) -> usize {
        self.counts.done()
    }

    /// A committed batch's counts, backend and HSS summary.
    pub(super) fn add_batch(&mut self, rec: &BatchRecord) {
        count_batch(
            rec,
            &mut self.counts,
            &mut self.backends_used,
            &mut self.hss,
        );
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
    /// Returns their cases' matrix indices; a damaged batch is removed and said why in
    /// `notices`.
    pub(super) fn replay(
        &mut self,
        journal: &Journal,
        out: &RunFolder,
        cases: &CaseSet,
        notices: &mut Vec<String>,
    ) -> Result<HashSet<u64>> {
        let mut done = HashSet::new();
        for batch in journal.batches()? {
            let (dir, rec) = batch?;
            if !rec.series_files_written {
                // Its tables are whole but an OpenFAST series file is not: compute it again.
                std::fs::remove_dir_all(&dir).map_err(|e| Error::output(&dir, e))?;
                continue;
            }
            if let Some(why) = crate::output::journal::damaged(&dir, &rec) {
                // Damaged on disk since it was committed (a flipped bit, a truncated copy):
                // never merged, computed again.
                notices.push(format!(
                    "batch {} ({} cases from {}) is damaged: {why}; its cases are computed again",
                    dir.display(),
                    rec.cases.len(),
                    rec.cases.first().map_or("", String::as_str)
                ));
                std::fs::remove_dir_all(&dir).map_err(|e| Error::output(&dir, e))?;
                continue;
            }
            for id in &rec.cases {
                let index = cases
                    .matrix()
                    .locate(id)
                    .filter(|&i| cases.contains(i))
                    .ok_or_else(|| Error::Usage(format!("--resume: batch {} holds case {id}, which is not one of this run's cases; the journal is damaged; run again with --overwrite", dir.display())))?;
                if !done.insert(index) {
                    return Err(Error::Usage(format!("--resume: case {id} is in two batches of {}; the journal is damaged; run again with --overwrite", out.describe())));
                }
            }
            self.add_batch(&rec);
            self.excitation_s += rec.excitation_wall_s;
            let batch_file = |t: &str| dir.join(format!("{t}.parquet"));
            let damage = read_case_damage(&batch_file("cases"), &batch_file("damage"))?;
            for (w, d) in damage.cases {
                self.add_damage(&w, d.as_ref());
            }
        }
        Ok(done)
    }
}

/// What every batch of a run shares.
pub(super) struct RunContext<'a> {
    pub(super) opts: &'a RunOptions,
    pub(super) prep: &'a Prepared,
    pub(super) out: &'a RunFolder,
    pub(super) pool: &'a rayon::ThreadPool,
    pub(super) precision: Precision,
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
    let cpu_batch_lanes = prep.study.base.run.batch_lanes as usize;
    let mut gpu_batches = 0usize;
    let mut batches_run = 0usize;
    'batches: while let Some(next_seed) = todo.next_seed() {
        if let Some(sig) = super::signals::caught() {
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
            Engine::Cpu => cpu_batch_lanes,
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
        tally.excitation_s += batch_excitation_s;
        batches_run += 1;
        let share = t0.elapsed().as_secs_f64() / batch.len() as f64;
        let mut solved = SolvedBatch::new(first, &batch, engine.name(), batch_excitation_s);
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
                tally.add_batch(&solved.rec);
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

/// A solved batch before it is written: its rows, its journal record, and each case's damage.
struct SolvedBatch {
    rows: BatchRows,
    rec: BatchRecord,
    damage: Vec<(CaseWeight, Option<Vec<DamageRow>>)>,
}

impl SolvedBatch {
    pub(super) fn new(first: usize, batch: &[Case], backend: &str, excitation_wall_s: f64) -> Self {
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
                        let v = prep.variant(&case.variant);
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
        let v = prep.variant(&case.variant);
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
