//! The report's time series and spectra of series cases: traces around an event, Welch
//! spectra with the excitation orders marked, and spectrograms where the speed changes.

use super::chart::esc;
use super::data::{self, RunData, Trace};
use super::page::Page;
use super::plots;
use crate::error::Result;
use std::collections::BTreeSet;
use std::fmt::Write as _;

/// Channels drawn as time traces when a case has them, in this order.
const TRACE_CHANNELS: &[&str] = &[
    "wind_speed_mps",
    "rotor_speed_rpm",
    "generator_torque_nm",
    "lss_torque_nm",
    "hss_mesh_force_n",
    "pitch_angle_rad",
    "grid_voltage_pu",
    "brake_torque_nm",
];
/// At most this many series cases are drawn (faulted cases first), to keep the page small.
const MAX_SERIES_CASES: usize = 4;
/// Time traces and spectra are decimated to the min and max of this many columns.
const DRAW_COLUMNS: usize = 600;
/// Spectra are drawn up to this frequency (the VDI 3834 band's upper edge), or their Nyquist
/// frequency below it.
const SPECTRUM_TOP_HZ: f64 = 2000.0;
/// Excitation marks drawn per spectrum: those at its strongest lines.
const MAX_MARKS: usize = 12;

/// Min and max of each of `columns` equal slices, in time order: peaks survive decimation.
pub fn decimate(t: &[f64], v: &[f64], columns: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(v.len());
    if n <= 2 * columns {
        return t.iter().copied().zip(v.iter().copied()).take(n).collect();
    }
    let mut out = Vec::with_capacity(2 * columns);
    for c in 0..columns {
        let (a, b) = (
            c * n / columns,
            ((c + 1) * n / columns).max(c * n / columns + 1),
        );
        let (mut lo, mut hi) = (a, a);
        for i in a..b {
            if v[i] < v[lo] {
                lo = i;
            }
            if v[i] > v[hi] {
                hi = i;
            }
        }
        let (first, second) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push((t[first], v[first]));
        if second != first {
            out.push((t[second], v[second]));
        }
    }
    out
}

pub(super) fn series(d: &RunData, page: &mut Page) -> Result<()> {
    // Series cases are the cases with spectra; failing those, the cases named in series.parquet.
    let with_spectra: BTreeSet<&str> = d.spectra.keys().map(|k| k.0.as_str()).collect();
    let mut candidates: Vec<&data::CaseInfo> = d
        .cases
        .iter()
        .filter(|c| with_spectra.contains(c.case_id.as_str()))
        .collect();
    if candidates.is_empty() && d.has_series {
        let named = data::series_cases(&d.folders)?;
        candidates = d
            .cases
            .iter()
            .filter(|c| named.contains(&c.case_id))
            .collect();
    }
    if candidates.is_empty() {
        let why = "No case of this run wrote time series; run with --series (a case filter or `all`) to get traces and spectra.";
        page.note("series", why);
        page.note("spectra", why);
        return Ok(());
    }
    // Faulted cases first: their events are what the traces are for.
    candidates.sort_by_key(|c| c.fault == "none");
    let n_series = candidates.len();
    let shown: Vec<&data::CaseInfo> = candidates.into_iter().take(MAX_SERIES_CASES).collect();
    if n_series > shown.len() {
        page.note(
            "series",
            &format!(
                "{} of the run's {n_series} series cases are drawn, faulted cases first.",
                shown.len()
            ),
        );
    }
    let case_set: BTreeSet<String> = shown.iter().map(|c| c.case_id.clone()).collect();
    let mut channels: BTreeSet<String> = TRACE_CHANNELS.iter().map(|s| s.to_string()).collect();
    channels.extend(d.spectra.keys().map(|k| k.1.clone()));
    let traces = data::read_series(&d.folders, &case_set, &channels)?;
    for c in &shown {
        let trace = |ch: &str| traces.get(&(c.case_id.clone(), ch.to_string()));
        let window = event_window(trace("grid_voltage_pu"), trace("brake_torque_nm"));
        let _ = writeln!(
            page.sections.entry("series").or_default(),
            "<h3>{} (design {}, variant {}, {} m/s, fault {})</h3>",
            esc(&c.case_id),
            esc(&c.design),
            esc(&c.variant),
            c.wind_speed_mps,
            esc(&c.fault)
        );
        page.push("series", "<div class=\"grid grid2\">\n");
        for ch in TRACE_CHANNELS {
            let Some(tr) = trace(ch) else { continue };
            let (lo, hi) = match window {
                Some((a, b)) => (
                    tr.t_s.partition_point(|t| *t < a),
                    tr.t_s.partition_point(|t| *t <= b),
                ),
                None => (0, tr.t_s.len()),
            };
            let (t, v) = (&tr.t_s[lo..hi], &tr.value[lo..hi]);
            if v.is_empty() || (v.iter().all(|x| *x == v[0]) && *ch != "rotor_speed_rpm") {
                continue; // a constant (no fault, no brake) says nothing
            }
            let pts = decimate(t, v, DRAW_COLUMNS);
            let note = if pts.len() < t.len() {
                format!(
                    "drawn as the min and max of {DRAW_COLUMNS} columns of its {} samples",
                    t.len()
                )
            } else {
                format!("all {} samples", t.len())
            };
            let svg = plots::trace(&format!("{}: {ch}", c.case_id), &channel_desc(ch), &pts);
            let span = match window {
                Some(_) => format!("around the event, {:.2} s to {:.2} s", t[0], t[t.len() - 1]),
                None => "over the whole case".to_string(),
            };
            page.figure(
                "series",
                &svg,
                &format!("{ch} of case {} {span}, {note}.", c.case_id),
            );
        }
        page.push("series", "</div>\n");
        for ((case, ch, unit), lines) in d
            .spectra
            .range((c.case_id.clone(), String::new(), String::new())..)
        {
            if *case != c.case_id {
                break;
            }
            spectrum_figure(page, case, ch, unit, lines)?;
            if let (Some(tr), Some(speed)) = (trace(ch), trace("rotor_speed_rpm")) {
                let (lo, hi) = bounds(&speed.value);
                if hi > 0.0 && (hi - lo) > 0.1 * hi {
                    spectrogram_figure(page, case, ch, unit, tr, lo, hi)?;
                }
            }
        }
    }
    Ok(())
}

