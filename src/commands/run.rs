//! `drivelanes run`: a study run into its folder, the closing summary printed, and with
//! `--report` the modal analysis and the report after it.

use super::args;
use crate::error::{Error, Result};
use crate::pipeline::{self, RunOptions};
use crate::scenario;
use std::path::PathBuf;
use std::process::ExitCode;

/// The exit status of a run that finished with cases that failed, diverged or left a physical
/// bound: its tables are whole, but a batch system or a pipeline must not take it for a clean run.
pub const CASES_NOT_OK: u8 = 3;

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// A scenario file, or the name of an embedded scenario (see `drivelanes scenarios`).
    pub scenario: Option<String>,
    /// Output folder (default: results/<study>/<UTC timestamp>/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace the results in a non-empty --out folder.
    #[arg(long)]
    pub overwrite: bool,
    /// auto: a hardware GPU if there is one, else the CPU; gpu: a GPU or an error.
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: args::BackendArg,
    /// Use the adapter whose name contains this, software ones included (e.g. llvmpipe);
    /// see `drivelanes adapters`.
    #[arg(long)]
    pub adapter: Option<String>,
    /// Default: f64 on the CPU and on data-centre GPUs with full-rate SHADER_F64, otherwise f32.
    #[arg(long, value_enum)]
    pub precision: Option<args::PrecisionArg>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run a subset: case ids or axis=value terms, e.g. `design=LC1,variant=DT1`.
    #[arg(long)]
    pub cases: Option<String>,
    /// Cases whose time series are written: a filter like --cases, or `all`.
    #[arg(long)]
    pub series: Option<String>,
    /// Override a study key, e.g. --set study.duration_s=10 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = crate::scenario::parse_override)]
    pub set: Vec<(String, String)>,
    /// No progress bar, no progress lines and no notices.
    #[arg(long, short)]
    pub quiet: bool,
    /// Off a terminal (piped, or in a batch system's log), a progress line to stderr every
    /// SECONDS from the start: cases done, lane-steps/s and the time left. 0: at every update.
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0, allow_negative_numbers = true, value_parser = args::zero_or_more)]
    pub progress_every: f64,
    /// Run part I of N (1 <= I <= N) of the case matrix into the run folder (--out, or
    /// results/<study>/sharded-<hash>-of-N/), as `part=I/` in each table's folder;
    /// `drivelanes aggregate RUN` then weights the parts together.
    #[arg(long, value_name = "I/N", value_parser = args::parse_shard)]
    pub shard: Option<(u32, u32)>,
    /// Resume the run in folder RUN (in place of --out): keep every batch it wrote
    /// completely, compute the rest. Give the same scenario, --set, --cases, --series and
    /// --shard as the first time. A folder with nothing in it yet starts from the beginning.
    #[arg(long, value_name = "RUN", conflicts_with_all = ["out", "overwrite"])]
    pub resume: Option<PathBuf>,
    /// At the end, analyse the study's modes into RUN/modal/ and write RUN/report.html
    /// (see `drivelanes report`). Not with --shard: report the aggregated run instead.
    #[arg(long, conflicts_with = "shard")]
    pub report: bool,
    /// Add seeds, one at a time after the study's `matrix.seeds` (at least 3), until the
    /// paired 95 % interval of every headline change of the verdict spans less than PCT
    /// percentage points, or --max-seeds are run (the same as --set
    /// matrix.target_ci_pct=PCT). The manifest records how it stopped.
    #[arg(long, value_name = "PCT", conflicts_with = "shard", allow_negative_numbers = true, value_parser = args::positive_number)]
    pub target_ci: Option<f64>,
    /// The most seeds --target-ci may run (default four times `matrix.seeds`; the same as
    /// --set matrix.max_seeds=N).
    #[arg(long, value_name = "N", requires = "target_ci")]
    pub max_seeds: Option<u32>,
    /// Print the closing summary as JSON on stdout (counts, rate, HSS table, verdict).
    #[arg(long)]
    pub json: bool,
}

pub fn command(a: RunArgs) -> Result<ExitCode> {
    if !(a.progress_every >= 0.0 && a.progress_every < 1e9) {
        return Err(Error::Usage(format!(
            "--progress-every is {}; give seconds, 0 or more",
            a.progress_every
        )));
    }
    // Study keys, so that the scenario hash, the manifest and --resume know them.
    let mut set = a.set;
    if let Some(t) = a.target_ci {
        set.push(("matrix.target_ci_pct".into(), t.to_string()));
    }
    if let Some(n) = a.max_seeds {
        set.push(("matrix.max_seeds".into(), n.to_string()));
    }
    let opts = RunOptions {
        scenario: a.scenario,
        resume: a.resume.is_some(),
        out: a.resume.or(a.out),
        overwrite: a.overwrite,
        backend: a.backend.into(),
        adapter: a.adapter,
        precision: a.precision.map(Into::into),
        threads: a.threads,
        cases: a.cases,
        series: a.series,
        overrides: set,
        quiet: a.quiet,
        progress_every_s: Some(a.progress_every),
        command: std::env::args().collect(),
        results_root: PathBuf::from("results"),
        shard: a.shard,
    };
    // Ctrl-C, a scheduler's SIGTERM or a closed terminal stops the run between batches,
    // its results kept and its manifest saying how to resume.
    pipeline::signals::install();
    let s = pipeline::run(&opts)?;
    let not_ok = s.counts.not_ok();
    if a.json {
        let mut v = s.to_json();
        if a.report && !s.already_complete {
            v["report"] = serde_json::json!(write_report(&opts, &s)?.path);
        }
        println!("{v}");
    } else {
        if s.already_complete {
            println!(
                "{} is already complete; nothing to resume (pass --out {} --overwrite to run it again)",
                s.out.describe(),
                opts.out.as_deref().unwrap_or(s.out.root()).display()
            );
            return Ok(ExitCode::SUCCESS);
        }
        print!("{}", s.text());
        if a.report {
            let r = write_report(&opts, &s)?;
            println!();
            println!("{r}");
        }
    }
    if not_ok > 0 {
        eprintln!(
            "warning: {not_ok} of {} cases are not ok ({} failed, {} diverged, {} nonphysical): the cases table's status says why and when; they are left out of the lifetime (exit status 3)",
            s.counts.total, s.counts.failed, s.counts.diverged, s.counts.nonphysical
        );
    }
    Ok(if not_ok > 0 {
        ExitCode::from(CASES_NOT_OK)
    } else {
        ExitCode::SUCCESS
    })
}

/// The modal analysis into RUN/modal/ (cheap next to the run; the report draws its Campbell
/// diagram from it), then RUN/report.html.
fn write_report(opts: &RunOptions, s: &pipeline::RunSummary) -> Result<crate::report::Report> {
    let study = opts
        .scenario
        .as_deref()
        .unwrap_or(scenario::DEFAULT_SCENARIO);
    super::modal::modal(
        study,
        &opts.overrides,
        None,
        Some(&s.out.root().join("modal")),
        5.0,
    )?;
    crate::report::report(s.out.root(), None)
}
