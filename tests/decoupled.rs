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
