//! `drivelanes check`: a study validated, then a short run of a few lanes timed to estimate the
//! whole study's wall time and memory.

use super::lanes::{lane_setup, solve_lanes, LaneSetup, Progress};
use super::options::worker_pool;
use super::prepare::{prepare, Prepared};
use crate::error::Result;
use crate::scenario::{Case, CaseSet, Selector};
use crate::solve::{self, Precision};
use std::time::Instant;

/// What `drivelanes check` reports.
pub struct CheckReport {
    pub cases: usize,
    pub steps_per_case: u64,
    pub variants: Vec<(String, usize, f64, f64)>, // name, DOFs, max step, highest frequency
    /// Each variant's mesh stiffnesses, in the order of `variants`.
    pub mesh_laws: Vec<Vec<crate::model::MeshLaw>>,
    pub time_step_s: f64,
    pub lane_steps: u64,
    pub batch_memory_bytes: u64,
    pub calibration_lane_steps_per_s: f64,
    pub expected_wall_s: f64,
    /// What the study should know before it runs (series lines that alias, ...).
    pub notes: Vec<String>,
    /// The reference turbine's values in effect because the study does not give them.
    pub reference_defaults: Vec<crate::scenario::reference::ReferenceDefault>,
}

impl CheckReport {
    /// What `drivelanes check --json` prints.
    pub fn to_json(&self, scenario: &str) -> serde_json::Value {
        let variants: Vec<serde_json::Value> = self
            .variants
            .iter()
            .zip(&self.mesh_laws)
            .map(|((name, dofs, max_step, f_max), meshes)| {
                serde_json::json!({
                    "meshes": meshes.iter().map(|m| m.to_json()).collect::<Vec<_>>(),
                    "name": name,
                    "dofs": dofs,
                    "highest_natural_frequency_hz": f_max,
                    "largest_stable_time_step_s": max_step,
                    "stability_margin": max_step / self.time_step_s,
                })
            })
            .collect();
        let defaults: Vec<serde_json::Value> = self
            .reference_defaults
            .iter()
            .map(|d| serde_json::json!({"key": d.key, "source": d.source}))
            .collect();
        serde_json::json!({
            "scenario": scenario,
            "valid": true,
            "cases": self.cases,
            "steps_per_case": self.steps_per_case,
            "time_step_s": self.time_step_s,
            "variants": variants,
            "lane_steps": self.lane_steps,
            "batch_memory_bytes": self.batch_memory_bytes,
            "calibration_lane_steps_per_s": self.calibration_lane_steps_per_s,
            "expected_wall_s": self.expected_wall_s,
            "notes": self.notes,
            "reference_defaults": defaults,
        })
    }
}

/// What a short run of one variant's lanes measured.
struct Probe {
    variant: String,
    lane_steps_per_s: f64,
    /// Steps of one block of `width` lanes on one thread, per second.
    block_steps_per_s: f64,
    /// Each case's excitation (its wind synthesised, its file read and resampled), set up
    /// before its lanes run: most of a file-driven study's time.
    setup_s_per_case: f64,
}

/// Times `cases` of variant `v` set up and then solved for `short`'s steps.
fn probe(
    short: &Prepared,
    prep: &Prepared,
    v: &super::prepare::VariantModel,
    cases: &[Case],
    pool: &rayon::ThreadPool,
    width: usize,
    threads: usize,
) -> Probe {
    let t_setup = Instant::now();
    let setups: Vec<LaneSetup> = cases
        .iter()
        .filter_map(|c| lane_setup(prep, v, c).ok())
        .collect();
    let setup_s_per_case = t_setup.elapsed().as_secs_f64() / cases.len().max(1) as f64;
    let flags = vec![false; setups.len()];
    let t0 = Instant::now();
    let progress = Progress::hidden();
    if !setups.is_empty() {
        pool.install(|| solve_lanes(short, v, &setups, &flags, Precision::F64, &progress));
    }
    let probe_s = t0.elapsed().as_secs_f64().max(1e-9);
    let steps = short.plan.steps;
    // A probe of fewer lanes than the threads' blocks hold runs partial blocks, which cost
    // what full ones do: its rounds of one block per thread are what it timed.
    let rounds = setups.len().div_ceil(width).div_ceil(threads).max(1);
    Probe {
        variant: v.name.clone(),
        lane_steps_per_s: (steps * setups.len() as u64) as f64 / probe_s,
        block_steps_per_s: (steps * rounds as u64) as f64 / probe_s,
        setup_s_per_case,
    }
}

