//! The case matrix: axes crossed into cases with stable ids and their own random streams.

use super::cases::{CaseMatrix, CaseSet, Pick, Selector, AXIS_COUNT, CASE_AXES};
use super::{Seeds, WindDistribution};
use crate::error::{nearest, InputError, Result};
use sha2::{Digest, Sha256};
use std::f64::consts::PI;
use std::sync::Arc;

#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Stable id built from the case's axes, the same whatever the filter or the order.
    pub id: String,
    /// Its index in the study's case matrix (see `cases::CaseMatrix`).
    pub index: u64,
    /// Shared by every case of the axis value.
    pub design: Arc<str>,
    pub variant: Arc<str>,
    pub wind_speed_mps: f64,
    /// sigma_1 / V of the case's wind; none: the wind model's normal turbulence model.
    pub turbulence_intensity: Option<f64>,
    pub seed: u64,
    pub fault: Arc<str>,
    /// Probability of the case's mean-wind bin over the turbine's life, and the bin's width
    /// (only when the matrix has `wind_bins`).
    pub wind_bin_probability: Option<f64>,
    pub wind_bin_width_mps: Option<f64>,
    /// P(the case's turbulence-intensity bin | its mean wind), from IEC 61400-1's log-normal
    /// sigma_1 (`iec::sigma_cdf`); only when the matrix has `turbulence_intensities`.
    pub turbulence_probability: Option<f64>,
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

impl super::Matrix {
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

const AXES: &[&str] = &[
    "design",
    "variant",
    "wind_speed_mps",
    "turbulence_intensity",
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
            let axis = match axis.as_str() {
                "wind" | "wind_speed" => "wind_speed_mps".to_string(),
                "ti" | "turbulence" => "turbulence_intensity".to_string(),
                _ => axis,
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

    /// The filter as a selector of the matrix's cases. Every term must name something in the
    /// matrix, so a typo is not a silent no-op.
    pub fn resolve(&self, matrix: &CaseMatrix, option: &str) -> Result<Selector> {
        if self.all {
            return Ok(Selector::everything(matrix));
        }
        let mut ids = vec![];
        let mut picks: [Option<Vec<u64>>; AXIS_COUNT] = Default::default();
        for (axis, value) in &self.terms {
            if axis == "case_id" {
                match matrix.locate(value) {
                    Some(i) => ids.push(i),
                    None => {
                        let mut e =
                            InputError::new(option, format!("no case has case_id = `{value}`"));
                        e = e.help(format!(
                            "case ids are DESIGN-VARIANT-wsSPEED[-tiINTENSITY]-sSEED[-FAULT], for example `{}`; `drivelanes check SCENARIO` lists the axes",
                            matrix.case_id(0)
                        ));
                        return Err(e.into());
                    }
                }
                continue;
            }
            let found = matrix.positions(axis, value);
            if found.is_empty() {
                let known = matrix.values(axis, 200);
                let mut e = InputError::new(option, format!("no case has {axis} = `{value}`"));
                e = match nearest(value, known.iter().map(String::as_str)) {
                    Some(n) => e.help(format!("did you mean `{n}`?")),
                    None => e.help(format!(
                        "values in this study: {}",
                        truncate_list(&known, matrix.axis_count(axis))
                    )),
                };
                return Err(e.into());
            }
            let a = CASE_AXES
                .iter()
                .position(|x| x == axis)
                .expect("a case axis");
            picks[a].get_or_insert_with(Vec::new).extend(found);
        }
        let product = picks.iter().any(Option::is_some).then(|| {
            std::array::from_fn(|a| match picks[a].take() {
                Some(mut v) => {
                    v.sort_unstable();
                    v.dedup();
                    Pick::Some(v)
                }
                None => Pick::All(matrix.axis_count(CASE_AXES[a])),
            })
        });
        Ok(Selector::new(product, ids))
    }

    /// Checks that every term names a case of `set` (a `--series` term names a case the run
    /// computes).
    pub fn check_within(&self, set: &CaseSet, option: &str, matrix: &CaseMatrix) -> Result<()> {
        for (axis, value) in &self.terms {
            let term = CaseFilter {
                all: false,
                terms: vec![(axis.clone(), value.clone())],
            };
            let sel = term.resolve(matrix, option)?;
            if !set.meets(&sel) {
                return Err(InputError::new(
                    option,
                    format!("no case of the run has {axis} = `{value}`"),
                )
                .help("--series picks among the cases --cases selects")
                .into());
            }
        }
        Ok(())
    }
}

fn truncate_list(v: &[String], all: u64) -> String {
    if all > 12 {
        format!("{}, ... ({all} in all)", v[..12.min(v.len())].join(", "))
    } else {
        v.join(", ")
    }
}
