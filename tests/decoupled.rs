//! The decoupled method end to end: a coupled run writes a case's torques as OpenFAST text, and a
//! run driven by that file reproduces the coupled case's drivetrain loads.

mod common;
use common::*;

fn coupled_text() -> String {
    shipped("nrel5mw-steady")
        .replace("model = { kind = \"constant\" }", "model = { kind = \"iec_turbulence\", turbine_class = \"I\", turbulence_category = \"B\", hub_height_m = 90.0 }")
        .replace("wind_speeds_mps = [8.0, 16.0]", "wind_speeds_mps = [10.0]")
        .replace("duration_s = 12.0", "duration_s = 30.0")
        .replace("[series]\nsample_rate_hz = 2000.0", "[series]\nsample_rate_hz = 200.0\nstart_s = 0.0\nopenfast = true")
}

#[test]
fn a_decoupled_run_reproduces_the_coupled_loads() {
    let coupled = scenario_file("coupled", &coupled_text());
    let out_c = run_study(
        "coupled-out",
        coupled.to_str().unwrap(),
        &["--series", "all"],
    );
    let file = out_c.join("openfast/LC0-DT1-ws10-s1.out");
    assert!(file.exists());
    // The file is OpenFAST text that the readers take back, with OpenFAST's names and units.
    let o = drivelanes(&["inspect", file.to_str().unwrap(), "--json"]);
    let j: serde_json::Value = serde_json::from_str(&String::from_utf8_lossy(&o.stdout)).unwrap();
    assert_eq!(j["samples"], 6000);
    assert!((j["dt_s"].as_f64().unwrap() - 0.005).abs() < 1e-12);
    let names: Vec<(String, String)> = j["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["name"].as_str().unwrap().to_string(),
                c["unit"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    for want in [
        ("RtAeroMxh", "N-m"),
        ("GenTq", "kN-m"),
        ("RotSpeed", "rpm"),
        ("GenSpeed", "rpm"),
        ("hss_mesh_force_n", "N"),
    ] {
        assert!(
            names.iter().any(|(n, u)| n == want.0 && u == want.1),
            "{want:?} not in {names:?}"
        );
    }

    // The same drivetrain driven by the file's RtAeroMxh at its 200 Hz rate.
    let dec_text = coupled_text()
        .replace("model = { kind = \"iec_turbulence\", turbine_class = \"I\", turbulence_category = \"B\", hub_height_m = 90.0 }", &format!("model = {{ kind = \"file\", path = \"{}\", rotor_torque_channel = \"RtAeroMxh\" }}", file.display()))
        .replace("[wind]\nsample_rate_hz = 20.0", "[wind]\nsample_rate_hz = 200.0")
        .replace("openfast = true", "openfast = false");
    let dec = scenario_file("decoupled", &dec_text);
    let out_d = run_study("decoupled-out", dec.to_str().unwrap(), &[]);
    let (a, b) = (stats(&out_c), stats(&out_d));
    for ch in ["hss_mesh_force_n", "lss_torque_nm"] {
        let key = ("LC0-DT1-ws10-s1".to_string(), ch.to_string());
        let (x, y) = (a[&key], b[&key]);
        // The file carries 5 ms block means of the aerodynamic torque, interpolated linearly:
        // it loses what varies within 5 ms (the 2.2 Hz drivetrain mode moves the aerodynamic
        // torque through the rotor speed by well under 1 %), so means agree to 0.1 % and standard
        // deviations to 2 %.
        assert!(
            (x[0] / y[0] - 1.0).abs() < 1e-3,
            "{ch} mean: coupled {} decoupled {}",
            x[0],
            y[0]
        );
        assert!(
            (x[1] / y[1] - 1.0).abs() < 0.02,
            "{ch} std: coupled {} decoupled {}",
            x[1],
            y[1]
        );
    }
}

#[test]
fn a_missing_channel_lists_what_the_file_has() {
    let study = shipped("nrel5mw-steady").replace(
        "model = { kind = \"constant\" }",
        &format!(
            "model = {{ kind = \"file\", path = \"{}/tests/fixtures/openfast/FASTOut.out\" }}",
            env!("CARGO_MANIFEST_DIR")
        ),
    );
    let path = scenario_file("missing-channel", &study);
    let out = temp_path("missing-channel-out");
    let o = drivelanes(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert!(!o.status.success() && !out.exists(), "{t}");
    assert!(t.contains("RtAeroMxh") && t.contains("GenSpeed"), "{t}");
}

#[test]
fn inspect_reads_the_real_openfast_and_turbsim_files() {
    let fx = |f: &str| format!("{}/tests/fixtures/openfast/{f}", env!("CARGO_MANIFEST_DIR"));
    let json = |f: &str| -> serde_json::Value {
        let o = drivelanes(&["inspect", &fx(f), "--json"]);
        assert!(o.status.success(), "{}", text(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    // Values as printed in FASTOut.out: 21 rows at 0.1 s, GenSpeed from 944.1 to 1036 rpm.
    let j = json("FASTOut.out");
    assert_eq!(j["samples"], 21);
    assert_eq!(j["channels"][0]["name"], "GenSpeed");
    assert_eq!(j["channels"][0]["unit"], "rpm");
    assert_eq!(j["channels"][0]["first"], 944.1);
    assert_eq!(j["channels"][0]["last"], 1036.0);
    // FASTOutBin.outb: 10 channels, 201 steps of 5 ms, Wind1VelX first.
    let j = json("FASTOutBin.outb");
    assert_eq!(j["samples"], 201);
    assert!((j["dt_s"].as_f64().unwrap() - 0.005).abs() < 1e-12);
    assert_eq!(j["channels"].as_array().unwrap().len(), 10);
    assert_eq!(j["channels"][0]["name"], "Wind1VelX");
    assert_eq!(j["channels"][3]["unit"], "rpm");
    // TurbSim_FAST.bts: the hub point's u, v, w; 100 steps of 50 ms; u averages U_hub = 8 m/s.
    let j = json("TurbSim_FAST.bts");
    assert_eq!(j["samples"], 100);
    let u = &j["channels"][0];
    assert_eq!(u["name"], "u");
    assert!((u["mean"].as_f64().unwrap() - 8.0).abs() < 1e-3, "{u}");
    // A truncated copy is refused with a message, not a panic.
    let cut = temp_path("cut");
    std::fs::create_dir_all(&cut).unwrap();
    for f in ["FASTOutBin.outb", "TurbSim_FAST.bts"] {
        let bytes = std::fs::read(fx(f)).unwrap();
        let p = cut.join(f);
        std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
        let o = drivelanes(&["inspect", p.to_str().unwrap()]);
        assert!(
            !o.status.success() && text(&o).contains(f) && !text(&o).contains("panicked"),
            "{}",
            text(&o)
        );
    }
}

#[test]
fn shipped_turbulent_and_decoupled_studies_run_end_to_end() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = run_study(
        "turbulent-short",
        "nrel5mw-turbulent-short",
        &["--set", "matrix.seeds=2"],
    );
    let cases = rows(&out.join("cases/data.parquet"));
    assert_eq!(cases.len(), 66);
    assert!(cases.iter().all(|r| s(r, "status") == "ok"));
    // Every case carries its bin: 2 m/s wide, probabilities of the class I Rayleigh summing (per
    // design and seed) to P(3 < V < 25) = 0.9244.
    let p: f64 = cases
        .iter()
        .filter(|r| s(r, "design") == "LC0" && f(r, "seed") == 1.0)
        .map(|r| f(r, "wind_bin_probability"))
        .sum();
    assert!((p - 0.9244).abs() < 1e-4, "{p}");
    assert!(cases.iter().all(|r| f(r, "wind_bin_width_mps") == 2.0));
    // Realised turbulence at the hub (rotor-effective, so below the point sigma_1).
    let st = stats(&out);
    let (m, sd) = (
        st[&("LC0-DT1-ws12-s1".to_string(), "wind_speed_mps".to_string())][0],
        st[&("LC0-DT1-ws12-s1".to_string(), "wind_speed_mps".to_string())][1],
    );
    assert!(
        (m - 12.0).abs() < 1.0 && sd > 0.2 && sd < 0.14 * (0.75 * 12.0 + 5.6),
        "mean {m} std {sd}"
    );

    let out = run_study(
        "decoupled-shipped",
        &format!("{root}/scenarios/openfast-decoupled.toml"),
        &[],
    );
    assert_eq!(rows(&out.join("cases/data.parquet")).len(), 6);
}

#[test]
fn a_turbsim_file_can_drive_the_aerodynamics() {
    // The real TurbSim full field (4.95 s at 20 Hz, U_hub = 8 m/s): its hub-point u feeds the
    // turbine's Cq table instead of synthesised wind.
    let bts = format!(
        "{}/tests/fixtures/openfast/TurbSim_FAST.bts",
        env!("CARGO_MANIFEST_DIR")
    );
    let study = shipped("nrel5mw-steady")
        .replace("model = { kind = \"constant\" }", &format!("model = {{ kind = \"file\", path = \"{bts}\", drive = \"wind\", wind_channel = \"u\" }}"))
        .replace("wind_speeds_mps = [8.0, 16.0]", "wind_speeds_mps = [8.0]")
        .replace("duration_s = 12.0", "duration_s = 4.0")
        .replace("transient_s = 4.0", "transient_s = 1.0");
    let path = scenario_file("bts-drive", &study);
    let out = run_study("bts-drive-out", path.to_str().unwrap(), &[]);
    let st = stats(&out);
    let w = st[&("LC0-DT1-ws8-s1".to_string(), "wind_speed_mps".to_string())];
    // The mean of the file's hub-point u over [1 s, 4 s), interpolated linearly as the lanes do:
    // the trapezoid rule over the file's 50 ms samples. The lanes sample it every 50 us, which
    // differs from the exact integral by under 1e-5 of the mean.
    let file = drivelanes::excitation::files::read_series(std::path::Path::new(&bts)).unwrap();
    let u = &file.channel("u").unwrap().values;
    let trapezoid: f64 = (20..80)
        .map(|k| 0.5 * (u[k] + u[k + 1]) * 0.05)
        .sum::<f64>()
        / 3.0;
    assert!(
        (w[0] / trapezoid - 1.0).abs() < 1e-5 && w[1] > 0.05,
        "{w:?} vs {trapezoid}"
    );
    let aero = st[&("LC0-DT1-ws8-s1".to_string(), "aero_torque_nm".to_string())];
    assert!(aero[0] > 1e6, "{aero:?}");
    // Without the wind channel the study is refused.
    let bad = scenario_file(
        "bts-nochannel",
        &study.replace(", wind_channel = \"u\"", ""),
    );
    let o = drivelanes(&[
        "run",
        bad.to_str().unwrap(),
        "--out",
        temp_path("x").to_str().unwrap(),
    ]);
    assert!(
        !o.status.success() && text(&o).contains("wind_channel"),
        "{}",
        text(&o)
    );
}

/// nrel5mw-steady on two main bearings (at 1 m and 3 m from the hub, no shaft mass), driven by
/// `model`, a file wind model, for `duration_s`.
fn on_main_bearings(tag: &str, model: &str, duration_s: f64, series_hz: f64) -> std::path::PathBuf {
    let study = shipped("nrel5mw-steady")
        .replace("model = { kind = \"constant\" }", model)
        .replace("duration_s = 12.0", &format!("duration_s = {duration_s}"))
        .replace("transient_s = 4.0", "transient_s = 0.0")
        .replace(
            "[wind]\nsample_rate_hz = 20.0",
            "[wind]\nsample_rate_hz = 160.0",
        )
        .replace(
            "[series]\nsample_rate_hz = 2000.0",
            &format!("[series]\nsample_rate_hz = {series_hz}"),
        )
        + TWO_MAIN_BEARINGS;
    assert!(study.contains("sample_rate_hz = 160.0") && study.contains(&format!("{series_hz}")));
    scenario_file(tag, &study)
}

/// The rows of a text .out file as numbers, with its channel names and units.
fn out_columns(path: &std::path::Path) -> (Vec<String>, Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let at = lines.iter().position(|l| l.starts_with("Time")).unwrap();
    let names = lines[at].split_whitespace().map(String::from).collect();
    let units = lines[at + 1]
        .split_whitespace()
        .map(|u| u.trim_matches(|c| c == '(' || c == ')').to_string())
        .collect();
    let rows = lines[at + 2..]
        .iter()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    (names, units, rows)
}

#[test]
fn a_real_openfast_files_rotating_shaft_moments_reach_the_main_shaft_in_its_fixed_frame() {
    // OpenFAST's NREL 5 MW certification test #18 (r-test, 0.2 s of it): RotTorq and the
    // strain-gauge moments LSSGagMya, LSSGagMza in kN m, in the frame that turns with the rotor.
    // The test's own reading of the text turns them into the fixed frame by the Azimuth column,
    // y_s = y_a cos(psi) - z_a sin(psi), z_s = y_a sin(psi) + z_a cos(psi), and interpolates at
    // each written step: the run's channels agree to 1e-9 of the largest moment (f64 round-off
    // of two interpolations in a different order). Every step is written, so the comparison
    // needs no block means.
    let fixture = format!(
        "{}/tests/fixtures/openfast/5MW_Land_DLL_WTurb.out",
        env!("CARGO_MANIFEST_DIR")
    );
    let model = format!(
        "model = {{ kind = \"file\", path = \"{fixture}\", rotor_torque_channel = \"RotTorq\", hub_loads = {{ frame = \"rotating\", moment_channels = [\"LSSGagMya\", \"LSSGagMza\"], azimuth_channel = \"Azimuth\", point_m = 1.912 }} }}"
    );
    let study = on_main_bearings("hub-rotating", &model, 0.2, 20000.0);
    let out = run_study(
        "hub-rotating-out",
        study.to_str().unwrap(),
        &["--series", "all", "--set", "matrix.wind_speeds_mps=[11.4]"],
    );
    let (names, units, rows) = out_columns(std::path::Path::new(&fixture));
    let col = |n: &str| names.iter().position(|c| c == n).unwrap();
    for (n, u) in [
        ("RotTorq", "kN-m"),
        ("LSSGagMya", "kN-m"),
        ("LSSGagMza", "kN-m"),
        ("Azimuth", "deg"),
    ] {
        assert_eq!(units[col(n)], u, "{n}");
    }
    // The grid is 0.00625 s (printed to 4 decimals): sample k is at k dt.
    let dt = 0.2125 / 34.0;
    let at = |t: f64, f: &dyn Fn(&[f64]) -> f64| {
        let pos = t / dt;
        let j = (pos.floor() as usize).min(rows.len() - 2);
        let u = pos - j as f64;
        f(&rows[j]) + u * (f(&rows[j + 1]) - f(&rows[j]))
    };
    let (ia, iy, iz, iq) = (
        col("Azimuth"),
        col("LSSGagMya"),
        col("LSSGagMza"),
        col("RotTorq"),
    );
    let ys = move |r: &[f64]| {
        let p = r[ia].to_radians();
        1e3 * (r[iy] * p.cos() - r[iz] * p.sin())
    };
    let zs = move |r: &[f64]| {
        let p = r[ia].to_radians();
        1e3 * (r[iy] * p.sin() + r[iz] * p.cos())
    };
    let torque = move |r: &[f64]| 1e3 * r[iq];
    let series = rows_of_series(&out);
    let mut checked = 0;
    for (channel, want, scale) in [
        ("hub_moment_y_nm", &ys as &dyn Fn(&[f64]) -> f64, 2.0e6),
        ("hub_moment_z_nm", &zs, 2.0e6),
        ("aero_torque_nm", &torque, 5.5e6),
    ] {
        for (t, v) in series
            .iter()
            .filter(|(c, _, _)| c == channel)
            .map(|(_, t, v)| (*t, *v))
        {
            let w = at(t, want);
            assert!(
                (v - w).abs() < 1e-9 * scale,
                "{channel} at {t} s: {v} against {w}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 3 * 4000, "every step of the three channels");
}

/// (channel, t_s, value) of every series row.
fn rows_of_series(out: &std::path::Path) -> Vec<(String, f64, f64)> {
    table_files(out, "series")
        .iter()
        .flat_map(|p| rows(p))
        .map(|r| (s(&r, "channel"), f(&r, "t_s"), f(&r, "value")))
        .collect()
}

#[test]
fn six_hub_load_components_load_the_main_bearings_as_a_beam_on_two_supports() {
    // An OpenFAST text file of constant nonrotating shaft loads (RotThrust, LSShftFys, LSShftFzs
    // in kN; LSSTipMys, LSSTipMzs, RotTorq in kN m). The lanes start in the static equilibrium
    // of the file's first sample and stay there: a rigid shaft on two supports at a1 = 1 m and
    // a2 = 3 m is statically determinate, so its reactions follow from force and moment balance
    // about the hub (x along the shaft, y to the left, z up; the bearings' channels are the
    // springs' loads, minus the support's force on the shaft):
    //   normal:  R1 + R2 = -F_z,  a1 R1 + a2 R2 = M_y;  lateral: R1 + R2 = F_y,
    //   a1 R1 + a2 R2 = M_z;  axial (the locating front bearing): R = -F_x.
    // 1e-9 of the largest load over every step: round-off around an equilibrium solved in f64.
    let (fx, fy, fz, my, mz) = (700.0, 30.0, -1100.0, 2000.0, -500.0);
    let dir = temp_path("hub-six-file");
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = String::from("\nConstant shaft loads written by a test\n\n\n\n\nTime\tRotTorq\tRotThrust\tLSShftFys\tLSShftFzs\tLSSTipMys\tLSSTipMzs\n(s)\t(kN-m)\t(kN)\t(kN)\t(kN)\t(kN-m)\t(kN-m)\n");
    for k in 0..=64 {
        text += &format!(
            "{:10.4}\t{:10.3E}\t{:10.3E}\t{:10.3E}\t{:10.3E}\t{:10.3E}\t{:10.3E}\n",
            k as f64 * 0.00625,
            4000.0,
            fx,
            fy,
            fz,
            my,
            mz
        );
    }
    let file = dir.join("loads.out");
    std::fs::write(&file, text).unwrap();
    let model = format!(
        "model = {{ kind = \"file\", path = \"{}\", rotor_torque_channel = \"RotTorq\", hub_loads = {{ thrust_channel = \"RotThrust\", shear_channels = [\"LSShftFys\", \"LSShftFzs\"], moment_channels = [\"LSSTipMys\", \"LSSTipMzs\"] }} }}",
        file.display()
    );
    let study = on_main_bearings("hub-six", &model, 0.3, 2000.0);
    let out = run_study(
        "hub-six-out",
        study.to_str().unwrap(),
        &["--set", "matrix.wind_speeds_mps=[11.4]"],
    );
    let (a1, a2) = (1.0, 3.0);
    let pair = |sum: f64, moment: f64| {
        let r2 = (moment - a1 * sum) / (a2 - a1);
        (sum - r2, r2)
    };
    let (n1, n2) = pair(-fz * 1e3, my * 1e3);
    let (l1, l2) = pair(fy * 1e3, mz * 1e3);
    let st = stats(&out);
    let id = s(&rows(&out.join("cases/data.parquet"))[0], "case_id");
    let scale = 2.0e6;
    for (channel, want) in [
        ("front_normal_force_n", -n1),
        ("rear_normal_force_n", -n2),
        ("front_lateral_force_n", -l1),
        ("rear_lateral_force_n", -l2),
        ("front_axial_force_n", fx * 1e3),
        ("rotor_thrust_n", fx * 1e3),
        ("hub_force_y_n", fy * 1e3),
        ("hub_force_z_n", fz * 1e3),
        ("hub_moment_y_nm", my * 1e3),
        ("hub_moment_z_nm", mz * 1e3),
    ] {
        let [_, _, min, max] = st[&(id.clone(), channel.to_string())];
        for got in [min, max] {
            assert!(
                (got - want).abs() < 1e-9 * scale,
                "{channel}: {got} against {want}"
            );
        }
    }
}

#[test]
fn a_real_openfast_file_gives_all_six_hub_loads_in_si_units_and_the_fixed_frame() {
    // OpenFAST's certification test #11 (r-test, WindPACT 1.5 MW, a pitch failure; its first
    // 2 s): RotThrust, the rotating-frame shear forces LSShftFya, LSShftFza (kN), the shaft-tip
    // moments LSSTipMya, LSSTipMza and RotTorq (kN m), and RotSpeed (rpm), but no Azimuth
    // column: the azimuth is the speed's integral from ElastoDyn's initial Azimuth (0 deg in the
    // case's ElastoDyn input, AzimB1Up 0 too). The test's own reading of the text integrates
    // the speed by the trapezoidal rule, turns the four components into the fixed frame and
    // interpolates at each written step; the run's six channels agree to 1e-9 of the largest
    // load at every step (f64 round-off of two interpolations in a different order).
    let fixture = format!(
        "{}/tests/fixtures/openfast/WP_VSP_WTurb_PitchFail.out",
        env!("CARGO_MANIFEST_DIR")
    );
    let (names, units, rows) = out_columns(std::path::Path::new(&fixture));
    let col = |n: &str| names.iter().position(|c| c == n).unwrap();
    for (n, u) in [
        ("RotThrust", "kN"),
        ("LSShftFya", "kN"),
        ("LSShftFza", "kN"),
        ("LSSTipMya", "kN-m"),
        ("LSSTipMza", "kN-m"),
        ("RotTorq", "kN-m"),
        ("RotSpeed", "rpm"),
    ] {
        assert_eq!(units[col(n)], u, "{n}");
    }
    // At t = 0 the azimuth is 0 and the rotating frame is the fixed one: the same turbine's
    // certification test #13 (r-test WP_VSP_WTurb, the same wind and initial state) writes the
    // fixed-frame LSShftFys, LSShftFzs, LSSTipMys, LSSTipMzs at t = 0 as 9.542E-02, -2.298E+02,
    // 1.141E+01 and -1.807E+01, the values this file has in its rotating channels.
    let first = &rows[0];
    for (n, fixed) in [
        ("LSShftFya", 9.542e-2),
        ("LSShftFza", -2.298e2),
        ("LSSTipMya", 1.141e1),
        ("LSSTipMza", -1.807e1),
    ] {
        assert_eq!(first[col(n)], fixed, "{n} at t = 0");
    }
    let model = format!(
        "model = {{ kind = \"file\", path = \"{fixture}\", rotor_torque_channel = \"RotTorq\", hub_loads = {{ frame = \"rotating\", thrust_channel = \"RotThrust\", shear_channels = [\"LSShftFya\", \"LSShftFza\"], moment_channels = [\"LSSTipMya\", \"LSSTipMza\"], rotor_speed_channel = \"RotSpeed\", initial_azimuth_deg = 0.0 }} }}"
    );
    let study = on_main_bearings("hub-real-six", &model, 1.0, 20000.0);
    let out = run_study(
        "hub-real-six-out",
        study.to_str().unwrap(),
        &["--series", "all", "--set", "matrix.wind_speeds_mps=[11.4]"],
    );
    let dt = 0.05;
    let (iw, it) = (col("RotSpeed"), col("Time"));
    let mut azimuth = vec![0.0];
    for k in 1..rows.len() {
        let h = rows[k][it] - rows[k - 1][it];
        let rpm = 0.5 * (rows[k][iw] + rows[k - 1][iw]);
        azimuth.push(azimuth[k - 1] + rpm * std::f64::consts::PI / 30.0 * h);
    }
    let at = |t: f64, f: &dyn Fn(usize) -> f64| {
        let pos = t / dt;
        let j = (pos.floor() as usize).min(rows.len() - 2);
        let u = pos - j as f64;
        f(j) + u * (f(j + 1) - f(j))
    };
    let fixed = |y: &'static str, z: &'static str, which: usize| {
        let (iy, iz) = (col(y), col(z));
        let (rows, azimuth) = (&rows, &azimuth);
        move |k: usize| {
            let (sn, cs) = azimuth[k].sin_cos();
            let (ya, za) = (rows[k][iy], rows[k][iz]);
            1e3 * [ya * cs - za * sn, ya * sn + za * cs][which]
        }
    };
    let plain = |n: &str| {
        let i = col(n);
        let rows = &rows;
        move |k: usize| 1e3 * rows[k][i]
    };
    let wanted: Vec<(&str, Box<dyn Fn(usize) -> f64>)> = vec![
        ("rotor_thrust_n", Box::new(plain("RotThrust"))),
        (
            "hub_force_y_n",
            Box::new(fixed("LSShftFya", "LSShftFza", 0)),
        ),
        (
            "hub_force_z_n",
            Box::new(fixed("LSShftFya", "LSShftFza", 1)),
        ),
        (
            "hub_moment_y_nm",
            Box::new(fixed("LSSTipMya", "LSSTipMza", 0)),
        ),
        (
            "hub_moment_z_nm",
            Box::new(fixed("LSSTipMya", "LSSTipMza", 1)),
        ),
        ("aero_torque_nm", Box::new(plain("RotTorq"))),
    ];
    let largest = rows
        .iter()
        .flat_map(|r| {
            [
                "RotThrust",
                "LSShftFya",
                "LSShftFza",
                "LSSTipMya",
                "LSSTipMza",
                "RotTorq",
            ]
            .map(|n| 1e3 * r[col(n)].abs())
        })
        .fold(0.0, f64::max);
    let series = rows_of_series(&out);
    let mut checked = 0;
    for (channel, want) in &wanted {
        for (t, v) in series
            .iter()
            .filter(|(c, _, _)| c == channel)
            .map(|(_, t, v)| (*t, *v))
        {
            let w = at(t, want.as_ref());
            assert!(
                (v - w).abs() < 1e-9 * largest,
                "{channel} at {t} s: {v} against {w}"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 6 * 20000, "every step of the six channels");
    // The rotor turned about 120 deg in the second: the frames' turn was exercised.
    assert!(azimuth[20] > 2.0 && azimuth[20] < 2.3, "{}", azimuth[20]);
}

#[test]
fn the_speeds_integral_stands_in_for_a_missing_azimuth() {
    // Certification test #18's file has both: its RotSpeed integrated from its first Azimuth
    // turns LSSGagMya and LSSGagMza as its Azimuth column does, to the speed's printed digits
    // (1.21E+01 rpm: 4e-4 of it over 0.2 s, about 0.006 deg) and the azimuth's own (0.01 deg):
    // 5e-4 rad of the largest moment covers both.
    let fixture = format!(
        "{}/tests/fixtures/openfast/5MW_Land_DLL_WTurb.out",
        env!("CARGO_MANIFEST_DIR")
    );
    let (names, _, rows) = out_columns(std::path::Path::new(&fixture));
    let col = |n: &str| names.iter().position(|c| c == n).unwrap();
    let first = rows[0][col("Azimuth")];
    let run = |tag: &str, azimuth: &str| {
        let model = format!(
            "model = {{ kind = \"file\", path = \"{fixture}\", rotor_torque_channel = \"RotTorq\", hub_loads = {{ frame = \"rotating\", moment_channels = [\"LSSGagMya\", \"LSSGagMza\"], {azimuth}, point_m = 1.912 }} }}"
        );
        let study = on_main_bearings(tag, &model, 0.2, 20000.0);
        let out = run_study(
            &format!("{tag}-out"),
            study.to_str().unwrap(),
            &["--series", "all", "--set", "matrix.wind_speeds_mps=[11.4]"],
        );
        rows_of_series(&out)
    };
    let by_column = run("hub-azimuth-column", "azimuth_channel = \"Azimuth\"");
    let by_speed = run(
        "hub-azimuth-speed",
        &format!("rotor_speed_channel = \"RotSpeed\", initial_azimuth_deg = {first}"),
    );
    let largest = rows
        .iter()
        .flat_map(|r| [r[col("LSSGagMya")].abs(), r[col("LSSGagMza")].abs()])
        .fold(0.0, f64::max)
        * 1e3;
    let moments = |series: &[(String, f64, f64)]| -> Vec<(f64, f64)> {
        series
            .iter()
            .filter(|(c, _, _)| c.starts_with("hub_moment_"))
            .map(|(_, t, v)| (*t, *v))
            .collect()
    };
    let (a, b) = (moments(&by_column), moments(&by_speed));
    assert_eq!(a.len(), 2 * 4000);
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(&b)
        .map(|((ta, va), (tb, vb))| {
            assert_eq!(ta, tb);
            (va - vb).abs()
        })
        .fold(0.0, f64::max);
    assert!(worst < 5e-4 * largest, "worst {worst} N m of {largest}");
    // And it is not the identity: the rotor turns 14 deg in the 0.2 s.
    assert!(worst > 0.0);
}
