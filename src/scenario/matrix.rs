//! The case matrix: axes crossed into cases with stable ids and their own random streams.

use super::{LoadedStudy, Seeds, WindDistribution};
use crate::error::{nearest, InputError, Result};
use sha2::{Digest, Sha256};
use std::f64::consts::PI;
use std::sync::Arc;

#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Stable id built from the case's axes, the same whatever the filter or the order.
    pub id: String,
    /// Shared by every case of the axis value: a study holds up to 10^8 cases in memory.
    pub design: Arc<str>,
    pub variant: Arc<str>,
    pub wind_speed_mps: f64,
    pub seed: u64,
    pub fault: Arc<str>,
    /// Probability of the case's mean-wind bin over the turbine's life, and the bin's width
    /// (only when the matrix has `wind_bins`).
    pub wind_bin_probability: Option<f64>,
    pub wind_bin_width_mps: Option<f64>,
    /// Seed of the wind realisation: from (study seed, wind speed, seed) only, so that every
    /// design and variant of one realisation sees the same wind (common random numbers).
    pub wind_stream: u64,
    /// Seed of everything drawn for this case alone, from (study seed, case id).
    pub case_stream: u64,
}

/// A 64-bit stream seed from a labelled tuple, stable across platforms and releases.
pub fn stream_seed(study_seed: u64, label: &str) -> u64 {
    let mut h = Sha256::new();
    h.update(study_seed.to_le_bytes());
    h.update(label.as_bytes());
    let d = h.finalize();
    u64::from_le_bytes(d[..8].try_into().expect("sha256 has 32 bytes"))
}

/// The study's lifetime wind distribution: its [site], or Rayleigh with the IEC class of its wind
/// model.
pub fn site_distribution(study: &super::Study) -> Option<WindDistribution> {
    if let Some(site) = &study.site {
        return Some(site.distribution.clone());
    }
    study.wind.model.iec().map(|i| WindDistribution::IecClass {
        turbine_class: i.turbine_class,
    })
}

/// P(V < v) of a mean-wind distribution (reference/excitation_models.md 1.5).
pub fn cumulative(d: &WindDistribution, v: f64) -> f64 {
    let v = v.max(0.0);
    match d {
        WindDistribution::Rayleigh { mean_mps } => {
            1.0 - (-PI * (v / (2.0 * mean_mps)).powi(2)).exp()
        }
        WindDistribution::Weibull { scale_mps, shape } => {
            1.0 - (-(v / scale_mps).powf(*shape)).exp()
        }
        WindDistribution::IecClass { turbine_class } => {
            let v_ave =
                0.2 * crate::scenario::iec::reference_speed(turbine_class).unwrap_or(f64::NAN);
            cumulative(&WindDistribution::Rayleigh { mean_mps: v_ave }, v)
        }
    }
}

/// p = P(v + w/2) - P(v - w/2).
pub fn bin_probability(d: &WindDistribution, centre: f64, width: f64) -> f64 {
    cumulative(d, centre + 0.5 * width) - cumulative(d, centre - 0.5 * width)
}

pub fn seed_values(seeds: &Seeds) -> Vec<u64> {
    match seeds {
        Seeds::Count(n) => (1..=*n as u64).collect(),
        Seeds::List(v) => v.clone(),
    }
}

impl super::Matrix {
    /// The seeds a run may need: `seeds`, or with `target_ci_pct` every seed up to `max_seeds`.
    pub fn seed_axis(&self) -> Vec<u64> {
        match (&self.seeds, self.target_ci_pct) {
            (Seeds::Count(_), Some(_)) => (1..=self.max_seeds_or_default() as u64).collect(),
            (s, _) => seed_values(s),
        }
    }

    /// The length of `seed_axis`, without making it.
    pub fn seed_count(&self) -> u64 {
        match (&self.seeds, self.target_ci_pct) {
            (Seeds::Count(_), Some(_)) => self.max_seeds_or_default() as u64,
            (Seeds::Count(n), None) => *n as u64,
            (Seeds::List(v), _) => v.len() as u64,
        }
    }

    /// The seeds a run starts with: all of `seed_axis` unless `target_ci_pct` is set.
    pub fn starting_seeds(&self) -> u64 {
        match &self.seeds {
            Seeds::Count(n) => *n as u64,
            Seeds::List(v) => v.len() as u64,
        }
    }

    /// `max_seeds`, by default four times the starting count.
    pub fn max_seeds_or_default(&self) -> u32 {
        let start = match &self.seeds {
            Seeds::Count(n) => *n,
            Seeds::List(v) => v.len() as u32,
        };
        self.max_seeds.unwrap_or(start.saturating_mul(4)).max(start)
    }
}

/// Every case of the study, variants outermost (a variant is a program, and so a batch group).
pub fn expand_cases(study: &LoadedStudy) -> Vec<Case> {
    let m = &study.base.matrix;
    let seed0 = study.base.study.seed;
    let bins = m.wind_bins.map(|b| {
        (
            b,
            site_distribution(&study.base)
                .expect("validation requires a distribution with wind_bins"),
        )
    });
    let mut cases = Vec::new();
    let shared = |names: &[String]| -> Vec<Arc<str>> {
        names.iter().map(|n| Arc::from(n.as_str())).collect()
    };
    let (variants, designs, faults) = (shared(&m.variants), shared(&m.designs), shared(&m.faults));
    for variant in &variants {
        for design in &designs {
            for ws in m.wind_speeds() {
                for seed in m.seed_axis() {
                    for fault in &faults {
                        let mut id = format!("{design}-{variant}-ws{ws}-s{seed}");
                        if &**fault != "none" {
                            id.push_str(&format!("-{fault}"));
                        }
                        let wind_stream = stream_seed(seed0, &format!("wind/ws{ws}/s{seed}"));
                        let case_stream = stream_seed(seed0, &format!("case/{id}"));
                        cases.push(Case {
                            id,
                            design: design.clone(),
                            variant: variant.clone(),
                            wind_speed_mps: ws,
                            seed,
                            fault: fault.clone(),
                            wind_bin_probability: bins
                                .as_ref()
                                .map(|(b, d)| bin_probability(d, ws, b.width_mps)),
                            wind_bin_width_mps: bins.as_ref().map(|(b, _)| b.width_mps),
                            wind_stream,
                            case_stream,
                        });
                    }
                }
            }
        }
    }
    cases
}

