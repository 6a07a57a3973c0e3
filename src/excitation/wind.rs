//! Hub-height wind series, synthesised once per case on the host in f64 and sampled at the
//! study's wind rate; the lanes interpolate linearly between samples.

use super::turbulence::{self, ArModel, RotorAveraging, Spectrum, TurbulenceSpec};
use crate::scenario::{
    IecTurbulence, RotorEffective, SpectrumKind, Study, TurbulenceScaling, WindModel,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The IEC turbulence of a mean wind speed as the synthesis needs it: sigma_1 from the normal
/// turbulence model, or `intensity` V where the case has a turbulence intensity.
pub fn turbulence_spec(
    iec: &IecTurbulence,
    spectrum: SpectrumKind,
    random_amplitudes: bool,
    rotor_radius_m: f64,
    mean: f64,
    intensity: Option<f64>,
) -> TurbulenceSpec {
    let i_ref =
        turbulence::reference_intensity(&iec.turbulence_category).expect("validated category");
    let lambda1 = turbulence::scale_parameter(iec.hub_height_m);
    let spectrum = match spectrum {
        SpectrumKind::Kaimal => Spectrum::Kaimal,
        SpectrumKind::VonKarman => Spectrum::VonKarman,
    };
    TurbulenceSpec {
        mean_mps: mean,
        sigma_mps: intensity.map_or(turbulence::ntm_sigma(i_ref, mean), |ti| ti * mean),
        length_m: spectrum.length_scale(lambda1),
        coherence_length_m: 8.1 * lambda1,
        spectrum,
        rotor: match iec.rotor_effective {
            RotorEffective::Spectral => RotorAveraging::Spectral {
                radius_m: rotor_radius_m,
            },
            RotorEffective::FirstOrder => RotorAveraging::FirstOrder {
                radius_m: rotor_radius_m,
            },
            RotorEffective::None => RotorAveraging::None,
        },
        scale_to_sigma: iec.scaling == TurbulenceScaling::IecSigma,
        random_amplitudes,
    }
}

/// `n` samples at the study's wind rate from t = 0, for mean speed `mean`, the case's turbulence
/// intensity (none: the normal turbulence model) and the realisation's stream seed.
pub fn wind_series(
    study: &Study,
    mean: f64,
    intensity: Option<f64>,
    stream: u64,
    n: usize,
) -> Vec<f64> {
    let wind = &study.wind;
    let dt = 1.0 / wind.sample_rate_hz;
    let radius = study.turbine.rotor_radius_m;
    match &wind.model {
        // A file-driven case reports its mean wind unless the file has a wind channel, which the
        // decoupled excitation reads itself.
        WindModel::Constant | WindModel::File { .. } => vec![mean; n],
        WindModel::Sinusoid {
            amplitudes,
            angular_frequencies_radps,
            random_phase,
        } => {
            let mut rng = ChaCha8Rng::seed_from_u64(stream);
            let phases: Vec<f64> = amplitudes
                .iter()
                .map(|_| {
                    if *random_phase {
                        rng.random::<f64>() * std::f64::consts::TAU
                    } else {
                        0.0
                    }
                })
                .collect();
            (0..n)
                .map(|i| {
                    let t = i as f64 * dt;
                    let dip: f64 = amplitudes
                        .iter()
                        .zip(angular_frequencies_radps)
                        .zip(&phases)
                        .map(|((a, w), p)| a * (w * t + p).cos())
                        .sum();
                    mean * (1.0 - dip)
                })
                .collect()
        }
        WindModel::IecTurbulence {
            spectrum,
            random_amplitudes,
            ..
        } => {
            let spec = turbulence_spec(
                &wind.model.iec().expect("an IEC model"),
                *spectrum,
                *random_amplitudes,
                radius,
                mean,
                intensity,
            );
            turbulence::synthesise(&spec, n, dt, stream)
        }
        WindModel::Ar {
            order,
            sample_period_s,
            ..
        } => {
            let spec = turbulence_spec(
                &wind.model.iec().expect("an IEC model"),
                SpectrumKind::Kaimal,
                false,
                radius,
                mean,
                intensity,
            );
            let model = fitted_ar(&spec, *order, *sample_period_s);
            ar_series(&spec, &model, n, dt, stream)
        }
        WindModel::Ar1 {
            sample_period_s, ..
        } => {
            let spec = turbulence_spec(
                &wind.model.iec().expect("an IEC model"),
                SpectrumKind::Kaimal,
                false,
                radius,
                mean,
                intensity,
            );
            let model = ArModel::first_order(spec.sigma_mps, spec.length_m, mean, *sample_period_s);
            ar_series(&spec, &model, n, dt, stream)
        }
    }
}

thread_local! {
    /// Yule-Walker fits by (target, order, interval): a fit depends on the mean wind and the
    /// turbulence parameters only, not on the seed, the design or the variant, so one fit serves
    /// every case of a wind bin.
    static AR_FITS: std::cell::RefCell<Vec<(String, ArModel)>> = const { std::cell::RefCell::new(Vec::new()) };
}

fn fitted_ar(spec: &TurbulenceSpec, order: usize, period: f64) -> ArModel {
    let key = format!("{spec:?}/{order}/{period}");
    AR_FITS.with(|cache| {
        if let Some((_, m)) = cache.borrow().iter().find(|(k, _)| *k == key) {
            return m.clone();
        }
        let m = ArModel::fit(|f| spec.target_density(f), order, period);
        let mut c = cache.borrow_mut();
        // A study has a few dozen wind bins at most; keep the cache from growing without bound.
        if c.len() >= 64 {
            c.remove(0);
        }
        c.push((key, m.clone()));
        m
    })
}

/// Simulates an AR model at its own interval, scales it to sigma_1 if asked, applies a first-order
/// rotor filter where chosen, and interpolates to the wind rate.
fn ar_series(spec: &TurbulenceSpec, model: &ArModel, n: usize, dt: f64, stream: u64) -> Vec<f64> {
    let coarse_n = ((n as f64 * dt) / model.dt_s).ceil() as usize + 2;
    // Burn-in of ten integral time scales, so that the start carries no memory of zero.
    let burn_in = (10.0 * spec.length_m / spec.mean_mps / model.dt_s).ceil() as usize
        + model.coefficients.len();
    let mut u = model.simulate(coarse_n, burn_in, stream);
    let scale = if spec.scale_to_sigma {
        match spec.rotor {
            // The model targets the disk-averaged spectrum; scale as the point series would be.
            RotorAveraging::Spectral { .. } => spec.amplitude_scale(coarse_n.max(2), model.dt_s),
            _ => spec.sigma_mps / model.variance().sqrt(),
        }
    } else {
        1.0
    };
    for x in u.iter_mut() {
        *x *= scale;
    }
    let mut fine = turbulence::resample(&u, model.dt_s, dt, n);
    if let RotorAveraging::FirstOrder { radius_m } = spec.rotor {
        turbulence::first_order_rotor(&mut fine, dt, radius_m, spec.mean_mps);
    }
    fine.iter().map(|x| spec.mean_mps + x).collect()
}
