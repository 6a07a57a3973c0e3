//! Guard rails: a case that leaves a physical bound is marked `nonphysical` at the step it does,
//! counted, and ends the run with exit status 3; a start-up connects at the speed it names.
//! The references are the same lanes' own series, written at every step: the step at which a
//! channel first crosses its bound is read off them independently of the kernels' guard test.

mod common;

use common::*;
use drivelanes::pipeline::{prepare_loaded, solve_cases, Prepared};
use drivelanes::reduce::LaneResult;
use drivelanes::scenario;
use drivelanes::solve::Precision;

/// The steady DT1 scenario at 11.4 m/s with a grid loss at 1 s and the pitch all but frozen (a
/// runaway: nothing sheds the rotor's torque), every step written from t = 0.
fn runaway_text() -> String {
    shipped("nrel5mw-steady") + "\n[faults.loss]\nkind = \"disconnection\"\nat_s = 1.0\n"
}

const RUNAWAY_SETS: &[(&str, &str)] = &[
    ("study.duration_s", "20.0"),
    ("study.transient_s", "0.5"),
    ("matrix.wind_speeds_mps", "[11.4]"),
    ("matrix.faults", "[\"loss\"]"),
    ("controller.pitch_max_rate_radps", "1e-6"),
    ("series.sample_rate_hz", "0"),
    ("series.start_s", "0.0"),
    ("series.spectra", "[]"),
];

fn prepare(tag: &str, text: &str, sets: &[(&str, &str)]) -> Prepared {
    let path = scenario_file(tag, text);
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    prepare_loaded(scenario::load(path.to_str(), &sets).unwrap(), None, None).unwrap()
}

/// Per step from the series' first: the values of `channel` (series written at every step).
fn per_step(prep: &Prepared, r: &LaneResult, channel: &str) -> (u64, Vec<f64>) {
    assert_eq!(prep.plan.series_every, 1, "the series holds every step");
    let m = &prep.variants[0].model;
    let c = m.channel_index(channel).unwrap();
    let values = r
        .series
        .chunks(m.channels.len())
        .map(|row| row[c])
        .collect();
    (r.series_first_block.unwrap(), values)
}

#[test]
fn a_runaway_generator_is_marked_at_the_step_it_passes_the_overspeed_bound() {
    let prep = prepare("runaway", &runaway_text(), RUNAWAY_SETS);
    let v = &prep.variants[0];
    let r = &solve_cases(&prep, &v.name, &prep.cases.to_vec(), true, Precision::F64).unwrap()[0];
    assert_eq!(r.diverged_at_step, None);
    let (g, step) = r.nonphysical_at_step().expect("the runaway leaves a bound");
    let guard = v.model.program.guards[g];
    assert!(
        v.model.guards[g]
            .bound
            .starts_with("generator speed above 1.5 x rated"),
        "{}",
        v.model.guards[g].bound
    );
    // The bound is 1.5 x DISCON's PC_RefSpd (122.9096 rad/s), in rpm; 1e-12 relative: one
    // conversion by 30 / pi.
    let bound = 1.5 * 122.9096 * 30.0 / std::f64::consts::PI;
    assert!((guard.hi - bound).abs() < 1e-12 * bound, "{} rpm", guard.hi);
    // Independent: the first step of the written series above the bound. The series value of a
    // step is the channel the guard tests, so the two must name the same step exactly.
    let (first, speed) = per_step(&prep, r, "generator_speed_rpm");
    let crossing = speed
        .iter()
        .position(|&n| n > bound)
        .expect("the series passes the bound");
    assert_eq!(step, first + crossing as u64);
    let t = step as f64 * prep.study.base.study.time_step_s;
    // The rotor runs away from 1 s, on 3.9e7 kg m^2 with about 4 MN m left unbalanced: it
    // needs seconds, not steps, to gain half its speed.
    assert!(t > 3.0 && t < 20.0, "passed the bound at {t} s");
    // No other guard tripped before it: every other channel stayed inside its bounds.
    for (h, gh) in v.model.program.guards.iter().enumerate() {
        if let Some(s) = r.guard_first_step[h] {
            assert!(
                s >= step,
                "guard {h} ({}) at step {s}",
                v.model.guards[h].bound
            );
        }
        let name = &v.model.channels[gh.channel as usize].name;
        let (_, vals) = per_step(&prep, r, name);
        let out = vals.iter().position(|&x| !(x >= gh.lo && x <= gh.hi));
        assert_eq!(
            out.map(|i| first + i as u64),
            r.guard_first_step[h],
            "guard {h} on {name}"
        );
    }
}

