//! Generator models, grid faults and manoeuvres against closed forms and the reference's
//! published behaviour (reference/excitation_models.md 3.1 and 3.2, paper 002's sequence).

mod common;

use common::*;
use drivelanes::pipeline::{prepare_loaded, solve_cases, Prepared};
use drivelanes::reduce::LaneResult;
use drivelanes::scenario;
use drivelanes::solve::Precision;

/// The steady scenario (constant wind, DT1) with `extra` TOML appended and keys replaced.
fn study(tag: &str, edits: &[(&str, &str)], extra: &str, sets: &[(&str, &str)]) -> Prepared {
    let mut text = shipped("nrel5mw-steady");
    for (a, b) in edits {
        assert!(text.contains(a), "{a}");
        text = text.replace(a, b);
    }
    text.push_str(extra);
    let path = scenario_file(tag, &text);
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let loaded = scenario::load(path.to_str(), &sets).unwrap();
    prepare_loaded(loaded, None, None).unwrap()
}

/// (t, value) of one channel of a series lane.
fn trace(prep: &Prepared, r: &LaneResult, channel: &str) -> Vec<(f64, f64)> {
    let v = &prep.variants[0];
    let nc = v.model.channels.len();
    let c = v.model.channel_index(channel).unwrap();
    let every = prep.plan.series_every as f64;
    let dt = prep.study.base.study.time_step_s;
    let first = r.series_first_block.unwrap() as f64;
    r.series
        .chunks(nc)
        .enumerate()
        .map(|(b, row)| {
            (
                (first + b as f64) * every * dt + 0.5 * (every - 1.0) * dt,
                row[c],
            )
        })
        .collect()
}

