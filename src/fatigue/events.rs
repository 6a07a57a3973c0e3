//! The lifetime's event classes: faults and manoeuvres counted by how often they happen over the
//! design life (start-ups, stops, grid faults: occurrences) or by how long (idling: hours), as
//! IEC 61400-1's fatigue load cases combine them with production.
//!
//! A class of N occurrences over the life is represented per seed by its cases, one per
//! (wind speed, turbulence intensity) cell c it runs at; each case stands for a share q_c of the
//! occurrences, so its damage counts N q_c D_c. With `wind = "uniform"`, q_c = P(TI_c | V_c) / n_V
//! over the class's n_V wind speeds (without intensities: N / cases, one case per speed); with
//! `wind = "site"`, q_c = p(V_c) P(TI_c | V_c) normalised over the class's cells, p the site's
//! bin probability. An hours class counts H 3600 / T_record in place of N: each hour of it is
//! 3600 / T_record records. Production keeps its weight w_b T_life A / T_record.
//!
//! The lifetime damage of a seed is D_s = D_production,s + sum over classes of
//! sum_c N q_c D_c,s, and its equivalent load sums every class's cycles with the same weights
//! (each divided by production's T_life A / T_record, so that production's sums are those of a
//! study without events to the last bit).

use super::lifetime::{LifetimeSettings, LifetimeTables, PRODUCTION};
use super::seed_store::SeedBlock;
use super::verdict::{paired_change, positive_mean_interval, PairedChange};
use crate::scenario::{EventWind, Study};
use serde::{Deserialize, Serialize};

/// Wind speeds of `wind_speeds_mps` name the matrix's speeds, which round-trip through text.
const WIND_MATCH_MPS: f64 = 1e-9;

/// How a class is counted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Count {
    PerYear(f64),
    PerLife(f64),
    HoursPerYear(f64),
}

/// One event class, resolved from the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventClass {
    pub name: String,
    pub fault: String,
    pub dlc: Option<String>,
    pub count: Count,
    pub wind: EventWind,
    /// The wind speeds whose cases represent the class; none: every one of its fault.
    pub wind_speeds_mps: Option<Vec<f64>>,
}

impl EventClass {
    /// The study's event classes in name order.
    pub fn of(study: &Study) -> Vec<EventClass> {
        study
            .lifetime
            .events
            .iter()
            .map(|(name, e)| EventClass {
                name: name.clone(),
                fault: e.fault.clone(),
                dlc: e.dlc.clone(),
                count: match (e.count_per_year, e.count_per_life, e.hours_per_year) {
                    (Some(n), _, _) => Count::PerYear(n),
                    (_, Some(n), _) => Count::PerLife(n),
                    (_, _, h) => Count::HoursPerYear(h.unwrap_or(0.0)),
                },
                wind: e.wind,
                wind_speeds_mps: e.wind_speeds_mps.clone(),
            })
            .collect()
    }

    /// Whether a case of this fault and wind speed represents the class.
    pub fn represents(&self, fault: &str, wind_speed_mps: f64) -> bool {
        fault == self.fault
            && self.wind_speeds_mps.as_ref().is_none_or(|v| {
                v.iter()
                    .any(|w| (w - wind_speed_mps).abs() <= WIND_MATCH_MPS)
            })
    }

    /// Occurrences over the design life; none for an hours class.
    pub fn occurrences(&self, design_life_years: f64) -> Option<f64> {
        match self.count {
            Count::PerYear(n) => Some(n * design_life_years),
            Count::PerLife(n) => Some(n),
            Count::HoursPerYear(_) => None,
        }
    }

    /// Hours over the design life; none for an occurrence class.
    pub fn hours(&self, design_life_years: f64) -> Option<f64> {
        match self.count {
            Count::HoursPerYear(h) => Some(h * design_life_years),
            _ => None,
        }
    }

    /// What one case's damage over its record is multiplied by before its cell's share: the
    /// occurrences over the life, or the records in the class's hours.
    pub fn multiplier(&self, design_life_years: f64, record_s: f64) -> f64 {
        match self.count {
            Count::HoursPerYear(h) => h * design_life_years * 3600.0 / record_s,
            _ => self.occurrences(design_life_years).unwrap_or(0.0),
        }
    }

