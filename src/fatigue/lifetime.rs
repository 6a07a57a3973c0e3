//! Lifetime damage per design, variant and component: each case's damage scaled from its record
//! to its share of the design life, summed over the wind bins, with the spread over seeds.
//!
//! Seed s is one realisation of the whole wind climate: its lifetime damage is
//! D_s = sum over wind bins b of w_b (T_life A / T_record) D(b, s), with w_b the bin's
//! probability (or equal weights when the study lists wind speeds without bins), T_life the
//! design life and A the availability. The estimate is the mean of D_s over the seeds and its
//! 95 % confidence interval is Student's t interval of that mean, mean +- t(0.975, n - 1) s / sqrt(n),
//! which needs two seeds at least (one seed reports none, not a zero-width interval).
//!
//! Shaft DELs are combined as MLife does, damage-consistently, not as a mean of DELs:
//! DEL_life,s = (sum_b w_b sum n S^m / sum_b w_b N_eq,b)^(1/m); the factor T_life A / T_record is
//! common to numerator and denominator and cancels.

use super::assess::DamageRow;
use std::collections::BTreeMap;

/// What lifetime weighting needs of a case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseWeight {
    /// Orders the lifetime table's groups (by their smallest id), whatever order the cases come in.
    pub case_id: String,
    pub design: String,
    pub variant: String,
    pub wind_speed_mps: f64,
    pub seed: u64,
    /// The wind bin's probability; None when the study gives wind speeds without bins.
    pub probability: Option<f64>,
    /// `none` for normal production; fault and manoeuvre cases are rated per case only.
    pub fault: String,
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LifetimeSettings {
    pub design_life_years: f64,
    pub availability: f64,
    /// The statistics window of every case, s.
    pub record_s: f64,
}

impl LifetimeSettings {
    /// Design-life seconds of production per second of record.
    pub fn time_factor(&self) -> f64 {
        self.design_life_years * 365.25 * 86_400.0 * self.availability / self.record_s
    }
}

/// One row of lifetime.parquet.
#[derive(Debug, Clone, PartialEq)]
pub struct LifetimeRow {
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: String,
    pub exponent: f64,
    pub unit: String,
    /// Mean over seeds of the lifetime damage; none for shaft DELs.
    pub damage: Option<f64>,
    /// 95 % interval of `damage`, or of `equivalent_load` for shaft DELs; none with one seed.
    pub ci_low: Option<f64>,
    pub ci_high: Option<f64>,
    /// Lifetime equivalent load (mean over seeds): damage-consistent T_eq / P_eq over the
    /// lifetime cycles, or the lifetime DEL.
    pub equivalent_load: f64,
    /// Seeds with every wind bin of the design and variant present.
    pub seeds: usize,
    /// Change of `damage` (of the DEL for shafts) against the baseline design, same variant.
    pub change_vs_baseline_pct: Option<f64>,
}

/// Student's t quantile t(0.975, dof), from tables to 4 digits; 1.96 beyond 120.
pub fn t975(dof: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => f64::NAN,
        d if d <= 30 => T[d - 1],
        d if d <= 40 => 2.042 + (2.021 - 2.042) * (d - 30) as f64 / 10.0,
        d if d <= 60 => 2.021 + (2.000 - 2.021) * (d - 40) as f64 / 20.0,
        d if d <= 120 => 2.000 + (1.980 - 2.000) * (d - 60) as f64 / 60.0,
        _ => 1.960,
    }
}

