//! docs/guide.md, executed: every command of its `sh` blocks and every `python` block, in order,
//! in one empty folder, so that the guide cannot drift from the tool. Studies are cut to 0.2 s
//! (0.1 s of record) by `--set` on every command that takes one; everything else runs as written.

mod common;

use common::*;
use std::path::Path;

/// The fenced blocks of a Markdown text: (language, body).
fn blocks(text: &str) -> Vec<(String, String)> {
    let mut out = vec![];
    let mut open: Option<(String, String)> = None;
    for line in text.lines() {
        match (&mut open, line.strip_prefix("```")) {
            (None, Some(lang)) => open = Some((lang.trim().to_string(), String::new())),
            (Some(_), Some(_)) => out.push(open.take().unwrap()),
            (Some((_, body)), None) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, None) => {}
        }
    }
    out
}

/// The commands that take `--set`: cut to 0.2 s.
const CUT: [&str; 4] = ["run", "check", "modal", "slurm"];

#[test]
fn every_command_of_the_guide_runs_as_written() {
    let guide =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/guide.md"))
            .unwrap();
    let dir = temp_path("guide");
    std::fs::create_dir_all(&dir).unwrap();
    // The guide's decoupled study is the repository's file, by its path there.
    std::os::unix::fs::symlink(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios"),
        dir.join("scenarios"),
    )
    .unwrap();
    let has_python = python_with("pandas, pyarrow").is_some();
    let mut commands = 0;
    for (lang, body) in blocks(&guide) {
        match lang.as_str() {
            "sh" => {
                for line in body.lines() {
                    let line = line.split(" #").next().unwrap().trim();
                    if line.is_empty() {
                        continue;
                    }
                    let mut words = line.split_whitespace();
                    assert_eq!(words.next(), Some("drivelanes"), "a guide command: {line}");
                    let mut args: Vec<&str> = words.collect();
                    if CUT.contains(&args[0]) {
                        args.extend([
                            "--set",
                            "study.duration_s=0.2",
                            "--set",
                            "study.transient_s=0.1",
                        ]);
                    }
                    if args[0] == "run" {
                        args.push("-q");
                    }
                    let o = std::process::Command::new(env!("CARGO_BIN_EXE_drivelanes"))
                        .args(&args)
                        .current_dir(&dir)
                        .output()
                        .unwrap();
                    assert!(o.status.success(), "`{line}` failed:\n{}", text(&o));
                    commands += 1;
                }
            }
            "python" if has_python => {
                let o = std::process::Command::new("python3")
                    .args(["-c", &body])
                    .current_dir(&dir)
                    .output()
                    .unwrap();
                assert!(
                    o.status.success(),
                    "the guide's python failed:\n{body}\n{}",
                    text(&o)
                );
            }
            _ => {}
        }
    }
    assert!(commands >= 15, "{commands} commands");
    // What the guide says the commands leave.
    for made in [
        "runs/ripple/report.html",
        "runs/ripple/lifetime/data.parquet",
        "runs/ripple-ci/_manifest.json",
        "mystudy/nrel5mw-ripple.toml",
        "runs/modal-soft/modes",
        "runs/decoupled/lifetime/data.parquet",
        "runs/sharded/lifetime/data.parquet",
        "runs/sharded/drivelanes-slurm.sh",
        "runs/lifetime/fleet/data.parquet",
    ] {
        assert!(dir.join(made).exists(), "the guide's {made} is missing");
    }
}
