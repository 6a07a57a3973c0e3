//! The baseline controller settles every mean wind speed from cut-in to cut-out at its proper
//! operating point (reference/excitation_models.md 2.4(a)).

use drivelanes::excitation::controller::operating_point;
use drivelanes::pipeline::{prepare, solve_cases};
use drivelanes::solve::Precision;

#[test]
fn operating_points_span_cut_in_to_cut_out() {
    let prep = prepare(Some("nrel5mw-steady"), &[], None, None).unwrap();
    let v = &prep.variants[0];
    let p = &v.model.program;
    let c = &p.controller;
    let n = v.model.gear_ratio;
    for ws in [
        3.5, 5.0, 7.0, 8.5, 9.0, 10.5, 11.4, 12.0, 14.0, 18.0, 22.0, 25.0,
    ] {
        let op = operating_point(&p.header, &p.cq_table, c, n, ws)
            .unwrap_or_else(|| panic!("no operating point at {ws} m/s"));
        let gen = op.rotor_speed_radps * n;
        // Balance: aerodynamic torque equals the gear ratio times the generator torque (bisection
        // to 1e-9 of the load).
        assert!(
            (op.aero_torque_nm - n * op.generator_torque_nm).abs() < 1e-6 * op.aero_torque_nm,
            "{ws} m/s"
        );
        if ws >= 12.0 {
            // Region 3: speed at the pitch set point, constant power VS_RtPwr, pitch growing with wind.
            assert!(
                (gen - c.pitch_ref_speed_radps).abs() < 1e-9 && op.pitch_rad > 0.0,
                "{ws} m/s: {gen} rad/s, pitch {}",
                op.pitch_rad
            );
            assert!(
                (op.generator_torque_nm * gen - c.rated_power_w).abs() < 1e-6 * c.rated_power_w
            );
        } else {
            assert_eq!(op.pitch_rad, 0.0, "{ws} m/s below rated pitches");
            assert!(
                gen > c.cut_in_speed_radps && gen <= c.pitch_ref_speed_radps,
                "{ws} m/s: {gen} rad/s"
            );
        }
        if (8.5..=9.0).contains(&ws) {
            // Region 2 (generator speed 91.2 to 119.0 rad/s) is K omega^2, K = 2.332287 N m/(rad/s)^2.
            assert!(
                (op.generator_torque_nm - c.region2_gain * gen * gen).abs()
                    < 1e-6 * op.generator_torque_nm,
                "{ws} m/s"
            );
        }
    }
    let pitches: Vec<f64> = [14.0, 18.0, 22.0, 25.0]
        .iter()
        .map(|&ws| {
            operating_point(&p.header, &p.cq_table, c, n, ws)
                .unwrap()
                .pitch_rad
        })
        .collect();
    assert!(pitches.windows(2).all(|w| w[1] > w[0]), "{pitches:?}");
}

#[test]
fn the_controller_holds_each_operating_point() {
    let winds = "[4.0, 7.0, 10.0, 11.4, 13.0, 20.0, 25.0]";
    let sets = vec![
        ("matrix.wind_speeds_mps".to_string(), winds.to_string()),
        ("study.duration_s".into(), "6.0".into()),
        ("study.transient_s".into(), "1.0".into()),
    ];
    let prep = prepare(Some("nrel5mw-steady"), &sets, None, None).unwrap();
    let v = &prep.variants[0];
    let p = &v.model.program;
    let results = solve_cases(&prep, "DT1", &prep.cases.to_vec(), false, Precision::F64).unwrap();
    let ch = |name: &str| v.model.channel_index(name).unwrap();
    for (case, r) in prep.cases.iter().zip(&results) {
        let op = operating_point(
            &p.header,
            &p.cq_table,
            &p.controller,
            v.model.gear_ratio,
            case.wind_speed_mps,
        )
        .unwrap();
        let rpm = r.stats[ch("rotor_speed_rpm")];
        let want = op.rotor_speed_radps * 30.0 / std::f64::consts::PI;
        // Started at its operating point under constant wind, the closed loop stays there: the
        // mean rotor speed within 0.1 % and its fluctuation (gear-mesh vibration only) tiny.
        assert!(
            (rpm.mean / want - 1.0).abs() < 1e-3,
            "{}: {} rpm, operating point {want} rpm",
            case.id,
            rpm.mean
        );
        assert!(
            rpm.std() < 1e-3 * want,
            "{}: rotor speed std {} rpm",
            case.id,
            rpm.std()
        );
        let pitch = r.stats[ch("pitch_angle_rad")];
        assert!(
            (pitch.mean - op.pitch_rad).abs() < 2e-3,
            "{}: pitch {} rad, operating point {} rad",
            case.id,
            pitch.mean,
            op.pitch_rad
        );
    }
}

