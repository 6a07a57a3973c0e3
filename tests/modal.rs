//! The modal analysis against independent values: closed forms of two- and three-inertia chains
//! and of a torsional planetary stage (Kahraman 1994), the published openTorsion values, a
//! direct dense eigen-solution of the assembled models, the time domain (a free response peaks
//! at the modal frequencies), and the Campbell check's mesh frequencies from teeth and speeds.

mod common;

use common::lanes::{oscillator, run_program};
use common::*;
use drivelanes::model::{base_radius, modal, Assembled};
use drivelanes::pipeline::prepare;
use drivelanes::program::*;
use drivelanes::solve::Precision;
use nalgebra::DMatrix;

const TAU: f64 = std::f64::consts::TAU;

/// A free chain of inertias on springs.
fn chain(j: &[f64], k: &[f64]) -> LaneProgram {
    let mut p = oscillator(j[0], j[1], k[0], 1e-5);
    p.dofs = j
        .iter()
        .map(|&inertia| Dof {
            inertia,
            ratio: 1.0,
        })
        .collect();
    p.springs = k
        .iter()
        .enumerate()
        .map(|(i, &stiffness)| Spring::between(i as u32, i as u32 + 1, 1.0, 1.0, stiffness, 0.0))
        .collect();
    p.header.n_dof = j.len() as u32;
    p.header.n_spring = k.len() as u32;
    p.header.generator_dof = j.len() as u32 - 1;
    p
}

fn frequencies(p: &LaneProgram) -> Vec<f64> {
    modal::modes(p).iter().map(|m| m.frequency_hz).collect()
}

#[test]
fn two_inertias_have_the_closed_form_and_the_published_frequency() {
    // openTorsion's unit test: J = 211.4 and 8.3 kg m^2 on 9.775e6 N m/rad, 176.1 Hz
    // (reference 4.3, given to 4 digits).
    let (j1, j2, k) = (211.4, 8.3, 9.775e6);
    let f = frequencies(&chain(&[j1, j2], &[k]));
    let closed = (k * (1.0 / j1 + 1.0 / j2)).sqrt() / TAU;
    assert_eq!(f[0], 0.0, "the rigid-body mode");
    // Round-off of a 2x2 symmetric eigen-solution.
    assert!(
        (f[1] / closed - 1.0).abs() < 1e-12,
        "{} against {closed}",
        f[1]
    );
    assert!((f[1] - 176.1).abs() < 0.05, "{}", f[1]);
}

#[test]
fn three_inertias_have_the_closed_form_and_the_published_frequencies() {
    // openTorsion's windmill (Sopanen et al. 2011): free-free 0, 9.285 and 164.58 Hz.
    let (j1, j2, j3) = (1e7, 5770.0, 97_030.0);
    let (k1, k2) = (3.67e8, 5.496e9);
    let f = frequencies(&chain(&[j1, j2, j3], &[k1, k2]));
    // w^4 - (k1/J1 + k1/J2 + k2/J2 + k2/J3) w^2 + k1 k2 (J1 + J2 + J3)/(J1 J2 J3) = 0.
    let b = k1 / j1 + k1 / j2 + k2 / j2 + k2 / j3;
    let c = k1 * k2 * (j1 + j2 + j3) / (j1 * j2 * j3);
    let disc = (b * b - 4.0 * c).sqrt();
    let want = [
        ((b - disc) / 2.0).sqrt() / TAU,
        ((b + disc) / 2.0).sqrt() / TAU,
    ];
    for (got, want) in f[1..].iter().zip(want) {
        // The symmetric eigen-solution to round-off (a condition number of about 1e4 here).
        assert!((got / want - 1.0).abs() < 1e-10, "{got} against {want}");
    }
    // The published values, to their 4 and 5 digits.
    assert!((f[1] - 9.285).abs() < 5e-4, "{}", f[1]);
    assert!((f[2] - 164.58).abs() < 5e-3, "{}", f[2]);
}

fn default_study() -> drivelanes::pipeline::Prepared {
    prepare(Some("nrel5mw-ripple"), &[], None, None).expect("the default study is valid")
}

