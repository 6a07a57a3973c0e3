//! The verdict's numbers against independent counts: shaft DELs against a published rainflow
//! counter on the case's own full-rate series, and the paired intervals of lifetime.parquet
//! against pandas on lifetime_seeds.parquet, and what f32 resolves against f64.

mod common;
use common::*;

/// The HSS DEL of each case, counted by the `rainflow` package (ASTM E1049-85, residue as half
/// cycles) on the case's series written at every step, against damage.parquet.
const DEL_FROM_SERIES: &str = r#"
import sys, pyarrow.parquet as pq, rainflow
d, m, n_eq = sys.argv[1], 4.0, float(sys.argv[2])
series = pq.read_table(f"{d}/series").to_pandas()
damage = pq.read_table(f"{d}/damage").to_pandas()
for case, s in series[series.channel == "hss_torque_nm"].groupby("case_id"):
    s = s.sort_values("t_s")
    del_series = (sum(n * r**m for r, n in rainflow.count_cycles(s.value.to_numpy())) / n_eq) ** (1 / m)
    row = damage[(damage.case_id == case) & (damage.component == "hss") & (damage["mode"] == "shaft_del")]
    print(case, len(s), del_series, float(row.equivalent_load.iloc[0]))
"#;

#[test]
fn the_hss_shaft_del_is_the_rainflow_count_of_the_full_rate_series() {
    if python_with("pyarrow, pandas, rainflow").is_none() {
        return;
    }
    // DT1 at 16 m/s, LC0 and LC1, 6 s of record after the 10 s transient, every step written.
    let out = run_study(
        "del-full-rate",
        "nrel5mw-ripple",
        &[
            "--cases",
            "design=LC0,design=LC1,variant=DT1,wind_speed_mps=16,seed=1",
            "--series",
            "all",
            "--set",
            "study.duration_s=16",
            "--set",
            "series.sample_rate_hz=0",
            "--set",
            "series.channels=[\"hss_torque_nm\"]",
            "--set",
            "series.spectra=[]",
        ],
    );
    let lines = python(DEL_FROM_SERIES, &[out.to_str().unwrap(), "6.0"]);
    let mut dels = vec![];
    for line in lines.lines() {
        let v: Vec<&str> = line.split_whitespace().collect();
        let (samples, from_series, from_run): (usize, f64, f64) = (
            v[1].parse().unwrap(),
            v[2].parse().unwrap(),
            v[3].parse().unwrap(),
        );
        // Every step of the 6 s record at 20 kHz.
        assert_eq!(samples, 120_000, "{line}");
        // The same samples through two independent counters: they differ only in the order of
        // summation, so 1e-9, far inside the 1 % the verdict needs.
        assert!(
            (from_run / from_series - 1.0).abs() < 1e-9,
            "{line}: drivelanes {from_run} against the series' count {from_series}"
        );
        dels.push((v[0].to_string(), from_run));
    }
    assert_eq!(dels.len(), 2, "{lines}");
    // The ripple (LC1) raises the full-rate DEL by about a third (paper 003's ripple acts at
    // 704 to 2113 Hz, which 1 kHz block means removed).
    let lc0 = dels.iter().find(|d| d.0.starts_with("LC0")).unwrap().1;
    let lc1 = dels.iter().find(|d| d.0.starts_with("LC1")).unwrap().1;
    assert!(lc1 / lc0 > 1.15, "LC1 {lc1} against LC0 {lc0}");
}

/// The documented pandas one-liner for a paired interval, from the per-seed rows.
const PAIRED_FROM_SEEDS: &str = r#"
import sys, numpy as np, pandas as pd, scipy.stats as st
run = sys.argv[1]
s = pd.read_parquet(f"{run}/lifetime_seeds").query("variant == 'DT1' and component == 'hss_pinion' and mode == 'gear_root'").pivot(index="seed", columns="design", values="equivalent_load"); r = np.log(s.LC1 / s.LC0); print(*100 * np.expm1(r.mean() + np.array([0, -1, 1]) * st.t.ppf(0.975, len(r) - 1) * r.std() / np.sqrt(len(r))))
import pyarrow.parquet as pq
rating = pq.read_metadata(f"{run}/lifetime/data.parquet").metadata[b"drivelanes.bearing_rating"].decode()
assert "basic rating life" in rating and "are estimates" in rating, rating
life = pd.read_parquet(f"{run}/lifetime").query("variant == 'DT1' and component == 'hss_pinion' and mode == 'gear_root' and design == 'LC1'").iloc[0]
print(life.load_change_pct, life.load_change_ci_low_pct, life.load_change_ci_high_pct, life.seeds)
"#;

