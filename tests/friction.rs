//! Tooth friction on the high-speed stage (scenarios/hss-stage-friction.toml, paper 000): the
//! vibration grows with the friction coefficient, the smoothed sign's width does not matter, and
//! the mesh frequency and its harmonic stand out in the spectra.

mod common;

use common::*;
use std::collections::BTreeMap;

fn scenario() -> String {
    shipped("hss-stage-friction")
}

/// Runs the study's normal-production cases cut to 5 s (2 s transient) and returns, per
/// variant, the mean and standard deviation of `channels`.
fn run(
    study: &str,
    tag: &str,
    channels: &[&str],
    extra: &[&str],
) -> BTreeMap<String, Vec<[f64; 2]>> {
    let path = scenario_file(tag, study);
    let out = temp_path(tag);
    let mut args = vec![
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--cases",
        "fault=none",
        "--set",
        "study.duration_s=5.0",
        "--set",
        "study.transient_s=2.0",
    ];
    args.extend_from_slice(extra);
    let o = drivelanes(&args);
    assert!(o.status.success(), "{}", text(&o));
    let st = stats(&out);
    let mut by_variant = BTreeMap::new();
    for c in rows(&out.join("cases.parquet")) {
        let id = s(&c, "case_id");
        let v: Vec<[f64; 2]> = channels
            .iter()
            .map(|ch| {
                let x = st[&(id.clone(), ch.to_string())];
                [x[0], x[1]]
            })
            .collect();
        by_variant.insert(s(&c, "variant"), v);
    }
    by_variant
}

#[test]
fn the_vibration_grows_with_the_friction_coefficient() {
    let ch = [
        "hss_mesh_force_n",
        "hss_bearing_x_force_n",
        "hss_bearing_y_force_n",
    ];
    let r = run(&scenario(), "friction-mu", &ch, &[]);
    for (k, name) in ch.iter().enumerate() {
        let (s0, s1, s6) = (r["mu0"][k][1], r["mu01"][k][1], r["mu06"][k][1]);
        // Paper 000: the amplitudes grow with mu (0, 0.1, 0.6); here by at least half again
        // at each step (seen: the mesh force's std 513, 4798, 27953 N).
        assert!(
            s1 > 1.5 * s0 && s6 > 1.5 * s1,
            "{name}: std {s0}, {s1}, {s6}"
        );
    }
    // The mean mesh force carries the load whatever the friction (within 2 %, seen 1.1 %:
    // friction moves part of the torque to the friction arms).
    for v in ["mu01", "mu06"] {
        let (m0, m) = (r["mu0"][0][0], r[v][0][0]);
        assert!((m / m0 - 1.0).abs() < 0.02, "{v}: mean {m} against {m0}");
    }
}

#[test]
fn the_smoothed_sign_width_does_not_change_the_result() {
    // The sign of the sliding speed smoothed over 1 mm/s (default), 0.5 and 2 mm/s: sliding
    // speeds reach about 2 m/s, so the smoothing touches a few per mille of each mesh cycle.
    // Seen: standard deviations within 0.3 %, means within 1e-4; allowed 1 % and 1e-3.
    let ch = ["hss_mesh_force_n", "hss_bearing_x_force_n"];
    let base = run(&scenario(), "friction-width-1", &ch, &[]);
    for (tag, v) in [("friction-width-05", "5e-4"), ("friction-width-2", "2e-3")] {
        let text = scenario()
            .replace(
                "friction = { coefficient = 0.1 }",
                &format!("friction = {{ coefficient = 0.1, smoothing_speed_mps = {v} }}"),
            )
            .replace(
                "friction = { coefficient = 0.6 }",
                &format!("friction = {{ coefficient = 0.6, smoothing_speed_mps = {v} }}"),
            );
        let r = run(&text, tag, &ch, &[]);
        for variant in ["mu01", "mu06"] {
            for k in 0..ch.len() {
                let ([m0, s0], [m, s]) = (base[variant][k], r[variant][k]);
                assert!(
                    (m - m0).abs() <= 1e-3 * m0.abs().max(s0),
                    "{variant} {}: mean {m} against {m0}",
                    ch[k]
                );
                assert!(
                    (s / s0 - 1.0).abs() < 0.01,
                    "{variant} {}: std {s} against {s0}",
                    ch[k]
                );
            }
        }
    }
}

#[test]
fn the_mesh_frequency_and_its_harmonic_stand_out_in_the_spectra() {
    let path = scenario_file("friction-spectra", &scenario());
    let out = temp_path("friction-spectra");
    let o = drivelanes(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--cases",
        "fault=none,variant=mu01",
        "--series",
        "all",
        "--set",
        "study.duration_s=5.0",
        "--set",
        "study.transient_s=2.0",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let spec: Vec<_> = rows(&out.join("spectra.parquet"))
        .into_iter()
        .filter(|r| s(r, "channel") == "hss_mesh_force_n")
        .collect();
    let amp: Vec<f64> = spec.iter().map(|r| f(r, "amplitude")).collect();
    let st = stats(&out);
    let id = s(&spec[0], "case_id");
    let f_mesh = 24.0 * st[&(id, "hss_speed_rpm".to_string())][0] / 60.0;
    for (mark, h) in [("hss_mesh_1x", 1.0), ("hss_mesh_2x", 2.0)] {
        let k = spec
            .iter()
            .position(|r| s(r, "excitations").split(' ').any(|m| m == mark))
            .unwrap_or_else(|| panic!("no bin marked {mark}"));
        let fk = f(&spec[k], "frequency_hz");
        // The mark sits on z n / 60 (times the harmonic) to half a 1 Hz bin.
        assert!(
            (fk - h * f_mesh).abs() <= 0.5 + 1e-9,
            "{mark}: {fk} against {}",
            h * f_mesh
        );
        // A line there: the bin (or a neighbour, for a frequency between bins) is at least ten
        // times the median of the 20 bins either side (seen: hundreds of times).
        let line = amp[k - 1].max(amp[k]).max(amp[k + 1]);
        let mut around: Vec<f64> = (k - 22..k - 2)
            .chain(k + 3..k + 23)
            .map(|j| amp[j])
            .collect();
        around.sort_by(f64::total_cmp);
        let median = around[around.len() / 2];
        assert!(
            line > 10.0 * median,
            "{mark}: {line} against the median {median}"
        );
    }
}
