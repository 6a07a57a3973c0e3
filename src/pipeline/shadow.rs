//! The f32 shadow check: a few cases of an f32 run solved again in f64, so that the verdict
//! can mark the changes f32 does not resolve.

use super::lanes::solve_cases;
use super::prepare::{lifetime_settings, Prepared};
use crate::error::Result;
use crate::fatigue::assess::{self, DamageRow};
use crate::fatigue::lifetime::LifetimeTables;
use crate::scenario::Case;
use crate::solve::Precision;

/// The shadow cases of an f32 run: the first seed at the median wind bin, every design and
/// variant, in normal production. One bin of one seed is enough because what is measured is
/// the precision's error on a change between designs of one wind, not the wind's spread.
pub(super) fn shadow_cases(prep: &Prepared) -> Vec<Case> {
    let m = prep.cases.matrix();
    let production = || prep.cases.indices().filter(|&i| m.is_production(i));
    let Some(seed) = production().map(|i| m.seed_of(i)).min() else {
        return vec![];
    };
    // The distinct wind speeds, kept sorted as they are met.
    let mut winds: Vec<f64> = vec![];
    for w in production().map(|i| m.wind_at(i)) {
        if let Err(at) = winds.binary_search_by(|x| x.total_cmp(&w)) {
            winds.insert(at, w);
        }
    }
    let wind = winds[winds.len() / 2];
    production()
        .filter(|&i| m.seed_of(i) == seed && m.wind_at(i) == wind)
        .map(|i| m.case(i))
        .collect()
}

/// Solves the shadow cases again in f64 on the CPU and sets every lifetime row's precision
/// noise: what the run's precision made of its change against the baseline on those cases.
/// Returns the number of shadow cases solved.
pub(super) fn mark_precision(
    prep: &Prepared,
    shadow: &[Case],
    run_rows: &std::collections::HashMap<String, Vec<DamageRow>>,
    baseline: &str,
    lifetime: &mut LifetimeTables,
) -> Result<usize> {
    use crate::fatigue::verdict::{precision_noise, ShadowLoads};
    let record_s = lifetime_settings(prep).record_s;
    let mut loads = ShadowLoads::new();
    let mut variants: Vec<&str> = shadow.iter().map(|c| &*c.variant).collect();
    variants.dedup();
    let mut solved = 0;
    for name in variants {
        let cases: Vec<Case> = shadow
            .iter()
            .filter(|c| &*c.variant == name && run_rows.contains_key(&c.id))
            .cloned()
            .collect();
        let results = solve_cases(prep, name, &cases, false, Precision::F64)?;
        solved += cases.len();
        for (c, r) in cases.iter().zip(&results) {
            if r.diverged_at_step.is_some() || r.rainflow_broken {
                continue;
            }
            let v = prep.model_of(c);
            let f64_rows =
                assess::case_damage(&v.model, &v.study.fatigue, &v.rainflow, r, record_s);
            for (a, b) in run_rows[&c.id].iter().zip(&f64_rows) {
                if a.component == b.component && a.mode == b.mode {
                    loads.insert(
                        (
                            c.design.to_string(),
                            c.variant.to_string(),
                            a.component.clone(),
                            a.mode,
                        ),
                        (a.equivalent_load, b.equivalent_load),
                    );
                }
            }
        }
    }
    let noise = precision_noise(&loads, baseline);
    for r in lifetime.rows.iter_mut().filter(|r| r.design != baseline) {
        let key = (
            r.design.clone(),
            r.variant.clone(),
            r.component.clone(),
            r.mode,
        );
        match noise.get(&key) {
            Some(n) => r.precision_noise_pct = Some(*n),
            None => {
                // Without its shadow the change cannot be said to be resolved.
                r.precision_noise_pct = Some(f64::INFINITY);
                let why = "precision: no shadow case in f64 to measure the f32 error against";
                r.note = Some(match r.note.take() {
                    Some(n) => format!("{n}; {why}"),
                    None => why.into(),
                });
            }
        }
    }
    Ok(solved)
}
