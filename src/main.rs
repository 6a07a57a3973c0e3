//! Command line: parse arguments, call the library, map errors to exit codes.

use clap::{Parser, Subcommand, ValueEnum};
use drivelanes::pipeline::{self, Backend, RunOptions};
use drivelanes::solve::Precision;
use drivelanes::{scenario, Error};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "drivelanes",
    version,
    about = "Monte Carlo and fatigue batch runner for wind-turbine drivetrain load studies",
    after_help = "Examples:
  drivelanes run                                   the default study (nrel5mw-ripple)
  drivelanes check nrel5mw-ripple                  validate and estimate the wall time
  drivelanes run study.toml --set matrix.seeds=8   a study file with one key changed
  drivelanes run --resume results/nrel5mw-ripple/2026-12-13T09-20-01Z
  drivelanes report results/nrel5mw-ripple/2026-12-13T09-20-01Z
  drivelanes rate shaft --series RUN/series --case LC0-DT1-ws8-s1 --channel hss_torque_nm -m 4

Exit status:
  0  done
  1  a run, device or file write failed (results already written are kept)
  2  bad input: the study, a flag or a file, with where and what is allowed; nothing written
  3  the run finished, but some cases failed, diverged or left their [guards] bounds
     (the cases table, RUN/cases, says which)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum BackendArg {
    Cpu,
    Gpu,
    Auto,
}

#[derive(Clone, Copy, ValueEnum)]
enum PrecisionArg {
    F64,
    F32,
}

