//! `drivelanes fleet RUN --turbines FILE`: every turbine of a fleet rated from its own wind
//! history against a finished run's per-case damage (`fatigue::turbine_life`), written as the `fleet`
//! table. It reads the turbines' file (CSV or Parquet, long format), checks every row, puts each
//! history on the run's bins and refuses, or with `--uncovered report` reports, hours the run
//! does not cover: nothing is extrapolated.

use crate::error::{Error, Result};
use crate::fatigue::turbine_life::{coverage, rate, FleetRow, FleetRun, History, Turbine};
use crate::output::layout::RunFolder;
use crate::output::read::read_table;
use crate::output::{tables, TableWriter};
use parquet::record::Field;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What to do with history hours in bins the run does not cover.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Uncovered {
    /// Refuse the fleet, listing the bins.
    Refuse,
    /// Rate what is covered and report the rest as `uncovered_hours`.
    Report,
}

#[derive(Debug, Clone)]
pub struct FleetOptions {
    pub damage_limit: f64,
    pub uncovered: Uncovered,
}

#[derive(clap::Args, Debug)]
pub struct FleetArgs {
    /// The run folder whose per-case damage is weighted.
    pub run: PathBuf,
    /// CSV or Parquet, long format: `turbine` with hours per `wind_speed_mps` bin centre
    /// (optional `turbulence_intensity`, `years`), or `weibull_a_mps`, `weibull_k`,
    /// `availability` and `years`; optional `design` and `variant`.
    #[arg(long)]
    pub turbines: PathBuf,
    /// Where the fleet table goes, as fleet/ (default: the run folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The Miner damage `years_to_limit` counts to (default 1, failure).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true, value_parser = super::args::positive_number)]
    pub damage_limit: f64,
    /// History hours in bins the run does not cover: `refuse` the fleet, listing them, or
    /// `report` them as uncovered_hours and rate the rest.
    #[arg(long, default_value = "refuse", value_parser = ["refuse", "report"])]
    pub uncovered: String,
    /// How many turbines the ranking printed at the end lists.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
}

pub fn command(a: FleetArgs) -> Result<std::process::ExitCode> {
    let opts = FleetOptions {
        damage_limit: a.damage_limit,
        uncovered: match a.uncovered.as_str() {
            "report" => Uncovered::Report,
            _ => Uncovered::Refuse,
        },
    };
    let f = fleet(&a.run, &a.turbines, a.out.as_deref(), &opts)?;
    print!("{}", summary(&f, a.top));
    Ok(std::process::ExitCode::SUCCESS)
}

pub struct FleetOutcome {
    pub out: PathBuf,
    pub turbines: usize,
    /// Rows written.
    pub rows: usize,
    /// Each turbine's row of least remaining life, least first (see [`ranked`]).
    pub least: Vec<FleetRow>,
    pub damage_limit: f64,
    /// Turbines with hours the run does not cover, and those hours (with `--uncovered report`).
    pub uncovered: Vec<(String, f64)>,
}

/// The columns a fleet file may have; any other is refused, so that a misspelt `hours` is not
/// silently a file without hours.
const COLUMNS: &[&str] = &[
    "turbine",
    "design",
    "variant",
    "wind_speed_mps",
    "turbulence_intensity",
    "hours",
    "years",
    "weibull_a_mps",
    "weibull_k",
    "availability",
    "event",
    "count",
];

const FORMATS: &str = "a fleet file has `turbine` and either a histogram (`wind_speed_mps` as the bin centre, optional `turbulence_intensity`, `hours`, optional `years`: the calendar time the records span) or Weibull parameters (`weibull_a_mps`, `weibull_k`, `availability`, `years`), with optional `design` and `variant` per turbine; rows with `event` (a class of the run's [lifetime.events]) and `count` (its occurrences, or hours for an hours class) add a turbine's event counts";

#[derive(Debug, Clone, PartialEq)]
enum Cell {
    Text(String),
    Number(f64),
    Empty,
}

type Rows = (Vec<String>, Vec<BTreeMap<String, Cell>>);