/// Validates, then times a short run of a few lanes to estimate the whole study's wall time.
pub fn check(
    scenario: Option<&str>,
    overrides: &[(String, String)],
    threads: Option<usize>,
) -> Result<CheckReport> {
    // A run prepares the study as `check` does (its variants assembled, their operating points
    // and static deflections solved): timed here, it is most of a small study's time.
    let t_prepare = Instant::now();
    let prep = prepare(scenario, overrides, None, None)?;
    let prepare_s = t_prepare.elapsed().as_secs_f64();
    let (pool, threads) = worker_pool(threads)?;
    let v = prep
        .variants
        .iter()
        .max_by_key(|v| v.model.program.dofs.len())
        .expect("a study has a variant");
    let blocks = prep.cases.variant_blocks();
    // The probe runs in f64, and so is the estimate's block width.
    let width = solve::cpu::block_width(Precision::F64);
    // Long enough (about 0.1 s of a block) that the timer's noise is small beside it.
    let steps = 20_000.min(prep.plan.steps);
    let mut short = Prepared {
        series_files: vec![],
        study: prep.study.clone(),
        variants: vec![],
        cases: CaseSet::select(prep.cases.matrix().clone(), &Selector::nothing()),
        series: Selector::nothing(),
        plan: prep.plan.clone(),
        wind_samples: prep.wind_samples,
        drawn: vec![],
        draws: vec![],
        uncertain_enters: vec![],
    };
    short.plan.steps = steps;
    // In the run's chunks: every chunk ends with the lanes' partial reductions handed over,
    // which a probe of one chunk left out (it timed 20,000 steps 1.6 to 2 times faster than
    // the runs).
    short.plan.chunk_steps = prep.plan.chunk_steps.min(steps as u32);
    // Each variant probed on its own: a study's variants differ in their state counts, and
    // timing only the largest overestimated a study of mixed ones by 1.7x.
    let mut probes: Vec<Probe> = vec![];
    for (name, range) in &blocks {
        let Some(variant) = prep.variants.iter().find(|x| *x.name == **name) else {
            continue;
        };
        let cases: Vec<Case> = range
            .clone()
            .take(width * threads)
            .map(|k| prep.cases.get(k))
            .collect();
        probes.push(probe(&short, &prep, variant, &cases, &pool, width, threads));
    }
    let rate = probes
        .iter()
        .find(|p| *p.variant == *v.name)
        .map_or(0.0, |p| p.lane_steps_per_s);
    let lane_steps = prep.plan.steps * prep.cases.len() as u64;
    // Lanes run in blocks of `width` and a batch's blocks share the threads: a batch costs its
    // blocks' work over the threads, and at least its longest block; partial blocks cost a
    // whole one. Variants are blocks of consecutive cases, so a batch's share of each is an
    // overlap of ranges: counted batch by batch without listing the cases.
    let mut expected_wall_s = prepare_s;
    // The run's batches: `run.batch_lanes`, capped by their work.
    let (n, per_batch) = (prep.cases.len(), super::batches::sized_batch_lanes(&prep));
    for start in (0..n).step_by(per_batch.max(1)) {
        let end = (start + per_batch).min(n);
        let (mut work_s, mut longest_s) = (0.0f64, 0.0f64);
        for (name, r) in &blocks {
            let Some(p) = probes.iter().find(|p| *p.variant == **name) else {
                continue;
            };
            let lanes = r.end.min(end).saturating_sub(r.start.max(start));
            if lanes == 0 {
                continue;
            }
            let block_s = prep.plan.steps as f64 / p.block_steps_per_s.max(1e-9);
            work_s += lanes.div_ceil(width) as f64 * block_s + lanes as f64 * p.setup_s_per_case;
            longest_s = longest_s.max(block_s);
        }
        expected_wall_s += (work_s / threads as f64).max(longest_s);
    }
    let batch = per_batch.min(prep.cases.len()) as u64;
    let p = &v.model.program;
    let per_lane = 8
        * (6 * p.n_state()
            + 4 * p.channels.len()
            + 2 * p.n_ldd_bins()
            + prep.wind_samples
            + p.dofs.len()) as u64;
    Ok(CheckReport {
        cases: prep.cases.len(),
        steps_per_case: prep.plan.steps,
        variants: prep
            .variants
            .iter()
            .map(|v| {
                (
                    v.name.clone(),
                    v.model.program.dofs.len(),
                    v.max_step_s,
                    v.max_frequency_hz,
                )
            })
            .collect(),
        mesh_laws: prep
            .variants
            .iter()
            .map(|v| v.model.mesh_laws.clone())
            .collect(),
        time_step_s: prep.study.base.study.time_step_s,
        lane_steps,
        batch_memory_bytes: batch * per_lane,
        calibration_lane_steps_per_s: rate,
        expected_wall_s,
        notes: {
            let mut notes = prep.aliasing_notices(false);
            if let (
                Some(file),
                crate::scenario::WindModel::File {
                    hub_loads: Some(h), ..
                },
            ) = (prep.series_files.first(), &prep.study.base.wind.model)
            {
                notes.push(crate::excitation::decoupled::describe_hub_loads(file, h)?);
            }
            notes.extend(crate::fatigue::events::describe_spectrum(&prep.study.base));
            notes.extend(blade_shares(&prep.study.base));
            notes.extend(uncertain_notes(&prep));
            notes
        },
        reference_defaults: prep.study.reference_defaults.clone(),
    })
}

