//! End-to-end runs of the binary: the default study and its finding, the files and their
//! columns, determinism, precision parity and divergence handling.

mod common;
use common::*;

#[test]
fn default_study_runs_and_reproduces_the_ripple_finding() {
    let out = temp_path("default");
    let o = drivelanes(&["run", "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("HSS mesh force") && t.contains("LC1") && t.contains("DT2"),
        "{t}"
    );
    for f in [
        "cases/data.parquet",
        "channel_stats/data.parquet",
        "ldd/data.parquet",
        "_manifest.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let cases = rows(&out.join("cases/data.parquet"));
    assert_eq!(cases.len(), 216);
    assert!(cases.iter().all(|r| s(r, "status") == "ok"));
    let st = stats(&out);
    let std = |d: &str, v: &str, ws: &str, seed: u32| {
        st[&(
            format!("{d}-{v}-ws{ws}-s{seed}"),
            "hss_mesh_force_n".to_string(),
        )][1]
    };
    for ws in ["8", "11.4", "16"] {
        // Every seed, each with its own draws of the study's uncertain values.
        for seed in 1..=12 {
            let (d1, d2) = (
                (
                    std("LC0", "DT1", ws, seed),
                    std("LC1", "DT1", ws, seed),
                    std("LC2", "DT1", ws, seed),
                ),
                (std("LC0", "DT2", ws, seed), std("LC1", "DT2", ws, seed)),
            );
            // Paper 003 table 8: on DT1 the ripple raises the HSS mesh-force std, LC1 (10.72 %
            // ripple) far more than LC2 (1.98 %); the same wind and seed makes this a paired test.
            assert!(
                d1.1 > d1.2 && d1.2 > d1.0,
                "ws {ws} seed {seed}: DT1 std LC0 {} LC1 {} LC2 {}",
                d1.0,
                d1.1,
                d1.2
            );
            // On DT2 the generator inertia behind the coupling absorbs it: LC1's increase is under
            // a tenth of DT1's (paper 003: 52 % against 0.014 %).
            let (inc1, inc2) = (d1.1 / d1.0 - 1.0, d2.1 / d2.0 - 1.0);
            assert!(
                inc2.abs() < 0.1 * inc1,
                "ws {ws} seed {seed}: DT1 +{inc1:.4}, DT2 +{inc2:.4}"
            );
        }
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_manifest.json")).unwrap())
            .unwrap();
    assert_eq!(manifest["cases"]["ok"], 216);
    // The verdict has a paired interval for the HSS pinion root of DT1 LC1.
    assert!(
        t.lines()
            .any(|l| l.starts_with("DT1     LC1     HSS pinion root") && l.contains("]")),
        "{t}"
    );
    assert_eq!(manifest["scenario_sha256"].as_str().unwrap().len(), 64);
    assert_eq!(manifest["backend"], "cpu");
}

#[test]
fn tables_have_the_documented_columns() {
    let out = run_study(
        "columns",
        "nrel5mw-steady",
        &[
            "--series",
            "all",
            "--set",
            "study.duration_s=5",
            "--set",
            "study.transient_s=4",
        ],
    );
    // The files against the one declaration each table has (output::tables), and the
    // declaration against the column list docs/outputs.md gives its readers.
    use drivelanes::output::tables;
    let documented = documented_columns();
    // This run writes the first four; the others come from lifetime events, `fleet`, series.
    let written = ["cases", "channel_stats", "ldd", "series"];
    for (table, declared) in [
        ("cases", tables::CASES),
        ("channel_stats", tables::CHANNEL_STATS),
        ("ldd", tables::LDD),
        ("series", tables::SERIES),
        ("damage", tables::DAMAGE),
        ("contacts", tables::CONTACTS),
        ("lifetime", tables::LIFETIME),
        ("lifetime_seeds", tables::LIFETIME_SEEDS),
        ("lifetime_classes", tables::LIFETIME_CLASSES),
        ("lifetime_class_seeds", tables::LIFETIME_CLASS_SEEDS),
        ("draws", tables::DRAWS),
        ("sensitivity", tables::SENSITIVITY),
        ("fleet", tables::FLEET),
        ("spectra", tables::SPECTRA),
        ("vibration", tables::VIBRATION),
    ] {
        let declared: Vec<String> = declared.iter().map(|c| c.0.to_string()).collect();
        if written.contains(&table) {
            assert_eq!(
                columns(&out.join(format!("{table}/data.parquet"))),
                declared,
                "{table}: written against declared"
            );
        }
        assert_eq!(
            documented.get(table),
            Some(&declared),
            "{table}: docs/outputs.md against the declaration"
        );
    }
    let channels: Vec<String> = rows(&out.join("channel_stats/data.parquet"))
        .iter()
        .map(|r| s(r, "channel"))
        .collect();
    for ch in [
        "wind_speed_mps",
        "rotor_speed_rpm",
        "generator_speed_rpm",
        "aero_torque_nm",
        "lss_torque_nm",
        "generator_torque_nm",
        "hss_mesh_force_n",
    ] {
        assert!(channels.iter().any(|c| c == ch), "channel {ch} missing");
    }
    // Every LDD counts the whole statistics window: 1 s of time per component and case.
    let ldd = rows(&out.join("ldd/data.parquet"));
    let mut per: std::collections::BTreeMap<(String, String), f64> = Default::default();
    for r in &ldd {
        *per.entry((s(r, "case_id"), s(r, "component"))).or_default() += f(r, "time_s");
    }
    for (k, t) in per {
        // Steps of 5e-5 s summed in f64: exact to 1e-9 s.
        assert!((t - 1.0).abs() < 1e-9, "{k:?}: {t} s");
    }
    // The series at 2 kHz covers [4 s, 5 s): 2000 samples per channel and case.
    let series = rows(&out.join("series/data.parquet"));
    let n = series
        .iter()
        .filter(|r| s(r, "channel") == "hss_mesh_force_n" && s(r, "case_id") == "LC0-DT1-ws8-s1")
        .count();
    assert_eq!(n, 2000);
}

#[test]
fn pyarrow_pandas_polars_and_duckdb_read_every_table_in_one_call() {
    if python_with("pyarrow, pandas, polars, duckdb").is_none() {
        return;
    }
    let args: &[&str] = &[
        "--series",
        "all",
        "--set",
        "study.duration_s=5",
        "--set",
        "study.transient_s=4",
    ];
    let whole = run_study("pyarrow", "nrel5mw-steady", args);
    // The same two cases as two shards, aggregated: each table a hive-partitioned dataset.
    let sharded = temp_path("pyarrow-sharded");
    for i in ["1/2", "2/2"] {
        let mut a = vec![
            "run",
            "nrel5mw-steady",
            "--out",
            sharded.to_str().unwrap(),
            "-q",
        ];
        a.extend_from_slice(&["--shard", i]);
        a.extend_from_slice(args);
        let o = drivelanes(&a);
        assert!(o.status.success(), "{}", text(&o));
    }
    let o = drivelanes(&["aggregate", sharded.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let script = r#"
import sys, pyarrow as pa, pyarrow.dataset as ds, pyarrow.parquet as pq, pandas as pd, polars, duckdb
d, sharded = sys.argv[1], sys.argv[2] == "sharded"
want = {
 "cases": ["case_id","design","variant","wind_speed_mps","turbulence_intensity","seed","fault","wind_bin_probability","wind_bin_width_mps","turbulence_probability","duration_s","status","diverged_at_s","nonphysical_at_s","backend","precision","wall_s"],
 "channel_stats": ["case_id","channel","unit","mean","std","min","max"],
 "ldd": ["case_id","component","quantity","unit","bin_lo","bin_hi","time_s","revolutions","shaft"],
 "series": ["case_id","channel","unit","t_s","value"],
 "damage": ["case_id","component","mode","exponent","equivalent_load","unit","cycles","damage","equivalent_cycles","damage_beyond_curve"],
 "lifetime": ["design","variant","component","mode","exponent","unit","damage","damage_ci_low","damage_ci_high","damage_validated_share","equivalent_load","equivalent_load_ci_low","equivalent_load_ci_high","seeds","load_change_pct","load_change_ci_low_pct","load_change_ci_high_pct","load_change_distinguishable","precision_noise_pct","load_change_resolved","damage_change_pct","damage_change_ci_low_pct","damage_change_ci_high_pct","note"],
 "lifetime_seeds": ["design","variant","component","mode","unit","seed","damage","damage_beyond_curve","equivalent_load"],
 "contacts": ["case_id","component","events","time_s","first_t_s"],
}
aggregated = ("lifetime", "lifetime_seeds")
for name, cols in want.items():
    # One call per table, whatever the shards: the table's folder is the dataset.
    path = f"{d}/{name}"
    t = ds.dataset(path, partitioning="hive").to_table()
    parts = sharded and name not in aggregated
    assert t.column_names == cols + (["part"] if parts else []), (name, t.column_names)
    assert t.num_rows > 0, name
    if parts:
        assert sorted(set(t.column("part").to_pylist())) == [1, 2], name
    first = ds.dataset(path, partitioning="hive").files[0]
    meta = pq.read_metadata(first).metadata
    assert meta[b"drivelanes.study"] == b"nrel5mw-steady", meta
    # The stored Arrow schema: text as dictionaries (pandas categoricals), every float with its
    # unit, or the column that holds each row's unit, in its field metadata.
    for field in t.schema:
        if pa.types.is_string(field.type) or pa.types.is_large_string(field.type):
            raise AssertionError((name, field.name, "text that is not a dictionary"))
        if pa.types.is_floating(field.type):
            m = field.metadata or {}
            assert b"unit" in m or m.get(b"unit_column", b"").decode() in cols, (name, field)
    df = pd.read_parquet(path)
    assert len(df) == t.num_rows, name
    assert all(str(df[c].dtype) == "category" for c in cols if pa.types.is_dictionary(t.schema.field(c).type)), (name, df.dtypes)
    assert polars.read_parquet(path).shape == (t.num_rows, t.num_columns), name
    assert polars.scan_parquet(path).collect().height == t.num_rows, name
    n = duckdb.sql(f"select count(*) from read_parquet('{path}/**/*.parquet', hive_partitioning = true)").fetchall()
    assert n == [(t.num_rows,)], (name, n)
units = ds.dataset(f"{d}/cases", partitioning="hive").schema.field("wind_speed_mps").metadata
assert units == {b"unit": b"m/s"}, units
s = pd.read_parquet(f"{d}/series")
assert set(s[s.channel == "hss_mesh_force_n"].unit) == {"N"}, s
c = pq.read_table(f"{d}/cases").to_pylist()
assert [r["status"] for r in c] == ["ok", "ok"], c
life = pq.read_table(f"{d}/lifetime").to_pylist()
assert {r["mode"] for r in life} == {"gear_root", "gear_flank", "bearing", "shaft_del"}, life
assert all(r["damage_ci_low"] is None and r["equivalent_load_ci_low"] is None for r in life), "one seed: no interval"
assert all("no interval: 1 seed" in r["note"] for r in life), life
print("pyarrow ok")
"#;
    for (dir, kind) in [(&whole, "whole"), (&sharded, "sharded")] {
        let o = std::process::Command::new("python3")
            .args(["-c", script, dir.to_str().unwrap(), kind])
            .output()
            .unwrap();
        assert!(
            o.status.success() && text(&o).contains("pyarrow ok"),
            "{kind}: {}",
            text(&o)
        );
    }
}

fn subset(out: &std::path::Path, extra: &[&str]) {
    let mut args = vec![
        "run",
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--cases",
        "wind_speed_mps=11.4",
        "--series",
        "design=LC1",
        "--set",
        "study.duration_s=3",
        "--set",
        "study.transient_s=1",
    ];
    args.extend_from_slice(extra);
    let o = drivelanes(&args);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn results_are_bit_identical_across_runs_threads_and_batch_sizes() {
    let runs: Vec<std::path::PathBuf> = vec![
        temp_path("det-a"),
        temp_path("det-b"),
        temp_path("det-c"),
        temp_path("det-d"),
    ];
    subset(&runs[0], &["--threads", "1"]);
    subset(&runs[1], &["--threads", "1"]);
    subset(&runs[2], &["--threads", "2"]);
    subset(&runs[3], &["--threads", "2", "--set", "run.batch_lanes=5"]);
    for f in [
        "channel_stats/data.parquet",
        "ldd/data.parquet",
        "series/data.parquet",
    ] {
        // Same row groups: the files are byte for byte the same.
        let a = std::fs::read(runs[0].join(f)).unwrap();
        for r in &runs[1..3] {
            assert!(
                std::fs::read(r.join(f)).unwrap() == a,
                "{f} differs between {} and {}",
                runs[0].display(),
                r.display()
            );
        }
        // Another batch size groups the rows differently: every value is still the same bits.
        let (x, y) = (rows(&runs[0].join(f)), rows(&runs[3].join(f)));
        assert_eq!(x.len(), y.len());
        for (p, q) in x.iter().zip(&y) {
            for (k, v) in p {
                match (v, &q[k]) {
                    (parquet::record::Field::Double(a), parquet::record::Field::Double(b)) => {
                        assert_eq!(a.to_bits(), b.to_bits(), "{f} {k}")
                    }
                    (a, b) => assert_eq!(a, b, "{f} {k}"),
                }
            }
        }
    }
}

#[test]
fn f32_and_f64_agree_on_every_statistic() {
    let (a, b) = (temp_path("f64"), temp_path("f32"));
    subset(&a, &["--precision", "f64"]);
    subset(&b, &["--precision", "f32"]);
    let (sa, sb) = (stats(&a), stats(&b));
    assert_eq!(sa.len(), sb.len());
    for (key, x) in &sa {
        let y = sb[key];
        // Scale: the channel's mean, or its std where the mean is near zero. Means and standard
        // deviations: f32 carries 7 digits, and the kernel integrates deviations and re-bases the
        // rotor speed in f64 every chunk, so they agree to 1e-5 typically; the pitch, a small
        // angle switching on and off the 0 limit at rated wind, is the worst at 5e-5, hence 2e-4.
        // Extremes are single samples of a 466 Hz mesh oscillation whose f32 phase drifts by
        // ~1e-3 cycle, which moves a peak by up to 1e-3 of the load, hence 3e-3.
        let scale = x[0].abs().max(x[1]).max(1e-12);
        for (i, tol) in [(0, 2e-4), (1, 2e-4), (2, 3e-3), (3, 3e-3)] {
            assert!(
                (x[i] - y[i]).abs() <= tol * scale,
                "{key:?} stat {i}: f64 {} vs f32 {} (scale {scale})",
                x[i],
                y[i]
            );
        }
    }
}

#[test]
fn a_diverging_lane_is_marked_and_leaves_the_others_untouched() {
    // A design whose ripple is absurd (1e30 N m) overflows within a few steps.
    let text_ok = shipped("nrel5mw-steady")
        .replace("designs = [\"LC0\"]", "designs = [\"LC0\", \"HUGE\"]")
        + "\n[designs.HUGE]\nripple = [{ order = 6, amplitude_nm = 1e30 }]\n";
    let path = scenario_file("diverge", &text_ok);
    let out = temp_path("diverge-out");
    let o = drivelanes(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--set",
        "study.duration_s=5",
        "--set",
        "study.transient_s=4",
    ]);
    // The run finishes and writes every table, but says with its status that cases diverged.
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(text(&o).contains("2 diverged"), "{}", text(&o));
    let cases = rows(&out.join("cases/data.parquet"));
    let huge: Vec<_> = cases.iter().filter(|r| s(r, "design") == "HUGE").collect();
    assert_eq!(huge.len(), 2);
    for r in huge {
        assert!(
            s(r, "status").starts_with("diverged at t = "),
            "{}",
            s(r, "status")
        );
        let t = f(r, "diverged_at_s");
        assert!((0.0..0.01).contains(&t), "diverged at {t} s");
    }
    // The LC0 lanes ran in the same block as the diverging ones: their numbers are those of a
    // run without them, bit for bit.
    let alone = run_study(
        "diverge-alone",
        "nrel5mw-steady",
        &[
            "--set",
            "study.duration_s=5",
            "--set",
            "study.transient_s=4",
        ],
    );
    let (a, b) = (stats(&out), stats(&alone));
    assert!(!b.is_empty());
    for (k, v) in &b {
        assert_eq!(a[k], *v, "{k:?}");
    }
    assert!(
        a.keys().all(|(id, _)| !id.starts_with("HUGE")),
        "no statistics for diverged cases"
    );
}

#[test]
fn a_write_failure_keeps_the_batches_already_written() {
    // A file where the OpenFAST folder should go makes the first OpenFAST series write fail.
    let out = temp_path("write-fail");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("openfast"), "in the way").unwrap();
    let o = drivelanes(&[
        "run",
        "nrel5mw-steady",
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--overwrite",
        "--series",
        "all",
        "--set",
        "study.duration_s=5",
        "--set",
        "study.transient_s=4",
        "--set",
        "series.openfast=true",
        "--set",
        "run.batch_lanes=1",
    ]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("openfast"), "{}", text(&o));
    // The batch that was computed is in the tables, closed and readable; the manifest says so.
    let cases = rows(&out.join("cases/data.parquet"));
    assert_eq!(cases.len(), 1);
    assert_eq!(s(&cases[0], "status"), "ok");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_manifest.json")).unwrap())
            .unwrap();
    assert!(
        m["status"]
            .as_str()
            .unwrap()
            .starts_with("stopped after 1 of 2 cases"),
        "{m}"
    );
    assert!(!out.join("cases/.data.parquet.partial").exists());
}

#[test]
fn a_run_off_a_terminal_logs_progress_lines() {
    // The test's stderr is a pipe, as under a batch system: no bar, progress lines instead. At
    // --progress-every 0 every update prints, so the lines reach both cases and all lane-steps.
    let out = temp_path("progress");
    let o = drivelanes(&[
        "run",
        "nrel5mw-steady",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "study.duration_s=5",
        "--set",
        "study.transient_s=4",
        "--progress-every",
        "0",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("progress: "))
        .collect();
    assert!(lines.len() >= 2, "{err}");
    assert!(lines.iter().any(|l| l.contains("2/2 cases")), "{err}");
    assert!(
        lines.iter().any(|l| l.contains(" 100.0 % of lane-steps")),
        "{err}"
    );
    assert!(
        lines
            .iter()
            .all(|l| l.contains("lane-steps/s") && l.contains("eta ")),
        "{err}"
    );
    // Lines come on a clock, not only when a chunk ends: one chunk per case, 0.2 s apart, and a
    // line before any step is solved says so (no time left to tell yet).
    let out = temp_path("progress-clock");
    let o = drivelanes(&[
        "run",
        "nrel5mw-steady",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "study.duration_s=30",
        "--set",
        "study.transient_s=29",
        "--set",
        "run.chunk_steps=600000",
        "--progress-every",
        "0.2",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.lines().any(
            |l| l.starts_with("progress: 0/2 cases, 0.0 % of lane-steps") && l.ends_with("eta -")
        ),
        "{err}"
    );
    // --quiet silences them; the default interval (10 s) prints none in a run this short.
    for flags in [&["--quiet", "--progress-every", "0"][..], &[][..]] {
        let out = temp_path("progress-quiet");
        let mut args = vec![
            "run",
            "nrel5mw-steady",
            "--out",
            out.to_str().unwrap(),
            "--set",
            "study.duration_s=5",
            "--set",
            "study.transient_s=4",
        ];
        args.extend_from_slice(flags);
        let o = drivelanes(&args);
        assert!(o.status.success(), "{}", text(&o));
        assert!(
            !String::from_utf8_lossy(&o.stderr).contains("progress: "),
            "{flags:?}"
        );
    }
}

#[test]
fn the_summary_says_when_the_baseline_is_not_in_the_run() {
    // Only LC1 of the ripple study: no LC0 case to compare with, so no change is shown (it was
    // printed as NaN%).
    let out = temp_path("no-baseline");
    let o = drivelanes(&[
        "run",
        "nrel5mw-ripple",
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--cases",
        "design=LC1,variant=DT1,wind_speed_mps=16,seed=1",
        "--set",
        "study.duration_s=1.5",
        "--set",
        "study.transient_s=0.5",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(!t.contains("NaN"), "{t}");
    assert!(t.contains("-: the run has no LC0 case"), "{t}");
}

/// A study at the case limit (10^8 cases) is checked, and a few of its cases run, from the cases'
/// indices alone: listing the matrix first took 6.4 GB in `check` and then aborted on a 9.1 GB
/// allocation, in `run` too with `--cases` picking one case.
#[test]
fn a_study_at_the_case_limit_is_checked_and_run_without_listing_its_cases() {
    let limit = ["--set", "matrix.seeds=50000000"];
    let mut args = vec!["check", "nrel5mw-steady", "--json"];
    args.extend(limit);
    let o = drivelanes(&args);
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["cases"], 100_000_000u64);
    // The last case of the matrix by its id, and seed 7 by its axis (two wind speeds).
    let mut args = vec!["--cases", "LC0-DT1-ws16-s50000000,seed=7"];
    args.extend(limit);
    args.extend([
        "--set",
        "study.duration_s=0.2",
        "--set",
        "study.transient_s=0.1",
    ]);
    let out = run_study("limit", "nrel5mw-steady", &args);
    let ids: Vec<String> = rows(&out.join("cases/data.parquet"))
        .iter()
        .map(|r| s(r, "case_id"))
        .collect();
    assert_eq!(
        ids,
        [
            "LC0-DT1-ws8-s7",
            "LC0-DT1-ws16-s7",
            "LC0-DT1-ws16-s50000000"
        ]
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_manifest.json")).unwrap())
            .unwrap();
    // 1 GB: about 40 times what this run takes (25 MB measured), a ninth of the one allocation
    // that listing the matrix asked for.
    let peak = m["peak_memory_bytes"].as_f64().unwrap();
    assert!(peak < 1e9, "peak memory {peak} bytes");
}

/// Each table's columns as docs/outputs.md lists them: the backticked snake-case names of its
/// row, in order, outside parentheses (which explain a column) and before the first colon or
/// full stop that ends the list (a row that opens with a condition, "for series cases: ...",
/// starts after it).
fn documented_columns() -> std::collections::BTreeMap<String, Vec<String>> {
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/outputs.md")).unwrap();
    let mut out = std::collections::BTreeMap::new();
    for line in doc.lines() {
        let Some(rest) = line.strip_prefix("| `") else {
            continue;
        };
        let Some((name, rest)) = rest.split_once("/`") else {
            continue;
        };
        let Some((_, cols)) = rest.split_once(" | ") else {
            continue;
        };
        let mut flat = String::new();
        let mut depth = 0;
        for ch in cols.chars() {
            match ch {
                '(' => depth += 1,
                ')' => depth -= 1,
                _ if depth == 0 => flat.push(ch),
                _ => {}
            }
        }
        let flat = match flat.strip_prefix("for ") {
            Some(condition) => condition.split_once(':').map_or("", |c| c.1).to_string(),
            None => flat,
        };
        let list = flat.split(':').next().unwrap().split(". ").next().unwrap();
        // A column name is snake case; a backticked key (`series.spectra`) or value is not one.
        let names: Vec<String> = list
            .split('`')
            .skip(1)
            .step_by(2)
            .filter(|n| {
                n.starts_with(|c: char| c.is_ascii_lowercase())
                    && n.chars()
                        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            })
            .map(str::to_string)
            .collect();
        out.insert(name.to_string(), names);
    }
    out
}