#[test]
fn pandas_reproduces_the_paired_interval_from_the_seed_rows() {
    if python_with("pyarrow, pandas, scipy").is_none() {
        return;
    }
    // Three seeds, one wind bin, DT1: short records (the pairing is what is checked, not the
    // physics).
    let out = run_study(
        "paired-pandas",
        "nrel5mw-ripple",
        &[
            "--cases",
            "design=LC0,design=LC1,variant=DT1,wind_speed_mps=16",
            "--set",
            "matrix.seeds=3",
            "--set",
            "study.duration_s=3",
            "--set",
            "study.transient_s=1",
        ],
    );
    let lines = python(PAIRED_FROM_SEEDS, &[out.to_str().unwrap()]);
    let v: Vec<Vec<f64>> = lines
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    let (pandas, run) = (&v[0], &v[1]);
    assert_eq!(run[3], 3.0, "three seeds");
    // The change itself: the same log-ratios, 1e-9 percent.
    assert!((pandas[0] - run[0]).abs() < 1e-9, "{lines}");
    // The bounds: drivelanes' t(0.975, 2) is 4.303 from tables, scipy's 4.302653; the half
    // widths differ by 8e-5 of themselves, which a tolerance of 1e-4 of the width covers.
    let width = pandas[2] - pandas[1];
    for k in 1..3 {
        assert!(
            (pandas[k] - run[k]).abs() <= 1e-4 * width + 1e-12,
            "{lines}"
        );
    }
    // An interval of a change never reaches -100 %: its bounds are back-transformed.
    assert!(
        run[1] > -100.0 && run[1] <= run[0] && run[0] <= run[2],
        "{lines}"
    );
}

/// (design, variant, component, mode) -> (load_change_pct, precision_noise_pct,
/// load_change_resolved) of lifetime.parquet.
fn resolution(run: &std::path::Path) -> Vec<(String, Option<f64>, Option<f64>, Option<bool>)> {
    use parquet::record::Field;
    rows(&run.join("lifetime/data.parquet"))
        .iter()
        .filter(|r| s(r, "component") == "hss_pinion" && s(r, "mode") == "gear_root")
        .filter(|r| s(r, "design") != "LC0")
        .map(|r| {
            let opt = |k: &str| match &r[k] {
                Field::Null => None,
                _ => Some(f(r, k)),
            };
            let resolved = match &r["load_change_resolved"] {
                Field::Bool(b) => Some(*b),
                _ => None,
            };
            (
                format!("{} {}", s(r, "variant"), s(r, "design")),
                opt("load_change_pct"),
                opt("precision_noise_pct"),
                resolved,
            )
        })
        .collect()
}

#[test]
fn an_f32_run_marks_the_dt2_ripple_changes_not_resolved_and_f64_reports_them() {
    // The default study, 4 s of record, on the CPU in f32 and in f64.
    let args = |precision: &'static str| {
        vec![
            "--backend",
            "cpu",
            "--precision",
            precision,
            "--set",
            "study.duration_s=6",
            "--set",
            "study.transient_s=2",
        ]
    };
    let f32_run = run_study("resolution-f32", "nrel5mw-ripple", &args("f32"));
    let f64_run = run_study("resolution-f64", "nrel5mw-ripple", &args("f64"));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(f32_run.join("_manifest.json")).unwrap())
            .unwrap();
    assert!(
        m["notices"].to_string().contains("6 shadow cases"),
        "{}",
        m["notices"]
    );
    for (key, change, noise, resolved) in resolution(&f32_run) {
        let (change, noise) = (change.unwrap(), noise.unwrap());
        if key.starts_with("DT2") {
            // Paper 003: behind the coupling the ripple hardly reaches the gears (a change of
            // order 1e-4 %), below what f32 resolves.
            assert_eq!(
                resolved,
                Some(false),
                "{key}: {change} % against noise {noise} %"
            );
        } else if key == "DT1 LC1" {
            // On DT1 the 10.72 % ripple moves the pinion root's T_eq by about 1 %, far above it.
            assert!(change > 0.3, "{key}: {change}");
            assert_eq!(
                resolved,
                Some(true),
                "{key}: {change} % against noise {noise} %"
            );
        }
    }
    // In f64 there is no shadow and every change is reported as resolved.
    let f64_rows = resolution(&f64_run);
    assert_eq!(f64_rows.len(), 4);
    for (key, change, noise, resolved) in f64_rows {
        assert!(change.is_some() && noise.is_none(), "{key}");
        assert_eq!(resolved, Some(true), "{key}");
    }
}

