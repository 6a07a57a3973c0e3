//! Loads beyond torque: the rotor and main shaft on their bearings, the rotor's thrust and
//! gyroscopic moment, and a floating platform, each against a closed form or a model of its own.

mod common;

use common::*;
use drivelanes::model::{modal, steady_thrust, Assembled};
use drivelanes::pipeline::{prepare, solve_cases, Prepared};
use drivelanes::program::laws::hub::Gyroscopic;
use drivelanes::solve::Precision;

const G: f64 = 9.80665;

/// nrel5mw-steady with `extra` appended (a [rotor_support] or [platform] section).
fn steady_with(tag: &str, extra: &str, sets: &[(&str, &str)]) -> Prepared {
    let path = scenario_file(tag, &format!("{}\n{extra}", shipped("nrel5mw-steady")));
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    prepare(Some(path.to_str().unwrap()), &sets, None, None).unwrap()
}

fn support(shaft_mass_kg: f64, thrust: bool) -> String {
    format!(
        r#"
[rotor_support]
rotor_mass_kg = 110000.0
shaft_mass_kg = {shaft_mass_kg}
shaft_length_m = 4.0
tilt_deg = 5.0
thrust = {thrust}

[[rotor_support.bearings]]
name = "front"
position_m = 1.0
radial_stiffness_npm = 1.5e10
axial_stiffness_npm = 4.06e8

[[rotor_support.bearings]]
name = "rear"
position_m = 3.0
radial_stiffness_npm = 1.54e10
"#
    )
}

const PLATFORM: &str = r#"
[platform]
mass_kg = 7.466e6
inertia_kgm2 = [4.229e9, 4.229e9, 1.642e8]
added_mass_kg = [8.0e6, 8.0e6, 0.3e6]
added_inertia_kgm2 = [4.0e9, 4.0e9, 0.0]
heave_stiffness_npm = 3.324e5
rotation_stiffness_nm_per_rad = [1.9e9, 1.9e9, 9.8e7]
translation_damping_ns_per_m = [1.0e5, 1.0e5, 1.3e5]
rotation_damping_nms_per_rad = [1.0e7, 1.0e7, 1.0e7]
mooring_displacement_m = [-20.0, 0.0, 10.0, 20.0]
mooring_force_n = [-1.2e6, 0.0, 0.45e6, 1.2e6]
hub_downwind_m = -5.0
hub_height_m = 168.0
"#;

fn dof(m: &Assembled, name: &str) -> usize {
    m.dof_names.iter().position(|n| n == name).unwrap()
}

fn spring(m: &Assembled, name: &str) -> usize {
    m.spring_names.iter().position(|n| n == name).unwrap()
}

#[test]
fn the_main_bearings_carry_the_rotors_weight_as_a_beam_on_two_supports() {
    // A rigid shaft on two supports is statically determinate: whatever the bearings'
    // stiffnesses, the normal reactions are W cos(tilt) (a2 - x_cm) / (a2 - a1) and
    // W cos(tilt) (x_cm - a1) / (a2 - a1) (the rear one holding the overhang down), and the
    // locating bearing takes W sin(tilt) axially. 1e-9 of W: the static solution's round-off
    // on stiffnesses of 1e10 N/m.
    for shaft_mass in [0.0, 20.0e3] {
        let prep = steady_with("support-statics", &support(shaft_mass, false), &[]);
        let m = &prep.variants[0].model;
        let p = &m.program;
        let psi = modal::static_deflection(p, 0.0, 0.0);
        let load = |name: &str| modal::spring_load(&p.springs[spring(m, name)], &psi);
        let mass = 110.0e3 + shaft_mass;
        let w = mass * G;
        let tilt = 5.0f64.to_radians();
        let x_cm = shaft_mass * 2.0 / mass;
        let (a1, a2) = (1.0, 3.0);
        // A spring's load pushes its shaft back: the support's force on the shaft is -load.
        let front = w * tilt.cos() * (a2 - x_cm) / (a2 - a1);
        let rear = w * tilt.cos() * (x_cm - a1) / (a2 - a1);
        for (name, want) in [
            ("front_normal", -front),
            ("rear_normal", -rear),
            ("front_axial", w * tilt.sin()),
            ("front_lateral", 0.0),
            ("rear_lateral", 0.0),
        ] {
            let got = load(name);
            assert!(
                (got - want).abs() < 1e-9 * w,
                "shaft {shaft_mass} kg, {name}: {got} N against {want} N"
            );
        }
    }
}

