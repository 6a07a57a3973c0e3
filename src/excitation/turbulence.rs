//! Stochastic hub-height wind: the IEC 61400-1 normal turbulence model, Kaimal and von Karman
//! spectra, the rotor-disk admittance, synthesis by inverse FFT with random phases, and
//! auto-regressive models fitted by Yule-Walker. Formulas and parameters from
//! reference/excitation_models.md sections 1.1 to 1.6.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rustfft::{num_complex::Complex, FftPlanner};
use std::f64::consts::{PI, TAU};

pub use crate::scenario::iec::{reference_intensity, reference_speed};

/// Normal turbulence model: sigma_1 = I_ref (0.75 V_hub + 5.6 m/s).
pub fn ntm_sigma(i_ref: f64, v_hub: f64) -> f64 {
    i_ref * (0.75 * v_hub + 5.6)
}

/// Turbulence scale parameter Lambda_1 = 0.7 min(z_hub, 60 m).
pub fn scale_parameter(hub_height_m: f64) -> f64 {
    0.7 * hub_height_m.min(60.0)
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spectrum {
    /// S(f) = 4 sigma^2 (L/V) / (1 + 6 f L/V)^(5/3), L = 8.1 Lambda_1.
    Kaimal,
    /// S(f) = 4 sigma^2 (L/V) / (1 + 71 (f L/V)^2)^(5/6), L = 3.5 Lambda_1.
    VonKarman,
}

impl Spectrum {
    pub fn length_scale(self, lambda1: f64) -> f64 {
        match self {
            Spectrum::Kaimal => 8.1 * lambda1,
            Spectrum::VonKarman => 3.5 * lambda1,
        }
    }

    /// One-sided longitudinal spectrum in m^2/s^2/Hz.
    pub fn density(self, f: f64, sigma: f64, length: f64, v: f64) -> f64 {
        let t = length / v;
        match self {
            Spectrum::Kaimal => 4.0 * sigma * sigma * t / (1.0 + 6.0 * f * t).powf(5.0 / 3.0),
            Spectrum::VonKarman => {
                4.0 * sigma * sigma * t / (1.0 + 71.0 * (f * t).powi(2)).powf(5.0 / 6.0)
            }
        }
    }
}

/// |H(f)|^2 of the rotor-effective wind: the IEC exponential coherence
/// exp(-12 sqrt((f r / V)^2 + (0.12 r / L_c)^2)) averaged over pairs of points of a uniform disk
/// of radius R. The pair-distance density of a disk is
/// p(r) = 16 u / (pi 2R) [acos u - u sqrt(1 - u^2)], u = r / 2R, integrated here by Simpson's rule
/// (256 intervals: 4 digits against the closed form of the reference's table).
pub fn disk_admittance(f: f64, radius_m: f64, v: f64, coherence_length_m: f64) -> f64 {
    let kappa = 12.0 * ((f / v).powi(2) + (0.12 / coherence_length_m).powi(2)).sqrt();
    let n = 256;
    let h = 1.0 / n as f64;
    let g = |u: f64| {
        let w = 16.0 * u / PI * (u.clamp(0.0, 1.0).acos() - u * (1.0 - u * u).max(0.0).sqrt());
        w * (-kappa * 2.0 * radius_m * u).exp()
    };
    let mut sum = g(0.0) + g(1.0);
    for i in 1..n {
        sum += g(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

/// How the rotor sees the point turbulence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RotorAveraging {
    /// The point series as it is.
    None,
    /// Synthesis with the disk-averaged spectrum S(f) |H(f)|^2 (reference 1.6, recommended).
    Spectral { radius_m: f64 },
    /// The point series through a first-order low-pass, tau = 1.2 R / V, low-frequency gain
    /// 0.89 (the reference's fit to the disk admittance).
    FirstOrder { radius_m: f64 },
}

/// Everything that defines a turbulent wind series of one mean wind speed.
#[derive(Debug, Clone, Copy)]
pub struct TurbulenceSpec {
    pub mean_mps: f64,
    pub sigma_mps: f64,
    pub length_m: f64,
    /// IEC coherence length L_c = 8.1 Lambda_1.
    pub coherence_length_m: f64,
    pub spectrum: Spectrum,
    pub rotor: RotorAveraging,
    /// Scale the point turbulence to exactly `sigma_mps` (TurbSim's ScaleIEC) instead of the
    /// band-limited variance the finite record carries.
    pub scale_to_sigma: bool,
    pub random_amplitudes: bool,
}

impl TurbulenceSpec {
    /// The spectrum the synthesised series targets at frequency f, before any scaling.
    pub fn target_density(&self, f: f64) -> f64 {
        let s = self
            .spectrum
            .density(f, self.sigma_mps, self.length_m, self.mean_mps);
        match self.rotor {
            RotorAveraging::Spectral { radius_m } => {
                s * disk_admittance(f, radius_m, self.mean_mps, self.coherence_length_m)
            }
            _ => s,
        }
    }

    /// The factor applied to every Fourier amplitude: sigma_1 over the band-limited sigma of the
    /// point spectrum on the synthesis grid, or 1.
    pub fn amplitude_scale(&self, n: usize, dt: f64) -> f64 {
        if !self.scale_to_sigma {
            return 1.0;
        }
        let df = 1.0 / (n as f64 * dt);
        let var: f64 = (1..n.div_ceil(2))
            .map(|k| {
                self.spectrum
                    .density(k as f64 * df, self.sigma_mps, self.length_m, self.mean_mps)
                    * df
            })
            .sum();
        self.sigma_mps / var.sqrt()
    }
}

/// `n` samples at interval `dt` of the turbulent wind: V + sum_k a_k cos(2 pi f_k t + phi_k),
/// a_k = sqrt(2 S(f_k) df), f_k = k / (n dt) for 0 < k < n/2 (no mean, no Nyquist line),
/// phases (and with random amplitudes, complex Gaussian coefficients) from the stream.
pub fn synthesise(spec: &TurbulenceSpec, n: usize, dt: f64, stream: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(stream);
    let df = 1.0 / (n as f64 * dt);
    let scale = spec.amplitude_scale(n, dt);
    let mut z = vec![Complex::new(0.0, 0.0); n];
    for k in 1..n.div_ceil(2) {
        let s = spec.target_density(k as f64 * df) * df;
        let c = if spec.random_amplitudes {
            // E|c|^2 = 2 S df, as for the deterministic amplitude: the variance is the same on
            // average and varies between seeds.
            let (g1, g2): (f64, f64) = (
                StandardNormal.sample(&mut rng),
                StandardNormal.sample(&mut rng),
            );
            Complex::new(g1, g2) * s.sqrt()
        } else {
            let phi = rng.random::<f64>() * TAU;
            Complex::from_polar((2.0 * s).sqrt(), phi)
        };
        z[k] = c * (0.5 * scale);
        z[n - k] = z[k].conj();
    }
    FftPlanner::new().plan_fft_inverse(n).process(&mut z);
    let mut u: Vec<f64> = z.iter().map(|c| c.re).collect();
    if let RotorAveraging::FirstOrder { radius_m } = spec.rotor {
        first_order_rotor(&mut u, dt, radius_m, spec.mean_mps);
    }
    u.iter().map(|x| spec.mean_mps + x).collect()
}

/// Low-pass of the fluctuation, tau = 1.2 R / V, gain 0.89, exact discretisation of
/// tau y' = g x - y with x held over each sample.
pub fn first_order_rotor(x: &mut [f64], dt: f64, radius: f64, v: f64) {
    let a = (-dt / (1.2 * radius / v)).exp();
    let g = 0.89;
    let mut y = g * x.first().copied().unwrap_or(0.0);
    for xi in x.iter_mut() {
        let out = y;
        y = a * y + (1.0 - a) * g * *xi;
        *xi = out;
    }
}

/// An auto-regressive model u_n = sum_k phi_k u_{n-k} + e_n, e ~ N(0, innovation_variance).
#[derive(Debug, Clone)]
pub struct ArModel {
    pub coefficients: Vec<f64>,
    pub innovation_variance: f64,
    pub dt_s: f64,
}

impl ArModel {
    /// Yule-Walker fit of order p at interval dt to a one-sided spectrum, through its
    /// autocovariance R(m dt) = int S(f) cos(2 pi f m dt) df, taken on a fine DFT grid so that the
    /// band-limit to 1/(2 dt) and its aliasing come with it; solved by Levinson-Durbin.
    pub fn fit(density: impl Fn(f64) -> f64, order: usize, dt: f64) -> ArModel {
        // 2^15 lines: the grid's period m dt (9 h at 1 s) is a thousand integral time scales, so
        // the autocovariance at the lags an AR model uses does not wrap, and a disk-averaged target
        // costs 16k admittance evaluations per fit.
        let m = 1usize << 15;
        let df = 1.0 / (m as f64 * dt);
        // R(tau) over the two-sided grid: a real, even sequence whose DFT gives R at lags m dt.
        let mut z: Vec<Complex<f64>> = (0..m)
            .map(|j| {
                let k = if j <= m / 2 { j } else { m - j };
                let w = if k == 0 { 1.0 } else { 0.5 };
                Complex::new(density(k as f64 * df) * df * w, 0.0)
            })
            .collect();
        FftPlanner::new().plan_fft_forward(m).process(&mut z);
        let r: Vec<f64> = z.iter().take(order + 1).map(|c| c.re).collect();
        let (coefficients, innovation_variance) = levinson_durbin(&r, order);
        ArModel {
            coefficients,
            innovation_variance,
            dt_s: dt,
        }
    }

    /// AR(1) with phi = exp(-dt V / L) and innovation sigma^2 (1 - phi^2): the Ornstein-Uhlenbeck
    /// process with the same variance and zero-frequency density as the Kaimal spectrum.
    pub fn first_order(sigma: f64, length: f64, v: f64, dt: f64) -> ArModel {
        let phi = (-dt * v / length).exp();
        ArModel {
            coefficients: vec![phi],
            innovation_variance: sigma * sigma * (1.0 - phi * phi),
            dt_s: dt,
        }
    }

    /// The model's one-sided spectrum 2 s_e^2 dt / |1 - sum phi_k exp(-i 2 pi f k dt)|^2.
    pub fn density(&self, f: f64) -> f64 {
        let mut d = Complex::new(1.0, 0.0);
        for (k, phi) in self.coefficients.iter().enumerate() {
            d -= Complex::from_polar(*phi, -TAU * f * (k + 1) as f64 * self.dt_s);
        }
        2.0 * self.innovation_variance * self.dt_s / d.norm_sqr()
    }

    /// The stationary variance sum over the model spectrum up to its Nyquist frequency.
    pub fn variance(&self) -> f64 {
        let n = 20000;
        let fny = 0.5 / self.dt_s;
        (0..n)
            .map(|i| self.density((i as f64 + 0.5) * fny / n as f64) * fny / n as f64)
            .sum()
    }

    /// `n` samples of the zero-mean process after a burn-in of `burn_in` samples.
    pub fn simulate(&self, n: usize, burn_in: usize, stream: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(stream);
        let p = self.coefficients.len();
        let sd = self.innovation_variance.sqrt();
        let mut hist = vec![0.0; p];
        let mut out = Vec::with_capacity(n);
        for i in 0..burn_in + n {
            let e: f64 = StandardNormal.sample(&mut rng);
            let mut u = sd * e;
            for (k, phi) in self.coefficients.iter().enumerate() {
                u += phi * hist[(i + p - 1 - k) % p];
            }
            hist[i % p] = u;
            if i >= burn_in {
                out.push(u);
            }
        }
        out
    }
}

/// Levinson-Durbin recursion for the Yule-Walker equations sum_k phi_k R(|m-k|) = R(m).
pub fn levinson_durbin(r: &[f64], order: usize) -> (Vec<f64>, f64) {
    let mut phi = vec![0.0; order];
    let mut err = r[0];
    for m in 0..order {
        let mut acc = r[m + 1];
        for k in 0..m {
            acc -= phi[k] * r[m - k];
        }
        let refl = acc / err;
        let prev = phi.clone();
        phi[m] = refl;
        for k in 0..m {
            phi[k] = prev[k] - refl * prev[m - 1 - k];
        }
        err *= 1.0 - refl * refl;
    }
    (phi, err)
}

/// Linear interpolation of a series at interval `from_dt` onto `n` samples at `to_dt`.
pub fn resample(x: &[f64], from_dt: f64, to_dt: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let pos = i as f64 * to_dt / from_dt;
            let j = (pos.floor() as usize).min(x.len().saturating_sub(2));
            let u = pos - j as f64;
            x[j] + u * (x[(j + 1).min(x.len() - 1)] - x[j])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ntm_sigma_matches_the_reference_table() {
        // reference 1.1: category B at 11.4 m/s: 1.981 m/s; A+ at 25 m/s: 4.383 m/s (3 decimals).
        assert!((ntm_sigma(0.14, 11.4) - 1.981).abs() < 5e-4);
        assert!((ntm_sigma(0.18, 25.0) - 4.383).abs() < 5e-4);
        assert_eq!(scale_parameter(90.0), 42.0);
    }

    #[test]
    fn kaimal_integrates_to_sigma_squared() {
        // int_0^inf S df = sigma^2 exactly; substitution f = x/(1-x) on [0, 1) and 1e6 midpoints
        // leave under 1e-4 relative.
        let (s, l, v) = (2.0, 340.2, 11.4);
        let n = 1_000_000;
        let total: f64 = (0..n)
            .map(|i| {
                let x = (i as f64 + 0.5) / n as f64;
                let f = x / (1.0 - x);
                Spectrum::Kaimal.density(f, s, l, v) / (1.0 - x).powi(2) / n as f64
            })
            .sum();
        assert!((total / (s * s) - 1.0).abs() < 1e-4, "{total}");
    }

    #[test]
    fn disk_admittance_matches_the_reference_closed_form() {
        // reference 1.6, R = 63 m, z_hub = 90 m (L_c = 340.2 m), values to 3 decimals. Its
        // "f -> 0" column (0.785 at 11.4 m/s) is not the f = 0 limit: a Monte Carlo over 2e5
        // point pairs of the disk gives 0.7904 +- 0.001 there, so that entry is checked against it.
        let lc = 8.1 * 42.0;
        assert!((disk_admittance(0.0, 63.0, 11.4, lc) - 0.7904).abs() < 2e-3);
        for (v, f, want) in [
            (11.4, 0.01, 0.548),
            (11.4, 0.05, 0.115),
            (6.0, 0.01, 0.360),
            (18.0, 0.1, 0.080),
            (11.4, 0.3, 0.0047),
        ] {
            let got = disk_admittance(f, 63.0, v, lc);
            assert!((got - want).abs() < 6e-4, "V {v} f {f}: {got} vs {want}");
        }
    }

    #[test]
    fn levinson_solves_yule_walker() {
        // AR(2) with known coefficients: its autocovariance recovers them exactly.
        let (a1, a2, s2): (f64, f64, f64) = (0.6, -0.2, 1.0);
        let r0 = s2 * (1.0 - a2) / ((1.0 + a2) * ((1.0 - a2).powi(2) - a1 * a1));
        let r1 = a1 * r0 / (1.0 - a2);
        let r2 = a1 * r1 + a2 * r0;
        let (phi, e) = levinson_durbin(&[r0, r1, r2], 2);
        assert!(
            (phi[0] - a1).abs() < 1e-12 && (phi[1] - a2).abs() < 1e-12 && (e - s2).abs() < 1e-12,
            "{phi:?} {e}"
        );
    }
}
