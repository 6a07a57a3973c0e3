//! The bending-torsional parallel stage (scenarios/nrel5mw-bending.toml): stiff bearings give
//! back the torsional model; the mesh force reaches the bearings along the line of action, at
//! the transverse pressure angle to the common tangent and axially through the base helix angle
//! (paper 002, eq. 3), at rest and in the time domain.

mod common;

use common::*;
use drivelanes::model::modal;
use drivelanes::pipeline::prepare;

fn bending_text() -> String {
    shipped("nrel5mw-bending")
}

#[test]
fn stiff_bearings_give_back_the_torsional_frequencies() {
    // Bearings a million times stiffer: the translations' own modes move a thousand times up,
    // above 30 kHz, and the rest converge on the torsional model's modes. The bearings'
    // compliance is then at most 3e-5 of the meshes' (stage 2's planet pins and carrier, 1.26e15
    // N/m, against its 3.9e10 N/m ring meshes), which moves a mode by about as much: 5e-5
    // allowed (seen 2.2e-5, stage 2's planet mode at 1054 Hz).
    let stiff = bending_text()
        .replace("[2.62e9, 1.023e9, 2.77e8]", "[2.62e15, 1.023e15, 2.77e14]")
        .replace("[1.30e9, 2.03e9, 1.52e8]", "[1.30e15, 2.03e15, 1.52e14]")
        .replace("[3.53e10, 3.53e10, 3.53e10]", "[3.53e16, 3.53e16, 3.53e16]")
        .replace("[1.26e10, 1.26e10, 1.82e5]", "[1.26e16, 1.26e16, 1.82e11]")
        .replace("[1.26e9, 1.26e9, 1.82e5]", "[1.26e15, 1.26e15, 1.82e11]")
        .replace("[2.8e9, 2.8e9, 6.6e7]", "[2.8e15, 2.8e15, 6.6e13]")
        .replace("[1.26e9, 1.26e9, 9.1e7]", "[1.26e15, 1.26e15, 9.1e13]");
    let path = scenario_file("stiff-bearings", &stiff);
    // The RK4 limit of the second stage's sun on its stiffened bearing (1.6 MHz) needs a
    // 0.1 us step; the analysis runs nothing.
    let sets = vec![
        ("study.time_step_s".to_string(), "1e-7".to_string()),
        ("study.duration_s".to_string(), "1.0".to_string()),
        ("study.transient_s".to_string(), "0.5".to_string()),
    ];
    let bending = prepare(
        Some(path.to_str().unwrap()),
        &sets,
        Some("variant=DT1"),
        None,
    )
    .unwrap();
    let torsional = prepare(Some("nrel5mw-ripple"), &[], Some("variant=DT1"), None).unwrap();
    let fb: Vec<f64> = modal::modes(&bending.variants[0].model.program)
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let ft: Vec<f64> = modal::modes(&torsional.variants[0].model.program)
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    assert_eq!(
        fb.len(),
        ft.len() + 6 + 2 * (2 + 2 + 3 * 2),
        "the HSS gears' three translations each, each planetary sun's and carrier's two and each planet's two"
    );
    for (b, t) in fb.iter().zip(&ft).skip(1) {
        assert!(
            (b / t - 1.0).abs() < 5e-5,
            "{b} Hz against the torsional {t} Hz"
        );
    }
    // The lowest of them is the wheel's axial mode, sqrt(k_z / m) / 2 pi with k_z = 1.52e14 N/m
    // and m = 3570 kg, to the mesh's weak coupling through tan(beta_b) (1e-3 allowed).
    let axial = (1.52e14f64 / 3570.0).sqrt() / std::f64::consts::TAU;
    assert!(
        (fb[ft.len()] / axial - 1.0).abs() < 1e-3,
        "{} Hz against {axial} Hz",
        fb[ft.len()]
    );
}