/// The blades' thrust shares a study's main shaft takes, in words, where it takes any.
fn blade_shares(study: &crate::scenario::Study) -> Option<String> {
    let r = study.rotor_support.as_ref()?;
    if r.aero_imbalance == 0.0 && r.wind_shear_exponent == 0.0 {
        return None;
    }
    let radius = r.thrust_radius_fraction * study.turbine.rotor_radius_m;
    let shear = match r.hub_height_m {
        Some(h) if r.wind_shear_exponent > 0.0 => format!(
            "a power-law shear alpha {} at hub height {h} m (a tilt moment of about {:.3} T r and its 3P)",
            r.wind_shear_exponent,
            r.wind_shear_exponent * radius / h
        ),
        _ => "a uniform wind".into(),
    };
    Some(format!(
        "blades' thrust shares: blade 1 carries {} % more thrust than each other blade (a 1P of \
         {:.4} T r), {shear}; each blade's share at {radius:.2} m from the hub, channels \
         hub_moment_{{y,z}}_nm",
        100.0 * r.aero_imbalance,
        r.aero_imbalance / (3.0 + r.aero_imbalance)
    ))
}

/// What `[uncertain]` does to the run: each key's distribution and ends, and the programs the
/// draws make.
fn uncertain_notes(prep: &Prepared) -> Vec<String> {
    let keys = &prep.study.uncertain;
    if keys.is_empty() {
        return vec![];
    }
    let seeds = prep.drawn.len() / prep.variants.len().max(1);
    let mut out = vec![format!(
        "uncertain: {} key(s) drawn once per seed; each seed's draws run as that seed's own LaneProgram per variant ({} programs for {seeds} seeds), so a batch's lanes are solved in groups of one seed and variant",
        keys.len(),
        prep.drawn.len()
    )];
    for (k, enters) in keys.iter().zip(&prep.uncertain_enters) {
        let (lo, hi) = k.distribution.ends();
        let enters = if enters.is_empty() {
            "enters no variant's model, so it changes nothing".to_string()
        } else {
            format!("enters {}", enters.join(", "))
        };
        out.push(format!(
            "uncertain `{}` [{}]: {}; {enters}; the verdict reads its changes at {lo} and {hi}",
            k.key,
            k.unit,
            k.distribution.describe()
        ));
    }
    out
}
