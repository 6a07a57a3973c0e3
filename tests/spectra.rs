//! spectra.parquet: Welch spectra of series cases, with the excitations marked at the case's
//! mean rotor speed. At constant wind the HSS mesh force peaks at the mesh frequency z n / 60,
//! in the bin marked `hss_mesh_1x`.

mod common;

use common::*;

#[test]
fn the_mesh_force_spectrum_peaks_in_the_bin_marked_with_the_mesh_frequency() {
    let out = run_study(
        "spectra",
        "nrel5mw-steady",
        &[
            "--cases",
            "wind_speed_mps=16",
            "--series",
            "all",
            "--set",
            "series.sample_rate_hz=0",
            "--set",
            "study.duration_s=6.0",
            "--set",
            "study.transient_s=4.0",
            "--set",
            "series.spectrum_segment_s=0.5",
        ],
    );
    let rows = rows(&out.join("spectra/data.parquet"));
    let mesh: Vec<_> = rows
        .iter()
        .filter(|r| s(r, "channel") == "hss_mesh_force_n")
        .collect();
    // 0.5 s segments of a 20 kHz series: 10,000 samples, 5,001 one-sided bins of 2 Hz.
    assert_eq!(mesh.len(), 5001);
    assert_eq!(s(mesh[0], "unit"), "N");
    assert_eq!(s(mesh[0], "psd_unit"), "(N)^2/Hz");
    let df = f(mesh[1], "frequency_hz");
    assert!((df - 2.0).abs() < 1e-12);
    // The largest line above 20 Hz (away from the slow drivetrain and controller modes).
    let peak = mesh
        .iter()
        .filter(|r| f(r, "frequency_hz") > 20.0)
        .max_by(|a, b| f(a, "amplitude").total_cmp(&f(b, "amplitude")))
        .unwrap();
    // z n / 60 from the HSS pinion's 24 teeth and the case's mean HSS speed.
    let st = stats(&out);
    let id = s(mesh[0], "case_id");
    let n_hss = st[&(id.clone(), "hss_speed_rpm".to_string())][0];
    let f_mesh = 24.0 * n_hss / 60.0;
    let f_peak = f(peak, "frequency_hz");
    assert!(
        (f_peak - f_mesh).abs() <= df,
        "peak at {f_peak} Hz, mesh frequency {f_mesh} Hz"
    );
    // The bin nearest z n / 60 carries the mark.
    let marked: Vec<f64> = mesh
        .iter()
        .filter(|r| s(r, "excitations").split(' ').any(|m| m == "hss_mesh_1x"))
        .map(|r| f(r, "frequency_hz"))
        .collect();
    assert_eq!(marked.len(), 1, "{marked:?}");
    assert!(
        (marked[0] - f_mesh).abs() <= 0.5 * df + 1e-9,
        "{marked:?} against {f_mesh}"
    );
    // The PSD integrates to the channel's variance over the series window (Parseval; the
    // segments' Hann windows weigh the window's middle more, and its mean is removed per
    // segment: 5 % allowed).
    let var: f64 = mesh.iter().map(|r| f(r, "psd")).sum::<f64>() * df;
    let std = st[&(id, "hss_mesh_force_n".to_string())][1];
    assert!(
        (var / (std * std) - 1.0).abs() < 0.05,
        "{var} against {}",
        std * std
    );
}

