//! Bending-torsional planetary stages (the sun on its bearing, each planet radially and
//! tangentially on its pin, in the carrier's frame): the static load path against its closed
//! form, the modal structure Lin and Parker (1999) proved for equally spaced planets, stiff
//! bearings giving back the torsional model, and a run in the time domain.

mod common;

use common::*;
use drivelanes::model::{modal, Assembled};
use drivelanes::pipeline::prepare;

const STAGE1: &str = "output_shaft = { stiffness_nm_per_rad = 1.268e9, damping_ratio = 0.02 }  # ISS 533 x 500 mm, G = 80 GPa (D)\n";

/// The default study's drivetrain with its first planetary stage bending-torsional (`planets`
/// planets; sun, planets and carrier translating on bearings scaled by `stiffen`), the other
/// stages torsional.
fn study(planets: u32, stiffen: f64) -> String {
    let text = shipped("nrel5mw-ripple");
    assert!(text.contains(STAGE1));
    let bending = format!(
        "{STAGE1}[drivetrain.stages.bending]\nsun_mass_kg = 1900.0\nsun_bearing = {{ stiffness_npm = [{k}, {k}, {k}], damping_nspm = [4.2e4, 4.2e4, 453.0] }}\nplanet_bearing = {{ stiffness_npm = [{kr}, {kt}, 1.82e5], damping_nspm = [8.4e4, 6.12e4, 906.0] }}\ncarrier_mass_kg = 15112.0\ncarrier_bearing = {{ stiffness_npm = [{kc}, {kc}, 1.0e8], damping_nspm = [7.26e4, 7.26e4, 906.0] }}\n",
        k = 3.53e10 * stiffen,
        kr = 1.88e10 * stiffen,
        kt = 6.4e9 * stiffen,
        kc = 2.8e9 * stiffen
    );
    let text = text.replacen(STAGE1, &bending, 1);
    text.replacen("planets = 3", &format!("planets = {planets}"), 1)
}

fn assembled(tag: &str, text: &str) -> Assembled {
    assembled_with(tag, text, &[])
}

fn assembled_with(tag: &str, text: &str, sets: &[(&str, &str)]) -> Assembled {
    let path = scenario_file(tag, text);
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let prep = prepare(
        Some(path.to_str().unwrap()),
        &sets,
        Some("variant=DT1"),
        None,
    )
    .unwrap();
    prep.variants[0].model.clone()
}

fn dof(a: &Assembled, name: &str) -> usize {
    a.dof_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no DOF {name}"))
}

/// Operating pressure angles of stage 1 from its centre distance and base radii.
fn operating_angles() -> (f64, f64) {
    let rb = |z: u32| drivelanes::model::base_radius(0.045, z, 20.0, 0.0);
    let rc = 0.863;
    (
        ((rb(19) + rb(17)) / rc).acos(),
        ((rb(56) - rb(17)) / rc).acos(),
    )
}

