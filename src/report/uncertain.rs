//! The report's section on `[uncertain]`: the HSS pinion root's and every shaft DEL's change
//! against the keys that tie it most, seed by seed, with the least-squares line the verdict
//! reads the keys' ends from.

use super::data::RunData;
use super::page::Page;
use super::plots;
use crate::error::Result;
use crate::fatigue::sensitivity::SEEDS_FOR_INDEX;
use crate::output::layout::RunFolder;
use crate::output::read::{number, read_table, text};
use std::collections::BTreeMap;

/// Keys drawn per change.
const KEYS_DRAWN: usize = 2;

/// (design, variant, component, mode).
type Change = (String, String, String, String);

pub(super) fn uncertain(d: &RunData, page: &mut Page) -> Result<()> {
    let run = RunFolder::whole(&d.dir);
    // Folders, not files: a sharded run's parts hold their draws as part=I/.
    let (sens_path, draws_path, seeds_path) = (
        run.table_dir("sensitivity"),
        run.table_dir("draws"),
        run.table_dir("lifetime_seeds"),
    );
    if !sens_path.exists() {
        return Ok(());
    }
    let mut draws: BTreeMap<String, BTreeMap<i64, f64>> = BTreeMap::new();
    let t = read_table(&draws_path)?;
    for (i, r) in t.rows.iter().enumerate() {
        let seed = number(r, "seed", &draws_path, i)?.unwrap_or(0.0) as i64;
        let value = number(r, "value", &draws_path, i)?.unwrap_or(f64::NAN);
        draws
            .entry(text(r, "key", &draws_path, i)?)
            .or_default()
            .insert(seed, value);
    }
    let mut loads: BTreeMap<Change, BTreeMap<i64, f64>> = BTreeMap::new();
    let t = read_table(&seeds_path)?;
    for (i, r) in t.rows.iter().enumerate() {
        let key = (
            text(r, "design", &seeds_path, i)?,
            text(r, "variant", &seeds_path, i)?,
            text(r, "component", &seeds_path, i)?,
            text(r, "mode", &seeds_path, i)?,
        );
        let seed = number(r, "seed", &seeds_path, i)?.unwrap_or(0.0) as i64;
        let load = number(r, "equivalent_load", &seeds_path, i)?.unwrap_or(f64::NAN);
        loads.entry(key).or_default().insert(seed, load);
    }
    // Per change its rows, each (key, influence, (low, change), (high, change)).
    type Row = (String, f64, (f64, f64), (f64, f64));
    let mut by_change: BTreeMap<Change, Vec<Row>> = BTreeMap::new();
    let mut ranked_by_index = false;
    let t = read_table(&sens_path)?;
    for (i, r) in t.rows.iter().enumerate() {
        let change = (
            text(r, "design", &sens_path, i)?,
            text(r, "variant", &sens_path, i)?,
            text(r, "component", &sens_path, i)?,
            text(r, "mode", &sens_path, i)?,
        );
        if !(change.2 == "hss_pinion" && change.3 == "gear_root" || change.3 == "shaft_del") {
            continue;
        }
        let get = |k: &str| number(r, k, &sens_path, i);
        if !matches!(
            r.get("enters_model"),
            Some(parquet::record::Field::Bool(true))
        ) {
            continue;
        }
        let seeds = get("seeds")?.unwrap_or(0.0) as usize;
        ranked_by_index = seeds >= SEEDS_FOR_INDEX;
        let influence = if ranked_by_index {
            get("first_order_index")?.unwrap_or(0.0)
        } else {
            get("partial_rank_correlation")?.map_or(0.0, f64::abs)
        };
        let (Some(lo), Some(hi)) = (get("change_at_low_pct")?, get("change_at_high_pct")?) else {
            continue;
        };
        by_change.entry(change).or_default().push((
            text(r, "key", &sens_path, i)?,
            influence,
            (get("low_value")?.unwrap_or(f64::NAN), lo),
            (get("high_value")?.unwrap_or(f64::NAN), hi),
        ));
    }
    if by_change.is_empty() {
        page.note(
            "uncertain",
            "The sensitivity table has no HSS pinion root or shaft DEL change with a line to draw (three seeds are needed).",
        );
        return Ok(());
    }
    page.note(
        "uncertain",
        &format!(
            "Each change of the HSS pinion root's T_eq and of every shaft's DEL against {} seed by seed (ln of the design's equivalent load over {}'s, as a percent change), against the two keys that tie it most ({}); the line is the joint least-squares fit the verdict reads at each key's ends (the other keys at their means). Every change against every key: RUN/sensitivity.",
            d.baseline,
            d.baseline,
            if ranked_by_index {
                "by first-order index"
            } else {
                "by partial rank correlation: too few seeds for the index"
            }
        ),
    );
    page.push("uncertain", "<div class=\"grid grid2\">\n");
    for ((design, variant, component, mode), mut rows) in by_change {
        let base = (
            d.baseline.clone(),
            variant.clone(),
            component.clone(),
            mode.clone(),
        );
        let (Some(mine), Some(theirs)) = (
            loads.get(&(
                design.clone(),
                variant.clone(),
                component.clone(),
                mode.clone(),
            )),
            loads.get(&base),
        ) else {
            continue;
        };
        rows.sort_by(|a, b| b.1.total_cmp(&a.1));
        for (key, _, (lo, at_lo), (hi, at_hi)) in rows.into_iter().take(KEYS_DRAWN) {
            let Some(values) = draws.get(&key) else {
                continue;
            };
            let mut points = vec![];
            let mut titles = vec![];
            for (seed, x) in values {
                if let (Some(a), Some(b)) = (mine.get(seed), theirs.get(seed)) {
                    if *a > 0.0 && *b > 0.0 {
                        let change = 100.0 * (a / b).ln().exp_m1();
                        points.push((*x, change));
                        titles.push(format!("seed {seed}: {key} = {x}, change {change:.4} %"));
                    }
                }
            }
            let what = if mode == "shaft_del" {
                format!("{component} DEL")
            } else {
                "HSS pinion root T_eq".to_string()
            };
            let svg = plots::scatter(
                &format!("{variant} {design} {what}"),
                (&key, "change against the baseline (%)"),
                &points,
                ("per seed", titles),
                Some(("least squares", vec![(lo, at_lo), (hi, at_hi)])),
            );
            page.figure(
                "uncertain",
                &svg,
                &format!("{variant} {design}: the change of the {what} against {key}, per seed."),
            );
        }
    }
    page.push("uncertain", "</div>\n");
    Ok(())
}
