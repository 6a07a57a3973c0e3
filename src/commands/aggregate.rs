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
    let mut tables = lifetime.tables();
    if let Some((meta, draws)) = read_draws(dirs)? {
        tables.sensitivity = meta.rate(&tables, &baseline, &draws);
    }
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

/// The draws of a study with uncertain keys, from every folder's (and part's) draws/, each seed
/// and key once, with the metadata they carry; none where no folder has them.
fn read_draws(
    dirs: &[PathBuf],
) -> Result<Option<(tables::UncertainMeta, Vec<crate::scenario::uncertain::Draw>)>> {
    use crate::output::read::{number, read_table, text};
    let mut meta: Option<tables::UncertainMeta> = None;
    let mut draws = std::collections::BTreeMap::new();
    for d in dirs {
        // The table's folder: a sharded run's parts hold their draws as part=I/ in it.
        let path = RunFolder::whole(d).table_dir(tables::DRAWS_TABLE);
        if !path.exists() {
            continue;
        }
        let t = read_table(&path)?;
        let m: tables::UncertainMeta = t
            .metadata
            .get(tables::UNCERTAIN_METADATA)
            .and_then(|j| serde_json::from_str(j).ok())
            .ok_or_else(|| {
                Error::Usage(format!(
                    "{}: no readable `{}` metadata: the draws cannot be rated",
                    path.display(),
                    tables::UNCERTAIN_METADATA
                ))
            })?;
        if meta.as_ref().is_some_and(|x| *x != m) {
            return Err(Error::Usage(format!(
                "{}: its uncertain keys differ from the other folders': they are not of one study",
                path.display()
            )));
        }
        meta = Some(m);
        for (i, r) in t.rows.iter().enumerate() {
            let seed = number(r, "seed", &path, i)?.unwrap_or(0.0) as u64;
            let key = text(r, "key", &path, i)?;
            let draw = crate::scenario::uncertain::Draw {
                seed,
                key: key.clone(),
                value: number(r, "value", &path, i)?.unwrap_or(f64::NAN),
                unit: text(r, "unit", &path, i)?,
            };
            draws.insert((seed, key), draw);
        }
    }
    Ok(meta.map(|m| (m, draws.into_values().collect())))
}
