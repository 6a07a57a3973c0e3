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
    // above 30 kHz, and the rest converge on the torsional model's modes; the bearings' compliance, about 1e-6 of
    // the mesh's, moves them by less than 1e-5.
    let stiff = bending_text()
        .replace("[2.62e9, 1.023e9, 2.77e8]", "[2.62e15, 1.023e15, 2.77e14]")
        .replace("[1.30e9, 2.03e9, 1.52e8]", "[1.30e15, 2.03e15, 1.52e14]");
    let path = scenario_file("stiff-bearings", &stiff);
    // The RK4 limit of 100 kHz modes needs a 0.5 us step; the analysis runs nothing.
    let sets = vec![
        ("study.time_step_s".to_string(), "5e-7".to_string()),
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
    assert_eq!(fb.len(), ft.len() + 6, "two gears, three translations each");
    for (b, t) in fb.iter().zip(&ft).skip(1) {
        assert!(
            (b / t - 1.0).abs() < 1e-5,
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
    let out = temp_path("bending-run");
    let path = scenario_file("bending-run", &bending_text());
    let o = drivelanes(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--cases",
        "variant=DT1,design=LC0,wind_speed_mps=11.4",
        "--set",
        "study.duration_s=4.0",
        "--set",
        "study.transient_s=2.0",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let st = stats(&out);
    let id = s(&rows(&out.join("cases.parquet"))[0], "case_id");
    let mean = |ch: &str| st[&(id.clone(), ch.to_string())][0];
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
    let cols = columns(&out.join("channel_stats.parquet"));
    assert!(cols.contains(&"unit".to_string()));
    let units: Vec<String> = rows(&out.join("channel_stats.parquet"))
        .iter()
        .filter(|r| s(r, "channel") == "hss_wheel_bearing_z_force_n")
        .map(|r| s(r, "unit"))
        .collect();
    // One row per case (the two seeds), in newtons.
    assert_eq!(units, vec!["N".to_string(); 2]);
}
