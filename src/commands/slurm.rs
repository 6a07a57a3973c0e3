//! `drivelanes slurm`: a Slurm job array that runs a study's shards, one array task each, and an
//! aggregation job that runs after all of them. Slurm distributes; drivelanes partitions (the
//! shards are deterministic) and merges (`aggregate`). `--resubmit` sends only the parts that
//! did not complete, which resume where they stopped.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The array script's name in the run folder: `--resubmit` reads the shard count back from it.
pub const ARRAY_SCRIPT: &str = "drivelanes-slurm.sh";
pub const AGGREGATE_SCRIPT: &str = "drivelanes-aggregate.sh";

pub struct SlurmJob {
    pub run_dir: PathBuf,
    pub array_script: PathBuf,
    pub aggregate_script: PathBuf,
    pub array_text: String,
}

/// What the scripts ask Slurm for, besides the array itself.
#[derive(Debug, Clone, Default)]
pub struct Sbatch {
    /// Each array task's wall-time limit, in a form sbatch takes (`MM`, `HH:MM:SS`, `D-HH:MM`).
    pub time: String,
    pub partition: Option<String>,
    pub account: Option<String>,
    /// Memory per node, as sbatch takes it (`4G`).
    pub mem: Option<String>,
    pub qos: Option<String>,
    /// Any other sbatch option for the array's tasks, each one `#SBATCH` line
    /// (`--constraint=avx512`).
    pub extra: Vec<String>,
    /// A progress line in each task's log at most this often.
    pub progress_every_s: f64,
}

