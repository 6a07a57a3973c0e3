//! A run folder's per-case damage read back from its cases and damage tables: one folder or
//! several (the shards of one study, checked complete and of one study), as `aggregate`, `fleet`,
//! the report and `--resume` take it.

use crate::error::{Error, Result};
use crate::fatigue::assess::DamageRow;
use crate::fatigue::lifetime::{CaseWeight, LifetimeSettings};
use crate::output::layout::{self, RunFolder};
use crate::output::manifest;
use crate::output::read::{failure_mode, number, optional_number, read_table, text};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A sharded run's parts (their manifests in `RUN/_part=I/`), checked complete: every part of
/// the manifests' count present, finished, and of one count. None when `run` has no parts.
pub fn parts_of(run: &Path) -> Result<Option<Vec<RunFolder>>> {
    let parts = part_manifests(run)?;
    if parts.is_empty() {
        return Ok(None);
    }
    complete_parts(&parts, &[run.to_path_buf()])?;
    Ok(Some(parts.into_iter().map(|p| p.folder).collect()))
}

/// One shard's part as its manifest describes it.
struct Part {
    index: u32,
    count: u32,
    status: String,
    folder: RunFolder,
}

/// The parts in folder `run` (`RUN/_part=I/`), each with its manifest; none for a whole run.
fn part_manifests(run: &Path) -> Result<Vec<Part>> {
    let mut out = vec![];
    for i in layout::parts(run) {
        let folder = RunFolder::part(run, i);
        let path = folder.state_dir().join(manifest::FILE);
        let m = manifest::read(&folder.state_dir())
            .map_err(|e| Error::Usage(format!("aggregate: {e}")))?
            .ok_or_else(|| {
                Error::Usage(format!(
                    "aggregate: part {i} has no manifest ({}): it did not start its run; rerun it",
                    path.display()
                ))
            })?;
        let count = m.shard.map(|s| s.count).ok_or_else(|| {
            Error::Usage(format!(
                "aggregate: {} is not a shard's manifest",
                path.display()
            ))
        })?;
        out.push(Part {
            index: i,
            count,
            status: m.status,
            folder,
        });
    }
    Ok(out)
}

/// Checks that `parts`, gathered from `dirs`, are every part of one shard count, each once
/// and complete; the message names every part missing or unfinished, for a cluster user to
/// resubmit them together.
fn complete_parts(parts: &[Part], dirs: &[PathBuf]) -> Result<()> {
    let n = parts[0].count;
    let where_ = |p: &Part| p.folder.root().display().to_string();
    if let Some(p) = parts.iter().find(|p| p.count != n) {
        return Err(Error::Usage(format!(
            "aggregate: {} holds a part of {} shards and {} a part of {n}; aggregate the parts of one shard count",
            where_(p),
            p.count,
            where_(&parts[0])
        )));
    }
    for (k, p) in parts.iter().enumerate() {
        if let Some(q) = parts[..k].iter().find(|q| q.index == p.index) {
            return Err(Error::Usage(format!(
                "aggregate: part {} of {n} is in both {} and {}; give each part once",
                p.index,
                where_(q),
                where_(p)
            )));
        }
    }
    let mut all: Vec<(u32, String)> = (1..=n)
        .filter(|i| !parts.iter().any(|p| p.index == *i))
        .map(|i| (i, format!("{i} (not started)")))
        .collect();
    all.extend(
        parts
            .iter()
            .filter(|p| !p.status.starts_with("complete"))
            .map(|p| (p.index, format!("{} ({})", p.index, p.status))),
    );
    if all.is_empty() {
        return Ok(());
    }
    all.sort();
    let names: Vec<String> = all.into_iter().map(|(_, s)| s).collect();
    let run = dirs
        .iter()
        .map(|d| d.display().to_string())
        .collect::<Vec<_>>()
        .join(" ");
    Err(Error::Usage(format!(
        "aggregate: {run} is not complete: part(s) {} of {n}; run or resume each with \
         `drivelanes run ... --shard I/{n} --resume RUN` (RUN the folder it was written to), or \
         on Slurm `drivelanes slurm --resubmit RUN`",
        names.join(", "),
    )))
}