#[test]
fn the_thrust_at_a_steady_operating_point_is_the_tables() {
    // At 8 m/s the controller holds the rotor at its region-2 point; the thrust there is
    // 1/2 rho pi R^2 Ct(lambda, beta) V^2 with Ct read from the ROSCO file by this test's own
    // bilinear interpolation (1e-9: the same table, two implementations). The time domain under
    // the study's constant wind then holds that thrust (1e-6 of it: the lane's stages round in
    // f64 around an equilibrium that the host solves to 1e-12).
    let prep = steady_with(
        "support-thrust",
        &support(0.0, true),
        &[
            ("matrix.wind_speeds_mps", "[8.0]"),
            ("study.duration_s", "2.0"),
            ("study.transient_s", "1.0"),
        ],
    );
    let v = &prep.variants[0];
    let p = &v.model.program;
    let op =
        drivelanes::excitation::controller::operating_point_of(p, v.model.gear_ratio, 8.0).unwrap();
    let thrust = steady_thrust(p, op.rotor_speed_radps, 8.0, op.pitch_rad);
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/data/Cp_Ct_Cq.NREL5MW.txt"
    ))
    .unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let after = |needle: &str| lines.iter().position(|l| l.contains(needle)).unwrap();
    let numbers = |i: usize| -> Vec<f64> {
        lines[i]
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect()
    };
    let pitch = numbers(after("Pitch angle vector") + 1);
    let tsr = numbers(after("TSR vector") + 1);
    let ct_at = after("Thrust coefficient") + 2;
    let ct: Vec<Vec<f64>> = (0..tsr.len()).map(|r| numbers(ct_at + r)).collect();
    let lambda = op.rotor_speed_radps * 63.0 / 8.0;
    let beta = op.pitch_rad.to_degrees();
    let cell = |axis: &[f64], x: f64| {
        let i = axis
            .windows(2)
            .position(|w| x >= w[0] && x <= w[1])
            .unwrap();
        (i, (x - axis[i]) / (axis[i + 1] - axis[i]))
    };
    let ((i, u), (j, w)) = (cell(&tsr, lambda), cell(&pitch, beta));
    let c = (1.0 - u) * ((1.0 - w) * ct[i][j] + w * ct[i][j + 1])
        + u * ((1.0 - w) * ct[i + 1][j] + w * ct[i + 1][j + 1]);
    let want = 0.5 * 1.225 * std::f64::consts::PI * 63.0f64.powi(2) * c * 64.0;
    assert!(
        (thrust - want).abs() < 1e-9 * want,
        "{thrust} N against {want} N (Ct {c})"
    );
    assert!(
        want > 3.0e5 && want < 5.0e5,
        "the 5 MW's thrust at 8 m/s: {want} N"
    );

    let cases: Vec<_> = prep.cases.iter().collect();
    let r = solve_cases(&prep, &v.name, &cases, false, Precision::F64).unwrap();
    let ch = v.model.channel_index("rotor_thrust_n").unwrap();
    let mean = r[0].stats[ch].mean;
    assert!(
        (mean - thrust).abs() < 1e-6 * thrust,
        "{mean} N against {thrust} N"
    );
    // The locating bearing carries the thrust and the weight's share along the tilted shaft.
    let axial = v.model.channel_index("front_axial_force_n").unwrap();
    let want_axial = thrust + 110.0e3 * G * 5.0f64.to_radians().sin();
    assert!(
        (r[0].stats[axial].mean - want_axial).abs() < 1e-6 * want_axial,
        "axial {} N against {want_axial} N",
        r[0].stats[axial].mean
    );
}