/// A word for bash, single-quoted unless it is plainly safe.
fn quote(s: &str) -> String {
    if !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// A task's wall-time limit from `check`'s estimate of the whole study on this machine: its
/// share per shard, doubled (the compute nodes may be slower than the machine that estimated,
/// and a task also writes its tables), plus 10 minutes for start-up and the merge, in whole
/// minutes as `D-HH:MM:00`.
pub fn time_limit(expected_wall_s: f64, shards: u32) -> String {
    let minutes = (2.0 * expected_wall_s / f64::from(shards.max(1)) / 60.0).ceil() as u64 + 10;
    format!(
        "{}-{:02}:{:02}:00",
        minutes / 1440,
        minutes / 60 % 24,
        minutes % 60
    )
}

/// Checks what is passed to sbatch: values without white space or quotes (a `#SBATCH` line is
/// not parsed by a shell), options starting with `-`.
pub fn check_sbatch(o: &Sbatch) -> Result<()> {
    let plain = |flag: &str, v: &str| -> Result<()> {
        if v.is_empty() || v.chars().any(|c| c.is_whitespace() || "'\"#\\".contains(c)) {
            return Err(Error::Usage(format!(
                "{flag} `{v}`: give one word without spaces, quotes or `#`, as sbatch takes it"
            )));
        }
        Ok(())
    };
    plain("--time", &o.time)?;
    if !o
        .time
        .chars()
        .all(|c| c.is_ascii_digit() || c == ':' || c == '-')
    {
        return Err(Error::Usage(format!(
            "--time `{}`: sbatch takes MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS",
            o.time
        )));
    }
    for (flag, v) in [
        ("--partition", &o.partition),
        ("--account", &o.account),
        ("--mem", &o.mem),
        ("--qos", &o.qos),
    ] {
        if let Some(v) = v {
            plain(flag, v)?;
        }
    }
    for x in &o.extra {
        if !x.starts_with('-') || x.contains(['\n', '#']) {
            return Err(Error::Usage(format!(
                "--sbatch `{x}`: give one sbatch option as it would follow `#SBATCH`, e.g. \
                 --sbatch=--constraint=avx512"
            )));
        }
    }
    Ok(())
}

/// `#SBATCH` lines of both scripts: time, partition, account, memory, QOS; `extra` only for the
/// array's tasks (an option such as --hold or --begin is meant for them, not for the
/// aggregation that waits on them).
fn sbatch_lines(o: &Sbatch, with_extra: bool) -> String {
    let mut lines = format!("#SBATCH --time={}\n", o.time);
    for (flag, v) in [
        ("partition", &o.partition),
        ("account", &o.account),
        ("mem", &o.mem),
        ("qos", &o.qos),
    ] {
        if let Some(v) = v {
            lines.push_str(&format!("#SBATCH --{flag}={v}\n"));
        }
    }
    for x in o.extra.iter().filter(|_| with_extra) {
        lines.push_str(&format!("#SBATCH {x}\n"));
    }
    lines
}

/// Seconds before its time limit that Slurm sends a task's drivelanes SIGTERM (`--signal`):
/// it stops within seconds of the signal, and the rest is for merging the batches it wrote and
/// writing the manifest that `--resubmit` resumes from, on a slow shared file system.
pub const SIGNAL_LEAD_S: u32 = 120;

/// The two sbatch commands that submit the array and then the aggregation after it, for a
/// user who submits by hand.
pub fn by_hand(array_script: &Path, aggregate_script: &Path) -> String {
    format!(
        "jid=$(sbatch --parsable {}) && sbatch --dependency=afterany:${{jid%%;*}} {}",
        quote(&array_script.display().to_string()),
        quote(&aggregate_script.display().to_string())
    )
}

/// Memory as sbatch's `--mem` takes it (`4G`, `500M`, `1T`, a bare number in MB), in bytes.
fn mem_bytes(mem: &str) -> Option<u64> {
    let (digits, unit) = match mem.find(|c: char| !c.is_ascii_digit()) {
        Some(i) => mem.split_at(i),
        None => (mem, "M"),
    };
    let n: u64 = digits.parse().ok()?;
    let scale: u64 = match unit.to_ascii_uppercase().as_str() {
        "K" => 1 << 10,
        "M" => 1 << 20,
        "G" => 1 << 30,
        "T" => 1 << 40,
        _ => return None,
    };
    n.checked_mul(scale)
}

/// Refuses a `--mem` that cannot hold a batch of the study, as `check` estimates it.
fn check_memory(mem: &str, batch_bytes: u64) -> Result<()> {
    let bytes = mem_bytes(mem).ok_or_else(|| {
        Error::Usage(format!(
            "--mem `{mem}`: give a number with K, M, G or T (e.g. 8G), as sbatch takes it"
        ))
    })?;
    // 0 is sbatch's "all of the node's memory".
    if bytes != 0 && bytes < batch_bytes {
        return Err(Error::Usage(format!(
            "--mem {mem} ({bytes} bytes) is less than one batch of this study needs ({batch_bytes} bytes, `drivelanes check`'s estimate); give more, or a smaller run.batch_lanes"
        )));
    }
    Ok(())
}

/// Writes the two scripts into the run folder. `scenario` is a path (made absolute) or an
/// embedded name; `overrides` are passed on as `--set`. Each task runs with the CPUs Slurm gives
/// it (`$SLURM_CPUS_PER_TASK`, `cpus_per_task` where it is unset) and logs progress lines.
pub fn write_scripts(
    scenario: &str,
    overrides: &[(String, String)],
    shards: u32,
    run_dir: &Path,
    cpus_per_task: u32,
    options: &Sbatch,
) -> Result<SlurmJob> {
    check_sbatch(options)?;
    let exe = std::env::current_exe()
        .map_err(|e| Error::Usage(format!("cannot find the drivelanes binary: {e}")))?;
    let scenario = if Path::new(scenario).exists() {
        std::fs::canonicalize(scenario)
            .map_err(|e| Error::output(scenario, e))?
            .display()
            .to_string()
    } else {
        scenario.to_string()
    };
    std::fs::create_dir_all(run_dir).map_err(|e| Error::output(run_dir, e))?;
    let run_dir = std::fs::canonicalize(run_dir).map_err(|e| Error::output(run_dir, e))?;
    let run = run_dir.display().to_string();
    let sets: String = overrides
        .iter()
        .map(|(k, v)| format!(" --set {}", quote(&format!("{k}={v}"))))
        .collect();
    let sbatch = sbatch_lines(options, true);
    let array_text = format!(
        "#!/bin/bash
# drivelanes study {scenario}: {shards} shards as a Slurm job array, one part each.
# A part resumes where it stopped (a killed, timed-out or requeued task keeps its written
# batches); resubmit the parts that did not complete with: drivelanes slurm --resubmit {run_q}
# By hand, the aggregation after it: {by_hand}
#SBATCH --job-name=drivelanes
#SBATCH --array=1-{shards}
#SBATCH --cpus-per-task={cpus_per_task}
#SBATCH --output={out}/slurm-%A_%a.out
# SIGTERM {lead} s before the time limit, to the batch step that drivelanes replaces (exec):
# it stops within seconds and writes a manifest that resumes.
#SBATCH --signal=B:TERM@{lead}
{sbatch}set -euo pipefail
exec {exe} run {scenario_q} --shard \"${{SLURM_ARRAY_TASK_ID}}/{shards}\" --resume {run_q} --threads \"${{SLURM_CPUS_PER_TASK:-{cpus_per_task}}}\" --progress-every {every}{sets}
",
        out = quote(&run),
        exe = quote(&exe.display().to_string()),
        scenario_q = quote(&scenario),
        run_q = quote(&run),
        every = options.progress_every_s,
        lead = SIGNAL_LEAD_S,
        by_hand = by_hand(&run_dir.join(ARRAY_SCRIPT), &run_dir.join(AGGREGATE_SCRIPT)),
    );
    let aggregate_text = format!(
        "#!/bin/bash
# Weights the {shards} parts of {run} together once every array task has ended (afterany): it
# fails, naming the parts, where one did not complete.
#SBATCH --job-name=drivelanes-aggregate
#SBATCH --output={out}/slurm-aggregate-%j.out
{sbatch}set -uo pipefail
{exe} aggregate {run_q} || {{
    echo \"drivelanes: not aggregated; resubmit the parts that did not complete with: drivelanes slurm --resubmit {run_q}\" >&2
    exit 1
}}
",
        out = quote(&run),
        exe = quote(&exe.display().to_string()),
        run_q = quote(&run),
        sbatch = sbatch_lines(options, false),
    );
    let array_script = run_dir.join(ARRAY_SCRIPT);
    let aggregate_script = run_dir.join(AGGREGATE_SCRIPT);
    for (p, t) in [
        (&array_script, &array_text),
        (&aggregate_script, &aggregate_text),
    ] {
        std::fs::write(p, t).map_err(|e| Error::output(p, e))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755));
        }
    }
    Ok(SlurmJob {
        run_dir,
        array_script,
        aggregate_script,
        array_text,
    })
}

