//! `drivelanes slurm --submit` on a real Slurm cluster: one node started from Debian's slurm-wlm
//! and munge (tests/slurm/cluster.sh), a 4-shard array of a cut-down study submitted through
//! sbatch with a time limit and a partition, one task cancelled, its aggregation run by Slurm
//! after all tasks and failing by name, the missing part resubmitted with `--resubmit`, and the
//! results compared with the same study run in one piece. Needs root and the packages; CI installs them and sets
//! DRIVELANES_REQUIRE_SLURM=1 so that the test fails instead of skipping without them.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The default study cut to 2 seeds (36 cases) and 1.5 s.
const SHORT: &[&str] = &[
    "--set",
    "matrix.seeds=2",
    "--set",
    "study.duration_s=1.5",
    "--set",
    "study.transient_s=0.5",
];

/// Stops the cluster's daemons however the test ends.
struct Cluster {
    dir: PathBuf,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(script())
            .arg("stop")
            .arg(&self.dir)
            .status();
    }
}

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/slurm/cluster.sh")
}

fn available() -> Result<(), String> {
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    if !is_root {
        return Err("the test cluster's daemons need root".into());
    }
    for tool in [
        "munged",
        "slurmctld",
        "slurmd",
        "sbatch",
        "squeue",
        "setpriv",
    ] {
        let found = Command::new("sh")
            .args([
                "-c",
                &format!("command -v {tool} || test -x /usr/sbin/{tool}"),
            ])
            .output()
            .is_ok_and(|o| o.status.success());
        if !found {
            return Err(format!(
                "{tool} is not installed (apt-get install slurm-wlm munge)"
            ));
        }
    }
    Ok(())
}

#[test]
fn a_slurm_array_of_four_shards_equals_the_unsharded_run() {
    if let Err(why) = available() {
        let required = std::env::var("DRIVELANES_REQUIRE_SLURM").is_ok_and(|v| v == "1");
        assert!(!required, "DRIVELANES_REQUIRE_SLURM=1 but {why}");
        eprintln!("skipped the Slurm cluster test: {why}");
        return;
    }
    let dir = temp_path("slurm-cluster");
    let cluster = Cluster { dir: dir.clone() };
    let o = Command::new("bash")
        .arg(script())
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "the cluster did not start: {}",
        text(&o)
    );
    let conf = dir.join("slurm.conf");

    let whole = temp_path("slurm-whole");
    let mut args = vec!["run", "--out", whole.to_str().unwrap(), "-q"];
    args.extend_from_slice(SHORT);
    let o = drivelanes(&args);
    assert!(o.status.success(), "{}", text(&o));

    let run = temp_path("slurm-run");
    // Submitted held (a pass-through sbatch option), with a time limit and a partition; task 4
    // is cancelled before the array is released, as a task killed by the cluster would be.
    let o = Command::new(env!("CARGO_BIN_EXE_drivelanes"))
        .args([
            "slurm",
            "nrel5mw-ripple",
            "--shards",
            "4",
            "--cpus-per-task",
            "1",
            "--time",
            "0-00:20:00",
            "--partition",
            "debug",
            "--sbatch=--hold",
            "--progress-every",
            "0",
        ])
        .args(["--out", run.to_str().unwrap(), "--submit"])
        .args(SHORT)
        .env("SLURM_CONF", &conf)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let script = std::fs::read_to_string(run.join("drivelanes-slurm.sh")).unwrap();
    for line in [
        "#SBATCH --time=0-00:20:00",
        "#SBATCH --partition=debug",
        "#SBATCH --hold",
        "--threads \"${SLURM_CPUS_PER_TASK:-1}\"",
    ] {
        assert!(script.contains(line), "no `{line}` in:\n{script}");
    }
    let ids = job_ids(&text(&o));
    let slurm = |tool: &str, args: &[&str]| {
        let o = Command::new(tool)
            .args(args)
            .env("SLURM_CONF", &conf)
            .output()
            .unwrap();
        assert!(o.status.success(), "{tool} {args:?}: {}", text(&o));
    };
    slurm("scancel", &[&format!("{}_4", ids[0])]);
    slurm("scontrol", &["release", &ids[0]]);
    wait_for(&conf, &ids);
    let logs = || {
        std::fs::read_dir(&run)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with("slurm-"))
            .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
            .collect::<Vec<_>>()
            .join("\n")
    };
    // The aggregation ran after all tasks had ended (afterany), and refused the run by naming
    // the part that never started.
    let first = logs();
    assert!(
        first.contains("part(s) 4 (not started) of 4") && first.contains("--resubmit"),
        "logs:\n{first}"
    );
    assert!(!run.join("lifetime/data.parquet").exists());
    // The task logs show progress as the tasks run.
    assert!(first.contains("progress: "), "logs:\n{first}");

    let o = Command::new(env!("CARGO_BIN_EXE_drivelanes"))
        .args(["slurm", "--resubmit", run.to_str().unwrap()])
        .env("SLURM_CONF", &conf)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("resubmitting part(s) 4 of 4"),
        "{}",
        text(&o)
    );
    // The script still asks for --hold: the resubmitted task waits for its release too.
    let ids = job_ids(&text(&o));
    slurm("scontrol", &["release", &ids[0]]);
    wait_for(&conf, &ids);

    // Every array task ran its part to completion, and the dependent job aggregated them.
    let parts: Vec<PathBuf> = (1..=4).map(|i| run.join(format!("_part={i}"))).collect();
    for p in &parts {
        let m: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(p.join("_manifest.json"))
                .unwrap_or_else(|_| panic!("{} has no manifest; logs:\n{}", p.display(), logs())),
        )
        .unwrap();
        assert_eq!(m["status"], "complete", "{m}");
        assert_eq!(m["shard"]["count"], 4);
    }
    assert!(
        run.join("lifetime/data.parquet").exists(),
        "the aggregation job wrote no lifetime table; logs:\n{}",
        logs()
    );
    assert_sharded_rows_equal(&whole, &run);
    assert_eq!(
        rows(&run.join("lifetime/data.parquet")),
        rows(&whole.join("lifetime/data.parquet"))
    );
    drop(cluster);
}

/// "submitted array job N and aggregation job M (after it)": [N, M].
fn job_ids(said: &str) -> Vec<String> {
    let ids: Vec<String> = said
        .split_whitespace()
        .skip_while(|w| *w != "submitted")
        .filter(|w| w.chars().all(|c| c.is_ascii_digit()))
        .take(2)
        .map(String::from)
        .collect();
    assert_eq!(ids.len(), 2, "no job ids in: {said}");
    ids
}

/// Until the jobs have left the queue (done, failed or cancelled); 5 minutes is far more than
/// they need.
fn wait_for(conf: &Path, ids: &[String]) {
    let t0 = Instant::now();
    loop {
        let q = Command::new("squeue")
            .args(["-h", "-o", "%i %T", "-j", &ids.join(",")])
            .env("SLURM_CONF", conf)
            .output()
            .unwrap();
        let listing = String::from_utf8_lossy(&q.stdout).trim().to_string();
        if q.status.success() && listing.is_empty() {
            return;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(300),
            "the jobs are still queued after 300 s: {listing}"
        );
        std::thread::sleep(Duration::from_millis(500));
    }
}
