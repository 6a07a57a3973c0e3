//! A study run as one part and as several shards gives the same rows, value for value, after
//! aggregation; the parts form one hive-partitioned table; missing parts are named.

mod common;

use common::*;

/// The default study cut to 2 seeds (36 cases) and 1.5 s.
const SHORT: &[&str] = &[
    "--set",
    "matrix.seeds=2",
    "--set",
    "study.duration_s=1.5",
    "--set",
    "study.transient_s=0.5",
    "-q",
];

fn run(extra: &[&str]) {
    let mut args = vec!["run"];
    args.extend_from_slice(extra);
    args.extend_from_slice(SHORT);
    let o = drivelanes(&args);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn sharded_equals_unsharded_after_aggregation() {
    let whole = temp_path("whole");
    run(&["--out", whole.to_str().unwrap()]);
    let sharded = temp_path("sharded");
    // In any order: 3, then 1, then 2.
    for i in ["3/3", "1/3", "2/3"] {
        run(&["--shard", i, "--out", sharded.to_str().unwrap()]);
    }
    // Before the last part exists, aggregate names what is missing.
    let partial = temp_path("partial");
    for i in ["1/3", "3/3"] {
        run(&["--shard", i, "--out", partial.to_str().unwrap()]);
    }
    let o = drivelanes(&["aggregate", partial.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("part(s) 2 (not started) of 3"),
        "{}",
        text(&o)
    );

    let o = drivelanes(&["aggregate", sharded.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    // Every part has some of the 36 cases, and each case is in exactly one part.
    let parts = table_files(&sharded, "cases");
    assert_eq!(parts.len(), 3);
    for (i, p) in parts.iter().enumerate() {
        assert_eq!(
            *p,
            sharded.join(format!("cases/part={}/data.parquet", i + 1))
        );
        assert!(!rows(p).is_empty(), "{}", p.display());
    }
    assert_sharded_rows_equal(&whole, &sharded);
    assert_eq!(keyed(&[whole.as_path()], "cases", &["case_id"]).len(), 36);
    // The lifetime table, weighted across the parts, equals the whole run's to the last bit.
    assert_eq!(
        rows(&sharded.join("lifetime/data.parquet")),
        rows(&whole.join("lifetime/data.parquet"))
    );
    let m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(sharded.join("_part=2/_manifest.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(m["shard"], serde_json::json!({"index": 2, "count": 3}));

    // The parts run into folders of their own (each shard with its own --out), aggregated
    // together: before, each folder was refused as missing the others' parts.
    let apart = [temp_path("apart-a"), temp_path("apart-b")];
    run(&["--shard", "1/3", "--out", apart[0].to_str().unwrap()]);
    for i in ["2/3", "3/3"] {
        run(&["--shard", i, "--out", apart[1].to_str().unwrap()]);
    }
    let joined = temp_path("apart-lifetime");
    let o = drivelanes(&[
        "aggregate",
        apart[1].to_str().unwrap(),
        apart[0].to_str().unwrap(),
        "--out",
        joined.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        rows(&joined.join("lifetime/data.parquet")),
        rows(&whole.join("lifetime/data.parquet"))
    );
    // A part given twice is refused, naming both folders.
    let o = drivelanes(&[
        "aggregate",
        apart[0].to_str().unwrap(),
        apart[1].to_str().unwrap(),
        sharded.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("part 1 of 3 is in both"), "{}", text(&o));

    // DuckDB reads the parts as one hive-partitioned table.
    let required = std::env::var("DRIVELANES_REQUIRE_DUCKDB").is_ok_and(|v| v == "1");
    let probe = std::process::Command::new("python3")
        .args(["-c", "import duckdb"])
        .output();
    if !probe.is_ok_and(|o| o.status.success()) {
        assert!(
            !required,
            "DRIVELANES_REQUIRE_DUCKDB=1 but python3 cannot import duckdb"
        );
        eprintln!("skipped the DuckDB check: python3 with duckdb is not available");
        return;
    }
    let script = r#"
import sys, duckdb
run = sys.argv[1]
n, parts = duckdb.sql(f"select count(*), count(distinct part) from read_parquet('{run}/cases/**/*.parquet', hive_partitioning = true)").fetchall()[0]
s = duckdb.sql(f"select count(*) from read_parquet('{run}/channel_stats/**/*.parquet', hive_partitioning = true)").fetchall()[0][0]
print(n, parts, s)
"#;
    let o = std::process::Command::new("python3")
        .args(["-c", script, sharded.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let stats_rows = keyed(&[whole.as_path()], "channel_stats", &["case_id", "channel"]).len();
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).trim(),
        format!("36 3 {stats_rows}")
    );
}

#[test]
fn a_bad_shard_is_refused() {
    for bad in ["0/3", "4/3", "2", "a/b"] {
        let o = drivelanes(&["run", "--shard", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", text(&o));
        assert!(text(&o).contains("is not a shard"), "{bad}: {}", text(&o));
    }
}

#[test]
fn the_slurm_array_script_runs_every_part_and_the_aggregation_after_them() {
    let run = temp_path("slurm");
    let o = drivelanes(&[
        "slurm",
        "nrel5mw-ripple",
        "--shards",
        "4",
        "--out",
        run.to_str().unwrap(),
        "--cpus-per-task",
        "1",
        "--set",
        "matrix.seeds=2",
        "--set",
        "study.duration_s=1.0",
        "--set",
        "study.transient_s=0.5",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let script = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(script.contains("#SBATCH --array=1-4"), "{script}");
    assert!(
        script.contains("--shard \"${SLURM_ARRAY_TASK_ID}/4\""),
        "{script}"
    );
    assert!(script.contains("--set study.duration_s=1.0"), "{script}");
    // Slurm's SIGTERM comes 120 s before the time limit, to drivelanes itself (exec).
    assert!(script.contains("#SBATCH --signal=B:TERM@120"), "{script}");
    assert!(script.contains("\nexec "), "{script}");
    // Without --submit, the two sbatch lines that submit it by hand, the aggregation after.
    let said = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        said.contains("jid=$(sbatch --parsable ")
            && said.contains("sbatch --dependency=afterany:${jid%%;*} ")
            && said.contains("drivelanes-aggregate.sh"),
        "{said}"
    );
    // The cluster's CPUs are not this machine's: 16 per task is taken (it was refused on a
    // login node of 2 cores), and the estimate scaled to them; a --mem below one batch's
    // memory is refused.
    let bigger = temp_path("slurm-16");
    let mut args = vec![
        "slurm",
        "nrel5mw-ripple",
        "--shards",
        "4",
        "--out",
        bigger.to_str().unwrap(),
        "--cpus-per-task",
        "16",
    ];
    let o = drivelanes(&args);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("taken to 16 CPU(s) per task"),
        "{}",
        text(&o)
    );
    args.extend(["--mem", "1K"]);
    let o = drivelanes(&args);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("--mem 1K (1024 bytes) is less than one batch of this study needs"),
        "{}",
        text(&o)
    );
    // Run the array's tasks as Slurm would (the task id in the environment), in any order, then
    // the aggregation job.
    for task in ["2", "4", "1", "3"] {
        let o = std::process::Command::new("bash")
            .arg(run.join("drivelanes-slurm.sh"))
            .env("SLURM_ARRAY_TASK_ID", task)
            .output()
            .unwrap();
        assert!(o.status.success(), "task {task}: {}", text(&o));
    }
    let o = std::process::Command::new("bash")
        .arg(run.join("drivelanes-aggregate.sh"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let cases: usize = (1..=4)
        .map(|i| rows(&run.join(format!("cases/part={i}/data.parquet"))).len())
        .sum();
    assert_eq!(cases, 36);
    assert!(!rows(&run.join("lifetime/data.parquet")).is_empty());
}

#[test]
fn a_resume_keeps_the_shard_layout_it_was_run_with() {
    // An unsharded run resumed as a shard would write part=1 beside it (its cases twice); a
    // sharded run resumed unsharded would compute every case again at its top. Both refused,
    // exit 2, nothing written.
    let whole = temp_path("layout-whole");
    run(&["--out", whole.to_str().unwrap()]);
    let mut args = vec!["run", "--resume", whole.to_str().unwrap(), "--shard", "1/2"];
    args.extend_from_slice(SHORT);
    let o = drivelanes(&args);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("holds an unsharded run"), "{}", text(&o));
    assert!(!whole.join("_part=1").exists() && !whole.join("cases/part=1").exists());

    let sharded = temp_path("layout-sharded");
    run(&["--shard", "1/2", "--out", sharded.to_str().unwrap()]);
    let mut args = vec!["run", "--resume", sharded.to_str().unwrap()];
    args.extend_from_slice(SHORT);
    let o = drivelanes(&args);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("holds a sharded run (part 1)"),
        "{}",
        text(&o)
    );
    assert!(!sharded.join("cases/data.parquet").exists());
    assert!(!sharded.join("_manifest.json").exists());
    // Resumed as the shard it is, it is complete.
    let mut args = vec![
        "run",
        "--resume",
        sharded.to_str().unwrap(),
        "--shard",
        "1/2",
    ];
    args.extend_from_slice(SHORT);
    let o = drivelanes(&args);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("already complete"), "{}", text(&o));
}