    /// "500 a year (10000 over the life)", as the verdict writes the count.
    pub fn describe_count(&self, design_life_years: f64) -> String {
        match self.count {
            Count::PerYear(n) => format!("{n} a year ({} over the life)", n * design_life_years),
            Count::PerLife(n) => format!("{n} over the life"),
            Count::HoursPerYear(h) => {
                format!("{h} h a year ({} h over the life)", h * design_life_years)
            }
        }
    }
}

/// What the lifetime will count, for `check`: each class with its count and cases a seed, and
/// the faults no class counts; none for a study of production alone.
pub fn describe_spectrum(study: &Study) -> Option<String> {
    let classes = EventClass::of(study);
    let m = &study.matrix;
    let life = study.fatigue.design_life_years;
    let intensities = m.turbulence_intensities.len().max(1);
    let speeds = m.wind_speeds();
    let mut lines = vec![];
    for c in &classes {
        let n_speeds = speeds
            .iter()
            .filter(|&&v| c.represents(&c.fault, v))
            .count();
        let cases = n_speeds * intensities;
        let each = match c.wind {
            EventWind::Uniform if intensities == 1 && cases > 0 => {
                let per = c.multiplier(life, study.study.duration_s - study.study.transient_s)
                    / cases as f64;
                match c.count {
                    Count::HoursPerYear(_) => format!(", each standing for {per:.4} records"),
                    _ => format!(", each standing for {per:.4} occurrences"),
                }
            }
            EventWind::Uniform => String::new(),
            EventWind::Site => ", shared by the site's bin probabilities".into(),
        };
        lines.push(format!(
            "{}{}: fault {}, {}, on {cases} case{} a seed{each}",
            c.name,
            c.dlc
                .as_ref()
                .map_or(String::new(), |d| format!(" (DLC {d})")),
            c.fault,
            c.describe_count(life),
            if cases == 1 { "" } else { "s" },
        ));
    }
    let uncounted: Vec<&str> = m
        .faults
        .iter()
        .map(String::as_str)
        .filter(|f| *f != "none" && !classes.iter().any(|c| c.fault == *f))
        .collect();
    if lines.is_empty() && uncounted.is_empty() {
        return None;
    }
    let mut o = String::from("lifetime: production (the `none` cases) by the wind bins");
    if !lines.is_empty() {
        o.push_str("; events: ");
        o.push_str(&lines.join("; "));
    }
    if !uncounted.is_empty() {
        o.push_str(&format!(
            "; rated per case only (no class of [lifetime.events] counts them): fault {}",
            uncounted.join(", ")
        ));
    }
    Some(o)
}

/// A cell of an event class as the cases give it: (wind speed, intensity, the wind bin's
/// probability, P(intensity | wind speed)).
pub type RawCell = (f64, Option<f64>, Option<f64>, f64);

/// Each cell's share q_c of its class's occurrences (see the module's comment), in the order
/// given; the shares sum to one over the cells.
pub fn cell_shares(wind: EventWind, cells: &[RawCell]) -> Vec<f64> {
    let mut speeds: Vec<u64> = cells.iter().map(|c| c.0.to_bits()).collect();
    speeds.sort_unstable();
    speeds.dedup();
    let n = speeds.len() as f64;
    let raw: Vec<f64> = cells
        .iter()
        .map(|c| match wind {
            EventWind::Uniform => c.3 / n,
            EventWind::Site => c.2.unwrap_or(0.0) * c.3,
        })
        .collect();
    let total: f64 = raw.iter().sum();
    if total > 0.0 {
        raw.iter().map(|q| q / total).collect()
    } else {
        vec![0.0; cells.len()]
    }
}