/// The file's rows as cells by column name, with its column names.
fn read_rows(path: &Path) -> Result<Rows> {
    let is_csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    if is_csv {
        let mut r = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(path)
            .map_err(|e| Error::Usage(format!("{}: cannot read it: {e}", path.display())))?;
        let headers: Vec<String> = r
            .headers()
            .map_err(|e| Error::Usage(format!("{}: no header line: {e}", path.display())))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut rows = vec![];
        for rec in r.records() {
            let rec = rec.map_err(|e| Error::Usage(format!("{}: {e}", path.display())))?;
            rows.push(
                headers
                    .iter()
                    .zip(rec.iter())
                    .map(|(h, v)| {
                        let cell = if v.is_empty() {
                            Cell::Empty
                        } else {
                            match v.parse::<f64>() {
                                Ok(x) => Cell::Number(x),
                                Err(_) => Cell::Text(v.to_string()),
                            }
                        };
                        (h.clone(), cell)
                    })
                    .collect(),
            );
        }
        return Ok((headers, rows));
    }
    let t = read_table(path)?;
    let mut headers: Vec<String> = vec![];
    let rows = t
        .rows
        .iter()
        .map(|r| {
            r.iter()
                .map(|(k, v)| {
                    if !headers.contains(k) {
                        headers.push(k.clone());
                    }
                    let cell = match v {
                        Field::Str(s) => Cell::Text(s.clone()),
                        Field::Double(x) => Cell::Number(*x),
                        Field::Float(x) => Cell::Number(*x as f64),
                        Field::Long(x) => Cell::Number(*x as f64),
                        Field::Int(x) => Cell::Number(*x as f64),
                        Field::Short(x) => Cell::Number(*x as f64),
                        Field::UInt(x) => Cell::Number(*x as f64),
                        Field::ULong(x) => Cell::Number(*x as f64),
                        Field::Null => Cell::Empty,
                        other => Cell::Text(other.to_string()),
                    };
                    (k.clone(), cell)
                })
                .collect()
        })
        .collect();
    Ok((headers, rows))
}

