//! The case matrix: axes crossed into cases with stable ids and their own random streams.

use super::schema::{Matrix, Seeds, Study, WindDistribution};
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
pub fn site_distribution(study: &Study) -> Option<WindDistribution> {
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

impl Matrix {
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
