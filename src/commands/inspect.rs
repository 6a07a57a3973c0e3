//! `drivelanes inspect`: what drivelanes reads from a series file, as text or JSON.

use crate::error::Result;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct InspectArgs {
    pub file: PathBuf,
    /// In a run's series table (RUN/series): the case id, where it holds several.
    #[arg(long)]
    pub case: Option<String>,
    /// As JSON: {"samples", "dt_s", "channels": [{"name", "unit", "first", "last", "mean"}]}.
    #[arg(long)]
    pub json: bool,
}

pub fn command(a: InspectArgs) -> Result<ExitCode> {
    let report = crate::excitation::inspect::inspect(&a.file, a.case.as_deref())?;
    if a.json {
        println!("{}", report.to_json());
    } else {
        print!("{}", report.to_text());
    }
    Ok(ExitCode::SUCCESS)
}
