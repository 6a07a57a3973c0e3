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

/// What lifetime weighting takes of a component's damage row: its equivalent load, its cycles
/// (N_eq for shaft DELs) and its damage.
type Cell = [f64; 3];

/// The (component, mode) rows of one design and variant, in the order every case gives them.
#[derive(Debug, Clone, PartialEq)]
struct Key {
    component: String,
    mode: &'static str,
    exponent: f64,
    unit: String,
}

/// One seed's climate sums, bin by bin in ascending wind speed, per component: Miner damage
/// sum_b w_b T D, and the numerator and denominator of its equivalent load.
#[derive(Default)]
struct Seed {
    /// Bins folded in so far; the next one expected.
    next_bin: usize,
    /// A case of the seed failed, diverged or gave other rows: the seed is incomplete.
    broken: bool,
    /// Where the seed's sums start in its group's `sums`, once it has any.
    at: Option<usize>,
    /// Cells that came before an earlier bin of their seed, until it comes.
    waiting: BTreeMap<usize, Option<Box<[Cell]>>>,
}

struct Group {
    /// The smallest case id of the group: groups are reported in that order.
    first_case: String,
    /// (wind speed, weight) per bin, in ascending wind speed: the bins' probabilities, or equal.
    bins: Vec<(f64, f64)>,
    keys: Option<Vec<Key>>,
    seeds: BTreeMap<u64, Seed>,
    /// Every seed's sums, per component, one block for the group: allocated once, when the
    /// first damage rows say how many components there are.
    sums: Vec<[f64; 3]>,
    expected: usize,
    added: usize,
    /// The group's rows once its last case is in (its sums are then dropped).
    folded: Option<Vec<LifetimeRow>>,
}

/// The lifetime tables of a known set of cases, accumulated case by case in any order. Each
/// seed's bins are summed in ascending wind speed whatever order they come in, so that one run,
/// its shards and a resumed run give the same numbers to the last bit. A run in case order (the
/// bins of a seed in order, one group after another) holds one running sum per seed and
/// component of one group at a time, however many cases the study has.
pub struct Lifetime {
    settings: LifetimeSettings,
    groups: BTreeMap<(String, String), Group>,
}