/// The fleet file's turbines in the order they first appear.
pub fn read_turbines(path: &Path) -> Result<Vec<Turbine>> {
    let (headers, rows) = read_rows(path)?;
    let p = path.display();
    if let Some(bad) = headers.iter().find(|h| !COLUMNS.contains(&h.as_str())) {
        let hint = crate::error::nearest(bad, COLUMNS.iter().copied())
            .map(|n| format!(" (did you mean `{n}`?)"))
            .unwrap_or_default();
        return Err(Error::Usage(format!(
            "{p}: unknown column `{bad}`{hint}; {FORMATS}"
        )));
    }
    let has = |c: &str| headers.iter().any(|h| h == c);
    if !has("turbine") {
        return Err(Error::Usage(format!("{p}: no column `turbine`; {FORMATS}")));
    }
    let histogram = has("hours") || has("wind_speed_mps");
    let weibull = has("weibull_a_mps") || has("weibull_k");
    let missing = |cols: &[&str]| -> Vec<String> {
        cols.iter()
            .filter(|c| !has(c))
            .map(|c| format!("`{c}`"))
            .collect()
    };
    let required: &[&str] = match (histogram, weibull) {
        (true, true) => {
            return Err(Error::Usage(format!(
                "{p}: has both histogram columns (`wind_speed_mps`, `hours`) and Weibull columns (`weibull_a_mps`, `weibull_k`); give one kind per file"
            )))
        }
        (false, false) => {
            return Err(Error::Usage(format!(
                "{p}: has neither `hours` nor `weibull_a_mps`; {FORMATS}"
            )))
        }
        (true, false) => &["wind_speed_mps", "hours"],
        (false, true) => &["weibull_a_mps", "weibull_k", "availability", "years"],
    };
    let m = missing(required);
    if !m.is_empty() {
        return Err(Error::Usage(format!(
            "{p}: no column {}; {FORMATS}",
            m.join(", ")
        )));
    }
    let mut order: Vec<String> = vec![];
    let mut turbines: BTreeMap<String, Turbine> = BTreeMap::new();
    type EventRow = (String, String, f64, Option<String>, Option<String>);
    let mut events: BTreeMap<String, Vec<EventRow>> = BTreeMap::new();
    for (i, row) in rows.iter().enumerate() {
        // Row numbers as a spreadsheet shows them: the header is row 1.
        let at = format!("{p} row {}", i + 2);
        let text = |c: &str| -> Result<Option<String>> {
            match row.get(c) {
                None | Some(Cell::Empty) => Ok(None),
                Some(Cell::Text(s)) => Ok(Some(s.clone())),
                Some(Cell::Number(x)) => Ok(Some(x.to_string())),
            }
        };
        let number = |c: &str, allowed: &str, ok: &dyn Fn(f64) -> bool| -> Result<Option<f64>> {
            match row.get(c) {
                None | Some(Cell::Empty) => Ok(None),
                Some(Cell::Number(x)) if ok(*x) => Ok(Some(*x)),
                Some(Cell::Number(x)) => Err(Error::Usage(format!(
                    "{at}: `{c}` = {x}; allowed: {allowed}"
                ))),
                Some(Cell::Text(s)) => Err(Error::Usage(format!(
                    "{at}: `{c}` = `{s}` is not a number; allowed: {allowed}"
                ))),
            }
        };
        let need = |c: &str, v: Option<f64>| -> Result<f64> {
            v.ok_or_else(|| Error::Usage(format!("{at}: `{c}` is empty")))
        };
        let name =
            text("turbine")?.ok_or_else(|| Error::Usage(format!("{at}: `turbine` is empty")))?;
        let design = text("design")?;
        let variant = text("variant")?;
        let count = number("count", "0 or more", &|x| x.is_finite() && x >= 0.0)?;
        if let Some(class) = text("event")? {
            let n = need("count", count)?;
            let filled: Vec<&&str> = COLUMNS[3..10]
                .iter()
                .filter(|c| !matches!(row.get(**c), None | Some(Cell::Empty)))
                .collect();
            if let Some(c) = filled.first() {
                return Err(Error::Usage(format!(
                    "{at}: an event row (`event` = {class}) also gives `{c}`; an event row gives `turbine`, `event` and `count` only (with the turbine's `design` and `variant`)"
                )));
            }
            events
                .entry(name.clone())
                .or_default()
                .push((at.clone(), class, n, design, variant));
            continue;
        }
        if count.is_some() {
            return Err(Error::Usage(format!(
                "{at}: `count` without `event`; a count belongs to an event row"
            )));
        }
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let history = if histogram {
            let v = need(
                "wind_speed_mps",
                number("wind_speed_mps", "a bin centre above 0 m/s", &positive)?,
            )?;
            let ti = number("turbulence_intensity", "a fraction between 0 and 1", &|x| {
                x > 0.0 && x < 1.0
            })?;
            let h = need(
                "hours",
                number("hours", "0 or more hours", &|x| x.is_finite() && x >= 0.0)?,
            )?;
            let years = number("years", "more than 0 years", &positive)?;
            History::Hours {
                bins: vec![(v, ti, h)],
                years,
            }
        } else {
            History::Weibull {
                scale_mps: need(
                    "weibull_a_mps",
                    number("weibull_a_mps", "a scale above 0 m/s", &positive)?,
                )?,
                shape: need(
                    "weibull_k",
                    number("weibull_k", "a shape above 0", &positive)?,
                )?,
                availability: need(
                    "availability",
                    number("availability", "a fraction in (0, 1]", &|x| {
                        x > 0.0 && x <= 1.0
                    })?,
                )?,
                years: need("years", number("years", "more than 0 years", &positive)?)?,
            }
        };
        match turbines.get_mut(&name) {
            None => {
                order.push(name.clone());
                turbines.insert(
                    name.clone(),
                    Turbine {
                        name,
                        design,
                        variant,
                        history,
                        events: vec![],
                    },
                );
            }
            Some(t) => {
                if (t.design.as_ref(), t.variant.as_ref()) != (design.as_ref(), variant.as_ref()) {
                    return Err(Error::Usage(format!(
                        "{at}: turbine `{name}` is design {:?} variant {:?} here and {:?} {:?} on an earlier row; a turbine is one design and variant",
                        design, variant, t.design, t.variant
                    )));
                }
                match (&mut t.history, history) {
                    (
                        History::Hours { bins, years },
                        History::Hours {
                            bins: more,
                            years: y,
                        },
                    ) => {
                        if *years != y {
                            return Err(Error::Usage(format!(
                                "{at}: turbine `{name}` has `years` = {y:?} here and {years:?} on an earlier row; one value per turbine"
                            )));
                        }
                        bins.extend(more);
                    }
                    _ => {
                        return Err(Error::Usage(format!(
                            "{at}: turbine `{name}` has a second Weibull row; one row per Weibull turbine"
                        )))
                    }
                }
            }
        }
    }
    if order.is_empty() {
        return Err(Error::Usage(format!("{p}: no turbine in it")));
    }
    for (name, rows) in events {
        let Some(t) = turbines.get_mut(&name) else {
            return Err(Error::Usage(format!(
                "{}: turbine `{name}` has event counts but no wind history; give its hours or Weibull parameters too",
                rows[0].0
            )));
        };
        for (at, class, n, design, variant) in rows {
            if (design.is_some() && design != t.design)
                || (variant.is_some() && variant != t.variant)
            {
                return Err(Error::Usage(format!(
                    "{at}: turbine `{name}` is design {design:?} variant {variant:?} here and {:?} {:?} on its history rows; a turbine is one design and variant",
                    t.design, t.variant
                )));
            }
            match t.events.iter_mut().find(|e| e.0 == class) {
                Some(e) => e.1 += n,
                None => t.events.push((class, n)),
            }
        }
    }
    Ok(order
        .into_iter()
        .map(|n| turbines.remove(&n).expect("listed"))
        .collect())
}