fn bounds(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        })
}

/// "name (unit)" from a channel name's unit suffix.
fn channel_desc(ch: &str) -> String {
    const UNITS: &[(&str, &str)] = &[
        ("_mps", "m/s"),
        ("_rpm", "rpm"),
        ("_nm", "N m"),
        ("_n", "N"),
        ("_rad", "rad"),
        ("_pu", "per unit"),
        ("_w", "W"),
    ];
    UNITS
        .iter()
        .find(|(s, _)| ch.ends_with(s))
        .map_or(ch.to_string(), |(_, u)| format!("{ch} ({u})"))
}

/// From 2 s before to 8 s after the first grid-voltage dip or brake application.
fn event_window(voltage: Option<&Trace>, brake: Option<&Trace>) -> Option<(f64, f64)> {
    let first = |tr: Option<&Trace>, hit: &dyn Fn(f64) -> bool| {
        tr.and_then(|tr| tr.value.iter().position(|v| hit(*v)).map(|i| tr.t_s[i]))
    };
    let t = [first(voltage, &|v| v < 0.99), first(brake, &|v| v > 0.0)]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min);
    t.is_finite().then(|| ((t - 2.0).max(0.0), t + 8.0))
}

fn spectrum_figure(
    page: &mut Page,
    case: &str,
    ch: &str,
    unit: &str,
    lines: &[data::SpectrumLine],
) -> Result<()> {
    let kept: Vec<&data::SpectrumLine> = lines
        .iter()
        .filter(|l| l.frequency_hz <= SPECTRUM_TOP_HZ)
        .collect();
    let f: Vec<f64> = kept.iter().map(|l| l.frequency_hz).collect();
    let a: Vec<f64> = kept.iter().map(|l| l.amplitude).collect();
    let pts = decimate(&f, &a, DRAW_COLUMNS);
    let mut marked: Vec<&&data::SpectrumLine> =
        kept.iter().filter(|l| !l.excitations.is_empty()).collect();
    marked.sort_by(|x, y| y.amplitude.total_cmp(&x.amplitude));
    let marks: Vec<(f64, String)> = marked
        .iter()
        .take(MAX_MARKS)
        .map(|l| (l.frequency_hz, l.excitations.replace(' ', ", ")))
        .collect();
    let top_hz = f.iter().copied().fold(0.0f64, f64::max);
    let svg = plots::spectrum(
        &format!("{case}: {ch}"),
        &format!("amplitude ({unit})"),
        &pts,
        &marks,
        top_hz,
    );
    let names: Vec<String> = marks
        .iter()
        .map(|(f, n)| format!("{f:.1} Hz {n}"))
        .collect();
    page.figure(
        "spectra",
        &svg,
        &format!(
            "Welch amplitude spectrum of {ch} in case {case}, 0 to {top_hz:.0} Hz{}; dashed: the strongest lines near a mesh, shaft or ripple order at the case's mean speed (hover for the order): {}.",
            if pts.len() < f.len() { ", drawn as the min and max of each frequency column" } else { "" },
            if names.is_empty() { "none".to_string() } else { names.join("; ") }
        ),
    );
    Ok(())
}

