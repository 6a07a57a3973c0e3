//! The second reference drivetrain, the GRC 750 kW of paper 002 (scenarios/grc750.toml): its
//! modes against an independent eigen-solution, its mesh frequencies against paper 002's eq. 4,
//! and its cases as the paper runs them (production at the slip law's operating point, an
//! emergency stop, a start-up that connects at a speed), without workarounds.

use drivelanes::model::{campbell, modal};
use drivelanes::pipeline::{prepare, solve_cases, Prepared};
use drivelanes::reduce::LaneResult;
use drivelanes::solve::Precision;
use nalgebra::{Complex, DMatrix};
use std::f64::consts::{PI, TAU};

fn grc(sets: &[(&str, &str)], cases: Option<&str>) -> Prepared {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    prepare(Some("grc750"), &sets, cases, None).expect("the GRC study is valid")
}

/// Per step: the values of `channel` of a lane solved with its series at every step.
fn per_step(prep: &Prepared, r: &LaneResult, channel: &str) -> Vec<f64> {
    assert_eq!(prep.plan.series_every, 1);
    let m = &prep.variants[0].model;
    let c = m.channel_index(channel).unwrap();
    r.series
        .chunks(m.channels.len())
        .map(|row| row[c])
        .collect()
}

/// Stiffness and damping matrices assembled here from the program's springs and meshes (mean
/// stiffness), by their own definition: an element on the stretch sum_i g_i psi_i adds
/// k g_i g_j to K_ij.
fn own_matrices(p: &drivelanes::program::LaneProgram) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = p.dofs.len();
    let (mut k, mut c) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    let mut add = |terms: Vec<(usize, f64)>, kk: f64, cc: f64| {
        for &(i, gi) in &terms {
            for &(j, gj) in &terms {
                k[(i, j)] += kk * gi * gj;
                c[(i, j)] += cc * gi * gj;
            }
        }
    };
    for s in &p.springs {
        add(s.terms(), s.stiffness, s.damping);
    }
    for m in &p.meshes {
        add(m.terms().collect(), m.stiffness_mean, m.damping);
    }
    (k, c)
}

#[test]
fn the_grc_modes_equal_an_independent_eigen_solution() {
    let prep = grc(&[], None);
    let v = &prep.variants[0];
    let p = &v.model.program;
    let n = p.dofs.len();
    let (k, c) = own_matrices(p);
    // Undamped: the eigenvalues of M^-1 K from a general (non-symmetric) Schur decomposition of
    // the test's own K, against `modal::modes`'s symmetric solution. 1e-7: both to round-off,
    // with stiffness over inertia spanning 1e2 to 1e8.
    let a = DMatrix::from_fn(n, n, |i, j| k[(i, j)] / p.dofs[i].inertia);
    let mut dense: Vec<f64> = a
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re.max(0.0).sqrt() / TAU)
        .collect();
    dense.sort_by(f64::total_cmp);
    let modes = modal::modes(p);
    assert_eq!(modes.len(), n);
    for (m, d) in modes.iter().zip(&dense).skip(1) {
        assert!(
            (m.frequency_hz / d - 1.0).abs() < 1e-7,
            "{} Hz against {d} Hz",
            m.frequency_hz
        );
    }
    // With the slip law as damping to ground on the generator DOF (R_T of the scenario), every
    // damped mode's eigenvalue lambda makes lambda^2 M + lambda C + K singular: its smallest
    // singular value is round-off of the matrix's norm (1e-9 of it), which no other lambda gives.
    let (damper, said) = modal::generator_damping(p);
    let damper = damper.expect("an induction generator damps");
    assert!(
        (damper.damping_nms_per_rad - 1114.66).abs() < 0.01,
        "{said}"
    );
    assert_eq!(damper.dof, p.header.generator_dof as usize);
    let mut cg = c.clone();
    cg[(damper.dof, damper.dof)] += damper.damping_nms_per_rad;
    let damped = modal::damped_modes(p, &[damper]);
    assert_eq!(damped.len(), n, "every elastic mode oscillates");
    for m in damped.iter().skip(1) {
        let w = m.frequency_hz * TAU;
        let lambda = Complex::new(
            -m.damping_ratio * w,
            w * (1.0 - m.damping_ratio.powi(2)).sqrt(),
        );
        let q = DMatrix::from_fn(n, n, |i, j| {
            let mass = if i == j { p.dofs[i].inertia } else { 0.0 };
            lambda * lambda * mass + lambda * cg[(i, j)] + Complex::new(k[(i, j)], 0.0)
        });
        let sv = q.clone().singular_values();
        let (lo, hi) = (sv.min(), sv.max());
        assert!(
            lo < 1e-9 * hi,
            "{} Hz: {lo:.3e} of {hi:.3e}",
            m.frequency_hz
        );
    }
    // The drivetrain mode, rotor against the gearbox and generator, is the slip law's: damped
    // from 3.4 Hz to about 1.5 Hz at over 50 % of critical (the GRC study: 1.69 Hz at
    // 21 % with its own machine), and named so in the output.
    assert!(
        damped[1].frequency_hz < 2.0 && damped[1].damping_ratio > 0.3,
        "{:?}",
        (damped[1].frequency_hz, damped[1].damping_ratio)
    );
    assert!(modes[1].frequency_hz > 3.0, "{}", modes[1].frequency_hz);
    assert!(said.contains("slip"), "{said}");
}