#[test]
fn at_rest_each_planet_pin_carries_both_mesh_forces() {
    let a = assembled("planetary-static", &study(3, 1.0));
    let p = &a.program;
    let t_gen = 43_093.55;
    let psi = modal::static_deflection(p, t_gen * a.gear_ratio, t_gen);
    let spring = |name: &str| {
        let i = a.spring_names.iter().position(|n| n == name).unwrap();
        modal::spring_load(&p.springs[i], &psi)
    };
    let mesh = |name: &str| {
        let i = a.mesh_names.iter().position(|n| n == name).unwrap();
        modal::mesh_force_static(&p.meshes[i], &psi)
    };
    let (a_s, a_r) = operating_angles();
    let f1 = mesh("stage1_sun_planet1_mesh");
    for k in 1..=3 {
        // The planet turns freely on its pin: the sun's and the ring's mesh forces are equal,
        // and equal on every planet (equal load sharing by symmetry), to the solve's round-off.
        let (fs, fr) = (
            mesh(&format!("stage1_sun_planet{k}_mesh")),
            mesh(&format!("stage1_ring_planet{k}_mesh")),
        );
        assert!(
            (fs / f1 - 1.0).abs() < 1e-9 && (fr / f1 - 1.0).abs() < 1e-9,
            "planet {k}"
        );
        // The pin carries both along its tangent, F (cos a_ws + cos a_wr), and radially the
        // difference of the two separating components, F (sin a_ws - sin a_wr): the profile
        // shifts give the sun and the ring meshes different operating pressure angles.
        let t = spring(&format!("stage1_planet{k}_bearing_t"));
        let r = spring(&format!("stage1_planet{k}_bearing_r"));
        assert!(
            (t.abs() / (f1 * (a_s.cos() + a_r.cos())) - 1.0).abs() < 1e-9,
            "planet {k}: tangential {t} against {}",
            f1 * (a_s.cos() + a_r.cos())
        );
        assert!(
            (r.abs() / (f1 * (a_s.sin() - a_r.sin()).abs()) - 1.0).abs() < 1e-9,
            "planet {k}: radial {r}"
        );
    }
    // The three planets' pushes on the sun cancel, and so do the pins' on the carrier: their
    // bearings carry nothing.
    for body in ["sun", "carrier"] {
        for axis in ["x", "y"] {
            let f = spring(&format!("stage1_{body}_bearing_{axis}"));
            assert!(f.abs() < 1e-9 * f1, "{body} {axis}: {f}");
        }
    }
    // The torsional model's mesh force is the same: the translations do not change the load.
    let t = assembled("planetary-static-torsional", &shipped("nrel5mw-ripple"));
    let psi_t = modal::static_deflection(&t.program, t_gen * t.gear_ratio, t_gen);
    let i = t
        .mesh_names
        .iter()
        .position(|n| n == "stage1_sun_planet1_mesh")
        .unwrap();
    let ft = modal::mesh_force_static(&t.program.meshes[i], &psi_t);
    assert!((f1 / ft - 1.0).abs() < 1e-9, "{f1} against {ft}");
}

#[test]
fn stiff_bearings_give_back_the_torsional_frequencies() {
    // A million times stiffer bearings: the translational modes move a thousand times up and
    // the rest converge on the torsional model's; the bearings' compliance, about 1e-6 of the
    // meshes', moves them by less than 1e-5.
    // The RK4 limit of their 700 kHz modes needs a 0.5 us step; the analysis runs nothing.
    let b = assembled_with(
        "planetary-stiff",
        &study(3, 1e6),
        &[
            ("study.time_step_s", "5e-7"),
            ("study.duration_s", "1.0"),
            ("study.transient_s", "0.5"),
        ],
    );
    let t = assembled("planetary-torsional", &shipped("nrel5mw-ripple"));
    let fb: Vec<f64> = modal::modes(&b.program)
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let ft: Vec<f64> = modal::modes(&t.program)
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    assert_eq!(
        fb.len(),
        ft.len() + 2 + 2 + 2 * 3,
        "the sun's and the carrier's x, y and each planet's r, t"
    );
    for (b, t) in fb.iter().zip(&ft).skip(1) {
        assert!(
            (b / t - 1.0).abs() < 1e-5,
            "{b} Hz against the torsional {t} Hz"
        );
    }
}

