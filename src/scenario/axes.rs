//! The numeric axes of the case matrix: mean wind speeds, seeds and turbulence intensities,
//! each as index arithmetic (a position to a value and back) so that a case never needs a list.

/// The wind-speed axis: listed speeds, or the centres of equal bins.
#[derive(Debug, Clone)]
pub(super) enum WindAxis {
    Listed(Vec<f64>),
    Bins {
        cut_in_mps: f64,
        width_mps: f64,
        count: u64,
    },
}

impl WindAxis {
    pub(super) fn len(&self) -> u64 {
        match self {
            WindAxis::Listed(v) => v.len() as u64,
            WindAxis::Bins { count, .. } => *count,
        }
    }
    /// The same arithmetic as `WindBins::centres`, so that ids and weights agree with it.
    pub(super) fn at(&self, i: u64) -> f64 {
        match self {
            WindAxis::Listed(v) => v[i as usize],
            WindAxis::Bins {
                cut_in_mps,
                width_mps,
                ..
            } => cut_in_mps + (i as f64 + 0.5) * width_mps,
        }
    }
    /// The position of the speed a case id writes as `text`.
    pub(super) fn position_of(&self, text: &str) -> Option<u64> {
        let v: f64 = text.parse().ok()?;
        let guess = match self {
            WindAxis::Listed(list) => list.iter().position(|w| w.to_string() == text)? as u64,
            WindAxis::Bins {
                cut_in_mps,
                width_mps,
                ..
            } => ((v - cut_in_mps) / width_mps - 0.5).round().max(0.0) as u64,
        };
        (guess < self.len() && self.at(guess).to_string() == text).then_some(guess)
    }
    /// The positions whose speed equals `v` within 1e-9 m/s (how `--cases wind=V` compares).
    pub(super) fn positions_near(&self, v: f64) -> Vec<u64> {
        let near = |i: u64| (self.at(i) - v).abs() < 1e-9;
        match self {
            WindAxis::Listed(list) => (0..list.len() as u64).filter(|&i| near(i)).collect(),
            WindAxis::Bins {
                cut_in_mps,
                width_mps,
                ..
            } => {
                let g = ((v - cut_in_mps) / width_mps - 0.5).round();
                if !(g >= 0.0) {
                    return vec![];
                }
                let g = g as u64;
                (g.saturating_sub(1)..=g + 1)
                    .filter(|&i| i < self.len() && near(i))
                    .collect()
            }
        }
    }
}

/// The seed axis: 1 to n, or the listed seeds.
#[derive(Debug, Clone)]
pub(super) enum SeedAxis {
    Count(u64),
    Listed(Vec<u64>),
}

impl SeedAxis {
    pub(super) fn len(&self) -> u64 {
        match self {
            SeedAxis::Count(n) => *n,
            SeedAxis::Listed(v) => v.len() as u64,
        }
    }
    pub(super) fn at(&self, i: u64) -> u64 {
        match self {
            SeedAxis::Count(_) => i + 1,
            SeedAxis::Listed(v) => v[i as usize],
        }
    }
    pub(super) fn position_of(&self, seed: u64) -> Option<u64> {
        match self {
            SeedAxis::Count(n) => (1..=*n).contains(&seed).then(|| seed - 1),
            SeedAxis::Listed(v) => v.iter().position(|&s| s == seed).map(|p| p as u64),
        }
    }
}

/// The turbulence-intensity axis: absent (one position, every case at the wind model's normal
/// turbulence), or the listed intensities sigma_1 / V, ascending.
#[derive(Debug, Clone)]
pub(super) struct TurbulenceAxis {
    pub(super) intensities: Vec<f64>,
    /// I_ref of the wind model's turbulence category: the bins' probabilities come from it.
    pub(super) reference_intensity: f64,
}

impl TurbulenceAxis {
    pub(super) fn len(&self) -> u64 {
        self.intensities.len().max(1) as u64
    }
    pub(super) fn at(&self, i: u64) -> Option<f64> {
        self.intensities.get(i as usize).copied()
    }
    pub(super) fn position_of(&self, text: &str) -> Option<u64> {
        self.intensities
            .iter()
            .position(|t| t.to_string() == text)
            .map(|p| p as u64)
    }
    /// The positions whose intensity equals `t` within 1e-9.
    pub(super) fn positions_near(&self, t: f64) -> Vec<u64> {
        (0..self.intensities.len() as u64)
            .filter(|&i| (self.intensities[i as usize] - t).abs() < 1e-9)
            .collect()
    }
    /// P(the intensity bin of position `i` | mean wind `v`); none without the axis.
    pub(super) fn probability(&self, i: u64, v: f64) -> Option<f64> {
        if self.intensities.is_empty() {
            return None;
        }
        Some(super::iec::intensity_bin_probability(
            self.reference_intensity,
            v,
            &self.intensities,
            i as usize,
        ))
    }
}