/// A result folder's cases with their damage rows (none for a case that failed or diverged),
/// and the damage table's key-value metadata.
pub struct FolderDamage {
    pub cases: Vec<(CaseWeight, Option<Vec<DamageRow>>)>,
    /// Each case's status as the cases table gives it (`ok`, `diverged at ...`, ...), in the
    /// order of `cases`.
    pub statuses: Vec<String>,
    pub metadata: std::collections::BTreeMap<String, String>,
    /// The wind-bin width of the cases, where the matrix has wind bins.
    pub wind_bin_width_mps: Option<f64>,
}

/// Reads the cases and damage tables of one run, part or batch from their files.
pub fn read_case_damage(cases_path: &Path, damage_path: &Path) -> Result<FolderDamage> {
    let cases = read_table(cases_path)?;
    let dmg = read_table(damage_path)?;
    let mut by_case: HashMap<String, Vec<DamageRow>> = HashMap::new();
    for (i, r) in dmg.rows.iter().enumerate() {
        let id = text(r, "case_id", damage_path, i)?;
        let need = |k: &str| -> Result<f64> {
            number(r, k, damage_path, i)?.ok_or_else(|| {
                Error::Usage(format!("{} row {i}: `{k}` is null", damage_path.display()))
            })
        };
        by_case.entry(id).or_default().push(DamageRow {
            component: text(r, "component", damage_path, i)?,
            mode: failure_mode(r, "mode", damage_path, i)?,
            exponent: need("exponent")?,
            equivalent_load: need("equivalent_load")?,
            unit: text(r, "unit", damage_path, i)?,
            cycles: need("cycles")?,
            damage: number(r, "damage", damage_path, i)?,
            equivalent_cycles: number(r, "equivalent_cycles", damage_path, i)?,
            damage_beyond_curve: number(r, "damage_beyond_curve", damage_path, i)?,
        });
    }
    let mut out = Vec::with_capacity(cases.rows.len());
    let mut statuses = Vec::with_capacity(cases.rows.len());
    let mut wind_bin_width_mps = None;
    for (i, r) in cases.rows.iter().enumerate() {
        let id = text(r, "case_id", cases_path, i)?;
        wind_bin_width_mps = wind_bin_width_mps.or(number(r, "wind_bin_width_mps", cases_path, i)?);
        let weight = CaseWeight {
            case_id: id.clone(),
            design: text(r, "design", cases_path, i)?,
            variant: text(r, "variant", cases_path, i)?,
            wind_speed_mps: number(r, "wind_speed_mps", cases_path, i)?.unwrap_or(0.0),
            // Tables written before the turbulence axis have no such columns.
            turbulence_intensity: optional_number(r, "turbulence_intensity", cases_path, i)?,
            seed: number(r, "seed", cases_path, i)?.unwrap_or(0.0) as u64,
            probability: number(r, "wind_bin_probability", cases_path, i)?,
            turbulence_probability: optional_number(r, "turbulence_probability", cases_path, i)?,
            fault: text(r, "fault", cases_path, i)?,
        };
        let rows = by_case.remove(&id);
        out.push((weight, rows));
        statuses.push(text(r, "status", cases_path, i)?);
    }
    Ok(FolderDamage {
        cases: out,
        statuses,
        metadata: dmg.metadata,
        wind_bin_width_mps,
    })
}

/// Every case of one study's result folders with its damage rows, checked to come from one
/// study, with what the lifetime tables need besides.
pub struct RunDamage {
    pub cases: Vec<(CaseWeight, Option<Vec<DamageRow>>)>,
    pub settings: LifetimeSettings,
    pub baseline: String,
    /// The damage table's key-value metadata (of the first folder).
    pub metadata: Vec<(String, String)>,
    pub wind_bin_width_mps: Option<f64>,
    /// Where the tables of all of them go by default: the run folder of the parts, or the first.
    pub default_out: PathBuf,
}