#[test]
fn the_shaft_follows_a_rigid_motion_of_the_platform_and_no_bearing_stretches() {
    // On a platform the shaft's coordinates are stored relative to the platform's rigid motion
    // (program::Follow). Computed here from first principles: the shaft's centre at R moves by
    // D = t + Omega x R for the platform's translation t and rotation vector Omega, projected on
    // the tilted shaft's axes, and turns by beta = Omega_Z and gamma = Omega . e_n. The program's
    // follow terms must give that motion (1e-12 m), and the bearings' stretches in absolute
    // coordinates (what `modal` assembles) must vanish under it (1e-12 of k x 1 m).
    let prep = steady_with(
        "support-rigid",
        &format!("{}{PLATFORM}", support(20.0e3, true)),
        &[],
    );
    let m = &prep.variants[0].model;
    let p = &m.program;
    let tilt = 5.0f64.to_radians();
    let (st, ct) = tilt.sin_cos();
    let e_a = [ct, -st, 0.0];
    let e_n = [st, ct, 0.0];
    let x_cm = 20.0e3 * 2.0 / 130.0e3;
    let r_c = [-5.0 + x_cm * ct, 168.0 - x_cm * st, 0.0];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    for (t, omega) in [
        ([0.7, -0.2, 0.3], [0.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 0.0, 0.05]),
        ([0.0, 0.0, 0.0], [0.03, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 0.02, 0.0]),
        ([1.1, 0.4, -0.6], [0.01, -0.02, 0.04]),
    ] {
        let mut stored = vec![0.0; p.dofs.len()];
        // (X, Y, Z) = (surge, heave, sway); Omega = (roll, yaw, pitch) about X, Y, Z.
        stored[dof(m, "platform_surge")] = t[0];
        stored[dof(m, "platform_heave")] = t[1];
        stored[dof(m, "platform_sway")] = t[2];
        stored[dof(m, "platform_roll")] = omega[0];
        stored[dof(m, "platform_yaw")] = omega[1];
        stored[dof(m, "platform_pitch")] = omega[2];
        let abs = p.absolute(&stored);
        let turn = cross(omega, r_c);
        let d = [t[0] + turn[0], t[1] + turn[1], t[2] + turn[2]];
        for (name, want) in [
            ("rotor_axial", dot(d, e_a)),
            ("rotor_normal", dot(d, e_n)),
            ("rotor_lateral", d[2]),
            ("rotor_tilt", omega[2]),
            ("rotor_yaw", dot(omega, e_n)),
        ] {
            let got = abs[dof(m, name)];
            assert!(
                (got - want).abs() < 1e-12,
                "{name} under t {t:?}, Omega {omega:?}: {got} against {want}"
            );
        }
        for name in [
            "front_normal",
            "front_lateral",
            "front_axial",
            "rear_normal",
            "rear_lateral",
        ] {
            let si = spring(m, name);
            let stretch: f64 = p.absolute_terms(si).iter().map(|(d, g)| g * abs[*d]).sum();
            let load = p.springs[si].stiffness * stretch;
            assert!(
                load.abs() < 1e-12 * p.springs[si].stiffness,
                "{name} under t {t:?}, Omega {omega:?}: {load} N"
            );
        }
    }
}

#[test]
fn the_gyroscopic_moment_is_j_omega_times_the_pitch_rate() {
    // A prescribed harmonic platform pitch theta = A sin(w t), the shaft following it rigidly
    // (its own tilt rate relative to the platform zero): the rotor spinning at Omega about its
    // axis pushes the shaft about its normal with -J Omega theta' and nothing about its lateral
    // axis, and nothing of it on the platform's own DOFs. 1e-6 relative, as asked; the law
    // computes the same product, so round-off is all that separates them.
    let prep = steady_with(
        "support-gyro",
        &format!("{}{PLATFORM}", support(0.0, true)),
        &[],
    );
    let m = &prep.variants[0].model;
    let p = &m.program;
    let gyro = Gyroscopic::<f64>::new(p, 0);
    let j = 38759236.0;
    let (tilt, yaw) = (dof(m, "rotor_tilt"), dof(m, "rotor_yaw"));
    let pitch = dof(m, "platform_pitch");
    let (a, w, spin) = (10.64f64.to_radians(), std::f64::consts::TAU / 25.0, 1.26711);
    for k in 0..50 {
        let t = k as f64 * 0.5;
        let rate_of_pitch = a * w * (w * t).cos();
        let mut rate = vec![0.0; p.dofs.len()];
        rate[pitch] = rate_of_pitch;
        let mut q = vec![0.0; p.dofs.len()];
        let moment = gyro.apply(spin, &rate, &mut q);
        let want = -j * spin * rate_of_pitch;
        assert!(
            (moment.about_normal - want).abs() <= 1e-6 * want.abs().max(1.0),
            "t {t}: {} against {want} N m",
            moment.about_normal
        );
        assert_eq!(moment.about_lateral, 0.0);
        assert!((q[yaw] - want).abs() <= 1e-6 * want.abs().max(1.0));
        assert_eq!(q[tilt], 0.0);
        assert_eq!(q[pitch], 0.0);
    }
}