/// Transverse pressure angle and base helix angle of the HSS stage: 20 deg normal, 10 deg helix.
fn angles() -> (f64, f64) {
    let (alpha, beta) = (20f64.to_radians(), 10f64.to_radians());
    let alpha_t = (alpha.tan() / beta.cos()).atan();
    let beta_b = (beta.tan() * alpha_t.cos()).atan();
    (alpha_t, beta_b)
}

#[test]
fn at_rest_the_bearings_carry_the_mesh_force_along_the_line_of_action() {
    let path = scenario_file("bending-static", &bending_text());
    let prep = prepare(Some(path.to_str().unwrap()), &[], Some("variant=DT1"), None).unwrap();
    let a = &prep.variants[0].model;
    let p = &a.program;
    // Rated generator torque on the HSS and the matching rotor torque.
    let t_gen = 43_093.55;
    let psi = modal::static_deflection(p, t_gen * a.gear_ratio, t_gen);
    let mesh = a.mesh_names.iter().position(|n| n == "hss_mesh").unwrap();
    let f = modal::mesh_force_static(&p.meshes[mesh], &psi);
    let spring = |name: &str| {
        let i = a.spring_names.iter().position(|n| n == name).unwrap();
        modal::spring_load(&p.springs[i], &psi)
    };
    let (alpha_t, beta_b) = angles();
    for gear in ["hss", "hss_wheel"] {
        let (fx, fy, fz) = (
            spring(&format!("{gear}_bearing_x")),
            spring(&format!("{gear}_bearing_y")),
            spring(&format!("{gear}_bearing_z")),
        );
        // Static balance to the solve's round-off: the radial reaction is the transverse mesh
        // force, the axial one F tan(beta_b).
        assert!(
            ((fx.hypot(fy)) / f - 1.0).abs() < 1e-9,
            "{gear}: {fx}, {fy} against {f}"
        );
        assert!(
            (fz.abs() / (f * beta_b.tan()) - 1.0).abs() < 1e-9,
            "{gear}: {fz}"
        );
        // The line of action makes the transverse pressure angle with the common tangent, which
        // is perpendicular to the centre line (along x here): |Fx| / |Fy| = tan(alpha_t).
        assert!(
            ((fx / fy).abs() / alpha_t.tan() - 1.0).abs() < 1e-9,
            "{gear}: {fx}, {fy}"
        );
    }
    // The two gears' reactions are equal and opposite.
    assert!((spring("hss_bearing_x") + spring("hss_wheel_bearing_x")).abs() < 1e-6 * f);
}

#[test]
fn in_production_the_bearing_force_channels_follow_the_mesh_force() {
    let path = scenario_file("bending-run", &bending_text());
    let out = run_study(
        "bending-run",
        path.to_str().unwrap(),
        &[
            "--cases",
            "variant=DT1,design=LC0,wind_speed_mps=11.4",
            "--set",
            "study.duration_s=4.0",
            "--set",
            "study.transient_s=2.0",
        ],
    );
    let mean = first_case_means(&out);
    let f = mean("hss_mesh_force_n");
    let (fx, fy, fz) = (
        mean("hss_bearing_x_force_n"),
        mean("hss_bearing_y_force_n"),
        mean("hss_bearing_z_force_n"),
    );
    let (alpha_t, beta_b) = angles();
    // Means over 2 s of production: the gears' inertial and the bearings' damping forces
    // average to the change of momentum over the window, a small share of the load (1e-4
    // allowed, seen 7e-6 on the two seeds).
    assert!(
        (fx.hypot(fy) / f - 1.0).abs() < 1e-4,
        "{fx}, {fy} against {f}"
    );
    assert!(
        (fz.abs() / (f * beta_b.tan()) - 1.0).abs() < 1e-4,
        "{fz} against {f}"
    );
    assert!(((fx / fy).abs() / alpha_t.tan() - 1.0).abs() < 1e-4);
    let cols = columns(&out.join("channel_stats/data.parquet"));
    assert!(cols.contains(&"unit".to_string()));
    let units: Vec<String> = rows(&out.join("channel_stats/data.parquet"))
        .iter()
        .filter(|r| s(r, "channel") == "hss_wheel_bearing_z_force_n")
        .map(|r| s(r, "unit"))
        .collect();
    // One row per case (the two seeds), in newtons.
    assert_eq!(units, vec!["N".to_string(); 2]);
}

