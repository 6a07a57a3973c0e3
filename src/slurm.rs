//! `drivelanes slurm`: a Slurm job array that runs a study's shards, one array task each, and an
//! aggregation job that waits for them. Slurm distributes; drivelanes partitions (the shards are
//! deterministic) and merges (`aggregate`).

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

pub struct SlurmJob {
    pub run_dir: PathBuf,
    pub array_script: PathBuf,
    pub aggregate_script: PathBuf,
    pub array_text: String,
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

/// Writes the two scripts into the run folder. `scenario` is a path (made absolute) or an
/// embedded name; `overrides` are passed on as `--set`.
pub fn write_scripts(
    scenario: &str,
    overrides: &[(String, String)],
    shards: u32,
    run_dir: &Path,
    cpus_per_task: u32,
) -> Result<SlurmJob> {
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
    let array_text = format!(
        "#!/bin/bash
# drivelanes study {scenario}: {shards} shards as a Slurm job array, one part each.
# A part resumes where it stopped (a killed, timed-out or requeued task keeps its written
# batches); rerun failed parts with: sbatch --array=I,J {array}
#SBATCH --job-name=drivelanes
#SBATCH --array=1-{shards}
#SBATCH --cpus-per-task={cpus_per_task}
#SBATCH --output={out}/slurm-%A_%a.out
set -euo pipefail
exec {exe} run {scenario_q} --shard \"${{SLURM_ARRAY_TASK_ID}}/{shards}\" --resume {run_q} --threads {cpus_per_task} --quiet{sets}
",
        array = quote(&run_dir.join("drivelanes-slurm.sh").display().to_string()),
        out = quote(&run),
        exe = quote(&exe.display().to_string()),
        scenario_q = quote(&scenario),
        run_q = quote(&run),
    );
    let aggregate_text = format!(
        "#!/bin/bash
# Weights the {shards} parts of {run} together once every array task has succeeded.
#SBATCH --job-name=drivelanes-aggregate
#SBATCH --output={out}/slurm-aggregate-%j.out
set -euo pipefail
exec {exe} aggregate {run_q}
",
        out = quote(&run),
        exe = quote(&exe.display().to_string()),
        run_q = quote(&run),
    );
    let array_script = run_dir.join("drivelanes-slurm.sh");
    let aggregate_script = run_dir.join("drivelanes-aggregate.sh");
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

/// Submits the array, then the aggregation as a job that runs after every task succeeded;
/// returns both job ids.
pub fn submit(job: &SlurmJob) -> Result<(String, String)> {
    let sbatch = |args: &[&str]| -> Result<String> {
        let o = std::process::Command::new("sbatch")
            .args(args)
            .output()
            .map_err(|e| {
                Error::Usage(format!("cannot run sbatch (is Slurm installed here?): {e}"))
            })?;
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
    };
    let array = sbatch(&["--parsable", &job.array_script.display().to_string()])?;
    let after = format!("--dependency=afterok:{array}");
    let aggregate = sbatch(&[
        "--parsable",
        &after,
        &job.aggregate_script.display().to_string(),
    ])?;
    Ok((array, aggregate))
}