fn window(tr: &[(f64, f64)], a: f64, b: f64) -> Vec<f64> {
    tr.iter()
        .filter(|(t, _)| *t >= a && *t < b)
        .map(|(_, v)| *v)
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Amplitude of the `f` Hz component of uniformly sampled values (a DFT at one frequency, the
/// window holding whole periods).
fn amplitude(v: &[f64], f: f64, fs: f64) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    let m = mean(v);
    for (i, x) in v.iter().enumerate() {
        let ph = std::f64::consts::TAU * f * i as f64 / fs;
        re += (x - m) * ph.cos();
        im += (x - m) * ph.sin();
    }
    2.0 * (re * re + im * im).sqrt() / v.len() as f64
}

const DFIG: &[(&str, &str)] = &[(
    "pole_pairs = 3                        # paper 003: surface-mounted PM machine with 6 poles, 54 slots",
    "pole_pairs = 3\nmodel = \"dfig\"",
)];

fn dips() -> (Prepared, Vec<LaneResult>) {
    let prep = study(
        "dfig",
        DFIG,
        "\n[faults.d200]\nkind = \"voltage_dip\"\nstart_s = 5.0\nduration_s = 0.2\nremaining_voltage = 0.9\n\
         [faults.d150]\nkind = \"voltage_dip\"\nstart_s = 5.0\nduration_s = 0.15\nremaining_voltage = 0.9\n\
         [faults.long]\nkind = \"voltage_dip\"\nstart_s = 5.0\nduration_s = 2.0\nremaining_voltage = 0.9\n",
        &[
            ("matrix.wind_speeds_mps", "[8.0]"),
            ("matrix.faults", "[\"none\", \"d200\", \"d150\", \"long\"]"),
            ("study.duration_s", "10.0"),
            ("study.transient_s", "3.0"),
            ("series.sample_rate_hz", "1000.0"),
        ],
    );
    let r = solve_cases(&prep, "DT1", &prep.cases.to_vec(), true, Precision::F64).unwrap();
    (prep, r)
}

#[test]
fn a_dfig_voltage_dip_behaves_as_the_stator_flux_dictates() {
    let (prep, r) = dips();
    let cases = prep.cases.to_vec();
    let ids: Vec<&str> = cases.iter().map(|c| &*c.fault).collect();
    let get = |f: &str| {
        trace(
            &prep,
            &r[ids.iter().position(|x| *x == f).unwrap()],
            "generator_torque_nm",
        )
    };
    let (none, d200, d150, long) = (get("none"), get("d200"), get("d150"), get("long"));
    let fs = 1000.0;
    // Before the dip the torque is steady (constant wind, below rated): under 0.5 % of its mean.
    let pre = window(&d200, 4.0, 5.0);
    let t0 = mean(&pre);
    let sd = (pre.iter().map(|x| (x - t0).powi(2)).sum::<f64>() / pre.len() as f64).sqrt();
    assert!(sd < 5e-3 * t0, "pre-dip std {sd} of {t0}");
    // During it the mean falls with the voltage (ideal current control: torque ~ stator flux ~
    // voltage): 0.9 of the pre-dip mean, to 2 % (the speed and the demand drift a little).
    let during = mean(&window(&d200, 5.0, 5.2));
    assert!(
        (during / t0 - 0.9).abs() < 0.02,
        "mean during the dip {during} vs {t0}"
    );
    // It oscillates at the grid frequency: the spectrum over the first second of the long dip
    // peaks in the 50 Hz bin (1 Hz resolution).
    let first_second = window(&long, 5.0, 6.0);
    let peak = (1..=200)
        .map(|f| (f, amplitude(&first_second, f as f64, fs)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert_eq!(peak.0, 50, "spectrum peak at {} Hz", peak.0);
    // ... of about the dip depth times the torque (reference: +-10 % of rated).
    assert!(
        peak.1 > 0.05 * t0 && peak.1 < 0.2 * t0,
        "50 Hz amplitude {}",
        peak.1
    );
    // It decays with the stator time constant L_s / R_s = (87 uH + 2.5 mH) / 2.6 mOhm = 0.995 s
    // (scaling to 5 MW keeps the ratio): amplitudes over 0.2 s (ten cycles) 0.8 s apart; 5 %
    // covers the slow drift of the mean and the rotor-current references under it.
    let a1 = amplitude(&window(&long, 5.1, 5.3), 50.0, fs);
    let a2 = amplitude(&window(&long, 5.9, 6.1), 50.0, fs);
    let tau = 0.8 / (a1 / a2).ln();
    let want = (87e-6 + 2.5e-3) / 2.6e-3;
    assert!(
        (tau / want - 1.0).abs() < 0.05,
        "decay {tau} s, L_s/R_s {want} s"
    );
    // After recovery it returns to its pre-fault value: the last second within 1 % of the
    // undisturbed case's.
    let (late, late_none) = (
        mean(&window(&d200, 9.0, 10.0)),
        mean(&window(&none, 9.0, 10.0)),
    );
    assert!(
        (late / late_none - 1.0).abs() < 0.01,
        "{late} vs {late_none}"
    );
    // At 50 Hz a 200 ms dip (ten cycles) lets the recovery's natural flux cancel the dip's; a
    // 150 ms one (7.5 cycles) adds them: the reference's check gives a tenfold difference
    // (+-0.24 against +-2.4 kN m); at least three times larger here.
    let rec200 = amplitude(&window(&d200, 5.25, 5.45), 50.0, fs);
    let rec150 = amplitude(&window(&d150, 5.2, 5.4), 50.0, fs);
    assert!(
        rec150 > 3.0 * rec200,
        "recovery transient 150 ms {rec150} vs 200 ms {rec200}"
    );
}

#[test]
fn the_induction_generators_steady_torque_is_its_slip_law() {
    // A 1 % rated slip at rated torque: sync 1154.4 rpm, slope 43 093 N m / 1.2 rad/s.
    let prep = study(
        "induction",
        &[(
            "pole_pairs = 3                        # paper 003: surface-mounted PM machine with 6 poles, 54 slots",
            "pole_pairs = 3\nmodel = \"induction\"\ninduction = { slip_slope_nms_per_rad = 35800.0, sync_speed_rpm = 1154.4, pull_out_torque_nm = 86000.0 }",
        )],
        "",
        &[
            ("matrix.wind_speeds_mps", "[8.0]"),
            ("study.duration_s", "25.0"),
            ("study.transient_s", "20.0"),
        ],
    );
    let r = solve_cases(&prep, "DT1", &prep.cases.to_vec(), false, Precision::F64).unwrap();
    let v = &prep.variants[0];
    let stat = |c: &str| r[0].stats[v.model.channel_index(c).unwrap()];
    let torque = stat("generator_torque_nm").mean;
    let speed = stat("generator_speed_rpm").mean * std::f64::consts::PI / 30.0;
    let law = 35800.0 * (speed - 1154.4 * std::f64::consts::PI / 30.0);
    // Generating, and on the law at the operating speed: the law is linear, so its value at the
    // mean speed is the mean torque; 1e-3 leaves the settling still in the record.
    assert!(torque > 1e4, "{torque}");
    assert!(
        (torque / law - 1.0).abs() < 1e-3,
        "torque {torque} vs slip law {law}"
    );
}

#[test]
fn an_emergency_stop_brings_the_rotor_to_rest_with_the_brake_within_its_rating() {
    let loaded = scenario::load(
        Some("emergency-stop"),
        &[
            ("matrix.variants".into(), "[\"DT1\"]".into()),
            ("matrix.wind_speeds_mps".into(), "[16.0]".into()),
            ("series.start_s".into(), "19.0".into()),
            ("series.sample_rate_hz".into(), "100.0".into()),
        ],
    )
    .unwrap();
    let prep = prepare_loaded(loaded, None, None).unwrap();
    let r = solve_cases(&prep, "DT1", &prep.cases.to_vec(), true, Precision::F64).unwrap();
    let v = &prep.variants[0];
    let (none, stop) = (&r[0], &r[1]);
    assert_eq!(&*prep.cases.get(1).fault, "estop");
    let rotor = trace(&prep, stop, "rotor_speed_rpm");
    let running = mean(&window(&trace(&prep, none, "rotor_speed_rpm"), 38.0, 40.0));
    let end = mean(&window(&rotor, 38.0, 40.0));
    // At rest: under 1 % of the running speed 18 s after the stop (the brake lets go at 1 rad/s
    // of generator speed, 0.1 rpm of rotor, and the feathered blades hold it there).
    assert!(
        end.abs() < 0.01 * running,
        "rotor at {end} rpm, running at {running}"
    );
    // The brake engaged fully and never above its rating (90 kN m).
    let brake = stop.stats[v.model.channel_index("brake_torque_nm").unwrap()];
    assert!(
        brake.max <= 90e3 * (1.0 + 1e-12) && brake.max > 0.9 * 90e3,
        "{brake:?}"
    );
    assert_eq!(
        none.stats[v.model.channel_index("brake_torque_nm").unwrap()].max,
        0.0
    );
    // The generator torque is zero from the disconnection on.
    let gen = trace(&prep, stop, "generator_torque_nm");
    assert!(window(&gen, 20.01, 40.0).iter().all(|t| *t == 0.0));
    // Counter-flank contacts appear after the disconnection and are counted.
    let dt = prep.study.base.study.time_step_s;
    let events: u64 = stop.contact_events.iter().sum();
    assert!(
        events > 0,
        "no counter-flank contact: {:?}",
        stop.contact_events
    );
    for (m, first) in stop.contact_first_step.iter().enumerate() {
        if let Some(s) = first {
            assert!(
                *s as f64 * dt >= 20.0,
                "mesh {m} touched its counter flank at {} s",
                *s as f64 * dt
            );
        }
    }
    assert_eq!(
        none.contact_events.iter().sum::<u64>(),
        0,
        "normal production has none"
    );
}

#[test]
fn the_generator_follows_the_files_speed_through_the_pid() {
    // Paper 003's decoupled method: the OpenFAST run's rotor torque drives the rotor and a PID
    // on the generator speed makes it follow the run's GenSpeed.
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/openfast-decoupled.toml");
    let loaded = scenario::load(
        path.to_str(),
        &[
            (
                "wind.model.generator_speed_channel".into(),
                "\"GenSpeed\"".into(),
            ),
            ("series.sample_rate_hz".into(), "100.0".into()),
        ],
    )
    .unwrap();
    let prep = prepare_loaded(loaded, Some("design=LC0,variant=DT1"), None).unwrap();
    let r = solve_cases(&prep, "DT1", &prep.cases.to_vec(), true, Precision::F64).unwrap();
    let file = drivelanes::excitation::files::read_series(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios/data/nrel5mw-coupled-ws12.out"),
    )
    .unwrap();
    let speed = file.channel("GenSpeed").unwrap();
    let torque = file.channel("GenTq").unwrap();
    let at = |values: &[f64], t: f64| {
        let pos = ((t - file.time_s[0]) / file.dt_s()).clamp(0.0, (values.len() - 1) as f64);
        let j = (pos.floor() as usize).min(values.len() - 2);
        values[j] + (pos - j as f64) * (values[j + 1] - values[j])
    };
    let ours = trace(&prep, &r[0], "generator_speed_rpm");
    let (mut err2, mut n, mut tq_file) = (0.0, 0.0, 0.0);
    for (t, w) in &ours {
        err2 += (w - at(&speed.values, *t)).powi(2);
        tq_file += at(&torque.values, *t) * 1e3;
        n += 1.0;
    }
    let rms = (err2 / n).sqrt();
    let mean_speed = mean(&ours.iter().map(|x| x.1).collect::<Vec<_>>());
    // The speed follows to 0.2 % rms over 25 s of turbulent operation (seen: 0.62 rpm, 0.05 %;
    // the loop's 0.5 Hz bandwidth lags the file's faster wiggles).
    assert!(
        rms < 2e-3 * mean_speed,
        "rms speed error {rms} rpm at {mean_speed} rpm"
    );
    // And the torque it takes is the coupled run's, to 1 % in the mean (seen: 0.04 %): the
    // file's gearbox (ratio 97, ElastoDyn's inertias) is not quite this model's (96.354).
    let ours_torque = r[0].stats[prep.variants[0]
        .model
        .channel_index("generator_torque_nm")
        .unwrap()]
    .mean;
    let theirs = tq_file / n;
    assert!(
        (ours_torque / theirs - 1.0).abs() < 0.01,
        "{ours_torque} vs {theirs}"
    );
}

#[test]
fn a_dips_duration_is_drawn_per_wind_realisation_and_shared_by_designs() {
    use drivelanes::pipeline::lane_setup;
    let loaded = scenario::load(
        Some("grid-dip"),
        &[
            (
                "designs.LC1".into(),
                "{ ripple = [{ order = 6, amplitude_nm = 100.0 }] }".into(),
            ),
            ("matrix.designs".into(), "[\"LC0\", \"LC1\"]".into()),
        ],
    )
    .unwrap();
    let prep = prepare_loaded(loaded, Some("fault=dip90,wind=11.4,variant=DT1"), None).unwrap();
    let v = &prep.variants[0];
    let dt = prep.study.base.study.time_step_s;
    let mut by_seed: std::collections::BTreeMap<u64, Vec<f64>> = Default::default();
    for c in prep.cases.iter() {
        let s = lane_setup(&prep, v, &c).unwrap();
        assert_eq!(s.input.dip_start_step as f64 * dt, 5.0);
        let d = (s.input.dip_end_step - s.input.dip_start_step) as f64 * dt;
        // Within the study's 200 ms +- 50 ms.
        assert!((0.15 - 1e-9..=0.25 + 1e-9).contains(&d), "{d}");
        assert_eq!(s.input.dip_voltage, 0.9);
        by_seed.entry(c.seed).or_default().push(d);
    }
    // Both designs of a seed see the same dip; the three seeds see three durations.
    let firsts: Vec<f64> = by_seed.values().map(|d| d[0]).collect();
    for d in by_seed.values() {
        assert_eq!(d.len(), 2);
        assert_eq!(d[0], d[1]);
    }
    assert!(
        firsts[0] != firsts[1] && firsts[1] != firsts[2],
        "{firsts:?}"
    );
}