#[test]
fn modal_gives_the_platforms_heave_and_pitch_periods() {
    // Without a main shaft the rotor sits in the nacelle; the platform's heave and pitch are
    // then on their own hydrostatic springs: T = 2 pi sqrt((m + m_a) / k) and
    // 2 pi sqrt((I + I_a) / K) among `modal`'s modes, to 1e-6 (the eigen-solver's round-off on a
    // matrix whose other entries reach 1e10 N/m).
    let prep = steady_with("support-modal", PLATFORM, &[]);
    let p = &prep.variants[0].model.program;
    let f = modal::natural_frequencies_hz(p, modal::MeshStiffness::Mean);
    let tau = std::f64::consts::TAU;
    for (what, period) in [
        ("heave", tau * ((7.466e6 + 0.3e6) / 3.324e5f64).sqrt()),
        ("pitch", tau * ((4.229e9 + 4.0e9) / 1.9e9f64).sqrt()),
    ] {
        let want = 1.0 / period;
        let nearest = f
            .iter()
            .copied()
            .min_by(|a, b| (a - want).abs().total_cmp(&(b - want).abs()))
            .unwrap();
        assert!(
            (nearest - want).abs() < 1e-6 * want,
            "{what}: {nearest} Hz against {want} Hz (T {period} s)"
        );
    }
}

#[test]
fn main_bearings_are_rated_beside_the_gearbox_bearings() {
    // nrel5mw-main-bearings cut to 3 s at rated wind, 2 seeds: the main bearings have their rows
    // in damage/ and lifetime/ beside the HSS and IMS bearings. INP-A floats axially and its
    // radial load is the beam reaction W cos(tilt) (a2 - x_cm) / (a2 - a1) alone (no
    // aerodynamic moments yet), so its equivalent load P_eq over the LDD is that reaction to
    // within half an LDD bin (the bins' centres stand for their loads).
    let run = run_study(
        "support-rated",
        "nrel5mw-main-bearings",
        &[
            "--set",
            "study.duration_s=3.0",
            "--set",
            "study.transient_s=1.0",
            "--set",
            "matrix.seeds=2",
            "--set",
            "matrix.wind_speeds_mps=[11.4]",
        ],
    );
    let table = |name: &str| -> Vec<_> {
        table_files(&run, name)
            .iter()
            .flat_map(|file| rows(file))
            .collect()
    };
    let (lifetime, damage) = (table("lifetime"), table("damage"));
    let (m, m_shaft, length) = (110.0e3, 6040.0, 3.0);
    let x_cm = m_shaft * length / 2.0 / (m + m_shaft);
    let (a1, a2) = (1.333, 2.166);
    let reaction = (m + m_shaft) * G * 5.0f64.to_radians().cos() * (a2 - x_cm) / (a2 - a1);
    for bearing in ["inp_a", "inp_b", "hs_a", "ims_b"] {
        assert!(
            damage.iter().any(|r| s(r, "component") == bearing),
            "{bearing} has damage rows"
        );
        let row = lifetime
            .iter()
            .find(|r| s(r, "component") == bearing && s(r, "design") == "LC0")
            .unwrap_or_else(|| panic!("{bearing} has a lifetime row"));
        assert!(
            f(row, "damage") > 0.0,
            "{bearing}: damage {}",
            f(row, "damage")
        );
        if bearing == "inp_a" {
            // LDD bins over [-0.25, 2.0] x the static load in 64 bins: half a bin is 1.76 %.
            let p_eq = f(row, "equivalent_load");
            assert!(
                (p_eq - reaction).abs() <= 0.5 * 2.25 / 64.0 * reaction + 1.0,
                "INP-A P_eq {p_eq} N against the beam reaction {reaction} N"
            );
        }
    }
}

