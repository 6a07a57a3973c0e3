//! `--json` on check, scenarios, run and aggregate: each parses, and its numbers are those of
//! the tables and the study they describe.

mod common;

use common::*;

const SHORT: &[&str] = &[
    "--set",
    "matrix.seeds=2",
    "--set",
    "study.duration_s=1.5",
    "--set",
    "study.transient_s=0.5",
];

fn json_of(o: &std::process::Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", text(o));
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {}", text(o)))
}

#[test]
fn check_json_counts_the_matrix() {
    let mut args = vec!["check", "nrel5mw-ripple", "--json"];
    args.extend_from_slice(SHORT);
    let v = json_of(&drivelanes(&args));
    // 3 designs x 2 variants x 3 wind speeds x 2 seeds.
    assert_eq!(v["cases"], 36, "{v}");
    let dt = v["time_step_s"].as_f64().unwrap();
    // 1.5 s of steps, to the step: exact up to the rounding of 1.5 / dt.
    assert_eq!(
        v["steps_per_case"].as_u64().unwrap(),
        (1.5 / dt).round() as u64
    );
    assert_eq!(
        v["lane_steps"].as_u64().unwrap(),
        36 * (1.5 / dt).round() as u64
    );
    for var in v["variants"].as_array().unwrap() {
        let margin = var["stability_margin"].as_f64().unwrap();
        let step = var["largest_stable_time_step_s"].as_f64().unwrap();
        // The same quotient, computed here: equal to the last bit but for one rounding.
        assert!((margin - step / dt).abs() <= 1e-12 * margin, "{var}");
    }
}

#[test]
fn scenarios_json_lists_what_the_text_lists() {
    let v = json_of(&drivelanes(&["scenarios", "--json"]));
    let listed: Vec<(String, String)> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["name"].as_str().unwrap().to_string(),
                s["summary"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let o = drivelanes(&["scenarios"]);
    assert!(o.status.success());
    let lines: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    assert_eq!(listed.len(), lines.len());
    for ((name, summary), line) in listed.iter().zip(&lines) {
        assert!(
            line.starts_with(name.as_str()) && line.ends_with(summary.as_str()),
            "{line}"
        );
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(format!("{name}.toml"));
        assert!(file.exists(), "{name} is embedded but not shipped");
    }
}

#[test]
fn run_and_aggregate_json_give_the_lifetime_tables_verdict() {
    let whole = temp_path("json-whole");
    let mut args = vec!["run", "--out", whole.to_str().unwrap(), "-q", "--json"];
    args.extend_from_slice(SHORT);
    let v = json_of(&drivelanes(&args));
    assert_eq!(v["cases"]["total"], 36, "{v}");
    assert_eq!(
        v["cases"]["ok"],
        rows(&whole.join("cases/data.parquet")).len()
    );
    let lines = v["verdict"]["lines"].as_array().unwrap();
    assert!(!lines.is_empty(), "{v}");
    // Every verdict line is a row of the lifetime table, its change that row's.
    let life = rows(&whole.join("lifetime/data.parquet"));
    for l in lines {
        let row = life
            .iter()
            .find(|r| {
                ["variant", "design", "component", "mode"]
                    .iter()
                    .all(|k| s(r, k) == l[k].as_str().unwrap())
            })
            .unwrap_or_else(|| panic!("no lifetime row for {l}"));
        assert_eq!(f(row, "load_change_pct"), l["change_pct"].as_f64().unwrap());
        assert_eq!(
            f(row, "equivalent_load"),
            l["equivalent_load"].as_f64().unwrap()
        );
    }

    // The same study in two shards, aggregated: the same verdict, number for number.
    let sharded = temp_path("json-sharded");
    for i in ["1/2", "2/2"] {
        let mut a = vec![
            "run",
            "--out",
            sharded.to_str().unwrap(),
            "-q",
            "--shard",
            i,
        ];
        a.extend_from_slice(SHORT);
        let o = drivelanes(&a);
        assert!(o.status.success(), "{}", text(&o));
    }
    let agg = json_of(&drivelanes(&[
        "aggregate",
        sharded.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(agg["cases"], 36);
    // The safety factors need the gears' geometry, which the run has and `aggregate`, reading
    // only the damage tables, has not: every other part of the verdict is the same.
    let mut run_verdict = v["verdict"].clone();
    assert!(!run_verdict["safety"].as_array().unwrap().is_empty());
    run_verdict["safety"] = serde_json::json!([]);
    assert_eq!(agg["verdict"], run_verdict);
    assert_eq!(agg["lifetime_rows"].as_u64().unwrap() as usize, life.len());
}
