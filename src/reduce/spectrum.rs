//! Amplitude spectra and power spectral densities of a series by Welch's method: segments of
//! `segment` samples with 50 % overlap, each with its mean removed and a Hann window
//! w_n = 0.5 (1 - cos(2 pi n / N)) (periodic form), their FFTs averaged. One-sided:
//! - amplitude A_k = 2 |X_k| / sum(w), averaged over segments: a sinusoid of amplitude A on a
//!   bin reads A there (the window's coherent gain divided out);
//! - PSD P_k = 2 |X_k|^2 / (f_s sum(w^2)), averaged: unit^2/Hz, whose sum times the bin width is
//!   the series' variance (Parseval with the window's energy divided out).
//!
//! DC and Nyquist lines are not doubled.

use rustfft::{num_complex::Complex, FftPlanner};

#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    pub frequency_hz: Vec<f64>,
    pub amplitude: Vec<f64>,
    pub psd: Vec<f64>,
    /// Segments averaged.
    pub segments: usize,
}

/// Welch's estimate of `x` sampled at `fs` Hz in segments of `segment` samples (the whole series
/// when it is shorter). None for fewer than 4 samples.
pub fn welch(x: &[f64], fs: f64, segment: usize) -> Option<Spectrum> {
    let n = segment.min(x.len());
    if n < 4 {
        return None;
    }
    let hop = (n / 2).max(1);
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 * (1.0 - (std::f64::consts::TAU * i as f64 / n as f64).cos()))
        .collect();
    let (sw, sw2): (f64, f64) = (w.iter().sum(), w.iter().map(|v| v * v).sum());
    let fft = FftPlanner::new().plan_fft_forward(n);
    let bins = n / 2 + 1;
    let (mut amp, mut psd) = (vec![0.0; bins], vec![0.0; bins]);
    let mut segments = 0;
    let mut buf = vec![Complex::new(0.0, 0.0); n];
    let mut start = 0;
    while start + n <= x.len() {
        let seg = &x[start..start + n];
        let mean = seg.iter().sum::<f64>() / n as f64;
        for ((b, v), wi) in buf.iter_mut().zip(seg).zip(&w) {
            *b = Complex::new((v - mean) * wi, 0.0);
        }
        fft.process(&mut buf);
        for k in 0..bins {
            let one_sided = if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
                1.0
            } else {
                2.0
            };
            let m = buf[k].norm();
            amp[k] += one_sided * m / sw;
            psd[k] += one_sided * m * m / (fs * sw2);
        }
        segments += 1;
        start += hop;
    }
    for v in amp.iter_mut().chain(psd.iter_mut()) {
        *v /= segments as f64;
    }
    Some(Spectrum {
        frequency_hz: (0..bins).map(|k| k as f64 * fs / n as f64).collect(),
        amplitude: amp,
        psd,
        segments,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sinusoid_on_a_bin_reads_its_amplitude() {
        // 3.5 N at 50 Hz on a 1 kHz series, 1 s segments (1 Hz bins), 4 s: 7 segments.
        let fs = 1000.0;
        let x: Vec<f64> = (0..4000)
            .map(|i| 10.0 + 3.5 * (std::f64::consts::TAU * 50.0 * i as f64 / fs + 0.3).sin())
            .collect();
        let s = welch(&x, fs, 1000).unwrap();
        assert_eq!(s.segments, 7);
        assert_eq!(s.frequency_hz[50], 50.0);
        // The Hann window's coherent gain is exact on a bin: to round-off.
        assert!((s.amplitude[50] - 3.5).abs() < 1e-9, "{}", s.amplitude[50]);
        // The mean is removed; a Hann window leaks into the two neighbours only (half each).
        assert!(s.amplitude[0].abs() < 1e-9);
        assert!((s.amplitude[49] - 1.75).abs() < 1e-9 && s.amplitude[47] < 1e-9);
        // Parseval: the PSD integrates to the variance A^2 / 2.
        let var: f64 = s.psd.iter().sum::<f64>() * (fs / 1000.0);
        assert!((var / (3.5 * 3.5 / 2.0) - 1.0).abs() < 1e-9, "{var}");
    }

    #[test]
    fn white_noise_integrates_to_its_variance() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let x: Vec<f64> = (0..65_536).map(|_| rng.random_range(-1.0..1.0)).collect();
        let var = 1.0 / 3.0; // uniform on [-1, 1]
        let s = welch(&x, 2000.0, 1024).unwrap();
        let integral: f64 = s.psd.iter().sum::<f64>() * 2000.0 / 1024.0;
        // 127 averaged segments: the estimate's own scatter is a few 1e-3 (2 % allowed).
        assert!((integral / var - 1.0).abs() < 0.02, "{integral}");
        // And it is flat: var / (fs / 2) per Hz, within the scatter of 127 segments (15 %).
        let level = var / 1000.0;
        let mid: f64 = s.psd[100..400].iter().sum::<f64>() / 300.0;
        assert!((mid / level - 1.0).abs() < 0.15, "{mid} against {level}");
    }
}
