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
    let mut args = vec![
        "--cases",
        "fault=none",
        "--set",
        "study.duration_s=5.0",
        "--set",
        "study.transient_s=2.0",
    ];
    args.extend_from_slice(extra);
    let out = run_study(tag, path.to_str().unwrap(), &args);
    let st = stats(&out);
    let mut by_variant = BTreeMap::new();
    for c in rows(&out.join("cases/data.parquet")) {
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
    let out = run_study(
        "friction-spectra",
        path.to_str().unwrap(),
        &[
            "--cases",
            "fault=none,variant=mu01",
            "--series",
            "all",
            "--set",
            "study.duration_s=5.0",
            "--set",
            "study.transient_s=2.0",
        ],
    );
    let spec: Vec<_> = rows(&out.join("spectra/data.parquet"))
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

/// Tooth friction in a planetary stage (nrel5mw-steady's stage 1, 8 m/s, no mesh-stiffness
/// harmonics so that the mesh force does not beat with the contact's place): the stage's power
/// loss against the friction's own closed form. On a mesh with normal force F the contact runs
/// once per base pitch p_b through the pitch point, where the sliding speed v = Omega s changes
/// sign (s the place from the pitch point, Omega = w_s - w_p on the sun mesh and w_p on the ring
/// mesh, both in the carrier's frame); the friction mu F sigma(v / v0) then dissipates on
/// average mu F <|v| sigma(v / v0)> = mu F v0 (X^2/2 - X + ln(1 + X)) / X, X = Omega p_b /
/// (2 v0), for sigma(x) = x / (1 + |x|).
#[test]
fn a_planetary_stage_loses_to_friction_what_the_sliding_takes() {
    let stage1 = "output_shaft = { stiffness_nm_per_rad = 1.268e9, damping_ratio = 0.02 }  # ISS 533 x 500 mm, G = 80 GPa (D)\n";
    let steady = shipped("nrel5mw-steady");
    assert!(steady.contains(stage1));
    let mu = 0.05;
    let run = |tag: &str, text: &str| {
        let path = scenario_file(tag, text);
        run_study(
            tag,
            path.to_str().unwrap(),
            &[
                "--cases",
                "wind_speed_mps=8",
                "--set",
                "drivetrain.stiffness_harmonics=[]",
            ],
        )
    };
    let with = run(
        "planetary-friction",
        &steady.replacen(
            stage1,
            &format!("{stage1}friction = {{ coefficient = {mu} }}\n"),
            1,
        ),
    );
    let without = run("planetary-no-friction", &steady);
    let (zs, zp, zr) = (19.0f64, 17.0f64, 56.0f64);
    // The power into the carrier through the main shaft, less the power out of the sun through
    // the stage's output shaft; what the meshes' damping takes is the same in both runs.
    let loss = |dir: &std::path::Path| {
        let mean = first_case_means(dir);
        let w_c = mean("rotor_speed_rpm") * std::f64::consts::PI / 30.0;
        mean("lss_torque_nm") * w_c - mean("stage1_shaft_torque_nm") * w_c * (1.0 + zr / zs)
    };
    let measured = loss(&with) - loss(&without);
    let mean = first_case_means(&with);
    let w_c = mean("rotor_speed_rpm") * std::f64::consts::PI / 30.0;
    let rb = |z: f64| drivelanes::model::base_radius(0.045, z as u32, 20.0, 0.0);
    let pitch = 2.0 * std::f64::consts::PI * rb(zp) / zp;
    let v0 = 1e-3;
    let sliding = |omega: f64| {
        let x = omega.abs() * pitch / (2.0 * v0);
        v0 * (x * x / 2.0 - x + (1.0 + x).ln()) / x
    };
    let (sun_rel, planet) = (zr * (1.0 / zs + 1.0 / zp) * w_c, (1.0 - zr / zp) * w_c);
    let mut expected = 0.0;
    for k in 1..=3 {
        expected += mu * mean(&format!("stage1_sun_planet{k}_mesh_force_n")) * sliding(sun_rel);
        expected += mu * mean(&format!("stage1_ring_planet{k}_mesh_force_n")) * sliding(planet);
    }
    eprintln!("friction loss: measured {measured:.1} W, closed form {expected:.1} W");
    // The powers are products of mean torques and mean speeds, which steady wind holds
    // constant to 1e-4, and the forces vary by 1e-4 between planets: 0.5 % allowed (seen 7e-4).
    assert!(
        (measured / expected - 1.0).abs() < 5e-3,
        "{measured} W against {expected} W"
    );
}
