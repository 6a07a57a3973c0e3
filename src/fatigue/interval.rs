//! Intervals of per-seed values: Student's t quantile, the log-scale interval of a positive
//! mean, and the paired change of a design against its baseline (see [`super::verdict`] for why
//! they are taken on the log scale and paired).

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

/// Seeds a 95 % interval needs here (two degrees of freedom, t = 4.30).
pub const MIN_SEEDS_FOR_INTERVAL: usize = 3;

/// The mean of positive per-seed values and its log-scale 95 % interval (none below
/// [`MIN_SEEDS_FOR_INTERVAL`] seeds or when the mean is not positive).
pub fn positive_mean_interval(values: &[f64]) -> (f64, Option<(f64, f64)>) {
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n.max(1) as f64;
    if n < MIN_SEEDS_FOR_INTERVAL || mean <= 0.0 || !mean.is_finite() {
        return (mean, None);
    }
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    let half = t975(n - 1) * sd / mean / (n as f64).sqrt();
    (mean, Some((mean * (-half).exp(), mean * half.exp())))
}

/// A design's paired change against the baseline, percent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairedChange {
    /// 100 (exp(mean log-ratio) - 1).
    pub change_pct: f64,
    /// The back-transformed 95 % interval; none below [`MIN_SEEDS_FOR_INTERVAL`] pairs.
    pub interval_pct: Option<(f64, f64)>,
    /// Seeds present, with a positive value, for both.
    pub pairs: usize,
}

impl PairedChange {
    /// The interval excludes zero: the change is distinguishable from none at 95 %.
    pub fn distinguishable(&self) -> Option<bool> {
        self.interval_pct.map(|(lo, hi)| lo > 0.0 || hi < 0.0)
    }
}

/// The paired change of `design` against `baseline`, each a list of (seed, value): only seeds in
/// both with positive values pair. None when no seed pairs.
pub fn paired_change(design: &[(u64, f64)], baseline: &[(u64, f64)]) -> Option<PairedChange> {
    // The baseline by seed, searched: a scan per seed is quadratic (55,556 seeds, 3e9 steps).
    let mut by_seed: Vec<(u64, f64)> = baseline.to_vec();
    by_seed.sort_by_key(|p| p.0);
    let ratios: Vec<f64> = design
        .iter()
        .filter_map(|&(seed, v)| {
            let at = by_seed.binary_search_by_key(&seed, |p| p.0).ok()?;
            let b = &by_seed[at].1;
            (v > 0.0 && *b > 0.0 && v.is_finite() && b.is_finite()).then(|| (v / b).ln())
        })
        .collect();
    let n = ratios.len();
    if n == 0 {
        return None;
    }
    let mean = ratios.iter().sum::<f64>() / n as f64;
    let interval_pct = (n >= MIN_SEEDS_FOR_INTERVAL).then(|| {
        let sd = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        let half = t975(n - 1) * sd / (n as f64).sqrt();
        (
            100.0 * (mean - half).exp_m1(),
            100.0 * (mean + half).exp_m1(),
        )
    });
    Some(PairedChange {
        change_pct: 100.0 * mean.exp_m1(),
        interval_pct,
        pairs: n,
    })
}
