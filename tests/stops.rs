//! A stop honoured within seconds wherever it lands: SIGTERM at a random instant of a study in
//! batches of 256 cases (a batch in flight abandoned at a chunk, its cases computed again), and
//! five seconds into the case enumeration of a study of ten million cases. Each ends with exit
//! 143 and a manifest that resumes, and the resume equals the uninterrupted run.

mod common;

use common::resume::table;
use common::*;
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// The default study at 23 seeds (414 cases), 4 s each, in batches of 256.
const STUDY: &[&str] = &[
    "run",
    "--set",
    "matrix.seeds=23",
    "--backend",
    "cpu",
    "--threads",
    "2",
    "-q",
    "--set",
    "study.duration_s=4",
    "--set",
    "study.transient_s=0.5",
    "--set",
    "run.batch_lanes=256",
];

/// How long the process may take to end after the signal: the bound, which holds a
/// chunk of 2,000 steps of 256 lanes (about 0.1 s here) many times over.
const STOP_WITHIN: Duration = Duration::from_secs(5);

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("_manifest.json")).unwrap()).unwrap()
}

/// Sends SIGTERM to `child` and waits for it: its exit code and how long it took.
fn terminate(child: &mut std::process::Child) -> (Option<i32>, Duration) {
    let sent = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let t0 = Instant::now();
    let status = child.wait().unwrap();
    (status.code(), t0.elapsed())
}

fn assert_interrupted(dir: &Path, stderr: &str) {
    let m = manifest(dir);
    let st = m["status"].as_str().unwrap();
    assert!(st.starts_with("interrupted by SIGTERM after "), "{st}");
    assert!(st.contains(&format!("--resume {}", dir.display())), "{st}");
    assert!(stderr.contains(st), "the resume command is said: {stderr}");
}

#[test]
fn sigterm_at_a_random_instant_ends_within_seconds_and_resumes_bit_identically() {
    let reference = temp_path("stops-reference");
    let t0 = Instant::now();
    let o = drivelanes(&[STUDY, &["--out", reference.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", text(&o));
    let wall = t0.elapsed().as_secs_f64();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(143);
    for _ in 0..2 {
        // Within the run's first three quarters, past its start-up (the handler installed).
        let at = rng.random_range(0.3..0.75 * wall);
        let dir = temp_path("stopped");
        let mut child = Command::new(env!("CARGO_BIN_EXE_drivelanes"))
            .args(STUDY)
            .args(["--out", dir.to_str().unwrap()])
            .stderr(std::process::Stdio::piped())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_secs_f64(at));
        let (code, took) = terminate(&mut child);
        let mut stderr = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
        assert_eq!(
            code,
            Some(143),
            "SIGTERM at {at:.2} s of {wall:.2}: {stderr}"
        );
        assert!(
            took < STOP_WITHIN,
            "SIGTERM at {at:.2} s: ended {took:?} after it"
        );
        assert_interrupted(&dir, &stderr);
        let o = drivelanes(&[STUDY, &["--resume", dir.to_str().unwrap()]].concat());
        assert!(o.status.success(), "{}", text(&o));
        for t in [
            "cases",
            "channel_stats",
            "ldd",
            "damage",
            "contacts",
            "lifetime",
        ] {
            let (a, b) = (table(&reference, t), table(&dir, t));
            assert_eq!(a.len(), b.len(), "{t}: row counts (SIGTERM at {at:.2} s)");
            assert!(a == b, "{t}: rows differ (SIGTERM at {at:.2} s)");
        }
        assert_eq!(manifest(&dir)["cases"]["ok"], 414);
    }
}

#[test]
fn sigterm_during_the_enumeration_of_ten_million_cases_ends_within_seconds() {
    let dir = temp_path("ten-million");
    let mut child = Command::new(env!("CARGO_BIN_EXE_drivelanes"))
        .args([
            "run",
            "--set",
            "matrix.seeds=555556",
            // Ten million cases without the default study's per-seed draws, whose models are
            // assembled before the run (at most 5,000 seeds).
            "--set",
            "uncertain={}",
            "--set",
            "study.duration_s=0.2",
            "--set",
            "study.transient_s=0.1",
            "--backend",
            "cpu",
            "--out",
            dir.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(5));
    let (code, took) = terminate(&mut child);
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    assert_eq!(code, Some(143), "{stderr}");
    assert!(took < STOP_WITHIN, "ended {took:?} after the signal");
    assert_interrupted(&dir, &stderr);
    assert_eq!(manifest(&dir)["cases"]["total"], 10_000_008);
}