/// The manifest's `target_ci` record of a run.
fn target_record(run: &std::path::Path) -> serde_json::Value {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("_manifest.json")).unwrap())
            .unwrap();
    m["target_ci"].clone()
}

#[test]
fn target_ci_adds_seeds_until_the_target_or_the_maximum() {
    // DT1, LC0 against LC1 at 16 m/s, 1 s of record, from 3 seeds: each round adds one seed's
    // two cases.
    let base = [
        "--cases",
        "design=LC0,design=LC1,variant=DT1,wind_speed_mps=16",
        "--set",
        "study.duration_s=2",
        "--set",
        "study.transient_s=1",
        "--set",
        "matrix.seeds=3",
    ];
    // A target no finite number of seeds meets: the run stops at the maximum.
    let mut args = base.to_vec();
    args.extend(["--max-seeds", "6", "--target-ci", "1e-9"]);
    let never = run_study("target-never", "nrel5mw-ripple", &args);
    let t = target_record(&never);
    assert_eq!(t["stopped"], "maximum seeds reached", "{t}");
    assert_eq!(
        (t["seeds"].as_u64(), t["max_seeds"].as_u64()),
        (Some(6), Some(6))
    );
    assert_eq!(rows(&never.join("cases/data.parquet")).len(), 12);
    let widest_at_6 = t["widest_pct"].as_f64().unwrap();
    assert!(widest_at_6 > 1e-9, "{t}");
    // A target between the widest interval at 3 seeds and at 6: met on the way, after 3 seeds
    // and by 6, and the run stops there with the cases of the seeds it needed only.
    let mut args = base.to_vec();
    args.extend(["--max-seeds", "3"]);
    args.extend(["--target-ci", "1e-9"]);
    let three = run_study("target-three", "nrel5mw-ripple", &args);
    let widest_at_3 = target_record(&three)["widest_pct"].as_f64().unwrap();
    assert!(
        widest_at_3 > widest_at_6,
        "{widest_at_3} at 3 seeds, {widest_at_6} at 6"
    );
    let target = format!("{}", 0.5 * (widest_at_3 + widest_at_6));
    let mut args = base.to_vec();
    args.extend(["--max-seeds", "6", "--target-ci", &target]);
    let reached = run_study("target-reached", "nrel5mw-ripple", &args);
    let t = target_record(&reached);
    assert_eq!(t["stopped"], "target reached", "{t}");
    let seeds = t["seeds"].as_u64().unwrap();
    assert!((4..=6).contains(&seeds), "{t}");
    assert!(t["widest_pct"].as_f64().unwrap() < t["target_pct"].as_f64().unwrap());
    assert_eq!(
        rows(&reached.join("cases/data.parquet")).len() as u64,
        2 * seeds
    );
    // Every headline change then has its interval from exactly those seeds.
    let life = rows(&reached.join("lifetime/data.parquet"));
    assert!(life.iter().all(|r| f(r, "seeds") == seeds as f64));
}