const AXES: &[&str] = &[
    "design",
    "variant",
    "wind_speed_mps",
    "seed",
    "fault",
    "case_id",
];

/// `--cases`/`--series`: comma-separated terms, each `axis=value` or a case id. Terms on the same
/// axis are alternatives; terms on different axes must all hold. `all` selects every case,
/// `none` no case.
#[derive(Debug, Clone, Default)]
pub struct CaseFilter {
    pub all: bool,
    terms: Vec<(String, String)>,
}

impl CaseFilter {
    pub fn all() -> Self {
        CaseFilter {
            all: true,
            terms: vec![],
        }
    }
    pub fn none() -> Self {
        CaseFilter {
            all: false,
            terms: vec![],
        }
    }

    pub fn parse(text: &str, option: &str) -> Result<Self> {
        let text = text.trim();
        if text == "all" {
            return Ok(Self::all());
        }
        if text == "none" || text.is_empty() {
            return Ok(Self::none());
        }
        let mut terms = Vec::new();
        for term in text.split(',').map(str::trim).filter(|t| !t.is_empty()) {
            let (axis, value) = match term.split_once('=') {
                Some((a, v)) => (a.trim().to_string(), v.trim().to_string()),
                None => ("case_id".to_string(), term.to_string()),
            };
            let axis = if axis == "wind" || axis == "wind_speed" {
                "wind_speed_mps".to_string()
            } else {
                axis
            };
            if !AXES.contains(&axis.as_str()) {
                let mut e = InputError::new(option, format!("`{axis}` is not a case axis"));
                e = match nearest(&axis, AXES.iter().copied()) {
                    Some(n) => e.help(format!("did you mean `{n}`? axes: {}", AXES.join(", "))),
                    None => e.help(format!("axes: {}", AXES.join(", "))),
                };
                return Err(e.into());
            }
            terms.push((axis, value));
        }
        Ok(CaseFilter { all: false, terms })
    }

    pub fn matches(&self, case: &Case) -> bool {
        if self.all {
            return true;
        }
        if self.terms.is_empty() {
            return false;
        }
        let ids: Vec<&(String, String)> =
            self.terms.iter().filter(|(a, _)| a == "case_id").collect();
        let axes: Vec<&(String, String)> =
            self.terms.iter().filter(|(a, _)| a != "case_id").collect();
        let by_id = !ids.is_empty() && ids.iter().any(|(_, v)| *v == case.id);
        let by_axes = !axes.is_empty()
            && AXES.iter().filter(|a| **a != "case_id").all(|axis| {
                let wanted: Vec<&str> = axes
                    .iter()
                    .filter(|(a, _)| a == axis)
                    .map(|(_, v)| v.as_str())
                    .collect();
                wanted.is_empty() || wanted.iter().any(|v| axis_matches(case, axis, v))
            });
        by_id || by_axes
    }

    /// Checks that every term names something in the matrix, so a typo is not a silent no-op.
    pub fn check_against(&self, cases: &[Case], option: &str) -> Result<()> {
        for (axis, value) in &self.terms {
            if !cases.iter().any(|c| {
                if axis == "case_id" {
                    c.id == *value
                } else {
                    axis_matches(c, axis, value)
                }
            }) {
                let known: Vec<String> = match axis.as_str() {
                    "case_id" => cases.iter().map(|c| c.id.clone()).collect(),
                    "design" => dedup(cases.iter().map(|c| c.design.to_string())),
                    "variant" => dedup(cases.iter().map(|c| c.variant.to_string())),
                    "fault" => dedup(cases.iter().map(|c| c.fault.to_string())),
                    "seed" => dedup(cases.iter().map(|c| c.seed.to_string())),
                    _ => dedup(cases.iter().map(|c| c.wind_speed_mps.to_string())),
                };
                let mut e = InputError::new(option, format!("no case has {axis} = `{value}`"));
                e = match nearest(value, known.iter().map(String::as_str)) {
                    Some(n) => e.help(format!("did you mean `{n}`?")),
                    None => e.help(format!("values in this study: {}", truncate_list(&known))),
                };
                return Err(e.into());
            }
        }
        Ok(())
    }
}

fn axis_matches(case: &Case, axis: &str, value: &str) -> bool {
    match axis {
        "design" => &*case.design == value,
        "variant" => &*case.variant == value,
        "fault" => &*case.fault == value,
        "seed" => value.parse::<u64>().is_ok_and(|s| s == case.seed),
        "wind_speed_mps" => value
            .parse::<f64>()
            .is_ok_and(|w| (w - case.wind_speed_mps).abs() < 1e-9),
        _ => false,
    }
}

fn dedup(it: impl Iterator<Item = String>) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for s in it {
        if !v.contains(&s) {
            v.push(s);
        }
    }
    v
}

fn truncate_list(v: &[String]) -> String {
    if v.len() > 12 {
        format!("{}, ... ({} in all)", v[..12].join(", "), v.len())
    } else {
        v.join(", ")
    }
}