#[test]
fn the_grc_mesh_frequencies_are_paper_002s_eq_4() {
    // Paper 002 eq. 4: K = Km + A sin(2 pi f_s Z t + v), f_s the shaft's rotational frequency
    // (relative to the carrier for the planets): the mesh frequency is f_s Z. At the synchronous
    // 1800 rpm of the HSS pinion: HSS 22 x 30 Hz = 660 Hz; IMS pinion 1800 / (88/22) = 450 rpm,
    // 23 x 7.5 Hz = 172.5 Hz; the carrier 450 / (82/23) / (1 + 99/21) rpm against the fixed
    // ring's 99 teeth: 36.45 Hz (reference section 3). 1e-9: the kinematic ratios are exact.
    let prep = grc(&[], None);
    let v = &prep.variants[0];
    assert!((v.model.gear_ratio - (1.0 + 99.0 / 21.0) * 82.0 / 23.0 * 4.0).abs() < 1e-12);
    let rotor_rpm = 1800.0 / v.model.gear_ratio;
    let carrier_hz = rotor_rpm / 60.0;
    let want = [
        ("hss_mesh_1x", 22.0 * 30.0),
        ("ims_mesh_1x", 23.0 * 450.0 / 60.0),
        ("planetary_mesh_1x", 99.0 * carrier_hz),
    ];
    let ex = campbell::excitations(&v.model, &[], 1);
    for (name, f) in want {
        let e = ex.iter().find(|e| e.name == name).unwrap_or_else(|| {
            panic!(
                "{name} in {:?}",
                ex.iter().map(|e| &e.name).collect::<Vec<_>>()
            )
        });
        let got = e.frequency_hz(rotor_rpm);
        assert!(
            (got / f - 1.0).abs() < 1e-9,
            "{name}: {got} Hz against {f} Hz"
        );
    }
    // And the published values to their 4 digits.
    assert!((99.0 * carrier_hz - 36.45).abs() < 0.005);
}

