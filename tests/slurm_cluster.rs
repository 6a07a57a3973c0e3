//! `drivelanes slurm --submit` on a real Slurm cluster: one node started from Debian's slurm-wlm
//! and munge (tests/slurm/cluster.sh), a 4-shard array of a cut-down study submitted through
//! sbatch, its aggregation run by Slurm after it, and the results compared with the same study
//! run in one piece. Needs root and the packages; CI installs them and sets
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
    let o = Command::new(env!("CARGO_BIN_EXE_drivelanes"))
        .args([
            "slurm",
            "nrel5mw-ripple",
            "--shards",
            "4",
            "--cpus-per-task",
            "1",
        ])
        .args(["--out", run.to_str().unwrap(), "--submit"])
        .args(SHORT)
        .env("SLURM_CONF", &conf)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    // "submitted array job N and aggregation job M (after it)"
    let said = text(&o);
    let ids: Vec<String> = said
        .split_whitespace()
        .skip_while(|w| *w != "submitted")
        .filter(|w| w.chars().all(|c| c.is_ascii_digit()))
        .take(2)
        .map(String::from)
        .collect();
    assert_eq!(ids.len(), 2, "no job ids in: {said}");

    // Both jobs leave the queue when done (or failed); 5 minutes is far more than they need.
    let t0 = Instant::now();
    loop {
        let q = Command::new("squeue")
            .args(["-h", "-o", "%i %T", "-j", &ids.join(",")])
            .env("SLURM_CONF", &conf)
            .output()
            .unwrap();
        let listing = String::from_utf8_lossy(&q.stdout).trim().to_string();
        if q.status.success() && listing.is_empty() {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(300),
            "the jobs are still queued after 300 s: {listing}"
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    let logs = || {
        std::fs::read_dir(&run)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with("slurm-"))
            .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
            .collect::<Vec<_>>()
            .join("\n")
    };
    // Every array task ran its part to completion, and the dependent job aggregated them.
    let parts: Vec<PathBuf> = (1..=4).map(|i| run.join(format!("part={i}"))).collect();
    for p in &parts {
        let m: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(p.join("manifest.json"))
                .unwrap_or_else(|_| panic!("{} has no manifest; logs:\n{}", p.display(), logs())),
        )
        .unwrap();
        assert_eq!(m["status"], "complete", "{m}");
        assert_eq!(m["shard"]["count"], 4);
    }
    assert!(
        run.join("lifetime.parquet").exists(),
        "the aggregation job wrote no lifetime.parquet; logs:\n{}",
        logs()
    );
    let part_refs: Vec<&Path> = parts.iter().map(|p| p.as_path()).collect();
    assert_sharded_rows_equal(&whole, &part_refs);
    assert_eq!(
        rows(&run.join("lifetime.parquet")),
        rows(&whole.join("lifetime.parquet"))
    );
    drop(cluster);
}