fn sbatch(args: &[&str]) -> Result<String> {
    let o = std::process::Command::new("sbatch")
        .args(args)
        .output()
        .map_err(|e| Error::Usage(format!("cannot run sbatch (is Slurm installed here?): {e}")))?;
    if !o.status.success() {
        return Err(Error::Usage(format!(
            "sbatch {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&o.stderr).trim()
        )));
    }
    // --parsable prints `id` or `id;cluster`.
    Ok(String::from_utf8_lossy(&o.stdout)
        .trim()
        .split(';')
        .next()
        .unwrap_or("")
        .to_string())
}

/// Submits the array (all tasks, or only `tasks`), then the aggregation as a job that runs
/// after every task has ended, however it ended; returns both job ids.
pub fn submit(job: &SlurmJob, tasks: Option<&[u32]>) -> Result<(String, String)> {
    let array_flag = tasks.map(|t| {
        let list: Vec<String> = t.iter().map(u32::to_string).collect();
        format!("--array={}", list.join(","))
    });
    let script = job.array_script.display().to_string();
    let mut args = vec!["--parsable"];
    if let Some(a) = &array_flag {
        args.push(a);
    }
    args.push(&script);
    let array = sbatch(&args)?;
    let after = format!("--dependency=afterany:{array}");
    let aggregate = sbatch(&[
        "--parsable",
        &after,
        &job.aggregate_script.display().to_string(),
    ])?;
    Ok((array, aggregate))
}

/// Submits the aggregation alone, for a run whose parts are all complete.
pub fn submit_aggregation(job: &SlurmJob) -> Result<String> {
    sbatch(&["--parsable", &job.aggregate_script.display().to_string()])
}

/// The run folder's scripts as `write_scripts` left them, its shard count, and the parts that
/// did not complete (no manifest, or one that is not `complete`).
pub fn incomplete_parts(run: &Path) -> Result<(SlurmJob, u32, Vec<u32>)> {
    let array_script = run.join(ARRAY_SCRIPT);
    let text = std::fs::read_to_string(&array_script).map_err(|e| {
        Error::Usage(format!(
            "{} is not a folder `drivelanes slurm` wrote: cannot read {}: {e}",
            run.display(),
            array_script.display()
        ))
    })?;
    let shards = text
        .lines()
        .find_map(|l| l.strip_prefix("#SBATCH --array=1-"))
        .and_then(|n| n.trim().parse::<u32>().ok())
        .ok_or_else(|| {
            Error::Usage(format!(
                "{} has no `#SBATCH --array=1-N` line: was it edited?",
                array_script.display()
            ))
        })?;
    let mut todo = vec![];
    for i in 1..=shards {
        let part = crate::output::layout::RunFolder::part(run, i);
        let done = crate::output::manifest::read(&part.state_dir())
            .ok()
            .flatten()
            .is_some_and(|m| m.status.starts_with("complete"));
        if !done {
            todo.push(i);
        }
    }
    let job = SlurmJob {
        run_dir: run.to_path_buf(),
        array_script,
        aggregate_script: run.join(AGGREGATE_SCRIPT),
        array_text: text,
    };
    Ok((job, shards, todo))
}