/// Lin and Parker (1999), "Analytical characterization of the unique properties of planetary
/// gear free vibration", J. Vib. Acoust. 121: with equally spaced planets every mode is
/// rotational (central members only rotate; distinct frequencies), translational (central
/// members only translate; frequencies of multiplicity two) or a planet mode (central members
/// still; multiplicity N - 3). Here the central members are the sun and the carrier (rotation,
/// x, y; the ring is rigid), and with 5 planets the stage has 3 + 5 x 3 + 3 = 21 DOFs:
/// 5 rotational modes coupled to the drivetrain, 5 translational pairs (each planet's 3 DOFs in
/// the first harmonic with the sun's and the carrier's x or y) and 3 planet-mode pairs (the 3
/// DOFs in the second harmonic).
#[test]
fn five_planets_have_lin_and_parkers_mode_structure() {
    let a = assembled("planetary-five", &study(5, 1.0));
    let modes = modal::modes(&a.program);
    let central_rot = [dof(&a, "stage1_sun"), dof(&a, "stage1_carrier")];
    let sun_xy = [
        dof(&a, "stage1_sun_x"),
        dof(&a, "stage1_sun_y"),
        dof(&a, "stage1_carrier_x"),
        dof(&a, "stage1_carrier_y"),
    ];
    let stage1: Vec<usize> = (0..a.dof_names.len())
        .filter(|&i| a.dof_names[i].starts_with("stage1_planet"))
        .collect();
    assert_eq!(stage1.len(), 15);
    let share = |m: &modal::Mode, dofs: &[usize]| dofs.iter().map(|&i| m.energy[i]).sum::<f64>();
    let outside: Vec<usize> = (0..a.dof_names.len())
        .filter(|i| !stage1.contains(i) && !central_rot.contains(i) && !sun_xy.contains(i))
        .collect();
    // Degenerate pairs: neighbouring frequencies equal to 1e-9 (the eigen solution's
    // round-off, about 1e-13 here, against mode spacings of 1e-2 and more).
    let mut pairs = vec![];
    let mut k = 1;
    while k + 1 < modes.len() {
        let (f0, f1) = (modes[k].frequency_hz, modes[k + 1].frequency_hz);
        if (f1 / f0 - 1.0).abs() < 1e-9 {
            pairs.push(k);
            k += 2;
        } else {
            // Unpaired: a rotational mode, in which the sun does not translate.
            assert!(share(&modes[k], &sun_xy) < 1e-12, "mode {k} at {f0} Hz");
            k += 1;
        }
    }
    let mut translational = 0;
    let mut planet = 0;
    // The torsional second stage has its own pair: its planets turning against each other.
    pairs.retain(|&k| share(&modes[k], &stage1) + share(&modes[k], &sun_xy) > 0.5);
    for &k in &pairs {
        for m in &modes[k..k + 2] {
            // The energy shares below are exact zeros of the structure, met to round-off.
            assert!(share(m, &central_rot) < 1e-12, "mode {k}: central rotation");
            assert!(
                share(m, &outside) < 1e-12,
                "mode {k}: the rest of the drivetrain"
            );
        }
        if share(&modes[k], &sun_xy) + share(&modes[k + 1], &sun_xy) > 1e-6 {
            translational += 1;
        } else {
            planet += 1;
        }
    }
    assert_eq!((translational, planet), (5, 3), "pairs at {pairs:?}");
    // Three planets have no planet modes: only the 5 translational pairs.
    let a3 = assembled("planetary-three", &study(3, 1.0));
    let f3: Vec<f64> = modal::modes(&a3.program)
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let pairs3 = f3
        .windows(2)
        .filter(|w| (w[1] / w[0] - 1.0).abs() < 1e-9)
        .count();
    assert_eq!(pairs3, 5 + 1, "and the second stage's own");
}

#[test]
fn in_production_the_sun_floats_and_the_pins_carry_the_planets() {
    let path = scenario_file("planetary-run", &study(3, 1.0));
    let out = run_study(
        "planetary-run",
        path.to_str().unwrap(),
        &[
            "--cases",
            "variant=DT1,design=LC1,wind_speed_mps=11.4,seed=1",
            "--set",
            "study.duration_s=4.0",
            "--set",
            "study.transient_s=2.0",
        ],
    );
    let mean = first_case_means(&out);
    let (a_s, a_r) = operating_angles();
    let f = mean("stage1_sun_planet1_mesh_force_n");
    // Means over 2 s of production: inertial and damping forces average out to 1e-4 of the
    // load, as for the parallel stage (tests/bending.rs).
    // (Each planet against its own mesh forces: the mesh phases differ from planet to planet,
    // and so do their mean forces, by 1e-4.)
    for k in 1..=3 {
        let t = mean(&format!("stage1_planet{k}_bearing_t_force_n"));
        let (fs, fr) = (
            mean(&format!("stage1_sun_planet{k}_mesh_force_n")),
            mean(&format!("stage1_ring_planet{k}_mesh_force_n")),
        );
        let expect = fs * a_s.cos() + fr * a_r.cos();
        assert!(
            (t.abs() / expect - 1.0).abs() < 1e-4,
            "planet {k}: {t} against {expect}"
        );
    }
    // The sun floats: its bearing carries only what the planets' unequal mean forces leave
    // over, the sum of the sun meshes' pushes F_k n_k along their lines of action
    // n_k = cos(a_ws) e_t - sin(a_ws) e_r at psi_k = 2 pi (k - 1) / 3.
    let (mut nx, mut ny) = (0.0, 0.0);
    for k in 1..=3 {
        let psi = std::f64::consts::TAU * (k - 1) as f64 / 3.0;
        let fk = mean(&format!("stage1_sun_planet{k}_mesh_force_n"));
        nx += fk * (-a_s.cos() * psi.sin() - a_s.sin() * psi.cos());
        ny += fk * (a_s.cos() * psi.cos() - a_s.sin() * psi.sin());
    }
    let (sx, sy) = (
        mean("stage1_sun_bearing_x_force_n"),
        mean("stage1_sun_bearing_y_force_n"),
    );
    assert!(
        sx.hypot(sy) < 1e-3 * f,
        "sun {sx}, {sy} N against a mesh force of {f} N"
    );
    let (cx, cy) = (
        mean("stage1_carrier_bearing_x_force_n"),
        mean("stage1_carrier_bearing_y_force_n"),
    );
    assert!(cx.hypot(cy) < 1e-3 * f, "carrier {cx}, {cy} N");
    assert!(
        (sx - nx).hypot(sy - ny) < 1e-4 * f,
        "sun ({sx}, {sy}) against the planets' ({nx}, {ny})"
    );
}