/// The DOFs and meshes of one planetary stage, nothing else: a free carrier-sun-planets system.
fn stage_alone(a: &Assembled, stage: &str) -> (LaneProgram, Vec<String>) {
    let keep: Vec<usize> = (0..a.dof_names.len())
        .filter(|&i| a.dof_names[i].starts_with(&format!("{stage}_")))
        .collect();
    let index = |d: u32| keep.iter().position(|&k| k == d as usize);
    let mut p = a.program.clone();
    p.dofs = keep.iter().map(|&i| a.program.dofs[i]).collect();
    p.springs.clear();
    p.meshes = a
        .program
        .meshes
        .iter()
        .zip(&a.mesh_names)
        .filter(|(_, n)| n.starts_with(&format!("{stage}_")))
        .map(|(m, _)| {
            let mut m = *m;
            for (d, g) in m.dofs.iter_mut().zip(&m.g) {
                *d = if *g != 0.0 {
                    index(*d).expect("a stage mesh joins the stage's DOFs") as u32
                } else {
                    0
                };
            }
            m
        })
        .collect();
    let names = keep.iter().map(|&i| a.dof_names[i].clone()).collect();
    (p, names)
}

#[test]
fn a_torsional_planetary_stage_has_kahramans_closed_form() {
    // Kahraman 1994 (reference 4.2, item 4), fixed ring, n planets, equivalent masses J / r^2
    // on the base circles (the carrier's on r_bs + r_bp, where its mesh terms act):
    // planet modes w^2 = (k1 + k2)/m_p, n - 1 times, and the roots of
    // L1 l^2 + L2 l + L3 = 0 with L1 = m_p m_c m_s, L2 = -(n k2 m_p m_c + (k1 + k2) m_c m_s +
    // n (k1 + k2) m_p m_s), L3 = n k1 k2 (n m_p + m_c + 4 m_s).
    // The closed form takes one carrier radius for both meshes, r_r = r_s + 2 r_p: stage 1 with
    // 53 ring teeth (19 + 2 x 17) instead of its profile-shifted 56, whose ring mesh sees the
    // carrier through r_br - r_bp, a longer arm than the sun mesh's r_bs + r_bp.
    let text = shipped("nrel5mw-ripple").replace("teeth_ring = 56", "teeth_ring = 53");
    let path = scenario_file("kahraman", &text);
    let prep = prepare(Some(path.to_str().unwrap()), &[], None, None).expect("a valid study");
    let a = &prep.variants[0].model;
    let (p, names) = stage_alone(a, "stage1");
    let n = names.iter().filter(|x| x.contains("planet")).count() as f64;
    assert_eq!(n, 3.0);
    let j = |name: &str| p.dofs[names.iter().position(|x| x == name).unwrap()].inertia;
    // Stage 1 of the default study: module 45 mm, 19/17 teeth, 20 degrees, spur.
    let (rbs, rbp) = (
        base_radius(0.045, 19, 20.0, 0.0),
        base_radius(0.045, 17, 20.0, 0.0),
    );
    let (k1, k2) = (8.998e9, 7.295e9); // ring-planet, sun-planet, N/m
    let ms = j("stage1_sun") / (rbs * rbs);
    let mp = j("stage1_planet1") / (rbp * rbp);
    let mc = j("stage1_carrier") / ((rbs + rbp) * (rbs + rbp));
    let l1 = mp * mc * ms;
    let l2 = -(n * k2 * mp * mc + (k1 + k2) * mc * ms + n * (k1 + k2) * mp * ms);
    let l3 = n * k1 * k2 * (n * mp + mc + 4.0 * ms);
    let disc = (l2 * l2 - 4.0 * l1 * l3).sqrt();
    let roots = [(-l2 - disc) / (2.0 * l1), (-l2 + disc) / (2.0 * l1)];
    let planet = ((k1 + k2) / mp).sqrt() / TAU;
    let mut want = vec![
        0.0,
        roots[0].sqrt() / TAU,
        planet,
        planet,
        roots[1].sqrt() / TAU,
    ];
    want.sort_by(f64::total_cmp);
    let got = frequencies(&p);
    assert_eq!(got.len(), want.len());
    assert_eq!(got[0], 0.0);
    for (g, w) in got[1..].iter().zip(&want[1..]) {
        // Round-off of the 5x5 eigen-solution against the closed form.
        assert!((g / w - 1.0).abs() < 1e-9, "{got:?} against {want:?}");
    }
}