/// Time series of `channels` of the single series case in `dir`: channel -> values in time order.
fn series_of(
    dir: &std::path::Path,
    channels: &[&str],
) -> std::collections::BTreeMap<String, Vec<f64>> {
    let mut out: std::collections::BTreeMap<String, Vec<(f64, f64)>> = Default::default();
    for r in rows(&dir.join("series/data.parquet")) {
        let ch = s(&r, "channel");
        if channels.contains(&ch.as_str()) {
            out.entry(ch)
                .or_default()
                .push((f(&r, "t_s"), f(&r, "value")));
        }
    }
    out.into_iter()
        .map(|(k, mut v)| {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            (k, v.into_iter().map(|p| p.1).collect())
        })
        .collect()
}

#[test]
fn bearing_ratings_take_the_support_forces() {
    let run = |tag: &str, scenario: &str| {
        run_study(
            tag,
            scenario,
            &[
                "--cases",
                "variant=DT1,design=LC1,wind_speed_mps=11.4,seed=1",
                "--series",
                "all",
                "--set",
                "study.duration_s=2.2",
                "--set",
                "study.transient_s=2.0",
                // Every step: block means would average the nonlinear law.
                "--set",
                "series.sample_rate_hz=0",
            ],
        )
    };
    let path = scenario_file("bending-bearings", &bending_text());
    let bending = run("bending-bearings", path.to_str().unwrap());
    let torsional = run("torsional-bearings", "nrel5mw-ripple");
    let names = [
        "hss_bearing_x_force_n",
        "hss_bearing_y_force_n",
        "hss_bearing_z_force_n",
        "hs_a_load_n",
        "hs_b_load_n",
    ];
    let sr = series_of(&bending, &names);
    // The shares of a shaft on two supports: HS-A at -0.35 m alone on its side, HS-B and HS-C
    // at 0.30 and 0.45 m sharing the other (mean 0.375 m) and the axial force (tapered, e =
    // 0.43, X = 0.4, Y = 1.4; the defaults of the fatigue settings).
    let (xl, xr) = (-0.35, 0.375);
    let share_a = xr / (xr - xl);
    let share_b = -xl / (xr - xl) / 2.0;
    for (k, &load_a) in sr["hs_a_load_n"].iter().enumerate() {
        let (fx, fy, fz) = (
            sr["hss_bearing_x_force_n"][k],
            sr["hss_bearing_y_force_n"][k],
            sr["hss_bearing_z_force_n"][k],
        );
        let a = share_a * fx.hypot(fy);
        let (fr, fa) = (share_b * fx.hypot(fy), 0.5 * fz.abs());
        let b = if fa <= 0.43 * fr {
            fr
        } else {
            0.4 * fr + 1.4 * fa
        };
        // The same law evaluated here and in the kernel, both in f64.
        assert!(
            (load_a / a - 1.0).abs() < 1e-9,
            "sample {k}: {load_a} against {a}"
        );
        assert!((sr["hs_b_load_n"][k] / b - 1.0).abs() < 1e-9, "sample {k}");
    }
    // In the mean the support forces are the quasi-static reactions the torsional model rates
    // its bearings by (1e-3 allowed for the two models' different mean mesh forces over a
    // 0.2 s window; seen 2.4e-4). Their fluctuation is not the mesh force's: the gear's mass on
    // its supports passes on little of the mesh-frequency content (printed, not asserted).
    let (sb, st) = (stats(&bending), stats(&torsional));
    let key = |dir: &std::path::Path, ch: &str| {
        (
            s(&rows(&dir.join("cases/data.parquet"))[0], "case_id"),
            ch.to_string(),
        )
    };
    for ch in ["hs_a_load_n", "hs_b_load_n", "ims_a_load_n", "ims_b_load_n"] {
        let (b, t) = (sb[&key(&bending, ch)], st[&key(&torsional, ch)]);
        assert!(
            (b[0] / t[0] - 1.0).abs() < 1e-3,
            "{ch}: mean {} against {}",
            b[0],
            t[0]
        );
        eprintln!(
            "{ch}: mean {:.6e} / {:.6e}, std {:.4e} / {:.4e}",
            b[0], t[0], b[1], t[1]
        );
    }
}

