//! One writer per run folder (or per part of a sharded one): `.lock` in its state folder holds
//! the writer's PID, host and start, created exclusively (O_EXCL), so that a second run, resume
//! or `--overwrite` of a folder in use is refused with the holder named instead of tearing the
//! journal under it. A lock whose process is gone (same host, no such PID) is stale and taken
//! over; one from another host cannot be checked and is left to the user.
//!
//! The lock appears whole or not at all: its text is written to a file of this process's own
//! and hard-linked to `.lock`, which fails if `.lock` exists, so no reader ever finds it empty
//! (an empty lock, read between another writer's create and write, would pass for stale).
//! Where hard links are missing the lock is created and then written; an unreadable lock
//! younger than a few seconds is then taken for one being written, and refused.

use crate::error::{Error, Result};
use std::io::Write as _;
use std::path::{Path, PathBuf};

pub const FILE: &str = ".lock";

/// The held lock; dropping it removes the file if it is still this process's.
pub struct RunLock {
    path: PathBuf,
    mine: String,
}

fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

/// (pid, host, started) of a lock file's text.
fn holder(text: &str) -> Option<(u32, String, String)> {
    let field = |k: &str| {
        text.split_whitespace()
            .find_map(|w| w.strip_prefix(k).map(str::to_string))
    };
    Some((
        field("pid=")?.parse().ok()?,
        field("host=")?,
        field("started=")?,
    ))
}

/// Seconds an unreadable lock is taken for one being written rather than a dead writer's.
const UNWRITTEN_GRACE_S: u64 = 10;

/// Whether the file at `path` was modified less than `UNWRITTEN_GRACE_S` ago.
fn just_created(path: &Path) -> bool {
    std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok())
        .is_some_and(|age| age.as_secs() < UNWRITTEN_GRACE_S)
}

fn alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

impl RunLock {
    /// Takes the lock of state folder `dir` (created already); with it, the description of a
    /// stale lock it took over, for a notice.
    pub fn take(dir: &Path, describe: &str) -> Result<(RunLock, Option<String>)> {
        let path = dir.join(FILE);
        let mine = format!(
            "pid={} host={} started={}\n",
            std::process::id(),
            host(),
            super::clock::utc_now().1
        );
        let mut took_over = None;
        // Its own draft per call: two takes of one process (a test's threads) must not share it.
        static TAKES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let take = TAKES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let draft = dir.join(format!("{FILE}.{}-{take}.draft", std::process::id()));
        std::fs::write(&draft, mine.as_bytes()).map_err(|e| Error::output(&draft, e))?;
        for _ in 0..2 {
            match publish(&draft, &path, &mine) {
                Ok(()) => {
                    let _ = std::fs::remove_file(&draft);
                    return Ok((RunLock { path, mine }, took_over));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    if holder(&text).is_none() && just_created(&path) {
                        // An unreadable lock this young is another writer's between its create
                        // and its write (where hard links are missing): not stale.
                        let _ = std::fs::remove_file(&draft);
                        return Err(Error::Usage(format!(
                            "{describe} is being taken by another process ({} was created less than {UNWRITTEN_GRACE_S} s ago and is not yet written); try again, or, if no process writes it, remove it",
                            path.display(),
                        )));
                    }
                    match holder(&text) {
                        Some((pid, h, started)) if h != host() || alive(pid) => {
                            let _ = std::fs::remove_file(&draft);
                            return Err(Error::Usage(format!(
                                "{describe} is being written by process {pid} on host {h} (since {started}); wait for it to end, or, if it is gone, remove {}",
                                path.display()
                            )));
                        }
                        // Gone, or a lock file its writer never finished: stale.
                        stale => {
                            took_over = Some(match stale {
                                Some((pid, h, started)) => format!(
                                    "took over the stale lock of process {pid} on {h} (since {started}), which has ended"
                                ),
                                None => "took over an unreadable lock file".to_string(),
                            });
                            std::fs::remove_file(&path).map_err(|e| Error::output(&path, e))?;
                        }
                    }
                }
                Err(e) => {
                    let _ = std::fs::remove_file(&draft);
                    return Err(Error::output(&path, e));
                }
            }
        }
        let _ = std::fs::remove_file(&draft);
        Err(Error::Usage(format!(
            "{describe}: another process took its lock ({}) as this one took over a stale one; try again",
            path.display()
        )))
    }
}

/// Puts the lock in place whole: a hard link of the written draft, which fails with
/// `AlreadyExists` where a lock is. A file system without hard links gets an exclusive create
/// and one write instead.
fn publish(draft: &Path, path: &Path, text: &str) -> std::io::Result<()> {
    match std::fs::hard_link(draft, path) {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(e),
        Err(_) => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(path)?;
            f.write_all(text.as_bytes())
        }
        ok => ok,
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        if std::fs::read_to_string(&self.path).ok().as_deref() == Some(self.mine.as_str()) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_lock_refuses_and_a_dead_one_is_taken_over() {
        let dir = std::env::temp_dir().join(format!("drivelanes-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (held, stale) = RunLock::take(&dir, "R").unwrap();
        assert!(stale.is_none());
        // This process holds it: alive, same host.
        let e = RunLock::take(&dir, "R").err().expect("refused").to_string();
        assert!(
            e.contains(&format!("process {}", std::process::id())),
            "{e}"
        );
        drop(held);
        assert!(!dir.join(FILE).exists());
        // A PID above the kernel's limit (2^22) is no process.
        std::fs::write(
            dir.join(FILE),
            format!("pid=99999999 host={} started=then\n", host()),
        )
        .unwrap();
        let (_lock, stale) = RunLock::take(&dir, "R").unwrap();
        assert!(stale.unwrap().contains("process 99999999"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn writers_racing_for_a_free_folder_get_one_lock() {
        // Eight writers at once, two hundred times: a lock read while another writer had
        // created it but not yet written it passed for stale, and two writers held the folder.
        let dir = std::env::temp_dir().join(format!("drivelanes-race-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for round in 0..200 {
            let barrier = std::sync::Barrier::new(8);
            let held: Vec<Option<RunLock>> = std::thread::scope(|s| {
                let handles: Vec<_> = (0..8)
                    .map(|_| {
                        s.spawn(|| {
                            barrier.wait();
                            RunLock::take(&dir, "R").ok().map(|(l, _)| l)
                        })
                    })
                    .collect();
                handles.into_iter().map(|h| h.join().unwrap()).collect()
            });
            let winners = held.iter().filter(|l| l.is_some()).count();
            assert_eq!(winners, 1, "round {round}: {winners} writers hold the lock");
            drop(held);
            assert!(!dir.join(FILE).exists(), "round {round}");
        }
        // No draft is left behind.
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