#[test]
fn carrier_and_planet_bearings_are_rated_on_their_own_supports() {
    // nrel5mw-bending's stage 1 (carrier and planets on their bearings), its carrier bearing and
    // planet 1's pin rated. At rest under rated torque the carrier's torque balance is exact:
    // the main shaft's torque equals the planets' tangential pin forces times the centre
    // distance, so each pin carries T / (N r_c) tangentially (the three planets alike, 1e-6 of
    // it: the carrier's translation breaks the symmetry only at round-off), and the planet
    // bearing's channel is the pin force's length. Both have rows in damage/ and lifetime/.
    let bearings = r#"fatigue.bearings=[{name = "plc_a", stage = "stage1", gear = "carrier", type = "roller", dynamic_rating_n = 11.164e6}, {name = "pl_a", stage = "stage1", gear = "planet", type = "roller", dynamic_rating_n = 5.5e6}]"#;
    let sets = vec![
        ("study.duration_s".to_string(), "2.0".to_string()),
        ("study.transient_s".to_string(), "0.5".to_string()),
        ("matrix.seeds".to_string(), "2".to_string()),
        ("matrix.wind_speeds_mps".to_string(), "[11.4]".to_string()),
        ("matrix.variants".to_string(), "[\"DT1\"]".to_string()),
        bearings
            .split_once('=')
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .unwrap(),
    ];
    let prep = prepare(Some("nrel5mw-bending"), &sets, None, None).unwrap();
    let m = &prep.variants[0].model;
    let p = &m.program;
    let rated_gen = p.controller.rated_power_w / p.controller.pitch_ref_speed_radps;
    let psi = modal::static_deflection(p, m.gear_ratio * rated_gen, rated_gen);
    let load = |name: &str| modal::spring_load(&p.springs[spring(m, name)], &psi);
    let torque = load("lss");
    // The centre distance: the pin spring's coefficient on the carrier's rotation.
    let rc = p.springs[spring(m, "stage1_planet1_bearing_t")].s_b;
    let tangential: Vec<f64> = (1..=3)
        .map(|k| load(&format!("stage1_planet{k}_bearing_t")))
        .collect();
    let balance: f64 = tangential.iter().map(|f| f * rc).sum();
    assert!(
        (balance.abs() - torque.abs()).abs() < 1e-9 * torque.abs(),
        "carrier: pins {balance} N m against the main shaft's {torque} N m"
    );
    for f in &tangential {
        assert!(
            (f.abs() - torque.abs() / (3.0 * rc)).abs() < 1e-6 * f.abs(),
            "{f} N"
        );
    }
    let radial = load("stage1_planet1_bearing_r");
    let want = radial.hypot(tangential[0]);
    let b = m.bearings.iter().find(|b| b.name == "pl_a").unwrap();
    let ch = &p.channels[b.channel];
    let bl = &p.bearing_loads[ch.index as usize];
    let [fx, fy, fz] = bl.springs.map(|s| {
        if s == drivelanes::program::GROUND {
            0.0
        } else {
            modal::spring_load(&p.springs[s as usize], &psi)
        }
    });
    let got = drivelanes::program::laws::bearing_equivalent_load(bl, fx, fy, fz);
    assert!(
        (got - want).abs() < 1e-9 * want,
        "pin bearing {got} N against {want} N"
    );

    let mut args = vec![];
    for (k, v) in &sets {
        args.push("--set".to_string());
        args.push(format!("{k}={v}"));
    }
    let args: Vec<&str> = args.iter().map(|a| a.as_str()).collect();
    let run = run_study("support-planetary", "nrel5mw-bending", &args);
    for table in ["damage", "lifetime"] {
        let rows: Vec<_> = table_files(&run, table)
            .iter()
            .flat_map(|file| rows(file))
            .collect();
        for name in ["plc_a", "pl_a"] {
            let row = rows
                .iter()
                .find(|r| s(r, "component") == name)
                .unwrap_or_else(|| panic!("{name} has a row in {table}/"));
            assert!(f(row, "damage") > 0.0, "{name} in {table}/: no damage");
        }
    }
}

