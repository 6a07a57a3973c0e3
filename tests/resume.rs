//! A run killed with SIGKILL at any point (before its first batch, mid-batch, while a batch's
//! tables are written, while the run's tables are merged, or from outside at an arbitrary
//! moment) and then resumed ends with the same rows, value for value and in the same order, as
//! a run that was never interrupted; no case is lost or written twice.

mod common;

use common::*;
use parquet::record::Field;
use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Output};

/// The default study cut to 2 seeds and 1.5 s (30,000 steps a case), in batches of 4 of its 36
/// cases.
const STUDY: &[&str] = &[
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
const STEPS_PER_CASE: u64 = 30_000;
const TABLES: &[&str] = &[
    "cases",
    "channel_stats",
    "ldd",
    "damage",
    "contacts",
    "lifetime",
];

fn run_with(extra: &[&str], kill: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_drivelanes"));
    c.args(STUDY).args(extra);
    if let Some(k) = kill {
        c.env("DRIVELANES_FAULT_KILL", k);
    }
    c.output().expect("the binary runs")
}

/// Every row of a table in file order, without the per-case wall time.
fn table(dir: &Path, name: &str) -> Vec<Vec<(String, Field)>> {
    rows(&dir.join(format!("{name}/data.parquet")))
        .into_iter()
        .map(|r| r.into_iter().filter(|(c, _)| c != "wall_s").collect())
        .collect()
}

fn assert_same_results(reference: &Path, resumed: &Path) {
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

fn killed(o: &Output) -> bool {
    o.status.signal() == Some(9)
}

fn committed_batches(dir: &Path) -> usize {
    std::fs::read_dir(dir.join(".batches"))
        .map(|d| {
            d.filter_map(|e| e.ok())
                .filter(|e| !e.file_name().to_string_lossy().ends_with(".partial"))
                .count()
        })
        .unwrap_or(0)
}

#[test]
fn a_run_killed_anywhere_resumes_to_the_uninterrupted_results() {
    let reference = temp_path("uninterrupted");
    let o = run_with(&["--out", reference.to_str().unwrap()], None);
    assert!(o.status.success(), "{}", text(&o));

    // (kill point, batches committed when it strikes)
    let points = [
        ("start", 0),
        // Half-way through the third batch of 4 lanes.
        (
            &*format!("steps:{}", STEPS_PER_CASE * 4 * 2 + STEPS_PER_CASE * 2),
            2,
        ),
        // The second batch's cases table written, its other tables not.
        ("write:2", 1),
        // Every batch committed; the run's cases table merged, its other tables not.
        ("finalize", 9),
    ];
    for (point, committed) in points {
        let dir = temp_path("killed");
        let o = run_with(&["--out", dir.to_str().unwrap()], Some(point));
        assert!(killed(&o), "{point}: not killed: {}", text(&o));
        assert_eq!(committed_batches(&dir), committed, "{point}");
        let o = run_with(&["--resume", dir.to_str().unwrap()], None);
        assert!(o.status.success(), "{point}: {}", text(&o));
        assert_same_results(&reference, &dir);
    }

    // Killed twice: the resumed run dies in its own second batch, and a second resume finishes.
    let dir = temp_path("twice");
    let o = run_with(&["--out", dir.to_str().unwrap()], Some("write:3"));
    assert!(killed(&o), "{}", text(&o));
    let o = run_with(&["--resume", dir.to_str().unwrap()], Some("write:2"));
    assert!(killed(&o), "{}", text(&o));
    assert_eq!(committed_batches(&dir), 3);
    let o = run_with(&["--resume", dir.to_str().unwrap()], None);
    assert!(o.status.success(), "{}", text(&o));
    assert_same_results(&reference, &dir);

    // Resuming a complete run changes nothing.
    let before = std::fs::read(dir.join("ldd/data.parquet")).unwrap();
    let o = run_with(&["--resume", dir.to_str().unwrap()], None);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("already complete"), "{}", text(&o));
    assert_eq!(std::fs::read(dir.join("ldd/data.parquet")).unwrap(), before);
}

#[test]
fn a_run_killed_from_outside_resumes_to_the_uninterrupted_results() {
    let reference = temp_path("outside-reference");
    let o = run_with(&["--out", reference.to_str().unwrap()], None);
    assert!(o.status.success(), "{}", text(&o));
    let dir = temp_path("outside");
    // A scheduler's kill at a moment the run does not choose: once the first batch is
    // committed, whatever the run is doing then.
    let mut child = Command::new(env!("CARGO_BIN_EXE_drivelanes"))
        .args(STUDY)
        .args(["--out", dir.to_str().unwrap()])
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while committed_batches(&dir) == 0 && t0.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    // Eight batches of about 50 ms each were still to come.
    assert_eq!(status.signal(), Some(9), "the run ended before the kill");
    let kept = committed_batches(&dir);
    assert!((1..9).contains(&kept), "{kept} batches committed");
    let mut args = STUDY.to_vec();
    args.retain(|a| *a != "-q");
    args.extend(["--resume", dir.to_str().unwrap()]);
    let o = drivelanes(&args);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains(&format!("resuming: {} of 36 cases", 4 * kept)),
        "{}",
        text(&o)
    );
    assert_same_results(&reference, &dir);
}

#[test]
fn resume_refuses_another_study_or_selection() {
    let dir = temp_path("refuse");
    let o = run_with(&["--out", dir.to_str().unwrap()], Some("write:2"));
    assert!(killed(&o), "{}", text(&o));
    let o = run_with(
        &[
            "--resume",
            dir.to_str().unwrap(),
            "--set",
            "study.duration_s=2",
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("scenario sha256"), "{}", text(&o));
    let o = run_with(
        &["--resume", dir.to_str().unwrap(), "--cases", "design=LC0"],
        None,
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--cases"), "{}", text(&o));
    let o = run_with(
        &["--resume", dir.to_str().unwrap(), "--precision", "f32"],
        None,
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--precision f64"), "{}", text(&o));
    // The refusals left the stopped run as it was: one committed batch.
    assert_eq!(committed_batches(&dir), 1);
}