/// Rates every turbine of `turbines` against run folder `run` and writes the fleet table to
/// `out` (default: the run folder) as `fleet/`.
pub fn fleet(
    run: &Path,
    turbines_path: &Path,
    out: Option<&Path>,
    opts: &FleetOptions,
) -> Result<FleetOutcome> {
    if !(opts.damage_limit.is_finite() && opts.damage_limit > 0.0) {
        return Err(Error::Usage(format!(
            "fleet: --damage-limit {} is not a Miner damage; allowed: above 0 (1 is failure)",
            opts.damage_limit
        )));
    }
    let damage = crate::output::run_damage::read_runs(&[run.to_path_buf()], "fleet")?;
    let turbines = read_turbines(turbines_path)?;
    let fr = FleetRun::new(
        &damage.cases,
        damage.settings.record_s,
        damage.wind_bin_width_mps,
        &damage.settings.events,
    );
    if fr.groups.is_empty() {
        return Err(Error::Usage(format!(
            "fleet: {} has no normal-production case to weight",
            run.display()
        )));
    }
    let p = turbines_path.display();
    let with_intensity = turbines.iter().any(|t| match &t.history {
        History::Hours { bins, .. } => bins.iter().any(|b| b.1.is_some()),
        _ => false,
    });
    if with_intensity && !fr.has_turbulence_axis() {
        return Err(Error::Usage(format!(
            "fleet: {p} gives turbulence intensities but {} has no turbulence axis; run the study with matrix.turbulence_intensities, or leave the column empty to weight every record at the run's normal turbulence",
            run.display()
        )));
    }
    // Every turbine's event classes, named as the run names them.
    let mut counts: Vec<Vec<(usize, f64)>> = vec![];
    for t in &turbines {
        let mut of = vec![];
        for (class, n) in &t.events {
            let Some(i) = fr.class_index(class) else {
                let names: Vec<&str> = fr.events.iter().map(|e| e.name.as_str()).collect();
                let hint = crate::error::nearest(class, names.iter().copied())
                    .map(|n| format!(" (did you mean `{n}`?)"))
                    .unwrap_or_default();
                return Err(Error::Usage(format!(
                    "fleet: {p}: turbine `{}` counts event class `{class}`, which {} does not have{hint}; its classes: {}",
                    t.name,
                    run.display(),
                    if names.is_empty() { "none (the study has no [lifetime.events])".to_string() } else { names.join(", ") }
                )));
            };
            of.push((i, *n));
        }
        counts.push(of);
    }
    // Every turbine's hours on every bin first, so that a refusal writes nothing.
    let mut rated: Vec<(usize, usize, crate::fatigue::turbine_life::Coverage)> = vec![];
    let mut uncovered_bins: Vec<String> = vec![];
    let mut uncovered = vec![];
    for (ti, t) in turbines.iter().enumerate() {
        let groups: Vec<usize> = (0..fr.groups.len())
            .filter(|&i| t.design.as_ref().is_none_or(|d| *d == fr.groups[i].design))
            .filter(|&i| {
                t.variant
                    .as_ref()
                    .is_none_or(|v| *v == fr.groups[i].variant)
            })
            .collect();
        if groups.is_empty() {
            return Err(Error::Usage(format!(
                "fleet: {p}: turbine `{}` is design {} variant {}, which {} does not have; its designs: {}; variants: {}",
                t.name,
                t.design.as_deref().unwrap_or("(any)"),
                t.variant.as_deref().unwrap_or("(any)"),
                run.display(),
                fr.designs().join(", "),
                fr.variants().join(", ")
            )));
        }
        for (n, gi) in groups.into_iter().enumerate() {
            let cov = coverage(&fr.groups[gi], &t.history, fr.wind_bin_width_mps)
                .map_err(|e| Error::Usage(format!("fleet: {p}: turbine `{}`: {e}", t.name)))?;
            // Once per turbine: its other designs and variants share its history.
            if n == 0 && !cov.uncovered.is_empty() {
                for (v, ti, h) in &cov.uncovered {
                    let bin = match ti {
                        Some(ti) => format!("{v} m/s, TI {ti}"),
                        None => format!("{v} m/s"),
                    };
                    uncovered_bins.push(format!("`{}` {bin}: {h} h", t.name));
                }
                uncovered.push((t.name.clone(), cov.uncovered_hours()));
            }
            if let Some(&(class, _)) = counts[ti]
                .iter()
                .find(|(class, _)| fr.groups[gi].event_cases[*class] == 0)
            {
                return Err(Error::Usage(format!(
                    "fleet: {p}: turbine `{}` counts event class `{}`, but {} has no case of it for design {} variant {}",
                    t.name,
                    fr.events[class].name,
                    run.display(),
                    fr.groups[gi].design,
                    fr.groups[gi].variant
                )));
            }
            rated.push((ti, gi, cov));
        }
    }
    if !uncovered_bins.is_empty() && opts.uncovered == Uncovered::Refuse {
        let run_bins: Vec<String> = fr.groups[0]
            .bins
            .iter()
            .map(|b| match b.turbulence_intensity {
                Some(ti) => format!("{}/{ti}", b.wind_speed_mps),
                None => b.wind_speed_mps.to_string(),
            })
            .collect();
        let shown = uncovered_bins.len().min(20);
        return Err(Error::Usage(format!(
            "fleet: {p}: {} bin(s) of the turbines' histories are not in the run's matrix: {}{}; the run's bins (m/s{}): {}; run those wind speeds, or give --uncovered report to rate the covered hours and report the rest in `uncovered_hours`",
            uncovered_bins.len(),
            uncovered_bins[..shown].join("; "),
            if shown < uncovered_bins.len() { format!("; ... ({} in all)", uncovered_bins.len()) } else { String::new() },
            if fr.has_turbulence_axis() { "/TI" } else { "" },
            run_bins.join(", ")
        )));
    }
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| damage.default_out.clone());
    std::fs::create_dir_all(&out).map_err(|e| Error::output(&out, e))?;
    let folder = RunFolder::whole(&out);
    let mut meta = damage.metadata.clone();
    meta.push((
        "drivelanes.fleet_source".into(),
        turbines_path.display().to_string(),
    ));
    let mut w = TableWriter::create(&folder.table("fleet"), "fleet", tables::FLEET, &meta)?;
    // In slices of turbines, one row group each: a fleet's rows are never all held, only each
    // turbine's least remaining life for the ranking.
    let mut least = vec![];
    let mut written = 0;
    for slice in rated.chunks(SLICE_TURBINES) {
        let rows: Vec<FleetRow> = slice
            .iter()
            .flat_map(|(ti, gi, cov)| {
                rate(
                    &fr,
                    &fr.groups[*gi],
                    &turbines[*ti].name,
                    cov,
                    &counts[*ti],
                    opts.damage_limit,
                )
            })
            .collect();
        w.write(&tables::fleet_columns(&rows))?;
        written += rows.len();
        least.extend(ranked(&rows).into_iter().cloned());
    }
    w.finish()?;
    Ok(FleetOutcome {
        out,
        turbines: turbines.len(),
        rows: written,
        least: ranked(&least).into_iter().cloned().collect(),
        damage_limit: opts.damage_limit,
        uncovered,
    })
}