/// `drivelanes slurm` as the command line gives it: declared once, here, for clap and the code.
#[derive(clap::Args, Debug)]
pub struct SlurmCommand {
    /// A scenario file, or the name of an embedded scenario (see `drivelanes scenarios`).
    #[arg(required_unless_present = "resubmit")]
    pub scenario: Option<String>,
    /// How many parts (array tasks) the case matrix is split into.
    #[arg(long, required_unless_present = "resubmit")]
    pub shards: Option<u32>,
    /// The run folder (default: results/<study>/sharded-<hash>-of-N/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// CPUs per array task; each task runs with $SLURM_CPUS_PER_TASK threads.
    #[arg(long, default_value_t = 4)]
    pub cpus_per_task: u32,
    /// Each task's wall-time limit as sbatch takes it (default: `check`'s estimate of a
    /// shard on this machine, doubled, plus 10 minutes).
    #[arg(long)]
    pub time: Option<String>,
    /// The Slurm partition for both jobs.
    #[arg(long)]
    pub partition: Option<String>,
    /// The account both jobs are charged to.
    #[arg(long)]
    pub account: Option<String>,
    /// Memory per node, as sbatch takes it (e.g. 8G).
    #[arg(long)]
    pub mem: Option<String>,
    /// The quality of service for both jobs.
    #[arg(long)]
    pub qos: Option<String>,
    /// Any other sbatch option for the array's tasks, e.g. --sbatch=--constraint=avx512
    /// (repeatable).
    #[arg(long = "sbatch", value_name = "OPTION", allow_hyphen_values = true)]
    pub sbatch: Vec<String>,
    /// A progress line in each task's log every SECONDS.
    #[arg(
        long = "progress-every",
        value_name = "SECONDS",
        default_value_t = 10.0
    )]
    pub progress_every_s: f64,
    /// Override a study key, e.g. --set study.duration_s=10 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = crate::scenario::parse_override)]
    pub set: Vec<(String, String)>,
    /// Submit the array and the aggregation with sbatch (else only write the scripts).
    #[arg(long)]
    pub submit: bool,
    /// A run folder `drivelanes slurm` wrote: submit its incomplete parts again (they resume)
    /// and a new aggregation job after them.
    #[arg(long, value_name = "RUN", conflicts_with_all = ["scenario", "shards", "out", "set", "submit"])]
    pub resubmit: Option<PathBuf>,
}