#[test]
fn a_rotor_mass_imbalance_loads_the_bearings_once_per_revolution_as_beam_statics_say() {
    // A mass imbalance m e at the hub turns with the rotor: F = m e Omega^2 in the rotor's plane.
    // The supports at a1 = 1 m and a2 = 3 m from the hub take it as a beam's reactions about the
    // hub, F a2 / (a2 - a1) at the front and F a1 / (a2 - a1) at the rear, whatever the body's
    // centre (with a shaft's mass the force's lever about the centre matters and must come out
    // the same). Laterally nothing else loads them: each lateral force is a 1P sinusoid, whose
    // amplitude this test fits by least squares over the 7 s written (cos, sin and a constant at
    // the run's own Omega). 5e-3 of the reaction: the rotor whirls with the shaft's tilt, and its
    // gyroscopic moment J Omega^2 beta (about 75 N m, 2.4e-3 of the rear reaction) and the
    // tilt modes' quasi-static amplification (6.2 Hz: 6e-4) are what beam statics leaves out; a
    // case starts in the equilibrium of the imbalance's first direction, so what rings of those
    // 0.2 %-damped modes (about 1 % of F, at 6.2 Hz) projects little on 1P.
    let me = 34.65e3; // GL 2010's 0.005 R of the NREL 5 MW's 110 t rotor (R)
    for shaft_mass in [0.0, 20.0e3] {
        let extra = support(shaft_mass, false).replace(
            "thrust = false",
            &format!("thrust = false\nmass_imbalance_kgm = {me}"),
        );
        let path = scenario_file(
            "support-imbalance",
            &format!("{}\n{extra}", shipped("nrel5mw-steady")),
        );
        let run = run_study(
            "support-imbalance-out",
            path.to_str().unwrap(),
            &[
                "--series",
                "all",
                "--set",
                "series.channels=[\"front_lateral_force_n\", \"rear_lateral_force_n\", \"rotor_speed_rpm\"]",
                "--set",
                "series.sample_rate_hz=200.0",
                "--set",
                "matrix.wind_speeds_mps=[8.0]",
                "--set",
                "study.duration_s=9.0",
                "--set",
                "study.transient_s=2.0",
            ],
        );
        let series = series_by_channel(&run);
        let of = |name: &str| -> &[(f64, f64)] { &series[name] };
        let speeds = of("rotor_speed_rpm");
        let omega = speeds.iter().map(|(_, v)| v).sum::<f64>() / speeds.len() as f64
            * std::f64::consts::PI
            / 30.0;
        let force = me * omega * omega;
        for (bearing, lever) in [("front", 3.0 / 2.0), ("rear", 1.0 / 2.0)] {
            let want = force * lever;
            let got = sinusoid_amplitude(of(&format!("{bearing}_lateral_force_n")), omega);
            assert!(
                (got / want - 1.0).abs() < 5e-3,
                "shaft {shaft_mass} kg, {bearing}: lateral amplitude {got} N against {want} N"
            );
        }
    }
}