/// Turbine-groups rated and written per row group.
const SLICE_TURBINES: usize = 2048;

/// The turbines ranked by their least remaining life (the component with the fewest years to
/// the damage limit), for the terminal and the report: (turbine, design, variant, component,
/// mode, damage, years to the limit).
pub fn ranked(rows: &[FleetRow]) -> Vec<&FleetRow> {
    let mut worst: Vec<&FleetRow> = vec![];
    let mut at: std::collections::HashMap<(&str, &str, &str), usize> = Default::default();
    for r in rows.iter().filter(|r| r.years_to_limit.is_some()) {
        let key = (r.turbine.as_str(), r.design.as_str(), r.variant.as_str());
        match at.get(&key) {
            Some(&i) => {
                if r.years_to_limit < worst[i].years_to_limit {
                    worst[i] = r;
                }
            }
            None => {
                at.insert(key, worst.len());
                worst.push(r);
            }
        }
    }
    worst.sort_by(|a, b| {
        a.years_to_limit
            .unwrap_or(f64::INFINITY)
            .total_cmp(&b.years_to_limit.unwrap_or(f64::INFINITY))
            .then(a.turbine.cmp(&b.turbine))
    });
    worst
}

/// What `drivelanes fleet` prints: where the table went and the `top` turbines with the least
/// remaining life.
pub fn summary(f: &FleetOutcome, top: usize) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "fleet table in {}: {} rows for {} turbine(s)",
        f.out.join("fleet").display(),
        f.rows,
        f.turbines
    );
    for (t, h) in &f.uncovered {
        let _ = writeln!(
            s,
            "turbine {t}: {h} h of its history in bins the run does not cover, left out (uncovered_hours)"
        );
    }
    if f.least.is_empty() {
        return s;
    }
    let _ = writeln!(
        s,
        "\nLeast remaining life first (to D = {}; 95 % interval over the run's seeds):",
        f.damage_limit
    );
    let _ = writeln!(
        s,
        "{:<12} {:<8} {:<8} {:<16} {:<10} {:>10} {:>12} {:>12} {:>20}",
        "turbine",
        "design",
        "variant",
        "component",
        "mode",
        "damage",
        "damage/year",
        "years left",
        "95 % interval"
    );
    let years = |y: f64| {
        if y.is_finite() {
            format!("{y:.1}")
        } else {
            "inf".to_string()
        }
    };
    for r in f.least.iter().take(top) {
        let ci = r
            .years_to_failure_ci
            .filter(|_| r.damage_limit == 1.0)
            .map(|(lo, hi)| format!("[{}, {}]", years(lo), years(hi)))
            .unwrap_or_else(|| "-".into());
        let _ = writeln!(
            s,
            "{:<12} {:<8} {:<8} {:<16} {:<10} {:>10.3e} {:>12.3e} {:>12} {:>20}",
            r.turbine,
            r.design,
            r.variant,
            r.component,
            r.mode,
            r.damage.unwrap_or(f64::NAN),
            r.damage_per_year.unwrap_or(f64::NAN),
            years(r.years_to_limit.unwrap_or(f64::INFINITY)),
            ci
        );
    }
    s
}