/// Writes (and with `submit` submits) the scripts of a study, or resubmits a run's incomplete
/// parts; what it did goes to stderr, the array script to stdout.
pub fn command(c: SlurmCommand) -> Result<std::process::ExitCode> {
    let SlurmCommand {
        scenario,
        shards,
        out,
        cpus_per_task,
        time,
        partition,
        account,
        mem,
        qos,
        sbatch,
        progress_every_s,
        set,
        submit: submit_now,
        resubmit,
    } = c;
    if let Some(run) = resubmit {
        let (job, n, todo) = incomplete_parts(&run)?;
        if todo.is_empty() {
            eprintln!(
                "all {n} parts of {} are complete; submitting the aggregation only",
                run.display()
            );
        } else {
            let list: Vec<String> = todo.iter().map(u32::to_string).collect();
            eprintln!(
                "resubmitting part(s) {} of {n} of {}",
                list.join(", "),
                run.display()
            );
        }
        let (array, aggregate) = if todo.is_empty() {
            let id = submit_aggregation(&job)?;
            (String::new(), id)
        } else {
            submit(&job, Some(&todo))?
        };
        if !array.is_empty() {
            eprintln!("submitted array job {array} and aggregation job {aggregate} (after it)");
        } else {
            eprintln!("submitted aggregation job {aggregate}");
        }
        return Ok(std::process::ExitCode::SUCCESS);
    }
    let (Some(scenario), Some(shards)) = (scenario, shards) else {
        return Err(Error::Usage(
            "give a scenario and --shards, or --resubmit RUN".into(),
        ));
    };
    if shards == 0 || cpus_per_task == 0 {
        return Err(Error::Usage(
            "--shards and --cpus-per-task must be at least 1".into(),
        ));
    }
    if !(progress_every_s >= 0.0 && progress_every_s < 1e9) {
        return Err(Error::Usage(format!(
            "--progress-every is {progress_every_s}; give seconds, 0 or more"
        )));
    }
    // Refuse a bad study now, not in every array task.
    let prep = crate::pipeline::prepare(Some(&scenario), &set, None, None)?;
    let time = match time {
        Some(t) => {
            if let Some(mem) = &mem {
                let r = crate::pipeline::check(Some(&scenario), &set, Some(1))?;
                check_memory(mem, r.batch_memory_bytes)?;
            }
            t
        }
        None => {
            // The tasks' CPUs are the cluster's, not this machine's: the estimate is timed on
            // as many of them as this machine has, and scaled to the task's count (lanes run
            // in parallel blocks, so the time falls as 1 / threads while blocks fill them).
            let here = std::thread::available_parallelism().map_or(1, |n| n.get());
            let timed = (cpus_per_task as usize).min(here);
            let r = crate::pipeline::check(Some(&scenario), &set, Some(timed))?;
            if let Some(mem) = &mem {
                check_memory(mem, r.batch_memory_bytes)?;
            }
            let task_s = r.expected_wall_s * timed as f64 / f64::from(cpus_per_task);
            let t = time_limit(task_s, shards);
            eprintln!(
                "--time {t}: this machine's estimate of the study, {:.0} s on {timed} thread(s), taken to {cpus_per_task} CPU(s) per task ({task_s:.0} s), over {shards} shards, doubled, plus 10 minutes (give --time to set it)",
                r.expected_wall_s
            );
            t
        }
    };
    let options = Sbatch {
        time,
        partition,
        account,
        mem,
        qos,
        extra: sbatch,
        progress_every_s: progress_every_s,
    };
    let run = out.unwrap_or_else(|| {
        PathBuf::from("results")
            .join(&prep.study.base.study.name)
            .join(format!(
                "sharded-{}-of-{shards}",
                &prep.study.hash[..12.min(prep.study.hash.len())]
            ))
    });
    let job = write_scripts(&scenario, &set, shards, &run, cpus_per_task, &options)?;
    print!("{}", job.array_text);
    eprintln!(
        "wrote {} and {} ({} cases in {shards} parts)",
        job.array_script.display(),
        job.aggregate_script.display(),
        prep.cases.len()
    );
    if !submit_now {
        eprintln!(
            "submit by hand, the aggregation after the array: {}",
            by_hand(&job.array_script, &job.aggregate_script)
        );
    }
    if submit_now {
        let (array, aggregate) = submit(&job, None)?;
        eprintln!("submitted array job {array} and aggregation job {aggregate} (after it)");
        eprintln!(
            "watch: squeue -j {array},{aggregate}; results: {}",
            job.run_dir.display()
        );
    }
    Ok(std::process::ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_limit_is_twice_the_share_plus_ten_minutes() {
        // 4 shards of a 2 h study: 30 min each, doubled, plus 10: 70 min.
        assert_eq!(time_limit(7200.0, 4), "0-01:10:00");
        // A tiny study still gets the 10 minutes; a long one crosses days.
        assert_eq!(time_limit(1.0, 1), "0-00:11:00");
        assert_eq!(time_limit(86_400.0, 1), "2-00:10:00");
    }

    #[test]
    fn sbatch_values_are_refused_where_a_script_would_misread_them() {
        let ok = Sbatch {
            time: "0-01:10:00".into(),
            partition: Some("debug".into()),
            extra: vec!["--constraint=avx512".into()],
            ..Default::default()
        };
        assert!(check_sbatch(&ok).is_ok());
        for bad in [
            Sbatch {
                time: "1 hour".into(),
                ..ok.clone()
            },
            Sbatch {
                time: "1h".into(),
                ..ok.clone()
            },
            Sbatch {
                partition: Some("a b".into()),
                ..ok.clone()
            },
            Sbatch {
                extra: vec!["constraint=x".into()],
                ..ok.clone()
            },
        ] {
            assert!(check_sbatch(&bad).is_err(), "{bad:?}");
        }
    }
}