#[test]
fn an_eccentric_sun_and_planets_unbalance_in_the_carriers_frame() {
    // The kernels' relative-frame unbalance is checked against its closed form in
    // tests/eccentricity.rs; here, that the assembly puts each offset where it belongs.
    let text = study(3, 1.0).replacen(
        "sun_mass_kg = 1900.0",
        "sun_mass_kg = 1900.0\nsun_eccentricity_m = 1e-4\nplanet_eccentricity_m = 5e-5",
        1,
    );
    let a = assembled("planetary-eccentric", &text);
    let p = &a.program;
    assert_eq!(p.unbalances.len(), 4);
    let carrier = dof(&a, "stage1_carrier") as u32;
    let bodies = [
        (
            "stage1_sun",
            "stage1_sun_x",
            "stage1_sun_y",
            1900.0 * 1e-4,
            0.0,
        ),
        (
            "stage1_planet1",
            "stage1_planet1_r",
            "stage1_planet1_t",
            1523.0 * 5e-5,
            0.0,
        ),
        (
            "stage1_planet2",
            "stage1_planet2_r",
            "stage1_planet2_t",
            1523.0 * 5e-5,
            -std::f64::consts::TAU / 3.0,
        ),
        (
            "stage1_planet3",
            "stage1_planet3_r",
            "stage1_planet3_t",
            1523.0 * 5e-5,
            -2.0 * std::f64::consts::TAU / 3.0,
        ),
    ];
    for (u, (rot, x, y, me, phase0)) in p.unbalances.iter().zip(bodies) {
        let ids = [dof(&a, rot), dof(&a, x), dof(&a, y)].map(|d| d as u32);
        assert_eq!(u.dofs, ids, "{rot}");
        assert!((u.mass_eccentricity_kgm / me - 1.0).abs() < 1e-12, "{rot}");
        // The offset's angle: the body's less the carrier's, from the planet's place.
        let g = &p.phase_groups[u.phase_group as usize];
        assert_eq!((g.dofs, g.rate), ([ids[0], carrier], [1.0, -1.0]), "{rot}");
        assert!((g.initial_phase_rad - phase0).abs() < 1e-12, "{rot}");
    }
}

#[test]
fn bad_planetary_bending_input_is_refused_with_its_key() {
    let good = study(3, 1.0);
    for (tag, scenario, key, says) in [
        (
            "sun-anisotropic",
            good.replacen(
                "sun_bearing = { stiffness_npm = [35300000000, 35300000000,",
                "sun_bearing = { stiffness_npm = [35300000000, 1e9,",
                1,
            ),
            "bending.sun_bearing",
            "x and y differ",
        ),
        (
            "carrier-half",
            good.replacen("carrier_mass_kg = 15112.0\n", "", 1),
            "bending.carrier_mass_kg",
            "only one of carrier_mass_kg and carrier_bearing",
        ),
        (
            "helical-friction",
            good.replacen("helix_angle_deg = 0.0", "helix_angle_deg = 8.0", 1)
                .replacen(
                    STAGE1,
                    &format!("friction = {{ coefficient = 0.1 }}\n{STAGE1}"),
                    1,
                ),
            "friction",
            "helical bending-torsional planetary stage",
        ),
    ] {
        assert_ne!(scenario, good, "{tag}");
        let path = scenario_file(tag, &scenario);
        let out = temp_path(tag);
        let o = drivelanes(&[
            "run",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ]);
        assert_eq!(o.status.code(), Some(2), "{tag}: {}", text(&o));
        let msg = text(&o);
        assert!(msg.contains(key) && msg.contains(says), "{tag}: {msg}");
        assert!(!out.exists(), "{tag}: nothing written");
    }
}