/// One row of lifetime_classes: one class's share of a design and variant's lifetime quantity of
/// one component and failure mode, over its seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassRow {
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: String,
    pub unit: String,
    /// `production` or the event class's name.
    pub class: String,
    pub dlc: Option<String>,
    /// `production`, `occurrences` or `hours`: how the class is counted.
    pub counted_by: &'static str,
    /// Occurrences over the design life (occurrence classes).
    pub occurrences: Option<f64>,
    /// Hours over the design life: production's T_life A sum_b w_b, an hours class's hours.
    pub hours: Option<f64>,
    /// Cases per seed that represent the class in this design and variant.
    pub cases_per_seed: usize,
    /// Mean over seeds of the class's lifetime damage; none for shaft DELs.
    pub damage: Option<f64>,
    pub damage_ci: Option<(f64, f64)>,
    /// The class's share of the lifetime damage over the seeds (shafts: of sum n S^m, what a
    /// DEL's damage is proportional to).
    pub damage_share: f64,
    pub seeds: usize,
    /// Paired change of the class's damage against the baseline design, where the lifetime
    /// row's damage is compared and both have the same cases.
    pub damage_change: Option<PairedChange>,
}

impl ClassRow {
    /// (design, variant, component, mode).
    pub fn key(&self) -> [&str; 4] {
        [&self.design, &self.variant, &self.component, &self.mode]
    }
}

/// One row of lifetime_class_seeds: one seed's share of one class.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassSeedRow {
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: String,
    pub unit: String,
    pub class: String,
    pub seed: u64,
    pub damage: Option<f64>,
    pub damage_beyond_curve: Option<f64>,
    pub damage_share: f64,
}

/// The class rows of every design and variant of `t` (in its rows' order), with paired changes
/// for the `balanced` (design, variant)s; `cases` gives a design and variant's cases per seed
/// of each class, production first.
pub fn class_rows(
    t: &LifetimeTables,
    settings: &LifetimeSettings,
    baseline: &str,
    balanced: &[(String, String)],
    cases: impl Fn(&str, &str) -> Vec<usize>,
) -> Vec<ClassRow> {
    let life = settings.design_life_years;
    let mut out = vec![];
    for b in &t.seeds {
        let (design, variant) = (b.design(), b.variant());
        let production_hours = t.weighting.as_ref().and_then(|w| {
            let g = w
                .groups
                .iter()
                .find(|g| g.design == design && g.variant == variant)?;
            let share: f64 = g.bins.iter().map(|x| x.2).sum();
            Some(share * life * settings.availability * super::fleet::HOURS_PER_YEAR)
        });
        let counts = cases(design, variant);
        let base = t
            .seeds
            .iter()
            .find(|x| x.design() == baseline && x.variant() == variant)
            .filter(|_| {
                design != baseline && balanced.iter().any(|p| p.0 == design && p.1 == variant)
            });
        for (k, (component, mode, unit)) in b.keys().enumerate() {
            let shaft = mode == "shaft_del";
            let compared = t.rows.iter().any(|r| {
                r.design == design
                    && r.variant == variant
                    && r.component == component
                    && r.mode == mode
                    && r.damage_change.is_some()
            });
            let columns = b.class_columns(k);
            let of_all = |i: usize| -> f64 { columns.iter().flatten().map(|v| v.1[i]).sum() };
            let (damage_total, num_total) = (of_all(0), of_all(1));
            for (c, name) in b.classes().iter().enumerate() {
                let column = &columns[c];
                let damages: Vec<f64> = column.iter().map(|v| v.1[0]).collect();
                let (mean, ci) = positive_mean_interval(&damages);
                let share = if shaft {
                    ratio(column.iter().map(|v| v.1[1]).sum::<f64>(), num_total)
                } else {
                    ratio(damages.iter().sum::<f64>(), damage_total)
                };
                let event = c.checked_sub(1).map(|i| &settings.events[i]);
                let damage_change = base.filter(|_| compared && !shaft).and_then(|base| {
                    let bk = base.keys().position(|x| x.0 == component && x.1 == mode)?;
                    let pick = |v: &[(u64, [f64; 3])]| -> Vec<(u64, f64)> {
                        v.iter().map(|x| (x.0, x.1[0])).collect()
                    };
                    paired_change(&pick(column), &pick(&base.class_column(bk, c)))
                });
                out.push(ClassRow {
                    design: design.to_string(),
                    variant: variant.to_string(),
                    component: component.to_string(),
                    mode: mode.to_string(),
                    unit: unit.to_string(),
                    class: name.clone(),
                    dlc: match event {
                        None => settings.production_dlc.clone(),
                        Some(e) => e.dlc.clone(),
                    },
                    counted_by: match event.map(|e| e.count) {
                        None => PRODUCTION,
                        Some(Count::HoursPerYear(_)) => "hours",
                        Some(_) => "occurrences",
                    },
                    occurrences: event.and_then(|e| e.occurrences(life)),
                    hours: match event {
                        None => production_hours,
                        Some(e) => e.hours(life),
                    },
                    cases_per_seed: counts.get(c).copied().unwrap_or(0),
                    damage: (!shaft && !damages.is_empty()).then_some(mean),
                    damage_ci: ci.filter(|_| !shaft),
                    damage_share: share,
                    seeds: damages.len(),
                    damage_change,
                });
            }
        }
    }
    out
}