#[test]
fn the_housing_acceleration_rms_is_the_band_power_of_the_bearing_forces() {
    // nrel5mw-bending's high-speed stage in a 2000 kg housing (an estimate for the test); the
    // RMS in vibration.parquet (Welch, Hann, 0.5 s segments) against the same band's power from
    // one rectangular-window FFT of the whole series (Parseval), computed here.
    let study = shipped("nrel5mw-bending").replace(
        "pinion_mass_kg = 183.0",
        "housing_mass_kg = 2000.0\npinion_mass_kg = 183.0",
    );
    let path = scenario_file("housing", &study);
    let out = run_study(
        "housing",
        path.to_str().unwrap(),
        &[
            "--cases",
            "variant=DT1,design=LC1,wind_speed_mps=11.4,seed=1",
            "--series",
            "all",
            "--set",
            "series.sample_rate_hz=0",
            "--set",
            "study.duration_s=4.0",
            "--set",
            "study.transient_s=2.0",
            "--set",
            "series.spectrum_segment_s=0.5",
        ],
    );
    let vib = rows(&out.join("vibration/data.parquet"));
    assert_eq!(vib.len(), 3, "x, y and z of the hss housing");
    let series = rows(&out.join("series/data.parquet"));
    for axis in ["x", "y", "z"] {
        let r = vib.iter().find(|r| s(r, "axis") == axis).unwrap();
        assert_eq!(s(r, "stage"), "hss");
        assert_eq!(f(r, "limit_mps2"), 7.5);
        let chans = [
            format!("hss_bearing_{axis}_force_n"),
            format!("hss_wheel_bearing_{axis}_force_n"),
        ];
        // a(t) = -(F_pinion + F_wheel) / m, sample by sample.
        let mut by_t: std::collections::BTreeMap<u64, f64> = Default::default();
        for row in series.iter().filter(|x| chans.contains(&s(x, "channel"))) {
            *by_t.entry(f(row, "t_s").to_bits()).or_default() -= f(row, "value") / 2000.0;
        }
        let a: Vec<f64> = by_t.values().copied().collect();
        let n = a.len();
        let mean = a.iter().sum::<f64>() / n as f64;
        use rustfft::{num_complex::Complex, FftPlanner};
        let mut buf: Vec<Complex<f64>> = a.iter().map(|v| Complex::new(v - mean, 0.0)).collect();
        FftPlanner::new().plan_fft_forward(n).process(&mut buf);
        let df = 20_000.0 / n as f64;
        let band: f64 = (1..n / 2)
            .filter(|&k| (10.0..=2000.0).contains(&(k as f64 * df)))
            .map(|k| 2.0 * buf[k].norm_sqr() / (n as f64 * n as f64))
            .sum();
        let want = band.sqrt();
        let got = f(r, "acceleration_rms_mps2");
        // Two estimates of one band power: Welch's averaged Hann segments and one rectangular
        // FFT differ by their leakage at the band edges and their variance (10 % allowed).
        assert!(
            (got / want - 1.0).abs() < 0.1,
            "{axis}: {got} against {want} m/s^2"
        );
        assert!(got > 0.0);
    }
}

#[test]
fn a_mesh_line_above_the_nyquist_frequency_is_marked_where_it_folds() {
    // 400 Hz series of the steady study at 16 m/s: the HSS mesh line near 470 Hz lies above the
    // 200 Hz Nyquist frequency and folds onto |f - 400| Hz.
    let out = run_study(
        "spectra-alias",
        "nrel5mw-steady",
        &[
            "--cases",
            "wind_speed_mps=16",
            "--series",
            "all",
            "--set",
            "series.sample_rate_hz=400",
            "--set",
            "study.duration_s=6.0",
            "--set",
            "study.transient_s=4.0",
            "--set",
            "series.spectrum_segment_s=0.5",
        ],
    );
    let rows = rows(&out.join("spectra/data.parquet"));
    let mesh: Vec<_> = rows
        .iter()
        .filter(|r| s(r, "channel") == "hss_mesh_force_n")
        .collect();
    let df = f(mesh[1], "frequency_hz");
    let st = stats(&out);
    let id = s(mesh[0], "case_id");
    let f_mesh = 24.0 * st[&(id, "hss_speed_rpm".to_string())][0] / 60.0;
    assert!(f_mesh > 200.0, "{f_mesh} Hz is above the Nyquist frequency");
    // Independent: a line at f sampled at fs appears at |f - fs round(f / fs)|.
    let folded = (f_mesh - 400.0 * (f_mesh / 400.0).round()).abs();
    let marked: Vec<f64> = mesh
        .iter()
        .filter(|r| {
            s(r, "excitations")
                .split(' ')
                .any(|m| m == "alias:hss_mesh_1x")
        })
        .map(|r| f(r, "frequency_hz"))
        .collect();
    assert_eq!(marked.len(), 1, "{marked:?}");
    assert!(
        (marked[0] - folded).abs() <= 0.5 * df + 1e-9,
        "{marked:?} against {folded}"
    );
    // The folded line is in the spectrum where the mark says: the largest line above 20 Hz,
    // within a bin of it.
    let peak = mesh
        .iter()
        .filter(|r| f(r, "frequency_hz") > 20.0)
        .max_by(|a, b| f(a, "amplitude").total_cmp(&f(b, "amplitude")))
        .unwrap();
    assert!(
        (f(peak, "frequency_hz") - folded).abs() <= df,
        "peak at {} Hz, folded mesh line at {folded} Hz",
        f(peak, "frequency_hz")
    );
    // The run said so in its notices.
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_manifest.json")).unwrap())
            .unwrap();
    let notices = m["notices"].to_string();
    assert!(
        notices.contains("hss_mesh_1x") && notices.contains("Nyquist 200 Hz"),
        "{notices}"
    );
}