#[test]
fn a_nonphysical_case_is_marked_counted_and_ends_the_run_with_status_3() {
    let path = scenario_file("runaway-run", &runaway_text());
    let out = temp_path("runaway-out");
    let mut args = vec![
        "run".to_string(),
        path.to_str().unwrap().to_string(),
        "--out".into(),
        out.to_str().unwrap().into(),
        "-q".into(),
    ];
    for (k, v) in RUNAWAY_SETS {
        args.push("--set".into());
        args.push(format!("{k}={v}"));
    }
    // Two faults: the runaway and a normal case beside it, which stays ok.
    args.push("--set".into());
    args.push("matrix.faults=[\"none\", \"loss\"]".into());
    let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let o = drivelanes(&args);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(text(&o).contains("1 nonphysical"), "{}", text(&o));
    let cases = rows(&out.join("cases/data.parquet"));
    assert_eq!(cases.len(), 2);
    for c in &cases {
        let status = s(c, "status");
        if s(c, "fault") == "loss" {
            assert!(
                status.starts_with("nonphysical at t = ")
                    && status.contains("generator speed above 1.5 x rated"),
                "{status}"
            );
            let t = f(c, "nonphysical_at_s");
            assert!(status.contains(&format!("{t:.6} s")), "{status} vs {t}");
        } else {
            assert_eq!(status, "ok");
            assert!(c["nonphysical_at_s"].to_string().contains("null"));
        }
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["cases"]["nonphysical"], 1, "{m}");
    assert_eq!(m["cases"]["ok"], 1, "{m}");
    // Its loads are in no damage row: no seed of the lifetime counts them.
    let damage = rows(&out.join("damage/data.parquet"));
    let lost = s(
        cases.iter().find(|c| s(c, "fault") == "loss").unwrap(),
        "case_id",
    );
    assert!(damage.iter().all(|d| s(d, "case_id") != lost));
    assert!(!damage.is_empty());
}

#[test]
fn a_start_up_connects_the_generator_when_it_reaches_the_stated_speed() {
    // The shipped start-up, connecting at 800 rpm instead of at 20 s (above DISCON's cut-in of
    // 670 rpm, so that the torque law has a torque to give).
    let text = shipped("start-up").replace("connect_s = 20.0", "connect_speed_rpm = 800.0");
    let prep = prepare(
        "connect-speed",
        &text,
        &[
            ("study.duration_s", "30.0"),
            ("matrix.wind_speeds_mps", "[11.4]"),
            ("series.sample_rate_hz", "0"),
            ("series.spectra", "[]"),
        ],
    );
    let v = &prep.variants[0];
    assert_eq!(v.model.program.header.connect_on_speed, 1);
    let r = &solve_cases(&prep, &v.name, &prep.cases.to_vec(), true, Precision::F64).unwrap()[0];
    let (first, speed) = per_step(&prep, r, "generator_speed_rpm");
    let (_, torque) = per_step(&prep, r, "generator_torque_nm");
    // Independent: the step the speed series first reaches 800 rpm. The connection ramps from
    // 0 at that step, so the torque is zero through it and positive from the next step.
    let reach = speed
        .iter()
        .position(|&n| n >= 800.0)
        .expect("the rotor runs up");
    assert!(reach > 0, "already at speed at t = 0");
    assert!(torque[..=reach].iter().all(|&t| t == 0.0));
    assert!(torque[reach + 1] > 0.0, "{}", torque[reach + 1]);
    let t = (first + reach as u64) as f64 * prep.study.base.study.time_step_s;
    // From 3 rpm at the rotor (291 rpm at the generator) with the full aerodynamic torque and
    // no load, the run-up to 800 rpm takes seconds.
    assert!(t > 1.0 && t < 30.0, "connected at {t} s");
    // Connected, it runs: the generator is held near the torque law's speed, far below the
    // overspeed bound, and the case is ok.
    assert_eq!(r.nonphysical_at_step(), None);
}

#[test]
fn a_start_up_needs_exactly_one_connection_rule() {
    for (edit, says) in [
        ("connect_s = 20.0\nconnect_speed_rpm = 800.0", "both"),
        ("connect_ramp_s = 5.0", "neither"),
    ] {
        let text = shipped("start-up").replace(
            "connect_s = 20.0\nconnect_ramp_s = 5.0",
            &if says == "both" {
                format!("{edit}\nconnect_ramp_s = 5.0")
            } else {
                edit.to_string()
            },
        );
        let path = scenario_file("connect-rule", &text);
        let o = drivelanes(&["check", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", text_of(&o));
        assert!(
            text_of(&o).contains(&format!("gives {says} connect_s")),
            "{}",
            text_of(&o)
        );
    }
}

fn text_of(o: &std::process::Output) -> String {
    text(o)
}
