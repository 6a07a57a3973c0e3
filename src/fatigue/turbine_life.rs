//! Fleet weighting: each turbine's consumed and remaining life from its own wind history, by
//! weighting a run's per-case damage with the turbine's hours in each (wind speed, turbulence
//! intensity) bin. It needs no new simulation.
//!
//! Seed s of a run is one realisation of every bin, so a turbine's damage at seed s is
//! D_s = sum_b h_b (3600 s/h / T_record) D(b, s), with h_b its hours in bin b and D(b, s) the
//! case's damage over its record; its equivalent load is damage-consistent over its cycles,
//! L_s = (sum_b h_b L_b^m N_b / sum_b h_b N_b)^(1/m) (the record length is common to both sums
//! and cancels). The fleet table gives the mean over seeds with Student's t interval on the log
//! scale, as the lifetime table does (`verdict::positive_mean_interval`). Turbines of one design
//! and variant are rated on the same seeds, so a difference between them is paired: the seed's
//! wind is common to both.
//!
//! A turbine's event counts (start-ups, stops, grid events by the run's class names) add
//! sum over classes n_class sum_c q_c D(c, s): each occurrence costs the class's damage per
//! occurrence as the lifetime weights it (`events`); an hours class's count is hours, weighted
//! as production's.
//!
//! A Weibull turbine's hours in a wind bin are P(bin) x 8766 h/year x years x availability,
//! so that a turbine with the site's distribution, the design life and the study's availability
//! has the lifetime table's damage (the year is 365.25 days in both).

use super::assess::DamageRow;
use super::events::{cell_shares, Count, EventClass, RawCell};
use super::interval::positive_mean_interval;
use super::mode::FailureMode;
use super::weighting::CaseWeight;
pub use super::weighting::HOURS_PER_YEAR;
use crate::scenario::matrix::bin_probability;
use crate::scenario::WindDistribution;
use std::collections::BTreeMap;

/// Wind speeds of a history match a run's bin centre within this (m/s): the history names bin
/// centres, which round-trip through text, not nearby speeds.
const WIND_MATCH_MPS: f64 = 1e-6;
/// Intensities match within this, for the same reason.
const INTENSITY_MATCH: f64 = 1e-9;

/// A (wind speed, turbulence intensity) bin of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bin {
    pub wind_speed_mps: f64,
    pub turbulence_intensity: Option<f64>,
    /// The run's wind-bin probability under its site distribution; none for listed speeds.
    pub wind_probability: Option<f64>,
    /// P(intensity bin | wind speed); none without the turbulence axis.
    pub turbulence_probability: Option<f64>,
}

/// A (component, failure mode) that every case of a group rates.
pub use super::seed_store::Key;

/// One design and variant of the run: its bins, its complete seeds and their per-case values.
#[derive(Debug, Clone)]
pub struct Group {
    pub design: String,
    pub variant: String,
    pub bins: Vec<Bin>,
    /// Seeds with every bin present and rated, ascending.
    pub seeds: Vec<u64>,
    /// Seeds left out because a case of theirs failed, diverged or is missing.
    pub incomplete_seeds: usize,
    pub keys: Vec<Key>,
    /// [damage, L^m N, N] at [(seed * bins + bin) * keys + key]; damage 0 for a shaft.
    cells: Vec<[f64; 3]>,
    /// Per event class of the run, its cases per seed in this group (0: none here).
    pub event_cases: Vec<usize>,
    /// Per seed and class, one occurrence's cell (an hours class: one record's), sum_c q_c
    /// [damage, L^m N, N], at [(seed * classes + class) * keys + key].
    event_cells: Vec<[f64; 3]>,
}

/// The production cases of a run, grouped by design and variant, ready to weight.
#[derive(Debug, Clone)]
pub struct FleetRun {
    pub groups: Vec<Group>,
    /// The statistics window of every case, s.
    pub record_s: f64,
    /// The run's wind-bin width, when its matrix has `wind_bins`.
    pub wind_bin_width_mps: Option<f64>,
    /// The run's event classes (`[lifetime.events]`).
    pub events: Vec<EventClass>,
}

fn cell(r: &DamageRow) -> [f64; 3] {
    if r.mode.is_shaft() {
        let n = r.equivalent_cycles.unwrap_or(0.0);
        [0.0, r.equivalent_load.powf(r.exponent) * n, n]
    } else {
        [
            r.damage.unwrap_or(0.0),
            r.equivalent_load.powf(r.exponent) * r.cycles,
            r.cycles,
        ]
    }
}

