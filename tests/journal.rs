//! The journal under damage and at its edges: a batch whose record was edited, cut short or
//! stripped of its checksums, a copied or duplicated batch, a lost manifest, a kill before the
//! first manifest, a full disk and an empty lock. Each is found, only the bad batch is computed
//! again, and the resumed run ends with the uninterrupted run's rows, value for value.

mod common;

use common::resume::*;
use common::*;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::Output;

fn reference() -> PathBuf {
    let dir = temp_path("journal-reference");
    let o = run_with(&["--out", dir.to_str().unwrap()], None);
    assert!(o.status.success(), "{}", text(&o));
    dir
}

/// A run killed in its fourth batch: batches 0, 4 and 8 committed.
fn three_batches(tag: &str) -> PathBuf {
    let dir = temp_path(tag);
    let o = run_with(&["--out", dir.to_str().unwrap()], Some("write:4"));
    assert!(killed(&o), "{}", text(&o));
    assert_eq!(committed_batches(&dir), 3);
    dir
}

/// `--resume`, not quiet: its notes are what is checked.
fn resume(dir: &Path) -> Output {
    let mut args = STUDY.to_vec();
    args.retain(|a| *a != "-q");
    args.extend(["--resume", dir.to_str().unwrap()]);
    drivelanes(&args)
}

fn edit(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{} has no {from}", path.display());
    std::fs::write(path, text.replacen(from, to, 1)).unwrap();
}

/// The commit marker rewritten to match an edited record, as a careful hand would.
fn reseal(batch: &Path) {
    let bytes = std::fs::read(batch.join("batch.json")).unwrap();
    let hex: String = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    std::fs::write(batch.join("batch.sha256"), hex + "\n").unwrap();
}

#[test]
fn an_edited_truncated_or_unsealed_batch_record_is_computed_again() {
    let reference = reference();
    let dir = three_batches("records");
    let b = |first: usize| dir.join(format!(".batches/{first:08}"));
    // A table's name changed (its rows would have been left out of ldd/), a count raised (the
    // run said "55 ok of 54"), the record cut short (exit 1 "unreadable batch record").
    edit(&b(0).join("batch.json"), "\"ldd\"", "\"lde\"");
    edit(&b(4).join("batch.json"), "\"ok\":4", "\"ok\":5");
    let rec = std::fs::read(b(8).join("batch.json")).unwrap();
    std::fs::write(b(8).join("batch.json"), &rec[..rec.len() / 2]).unwrap();
    let o = resume(&dir);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    for first in [0, 4, 8] {
        assert!(
            t.contains(&format!(
                "{:08} is damaged: its record batch.json does not match the checksum",
                first
            )),
            "{first}: {t}"
        );
    }
    assert!(!t.contains("resuming:"), "no batch was sound: {t}");
    assert_same_results(&reference, &dir);

    // Resealed edits: the record's own checks. The checksums emptied (which turned the check
    // of the tables off) and a count raised.
    let dir = three_batches("resealed");
    let b = |first: usize| dir.join(format!(".batches/{first:08}"));
    let rec = std::fs::read_to_string(b(0).join("batch.json")).unwrap();
    let at = rec.find("\"sha256\":[").unwrap() + "\"sha256\":[".len();
    let end = at + rec[at..].find("]]").unwrap() + 1;
    std::fs::write(
        b(0).join("batch.json"),
        format!("{}{}", &rec[..at], &rec[end..]),
    )
    .unwrap();
    reseal(&b(0));
    edit(&b(4).join("batch.json"), "\"ok\":4", "\"ok\":3");
    edit(&b(4).join("batch.json"), "\"failed\":0", "\"failed\":1");
    reseal(&b(4));
    let o = resume(&dir);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("00000000 is damaged: its record lists cases.parquet without a checksum"),
        "{t}"
    );
    assert!(
        t.contains("00000004 is damaged: its record has 4 HSS summaries for 3 ok cases"),
        "{t}"
    );
    // The sound batch is kept: 4 of 36 cases.
    assert!(t.contains("resuming: 4 of 36 cases"), "{t}");
    assert_same_results(&reference, &dir);
}

#[test]
fn a_copied_or_duplicated_batch_and_a_lost_manifest_recompute_only_what_is_bad() {
    let reference = reference();
    // A batch folder copied under another batch's name: its record names its own first case.
    let dir = three_batches("copied");
    copy_dir(
        &dir.join(".batches/00000004"),
        &dir.join(".batches/00000012"),
    );
    let o = resume(&dir);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("00000012 is damaged: its record is of the batch from case 4 (a copied folder?), not 12"),
        "{t}"
    );
    assert!(t.contains("resuming: 12 of 36 cases"), "{t}");
    assert_same_results(&reference, &dir);

    // The copy renumbered and resealed: its cases are another batch's too. Before, every
    // batch was discarded ("run again with --overwrite").
    let dir = three_batches("duplicated");
    let copy = dir.join(".batches/00000012");
    copy_dir(&dir.join(".batches/00000004"), &copy);
    edit(&copy.join("batch.json"), "\"first\":4", "\"first\":12");
    reseal(&copy);
    let o = resume(&dir);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("00000012 (4 cases from LC0-DT1-ws11.4-s2) is damaged: its case LC0-DT1-ws11.4-s2 is in another batch too"),
        "{t}"
    );
    assert!(t.contains("resuming: 12 of 36 cases"), "{t}");
    assert_same_results(&reference, &dir);

    // The manifest lost: the batches are this run's, checked and kept (it was refused).
    let dir = three_batches("no-manifest");
    std::fs::remove_file(dir.join("_manifest.json")).unwrap();
    let o = resume(&dir);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains(
            "has batches but no readable _manifest.json: its 3 batches whose records are of this run are checked, and those that pass are kept"
        ),
        "{t}"
    );
    assert!(t.contains("resuming: 12 of 36 cases"), "{t}");
    assert_same_results(&reference, &dir);

    // ... but batches of another study are not taken for this one's, nor removed.
    let dir = three_batches("foreign");
    std::fs::remove_file(dir.join("_manifest.json")).unwrap();
    let mut args = STUDY.to_vec();
    args.extend([
        "--set",
        "study.duration_s=1.4",
        "--resume",
        dir.to_str().unwrap(),
    ]);
    let o = drivelanes(&args);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("is not of this run: it is of another study"),
        "{}",
        text(&o)
    );
    assert_eq!(committed_batches(&dir), 3);
}