/// Each series channel's (t_s, value) samples of a one-case run, in time order.
fn series_by_channel(run: &std::path::Path) -> std::collections::BTreeMap<String, Vec<(f64, f64)>> {
    let mut by_channel: std::collections::BTreeMap<String, Vec<(f64, f64)>> = Default::default();
    for p in table_files(run, "series") {
        for r in rows(&p) {
            by_channel
                .entry(s(&r, "channel"))
                .or_default()
                .push((f(&r, "t_s"), f(&r, "value")));
        }
    }
    for v in by_channel.values_mut() {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    by_channel
}

/// The amplitude of the best fit a cos(w t) + b sin(w t) + c to (t, y) samples, by the normal
/// equations (3 x 3, solved by Cramer's rule).
fn sinusoid_amplitude(samples: &[(f64, f64)], w: f64) -> f64 {
    let mut m = [[0.0; 3]; 3];
    let mut r = [0.0; 3];
    for &(t, y) in samples {
        let basis = [(w * t).cos(), (w * t).sin(), 1.0];
        for i in 0..3 {
            r[i] += basis[i] * y;
            for j in 0..3 {
                m[i][j] += basis[i] * basis[j];
            }
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    let solve = |k: usize| {
        let mut mk = m;
        for i in 0..3 {
            mk[i][k] = r[i];
        }
        det(&mk) / d
    };
    solve(0).hypot(solve(1))
}

#[test]
fn a_support_on_the_first_stages_carrier_passes_the_rotors_weight_to_the_carrier_and_planets() {
    // A three-point suspension: the locating main bearing 1 m downwind of the hub, and the
    // shaft's end 3 m downwind on nrel5mw-bending's stage-1 carrier (carrier = "stage1"), whose
    // own bearings (PLC-A+B) stand on ground. The rigid shaft on two supports is still
    // statically determinate, so at rest the supports' reactions are the beam's,
    // W cos(tilt) a2/(a2 - a1) at the main bearing and -W cos(tilt) a1/(a2 - a1) at the
    // carrier. The carrier, a free body, then balances that force with its bearings and its
    // planets' pins (the static solution's meshes are linear springs, so the planets pass part
    // of it on to the ring and sun): in y, L_bearing = L_support + sum_p (sin psi_p L_r + cos
    // psi_p L_t), in x likewise with (cos psi_p, -sin psi_p), psi_p = 2 pi p / 3. 1e-9 of W:
    // the static solution's round-off on stiffnesses of 1e10 N/m. Both the carrier's bearing
    // and the pins must carry some of it (more than 1 % of W).
    let extra = r#"
[rotor_support]
rotor_mass_kg = 110000.0
tilt_deg = 5.0
thrust = false

[[rotor_support.bearings]]
name = "main"
position_m = 1.0
radial_stiffness_npm = 1.5e10
axial_stiffness_npm = 4.06e8

[[rotor_support.bearings]]
name = "gearbox"
position_m = 3.0
radial_stiffness_npm = 1.0e10
carrier = "stage1"
"#;
    let path = scenario_file(
        "support-carrier",
        &format!("{}\n{extra}", shipped("nrel5mw-bending")),
    );
    let prep = prepare(Some(path.to_str().unwrap()), &[], None, None).unwrap();
    let m = &prep.variants[0].model;
    let p = &m.program;
    let psi = modal::static_deflection(p, 0.0, 0.0);
    let load = |name: &str| modal::spring_load(&p.springs[spring(m, name)], &psi);
    let w = 110.0e3 * G * 5.0f64.to_radians().cos();
    let (a1, a2) = (1.0, 3.0);
    let (main, gearbox) = (w * a2 / (a2 - a1), -w * a1 / (a2 - a1));
    for (name, want) in [
        ("main_normal", -main),
        ("gearbox_normal", -gearbox),
        ("gearbox_lateral", 0.0),
    ] {
        let got = load(name);
        assert!(
            (got - want).abs() < 1e-9 * w,
            "{name}: {got} N against {want} N"
        );
    }
    let (mut pins_x, mut pins_y, mut pins) = (0.0, 0.0, 0.0f64);
    for k in 0..3 {
        let angle = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
        let (r, t) = (
            load(&format!("stage1_planet{}_bearing_r", k + 1)),
            load(&format!("stage1_planet{}_bearing_t", k + 1)),
        );
        pins_x += angle.cos() * r - angle.sin() * t;
        pins_y += angle.sin() * r + angle.cos() * t;
        pins = pins.max(r.hypot(t));
    }
    for (axis, support, pin_sum) in [
        ("y", load("gearbox_normal"), pins_y),
        ("x", load("gearbox_lateral"), pins_x),
    ] {
        let got = load(&format!("stage1_carrier_bearing_{axis}"));
        let want = support + pin_sum;
        assert!(
            (got - want).abs() < 1e-9 * w,
            "carrier bearing {axis}: {got} N against {want} N"
        );
    }
    let bearing = load("stage1_carrier_bearing_y");
    assert!(
        bearing.abs() > 0.01 * w && pins > 0.01 * w,
        "carrier bearing {bearing} N, largest pin load {pins} N: the weight must reach both"
    );
}

#[test]
fn the_blades_thrust_shares_turn_the_hub_moments_with_the_rotor() {
    // An aerodynamic imbalance delta on blade 1 and a power-law shear alpha: blade i at azimuth
    // psi_i = theta + 2 pi i / 3 carries T w_i / sum w, w_i = (1 + delta [i = 0])
    // (1 + (r / H) cos psi_i)^(2 alpha), at r = 2 R / 3, making M_y = sum F_i r cos psi_i and
    // M_z = sum F_i r sin psi_i (OpenFAST's shaft frame). The test integrates the rotor's angle
    // theta from its own speed channel (trapezoidal, from blade 1 up at t = 0) and evaluates
    // these sums at every written step with the step's own thrust: 1e-6 of T r (the angle's
    // trapezoidal error over 2 s at 20 kHz is below 1e-9 rad; the rest is f64 round-off).
    let (delta, alpha, hub_height) = (0.05, 0.2, 90.0);
    let extra = support(0.0, true).replace(
        "thrust = true",
        &format!(
            "thrust = true\naero_imbalance = {delta}\nwind_shear_exponent = {alpha}\nhub_height_m = {hub_height}"
        ),
    );
    assert!(extra.contains("aero_imbalance"));
    let path = scenario_file(
        "support-blades",
        &format!("{}\n{extra}", shipped("nrel5mw-steady")),
    );
    let run = run_study(
        "support-blades-out",
        path.to_str().unwrap(),
        &[
            "--series",
            "all",
            "--set",
            "series.channels=[\"hub_moment_y_nm\", \"hub_moment_z_nm\", \"rotor_thrust_n\", \"rotor_speed_rpm\"]",
            "--set",
            "matrix.wind_speeds_mps=[8.0]",
            "--set",
            "series.sample_rate_hz=0.0",
            "--set",
            "study.duration_s=2.0",
            "--set",
            "study.transient_s=0.0",
        ],
    );
    let by_channel = series_by_channel(&run);
    let speed = &by_channel["rotor_speed_rpm"];
    let (thrust, my, mz) = (
        &by_channel["rotor_thrust_n"],
        &by_channel["hub_moment_y_nm"],
        &by_channel["hub_moment_z_nm"],
    );
    assert_eq!(speed.len(), 40000, "every step of 2 s at 20 kHz");
    let r = 2.0 / 3.0 * 63.0;
    let h = r / hub_height;
    // From blade 1 up at t = 0 to the first written step.
    let mut theta = speed[0].1 * std::f64::consts::PI / 30.0 * speed[0].0;
    let mut worst: f64 = 0.0;
    for k in 0..speed.len() {
        if k > 0 {
            let dt = speed[k].0 - speed[k - 1].0;
            theta += 0.5 * (speed[k].1 + speed[k - 1].1) * std::f64::consts::PI / 30.0 * dt;
        }
        let psi = |i: usize| theta + 2.0 * std::f64::consts::PI * i as f64 / 3.0;
        let w = |i: usize| {
            let imbalance = if i == 0 { 1.0 + delta } else { 1.0 };
            imbalance * (1.0 + h * psi(i).cos()).powf(2.0 * alpha)
        };
        let total: f64 = (0..3).map(w).sum();
        let t = thrust[k].1;
        let want_y: f64 = (0..3).map(|i| t * w(i) / total * r * psi(i).cos()).sum();
        let want_z: f64 = (0..3).map(|i| t * w(i) / total * r * psi(i).sin()).sum();
        assert_eq!((my[k].0, mz[k].0), (speed[k].0, speed[k].0));
        worst = worst.max((my[k].1 - want_y).abs().max((mz[k].1 - want_z).abs()) / (t * r));
    }
    assert!(worst < 1e-6, "worst {worst} of T r");
    // The rotor turned a sixth of a revolution and more: the 1P and 3P were exercised.
    assert!(theta > 1.0, "theta {theta}");
    // The mean tilt moment of the shear, alpha h T r to first order (the imbalance's 1P and the
    // 3P over part of a revolution move the mean by their amplitudes' few per cent).
    let mean = my.iter().map(|v| v.1).sum::<f64>() / my.len() as f64;
    let t_mean = thrust.iter().map(|v| v.1).sum::<f64>() / thrust.len() as f64;
    assert!(
        mean > 0.0 && mean < 2.0 * alpha * h * t_mean * r,
        "mean M_y {mean}"
    );
}

#[test]
fn the_drivetrains_torque_rolls_and_yaws_the_floating_platform() {
    // The housing takes the main shaft's torque M about the shaft's axis e_a = (cos tilt,
    // -sin tilt) on (X, Y), in the rotor's sense of rotation; at a steady operating point M is
    // the aerodynamic torque, and the platform's hydrostatics hold it at roll M cos(tilt) / K_roll
    // and yaw -M sin(tilt) / K_yaw (nothing else loads either in equilibrium). The case starts
    // in that equilibrium; 1e-3 of each: the drivetrain's own oscillation about it in 4 s.
    let path = scenario_file(
        "support-reaction",
        &format!(
            "{}\n{}{PLATFORM}",
            shipped("nrel5mw-steady"),
            support(0.0, true)
        ),
    );
    let run = run_study(
        "support-reaction-out",
        path.to_str().unwrap(),
        &[
            "--set",
            "matrix.wind_speeds_mps=[8.0]",
            "--set",
            "study.duration_s=4.0",
            "--set",
            "study.transient_s=0.0",
        ],
    );
    let mean = first_case_means(&run);
    let torque = mean("aero_torque_nm");
    assert!(torque > 1.0e6, "aerodynamic torque {torque} N m");
    let tilt = 5.0f64.to_radians();
    for (channel, want) in [
        ("platform_roll_rad", torque * tilt.cos() / 1.9e9),
        ("platform_yaw_rad", -torque * tilt.sin() / 9.8e7),
    ] {
        let got = mean(channel);
        assert!(
            (got / want - 1.0).abs() < 1e-3,
            "{channel}: {got} against {want}"
        );
    }
}