impl FleetRun {
    /// From the run's cases and their damage rows (none for a case that failed or diverged).
    /// A turbine's history says how long it ran in each wind; the cases of its event classes
    /// price its event counts; a fault no class counts stays out.
    pub fn new(
        cases: &[(CaseWeight, Option<Vec<DamageRow>>)],
        record_s: f64,
        wind_bin_width_mps: Option<f64>,
        events: &[EventClass],
    ) -> Self {
        type Cases<'a> = Vec<&'a (CaseWeight, Option<Vec<DamageRow>>)>;
        let mut by_group: BTreeMap<(String, String), Cases> = BTreeMap::new();
        let counted = |w: &CaseWeight| {
            w.fault == "none"
                || events
                    .iter()
                    .any(|e| e.represents(&w.fault, w.wind_speed_mps))
        };
        for c in cases.iter().filter(|c| counted(&c.0)) {
            by_group
                .entry((c.0.design.clone(), c.0.variant.clone()))
                .or_default()
                .push(c);
        }
        let groups = by_group
            .into_iter()
            .map(|((design, variant), cases)| group(design, variant, &cases, events))
            .filter(|g| !g.bins.is_empty())
            .collect();
        FleetRun {
            groups,
            record_s,
            wind_bin_width_mps,
            events: events.to_vec(),
        }
    }

    /// The index of the run's event class `name`.
    pub fn class_index(&self, name: &str) -> Option<usize> {
        self.events.iter().position(|e| e.name == name)
    }

    pub fn designs(&self) -> Vec<&str> {
        let mut d: Vec<&str> = self.groups.iter().map(|g| g.design.as_str()).collect();
        d.dedup();
        d
    }

