//! The harness of the resume tests: the default study cut small, run with a fault injected,
//! and its results compared row for row with an uninterrupted run's.

use super::*;
use parquet::record::Field;
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Output};

/// The default study cut to 2 seeds and 1.5 s (30,000 steps a case), in batches of 4 of its 36
/// cases.
pub const STUDY: &[&str] = &[
    "run",
    "--set",
    "matrix.seeds=2",
    "--backend",
    "cpu",
    "--threads",
    "2",
    "-q",
    "--set",
    "study.duration_s=1.5",
    "--set",
    "study.transient_s=0.5",
    "--set",
    "run.batch_lanes=4",
];
pub const STEPS_PER_CASE: u64 = 30_000;
pub const TABLES: &[&str] = &[
    "cases",
    "channel_stats",
    "ldd",
    "damage",
    "contacts",
    "lifetime",
];

pub fn run_with(extra: &[&str], kill: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_drivelanes"));
    c.args(STUDY).args(extra);
    if let Some(k) = kill {
        c.env("DRIVELANES_FAULT_KILL", k);
    }
    c.output().expect("the binary runs")
}

/// Every row of a table in file order, without the per-case wall time.
pub fn table(dir: &Path, name: &str) -> Vec<Vec<(String, Field)>> {
    rows(&dir.join(format!("{name}/data.parquet")))
        .into_iter()
        .map(|r| r.into_iter().filter(|(c, _)| c != "wall_s").collect())
        .collect()
}

pub fn assert_same_results(reference: &Path, resumed: &Path) {
    for t in TABLES {
        let (a, b) = (table(reference, t), table(resumed, t));
        assert_eq!(a.len(), b.len(), "{t}: row counts differ");
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert_eq!(x, y, "{t}: row {i} differs");
        }
    }
    let ids: Vec<String> = rows(&resumed.join("cases/data.parquet"))
        .iter()
        .map(|r| s(r, "case_id"))
        .collect();
    let mut unique = ids.clone();
    unique.sort();
    unique.dedup();
    assert_eq!((ids.len(), unique.len()), (36, 36), "a case lost or twice");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(resumed.join("_manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["status"], "complete", "{m}");
    assert_eq!(m["cases"]["ok"], 36, "{m}");
    // The journal goes once the run is complete, and nothing torn is left.
    assert!(!resumed.join(".batches").exists());
    assert!(!resumed.join(".batches.removing").exists());
    assert!(!resumed.join(".lock").exists());
    // Torn tables would be hidden `.data.parquet.partial` files inside the tables' folders.
    for e in std::fs::read_dir(resumed).unwrap() {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().to_string();
        assert!(!name.ends_with(".partial"), "{name} left behind");
        if e.path().is_dir() {
            for inner in std::fs::read_dir(e.path()).unwrap() {
                let inner = inner.unwrap().file_name().to_string_lossy().to_string();
                assert!(!inner.ends_with(".partial"), "{name}/{inner} left behind");
            }
        }
    }
}

pub fn killed(o: &Output) -> bool {
    o.status.signal() == Some(9)
}

pub fn committed_batches(dir: &Path) -> usize {
    std::fs::read_dir(dir.join(".batches"))
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| !e.file_name().to_string_lossy().ends_with(".partial"))
                .count()
        })
        .unwrap_or(0)
}

/// The same study in batches of one case (36 batches) on one thread, about 1.5 s here, so that
/// a signal or a second writer after the first batch finds batches still to come. Its results
/// equal the reference run's: they do not depend on batch size or thread count.
pub fn slow_args() -> Vec<&'static str> {
    let mut args = STUDY.to_vec();
    let t = args.iter().position(|a| *a == "--threads").unwrap();
    args[t + 1] = "1";
    args.extend(["--set", "run.batch_lanes=1"]);
    args
}

pub fn spawn_slow(dir: &Path) -> std::process::Child {
    let args = slow_args();
    Command::new(env!("CARGO_BIN_EXE_drivelanes"))
        .args(&args)
        .args(["--out", dir.to_str().unwrap()])
        .spawn()
        .unwrap()
}

pub fn resume_slow(dir: &Path) -> Output {
    let mut args = slow_args();
    // Not quiet: the notes are part of what is checked.
    args.retain(|a| *a != "-q");
    args.extend(["--resume", dir.to_str().unwrap()]);
    drivelanes(&args)
}

pub fn wait_for_batches(dir: &Path, n: usize) {
    let t0 = std::time::Instant::now();
    while committed_batches(dir) < n && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}
