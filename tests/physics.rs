//! Reference tests that pin the model and the kernel to independent expectations: closed forms,
//! published values and brute-force references.

mod common;

use common::lanes::{oscillator, run_program};
use drivelanes::model::{self, base_radius, modal};
use drivelanes::pipeline::{prepare, solve_cases, Prepared};
use drivelanes::program::*;
use drivelanes::solve::Precision;

fn steady(sets: &[(&str, &str)], cases: &str) -> Prepared {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    prepare(Some("nrel5mw-steady"), &sets, Some(cases), None).expect("the steady scenario is valid")
}

#[test]
fn rk4_converges_at_fourth_order_on_a_linear_oscillator() {
    // psi_1'' = -k (1/J0 + 1/J1) psi_1, so the spring load is -k A cos(w t).
    let (j0, j1, k, amp): (f64, f64, f64, f64) = (3.0, 1.0, 120.0, 1e-2);
    let w = (k * (1.0 / j0 + 1.0 / j1)).sqrt();
    let t_end = 2.0;
    let error = |n: u64| {
        let dt = t_end / n as f64;
        let p = oscillator(j0, j1, k, dt);
        let r = run_program(
            &p,
            &[LaneInput::no_events()],
            &[0.0, amp],
            n + 1,
            Precision::F64,
        );
        // The largest error over the trajectory: the error at one instant can sit near a zero
        // of its own oscillation and mislead the ratio.
        r[0].series
            .iter()
            .enumerate()
            .map(|(i, v)| (v - (-k * amp * (w * i as f64 * dt).cos())).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2, e3) = (error(100), error(200), error(400));
    let (r1, r2) = (e1 / e2, e2 / e3);
    // Classical RK4's global error falls as dt^4: halving the step divides it by 2^4 = 16. The
    // band 15..17 allows the next term of the error expansion at w dt = 0.25 to 0.06.
    assert!(
        (15.0..17.0).contains(&r1) && (14.5..17.5).contains(&r2),
        "error ratios {r1:.3} and {r2:.3} (errors {e1:.3e}, {e2:.3e}, {e3:.3e})"
    );
}

#[test]
fn rigid_rotation_leaves_every_element_unloaded() {
    let prep = prepare(None, &[], None, None).unwrap();
    for v in &prep.variants {
        let p = &v.model.program;
        let theta = 1.2345;
        let q: Vec<f64> = p.dofs.iter().map(|d| d.ratio * theta).collect();
        for (i, s) in p.springs.iter().enumerate() {
            let stretch = s.s_a * q[s.a as usize] - s.s_b * q[s.b as usize];
            // Round-off of products of tooth-count ratios near 100: 1e-12 rad.
            assert!(
                stretch.abs() < 1e-12 * q.iter().fold(0.0f64, |a, x| a.max(x.abs())),
                "spring {} stretches {stretch:e}",
                v.model.spring_names[i]
            );
        }
        for (i, m) in p.meshes.iter().enumerate() {
            let delta: f64 = m
                .dofs
                .iter()
                .zip(&m.g)
                .map(|(d, g)| g * q[*d as usize])
                .sum();
            // 1e-12 m against deflections of 1e-5 m under load.
            assert!(
                delta.abs() < 1e-12,
                "mesh {} deflects {delta:e} m",
                v.model.mesh_names[i]
            );
        }
        // The gear ratio from the tooth counts of reference/drivetrain_data.md 2.1: 96.354.
        let want = (1.0 + 56.0 / 19.0) * (1.0 + 93.0 / 18.0) * (95.0 / 24.0);
        assert!((v.model.gear_ratio - want).abs() < 1e-12 * want);
        // And the published ratio itself, printed to three decimals: 5e-4.
        assert!(
            (v.model.gear_ratio - 96.354).abs() < 5e-4,
            "{}",
            v.model.gear_ratio
        );
    }
}

#[test]
fn an_inconsistent_model_is_refused_naming_the_element() {
    let prep = prepare(None, &[], None, None).unwrap();
    let v = &prep.variants[0];
    let mut p = v.model.program.clone();
    p.meshes[4].g[0] *= 1.001;
    let e = model::check_kinematics(
        &p,
        &v.model.dof_names,
        &v.model.spring_names,
        &v.model.mesh_names,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(&format!("mesh `{}`", v.model.mesh_names[4])),
        "{e}"
    );
    let mut p = v.model.program.clone();
    p.springs[1].s_b = 0.5;
    let e = model::check_kinematics(
        &p,
        &v.model.dof_names,
        &v.model.spring_names,
        &v.model.mesh_names,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("spring `stage1_shaft`"), "{e}");
}

#[test]
fn two_mass_frequency_is_the_elastodyn_value() {
    // reference/drivetrain_data.md 1.5: J_R = 38,759,236, J_G = 534.116 kg m^2 at the HSS, N = 97,
    // k = 867.637 MN m/rad give 2.2227 Hz free-free (quoted to 4 decimals).
    let f = modal::two_mass_frequency_hz(38_759_236.0, 534.116 * 97.0 * 97.0, 867.637e6);
    assert!((f - 2.2227).abs() < 5e-5, "{f}");
}

#[test]
fn two_inertia_reduction_has_the_closed_form_frequency() {
    let prep = prepare(None, &[], None, None).unwrap();
    for v in &prep.variants {
        let full = &v.model.program;
        let reduced = modal::two_inertia_program(full);
        let f = modal::natural_frequencies_hz(&reduced, modal::MeshStiffness::Mean);
        let (jr, jg, k) = modal::two_inertia_reduction(full);
        let closed = modal::two_mass_frequency_hz(jr, jg, k);
        // Eigen-solver against closed form on the same 2-DOF system: round-off only.
        assert!(
            f[0].abs() < 1e-6 && (f[1] - closed).abs() < 1e-9 * closed,
            "{}: {f:?} vs {closed}",
            v.name
        );
        // The full model's first flexible mode lies below the reduction: the gearbox shafts add
        // compliance in series with the main shaft (the ISS alone is only ~23 times stiffer once
        // referred to the LSS, worth ~2 % of frequency), so within 6 % below it.
        let full_f = modal::natural_frequencies_hz(full, modal::MeshStiffness::Mean);
        assert!(
            full_f[1] < closed && full_f[1] > 0.94 * closed,
            "{}: full {} Hz, reduction {closed} Hz",
            v.name,
            full_f[1]
        );
    }
    // With the ElastoDyn numbers (drivetrain_data.md 1.5) the same reduction is 2.2227 Hz.
    let mut p = modal::two_inertia_program(&prep.variants[1].model.program);
    p.dofs[0].inertia = 38_759_236.0;
    p.dofs[1].inertia = 534.116 * 97.0 * 97.0;
    p.springs[0].stiffness = 867.637e6;
    let f = modal::natural_frequencies_hz(&p, modal::MeshStiffness::Mean);
    assert!((f[1] - 2.2227).abs() < 5e-5, "{f:?}");
}

/// Pinion base radius of the parallel stage, from reference/drivetrain_data.md 2.1 directly:
/// m_n = 14 mm, z = 24, alpha_n = 20 deg, beta = 10 deg.
fn hss_pinion_base_radius() -> f64 {
    let beta = 10f64.to_radians();
    let alpha_t = (20f64.to_radians().tan() / beta.cos()).atan();
    0.014 * 24.0 / (2.0 * beta.cos()) * alpha_t.cos()
}

#[test]
fn base_radius_is_the_reference_value() {
    // drivetrain_data.md 5: HSS pinion base radius 0.160 m, printed to three decimals (5e-4);
    // pitch diameter 341.183 mm (2.1), printed to the micrometre (1e-6 m), which the base
    // circle gives back through the transverse pressure angle: d = 2 r_b / cos(alpha_t).
    let r_b = base_radius(0.014, 24, 20.0, 10.0);
    assert!((r_b - 0.160).abs() < 5e-4, "{r_b}");
    let (alpha_t, _) = drivelanes::scenario::gear::transverse_angles(20.0, 10.0);
    let d = 2.0 * r_b / alpha_t.cos();
    assert!((d - 0.341183).abs() < 1e-6, "{d}");
    // The library's formula against the one written here from the reference: the same bits.
    assert_eq!(r_b, hss_pinion_base_radius());
}

#[test]
fn steady_state_loads_balance_the_generator_torque() {
    let prep = steady(&[], "all");
    let results = solve_cases(&prep, "DT1", &prep.cases.to_vec(), false, Precision::F64).unwrap();
    let model = &prep.variants[0].model;
    let ch = |name: &str| model.channel_index(name).unwrap();
    let ratio = (1.0 + 56.0 / 19.0) * (1.0 + 93.0 / 18.0) * (95.0 / 24.0);
    for (case, r) in prep.cases.iter().zip(&results) {
        let t_gen = r.stats[ch("generator_torque_nm")].mean;
        let f_hss = r.stats[ch("hss_mesh_force_n")].mean;
        let t_lss = r.stats[ch("lss_torque_nm")].mean;
        let f_want = t_gen / hss_pinion_base_radius();
        let t_want = ratio * t_gen;
        // Mean over 8 s of a settled operating point: the residual drift of the controller and
        // the mesh-stiffness oscillation average to well under 0.1 % of the load.
        assert!(
            (f_hss / f_want - 1.0).abs() < 1e-3,
            "{}: HSS mesh force {f_hss} N, T/r_b = {f_want} N",
            case.id
        );
        assert!(
            (t_lss / t_want - 1.0).abs() < 1e-3,
            "{}: LSS torque {t_lss} N m, N T_gen = {t_want} N m",
            case.id
        );
        // And the aerodynamic torque carries it: the rotor is not accelerating on average.
        let t_aero = r.stats[ch("aero_torque_nm")].mean;
        assert!(
            (t_aero / t_lss - 1.0).abs() < 1e-3,
            "{}: aero {t_aero} vs shaft {t_lss}",
            case.id
        );
    }
}

#[test]
fn hss_mesh_force_spectrum_peaks_at_the_mesh_frequency() {
    use rustfft::{num_complex::Complex, FftPlanner};
    // Every step written (20 kHz), 16 m/s, 2 s after the transient.
    let prep = steady(
        &[
            ("series.sample_rate_hz", "0"),
            ("study.duration_s", "6.0"),
            ("study.transient_s", "4.0"),
        ],
        "wind_speed_mps=16",
    );
    let r = &solve_cases(&prep, "DT1", &prep.cases.to_vec(), true, Precision::F64).unwrap()[0];
    let model = &prep.variants[0].model;
    let nc = model.channels.len();
    let (ci, si) = (
        model.channel_index("hss_mesh_force_n").unwrap(),
        model.channel_index("hss_speed_rpm").unwrap(),
    );
    let x: Vec<f64> = r.series.chunks(nc).map(|s| s[ci]).collect();
    let rpm = r.stats[si].mean;
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = x.iter().map(|v| Complex::new(v - mean, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let df = 1.0 / (n as f64 * 5e-5);
    // Above 20 Hz, away from the slow controller and drivetrain modes.
    let peak = (1..n / 2)
        .filter(|&i| i as f64 * df > 20.0)
        .max_by(|&a, &b| buf[a].norm().partial_cmp(&buf[b].norm()).unwrap())
        .unwrap();
    let f_peak = peak as f64 * df;
    let f_mesh = 24.0 * rpm / 60.0;
    // Within one frequency bin (0.5 Hz) of z n / 60.
    assert!(
        (f_peak - f_mesh).abs() <= df,
        "peak at {f_peak} Hz, mesh frequency {f_mesh} Hz"
    );
}
