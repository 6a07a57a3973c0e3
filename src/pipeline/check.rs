//! `drivelanes check`: a study validated, then a short run of a few lanes timed to estimate the
//! whole study's wall time and memory.

use super::lanes::{lane_setup, solve_lanes, LaneSetup, Progress};
use super::{prepare, Prepared};
use crate::error::Result;
use crate::scenario::{Case, CaseSet, Selector};
use crate::solve::{self, Precision};
use std::time::Instant;

/// What `drivelanes check` reports.
pub struct CheckReport {
    pub cases: usize,
    pub steps_per_case: u64,
    pub variants: Vec<(String, usize, f64, f64)>, // name, DOFs, max step, highest frequency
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
            .map(|(name, dofs, max_step, f_max)| {
                serde_json::json!({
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

/// Validates, then times a short run of a few lanes to estimate the whole study's wall time.
pub fn check(
    scenario: Option<&str>,
    overrides: &[(String, String)],
    threads: Option<usize>,
) -> Result<CheckReport> {
    let prep = prepare(scenario, overrides, None, None)?;
    let (pool, threads) = super::worker_pool(threads)?;
    let v = prep
        .variants
        .iter()
        .max_by_key(|v| v.model.program.dofs.len())
        .expect("a study has a variant");
    let blocks = prep.cases.variant_blocks();
    // The probe runs in f64, and so is the estimate's block width.
    let width = solve::cpu::block_width(Precision::F64);
    let probe: Vec<Case> = blocks
        .iter()
        .filter(|(name, _)| **name == *v.name)
        .flat_map(|(_, r)| r.clone())
        .take(width * threads)
        .map(|k| prep.cases.get(k))
        .collect();
    let setups: Vec<LaneSetup> = probe
        .iter()
        .filter_map(|c| lane_setup(&prep, v, c).ok())
        .collect();
    let steps = 4000.min(prep.plan.steps);
    let mut short = Prepared {
        series_files: vec![],
        study: prep.study.clone(),
        variants: vec![],
        cases: CaseSet::select(prep.cases.matrix().clone(), &Selector::nothing()),
        series: Selector::nothing(),
        plan: prep.plan.clone(),
        wind_samples: prep.wind_samples,
    };
    short.plan.steps = steps;
    short.plan.chunk_steps = steps as u32;
    let flags = vec![false; setups.len()];
    let t0 = Instant::now();
    let progress = Progress::hidden();
    if !setups.is_empty() {
        pool.install(|| solve_lanes(&short, v, &setups, &flags, Precision::F64, &progress));
    }
    let rate = (steps * setups.len() as u64) as f64 / t0.elapsed().as_secs_f64().max(1e-9);
    let lane_steps = prep.plan.steps * prep.cases.len() as u64;
    // Lanes run in blocks of `width` and a batch's blocks share the threads, so a batch costs
    // ceil(blocks / threads) rounds of one block per thread; partial blocks cost a whole one.
    let block_rate = rate / (width * threads) as f64; // block-steps per second per thread
                                                      // Variants are blocks of consecutive cases, so a batch's share of each is an overlap of
                                                      // ranges: counted batch by batch without listing the cases.
    let mut rounds = 0u64;
    let (n, per_batch) = (prep.cases.len(), prep.study.base.run.batch_lanes as usize);
    for start in (0..n).step_by(per_batch.max(1)) {
        let end = (start + per_batch).min(n);
        let lanes: usize = blocks
            .iter()
            .map(|(_, r)| {
                r.end
                    .min(end)
                    .saturating_sub(r.start.max(start))
                    .div_ceil(width)
            })
            .sum();
        rounds += lanes.div_ceil(threads) as u64;
    }
    let expected_wall_s = rounds as f64 * prep.plan.steps as f64 / block_rate.max(1e-9);
    let batch = (prep.study.base.run.batch_lanes as usize).min(prep.cases.len()) as u64;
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
            notes
        },
        reference_defaults: prep.study.reference_defaults.clone(),
    })
}