#[test]
fn the_symmetric_solution_equals_a_direct_dense_one() {
    // The eigenvalues of M^-1 K from a general (non-symmetric) Schur decomposition, an
    // independent route to the same frequencies, for both variants of the default study.
    let prep = default_study();
    for v in &prep.variants {
        let p = &v.model.program;
        let (k, _) = modal::matrices(p, modal::MeshStiffness::Mean);
        let n = p.dofs.len();
        let a = DMatrix::from_fn(n, n, |i, j| k[(i, j)] / p.dofs[i].inertia);
        let mut dense: Vec<f64> = a
            .complex_eigenvalues()
            .iter()
            .map(|l| l.re.max(0.0).sqrt() / TAU)
            .collect();
        dense.sort_by(f64::total_cmp);
        let got = frequencies(p);
        for (g, d) in got.iter().zip(&dense).skip(1) {
            // Both to round-off; the spread of stiffness to inertia (1e-8 to 1e7) costs digits.
            assert!((g / d - 1.0).abs() < 1e-7, "{}: {g} against {d}", v.name);
        }
        // Mass-normalised shapes that are M-orthogonal: phi_i^T M phi_j = delta_ij.
        let modes = modal::modes(p);
        for (i, a) in modes.iter().enumerate() {
            for (j, b) in modes.iter().enumerate() {
                let dot: f64 = (0..n)
                    .map(|d| a.shape[d] * p.dofs[d].inertia * b.shape[d])
                    .sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!(
                    (dot - want).abs() < 1e-8,
                    "{}: modes {i}, {j}: {dot}",
                    v.name
                );
            }
        }
    }
}

#[test]
fn a_free_response_peaks_at_the_modal_frequencies() {
    use rustfft::{num_complex::Complex, FftPlanner};
    // DT1 made linear and lightly damped: no aerodynamic or generator torque, no backlash, mean
    // mesh stiffness, a tenth of its damping; released from an arbitrary deflection.
    let prep = default_study();
    let a = &prep.variants[0].model;
    let mut p = a.program.clone();
    let osc = oscillator(1.0, 1.0, 1.0, a.program.header.time_step_s);
    p.controller = osc.controller;
    p.cq_table = vec![0.0; p.cq_table.len()];
    p.header.air_density_kgpm3 = 0.0;
    for m in p.meshes.iter_mut() {
        m.half_backlash = 0.0;
        m.sin_coef = [0.0; MAX_STIFFNESS_HARMONICS];
        m.cos_coef = [0.0; MAX_STIFFNESS_HARMONICS];
        m.damping *= 0.1;
    }
    for s in p.springs.iter_mut() {
        s.damping *= 0.1;
    }
    // Every DOF's speed as a channel.
    let n = p.dofs.len();
    p.channels = (0..n)
        .map(|i| Channel {
            kind: ChannelKind::DofSpeed,
            index: i as u32,
            scale: 1.0,
        })
        .collect();
    p.header.n_channel = n as u32;
    p.ldds.clear();
    p.header.n_ldd = 0;
    // The guards bound the assembled channels, which these replace.
    p.guards.clear();
    // RK4's phase error shifts a mode by about (w h)^4 / 120 of its frequency: 8e-4 (1.5 Hz) at
    // the 1787 Hz sun mode with the study's 50 us step, 1.3e-6 with 10 us.
    p.header.time_step_s = 1e-5;
    p.controller.sample_period_s = 1e-5;
    let modes = modal::modes(&p);
    let psi: Vec<f64> = (0..n)
        .map(|i| 1e-5 * ((i as f64 * 1.7).sin() + 0.3))
        .collect();
    let dt = p.header.time_step_s;
    let steps = 200_000u64; // 2 s: 0.5 Hz bins
    let mut input = LaneInput::no_events();
    input.rotor_speed_radps = 0.0;
    let r = &run_program(&p, &[input], &psi, steps, Precision::F64)[0];
    let omega: Vec<&[f64]> = r.series.chunks(n).collect();
    let df = 1.0 / (steps as f64 * dt);
    let mut checked = 0;
    for (k, m) in modes.iter().enumerate().skip(1) {
        // Modal velocity q_k = phi_k^T M psi_dot: one mode's oscillation alone.
        let q: Vec<Complex<f64>> = omega
            .iter()
            .map(|w| {
                let v: f64 = (0..n).map(|i| m.shape[i] * p.dofs[i].inertia * w[i]).sum();
                Complex::new(v, 0.0)
            })
            .collect();
        let mut buf = q.clone();
        FftPlanner::new()
            .plan_fft_forward(buf.len())
            .process(&mut buf);
        let peak = (1..buf.len() / 2)
            .max_by(|&a, &b| buf[a].norm().total_cmp(&buf[b].norm()))
            .unwrap();
        let f_peak = peak as f64 * df;
        // A repeated (planet) mode shares its frequency with its twin; either way within a bin.
        assert!(
            (f_peak - m.frequency_hz).abs() <= df,
            "mode {k}: spectrum peak {f_peak} Hz, modal frequency {} Hz",
            m.frequency_hz
        );
        checked += 1;
    }
    assert_eq!(checked, n - 1);
}