#[derive(Subcommand)]
enum Command {
    /// Run a study and write its results as Parquet.
    Run {
        /// A scenario file, or the name of an embedded scenario (see `drivelanes scenarios`).
        scenario: Option<String>,
        /// Output folder (default: results/<study>/<UTC timestamp>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Replace the results in a non-empty --out folder.
        #[arg(long)]
        overwrite: bool,
        /// auto: a hardware GPU if there is one, else the CPU; gpu: a GPU or an error.
        #[arg(long, value_enum, default_value = "auto")]
        backend: BackendArg,
        /// Use the adapter whose name contains this, software ones included (e.g. llvmpipe);
        /// see `drivelanes adapters`.
        #[arg(long)]
        adapter: Option<String>,
        /// Default: f64 on the CPU and on data-centre GPUs with full-rate SHADER_F64, otherwise f32.
        #[arg(long, value_enum)]
        precision: Option<PrecisionArg>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Run a subset: case ids or axis=value terms, e.g. `design=LC1,variant=DT1`.
        #[arg(long)]
        cases: Option<String>,
        /// Cases whose time series are written: a filter like --cases, or `all`.
        #[arg(long)]
        series: Option<String>,
        /// Override a study key, e.g. --set study.duration_s=10 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = scenario::parse_override)]
        set: Vec<(String, String)>,
        /// No progress bar, no progress lines and no notices.
        #[arg(long, short)]
        quiet: bool,
        /// Off a terminal (piped, or in a batch system's log), a progress line to stderr every
        /// SECONDS from the start: cases done, lane-steps/s and the time left. 0: at every update.
        #[arg(long, value_name = "SECONDS", default_value_t = 10.0, allow_negative_numbers = true, value_parser = zero_or_more)]
        progress_every: f64,
        /// Run part I of N (1 <= I <= N) of the case matrix into the run folder (--out, or
        /// results/<study>/sharded-<hash>-of-N/), as `part=I/` in each table's folder;
        /// `drivelanes aggregate RUN` then weights the parts together.
        #[arg(long, value_name = "I/N", value_parser = parse_shard)]
        shard: Option<(u32, u32)>,
        /// Resume the run in folder RUN (in place of --out): keep every batch it wrote
        /// completely, compute the rest. Give the same scenario, --set, --cases, --series and
        /// --shard as the first time. A folder with nothing in it yet starts from the beginning.
        #[arg(long, value_name = "RUN", conflicts_with_all = ["out", "overwrite"])]
        resume: Option<PathBuf>,
        /// At the end, analyse the study's modes into RUN/modal/ and write RUN/report.html
        /// (see `drivelanes report`). Not with --shard: report the aggregated run instead.
        #[arg(long, conflicts_with = "shard")]
        report: bool,
        /// Add seeds, one at a time after the study's `matrix.seeds` (at least 3), until the
        /// paired 95 % interval of every headline change of the verdict spans less than PCT
        /// percentage points, or --max-seeds are run (the same as --set
        /// matrix.target_ci_pct=PCT). The manifest records how it stopped.
        #[arg(long, value_name = "PCT", conflicts_with = "shard", allow_negative_numbers = true, value_parser = positive_number)]
        target_ci: Option<f64>,
        /// The most seeds --target-ci may run (default four times `matrix.seeds`; the same as
        /// --set matrix.max_seeds=N).
        #[arg(long, value_name = "N", requires = "target_ci")]
        max_seeds: Option<u32>,
        /// Print the closing summary as JSON on stdout (counts, rate, HSS table, verdict).
        #[arg(long)]
        json: bool,
    },
    /// Write one self-contained HTML page of a run folder (or a sharded run after `aggregate`):
    /// study summary, lifetime damage chart and table, load-duration distributions, time traces
    /// and spectra of series cases, the Campbell diagram where RUN/modal/ holds a modal
    /// analysis, and the realised wind against its IEC target.
    Report {
        /// The run folder.
        run: PathBuf,
        /// The HTML file (default: RUN/report.html).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Open the report in the desktop's browser (xdg-open, or $BROWSER) once written.
        #[arg(long)]
        open: bool,
    },
    /// Validate a study and estimate its cost on this machine.
    Check {
        scenario: String,
        /// Override a study key, e.g. --set study.duration_s=10 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = scenario::parse_override)]
        set: Vec<(String, String)>,
        /// Worker threads for the timed probe (default: every core).
        #[arg(long)]
        threads: Option<usize>,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// List the scenarios embedded in the binary.
    Scenarios {
        /// Write this embedded scenario to OUT/NAME.toml, with the data files it reads, to edit
        /// and run as a file.
        #[arg(long, value_name = "NAME")]
        export: Option<String>,
        /// The folder --export writes into (default: the current folder).
        #[arg(long, requires = "export")]
        out: Option<PathBuf>,
        /// List as JSON: [{"name", "summary"}].
        #[arg(long, conflicts_with = "export")]
        json: bool,
        /// Print the reference of every study key (type, unit, default, allowed values,
        /// meaning) as Markdown: docs/reference.md is this output.
        #[arg(long, conflicts_with_all = ["export", "json"])]
        reference: bool,
    },
    /// List the GPU adapters wgpu finds (name, kind, API, driver, f64 support).
    Adapters,
    /// Measure the GPU backend on this machine as one JSON record: lane-steps/s of DT1 batches
    /// in f32 and f64, their ratio, the same batch on the CPU, and a run of the default study.
    GpuSurvey {
        /// Batch sizes, lanes.
        #[arg(long, value_delimiter = ',', default_values_t = drivelanes::survey::DEFAULT_LANES)]
        lanes: Vec<usize>,
        /// Steps a batch runs (default 4000 on hardware, 200 on a software adapter).
        #[arg(long)]
        steps: Option<u64>,
        /// The adapter, by a part of its name (default: the first hardware adapter).
        #[arg(long)]
        adapter: Option<String>,
        /// Lanes of the CPU reference batch (0: none).
        #[arg(long, default_value_t = 8192)]
        cpu_lanes: usize,
        /// Override a key of the default study's run, e.g. --set study.duration_s=1 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = scenario::parse_override)]
        set: Vec<(String, String)>,
        /// Write the JSON record to this file (default: standard output).
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
    /// Write a Slurm job array running a study's shards (one task each) and an aggregation job
    /// after them, print the array script, and with --submit submit both with sbatch; or with
    /// --resubmit RUN submit again only the parts of RUN that did not complete.
    #[command(
        after_help = "Examples:\n  drivelanes slurm nrel5mw-ripple --shards 8 --partition compute --submit\n  \
        drivelanes slurm --resubmit results/nrel5mw-ripple/sharded-0123456789ab-of-8"
    )]
    Slurm(drivelanes::slurm::SlurmCommand),
    /// Recompute the lifetime tables from one or several result folders of one study (its shards).
    Aggregate {
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The run folder the lifetime tables go to, as lifetime/ and lifetime_seeds/ (default: the
        /// first folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the result and the verdict as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Each turbine of a fleet rated from its own wind history against a finished run: damage
    /// consumed, damage per year and years to D = 1 per component, with the seeds' interval.
    Fleet {
        /// The run folder whose per-case damage is weighted.
        run: PathBuf,
        /// CSV or Parquet, long format: `turbine` with hours per `wind_speed_mps` bin centre
        /// (optional `turbulence_intensity`, `years`), or `weibull_a_mps`, `weibull_k`,
        /// `availability` and `years`; optional `design` and `variant`.
        #[arg(long)]
        turbines: PathBuf,
        /// Where the fleet table goes, as fleet/ (default: the run folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The Miner damage `years_to_limit` counts to (default 1, failure).
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true, value_parser = positive_number)]
        damage_limit: f64,
        /// History hours in bins the run does not cover: `refuse` the fleet, listing them, or
        /// `report` them as uncovered_hours and rate the rest.
        #[arg(long, default_value = "refuse", value_parser = ["refuse", "report"])]
        uncovered: String,
        /// How many turbines the ranking printed at the end lists.
        #[arg(long, default_value_t = 10)]
        top: usize,
    },
    /// Rate data from elsewhere with drivelanes' fatigue code.
    Rate {
        #[command(subcommand)]
        what: RateWhat,
    },
    /// Natural frequencies, damping ratios and mode shapes of each variant's linearised model
    /// (mean mesh stiffness, no backlash), and the Campbell check of mesh, shaft and ripple
    /// excitations against them over the operating range.
    Modal {
        scenario: String,
        /// Only this variant (default: every variant of the study).
        #[arg(long)]
        variant: Option<String>,
        /// Output folder for the modes, mode_shapes and campbell tables (one dataset folder each)
        /// (default: results/<study>/modal-<UTC timestamp>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print {"modes", "excitations", "crossings"} as JSON (keyed by variant when several).
        #[arg(long)]
        json: bool,
        /// A crossing within this many percent of rated speed is flagged.
        #[arg(long, default_value_t = 5.0, allow_negative_numbers = true, value_parser = zero_or_more)]
        margin: f64,
        /// Override a study key, e.g. --set study.duration_s=10 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = scenario::parse_override)]
        set: Vec<(String, String)>,
    },
    /// Show what drivelanes reads from a series file (.out, .outb, .bts, .hh, .csv, .parquet;
    /// other extensions by their content).
    Inspect {
        file: PathBuf,
        /// In a run's series table (RUN/series): the case id, where it holds several.
        #[arg(long)]
        case: Option<String>,
        /// As JSON: {"samples", "dt_s", "channels": [{"name", "unit", "first", "last", "mean"}]}.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum GearModeArg {
    Root,
    Flank,
    Both,
}

#[derive(Clone, Copy, ValueEnum)]
enum ResidueArg {
    Half,
    Full,
    Repeat,
}

#[derive(Subcommand)]
enum RateWhat {
    /// ISO 281: equivalent load, L10 and Miner damage of a load-revolution distribution.
    Bearing {
        /// CSV or Parquet with columns `load` and `revolutions`, or `load`, `time_s`, `speed_rpm`;
        /// or a run's ldd table, RUN/ldd (with --component and --case).
        #[arg(long)]
        ldd: PathBuf,
        /// In a run's ldd table: the component (e.g. hs_a), where it holds several.
        #[arg(long)]
        component: Option<String>,
        /// In a run's ldd table: the case id, where it holds several.
        #[arg(long)]
        case: Option<String>,
        /// Basic dynamic load rating C, in the unit of the loads (N).
        #[arg(long = "c-n", allow_negative_numbers = true, value_parser = positive_number)]
        c_n: f64,
        /// Life exponent: 3 (ball) or 3.333 (roller).
        #[arg(long, allow_negative_numbers = true, value_parser = positive_number)]
        p: f64,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// ISO 6336 root and flank rating of a gear's torque LDD (stresses per bin, Miner, T_eq).
    Gear {
        /// CSV or Parquet: `load` (torque on the gear, N m) and `revolutions`, or `load`,
        /// `time_s` and `speed_rpm`; or a run's ldd table (RUN/ldd), whose torque LDDs (`hss`, the
        /// stage shafts) are torque against revolutions (with --component and --case).
        #[arg(long)]
        ldd: PathBuf,
        /// In a run's ldd table: the component (e.g. hss), where it holds several.
        #[arg(long)]
        component: Option<String>,
        /// In a run's ldd table: the case id, where it holds several.
        #[arg(long)]
        case: Option<String>,
        /// The gear: teeth, mating_teeth, module, angles, face width, contacts per revolution,
        /// and [factors] (docs/commands.md: rate gear).
        #[arg(long)]
        gear: PathBuf,
        /// root (ISO 6336-3), flank (ISO 6336-2), or both; one mode prints one rating.
        #[arg(long, value_enum, default_value = "both")]
        mode: GearModeArg,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Rainflow (ASTM E1049-85, three-point) and damage-equivalent load of a series column.
    Shaft {
        /// A series file as `inspect` reads it: CSV or Parquet with one time column (time, t,
        /// time_s, t_s, `Time [s]`, `Time (s)`), OpenFAST .out or .outb, or a run's
        /// series table, RUN/series (with --case); the time column sets the duration.
        #[arg(long)]
        series: PathBuf,
        /// In a run's series table (RUN/series): the case id, where it holds several.
        #[arg(long)]
        case: Option<String>,
        /// The channel to count (a column name without its unit; any case).
        #[arg(long, visible_alias = "channel")]
        column: String,
        /// Wöhler exponent.
        #[arg(short = 'm', long = "m", allow_negative_numbers = true, value_parser = positive_number)]
        m: f64,
        /// How the residue (the half cycles left at the end of the count) counts: as half cycles
        /// (ASTM), as full cycles, or repeated (the series appended to itself).
        #[arg(long, value_enum, default_value = "half")]
        residue: ResidueArg,
        /// Equivalent frequency: N_eq = duration x f_eq.
        #[arg(long = "f-eq", default_value_t = 1.0, allow_negative_numbers = true, value_parser = positive_number)]
        f_eq: f64,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// A finite number above zero: an exponent, a rating, a frequency, a damage.
fn positive_number(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        Ok(x) => Err(format!(
            "{x} is not allowed: give a finite number above 0 (below 1e300)"
        )),
        Err(_) => Err(format!(
            "`{s}` is not a number: give a finite number above 0"
        )),
    }
}

/// A finite number, zero or more: seconds, a margin in percent.
fn zero_or_more(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        Ok(x) => Err(format!(
            "{x} is not allowed: give a finite number, 0 or more"
        )),
        Err(_) => Err(format!(
            "`{s}` is not a number: give a finite number, 0 or more"
        )),
    }
}

/// `I/N` with 1 <= I <= N.
fn parse_shard(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{s}` is not a shard: write I/N with 1 <= I <= N, e.g. 2/8");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (u32, u32) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

fn print_rating(r: &drivelanes::rate::Rating, json: bool) {
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if json {
        println!("{}", serde_json::to_string(r).unwrap_or_default());
        return;
    }
    println!("equivalent load   {:.6e} {}", r.equivalent_load, r.unit);
    if let Some(d) = r.damage {
        println!("damage            {d:.6e} (Miner's sum, dimensionless)");
    }
    if let Some(l) = r.life_revolutions {
        println!("life              {l:.6e} revolutions");
    }
    if let Some(c) = &r.cycles {
        println!(
            "cycles            {} (range {u}, mean {u}, count) classes",
            c.len(),
            u = r.unit
        );
    }
}

/// The modal analysis into RUN/modal/ (cheap next to the run; the report draws its Campbell
/// diagram from it), then RUN/report.html.
fn write_report(
    opts: &RunOptions,
    s: &pipeline::RunSummary,
) -> drivelanes::Result<drivelanes::report::Report> {
    let scenario = opts
        .scenario
        .as_deref()
        .unwrap_or(scenario::DEFAULT_SCENARIO);
    drivelanes::modal::modal(
        scenario,
        &opts.overrides,
        None,
        Some(&s.out.root().join("modal")),
        5.0,
    )?;
    drivelanes::report::report(s.out.root(), None)
}

/// Every batch builds its tables in large, short-lived blocks. glibc raises its mmap threshold
/// each time such a block is freed, so that later ones come from the heap, where the small
/// blocks that outlive a batch pin them: a run's peak memory then creeps up with its number of
/// batches. A fixed threshold (128 kB, glibc's initial value) returns every large block to the
/// system when it is freed, and keeps the peak flat however many cases a study has.
fn fixed_mmap_threshold() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn mallopt(param: i32, value: i32) -> i32;
        }
        const M_MMAP_THRESHOLD: i32 = -3;
        // SAFETY: mallopt only sets an allocator parameter; called before any other thread.
        unsafe {
            mallopt(M_MMAP_THRESHOLD, 128 * 1024);
        }
    }
}

/// Output piped into `head` and closed early ends the process quietly, as for other Unix
/// tools, rather than in a panic on the next print.
fn default_sigpipe() {
    #[cfg(unix)]
    {
        extern "C" {
            fn signal(signum: i32, handler: usize) -> usize;
        }
        const SIGPIPE: i32 = 13;
        const SIG_DFL: usize = 0;
        // SAFETY: restores the default disposition of one signal, before any other thread.
        unsafe {
            signal(SIGPIPE, SIG_DFL);
        }
    }
}

/// The exit status of a run that finished with cases that failed, diverged or left a physical
/// bound: its tables are whole, but a batch system or a pipeline must not take it for a clean run.
const CASES_NOT_OK: u8 = 3;

fn main() -> ExitCode {
    default_sigpipe();
    // Mesa's Vulkan drivers print "error: XDG_RUNTIME_DIR is invalid or not set" whenever an
    // instance is created without it (containers, CI, cron), which reads like a drivelanes error
    // in every run that looks for a GPU. Still single-threaded here, so setting it is sound.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    fixed_mmap_threshold();
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            match e {
                // Model errors are the drivetrain data the study gave: bad input too.
                Error::Input(_) | Error::Usage(_) | Error::Model(_) => ExitCode::from(2),
                // The shell's convention for a process a signal ended: 128 + its number.
                Error::Interrupted(sig) => ExitCode::from((128 + sig) as u8),
                _ => ExitCode::from(1),
            }
        }
    }
}

fn dispatch(cli: Cli) -> drivelanes::Result<ExitCode> {
    match cli.command {
        Command::Rate { what } => {
            use drivelanes::{fatigue::rainflow::Residue, rate};
            match what {
                RateWhat::Bearing {
                    ldd,
                    component,
                    case,
                    c_n,
                    p,
                    json,
                } => {
                    if !(c_n > 0.0 && p > 0.0) {
                        return Err(Error::Usage("--c-n and --p must be positive".into()));
                    }
                    let pick = rate::LddPick { component, case };
                    print_rating(&rate::rate_bearing(&ldd, &pick, c_n, p)?, json);
                }
                RateWhat::Gear {
                    ldd,
                    component,
                    case,
                    gear,
                    mode,
                    json,
                } => {
                    let pick = rate::LddPick { component, case };
                    let r = rate::rate_gear(&ldd, &pick, &gear)?;
                    match mode {
                        GearModeArg::Root => print_rating(&r.gear_root, json),
                        GearModeArg::Flank => print_rating(&r.gear_flank, json),
                        GearModeArg::Both => {}
                    }
                    if !matches!(mode, GearModeArg::Both) {
                        return Ok(ExitCode::SUCCESS);
                    }
                    if json {
                        println!("{}", serde_json::to_string(&r).unwrap_or_default());
                    } else {
                        println!("tooth root (ISO 6336-3), equivalent torque in N m:");
                        print_rating(&r.gear_root, false);
                        println!("flank (ISO 6336-2), equivalent torque in N m:");
                        print_rating(&r.gear_flank, false);
                    }
                }
                RateWhat::Shaft {
                    series,
                    case,
                    column,
                    m,
                    residue,
                    f_eq,
                    json,
                } => {
                    if !(m > 0.0 && f_eq > 0.0) {
                        return Err(Error::Usage("-m and --f-eq must be positive".into()));
                    }
                    let residue = match residue {
                        ResidueArg::Half => Residue::Half,
                        ResidueArg::Full => Residue::Full,
                        ResidueArg::Repeat => Residue::Repeat,
                    };
                    print_rating(
                        &rate::rate_shaft(&series, case.as_deref(), &column, m, residue, f_eq)?,
                        json,
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Inspect { file, case, json } => {
            let report = drivelanes::excitation::inspect::inspect(&file, case.as_deref())?;
            if json {
                println!("{}", report.to_json());
            } else {
                print!("{}", report.to_text());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Scenarios {
            reference: true, ..
        } => {
            print!("{}", drivelanes::scenario::keys::reference_markdown());
            Ok(ExitCode::SUCCESS)
        }
        Command::Scenarios {
            export: Some(name),
            out,
            ..
        } => {
            let dir = out.unwrap_or_else(|| PathBuf::from("."));
            for p in scenario::export(&name, &dir)? {
                println!("wrote {}", p.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Scenarios {
            export: None, json, ..
        } => {
            if json {
                let list: Vec<serde_json::Value> = scenario::EMBEDDED
                    .iter()
                    .map(|(name, text)| {
                        serde_json::json!({"name": name, "summary": scenario::summary(text)})
                    })
                    .collect();
                println!("{}", serde_json::Value::Array(list));
                return Ok(ExitCode::SUCCESS);
            }
            for (name, text) in scenario::EMBEDDED {
                println!("{name:<18} {}", scenario::summary(text));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Slurm(c) => {
            drivelanes::slurm::command(c)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Aggregate { dirs, out, json } => {
            let a = drivelanes::aggregate::aggregate(&dirs, out.as_deref())?;
            if json {
                println!("{}", a.to_json(dirs.len()));
                return Ok(ExitCode::SUCCESS);
            }
            println!(
                "lifetime tables in {}: {} rows from {} cases of {} folder(s), baseline {}",
                a.out.display(),
                a.lifetime.rows.len(),
                a.cases,
                dirs.len(),
                a.baseline
            );
            print!(
                "{}",
                drivelanes::fatigue::verdict::verdict_text(&a.lifetime, &a.baseline)
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Fleet {
            run,
            turbines,
            out,
            damage_limit,
            uncovered,
            top,
        } => {
            let opts = drivelanes::fleet::FleetOptions {
                damage_limit,
                uncovered: match uncovered.as_str() {
                    "report" => drivelanes::fleet::Uncovered::Report,
                    _ => drivelanes::fleet::Uncovered::Refuse,
                },
            };
            let f = drivelanes::fleet::fleet(&run, &turbines, out.as_deref(), &opts)?;
            print!("{}", drivelanes::fleet::summary(&f, top));
            Ok(ExitCode::SUCCESS)
        }
        Command::Modal {
            scenario,
            variant,
            out,
            json,
            margin,
            set,
        } => {
            let r = drivelanes::modal::modal(
                &scenario,
                &set,
                variant.as_deref(),
                out.as_deref(),
                margin,
            )?;
            if json {
                println!("{}", drivelanes::modal::report_json(&r));
                return Ok(ExitCode::SUCCESS);
            }
            println!(
                "tables modes/, mode_shapes/ and campbell/ in {}",
                r.out.display()
            );
            for v in &r.variants {
                println!();
                println!(
                    "variant {}: {} DOFs; operating range {:.2} to {:.2} rpm at the rotor (rated)",
                    v.variant,
                    v.dof_names.len(),
                    v.range.min_rpm,
                    v.range.rated_rpm
                );
                println!("generator damping: {}", v.generator_damping);
                println!(
                    "{:>4} {:>12} {:>8}  dominant DOFs (kinetic energy)",
                    "mode", "f [Hz]", "zeta"
                );
                for (k, (m, l)) in v.modes.iter().zip(&v.labels).enumerate() {
                    println!(
                        "{k:>4} {:>12.3} {:>8.4}  {l}",
                        m.frequency_hz, m.damping_ratio
                    );
                }
                let near: Vec<_> = v.crossings.iter().filter(|x| x.near_rated).collect();
                println!();
                println!(
                    "{} crossings inside the operating range (+- {} %), {} within {} % of rated speed:",
                    v.crossings.len(),
                    r.margin_pct,
                    near.len(),
                    r.margin_pct
                );
                println!(
                    "{:<28} {:>4} {:>12} {:>12} {:>10}",
                    "excitation", "mode", "f mode [Hz]", "speed [rpm]", "margin"
                );
                for x in &v.crossings {
                    println!(
                        "{:<28} {:>4} {:>12.3} {:>12.3} {:>9.2}%{}",
                        x.excitation,
                        x.mode,
                        x.mode_frequency_hz,
                        x.speed_rpm,
                        x.margin_pct,
                        if x.near_rated { "  <- near rated" } else { "" }
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Adapters => {
            let found = drivelanes::solve::gpu::list_adapters();
            if found.is_empty() {
                println!("no adapters found (a Vulkan driver is needed; Debian: apt install mesa-vulkan-drivers libvulkan1)");
            }
            for a in found {
                println!(
                    "{}  (f64: {})",
                    a.describe(),
                    if a.shader_f64 { "yes" } else { "no" }
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::GpuSurvey {
            lanes,
            steps,
            adapter,
            cpu_lanes,
            set,
            out,
        } => {
            let record = drivelanes::survey::survey(&drivelanes::survey::SurveyOptions {
                lanes,
                steps,
                adapter,
                study_overrides: set,
                cpu_lanes,
            })?;
            let text = serde_json::to_string_pretty(&record).expect("a JSON value prints");
            match out {
                Some(path) => {
                    std::fs::write(&path, text + "\n").map_err(|e| Error::output(&path, e))?
                }
                None => println!("{text}"),
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Check {
            scenario,
            set,
            threads,
            json,
        } => {
            let r = pipeline::check(Some(&scenario), &set, threads)?;
            if json {
                println!("{}", r.to_json(&scenario));
                return Ok(ExitCode::SUCCESS);
            }
            println!("scenario        {scenario}: valid");
            println!("cases           {}", r.cases);
            println!(
                "steps per case  {} (time step {} s)",
                r.steps_per_case, r.time_step_s
            );
            for (name, dofs, max_step, f_max) in &r.variants {
                println!("variant {name:<7} {dofs} DOFs, highest natural frequency {f_max:.1} Hz, largest stable RK4 step {max_step:.3e} s, stability margin {:.2}", max_step / r.time_step_s);
            }
            println!("lane-steps      {:.3e}", r.lane_steps as f64);
            println!(
                "batch memory    {:.1} MiB (one batch in flight)",
                r.batch_memory_bytes as f64 / 1048576.0
            );
            println!(
                "calibration     {:.3e} lane-steps/s on the CPU in f64",
                r.calibration_lane_steps_per_s
            );
            println!("expected wall   {:.1} s", r.expected_wall_s);
            for n in &r.notes {
                println!("note            {n}");
            }
            if !r.reference_defaults.is_empty() {
                println!(
                    "defaults        {} values of the reference turbine (turbine.reference) that this study does not give:",
                    r.reference_defaults.len()
                );
                // One line per source, its keys after it.
                let mut sources: Vec<&str> = vec![];
                for d in &r.reference_defaults {
                    if !sources.contains(&d.source) {
                        sources.push(d.source);
                    }
                }
                for src in sources {
                    let keys: Vec<&str> = r
                        .reference_defaults
                        .iter()
                        .filter(|d| d.source == src)
                        .map(|d| d.key.as_str())
                        .collect();
                    println!("  from {src}: {}", keys.join(", "));
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Run {
            scenario,
            out,
            overwrite,
            backend,
            adapter,
            precision,
            threads,
            cases,
            series,
            set,
            quiet,
            progress_every,
            shard,
            resume,
            report,
            target_ci,
            max_seeds,
            json,
        } => {
            if threads == Some(0) {
                return Err(Error::Usage("--threads must be at least 1".into()));
            }
            if !(progress_every >= 0.0 && progress_every < 1e9) {
                return Err(Error::Usage(format!(
                    "--progress-every is {progress_every}; give seconds, 0 or more"
                )));
            }
            // Study keys, so that the scenario hash, the manifest and --resume know them.
            let mut set = set;
            if let Some(t) = target_ci {
                set.push(("matrix.target_ci_pct".into(), t.to_string()));
            }
            if let Some(n) = max_seeds {
                set.push(("matrix.max_seeds".into(), n.to_string()));
            }
            let opts = RunOptions {
                scenario,
                resume: resume.is_some(),
                out: resume.or(out),
                overwrite,
                backend: match backend {
                    BackendArg::Cpu => Backend::Cpu,
                    BackendArg::Gpu => Backend::Gpu,
                    BackendArg::Auto => Backend::Auto,
                },
                adapter,
                precision: precision.map(|p| match p {
                    PrecisionArg::F64 => Precision::F64,
                    PrecisionArg::F32 => Precision::F32,
                }),
                threads,
                cases,
                series,
                overrides: set,
                quiet,
                progress_every_s: Some(progress_every),
                command: std::env::args().collect(),
                results_root: PathBuf::from("results"),
                shard,
            };
            // Ctrl-C, a scheduler's SIGTERM or a closed terminal stops the run between batches,
            // its results kept and its manifest saying how to resume.
            pipeline::signals::install();
            let s = pipeline::run(&opts)?;
            let not_ok = s.counts.not_ok();
            if json {
                let mut v = s.to_json();
                if report && !s.already_complete {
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
                if report {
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
        Command::Report { run, out, open } => {
            let r = drivelanes::report::report(&run, out.as_deref())?;
            println!("{r}");
            if open {
                let opener = std::env::var("BROWSER").unwrap_or_else(|_| "xdg-open".into());
                if let Err(e) = std::process::Command::new(&opener).arg(&r.path).spawn() {
                    eprintln!(
                        "could not start `{opener}` to open the report ({e}); open {} yourself",
                        r.path.display()
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
