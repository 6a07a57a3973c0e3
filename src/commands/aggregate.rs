//! `drivelanes aggregate`: the lifetime tables recomputed from written results, one folder or
//! several (the shards of one study), from their cases and damage tables alone.

use crate::error::{Error, Result};
use crate::fatigue::lifetime::{Lifetime, LifetimeTables};
use crate::output::layout::RunFolder;
use crate::output::run_damage::{read_runs, RunDamage};
use crate::output::tables;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct AggregateArgs {
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The run folder the lifetime tables go to, as lifetime/ and lifetime_seeds/ (default: the
    /// first folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the result and the verdict as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn command(a: AggregateArgs) -> Result<ExitCode> {
    let r = aggregate(&a.dirs, a.out.as_deref())?;
    if a.json {
        println!("{}", r.to_json(a.dirs.len()));
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "lifetime tables in {}: {} rows from {} cases of {} folder(s), baseline {}",
        r.out.display(),
        r.lifetime.rows.len(),
        r.cases,
        a.dirs.len(),
        r.baseline
    );
    print!(
        "{}",
        crate::fatigue::verdict::verdict_text(&r.lifetime, &r.baseline)
    );
    Ok(ExitCode::SUCCESS)
}

pub struct Aggregated {
    pub out: PathBuf,
    pub cases: usize,
    pub lifetime: LifetimeTables,
    pub baseline: String,
}

impl Aggregated {
    /// What `drivelanes aggregate --json` prints: where the tables went, their size, and the
    /// verdict over every part.
    pub fn to_json(&self, folders: usize) -> serde_json::Value {
        serde_json::json!({
            "out": self.out,
            "lifetime_rows": self.lifetime.rows.len(),
            "cases": self.cases,
            "folders": folders,
            "baseline": self.baseline,
            "verdict": crate::fatigue::verdict::verdict_json(&self.lifetime, &self.baseline),
        })
    }
}

/// Reads every folder (a sharded run's folder stands for its parts), checks that they come from
/// one study, and writes the lifetime tables to run folder `out` (default: the first folder, or
/// the run folder of the parts).
pub fn aggregate(dirs: &[PathBuf], out: Option<&Path>) -> Result<Aggregated> {
    let RunDamage {
        cases: all,
        settings,
        baseline,
        metadata: meta,
        default_out,
        ..
    } = read_runs(dirs, "aggregate")?;
    let mut lifetime = Lifetime::expecting(settings, &baseline, all.iter().map(|(w, _)| w));
    for (w, d) in &all {
        lifetime.add(w, d.as_deref());
    }
    let tables = lifetime.tables();
    let out = out.map(Path::to_path_buf).unwrap_or(default_out);
    std::fs::create_dir_all(&out).map_err(|e| Error::output(&out, e))?;
    tables::write_lifetime(&RunFolder::whole(&out), &tables, &meta)?;
    Ok(Aggregated {
        out,
        cases: all.len(),
        lifetime: tables,
        baseline,
    })
}