/// Mean and 95 % interval of per-seed values.
pub fn mean_and_interval(values: &[f64]) -> (f64, Option<(f64, f64)>) {
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n.max(1) as f64;
    if n < 2 {
        return (mean, None);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let half = t975(n - 1) * (var / n as f64).sqrt();
    (mean, Some((mean - half, mean + half)))
}

/// What lifetime weighting keeps of a component's damage row: its equivalent load, its cycles
/// (N_eq for shaft DELs) and its damage, so that a case costs a few numbers per component rather
/// than its rows (a 10,000-case study keeps them all until the end).
type Cell = [f64; 3];

/// The (component, mode) rows of one design and variant, in the order every case gives them.
#[derive(Debug, Clone, PartialEq)]
struct Key {
    component: String,
    mode: &'static str,
    exponent: f64,
    unit: String,
}

#[derive(Default)]
struct Group {
    /// The smallest case id of the group: groups are reported in that order, whatever order the
    /// cases came in.
    first_case: String,
    keys: Option<Vec<Key>>,
    /// (wind speed, bin probability) of every bin seen.
    bins: Vec<(f64, Option<f64>)>,
    /// Per (seed, wind speed bits): the case's cells, or none when it failed or diverged.
    cells: BTreeMap<(u64, u64), Option<Box<[Cell]>>>,
}

/// The lifetime tables, accumulated case by case in any order: the result depends on the set of
/// cases only, so that one run, its shards and a resumed run sum alike to the last bit.
#[derive(Default)]
pub struct Lifetime {
    groups: BTreeMap<(String, String), Group>,
}

impl Lifetime {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one case; `damage` is absent for a case that failed or diverged, which leaves its
    /// seed incomplete.
    pub fn add(&mut self, case: &CaseWeight, damage: Option<&[DamageRow]>) {
        // The climate is normal production: how often a fault or manoeuvre happens over a life
        // is not in the study, so their cases stay out of the weighting (damage.parquet rates
        // them).
        if case.fault != "none" {
            return;
        }
        let g = self
            .groups
            .entry((case.design.clone(), case.variant.clone()))
            .or_default();
        if g.first_case.is_empty() || case.case_id < g.first_case {
            g.first_case = case.case_id.clone();
        }
        if !g.bins.iter().any(|(w, _)| *w == case.wind_speed_mps) {
            g.bins.push((case.wind_speed_mps, case.probability));
        }
        let cells = damage.and_then(|rows| {
            let keys = g.keys.get_or_insert_with(|| {
                rows.iter()
                    .map(|r| Key {
                        component: r.component.clone(),
                        mode: r.mode,
                        exponent: r.exponent,
                        unit: r.unit.clone(),
                    })
                    .collect()
            });
            // A case whose rows differ from the group's is not comparable: it counts as missing.
            let same = keys.len() == rows.len()
                && keys
                    .iter()
                    .zip(rows)
                    .all(|(k, r)| k.component == r.component && k.mode == r.mode);
            same.then(|| {
                rows.iter()
                    .map(|r| {
                        if r.mode == "shaft_del" {
                            [r.equivalent_load, r.equivalent_cycles.unwrap_or(0.0), 0.0]
                        } else {
                            [r.equivalent_load, r.cycles, r.damage.unwrap_or(0.0)]
                        }
                    })
                    .collect()
            })
        });
        g.cells
            .insert((case.seed, case.wind_speed_mps.to_bits()), cells);
    }

    /// The lifetime rows of every design and variant, with the change against `baseline`.
    pub fn rows(&self, settings: &LifetimeSettings, baseline: &str) -> Vec<LifetimeRow> {
        let factor = settings.time_factor();
        let mut groups: Vec<(&(String, String), &Group)> = self.groups.iter().collect();
        groups.sort_by(|a, b| a.1.first_case.cmp(&b.1.first_case));
        let mut rows = vec![];
        for ((design, variant), g) in groups {
            let Some(keys) = &g.keys else { continue };
            // Bin weights: the bins' probabilities, or equal; summed in wind-speed order.
            let n = g.bins.len() as f64;
            let mut w: Vec<(f64, f64)> = g
                .bins
                .iter()
                .map(|&(ws, p)| (ws, p.unwrap_or(1.0 / n)))
                .collect();
            w.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut seeds: Vec<u64> = g.cells.keys().map(|k| k.0).collect();
            seeds.dedup();
            for (k, t) in keys.iter().enumerate() {
                let mut values = vec![];
                let mut loads = vec![];
                for &seed in &seeds {
                    // This seed's cell of every wind bin, or the seed is incomplete.
                    let per_bin: Option<Vec<(f64, Cell)>> = w
                        .iter()
                        .map(|&(ws, wb)| {
                            g.cells
                                .get(&(seed, ws.to_bits()))
                                .and_then(|c| c.as_ref())
                                .map(|c| (wb, c[k]))
                        })
                        .collect();
                    let Some(per_bin) = per_bin else { continue };
                    let p = t.exponent;
                    let (num, den) = per_bin.iter().fold((0.0, 0.0), |(a, b), (wb, c)| {
                        (a + wb * c[0].powf(p) * c[1], b + wb * c[1])
                    });
                    let load = if den > 0.0 {
                        (num / den).powf(1.0 / p)
                    } else {
                        0.0
                    };
                    loads.push(load);
                    if t.mode == "shaft_del" {
                        values.push(load);
                    } else {
                        values.push(per_bin.iter().map(|(wb, c)| wb * factor * c[2]).sum());
                    }
                }
                let (mean, ci) = mean_and_interval(&values);
                let load = loads.iter().sum::<f64>() / loads.len().max(1) as f64;
                let shaft = t.mode == "shaft_del";
                rows.push(LifetimeRow {
                    design: design.clone(),
                    variant: variant.clone(),
                    component: t.component.clone(),
                    mode: t.mode.to_string(),
                    exponent: t.exponent,
                    unit: t.unit.clone(),
                    damage: (!shaft && !values.is_empty()).then_some(mean),
                    ci_low: ci.map(|c| c.0),
                    ci_high: ci.map(|c| c.1),
                    equivalent_load: load,
                    seeds: values.len(),
                    change_vs_baseline_pct: None,
                });
            }
        }
        // Against the baseline design of the same variant, component and mode.
        let snapshot = rows.clone();
        for r in rows.iter_mut() {
            let base = snapshot.iter().find(|b| {
                b.design == baseline
                    && b.variant == r.variant
                    && b.component == r.component
                    && b.mode == r.mode
            });
            let value = |x: &LifetimeRow| {
                if x.mode == "shaft_del" {
                    Some(x.equivalent_load).filter(|_| x.seeds > 0)
                } else {
                    x.damage
                }
            };
            r.change_vs_baseline_pct = match (base.and_then(value), value(r)) {
                (Some(b), Some(v)) if b > 0.0 => Some(100.0 * (v / b - 1.0)),
                _ => None,
            };
        }
        rows
    }
}

/// Lifetime rows from every case's damage rows; `damage[i]` belongs to `cases[i]`.
pub fn lifetime(
    cases: &[CaseWeight],
    damage: &[Option<Vec<DamageRow>>],
    settings: &LifetimeSettings,
    baseline: &str,
) -> Vec<LifetimeRow> {
    let mut l = Lifetime::new();
    for (c, d) in cases.iter().zip(damage) {
        l.add(c, d.as_deref());
    }
    l.rows(settings, baseline)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(component: &str, mode: &'static str, damage: f64) -> DamageRow {
        DamageRow {
            component: component.into(),
            mode,
            exponent: 3.0,
            equivalent_load: 1.0,
            unit: "N".into(),
            cycles: 1.0,
            damage: Some(damage),
            equivalent_cycles: None,
        }
    }

    fn case(design: &str, ws: f64, seed: u64, p: Option<f64>) -> CaseWeight {
        CaseWeight {
            case_id: format!("{design}-ws{ws}-s{seed}-{}", p.unwrap_or(0.0)),
            design: design.into(),
            variant: "DT1".into(),
            wind_speed_mps: ws,
            seed,
            probability: p,
            fault: "none".into(),
        }
    }

    #[test]
    fn the_weights_are_the_bin_probabilities() {
        // Two bins with probabilities 0.3 and 0.7, one seed: D = T (0.3 d1 + 0.7 d2).
        let cases = vec![
            case("LC0", 8.0, 1, Some(0.3)),
            case("LC0", 12.0, 1, Some(0.7)),
        ];
        let damage = vec![
            Some(vec![row("hs_a", "bearing", 2e-9)]),
            Some(vec![row("hs_a", "bearing", 5e-9)]),
        ];
        let s = LifetimeSettings {
            design_life_years: 20.0,
            availability: 0.95,
            record_s: 600.0,
        };
        let out = lifetime(&cases, &damage, &s, "LC0");
        let t = 20.0 * 365.25 * 86400.0 * 0.95 / 600.0;
        let want = t * (0.3 * 2e-9 + 0.7 * 5e-9);
        assert!((out[0].damage.unwrap() / want - 1.0).abs() < 1e-12);
        // One seed: no interval, rather than one of zero width.
        assert_eq!(
            (out[0].ci_low, out[0].ci_high, out[0].seeds),
            (None, None, 1)
        );
        assert_eq!(out[0].change_vs_baseline_pct, Some(0.0));
    }

    #[test]
    fn seeds_give_a_student_t_interval_and_the_baseline_a_change() {
        // Three seeds of LC0 and LC1 at one bin; LC1 damages twice as much.
        let mut cases = vec![];
        let mut damage = vec![];
        for (d, k) in [("LC0", 1.0), ("LC1", 2.0)] {
            for (seed, v) in [(1, 1.0), (2, 2.0), (3, 3.0)] {
                cases.push(case(d, 10.0, seed, None));
                damage.push(Some(vec![row("hss_pinion", "gear_root", k * v * 1e-9)]));
            }
        }
        let s = LifetimeSettings {
            design_life_years: 1.0,
            availability: 1.0,
            record_s: 365.25 * 86400.0,
        };
        let out = lifetime(&cases, &damage, &s, "LC0");
        let lc0 = &out[0];
        // mean 2e-9, sample sd 1e-9, t(0.975, 2) = 4.303: 2e-9 +- 4.303e-9 / sqrt(3).
        assert!((lc0.damage.unwrap() - 2e-9).abs() < 1e-21);
        let half = 4.303e-9 / 3f64.sqrt();
        assert!((lc0.ci_high.unwrap() - (2e-9 + half)).abs() < 1e-18);
        assert!((lc0.ci_low.unwrap() - (2e-9 - half)).abs() < 1e-18);
        assert!((out[1].change_vs_baseline_pct.unwrap() - 100.0).abs() < 1e-9);
    }

    #[test]
    fn fault_cases_stay_out_of_the_lifetime() {
        let mut stop = case("LC0", 8.0, 1, None);
        stop.fault = "estop".into();
        let cases = vec![case("LC0", 8.0, 1, None), stop];
        let damage = vec![
            Some(vec![row("x", "bearing", 1.0)]),
            Some(vec![row("x", "bearing", 100.0)]),
        ];
        let s = LifetimeSettings {
            design_life_years: 1.0,
            availability: 1.0,
            record_s: 365.25 * 86400.0,
        };
        let out = lifetime(&cases, &damage, &s, "LC0");
        assert_eq!(out.len(), 1);
        assert!((out[0].damage.unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_missing_case_drops_its_seed_only() {
        let cases = vec![
            case("LC0", 8.0, 1, None),
            case("LC0", 12.0, 1, None),
            case("LC0", 8.0, 2, None),
            case("LC0", 12.0, 2, None),
        ];
        let damage = vec![
            Some(vec![row("x", "bearing", 1.0)]),
            Some(vec![row("x", "bearing", 1.0)]),
            Some(vec![row("x", "bearing", 1.0)]),
            None,
        ];
        let s = LifetimeSettings {
            design_life_years: 1.0,
            availability: 1.0,
            record_s: 365.25 * 86400.0,
        };
        let out = lifetime(&cases, &damage, &s, "LC0");
        assert_eq!(out[0].seeds, 1);
        assert!((out[0].damage.unwrap() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_lifetime_del_is_damage_consistent() {
        // Two bins, p = 1/2 each, DELs 1 and 2 at m = 4 over equal N_eq: the lifetime DEL is
        // ((1 + 16) / 2)^(1/4) = 1.7075, not the mean 1.5 (reference 6.2's weighting point).
        let cases = vec![
            case("LC0", 8.0, 1, Some(0.5)),
            case("LC0", 12.0, 1, Some(0.5)),
        ];
        let del = |v: f64| DamageRow {
            component: "lss".into(),
            mode: "shaft_del",
            exponent: 4.0,
            equivalent_load: v,
            unit: "N m".into(),
            cycles: 10.0,
            damage: None,
            equivalent_cycles: Some(600.0),
        };
        let damage = vec![Some(vec![del(1.0)]), Some(vec![del(2.0)])];
        let s = LifetimeSettings {
            design_life_years: 20.0,
            availability: 1.0,
            record_s: 600.0,
        };
        let out = lifetime(&cases, &damage, &s, "LC0");
        assert!((out[0].equivalent_load - 8.5f64.powf(0.25)).abs() < 1e-12);
        assert_eq!(out[0].damage, None);
    }
}
