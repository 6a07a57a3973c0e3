//! Post-processing of a series case's decimated series, once its lane is solved: Welch spectra
//! of chosen channels with the excitations marked on their bins, and each housing's
//! acceleration as an RMS in the VDI 3834-1 gearbox band.

use super::spectrum::welch;
use super::LaneResult;
use crate::model::Assembled;

/// The frequency band of VDI 3834-1's gearbox acceleration, Hz, and the zone boundary paper 004
/// holds its high-speed shaft to, m/s^2 (paper 004: "7.5 m/s^2 in VDI 3834").
pub const VDI_BAND_HZ: (f64, f64) = (10.0, 2000.0);
pub const VDI_LIMIT_MPS2: f64 = 7.5;

/// How a run's series are sampled for Welch's method: the sample rate, Hz, and the segment in
/// samples.
#[derive(Debug, Clone, Copy)]
pub struct WelchSampling {
    pub sample_rate_hz: f64,
    pub segment: usize,
}

impl WelchSampling {
    /// Series decimated to one block of `series_every` steps of `time_step_s`, in segments of
    /// `segment_s` seconds (at least 4 samples).
    pub fn of(series_every: u32, time_step_s: f64, segment_s: f64) -> Self {
        let fs = 1.0 / (series_every as f64 * time_step_s);
        let segment = (segment_s * fs).round().max(4.0) as usize;
        WelchSampling {
            sample_rate_hz: fs,
            segment,
        }
    }
}

/// Where a line at `f` Hz appears in a series sampled at `fs` Hz: folded into [0, fs / 2].
pub fn folded_hz(f: f64, fs: f64) -> f64 {
    (f - fs * (f / fs).round()).abs()
}

/// The excitations a model has (its meshes' harmonics up to those its stiffness carries, at
/// least the fundamental, and the designs' ripple orders) that lie above the Nyquist frequency
/// of a series sampled at `fs` Hz at rotor speed `rotor_rpm`: (name, frequency, folded), Hz.
pub fn aliased_excitations(
    model: &Assembled,
    ripple_orders: &[u32],
    fs: f64,
    rotor_rpm: f64,
) -> Vec<(String, f64, f64)> {
    let harmonics = (model.program.n_stiffness_harmonics() as u32).max(1);
    crate::model::campbell::excitations(model, ripple_orders, harmonics)
        .into_iter()
        .filter(|e| e.kind != "shaft")
        .map(|e| {
            let f = e.frequency_hz(rotor_rpm);
            (e.name, f, folded_hz(f, fs))
        })
        .filter(|&(_, f, _)| f > 0.5 * fs)
        .collect()
}

/// One housing axis's acceleration RMS in the VDI band and the limit it is held to.
pub struct HousingVibration<'a> {
    pub stage: &'a str,
    pub axis: &'a str,
    pub acceleration_rms_mps2: f64,
    pub limit_mps2: f64,
}

/// Each housing's acceleration, the sum of its bearings' support forces over its mass, as an
/// RMS in the VDI 3834 gearbox band from its Welch PSD (the series' sample rate permitting).
pub fn housing_vibration<'a>(
    model: &'a Assembled,
    r: &LaneResult,
    sampling: WelchSampling,
) -> Vec<HousingVibration<'a>> {
    let nc = model.channels.len();
    let WelchSampling {
        sample_rate_hz: fs,
        segment,
    } = sampling;
    let mut out = vec![];
    for h in &model.housings {
        for (axis, chans) in &h.axes {
            // The bearings push the housing back as hard as they push the gears.
            let a: Vec<f64> = r
                .series
                .chunks(nc)
                .map(|b| -chans.iter().map(|&c| b[c]).sum::<f64>() / h.mass_kg)
                .collect();
            let Some(sp) = welch(&a, fs, segment) else {
                continue;
            };
            let df = sp.frequency_hz.get(1).copied().unwrap_or(fs);
            let power: f64 = sp
                .frequency_hz
                .iter()
                .zip(&sp.psd)
                .filter(|(f, _)| (VDI_BAND_HZ.0..=VDI_BAND_HZ.1).contains(*f))
                .map(|(_, p)| p * df)
                .sum();
            out.push(HousingVibration {
                stage: &h.stage,
                axis,
                acceleration_rms_mps2: power.sqrt(),
                limit_mps2: VDI_LIMIT_MPS2,
            });
        }
    }
    out
}

/// One channel's Welch spectrum, each bin with the names of the excitations nearest it
/// (space-separated, empty where none is).
pub struct ChannelSpectrum<'a> {
    pub channel: &'a str,
    pub unit: &'a str,
    pub spectrum: super::spectrum::Spectrum,
    pub marks: Vec<String>,
}

/// Welch spectra of the named channels of a series case, each bin nearest an excitation at the
/// case's mean rotor speed marked with its names: mesh and shaft orders up to `harmonics`, and
/// the design's ripple `orders`.
pub fn channel_spectra<'a>(
    model: &'a Assembled,
    names: &'a [String],
    orders: &[u32],
    harmonics: u32,
    r: &LaneResult,
    sampling: WelchSampling,
) -> Vec<ChannelSpectrum<'a>> {
    let nc = model.channels.len();
    if r.series.is_empty() || names.is_empty() {
        return vec![];
    }
    let WelchSampling {
        sample_rate_hz: fs,
        segment,
    } = sampling;
    let rpm = model
        .channel_index("rotor_speed_rpm")
        .map_or(0.0, |i| r.stats[i].mean);
    let excitations = crate::model::campbell::excitations(model, orders, harmonics);
    let mut out = vec![];
    for name in names {
        let Some(c) = model.channel_index(name) else {
            continue;
        };
        let x: Vec<f64> = r.series.chunks(nc).map(|b| b[c]).collect();
        let Some(sp) = welch(&x, fs, segment) else {
            continue;
        };
        let df = sp.frequency_hz.get(1).copied().unwrap_or(fs);
        let mut marks = vec![String::new(); sp.frequency_hz.len()];
        for e in &excitations {
            // A line above the Nyquist frequency shows where it folds to, marked as an alias:
            // the block means attenuate it (a sinc) but do not remove it.
            let f = e.frequency_hz(rpm);
            let (at, name) = if f > 0.5 * fs {
                (folded_hz(f, fs), format!("alias:{}", e.name))
            } else {
                (f, e.name.clone())
            };
            let k = (at / df).round() as usize;
            if k > 0 && k < marks.len() {
                if !marks[k].is_empty() {
                    marks[k].push(' ');
                }
                marks[k].push_str(&name);
            }
        }
        out.push(ChannelSpectrum {
            channel: name,
            unit: &model.channels[c].unit,
            spectrum: sp,
            marks,
        });
    }
    out
}