/// Short-time amplitude spectra of a case whose speed changes: 48 Hann-windowed segments, each
/// band the largest line in it.
fn spectrogram_figure(
    page: &mut Page,
    case: &str,
    ch: &str,
    unit: &str,
    tr: &Trace,
    lo_rpm: f64,
    hi_rpm: f64,
) -> Result<()> {
    const SEGMENTS: usize = 48;
    const BANDS: usize = 64;
    let n = tr.value.len();
    if n < 2 * SEGMENTS || tr.t_s.len() < 2 {
        return Ok(());
    }
    let dt = (tr.t_s[n - 1] - tr.t_s[0]) / (n - 1) as f64;
    let seg = n / SEGMENTS;
    let top = SPECTRUM_TOP_HZ.min(0.5 / dt);
    let df_band = top / BANDS as f64;
    let mut planner = rustfft::FftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(seg);
    let window: Vec<f64> = (0..seg)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / seg as f64).cos())
        .collect();
    let gain: f64 = window.iter().sum();
    let mut cells = vec![vec![0.0; BANDS]; SEGMENTS];
    let mut buf = vec![rustfft::num_complex::Complex::new(0.0, 0.0); seg];
    for (s, row) in cells.iter_mut().enumerate() {
        let x = &tr.value[s * seg..(s + 1) * seg];
        let mean = x.iter().sum::<f64>() / seg as f64;
        for (b, (v, w)) in buf.iter_mut().zip(x.iter().zip(&window)) {
            *b = rustfft::num_complex::Complex::new((v - mean) * w, 0.0);
        }
        fft.process(&mut buf);
        for (k, c) in buf.iter().enumerate().take(seg / 2 + 1).skip(1) {
            let f = k as f64 / (seg as f64 * dt);
            let band = (f / df_band) as usize;
            if band < BANDS {
                row[band] = f64::max(row[band], 2.0 * c.norm() / gain);
            }
        }
    }
    let times: Vec<f64> = (0..SEGMENTS).map(|s| tr.t_s[s * seg]).collect();
    let freqs: Vec<f64> = (0..BANDS).map(|b| b as f64 * df_band).collect();
    let svg = plots::spectrogram(
        &format!("{case}: {ch} spectrogram"),
        &times,
        seg as f64 * dt,
        &freqs,
        df_band,
        &cells,
    );
    page.figure(
        "spectra",
        &svg,
        &format!(
            "Spectrogram of {ch} ({unit}) in case {case}, whose rotor speed runs from {lo_rpm:.1} to {hi_rpm:.1} rpm: {SEGMENTS} Hann-windowed segments of {:.3} s, each {df_band:.1} Hz band coloured by its largest line in decades below the peak.",
            seg as f64 * dt
        ),
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Decimation keeps every column's extremes, so the drawn trace has the series' own min
    /// and max, in time order, and at most two points per column.
    #[test]
    fn decimation_keeps_the_extremes() {
        let n = 100_003;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let v: Vec<f64> = (0..n)
            .map(|i| (i as f64 * 0.0137).sin() + if i == 77_777 { 5.0 } else { 0.0 })
            .collect();
        let d = decimate(&t, &v, 600);
        assert!(d.len() <= 1200);
        let (lo, hi) = bounds(&v);
        assert_eq!(d.iter().map(|p| p.1).fold(f64::INFINITY, f64::min), lo);
        assert_eq!(d.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max), hi);
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
        // Short series are drawn whole.
        assert_eq!(decimate(&t[..1000], &v[..1000], 600).len(), 1000);
    }
}