#[test]
fn a_kill_before_the_first_manifest_resumes() {
    // The folder locked, its manifest not yet written: before, the journal existed already and
    // every resume (a requeued Slurm task's) was refused.
    let reference = reference();
    let dir = temp_path("before-manifest");
    let o = run_with(&["--out", dir.to_str().unwrap()], Some("folder"));
    assert!(killed(&o), "{}", text(&o));
    assert!(!dir.join("_manifest.json").exists());
    assert!(!dir.join(".batches").exists());
    let o = resume(&dir);
    assert!(o.status.success(), "{}", text(&o));
    assert_same_results(&reference, &dir);
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("_manifest.json")).unwrap()).unwrap()
}

/// A stopped run's manifest: stopped, not running, with the write that failed and the command
/// that resumes it.
fn assert_stopped_by_full_disk(dir: &Path, o: &Output) {
    assert_eq!(o.status.code(), Some(1), "{}", text(o));
    let m = manifest(dir);
    let st = m["status"].as_str().unwrap();
    assert!(st.starts_with("stopped after "), "{st}");
    assert!(st.contains("No space left on device"), "{st}");
    assert!(st.contains(".parquet"), "the file is named: {st}");
    assert!(st.contains(&format!("--resume {}", dir.display())), "{st}");
    assert!(text(o).contains(st), "said, not only written: {}", text(o));
}

#[test]
fn a_full_disk_stops_the_run_with_a_manifest_that_resumes() {
    let reference = reference();
    // Injected where a disk cannot be filled: a batch's table, then the merge.
    for point in ["write:2", "merge"] {
        let dir = temp_path("enospc");
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_drivelanes"));
        c.args(STUDY)
            .args(["--out", dir.to_str().unwrap()])
            .env("DRIVELANES_FAULT_ENOSPC", point);
        let o = c.output().unwrap();
        assert_stopped_by_full_disk(&dir, &o);
        let o = resume(&dir);
        assert!(o.status.success(), "{point}: {}", text(&o));
        assert_same_results(&reference, &dir);
    }
    // A real full disk, where a tmpfs can be mounted (root): the batches of a killed run on it,
    // then the disk filled to a few kB, less than a batch or a merge needs.
    let mnt = temp_path("tmpfs");
    std::fs::create_dir_all(&mnt).unwrap();
    let mounted = std::process::Command::new("mount")
        .args([
            "-t",
            "tmpfs",
            "-o",
            "size=8m",
            "tmpfs",
            mnt.to_str().unwrap(),
        ])
        .output()
        .is_ok_and(|o| o.status.success());
    if !mounted {
        eprintln!("no tmpfs could be mounted here: the full disk was injected only");
        return;
    }
    let dir = mnt.join("run");
    let o = run_with(&["--out", dir.to_str().unwrap()], Some("write:4"));
    assert!(killed(&o), "{}", text(&o));
    let free = |p: &Path| {
        let o = std::process::Command::new("df")
            .args(["--output=avail", "-B1", p.to_str().unwrap()])
            .output()
            .unwrap();
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .nth(1)
            .unwrap()
            .trim()
            .parse::<u64>()
            .unwrap()
    };
    let filler = mnt.join("filler");
    std::fs::write(&filler, vec![0u8; (free(&mnt) - 12 * 1024) as usize]).unwrap();
    let o = resume(&dir);
    let _ = std::fs::remove_file(&filler);
    assert_stopped_by_full_disk(&dir, &o);
    let o = resume(&dir);
    assert!(o.status.success(), "{}", text(&o));
    assert_same_results(&reference, &dir);
    let _ = std::process::Command::new("umount").arg(&mnt).status();
}

#[test]
fn an_empty_lock_is_refused_while_young_and_taken_over_when_old() {
    let reference = reference();
    let dir = three_batches("empty-lock");
    // Another writer between its create and its write, where hard links are missing.
    std::fs::write(dir.join(".lock"), "").unwrap();
    let o = resume(&dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("is being taken by another process"),
        "{}",
        text(&o)
    );
    assert_eq!(committed_batches(&dir), 3, "the journal is untouched");
    // A minute old, it is a writer that died between the two.
    let old = std::time::SystemTime::now() - std::time::Duration::from_secs(60);
    std::fs::File::options()
        .write(true)
        .open(dir.join(".lock"))
        .unwrap()
        .set_modified(old)
        .unwrap();
    let o = resume(&dir);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("took over an unreadable lock file"),
        "{}",
        text(&o)
    );
    assert_same_results(&reference, &dir);
}
