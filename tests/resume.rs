//! A run killed with SIGKILL at any point (before its first batch, mid-batch, while a batch's
//! tables are written, while the run's tables are merged, or from outside at an arbitrary
//! moment) and then resumed ends with the same rows, value for value and in the same order, as
//! a run that was never interrupted; no case is lost or written twice.

mod common;

use common::resume::*;
use common::*;
use std::os::unix::process::ExitStatusExt;
use std::process::Command;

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
        // Every table merged and the manifest complete, the journal still there.
        ("manifest", 9),
        // The journal set aside for removal, not yet removed.
        ("remove", 0),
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

#[test]
fn sigint_and_sigterm_stop_between_batches_and_say_how_to_resume() {
    let reference = temp_path("signal-reference");
    let o = run_with(&["--out", reference.to_str().unwrap()], None);
    assert!(o.status.success(), "{}", text(&o));
    for (signal, number) in [("TERM", 15), ("INT", 2)] {
        let dir = temp_path("signalled");
        let mut child = spawn_slow(&dir);
        wait_for_batches(&dir, 1);
        let sent = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        // The shell's convention: 128 + the signal's number, from the process itself.
        assert_eq!(status.code(), Some(128 + number), "SIG{signal}: {status:?}");
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("_manifest.json")).unwrap())
                .unwrap();
        let st = m["status"].as_str().unwrap();
        assert!(
            st.starts_with(&format!("interrupted by SIG{signal} after ")),
            "{st}"
        );
        assert!(st.contains(&format!("--resume {}", dir.display())), "{st}");
        assert!(!st.contains("--out"), "{st}");
        // The batches committed before the signal are the run's tables, readable now.
        let kept = committed_batches(&dir);
        assert!((1..36).contains(&kept), "{kept}");
        assert_eq!(rows(&dir.join("cases/data.parquet")).len(), kept);
        // `aggregate` weights no part of a climate: it refuses the stopped run and says how to
        // finish it.
        let o = drivelanes(&["aggregate", dir.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        assert!(
            text(&o).contains("is not complete") && text(&o).contains("--resume"),
            "{}",
            text(&o)
        );
        assert!(!dir.join("lifetime").exists());
        let o = resume_slow(&dir);
        assert!(o.status.success(), "{}", text(&o));
        assert_same_results(&reference, &dir);
    }
}

#[test]
fn damaged_batch_files_are_computed_again_not_merged() {
    let reference = temp_path("damaged-reference");
    let o = run_with(&["--out", reference.to_str().unwrap()], None);
    assert!(o.status.success(), "{}", text(&o));
    let dir = temp_path("damaged");
    let o = run_with(&["--out", dir.to_str().unwrap()], Some("write:4"));
    assert!(killed(&o), "{}", text(&o));
    assert_eq!(committed_batches(&dir), 3);
    // One bit flipped in the middle of a batch's statistics, a second batch's LDD cut short.
    let flipped = dir.join(".batches/00000004/channel_stats.parquet");
    let mut bytes = std::fs::read(&flipped).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x10;
    std::fs::write(&flipped, bytes).unwrap();
    let cut = dir.join(".batches/00000008/ldd.parquet");
    let bytes = std::fs::read(&cut).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() - 100]).unwrap();
    let mut args = STUDY.to_vec();
    args.retain(|a| *a != "-q");
    args.extend(["--resume", dir.to_str().unwrap()]);
    let o = drivelanes(&args);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("00000004 (4 cases from") && t.contains("channel_stats.parquet does not match"),
        "{t}"
    );
    assert!(
        t.contains("00000008 (4 cases from") && t.contains("ldd.parquet does not match"),
        "{t}"
    );
    // Only the sound batch is kept: 4 of 36 cases.
    assert!(t.contains("resuming: 4 of 36 cases"), "{t}");
    assert_same_results(&reference, &dir);
}

#[test]
fn a_second_writer_is_refused_and_a_dead_ones_lock_taken_over() {
    let reference = temp_path("lock-reference");
    let o = run_with(&["--out", reference.to_str().unwrap()], None);
    assert!(o.status.success(), "{}", text(&o));
    let dir = temp_path("locked");
    let mut child = spawn_slow(&dir);
    wait_for_batches(&dir, 1);
    // While the first runs: a resume and an --overwrite of its folder are refused, exit 2.
    let o = resume_slow(&dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains(&format!("is being written by process {}", child.id())),
        "{t}"
    );
    let mut args = slow_args();
    args.extend(["--out", dir.to_str().unwrap(), "--overwrite"]);
    let o = drivelanes(&args);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        committed_batches(&dir) >= 1,
        "the live run's journal is intact"
    );
    // Killed without a chance to let go: its lock stays, stale, and the next resume takes it.
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(dir.join(".lock").exists());
    let o = resume_slow(&dir);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("took over the stale lock of process"),
        "{}",
        text(&o)
    );
    assert_same_results(&reference, &dir);
}
