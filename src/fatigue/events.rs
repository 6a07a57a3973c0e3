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