#[test]
fn target_ci_refuses_a_start_without_an_interval_and_a_shard() {
    // Two seeds give no interval to test: refused before anything runs, with the key and what
    // is allowed.
    let out = temp_path("target-two-seeds");
    let o = drivelanes(&[
        "run",
        "--target-ci",
        "1",
        "--set",
        "matrix.seeds=2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("matrix.seeds") && text(&o).contains("a count >= 3"),
        "{}",
        text(&o)
    );
    assert!(!out.join("cases/data.parquet").exists());
    // A maximum below the start is refused likewise.
    let o = drivelanes(&[
        "check",
        "nrel5mw-ripple",
        "--set",
        "matrix.target_ci_pct=1",
        "--set",
        "matrix.max_seeds=2",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("matrix.max_seeds"), "{}", text(&o));
    // A shard cannot judge the whole study's verdict.
    let o = drivelanes(&["run", "--shard", "1/2", "--set", "matrix.target_ci_pct=1"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("without --shard"), "{}", text(&o));
}

/// The verdict's lines of a run, as `run --json` prints them.
fn verdict_of(tag: &str, cases: &str) -> serde_json::Value {
    let out = temp_path(tag);
    let o = drivelanes(&[
        "run",
        "nrel5mw-ripple",
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--json",
        "--cases",
        cases,
        "--set",
        "study.duration_s=3",
        "--set",
        "study.transient_s=1",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    serde_json::json!({"out": out, "verdict": j["verdict"], "hss": j["hss_mesh_force_n"]})
}

fn ids(cells: &[(&str, &str)]) -> String {
    let mut v = vec![];
    for s in 1..=3 {
        for (design, ws) in cells {
            v.push(format!("{design}-DT1-ws{ws}-s{s}"));
        }
    }
    v.join(",")
}

#[test]
fn a_verdict_pairs_only_the_cells_both_designs_have() {
    // LC1 at 16 m/s against LC0 at 8 m/s: no cell in common, so no line and the reason; the
    // closing HSS table gives no change either.
    let apart = verdict_of("pairs-apart", "LC0-DT1-ws8-s1,LC1-DT1-ws16-s1");
    let v = &apart["verdict"];
    assert_eq!(v["lines"].as_array().unwrap().len(), 0, "{v}");
    let why = v["pairing"][0]["pairing"].as_str().unwrap();
    assert!(
        why.contains("no wind bin in common") && why.contains("16"),
        "{why}"
    );
    assert!(
        apart["hss"][1]["mean_change_pct"].is_null(),
        "{}",
        apart["hss"]
    );
    // LC0 at 8 and 11.4 m/s, LC1 at 8 m/s only: the change is formed over 8 m/s, so it equals
    // the balanced run's (both at 8 m/s), and the partial overlap is said.
    let partial = verdict_of(
        "pairs-partial",
        &ids(&[("LC0", "8"), ("LC0", "11.4"), ("LC1", "8")]),
    );
    let balanced = verdict_of("pairs-balanced", &ids(&[("LC0", "8"), ("LC1", "8")]));
    let line = |j: &serde_json::Value, group: &str| {
        j["verdict"]["lines"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["group"] == group)
            .cloned()
            .unwrap_or_else(|| panic!("no {group} line in {j}"))
    };
    let note = partial["verdict"]["pairing"][0]["pairing"]
        .as_str()
        .unwrap();
    assert!(
        note.starts_with("paired over the wind bins") && note.contains("8 m/s"),
        "{note}"
    );
    for group in ["HSS pinion root", "bearing (limiting)", "shaft DEL"] {
        let (p, b) = (line(&partial, group), line(&balanced, group));
        // The same per-seed sums over the same bins: bit for bit.
        assert_eq!(p["change_pct"], b["change_pct"], "{group}");
        assert_eq!(p["interval_pct"], b["interval_pct"], "{group}");
        assert_eq!(p["seeds"], 3);
    }
    if python_with("pyarrow, pandas, scipy").is_none() {
        return;
    }
    // pandas on the balanced run's seed rows gives that change.
    let out = balanced["out"].as_str().unwrap();
    let lines = python(PAIRED_FROM_SEEDS, &[out]);
    let pandas: Vec<f64> = lines
        .lines()
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let root = line(&partial, "HSS pinion root");
    // 1e-9 percent: the same log-ratios summed in another order.
    assert!(
        (pandas[0] - root["change_pct"].as_f64().unwrap()).abs() < 1e-9,
        "pandas {pandas:?} against {root}"
    );
}