    pub fn variants(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self.groups.iter().map(|g| g.variant.as_str()).collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    pub fn has_turbulence_axis(&self) -> bool {
        self.groups
            .iter()
            .any(|g| g.bins.iter().any(|b| b.turbulence_intensity.is_some()))
    }
}

fn group(
    design: String,
    variant: String,
    all: &[&(CaseWeight, Option<Vec<DamageRow>>)],
    events: &[EventClass],
) -> Group {
    let class_of = |w: &CaseWeight| {
        events
            .iter()
            .position(|e| e.represents(&w.fault, w.wind_speed_mps))
    };
    let cases: Vec<&(CaseWeight, Option<Vec<DamageRow>>)> = all
        .iter()
        .copied()
        .filter(|c| c.0.fault == "none")
        .collect();
    let mut bins: Vec<Bin> = vec![];
    for (w, _) in cases.iter().map(|c| (&c.0, &c.1)) {
        if !bins.iter().any(|b| {
            (b.wind_speed_mps, b.turbulence_intensity) == (w.wind_speed_mps, w.turbulence_intensity)
        }) {
            bins.push(Bin {
                wind_speed_mps: w.wind_speed_mps,
                turbulence_intensity: w.turbulence_intensity,
                wind_probability: w.probability,
                turbulence_probability: w.turbulence_probability,
            });
        }
    }
    bins.sort_by(|a, b| {
        a.wind_speed_mps.total_cmp(&b.wind_speed_mps).then(
            a.turbulence_intensity
                .unwrap_or(0.0)
                .total_cmp(&b.turbulence_intensity.unwrap_or(0.0)),
        )
    });
    // The keys of the first rated case; a case that rates other components is not comparable.
    let keys: Vec<Key> = all
        .iter()
        .find_map(|c| c.1.as_ref())
        .map(|rows| {
            rows.iter()
                .map(|r| Key {
                    component: r.component.clone(),
                    mode: r.mode,
                    exponent: r.exponent,
                    unit: r.unit.clone(),
                })
                .collect()
        })
        .unwrap_or_default();
    let same = |rows: &[DamageRow]| {
        rows.len() == keys.len()
            && rows
                .iter()
                .zip(&keys)
                .all(|(r, k)| r.component == k.component && r.mode == k.mode)
    };
    let (nb, nk) = (bins.len(), keys.len());
    // Per seed: each bin's `cell`s (damage, L^m N, N) per key where the bin has a usable case
    // of that seed, and whether a case of the seed was unusable (no rows, or other keys).
    type SeedBins = (Vec<Option<Vec<[f64; 3]>>>, bool);
    let mut per_seed: BTreeMap<u64, SeedBins> = BTreeMap::new();
    for (w, rows) in cases.iter().map(|c| (&c.0, &c.1)) {
        let b = bins
            .iter()
            .position(|b| {
                (b.wind_speed_mps, b.turbulence_intensity)
                    == (w.wind_speed_mps, w.turbulence_intensity)
            })
            .expect("every case's bin was collected");
        let entry = per_seed
            .entry(w.seed)
            .or_insert_with(|| (vec![None; nb], false));
        match rows.as_deref().filter(|r| same(r)) {
            Some(rows) => entry.0[b] = Some(rows.iter().map(cell).collect()),
            None => entry.1 = true,
        }
    }
    // Each class's cells (wind, intensity) with their shares q_c, and per seed their cells.
    let ne = events.len();
    let mut class_cells: Vec<Vec<RawCell>> = vec![vec![]; ne];
    for (w, _) in all.iter().map(|c| (&c.0, &c.1)) {
        let Some(i) = class_of(w).filter(|_| w.fault != "none") else {
            continue;
        };
        if !class_cells[i]
            .iter()
            .any(|c| (c.0, c.1) == (w.wind_speed_mps, w.turbulence_intensity))
        {
            class_cells[i].push((
                w.wind_speed_mps,
                w.turbulence_intensity,
                w.probability,
                w.turbulence_probability.unwrap_or(1.0),
            ));
        }
    }
    let shares: Vec<Vec<f64>> = events
        .iter()
        .zip(&class_cells)
        .map(|(e, c)| cell_shares(e.wind, c))
        .collect();
    // Per seed: each class's cells summed with their shares, and the cells still missing.
    let mut per_seed_events: BTreeMap<u64, (Vec<[f64; 3]>, usize, bool)> = BTreeMap::new();
    let expected: usize = class_cells.iter().map(Vec::len).sum();
    for (w, rows) in all.iter().map(|c| (&c.0, &c.1)) {
        let Some(i) = class_of(w).filter(|_| w.fault != "none") else {
            continue;
        };
        let at = class_cells[i]
            .iter()
            .position(|c| (c.0, c.1) == (w.wind_speed_mps, w.turbulence_intensity))
            .expect("every event cell was collected");
        let entry = per_seed_events
            .entry(w.seed)
            .or_insert_with(|| (vec![[0.0; 3]; ne * nk], 0, false));
        match rows.as_deref().filter(|r| same(r)) {
            Some(rows) => {
                let q = shares[i][at];
                for (k, r) in rows.iter().enumerate() {
                    let c = cell(r);
                    let acc = &mut entry.0[i * nk + k];
                    acc[0] += q * c[0];
                    acc[1] += q * c[1];
                    acc[2] += q * c[2];
                }
                entry.1 += 1;
            }
            None => entry.2 = true,
        }
    }
    let mut seeds = vec![];
    let mut cells = vec![];
    let mut event_cells = vec![];
    let mut incomplete_seeds = 0;
    for (seed, (by_bin, broken)) in per_seed {
        let events_of_seed = per_seed_events.remove(&seed);
        let events_complete = match &events_of_seed {
            None => expected == 0,
            Some((_, n, broken)) => !broken && *n == expected,
        };
        if broken || by_bin.iter().any(Option::is_none) || !events_complete {
            incomplete_seeds += 1;
            continue;
        }
        seeds.push(seed);
        for b in by_bin.into_iter().flatten() {
            debug_assert_eq!(b.len(), nk);
            cells.extend(b);
        }
        event_cells.extend(events_of_seed.map_or(vec![], |e| e.0));
    }
    Group {
        design,
        variant,
        bins,
        seeds,
        incomplete_seeds,
        keys,
        cells,
        event_cases: class_cells.iter().map(Vec::len).collect(),
        event_cells,
    }
}

/// What a turbine has seen.
#[derive(Debug, Clone, PartialEq)]
pub enum History {
    /// Hours of 10-minute records per (wind-speed bin centre, turbulence intensity); an
    /// intensity of none spreads its hours over the run's intensity bins by P(TI | V).
    /// `years`: the calendar time the records span (none: the hours over 8766 h a year).
    Hours {
        bins: Vec<(f64, Option<f64>, f64)>,
        years: Option<f64>,
    },
    /// A Weibull mean-wind distribution over `years` at an availability.
    Weibull {
        scale_mps: f64,
        shape: f64,
        availability: f64,
        years: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Turbine {
    pub name: String,
    /// Its design and variant; none: rated as every design and variant of the run.
    pub design: Option<String>,
    pub variant: Option<String>,
    pub history: History,
    /// Its event counts by the run's class name: occurrences, or hours for an hours class.
    pub events: Vec<(String, f64)>,
}

/// A turbine's hours on a group's bins, and the hours the run does not cover.
#[derive(Debug, Clone, PartialEq)]
pub struct Coverage {
    pub hours: Vec<f64>,
    /// (wind speed, intensity, hours) of the history that match no bin of the run.
    pub uncovered: Vec<(f64, Option<f64>, f64)>,
    /// The calendar years the history spans.
    pub years: f64,
    /// Why `years` or the hours are what they are, where a user would not guess it.
    pub note: Option<String>,
}

impl Coverage {
    pub fn uncovered_hours(&self) -> f64 {
        self.uncovered.iter().map(|u| u.2).sum()
    }
}

/// The turbine's hours on each of `g`'s bins. Errs (with the reason) where the history cannot
/// be put on the run's bins at all: a Weibull turbine on a run without wind bins.
pub fn coverage(
    g: &Group,
    history: &History,
    wind_bin_width_mps: Option<f64>,
) -> Result<Coverage, String> {
    let mut hours = vec![0.0; g.bins.len()];
    match history {
        History::Hours { bins, years } => {
            let mut uncovered = vec![];
            for &(v, ti, h) in bins {
                let near_wind = |b: &Bin| (b.wind_speed_mps - v).abs() <= WIND_MATCH_MPS;
                let mut matched = false;
                match ti {
                    Some(t) => {
                        for (j, b) in g.bins.iter().enumerate() {
                            if near_wind(b)
                                && b.turbulence_intensity
                                    .is_some_and(|bt| (bt - t).abs() <= INTENSITY_MATCH)
                            {
                                hours[j] += h;
                                matched = true;
                            }
                        }
                    }
                    None => {
                        for (j, b) in g.bins.iter().enumerate() {
                            if near_wind(b) {
                                hours[j] += h * b.turbulence_probability.unwrap_or(1.0);
                                matched = true;
                            }
                        }
                    }
                }
                if !matched && h > 0.0 {
                    uncovered.push((v, ti, h));
                }
            }
            let total: f64 = bins.iter().map(|b| b.2).sum();
            let (years, note) = match years {
                Some(y) => (*y, None),
                None => (
                    total / HOURS_PER_YEAR,
                    Some("history_years taken as its hours over 8766 h a year (no `years` column): damage_per_year assumes records without gaps".to_string()),
                ),
            };
            Ok(Coverage {
                hours,
                uncovered,
                years,
                note,
            })
        }
        History::Weibull {
            scale_mps,
            shape,
            availability,
            years,
        } => {
            let Some(width) = wind_bin_width_mps else {
                return Err("a Weibull turbine needs a run whose matrix has wind_bins (listed wind speeds have no bin edges to integrate the distribution over); give its history as hours per wind speed instead".into());
            };
            let scale = HOURS_PER_YEAR * years * availability;
            // The bin probability the lifetime table's site distribution takes.
            let site = WindDistribution::Weibull {
                scale_mps: *scale_mps,
                shape: *shape,
            };
            for (j, b) in g.bins.iter().enumerate() {
                let p = bin_probability(&site, b.wind_speed_mps, width);
                hours[j] = scale * p * b.turbulence_probability.unwrap_or(1.0);
            }
            Ok(Coverage {
                hours,
                uncovered: vec![],
                years: *years,
                note: None,
            })
        }
    }
}

/// One row of the fleet table: a turbine's consumed and remaining life of one component and
/// failure mode, as one design and variant.
#[derive(Debug, Clone, PartialEq)]
pub struct FleetRow {
    pub turbine: String,
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: FailureMode,
    pub unit: String,
    /// Hours of the history on the run's bins.
    pub hours: f64,
    /// Hours of the history in bins the run does not cover (left out of every number).
    pub uncovered_hours: f64,
    pub history_years: f64,
    /// Miner damage consumed to date (mean over seeds); none for shaft DELs.
    pub damage: Option<f64>,
    pub damage_ci: Option<(f64, f64)>,
    pub damage_per_year: Option<f64>,
    /// Years from new to D = 1 at `damage_per_year`: 1 / damage_per_year.
    pub life_years: Option<f64>,
    /// Years from now to D = 1 at `damage_per_year` (0 where it is already reached; infinite
    /// without damage); its interval from the damage's.
    pub years_to_failure: Option<f64>,
    pub years_to_failure_ci: Option<(f64, f64)>,
    pub damage_limit: f64,
    pub years_to_limit: Option<f64>,
    /// The equivalent load over the turbine's cycles (mean over seeds).
    pub equivalent_load: f64,
    pub equivalent_load_ci: Option<(f64, f64)>,
    pub seeds: usize,
    pub note: Option<String>,
}

/// Years until damage reaches `limit` from `damage`, consumed over `years`.
fn years_to(limit: f64, damage: f64, years: f64) -> f64 {
    if damage >= limit {
        return 0.0;
    }
    if damage <= 0.0 {
        return f64::INFINITY;
    }
    (limit - damage) * years / damage
}

/// The rows of one turbine as one group, from its coverage and its event counts (class index,
/// count).
pub fn rate(
    run: &FleetRun,
    g: &Group,
    turbine: &str,
    cov: &Coverage,
    events: &[(usize, f64)],
    damage_limit: f64,
) -> Vec<FleetRow> {
    let (nb, nk, ns) = (g.bins.len(), g.keys.len(), g.seeds.len());
    let per_hour = 3600.0 / run.record_s;
    // Per seed and key: sum h D, sum h L^m N, sum h N, summed in bin order.
    let mut sums = vec![[0.0; 3]; ns * nk];
    for s in 0..ns {
        let acc = &mut sums[s * nk..(s + 1) * nk];
        for (b, &h) in cov.hours.iter().enumerate() {
            if h == 0.0 {
                continue;
            }
            let cells = &g.cells[(s * nb + b) * nk..(s * nb + b + 1) * nk];
            for (a, c) in acc.iter_mut().zip(cells) {
                a[0] += h * c[0];
                a[1] += h * c[1];
                a[2] += h * c[2];
            }
        }
        // An occurrence is one record's worth of its cells, T_record / 3600 s of the sums'
        // hours; an hours class's count is hours already.
        let ne = run.events.len();
        for &(class, n) in events {
            let hours = match run.events[class].count {
                Count::HoursPerYear(_) => n,
                _ => n * run.record_s / 3600.0,
            };
            let cells = &g.event_cells[(s * ne + class) * nk..(s * ne + class + 1) * nk];
            for (a, c) in acc.iter_mut().zip(cells) {
                a[0] += hours * c[0];
                a[1] += hours * c[1];
                a[2] += hours * c[2];
            }
        }
    }
    let hours: f64 = cov.hours.iter().sum();
    let mut note = cov.note.clone();
    if g.seeds.is_empty() {
        note = Some("no seed of this design and variant has every bin: no value".into());
    }
    g.keys
        .iter()
        .enumerate()
        .map(|(k, key)| {
            let shaft = key.mode.is_shaft();
            let damages: Vec<f64> = (0..ns).map(|s| sums[s * nk + k][0] * per_hour).collect();
            let loads: Vec<f64> = (0..ns)
                .map(|s| {
                    let [_, num, den] = sums[s * nk + k];
                    if den > 0.0 {
                        (num / den).powf(1.0 / key.exponent)
                    } else {
                        0.0
                    }
                })
                .collect();
            let (damage, damage_ci) = positive_mean_interval(&damages);
            let (equivalent_load, equivalent_load_ci) = positive_mean_interval(&loads);
            let (damage, damage_ci) = if shaft || ns == 0 {
                (None, None)
            } else {
                (Some(damage), damage_ci)
            };
            let y = cov.years;
            FleetRow {
                turbine: turbine.to_string(),
                design: g.design.clone(),
                variant: g.variant.clone(),
                component: key.component.clone(),
                mode: key.mode,
                unit: key.unit.clone(),
                hours,
                uncovered_hours: cov.uncovered_hours(),
                history_years: y,
                damage,
                damage_ci,
                damage_per_year: damage.map(|d| d / y),
                life_years: damage.map(|d| if d > 0.0 { y / d } else { f64::INFINITY }),
                years_to_failure: damage.map(|d| years_to(1.0, d, y)),
                years_to_failure_ci: damage_ci
                    .map(|(lo, hi)| (years_to(1.0, hi, y), years_to(1.0, lo, y))),
                damage_limit,
                years_to_limit: damage.map(|d| years_to(damage_limit, d, y)),
                equivalent_load,
                equivalent_load_ci,
                seeds: ns,
                note: note.clone(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn weight(design: &str, ws: f64, seed: u64) -> CaseWeight {
        CaseWeight {
            case_id: format!("{design}-DT1-ws{ws}-s{seed}"),
            design: design.into(),
            variant: "DT1".into(),
            wind_speed_mps: ws,
            turbulence_intensity: None,
            seed,
            probability: None,
            turbulence_probability: None,
            fault: "none".into(),
        }
    }

    fn gear(d: f64, load: f64) -> DamageRow {
        DamageRow {
            component: "hss_pinion".into(),
            mode: FailureMode::GearRoot,
            exponent: 10.0,
            equivalent_load: load,
            unit: "N m".into(),
            cycles: 1e6,
            damage: Some(d),
            equivalent_cycles: None,
            damage_beyond_curve: Some(0.0),
        }
    }

    /// Two bins, three seeds; damage per record known per case.
    fn run() -> FleetRun {
        let mut cases = vec![];
        for seed in 1..=3 {
            for (ws, d) in [(8.0, 1e-7), (12.0, 4e-7)] {
                let d = d * (1.0 + 0.1 * seed as f64);
                cases.push((weight("LC0", ws, seed), Some(vec![gear(d, 1e4 * ws)])));
            }
        }
        FleetRun::new(&cases, 600.0, None, &[])
    }

    #[test]
    fn a_single_bin_turbine_is_that_bins_damage_times_its_hours() {
        let r = run();
        let g = &r.groups[0];
        let h = 1234.5;
        let history = History::Hours {
            bins: vec![(12.0, None, h)],
            years: Some(2.0),
        };
        let cov = coverage(g, &history, None).unwrap();
        let row = &rate(&r, g, "T1", &cov, &[], 1.0)[0];
        let want: f64 = (1..=3)
            .map(|s| 4e-7 * (1.0 + 0.1 * s as f64) * h * 3600.0 / 600.0)
            .sum::<f64>()
            / 3.0;
        // 1e-12: the same products, summed in another order.
        assert!((row.damage.unwrap() / want - 1.0).abs() < 1e-12);
        assert!((row.damage_per_year.unwrap() - row.damage.unwrap() / 2.0).abs() < 1e-18);
        // One bin: the equivalent load is that bin's.
        assert!((row.equivalent_load / 1.2e5 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn doubled_hours_double_the_damage_and_halve_the_life() {
        let r = run();
        let g = &r.groups[0];
        let one = History::Hours {
            bins: vec![(8.0, None, 1e4), (12.0, None, 3e3)],
            years: Some(3.0),
        };
        let two = History::Hours {
            bins: vec![(8.0, None, 2e4), (12.0, None, 6e3)],
            years: Some(3.0),
        };
        let a = &rate(&r, g, "A", &coverage(g, &one, None).unwrap(), &[], 1.0)[0];
        let b = &rate(&r, g, "B", &coverage(g, &two, None).unwrap(), &[], 1.0)[0];
        // 1e-12: sums of the same products, each doubled.
        assert!((b.damage.unwrap() / a.damage.unwrap() - 2.0).abs() < 1e-12);
        assert!((b.life_years.unwrap() / a.life_years.unwrap() - 0.5).abs() < 1e-12);
        // What is left from now, (1 - D) y / D, is not halved: its closed form.
        let (da, db) = (a.damage.unwrap(), b.damage.unwrap());
        assert!((a.years_to_failure.unwrap() - (1.0 - da) * 3.0 / da).abs() < 1e-9);
        assert!((b.years_to_failure.unwrap() - (1.0 - db) * 3.0 / db).abs() < 1e-9);
    }

    #[test]
    fn hours_in_no_bin_of_the_run_are_uncovered_not_extrapolated() {
        let r = run();
        let g = &r.groups[0];
        let history = History::Hours {
            bins: vec![(8.0, None, 10.0), (26.0, None, 5.0), (8.5, None, 2.0)],
            years: None,
        };
        let cov = coverage(g, &history, None).unwrap();
        assert_eq!(cov.hours, vec![10.0, 0.0]);
        assert_eq!(cov.uncovered, vec![(26.0, None, 5.0), (8.5, None, 2.0)]);
        // Without a `years`, the history spans its hours.
        assert!((cov.years - 17.0 / HOURS_PER_YEAR).abs() < 1e-15);
    }
}