#[test]
fn the_campbell_check_places_the_mesh_frequencies_by_teeth_and_speed() {
    let out = temp_path("modal");
    let o = drivelanes(&[
        "modal",
        "nrel5mw-ripple",
        "--variant",
        "DT1",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let at_rated = |name: &str| {
        j["excitations"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["name"] == name)
            .unwrap_or_else(|| panic!("no {name} in {j}"))["frequency_hz_at_rated"]
            .as_f64()
            .unwrap()
    };
    // Rated is the speed the run regulates to above rated wind, the pitch reference 122.9096
    // rad/s (1173.7 rpm, ROSCO PC_RefSpd, V1), not VS_RtGnSp's 121.6805; gear ratio from the
    // teeth (1 + 56/19)(1 + 93/18)(95/24); f = z n / 60.
    let n_gen = 122.9096 * 60.0 / TAU;
    let ratio = (1.0 + 56.0 / 19.0) * (1.0 + 93.0 / 18.0) * (95.0 / 24.0);
    let n_rotor = n_gen / ratio;
    let n_carrier2 = n_rotor * (1.0 + 56.0 / 19.0);
    for (name, want) in [
        ("hss_mesh_1x", 24.0 * n_gen / 60.0),
        ("hss_mesh_2x", 2.0 * 24.0 * n_gen / 60.0),
        ("stage1_mesh_1x", 56.0 * n_rotor / 60.0),
        ("stage2_mesh_1x", 93.0 * n_carrier2 / 60.0),
        ("rotor_1x", n_rotor / 60.0),
    ] {
        let got = at_rated(name);
        assert!(
            (got / want - 1.0).abs() < 1e-9,
            "{name}: {got} against {want}"
        );
    }
    let modes = j["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 13, "DT1 has 13 DOFs");
    // Every crossing is where its excitation line meets its mode.
    for x in j["crossings"].as_array().unwrap() {
        let e = x["excitation"].as_str().unwrap();
        let f_mode = modes[x["mode"].as_u64().unwrap() as usize]["frequency_hz"]
            .as_f64()
            .unwrap();
        let speed = x["speed_rpm"].as_f64().unwrap();
        let f_at = at_rated(e) * speed / n_rotor;
        assert!((f_at / f_mode - 1.0).abs() < 1e-9, "{x}");
        let margin = x["margin_pct"].as_f64().unwrap();
        assert!(
            (margin - 100.0 * (speed / n_rotor - 1.0)).abs() < 1e-9,
            "{x}"
        );
    }
    // The tables hold the same modes.
    let rows = rows(&out.join("modes/data.parquet"));
    assert_eq!(rows.len(), 13);
    for (r, m) in rows.iter().zip(modes) {
        // JSON's decimal text of the same f64 (serde_json's parse is within an ulp).
        let want = m["frequency_hz"].as_f64().unwrap();
        assert!((f(r, "frequency_hz") - want).abs() <= 1e-12 * want.abs());
    }
    assert_eq!(
        common::rows(&out.join("mode_shapes/data.parquet")).len(),
        13 * 13
    );
    assert!(!common::rows(&out.join("campbell/data.parquet")).is_empty());
}

#[test]
fn paper_004s_redesigns_have_their_published_rated_mesh_frequencies() {
    // Tables 4, 7 and 11 of paper 004: z n / 60 at rated speed (16 rpm input) for 127/31,
    // 98/24 and 90/22 teeth. The scenario's planetary ratio 5.25^2 differs from the paper's
    // 112.92 / (127/31) by 3e-5, and the paper rounds to 4 or 5 digits: 1e-4 covers both.
    let out = temp_path("helical");
    let o = drivelanes(&[
        "modal",
        "helical-redesign",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for (variant, want) in [
        ("original", 933.47),
        ("modified", 720.3),
        ("optimal", 661.53),
    ] {
        let f = modal_entry(&j, variant, "excitations", "name", "hss_mesh_1x")
            ["frequency_hz_at_rated"]
            .as_f64()
            .unwrap();
        assert!(
            (f / want - 1.0).abs() < 1e-4,
            "{variant}: {f} Hz against {want}"
        );
    }
    // The helical stage's stiffness comes from its geometry (ISO 6336-1) in every variant.
    // With the paper's profile shifts each design's working centre distance is 560 mm, as
    // paper 004 keeps it (0.05 mm: the paper's shifts are given to 4 digits, and 1e-4 of a
    // shift moves the centre distance by about 0.001 mm x z); the means differ by more than
    // 5 % from one design to the next, and the optimal stage's overlap ratio near 3 leaves a
    // first harmonic a twentieth of the others'.
    let hss = |variant: &str| modal_entry(&j, variant, "meshes", "mesh", "hss");
    let mut means = vec![];
    let mut first = vec![];
    for variant in ["original", "modified", "optimal"] {
        let m = hss(variant);
        assert_eq!(m["stiffness_source"], "iso6336_1", "{variant}: {m}");
        assert_eq!(m["harmonics_source"], "geometry", "{variant}: {m}");
        let a_w = m["iso6336_1"]["working_centre_distance_m"]
            .as_f64()
            .unwrap();
        assert!((a_w - 0.560).abs() < 5e-5, "{variant}: a_w {a_w} m");
        means.push(m["mean_stiffness_npm"].as_f64().unwrap());
        first.push(m["harmonic_amplitudes"][0].as_f64().unwrap());
    }
    for w in means.windows(2) {
        assert!((w[0] / w[1] - 1.0).abs() > 0.05, "means {means:?}");
    }
    assert!(
        first[2] < first[0] / 20.0 && first[2] < first[1] / 20.0,
        "{first:?}"
    );
    // The stiffer mesh moves the mode that the HSS dominates: the modes differ too.
    let hss_mode = |variant: &str| {
        j[variant]["modes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["label"].as_str().unwrap().starts_with("hss "))
            .unwrap()["frequency_hz"]
            .as_f64()
            .unwrap()
    };
    let (fo, fm, fp) = (
        hss_mode("original"),
        hss_mode("modified"),
        hss_mode("optimal"),
    );
    assert!(fo > fm && fm > fp, "HSS modes {fo} {fm} {fp} Hz");
    // campbell.parquet flags exactly the crossings within the default 5 % of rated speed.
    for r in rows(&out.join("campbell/data.parquet")) {
        let flagged = matches!(r["near_rated"], parquet::record::Field::Long(1));
        let near = match &r["margin_pct"] {
            parquet::record::Field::Double(m) => m.abs() < 5.0,
            _ => false,
        };
        assert_eq!(flagged, near, "{r:?}");
    }
    // And the study runs: three variants at two winds, cut to 1 s.
    let run = run_study(
        "helical-run",
        "helical-redesign",
        &[
            "--set",
            "study.duration_s=1.0",
            "--set",
            "study.transient_s=0.5",
        ],
    );
    let cases = rows(&run.join("cases/data.parquet"));
    assert_eq!(cases.len(), 6);
    assert!(cases.iter().all(|c| s(c, "status") == "ok"), "{cases:?}");
}

/// The roots of a J1 J2 s^3 + b s^2 + c s + d cubic with one real root: the real one by
/// bisection, the complex pair from the quadratic left after dividing it out. Independent of the
/// eigen-solver that `damped_modes` uses.
fn cubic_complex_pair(a3: f64, a2: f64, a1: f64, a0: f64) -> (f64, f64) {
    let f = |s: f64| ((a3 * s + a2) * s + a1) * s + a0;
    // All coefficients are positive, so the real root is negative: bracket it.
    let (mut lo, mut hi) = (-1.0, 0.0);
    while f(lo) > 0.0 {
        lo *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    let r = 0.5 * (lo + hi);
    // a3 s^3 + a2 s^2 + a1 s + a0 = (s - r)(a3 s^2 + q1 s + q0)
    let q1 = a2 + a3 * r;
    let q0 = a1 + q1 * r;
    let re = -q1 / (2.0 * a3);
    let im = (q0 / a3 - re * re).sqrt();
    (re, im)
}

#[test]
fn an_induction_generators_slip_law_damps_the_drivetrain_mode_as_the_closed_form_says() {
    // Two inertias on a damped spring, the second held by a torque -c omega (a linear slip law):
    // det(M s^2 + C s + K) = s [J1 J2 s^3 + (J1 c + (J1 + J2) cs) s^2 + ((J1 + J2) k + cs c) s
    // + k c]; the oscillating pair of the cubic gives the mode's natural frequency |s| / 2 pi and
    // damping ratio -Re s / |s|.
    let (j1, j2, k, cs) = (3.0e5, 1.2e5, 4.0e7, 2.0e3);
    let mut p = chain(&[j1, j2], &[k]);
    p.springs[0].damping = cs;
    p.electrical.model = GeneratorKind::Induction;
    let omega_free = (k * (1.0 / j1 + 1.0 / j2)).sqrt();
    for zeta_hint in [0.02, 0.2, 0.6] {
        // Slopes from light to heavy: the heaviest moves the mode far from the free one.
        let c = 2.0 * zeta_hint * omega_free * j2;
        p.electrical.induction_slope_nms = c;
        let (damper, said) = modal::generator_damping(&p);
        let damper = damper.expect("an induction machine damps");
        assert_eq!(damper.dof, 1);
        assert!(said.starts_with("included"), "{said}");
        let modes = modal::damped_modes(&p, &[damper]);
        let (re, im) = cubic_complex_pair(
            j1 * j2,
            j1 * c + (j1 + j2) * cs,
            (j1 + j2) * k + cs * c,
            k * c,
        );
        let mag = re.hypot(im);
        let m = modes.last().unwrap();
        // 1e-9: both sides are exact to round-off (Schur iteration against a 200-step bisection).
        assert!(
            (m.frequency_hz - mag / TAU).abs() < 1e-9 * mag / TAU,
            "{} against {}",
            m.frequency_hz,
            mag / TAU
        );
        assert!(
            (m.damping_ratio + re / mag).abs() < 1e-9,
            "{} against {}",
            m.damping_ratio,
            -re / mag
        );
        assert_eq!(
            modes[0].frequency_hz, 0.0,
            "the rigid-body mode leads, as in modal::modes"
        );
        assert!((m.energy.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
    // A converter-fed machine adds nothing, and says why.
    p.electrical.model = GeneratorKind::Pmsg;
    let (none, said) = modal::generator_damping(&p);
    assert!(none.is_none() && said.starts_with("not included"), "{said}");
}

#[test]
fn the_hss_section_torque_is_the_coupling_springs_law() {
    // DT2's `hss_torque_nm` is the coupling-side section of the high-speed shaft: the first
    // coupling element between the pinion and the first coupling body. Released from a twist with
    // no excitation, the kernel's channel must follow k (theta_a - theta_b) + c (omega_a - omega_b)
    // with theta from the two ends' speeds integrated by the test, not the mesh torque on the
    // pinion (which differs by the pinion's inertia torque).
    let prep = default_study();
    let a = &prep.variants[1].model;
    let mut p = a.program.clone();
    let osc = oscillator(1.0, 1.0, 1.0, 1e-6);
    p.controller = osc.controller;
    p.cq_table = vec![0.0; p.cq_table.len()];
    p.header.air_density_kgpm3 = 0.0;
    for m in p.meshes.iter_mut() {
        m.half_backlash = 0.0;
        m.sin_coef = [0.0; MAX_STIFFNESS_HARMONICS];
        m.cos_coef = [0.0; MAX_STIFFNESS_HARMONICS];
    }
    let section = a
        .channels
        .iter()
        .position(|c| c.name == "hss_torque_nm")
        .expect("DT2 has an HSS section torque");
    let ch = p.channels[section];
    assert_eq!(
        ch.kind,
        ChannelKind::SpringLoad,
        "DT2's HSS torque is a spring's"
    );
    let spring = p.springs[ch.index as usize];
    let name = |i: u32| a.dof_names[i as usize].as_str();
    assert_eq!((name(spring.a), name(spring.b)), ("hss", "coupling_body1"));
    // Both ends turn at the generator's ratio, so the deviation coordinates' difference is the
    // angles' difference.
    assert_eq!(
        p.dofs[spring.a as usize].ratio,
        p.dofs[spring.b as usize].ratio
    );
    p.channels = vec![
        ch,
        Channel {
            kind: ChannelKind::DofSpeed,
            index: spring.a,
            scale: 1.0,
        },
        Channel {
            kind: ChannelKind::DofSpeed,
            index: spring.b,
            scale: 1.0,
        },
    ];
    p.header.n_channel = 3;
    p.ldds.clear();
    p.header.n_ldd = 0;
    p.guards.clear();
    // A 1 us step keeps the trapezoidal integral of the test below (error (w h)^2 / 12 of the
    // fastest mode, w h = 0.011 at 1.8 kHz) near 1e-5 of the twist.
    p.header.time_step_s = 1e-6;
    p.controller.sample_period_s = 1e-6;
    let n = p.dofs.len();
    let mut psi = vec![0.0; n];
    psi[spring.a as usize] = 2e-3;
    psi[spring.b as usize] = -1e-3;
    let mut input = LaneInput::no_events();
    input.rotor_speed_radps = 0.0;
    let steps = 20_000u64; // 20 ms: several periods of the coupling's modes
    let r = &run_program(&p, &[input], &psi, steps, Precision::F64)[0];
    let dt = p.header.time_step_s;
    let mut twist = psi[spring.a as usize] - psi[spring.b as usize];
    let mut last_rate = 0.0;
    let mut worst: f64 = 0.0;
    let scale = spring.stiffness * 3e-3;
    for (i, s) in r.series.chunks(3).enumerate() {
        let rate = s[1] - s[2];
        if i > 0 {
            twist += 0.5 * dt * (rate + last_rate);
        }
        last_rate = rate;
        let law = spring.stiffness * twist + spring.damping * rate;
        worst = worst.max((s[0] - law).abs() / scale);
    }
    // 1e-4 of the initial twist torque: the test's trapezoidal integral over 20,000 steps.
    assert!(
        worst < 1e-4,
        "section torque off the spring law by {worst:e} of k x twist"
    );
    assert!(r.series.len() >= 3 * steps as usize);
}