impl Lifetime {
    /// For exactly these cases, each to be added once.
    pub fn expecting<C: std::borrow::Borrow<CaseWeight>>(
        settings: LifetimeSettings,
        cases: impl IntoIterator<Item = C>,
    ) -> Self {
        let mut groups: BTreeMap<(String, String), Group> = BTreeMap::new();
        // The climate is normal production: how often a fault or manoeuvre happens over a life
        // is not in the study, so their cases stay out of the weighting (damage.parquet rates
        // them).
        for c in cases {
            let c = c.borrow();
            if c.fault != "none" {
                continue;
            }
            let g = groups
                .entry((c.design.clone(), c.variant.clone()))
                .or_insert_with(|| Group {
                    first_case: c.case_id.clone(),
                    bins: vec![],
                    keys: None,
                    seeds: BTreeMap::new(),
                    sums: vec![],
                    expected: 0,
                    added: 0,
                    folded: None,
                });
            g.expected += 1;
            if c.case_id < g.first_case {
                g.first_case = c.case_id.clone();
            }
            g.seeds.entry(c.seed).or_default();
            if !g.bins.iter().any(|(w, _)| *w == c.wind_speed_mps) {
                // The probability for now; equal weights are set below once the bins are known.
                g.bins
                    .push((c.wind_speed_mps, c.probability.unwrap_or(f64::NAN)));
            }
        }
        for g in groups.values_mut() {
            let n = g.bins.len() as f64;
            for b in g.bins.iter_mut() {
                if b.1.is_nan() {
                    b.1 = 1.0 / n;
                }
            }
            g.bins.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        Lifetime { settings, groups }
    }

    /// Adds one of the expected cases; `damage` is absent for a case that failed or diverged,
    /// which leaves its seed incomplete.
    pub fn add(&mut self, case: &CaseWeight, damage: Option<&[DamageRow]>) {
        if case.fault != "none" {
            return;
        }
        let factor = self.settings.time_factor();
        let key = (case.design.clone(), case.variant.clone());
        let g = self
            .groups
            .get_mut(&key)
            .unwrap_or_else(|| panic!("case {} was not expected", case.case_id));
        assert!(
            g.folded.is_none(),
            "case {} came after its group was complete",
            case.case_id
        );
        g.added += 1;
        let bin = g
            .bins
            .iter()
            .position(|(w, _)| *w == case.wind_speed_mps)
            .expect("an expected case has an expected bin");
        let cells: Option<Box<[Cell]>> = damage.and_then(|rows| {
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
        let n_seeds = g.seeds.len();
        let seed = g.seeds.entry(case.seed).or_default();
        seed.waiting.insert(bin, cells);
        // Fold in every bin that is now next in line.
        while let Some(cells) = seed.waiting.remove(&seed.next_bin) {
            let wb = g.bins[seed.next_bin].1;
            seed.next_bin += 1;
            let (Some(cells), Some(keys)) = (cells, &g.keys) else {
                seed.broken = true;
                continue;
            };
            if g.sums.is_empty() {
                g.sums = Vec::with_capacity(n_seeds * keys.len());
            }
            let at = *seed.at.get_or_insert_with(|| {
                g.sums.extend(std::iter::repeat_n([0.0; 3], keys.len()));
                g.sums.len() - keys.len()
            });
            for ((sum, c), k) in g.sums[at..at + keys.len()]
                .iter_mut()
                .zip(cells.iter())
                .zip(keys)
            {
                let p = k.exponent;
                sum[0] += wb * factor * c[2];
                sum[1] += wb * c[0].powf(p) * c[1];
                sum[2] += wb * c[1];
            }
        }
        if g.added == g.expected {
            let rows = group_rows(&key.0, &key.1, g);
            g.seeds = BTreeMap::new();
            g.sums = vec![];
            g.folded = Some(rows);
        }
    }

    /// The lifetime rows of every design and variant, with the change against `baseline`.
    pub fn rows(&self, baseline: &str) -> Vec<LifetimeRow> {
        let mut groups: Vec<(&(String, String), &Group)> = self.groups.iter().collect();
        groups.sort_by(|a, b| a.1.first_case.cmp(&b.1.first_case));
        let mut rows = vec![];
        for ((design, variant), g) in groups {
            match &g.folded {
                Some(r) => rows.extend(r.iter().cloned()),
                None => rows.extend(group_rows(design, variant, g)),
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

/// The rows of one design and variant from the seeds with every bin.
fn group_rows(design: &str, variant: &str, g: &Group) -> Vec<LifetimeRow> {
    let Some(keys) = &g.keys else {
        return vec![];
    };
    let complete: Vec<usize> = g
        .seeds
        .values()
        .filter(|s| !s.broken && s.next_bin == g.bins.len())
        .filter_map(|s| s.at)
        .collect();
    let mut rows = vec![];
    for (k, t) in keys.iter().enumerate() {
        let shaft = t.mode == "shaft_del";
        let mut values = vec![];
        let mut loads = vec![];
        for &at in &complete {
            let [d, num, den] = g.sums[at + k];
            let load = if den > 0.0 {
                (num / den).powf(1.0 / t.exponent)
            } else {
                0.0
            };
            loads.push(load);
            values.push(if shaft { load } else { d });
        }
        let (mean, ci) = mean_and_interval(&values);
        let load = loads.iter().sum::<f64>() / loads.len().max(1) as f64;
        rows.push(LifetimeRow {
            design: design.to_string(),
            variant: variant.to_string(),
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
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lifetime rows from every case's damage rows; `damage[i]` belongs to `cases[i]`.
    fn lifetime(
        cases: &[CaseWeight],
        damage: &[Option<Vec<DamageRow>>],
        settings: &LifetimeSettings,
        baseline: &str,
    ) -> Vec<LifetimeRow> {
        let mut l = Lifetime::expecting(*settings, cases);
        for (c, d) in cases.iter().zip(damage) {
            l.add(c, d.as_deref());
        }
        l.rows(baseline)
    }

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
    fn any_order_of_the_cases_gives_the_same_bits() {
        // Three seeds over three bins with damages that do not sum exactly in floating point:
        // study order, reversed, and bins of one seed before another's.
        let mut cases = vec![];
        let mut damage = vec![];
        for (b, ws) in [8.0, 11.4, 16.0].into_iter().enumerate() {
            for seed in 1..=3u64 {
                cases.push(case("LC0", ws, seed, Some([0.1, 0.7, 0.2][b])));
                let d = 1e-9 * (1.0 + 0.1 * seed as f64).powi(b as i32 + 3) / 3.0;
                damage.push(Some(vec![row("hs_a", "bearing", d)]));
            }
        }
        let s = LifetimeSettings {
            design_life_years: 20.0,
            availability: 0.97,
            record_s: 600.0,
        };
        let forward = lifetime(&cases, &damage, &s, "LC0");
        let rev_cases: Vec<CaseWeight> = cases.iter().rev().cloned().collect();
        let rev_damage: Vec<_> = damage.iter().rev().cloned().collect();
        let reversed = lifetime(&rev_cases, &rev_damage, &s, "LC0");
        let order = [4, 0, 8, 1, 5, 2, 7, 3, 6];
        let mixed = lifetime(
            &order.map(|i| cases[i].clone()),
            &order.map(|i| damage[i].clone()),
            &s,
            "LC0",
        );
        for other in [&reversed, &mixed] {
            assert_eq!(
                forward[0].damage.unwrap().to_bits(),
                other[0].damage.unwrap().to_bits()
            );
            assert_eq!(
                forward[0].ci_low.unwrap().to_bits(),
                other[0].ci_low.unwrap().to_bits()
            );
        }
        // And the value is the climate sum: mean over seeds of sum_b w_b T d(b, s).
        let t = s.time_factor();
        let want: f64 = (1..=3)
            .map(|seed| {
                (0..3)
                    .map(|b| {
                        [0.1, 0.7, 0.2][b] * t * 1e-9 * (1.0 + 0.1 * seed as f64).powi(b as i32 + 3)
                            / 3.0
                    })
                    .sum::<f64>()
            })
            .sum::<f64>()
            / 3.0;
        assert!((forward[0].damage.unwrap() / want - 1.0).abs() < 1e-14);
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