#[test]
fn a_perturbed_start_settles_back_to_the_operating_point() {
    use drivelanes::pipeline::{lane_setup, solve_lanes, Progress};
    // 60 s of constant wind, statistics over the last 10 s; the rotor starts 8 % fast.
    let sets = vec![
        (
            "matrix.wind_speeds_mps".to_string(),
            "[9.0, 16.0]".to_string(),
        ),
        ("study.duration_s".into(), "60.0".into()),
        ("study.transient_s".into(), "50.0".into()),
    ];
    let prep = prepare(Some("nrel5mw-steady"), &sets, None, None).unwrap();
    let v = &prep.variants[0];
    let p = &v.model.program;
    let mut setups: Vec<_> = prep
        .cases
        .iter()
        .map(|c| lane_setup(&prep, v, &c).unwrap())
        .collect();
    for s in setups.iter_mut() {
        s.input.rotor_speed_radps *= 1.08;
    }
    let results = solve_lanes(
        &prep,
        v,
        &setups,
        &vec![false; setups.len()],
        Precision::F64,
        &Progress::hidden(),
    );
    let ch = v.model.channel_index("rotor_speed_rpm").unwrap();
    for (case, r) in prep.cases.iter().zip(&results) {
        let op = operating_point(
            &p.header,
            &p.cq_table,
            &p.controller,
            v.model.gear_ratio,
            case.wind_speed_mps,
        )
        .unwrap();
        let want = op.rotor_speed_radps * 30.0 / std::f64::consts::PI;
        // The torque law (below rated) and the pitch PI (above) pull the speed back: after 50 s
        // the remaining offset is under 0.5 % of the 8 % kick.
        assert!(
            (r.stats[ch].mean / want - 1.0).abs() < 4e-4,
            "{}: {} rpm after 50 s, operating point {want} rpm",
            case.id,
            r.stats[ch].mean
        );
    }
}

#[test]
fn an_induction_generator_starts_connected_at_its_slip_laws_operating_point() {
    use drivelanes::excitation::controller::operating_point_of;
    use drivelanes::program::laws::generator::slip_torque;
    // The 5 MW drivetrain with a squirrel-cage machine: synchronous and connection speed
    // 1150 rpm, about 1 % slip at rated torque, pull-out at 100 kN m. Below rated the slip law
    // alone sets the speed (pitch at 0); at 20 m/s the pitch loop holds its reference speed.
    let sets: Vec<(String, String)> = [
        ("drivetrain.generator.model", "induction"),
        (
            "drivetrain.generator.induction.slip_slope_nms_per_rad",
            "3.58e4",
        ),
        ("drivetrain.generator.induction.sync_speed_rpm", "1150"),
        ("drivetrain.generator.induction.pull_out_torque_nm", "1e5"),
        ("drivetrain.generator.induction.connect_speed_rpm", "1150"),
        ("matrix.wind_speeds_mps", "[6.0, 10.0, 20.0]"),
        ("study.duration_s", "6.0"),
        ("study.transient_s", "1.0"),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    let prep = prepare(Some("nrel5mw-steady"), &sets, None, None).unwrap();
    let v = &prep.variants[0];
    let p = &v.model.program;
    let e = &p.electrical;
    let n = v.model.gear_ratio;
    let results = solve_cases(&prep, "DT1", &prep.cases.to_vec(), false, Precision::F64).unwrap();
    let ch = |name: &str| v.model.channel_index(name).unwrap();
    for (case, r) in prep.cases.iter().zip(&results) {
        let op = operating_point_of(p, n, case.wind_speed_mps).unwrap();
        let w_gen = op.rotor_speed_radps * n;
        // Connected from the start: above the connection speed, below pull-out.
        assert!(
            w_gen > e.induction_connect_radps,
            "{}: {w_gen} rad/s",
            case.id
        );
        assert!(op.generator_torque_nm < e.induction_pull_out_nm);
        // The balance itself: aerodynamic torque equals the slip law's through the ratio
        // (1e-9 of it: 200 bisection steps).
        let residual = op.aero_torque_nm - n * slip_torque(e, w_gen);
        assert!(
            residual.abs() < 1e-9 * op.aero_torque_nm,
            "{}: {residual} N m",
            case.id
        );
        // The time domain, started there under constant wind, stays there: the mean rotor speed
        // within 1e-4 and the generator torque within 0.5 % (its mean carries the meshes'
        // vibration through the steep slip law), the pitch within 1e-3 rad.
        let rpm = r.stats[ch("rotor_speed_rpm")];
        let want = op.rotor_speed_radps * 30.0 / std::f64::consts::PI;
        assert!(
            (rpm.mean / want - 1.0).abs() < 1e-4,
            "{}: {} against {want} rpm",
            case.id,
            rpm.mean
        );
        let torque = r.stats[ch("generator_torque_nm")].mean;
        assert!(
            (torque / op.generator_torque_nm - 1.0).abs() < 5e-3,
            "{}: {torque} against {} N m",
            case.id,
            op.generator_torque_nm
        );
        let pitch = r.stats[ch("pitch_angle_rad")].mean;
        assert!(
            (pitch - op.pitch_rad).abs() < 1e-3,
            "{}: pitch {pitch} against {}",
            case.id,
            op.pitch_rad
        );
        if case.wind_speed_mps > 15.0 {
            assert!(
                op.pitch_rad > 0.1,
                "the pitch loop sheds at 20 m/s: {}",
                op.pitch_rad
            );
            let ref_rpm = p.controller.pitch_ref_speed_radps / n * 30.0 / std::f64::consts::PI;
            assert!((want / ref_rpm - 1.0).abs() < 1e-12);
        } else {
            assert_eq!(op.pitch_rad, 0.0);
        }
    }
}
