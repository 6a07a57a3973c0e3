//! The command line's commands: each file declares one command's arguments (clap reads them
//! from the same struct the handler takes) and handles it, printing what the terminal shows;
//! the work itself is the pipeline's and the stages'. A new command is a file here and one
//! variant below.

pub mod adapters;
pub mod aggregate;
pub mod args;
pub mod check;
pub mod fleet;
pub mod gpu_survey;
pub mod inspect;
pub mod modal;
pub mod rate;
pub mod report;
pub mod run;
pub mod scenarios;
pub mod slurm;

use crate::error::Result;
use std::process::ExitCode;

#[derive(clap::Subcommand, Debug)]
pub enum Command {
    /// Run a study and write its results as Parquet.
    Run(run::RunArgs),
    /// Write one self-contained HTML page of a run folder (or a sharded run after `aggregate`):
    /// study summary, lifetime damage chart and table, load-duration distributions, time traces
    /// and spectra of series cases, the Campbell diagram where RUN/modal/ holds a modal
    /// analysis, and the realised wind against its IEC target.
    Report(report::ReportArgs),
    /// Validate a study and estimate its cost on this machine.
    Check(check::CheckArgs),
    /// List the scenarios embedded in the binary.
    Scenarios(scenarios::ScenariosArgs),
    /// List the GPU adapters wgpu finds (name, kind, API, driver, f64 support).
    Adapters,
    /// Measure the GPU backend on this machine as one JSON record: lane-steps/s of DT1 batches
    /// in f32 and f64, their ratio, the same batch on the CPU, and a run of the default study.
    GpuSurvey(gpu_survey::GpuSurveyArgs),
    /// Write a Slurm job array running a study's shards (one task each) and an aggregation job
    /// after them, print the array script, and with --submit submit both with sbatch; or with
    /// --resubmit RUN submit again only the parts of RUN that did not complete.
    #[command(
        after_help = "Examples:\n  drivelanes slurm nrel5mw-ripple --shards 8 --partition compute --submit\n  \
        drivelanes slurm --resubmit results/nrel5mw-ripple/sharded-0123456789ab-of-8"
    )]
    Slurm(slurm::SlurmCommand),
    /// Recompute the lifetime tables from one or several result folders of one study (its shards).
    Aggregate(aggregate::AggregateArgs),
    /// Each turbine of a fleet rated from its own wind history against a finished run: damage
    /// consumed, damage per year and years to D = 1 per component, with the seeds' interval.
    Fleet(fleet::FleetArgs),
    /// Rate data from elsewhere with drivelanes' fatigue code.
    Rate(rate::RateArgs),
    /// Natural frequencies, damping ratios and mode shapes of each variant's linearised model
    /// (mean mesh stiffness, no backlash), and the Campbell check of mesh, shaft and ripple
    /// excitations against them over the operating range.
    Modal(modal::ModalArgs),
    /// Show what drivelanes reads from a series file (.out, .outb, .bts, .hh, .csv, .parquet;
    /// other extensions by their content).
    Inspect(inspect::InspectArgs),
}

/// Runs one command; its exit status on success (a run's cases may leave it non-zero).
pub fn dispatch(command: Command) -> Result<ExitCode> {
    match command {
        Command::Run(a) => run::command(a),
        Command::Report(a) => report::command(a),
        Command::Check(a) => check::command(a),
        Command::Scenarios(a) => scenarios::command(a),
        Command::Adapters => adapters::command(),
        Command::GpuSurvey(a) => gpu_survey::command(a),
        Command::Slurm(a) => slurm::command(a),
        Command::Aggregate(a) => aggregate::command(a),
        Command::Fleet(a) => fleet::command(a),
        Command::Rate(a) => rate::command(a),
        Command::Modal(a) => modal::command(a),
        Command::Inspect(a) => inspect::command(a),
    }
}