#[test]
fn grc_cases_start_connected_at_the_slip_laws_operating_point() {
    // Production at 10 m/s in constant wind, every step of the first 0.5 s written.
    let prep = grc(
        &[
            ("wind.model", "{ kind = \"constant\" }"),
            ("study.duration_s", "0.5"),
            ("matrix.faults", "[\"none\"]"),
            ("study.transient_s", "0.0"),
            ("series.sample_rate_hz", "0"),
            ("series.spectra", "[]"),
        ],
        Some("wind_speed_mps=10,seed=1,fault=none"),
    );
    assert_eq!(prep.cases.len(), 1);
    let v = &prep.variants[0];
    let r = &solve_cases(&prep, &v.name, &prep.cases.to_vec(), true, Precision::F64).unwrap()[0];
    let speed = per_step(&prep, r, "generator_speed_rpm");
    let torque = per_step(&prep, r, "generator_torque_nm");
    let aero = per_step(&prep, r, "aero_torque_nm");
    // Connected from the first step, above the 1790 rpm connection speed, on the slip law:
    // T = R_T (w - w_s), R_T = 1114.66 N m s/rad, w_s = 1800 rpm; 1e-6 relative (the law's
    // own constants are rounded in the scenario to 6 digits).
    let w = speed[0] * PI / 30.0;
    let law = 1114.66 * (w - 1800.0 * PI / 30.0);
    assert!(speed[0] > 1790.0, "{} rpm", speed[0]);
    assert!(
        (torque[0] / law - 1.0).abs() < 1e-5,
        "{} against {law}",
        torque[0]
    );
    // In balance: the aerodynamic torque is the generator's through the ratio (lossless), so
    // the speed holds over the first 0.5 s to 1e-4.
    assert!(
        (aero[0] / (torque[0] * v.model.gear_ratio) - 1.0).abs() < 1e-6,
        "{} against {}",
        aero[0],
        torque[0] * v.model.gear_ratio
    );
    let drift = speed
        .iter()
        .map(|n| (n / speed[0] - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(drift < 1e-4, "speed moved by {drift:e}");
}

#[test]
fn the_grc_emergency_stop_brings_the_rotor_to_rest_with_a_bounded_aero_torque() {
    // Paper 002's sequence moved to 2 s: disconnection, pitch and brake 0.1 s later, the brake
    // full 0.5 s after that; 10 s in all at 14 m/s in turbulence.
    let prep = grc(
        &[
            ("study.duration_s", "10.0"),
            ("faults.estop.disconnect_s", "2.0"),
            ("faults.estop.brake_start_s", "2.1"),
            ("faults.estop.brake_full_s", "2.6"),
            ("series.sample_rate_hz", "0"),
            ("series.spectra", "[]"),
        ],
        Some("wind_speed_mps=14,seed=1,fault=estop"),
    );
    let v = &prep.variants[0];
    let r = &solve_cases(&prep, &v.name, &prep.cases.to_vec(), true, Precision::F64).unwrap()[0];
    assert_eq!(r.diverged_at_step, None);
    assert_eq!(r.nonphysical_at_step(), None, "inside every physical bound");
    let dt = prep.study.base.study.time_step_s;
    let rotor = per_step(&prep, r, "rotor_speed_rpm");
    let aero = per_step(&prep, r, "aero_torque_nm");
    // Rated rotor torque: 750 kW at the pitch loop's reference (192 rad/s at the generator).
    let rated = 750e3 / 192.0 * v.model.gear_ratio;
    let peak = aero.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    assert!(
        peak < 1.5 * rated,
        "aero torque up to {peak:.4e} N m, rated {rated:.4e}"
    );
    // At rest within the stop: the brake holds the generator below its 1 rad/s release speed
    // (0.12 rpm at the rotor) from 7 s, 5 s after the disconnection as on the full scenario.
    let at = |t: f64| (t / dt) as usize;
    let rest = 1.0 * 30.0 / PI / v.model.gear_ratio;
    let after = &rotor[at(7.0)..];
    let worst = after.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    assert!(
        worst < 1.5 * rest,
        "rotor up to {worst} rpm after 7 s (rest {rest} rpm)"
    );
    // And it never reversed against the wind.
    assert!(
        rotor.iter().all(|&n| n > -0.01 * 22.5),
        "{}",
        rotor.iter().cloned().fold(f64::INFINITY, f64::min)
    );
}

#[test]
fn the_grc_start_up_connects_at_the_stated_speed() {
    let prep = grc(
        &[
            ("study.duration_s", "6.0"),
            ("matrix.faults", "[\"startup\"]"),
            ("study.transient_s", "0.0"),
            ("series.sample_rate_hz", "0"),
            ("series.spectra", "[]"),
        ],
        Some("wind_speed_mps=14,seed=1,fault=startup"),
    );
    let v = &prep.variants[0];
    let r = &solve_cases(&prep, &v.name, &prep.cases.to_vec(), true, Precision::F64).unwrap()[0];
    let speed = per_step(&prep, r, "generator_speed_rpm");
    let torque = per_step(&prep, r, "generator_torque_nm");
    // Independent: the first step at or above 1790 rpm in the written speed. The torque is zero
    // through that step and the slip law's from the next (the ramp's first step is its 0).
    let reach = speed
        .iter()
        .position(|&n| n >= 1790.0)
        .expect("the rotor runs up");
    assert!(torque[..=reach].iter().all(|&t| t == 0.0));
    assert!(torque[reach + 1] != 0.0);
    let t = reach as f64 * prep.study.base.study.time_step_s;
    // From 15 rpm (1222 rpm at the generator) the unloaded rotor needs seconds: about 4 s at
    // 14 m/s.
    assert!(t > 2.0 && t < 6.0, "connected at {t} s");
    // Connected, the slip law holds it near synchronous: no overspeed.
    let top = speed.iter().cloned().fold(0.0, f64::max);
    assert!(top < 1.1 * 1800.0, "{top} rpm");
    assert_eq!(r.nonphysical_at_step(), None);
}

#[test]
fn each_grc_mesh_has_paper_002s_own_stiffness_harmonic() {
    // Table 1 of paper 002: mean stiffness Km and harmonic amplitude A per gear pair, N/m. The
    // program's first-harmonic amplitude, Km |(sin, cos)|, is A to the 5 digits the scenario
    // gives A / Km with (1e-4).
    let table = [
        ("planetary_sun_planet", 6.0827e9, 7.276e8),
        ("planetary_ring_planet", 5.7605e9, 6.287e8),
        ("ims_mesh", 2.9956e9, 3.468e8),
        ("hss_mesh", 1.7947e9, 1.809e8),
    ];
    let check = |prep: &Prepared, hss_ratio: f64| {
        let m = &prep.variants[0].model;
        for (name, mesh) in m.mesh_names.iter().zip(&m.program.meshes) {
            let (_, km, a) = table
                .iter()
                .find(|(n, _, _)| name.starts_with(n))
                .unwrap_or_else(|| panic!("{name}"));
            assert!((mesh.stiffness_mean / km - 1.0).abs() < 1e-12, "{name}");
            let amp = mesh.stiffness_mean * mesh.sin_coef[0].hypot(mesh.cos_coef[0]);
            let want = if name == "hss_mesh" {
                hss_ratio * km
            } else {
                *a
            };
            assert!(
                (amp / want - 1.0).abs() < 1e-4,
                "{name}: {amp:.5e} against {want:.5e}"
            );
        }
    };
    check(&grc(&[], None), 1.809e8 / 1.7947e9);
    // `--set` by stage name patches that stage's meshes alone.
    check(
        &grc(
            &[("drivetrain.stages.hss.stiffness_harmonics", "[0.2]")],
            None,
        ),
        0.2,
    );
}