/// A share of a total; 0 of nothing (a component without damage has no class to share it).
fn ratio(part: f64, total: f64) -> f64 {
    if total > 0.0 {
        part / total
    } else {
        0.0
    }
}

/// One design and variant's class rows per seed: class by class within each component, seeds
/// ascending.
pub fn class_seed_rows(b: &SeedBlock) -> impl Iterator<Item = ClassSeedRow> + '_ {
    let keys: Vec<(String, &'static str, String)> = b
        .keys()
        .map(|(c, m, u)| (c.to_string(), m, u.to_string()))
        .collect();
    keys.into_iter()
        .enumerate()
        .flat_map(move |(k, (component, mode, unit))| {
            let columns = b.class_columns(k);
            let shaft = mode == "shaft_del";
            let gear = mode == "gear_root" || mode == "gear_flank";
            // Per seed, the sums over the classes that the shares divide by.
            let seeds = columns.first().map_or(0, Vec::len);
            let totals: Vec<[f64; 2]> = (0..seeds)
                .map(|s| {
                    columns
                        .iter()
                        .fold([0.0, 0.0], |a, c| [a[0] + c[s].1[0], a[1] + c[s].1[1]])
                })
                .collect();
            let mut rows = vec![];
            for (c, column) in columns.iter().enumerate() {
                for (s, &(seed, v)) in column.iter().enumerate() {
                    rows.push(ClassSeedRow {
                        design: b.design().to_string(),
                        variant: b.variant().to_string(),
                        component: component.clone(),
                        mode: mode.to_string(),
                        unit: unit.clone(),
                        class: b.classes()[c].clone(),
                        seed,
                        damage: (!shaft).then_some(v[0]),
                        damage_beyond_curve: gear.then_some(v[2]),
                        damage_share: if shaft {
                            ratio(v[1], totals[s][1])
                        } else {
                            ratio(v[0], totals[s][0])
                        },
                    });
                }
            }
            rows
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_shares_are_one_over_the_cases_without_intensities() {
        let cells: Vec<RawCell> = [4.0, 8.0, 12.0, 16.0]
            .iter()
            .map(|&v| (v, None, Some(0.1), 1.0))
            .collect();
        // N / cases (issue 39's weighting): 1/4 each, exactly.
        assert_eq!(cell_shares(EventWind::Uniform, &cells), vec![0.25; 4]);
    }

    #[test]
    fn site_shares_follow_the_bins_probabilities_renormalised() {
        let cells: Vec<RawCell> = vec![(4.0, None, Some(0.1), 1.0), (8.0, None, Some(0.3), 1.0)];
        let q = cell_shares(EventWind::Site, &cells);
        // 0.1 / 0.4 and 0.3 / 0.4, within rounding of one division.
        assert!((q[0] - 0.25).abs() < 1e-15 && (q[1] - 0.75).abs() < 1e-15);
    }

    #[test]
    fn uniform_shares_weight_intensities_by_their_probability_given_the_speed() {
        let cells: Vec<RawCell> = vec![
            (8.0, Some(0.1), None, 0.7),
            (8.0, Some(0.2), None, 0.3),
            (12.0, Some(0.1), None, 0.6),
            (12.0, Some(0.2), None, 0.4),
        ];
        let q = cell_shares(EventWind::Uniform, &cells);
        for (got, want) in q.iter().zip([0.35, 0.15, 0.3, 0.2]) {
            // Half per speed times P(TI | V); one division's rounding.
            assert!((got - want).abs() < 1e-15, "{got} against {want}");
        }
    }
}