/// Reads every folder (a sharded run's folder stands for its parts) and checks that they come
/// from one study and give each case once. `command` names the caller in messages.
pub fn read_runs(dirs: &[PathBuf], command: &str) -> Result<RunDamage> {
    if dirs.is_empty() {
        return Err(Error::Usage(format!(
            "{command}: give at least one result folder"
        )));
    }
    let mut expanded = vec![];
    let mut parts = vec![];
    let mut part_dirs = vec![];
    let mut default_out = None;
    for d in dirs {
        let here = part_manifests(d)?;
        if !here.is_empty() {
            // The parts of one study may be in several folders (each shard run with its own
            // --out): they are checked together, as one run's.
            default_out.get_or_insert_with(|| d.clone());
            parts.extend(here);
            part_dirs.push(d.clone());
            continue;
        }
        // A whole run's tables hold what it had done when it stopped: weighting them would
        // give a lifetime and a verdict of part of the climate.
        let m = manifest::read(d).map_err(|e| Error::Usage(format!("{command}: {e}")))?;
        if let Some(m) = m.filter(|m| !m.status.starts_with("complete")) {
            return Err(Error::Usage(format!(
                "{command}: {} is not complete ({} of {} cases done; status: {}); resume it first with `drivelanes run ... --resume {}`",
                d.display(),
                m.cases.done(),
                m.cases.total,
                m.status,
                d.display()
            )));
        }
        expanded.push(RunFolder::whole(d))
    }
    if !parts.is_empty() {
        complete_parts(&parts, &part_dirs)?;
        parts.sort_by_key(|p| p.index);
        expanded.extend(parts.into_iter().map(|p| p.folder));
    }
    let dirs = &expanded[..];
    let mut all: Vec<(CaseWeight, Option<Vec<DamageRow>>)> = vec![];
    let mut where_from: HashMap<String, String> = HashMap::new();
    let mut first: Option<(String, String, LifetimeSettings, String, PathBuf)> = None;
    let mut meta = vec![];
    let mut width = None;
    for run in dirs {
        // The tables' folders: a part of many batches continues over several files.
        let cases_path = run.table_dir("cases");
        let damage_path = run.table_dir("damage");
        for p in [&cases_path, &damage_path] {
            if !p.exists() {
                return Err(Error::Usage(format!(
                    "{command}: {} is missing: {} is not a complete result folder",
                    p.display(),
                    run.describe()
                )));
            }
        }
        let folder = read_case_damage(&cases_path, &damage_path)?;
        width = width.or(folder.wind_bin_width_mps);
        let dir = run.describe();
        let dmg_meta = &folder.metadata;
        let hash = dmg_meta
            .get("drivelanes.scenario_sha256")
            .cloned()
            .unwrap_or_default();
        let study = dmg_meta
            .get("drivelanes.study")
            .cloned()
            .unwrap_or_default();
        let life: serde_json::Value = dmg_meta
            .get("drivelanes.lifetime")
            .and_then(|s| serde_json::from_str(s).ok())
            .ok_or_else(|| {
                Error::Usage(format!(
                    "{command}: {} has no lifetime settings (written by an older drivelanes?)",
                    damage_path.display()
                ))
            })?;
        let settings: LifetimeSettings =
            serde_json::from_value(life["settings"].clone()).map_err(|e| {
                Error::Usage(format!("{}: lifetime settings: {e}", damage_path.display()))
            })?;
        let baseline = life["baseline"].as_str().unwrap_or("").to_string();
        match &first {
            None => {
                meta = dmg_meta
                    .iter()
                    .map(|(k, v)| (k.clone(), v.clone()))
                    .collect();
                first = Some((hash, study, settings, baseline, run.root().to_path_buf()));
            }
            Some((h, s, _, _, d)) if *h != hash => {
                return Err(Error::Usage(format!(
                    "{command}: {dir} (study `{study}`, scenario sha256 {}) and {} (study `{s}`, sha256 {}) come from different studies; aggregate the folders of one study",
                    &hash[..hash.len().min(12)],
                    d.display(),
                    &h[..h.len().min(12)]
                )))
            }
            _ => {}
        }
        for (weight, rows) in folder.cases {
            if let Some(other) = where_from.insert(weight.case_id.clone(), dir.clone()) {
                return Err(Error::Usage(format!(
                    "{command}: case {} is in both {other} and {dir}; give each part of the study once",
                    weight.case_id,
                )));
            }
            all.push((weight, rows));
        }
    }
    let (_, _, settings, baseline, first_dir) = first.expect("one folder at least");
    Ok(RunDamage {
        cases: all,
        settings,
        baseline,
        metadata: meta,
        wind_bin_width_mps: width,
        default_out: default_out.unwrap_or(first_dir),
    })
}
