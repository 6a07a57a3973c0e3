//! IEC 61400-1's wind turbine classes and turbulence categories: what the study's keys
//! `turbine_class` and `turbulence_category` mean, for validation and for the wind model.

/// IEC turbine class: V_ref 50, 42.5, 37.5 m/s; V_ave = 0.2 V_ref.
pub fn reference_speed(class: &str) -> Option<f64> {
    match class {
        "I" => Some(50.0),
        "II" => Some(42.5),
        "III" => Some(37.5),
        _ => None,
    }
}

/// IEC turbulence category: I_ref A+ 0.18 (ed. 4), A 0.16, B 0.14, C 0.12.
pub fn reference_intensity(category: &str) -> Option<f64> {
    match category {
        "A+" => Some(0.18),
        "A" => Some(0.16),
        "B" => Some(0.14),
        "C" => Some(0.12),
        _ => None,
    }
}

/// P(sigma_1 < sigma | V_hub): the conditional distribution of the turbulence's standard
/// deviation that IEC 61400-1 gives for fatigue (ed. 3 6.3.1.3, ed. 4 6.3.2.3; not checked
/// against the standard's text here): log-normal with mean I_ref (0.75 V_hub + 3.8 m/s) and
/// standard deviation 1.4 m/s I_ref. Its 90 % quantile is the normal turbulence model's
/// I_ref (0.75 V_hub + 5.6 m/s) to 0.7 % over 3 to 25 m/s (the test below), which is how that
/// model is defined.
pub fn sigma_cdf(i_ref: f64, v_hub: f64, sigma: f64) -> f64 {
    if sigma <= 0.0 {
        return 0.0;
    }
    if sigma == f64::INFINITY {
        return 1.0;
    }
    let (mu, s) = sigma_log_moments(i_ref, v_hub);
    0.5 * libm::erfc(-(sigma.ln() - mu) / (s * std::f64::consts::SQRT_2))
}

/// The mean and standard deviation of ln sigma_1 given V_hub (see [`sigma_cdf`]).
fn sigma_log_moments(i_ref: f64, v_hub: f64) -> (f64, f64) {
    let mean = i_ref * (0.75 * v_hub + 3.8);
    let sd = 1.4 * i_ref;
    let s2 = (1.0 + (sd / mean).powi(2)).ln();
    (mean.ln() - 0.5 * s2, s2.sqrt())
}

/// The probability of turbulence-intensity bin `j` given V_hub: intensity `intensities[j]`
/// stands for the bin between the midpoints to its neighbours, the first open down to zero and
/// the last up to infinity, so that the bins' probabilities sum to one at every wind speed.
pub fn intensity_bin_probability(i_ref: f64, v_hub: f64, intensities: &[f64], j: usize) -> f64 {
    let n = intensities.len();
    let edge = |j: usize| -> f64 {
        match j {
            0 => 0.0,
            j if j == n => f64::INFINITY,
            j => 0.5 * (intensities[j - 1] + intensities[j]),
        }
    };
    sigma_cdf(i_ref, v_hub, edge(j + 1) * v_hub) - sigma_cdf(i_ref, v_hub, edge(j) * v_hub)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The log-normal's 90 % quantile against the normal turbulence model, which IEC 61400-1
    /// defines as that quantile: an independent check of the mean and spread taken from it.
    /// 1 %: the standard's 5.6 m/s is the Gaussian quantile 3.8 + 1.28 x 1.4 = 5.59 m/s, and the
    /// log-normal's skew raises the quantile above it, by 0.6 % at 3 m/s (worked by hand:
    /// 7.898 I_ref against 7.85 I_ref) and 0.08 % at 25 m/s.
    #[test]
    fn the_ninety_percent_quantile_is_the_normal_turbulence_model() {
        let z90 = 1.281_551_565_545; // the standard normal's 90 % quantile
        for category in ["A+", "A", "B", "C"] {
            let i_ref = reference_intensity(category).unwrap();
            for v in [3.0, 5.0, 8.0, 11.4, 15.0, 20.0, 25.0] {
                let (mu, s) = sigma_log_moments(i_ref, v);
                let q90 = (mu + z90 * s).exp();
                let ntm = i_ref * (0.75 * v + 5.6);
                assert!(
                    (q90 / ntm - 1.0).abs() < 1e-2,
                    "{category} {v} m/s: {q90} against {ntm}"
                );
                // And the CDF agrees with its own quantile to erfc's precision (1e-12).
                assert!((sigma_cdf(i_ref, v, q90) - 0.9).abs() < 1e-12);
            }
        }
    }

    /// Bins that cover (0, inf) sum to one; a single intensity is the whole distribution.
    #[test]
    fn intensity_bins_cover_the_distribution() {
        let intensities = [0.08, 0.12, 0.16, 0.2];
        let p: Vec<f64> = (0..intensities.len())
            .map(|j| intensity_bin_probability(0.14, 11.4, &intensities, j))
            .collect();
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!(p.iter().all(|&x| x > 0.0));
        assert_eq!(intensity_bin_probability(0.14, 11.4, &[0.1], 0), 1.0);
    }
}
