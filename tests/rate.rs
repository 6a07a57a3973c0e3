//! `drivelanes rate` on data from elsewhere, against the reference's test vectors
//! (reference/fatigue_methods.md section 6).

mod common;
use common::*;

fn json(args: &[&str]) -> serde_json::Value {
    let o = drivelanes(args);
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn bearing_duty_cycle_matches_the_reference() {
    // Reference 6.4: P = 10/20/5 kN over 0.5/0.2/0.3 of the revolutions, C = 100 kN, p = 3:
    // P_m = 12.88157 kN and L = 467.8363 million revolutions (7 digits quoted).
    let dir = temp_path("rate-bearing");
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("duty.csv");
    std::fs::write(&f, "load,revolutions\n10000,0.5\n20000,0.2\n5000,0.3\n").unwrap();
    let j = json(&[
        "rate",
        "bearing",
        "--ldd",
        f.to_str().unwrap(),
        "--c-n",
        "100000",
        "--p",
        "3",
        "--json",
    ]);
    assert!(
        (j["equivalent_load"].as_f64().unwrap() / 12881.57 - 1.0).abs() < 1e-6,
        "{j}"
    );
    assert!(
        (j["life_revolutions"].as_f64().unwrap() / 467.8363e6 - 1.0).abs() < 1e-6,
        "{j}"
    );
    // One revolution of this duty against that life: Miner gives exactly 1 / L.
    assert!(
        (j["damage"].as_f64().unwrap() * 467.8363e6 - 1.0).abs() < 1e-6,
        "{j}"
    );
    // The same spectrum given as time and speed: revolutions = t n / 60.
    let g = dir.join("time.csv");
    std::fs::write(
        &g,
        "load,time_s,speed_rpm\n10000,30,1\n20000,12,1\n5000,18,1\n",
    )
    .unwrap();
    let k = json(&[
        "rate",
        "bearing",
        "--ldd",
        g.to_str().unwrap(),
        "--c-n",
        "100000",
        "--p",
        "3",
        "--json",
    ]);
    assert!(
        (k["equivalent_load"].as_f64().unwrap() - j["equivalent_load"].as_f64().unwrap()).abs()
            < 1e-9
    );
}

#[test]
fn shaft_rainflow_of_the_astm_sequence() {
    // ASTM E1049-85 sequence: half-cycle residue, sum n S^3 = 1094 (reference 6.1); over 9 s at
    // f_eq = 1 Hz the DEL is (1094 / 9)^(1/3).
    let dir = temp_path("rate-shaft");
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("astm.csv");
    std::fs::write(
        &f,
        "time_s,torque_nm\n0,-2\n1,1\n2,-3\n3,5\n4,-1\n5,3\n6,-4\n7,4\n8,-2\n",
    )
    .unwrap();
    let j = json(&[
        "rate",
        "shaft",
        "--series",
        f.to_str().unwrap(),
        "--column",
        "torque_nm",
        "-m",
        "3",
        "--json",
    ]);
    let want = (1094.0f64 / 9.0).powf(1.0 / 3.0);
    assert!(
        (j["equivalent_load"].as_f64().unwrap() - want).abs() < 1e-12,
        "{j}"
    );
    let cycles = j["cycles"].as_array().unwrap();
    let total: f64 = cycles.iter().map(|c| c[2].as_f64().unwrap()).sum();
    // Published table: 0.5 + 1.5 + 0.5 + 1 + 0.5 cycles of ranges 3, 4, 6, 8, 9.
    assert_eq!(total, 4.0);
    let o = drivelanes(&[
        "rate",
        "shaft",
        "--series",
        f.to_str().unwrap(),
        "--column",
        "speed",
        "-m",
        "3",
    ]);
    assert!(
        !o.status.success() && text(&o).contains("torque_nm"),
        "{}",
        text(&o)
    );
}

#[test]
fn shaft_del_takes_the_duration_from_every_usual_time_column() {
    // The ASTM sequence at 0.5 s per sample: T = 4.5 s (n samples span n - 1 intervals, so
    // T = (t_last - t_first) n / (n - 1)), DEL = (1094 / 4.5)^(1/3) at f_eq = 1 Hz. A reader
    // that missed the time column would fall back to the sample count (9) and give
    // (1094 / 9)^(1/3), 21 % lower: drivelanes' own `t_s`, and weio's and OpenFAST's
    // `Time [s]` / `Time_[s]`, must all be read as time.
    let dir = temp_path("rate-time");
    std::fs::create_dir_all(&dir).unwrap();
    let values = [-2, 1, -3, 5, -1, 3, -4, 4, -2];
    let want = (1094.0f64 / 4.5).powf(1.0 / 3.0);
    for (i, head) in ["time_s", "t_s", "Time [s]", "Time_[s]", "time (s)", "t"]
        .iter()
        .enumerate()
    {
        let mut csv = format!("{head},torque_nm\n");
        for (k, v) in values.iter().enumerate() {
            csv.push_str(&format!("{},{v}\n", 0.5 * k as f64));
        }
        let f = dir.join(format!("astm{i}.csv"));
        std::fs::write(&f, csv).unwrap();
        let j = json(&[
            "rate",
            "shaft",
            "--series",
            f.to_str().unwrap(),
            "--column",
            "torque_nm",
            "-m",
            "3",
            "--json",
        ]);
        let del = j["equivalent_load"].as_f64().unwrap();
        // 1e-12: one cube root of a ratio of exact values.
        assert!((del - want).abs() < 1e-12, "`{head}`: {del} against {want}");
    }
}

/// From one case of a run: the samples of its HSS torque written as CSV by pandas with each time
/// header users' tools write (pandas' index column kept, as `to_csv()` writes it by default), and
/// the DEL of those samples and of the case's OpenFAST `.out` channel GenTq (parsed here, not by
/// drivelanes), each counted by the `rainflow` package (ASTM E1049-85, residue as half cycles)
/// with n_eq = n dt.
const SAMPLES_AND_COUNTS: &str = r#"
import sys, pandas as pd, pyarrow.parquet as pq, rainflow
run, case, m = sys.argv[1], sys.argv[2], 4.0
def del_of(x, dt):
    return (sum(n * r**m for r, n in rainflow.count_cycles(x)) / (len(x) * dt)) ** (1 / m)
s = pq.read_table(f"{run}/series").to_pandas()
s = s[(s.case_id == case) & (s.channel == "hss_torque_nm")].sort_values("t_s")
t, x = s.t_s.to_numpy(), s.value.to_numpy()
dt = (t[-1] - t[0]) / (len(t) - 1)
print("parquet", del_of(x, dt))
for i, head in enumerate(["t_s", "time_s", "Time [s]", "Time_[s]", "Time (s)", "time", "t"]):
    pd.DataFrame({head: t, "hss_torque (N m)": x}).to_csv(f"{run}/hss{i}.csv")
    print(f"hss{i}.csv", del_of(x, dt))
lines = open(f"{run}/openfast/{case}.out").read().splitlines()
k = next(i for i, l in enumerate(lines) if l.split() and l.split()[0] == "Time")
names = lines[k].split()
rows = [[float(v) for v in l.split()] for l in lines[k + 2:] if l.strip()]
tq = [r[names.index("GenTq")] for r in rows]
tt = [r[0] for r in rows]
print(f"openfast/{case}.out", del_of(tq, (tt[-1] - tt[0]) / (len(tt) - 1)))
"#;

#[test]
fn shaft_del_from_every_reader_equals_an_independent_count() {
    if python_with("pyarrow, pandas, rainflow").is_none() {
        return;
    }
    // Two cases of the steady study, 1 s of record at the series' 2 kHz, the .out export on.
    let run = run_study(
        "rate-readers",
        "nrel5mw-steady",
        &[
            "--series",
            "all",
            "--set",
            "study.duration_s=5",
            "--set",
            "study.transient_s=4",
            "--set",
            "series.openfast=true",
        ],
    );
    let case = "LC0-DT1-ws16-s1";
    let counts = python(SAMPLES_AND_COUNTS, &[run.to_str().unwrap(), case]);
    assert_eq!(counts.lines().count(), 9, "{counts}");
    for line in counts.lines() {
        let (file, want) = line.split_once(' ').unwrap();
        let want: f64 = want.parse().unwrap();
        let (channel, picked) = match file {
            "parquet" => ("hss_torque_nm", Some(case)),
            f if f.ends_with(".out") => ("GenTq", None),
            _ => ("hss_torque", None),
        };
        let path = if file == "parquet" {
            run.join("series/data.parquet")
        } else {
            run.join(file)
        };
        let mut args = vec![
            "rate",
            "shaft",
            "--series",
            path.to_str().unwrap(),
            "--channel",
            channel,
            "-m",
            "4",
            "--json",
        ];
        if let Some(c) = picked {
            args.extend(["--case", c]);
        }
        let got = json(&args)["equivalent_load"].as_f64().unwrap();
        // The same samples through two counters that differ only in the order of summation.
        assert!(
            (got / want - 1.0).abs() < 1e-9,
            "{file}: drivelanes {got} against rainflow {want}"
        );
    }
    // Without --case the run's table names its cases; two time columns are refused by name;
    // a table without one is refused rather than rated over its sample count.
    let o = drivelanes(&[
        "rate",
        "shaft",
        "--series",
        run.join("series/data.parquet").to_str().unwrap(),
        "--channel",
        "hss_torque_nm",
        "-m",
        "4",
    ]);
    assert!(
        o.status.code() == Some(2) && text(&o).contains("--case") && text(&o).contains(case),
        "{}",
        text(&o)
    );
    for (name, csv, want) in [
        ("two.csv", "time,t_s,x\n0,0,1\n1,1,2\n", "`time`, `t_s`"),
        ("none.csv", "sample,x\n0,1\n1,2\n", "no time column"),
    ] {
        let p = run.join(name);
        std::fs::write(&p, csv).unwrap();
        let o = drivelanes(&[
            "rate",
            "shaft",
            "--series",
            p.to_str().unwrap(),
            "--channel",
            "x",
            "-m",
            "4",
        ]);
        assert!(
            o.status.code() == Some(2) && text(&o).contains(want),
            "{name}: {}",
            text(&o)
        );
    }
}

#[test]
fn a_full_rate_export_rates_as_the_run_and_block_means_warn() {
    // DT2 at 16 m/s, 0.5 s of record: its HSS section torque (the coupling side) written at every
    // kernel step and, in a second run, as the study's 2 kHz block means, both as Parquet and as
    // an OpenFAST .out.
    let case = "LC0-DT2-ws16-s1";
    let base = [
        "--series",
        "all",
        "--cases",
        case,
        "--set",
        "matrix.variants=[\"DT2\"]",
        "--set",
        "study.duration_s=4.5",
        "--set",
        "study.transient_s=4",
        "--set",
        "series.openfast=true",
    ];
    let mut full = base.to_vec();
    full.extend(["--set", "series.sample_rate_hz=0"]);
    let every = run_study("rate-full-rate", "nrel5mw-steady", &full);
    let blocks = run_study("rate-block-means", "nrel5mw-steady", &base);
    let run_del = rows(&every.join("damage/data.parquet"))
        .into_iter()
        .find(|r| {
            s(r, "case_id") == case && s(r, "component") == "hss" && s(r, "mode") == "shaft_del"
        })
        .map(|r| f(&r, "equivalent_load"))
        .expect("the run rates the HSS shaft");
    let rate = |run: &std::path::Path, json_out: bool| {
        let series = run.join("series");
        let mut args = vec![
            "rate",
            "shaft",
            "--series",
            series.to_str().unwrap(),
            "--case",
            case,
            "--channel",
            "hss_torque_nm",
            "-m",
            "4",
        ];
        if json_out {
            args.push("--json");
        }
        drivelanes(&args)
    };
    let o = rate(&every, true);
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let del = j["equivalent_load"].as_f64().unwrap();
    // 1e-6: the same samples counted by the same rainflow, once streamed chunk by chunk in the
    // run and once from the file; only the order of the DEL's sums differs.
    assert!(
        (del / run_del - 1.0).abs() < 1e-6,
        "full-rate export {del} against the run's {run_del}"
    );
    assert_eq!(j["unit"], "N m");
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
    // The block means give less, and say so, in text and JSON alike; the text carries the unit.
    for json_out in [false, true] {
        let o = rate(&blocks, json_out);
        let t = text(&o);
        assert!(o.status.success(), "{t}");
        assert!(
            t.contains("warning:") && t.contains("block means of 10 kernel steps"),
            "{t}"
        );
        if !json_out {
            assert!(t.contains(" N m\n"), "{t}");
        }
    }
    let o = drivelanes(&[
        "rate",
        "shaft",
        "--series",
        blocks
            .join(format!("openfast/{case}.out"))
            .to_str()
            .unwrap(),
        "--channel",
        "HSShftTq",
        "-m",
        "4",
    ]);
    let t = text(&o);
    assert!(
        o.status.success() && t.contains("warning:") && t.contains(" kN-m\n"),
        "{t}"
    );
    // Exponents outside (0, inf) are refused with the range, never parsed as a flag or a panic.
    for bad in ["inf", "-4", "0", "nan"] {
        let o = drivelanes(&[
            "rate",
            "shaft",
            "--series",
            blocks.join("series").to_str().unwrap(),
            "--case",
            case,
            "--channel",
            "hss_torque_nm",
            "-m",
            bad,
        ]);
        assert_eq!(o.status.code(), Some(2), "-m {bad}: {}", text(&o));
        assert!(text(&o).contains("above 0"), "-m {bad}: {}", text(&o));
    }
}

#[test]
fn nothing_to_rate_and_impossible_gears_are_refused() {
    let dir = temp_path("rate-refused");
    std::fs::create_dir_all(&dir).unwrap();
    // An LDD with its header only, and one whose bins hold no revolutions: no life, no damage.
    for (name, csv) in [
        ("header.csv", "load,revolutions\n"),
        ("empty.csv", "load,revolutions\n1000,0\n2000,0\n"),
    ] {
        let ldd = dir.join(name);
        std::fs::write(&ldd, csv).unwrap();
        let o = drivelanes(&[
            "rate",
            "bearing",
            "--ldd",
            ldd.to_str().unwrap(),
            "--c-n",
            "1e5",
            "--p",
            "3",
        ]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", text(&o));
        assert!(
            !text(&o).contains("inf") && !text(&o).contains("panicked"),
            "{}",
            text(&o)
        );
    }
    // A 90 deg helix or pressure angle is no gear: refused by key with the range.
    let ldd = dir.join("duty.csv");
    std::fs::write(&ldd, "load,revolutions\n1000,5\n").unwrap();
    for (key, value) in [("helix_angle_deg", "90.0"), ("pressure_angle_deg", "90.0")] {
        let mut gear = String::from(
            "teeth = 24\nmating_teeth = 95\nnormal_module_m = 0.014\nface_width_m = 0.36\n",
        );
        gear.push_str(&format!("{key} = {value}\n"));
        if key == "helix_angle_deg" {
            gear.push_str("pressure_angle_deg = 20.0\n");
        }
        let g = dir.join(format!("{key}.toml"));
        std::fs::write(&g, gear).unwrap();
        let o = drivelanes(&[
            "rate",
            "gear",
            "--ldd",
            ldd.to_str().unwrap(),
            "--gear",
            g.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{key}: {}", text(&o));
        assert!(
            text(&o).contains(&format!("key `{key}`")) && text(&o).contains("below 45 deg"),
            "{key}: {}",
            text(&o)
        );
    }
}