/// The HSS pinion on a 12-ball bearing (Hertzian contacts, cage turning at the fundamental
/// train frequency): the support force carries the varying-compliance line at the ball-pass
/// frequency Z f_cage (paper 000), which the linear bearing does not have.
#[test]
fn a_ball_bearing_passes_its_balls_at_z_times_the_cage_frequency() {
    let (d, pitch, z) = (0.05f64, 0.30f64, 12.0);
    let ball = format!(
        "pinion_bearing = {{ stiffness_npm = [2.62e9, 1.023e9, 2.77e8], damping_nspm = [1.08e5, 1.08e5, 1.36e3], ball = {{ balls = {z}, contact_stiffness_npm15 = 1.0e12, ball_diameter_m = {d}, pitch_diameter_m = {pitch} }} }}"
    );
    let with_ball = bending_text().replace(
        "pinion_bearing = { stiffness_npm = [2.62e9, 1.023e9, 2.77e8], damping_nspm = [1.08e5, 1.08e5, 1.36e3] }",
        &ball,
    );
    assert_ne!(with_ball, bending_text());
    let spectrum = |tag: &str, scenario: &str| {
        let path = scenario_file(tag, scenario);
        let out = run_study(
            tag,
            path.to_str().unwrap(),
            &[
                "--cases",
                "variant=DT1,design=LC0,wind_speed_mps=16,seed=1",
                "--series",
                "all",
                "--set",
                "study.duration_s=4.0",
                "--set",
                "study.transient_s=2.0",
                "--set",
                "series.spectra=[\"hss_bearing_y_force_n\"]",
            ],
        );
        let lines: Vec<(f64, f64)> = rows(&out.join("spectra/data.parquet"))
            .iter()
            .map(|r| (f(r, "frequency_hz"), f(r, "amplitude")))
            .collect();
        (lines, first_case_means(&out)("hss_speed_rpm"))
    };
    let (ball_lines, n_rpm) = spectrum("ball-bearing", &with_ball);
    let (linear_lines, _) = spectrum("linear-bearing", &bending_text());
    let cage = 0.5 * (1.0 - d / pitch);
    let bpfo = z * cage * n_rpm / 60.0;
    // 1 s Welch segments: 1 Hz lines; the line nearest the ball-pass frequency and its
    // neighbours (the speed wanders by a few tenths of a percent over the record).
    let near = |lines: &[(f64, f64)], f0: f64| {
        lines
            .iter()
            .filter(|(fr, _)| (fr - f0).abs() <= 1.5)
            .map(|l| l.1)
            .fold(0.0f64, f64::max)
    };
    let (ball_peak, linear_peak) = (near(&ball_lines, bpfo), near(&linear_lines, bpfo));
    // The background of the ball bearing's own spectrum between 0.6 and 1.4 times the
    // ball-pass frequency, away from it.
    let mut band: Vec<f64> = ball_lines
        .iter()
        .filter(|(fr, _)| (0.6 * bpfo..1.4 * bpfo).contains(fr) && (fr - bpfo).abs() > 3.0)
        .map(|l| l.1)
        .collect();
    band.sort_by(f64::total_cmp);
    let median = band[band.len() / 2];
    eprintln!(
        "BPFO {bpfo:.2} Hz: ball {ball_peak:.4e} N, linear {linear_peak:.4e} N, background {median:.4e} N"
    );
    assert!(ball_peak > 10.0 * median, "the ball-pass line stands out");
    assert!(
        ball_peak > 10.0 * linear_peak,
        "and only with the ball bearing"
    );
}
