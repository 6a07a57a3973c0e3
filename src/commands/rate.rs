//! `drivelanes rate`: the fatigue code applied to data from elsewhere, so that a load spectrum or
//! a series from another tool can be rated and checked against it.

use super::args::positive_number;
use crate::error::{InputError, Result};
use crate::fatigue::iso281;
use crate::reduce::rainflow::{cycle_table, damage_equivalent_load, rainflow, Residue};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct RateArgs {
    #[command(subcommand)]
    pub what: RateWhat,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum GearModeArg {
    Root,
    Flank,
    Both,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ResidueArg {
    Half,
    Full,
    Repeat,
}

#[derive(clap::Subcommand, Debug)]
pub enum RateWhat {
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

pub fn command(a: RateArgs) -> Result<ExitCode> {
    match a.what {
        RateWhat::Bearing {
            ldd,
            component,
            case,
            c_n,
            p,
            json,
        } => {
            let pick = LddPick { component, case };
            print_rating(&rate_bearing(&ldd, &pick, c_n, p)?, json);
        }
        RateWhat::Gear {
            ldd,
            component,
            case,
            gear,
            mode,
            json,
        } => {
            let pick = LddPick { component, case };
            let r = rate_gear(&ldd, &pick, &gear)?;
            match mode {
                GearModeArg::Root => print_rating(&r.gear_root, json),
                GearModeArg::Flank => print_rating(&r.gear_flank, json),
                GearModeArg::Both if json => {
                    println!("{}", serde_json::to_string(&r).unwrap_or_default())
                }
                GearModeArg::Both => {
                    println!("tooth root (ISO 6336-3), equivalent torque in N m:");
                    print_rating(&r.gear_root, false);
                    println!("flank (ISO 6336-2), equivalent torque in N m:");
                    print_rating(&r.gear_flank, false);
                }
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
            let residue = match residue {
                ResidueArg::Half => Residue::Half,
                ResidueArg::Full => Residue::Full,
                ResidueArg::Repeat => Residue::Repeat,
            };
            print_rating(
                &rate_shaft(&series, case.as_deref(), &column, m, residue, f_eq)?,
                json,
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_rating(r: &Rating, json: bool) {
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

/// Numeric columns of a CSV or Parquet table (the readers of `excitation::files`), by name
/// without its unit: `load (N)` is `load`. Text columns of a Parquet file are left out.
pub fn read_columns(path: &Path) -> Result<Vec<(String, Vec<f64>)>> {
    use crate::excitation::files::{
        csv::parse_csv_table,
        parquet::{parquet_table, ParquetColumn},
    };
    let src = path.display().to_string();
    let is_parquet = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
    if is_parquet {
        return Ok(parquet_table(&src, path)?
            .into_iter()
            .filter_map(|(n, c)| match c {
                ParquetColumn::Numbers(v) => Some((n, v)),
                ParquetColumn::Text(_) => None,
            })
            .collect());
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::new(&src, format!("cannot read the file: {e}")))?;
    let table = parse_csv_table(&src, &text)?;
    Ok(table
        .heads
        .into_iter()
        .map(|(name, _)| name)
        .zip(table.columns)
        .collect())
}

fn column<'a>(cols: &'a [(String, Vec<f64>)], name: &str, src: &str) -> Result<&'a [f64]> {
    cols.iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(name))
        .map(|(_, v)| v.as_slice())
        .ok_or_else(|| {
            let have: Vec<&str> = cols.iter().map(|(n, _)| n.as_str()).collect();
            InputError::new(src, format!("has no column `{name}`"))
                .help(format!("the columns are: {}", have.join(", ")))
                .into()
        })
}

/// Which LDD of a drivelanes `ldd.parquet` to rate: a component and a case, each needed only
/// where the file holds more than one.
#[derive(Debug, Clone, Default)]
pub struct LddPick {
    pub component: Option<String>,
    pub case: Option<String>,
}

/// (load, revolutions) bins of one component and case of a drivelanes `ldd.parquet` (columns
/// `case_id`, `component`, `bin_lo`, `bin_hi`, `revolutions`). An inner bin stands for its
/// centre; the under- and overflow bins, open on one side, for their finite edge.
fn read_run_ldd(path: &Path, pick: &LddPick) -> Result<Vec<(f64, f64)>> {
    use crate::output::read::{number, read_table, text};
    let src = path.display().to_string();
    let t = read_table(path)?;
    let mut chosen = vec![];
    let (mut components, mut cases) = (
        std::collections::BTreeSet::new(),
        std::collections::BTreeSet::new(),
    );
    for (i, r) in t.rows.iter().enumerate() {
        let (component, case) = (text(r, "component", path, i)?, text(r, "case_id", path, i)?);
        let take = pick.component.as_ref().is_none_or(|c| *c == component)
            && pick.case.as_ref().is_none_or(|c| *c == case);
        components.insert(component);
        cases.insert(case);
        if take {
            let need = |k: &str| number(r, k, path, i).map(|v| v.unwrap_or(f64::NAN));
            let (lo, hi, revs) = (need("bin_lo")?, need("bin_hi")?, need("revolutions")?);
            let load = match (lo.is_finite(), hi.is_finite()) {
                (true, true) => 0.5 * (lo + hi),
                (false, _) => hi,
                (_, false) => lo,
            };
            chosen.push((load, revs));
        }
    }
    let list = |s: &std::collections::BTreeSet<String>| {
        let mut v: Vec<&str> = s.iter().map(String::as_str).take(12).collect();
        if s.len() > 12 {
            v.push("...");
        }
        v.join(", ")
    };
    for (what, flag, given, all) in [
        ("component", "--component", &pick.component, &components),
        ("case", "--case", &pick.case, &cases),
    ] {
        match given {
            Some(g) if !all.contains(g) => {
                return Err(InputError::new(&src, format!("has no {what} `{g}`"))
                    .help(format!("its {what}s: {}", list(all)))
                    .into())
            }
            None if all.len() > 1 => {
                return Err(InputError::new(
                    &src,
                    format!("holds {} {what}s; say which with {flag}", all.len()),
                )
                .help(format!("its {what}s: {}", list(all)))
                .into())
            }
            _ => {}
        }
    }
    Ok(chosen)
}

/// The file is a drivelanes `ldd.parquet`: it has the run's bin edges.
fn is_run_ldd(path: &Path) -> bool {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    // A folder is a table's dataset (RUN/ldd/): its first file says what it is.
    let first = crate::excitation::files::dataset::dataset_files(path)
        .ok()
        .and_then(|f| f.into_iter().next());
    let Some(path) = first else { return false };
    let is_parquet = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"));
    is_parquet
        && std::fs::File::open(&path)
            .ok()
            .and_then(|f| SerializedFileReader::new(f).ok())
            .is_some_and(|r| {
                let schema = r.metadata().file_metadata().schema_descr_ptr();
                let has = |n: &str| schema.columns().iter().any(|c| c.name() == n);
                has("bin_lo") && has("bin_hi") && has("component") && has("case_id")
            })
}

/// (load, revolutions) bins of an LDD file: a drivelanes `ldd.parquet` (one component and case
/// of it, see [`LddPick`]), or columns `load` and `revolutions`, or `load`, `time_s` and
/// `speed_rpm` (revolutions = time speed / 60).
pub fn read_ldd(path: &Path, pick: &LddPick) -> Result<Vec<(f64, f64)>> {
    if is_run_ldd(path) {
        return read_run_ldd(path, pick);
    }
    let src = path.display().to_string();
    let cols = read_columns(path)?;
    let load = column(&cols, "load", &src)?;
    let revs: Vec<f64> = match column(&cols, "revolutions", &src) {
        Ok(r) => r.to_vec(),
        Err(_) => {
            let t = column(&cols, "time_s", &src).map_err(|_| {
                InputError::new(
                    &src,
                    "needs a `revolutions` column, or `time_s` and `speed_rpm`",
                )
                .help(format!(
                    "the columns are: {}",
                    cols.iter()
                        .map(|c| c.0.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?;
            let n = column(&cols, "speed_rpm", &src)?;
            t.iter().zip(n).map(|(t, n)| t * n.abs() / 60.0).collect()
        }
    };
    Ok(load.iter().copied().zip(revs).collect())
}

/// The result of a rating, as `--json` prints it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Rating {
    pub equivalent_load: f64,
    /// The equivalent load's unit: the series channel's own (kN-m from OpenFAST, N m from
    /// drivelanes), N for bearings, N m for gears.
    pub unit: String,
    /// What limits the number, said where it is printed: a series of block means, say.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damage: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub life_revolutions: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cycles: Option<Vec<[f64; 3]>>,
}

/// The LDD's bins, refused where no bin holds revolutions: a rating of nothing would print an
/// infinite life and a damage of -0 as if they were results.
fn loaded_bins(path: &Path, pick: &LddPick) -> Result<Vec<(f64, f64)>> {
    let bins = read_ldd(path, pick)?;
    if !bins.iter().any(|&(_, n)| n > 0.0) {
        return Err(InputError::new(
            &path.display().to_string(),
            format!(
                "has no load bin with revolutions ({} bins, none loaded): there is nothing to rate",
                bins.len()
            ),
        )
        .help("an LDD needs at least one row with revolutions > 0")
        .into());
    }
    Ok(bins)
}

/// ISO 281 rating of an LDD: P_eq over revolutions, L10 at P_eq, Miner damage bin by bin.
pub fn rate_bearing(path: &Path, pick: &LddPick, c: f64, exponent: f64) -> Result<Rating> {
    let bins = loaded_bins(path, pick)?;
    let p_eq = iso281::equivalent_load(&bins, exponent);
    Ok(Rating {
        equivalent_load: p_eq,
        unit: "N".into(),
        warnings: vec![],
        damage: Some(iso281::miner_damage(&bins, c, exponent)),
        life_revolutions: Some(iso281::rating_life_revolutions(c, p_eq, exponent)),
        cycles: None,
    })
}

/// Rainflow (ASTM E1049-85, three-point) and DEL of one channel of a series file, with
/// n_eq = T f_eq equivalent cycles. The file is read as `excitation::files::read_series_of`
/// reads it (CSV, Parquet wide or drivelanes' long series with `case`, OpenFAST .out/.outb,
/// ...), so it has exactly one time column and a uniform step, and T = n dt: n samples stand
/// for n steps, as the run's own shaft DEL counts its window.
pub fn rate_shaft(
    path: &Path,
    case: Option<&str>,
    channel: &str,
    m: f64,
    residue: Residue,
    f_eq_hz: f64,
) -> Result<Rating> {
    let s = crate::excitation::files::read_series_of(path, case)?;
    let ch = s.channel(channel)?;
    let x = &ch.values;
    let n_eq = x.len() as f64 * s.dt_s() * f_eq_hz;
    let cycles = rainflow(x, residue);
    let warnings = recorded_sampling(path)
        .and_then(|note| block_mean_warning(&note, &path.display().to_string()))
        .into_iter()
        .collect();
    Ok(Rating {
        equivalent_load: damage_equivalent_load(&cycles, m, n_eq),
        unit: ch.unit.clone(),
        warnings,
        damage: None,
        life_revolutions: None,
        cycles: Some(
            cycle_table(&cycles)
                .into_iter()
                .map(|(r, mean, c)| [r, mean, c])
                .collect(),
        ),
    })
}

/// How drivelanes wrote a series file, where it says so: the `series: ...; shaft DELs of the
/// run: ...` note of `Prepared::series_sampling`, from an OpenFAST file's description or a
/// Parquet table's `drivelanes.series_sampling` metadata. None for files from elsewhere.
fn recorded_sampling(path: &Path) -> Option<String> {
    const MARK: &str = "series: ";
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let from_text = |text: &str| {
        let at = text.find(MARK)?;
        let line = text[at..].lines().next()?;
        Some(line.trim_end_matches(['\0', ' ']).to_string())
    };
    match ext.as_str() {
        // The description sits in the header, before the first sample.
        "out" | "outb" => {
            use std::io::Read as _;
            let mut head = vec![];
            std::fs::File::open(path)
                .ok()?
                .take(8192)
                .read_to_end(&mut head)
                .ok()?;
            from_text(&String::from_utf8_lossy(&head))
        }
        _ => {
            let file = crate::excitation::files::dataset::dataset_files(path)
                .ok()?
                .into_iter()
                .next()?;
            use parquet::file::reader::{FileReader, SerializedFileReader};
            let reader = SerializedFileReader::new(std::fs::File::open(file).ok()?).ok()?;
            let kv = reader
                .metadata()
                .file_metadata()
                .key_value_metadata()?
                .clone();
            kv.into_iter()
                .find(|k| k.key == "drivelanes.series_sampling")
                .and_then(|k| k.value)
        }
    }
}

/// The warning for a series of block means: its DEL is below a count at the kernel's rate,
/// which is how the run's own shaft DELs count unless the note says otherwise.
fn block_mean_warning(note: &str, src: &str) -> Option<String> {
    let rest = note.strip_prefix("series: block means of ")?;
    let mut words = rest.split_whitespace();
    let steps: f64 = words.next()?.parse().ok()?;
    let dt: f64 = words.nth(2)?.parse().ok()?;
    let rate = 1.0 / (steps * dt);
    let run = note.split("; ").nth(1).unwrap_or("");
    Some(format!(
        "{src} holds block means of {steps} kernel steps ({rate:.0} Hz): the cycles above about {:.0} Hz are averaged out, so this DEL is below a count of every step ({run}); write the series with `--set series.sample_rate_hz=0` to rate them at the kernel's rate",
        rate / 2.0
    ))
}

/// A gear to rate with `rate gear`, as GEAR.toml gives it.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearSpec {
    /// Teeth of the rated gear and of its mate.
    pub teeth: u32,
    pub mating_teeth: u32,
    /// A ring-gear pair (internal teeth).
    #[serde(default)]
    pub internal: bool,
    pub normal_module_m: f64,
    pub pressure_angle_deg: f64,
    #[serde(default)]
    pub helix_angle_deg: f64,
    pub face_width_m: f64,
    /// Tooth contacts per revolution of the LDD (a sun with three planets: 3).
    #[serde(default = "one_contact")]
    pub contacts_per_revolution: u32,
    #[serde(default = "iso_reference")]
    pub sn_beyond_knee: crate::scenario::BeyondKnee,
    #[serde(default)]
    pub factors: crate::scenario::GearFactors,
}

fn one_contact() -> u32 {
    1
}
fn iso_reference() -> crate::scenario::BeyondKnee {
    crate::scenario::BeyondKnee::IsoReference
}

/// Root and flank ratings of one gear.
#[derive(Debug, Clone, serde::Serialize)]
pub struct GearRating {
    pub gear_root: Rating,
    pub gear_flank: Rating,
}

/// ISO 6336 rating of a torque LDD of one gear (`load` in N m on that gear, `revolutions` of it,
/// relative to its carrier): stresses per bin, Miner over the tooth cycles, T_eq per mode with
/// the torque exponent of the curve's finite-life line.
pub fn rate_gear(ldd: &Path, pick: &LddPick, gear: &Path) -> Result<GearRating> {
    use crate::fatigue::iso6336::{self, PairGeometry};
    let src = gear.display().to_string();
    let text = std::fs::read_to_string(gear)
        .map_err(|e| InputError::new(&src, format!("cannot read the file: {e}")))?;
    let spec: GearSpec = toml::from_str(&text).map_err(|e| {
        InputError::new(&src, e.message().to_string())
            .line(e.span().map(|s| text[..s.start].lines().count().max(1)))
    })?;
    // A helix or pressure angle of 45 deg or more is no gear a standard rates (ISO 6336-1's
    // factors cover about 15 to 25 deg pressure and 0 to 45 deg helix angles).
    for (k, v, hi) in [
        ("pressure_angle_deg", spec.pressure_angle_deg, 45.0),
        ("helix_angle_deg", spec.helix_angle_deg, 45.0),
    ] {
        if !(v.is_finite() && (0.0..hi).contains(&v)) {
            return Err(InputError::new(
                &src,
                format!("key `{k}` must be at least 0 and below {hi} deg, got {v}"),
            )
            .into());
        }
    }
    for (k, v) in [
        ("normal_module_m", spec.normal_module_m),
        ("pressure_angle_deg", spec.pressure_angle_deg),
        ("face_width_m", spec.face_width_m),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(
                InputError::new(&src, format!("key `{k}` must be positive, got {v}")).into(),
            );
        }
    }
    if spec.teeth == 0 || spec.mating_teeth == 0 || spec.contacts_per_revolution == 0 {
        return Err(InputError::new(
            &src,
            "teeth, mating_teeth and contacts_per_revolution must be at least 1",
        )
        .into());
    }
    let g = PairGeometry {
        normal_module_m: spec.normal_module_m,
        pressure_angle_deg: spec.pressure_angle_deg,
        helix_angle_deg: spec.helix_angle_deg,
        face_width_m: spec.face_width_m,
        pinion_teeth: spec.teeth.min(spec.mating_teeth),
        wheel_teeth: spec.teeth.max(spec.mating_teeth),
        internal: spec.internal,
    };
    let beta = spec.helix_angle_deg.to_radians();
    let base_radius =
        spec.normal_module_m * spec.teeth as f64 / (2.0 * beta.cos()) * g.alpha_t().cos();
    let bins = loaded_bins(ldd, pick)?;
    let k = &spec.factors;
    let (pitting, root) = iso6336::life_curves(k.material, spec.sn_beyond_knee);
    let mut out = [(0.0, 0.0, 0.0); 2]; // damage, sum n T^p, cycles
    let exponent = [root.stress_exponent(), pitting.stress_exponent() / 2.0];
    for &(torque, revs) in &bins {
        let n = revs * spec.contacts_per_revolution as f64;
        let force = torque / base_radius;
        let r = [
            iso6336::root_stress_mpa(force, &g, k)
                / (k.sigma_flim_mpa * k.y_st * k.root_life_factors),
            iso6336::contact_stress_mpa(force, &g, k) / (k.sigma_hlim_mpa * k.flank_life_factors),
        ];
        let curves = [root, pitting];
        for m in 0..2 {
            out[m].0 += n / curves[m].cycles_to_failure(r[m]);
            out[m].1 += n * torque.abs().powf(exponent[m]);
            out[m].2 += n;
        }
    }
    let revolutions: f64 = bins.iter().map(|(_, n)| n).sum();
    // Life: the revolutions of this spectrum at which Miner's sum reaches 1.
    let rating = |m: usize| Rating {
        unit: "N m".into(),
        warnings: vec![],
        equivalent_load: if out[m].2 > 0.0 {
            (out[m].1 / out[m].2).powf(1.0 / exponent[m])
        } else {
            0.0
        },
        damage: Some(out[m].0),
        life_revolutions: (out[m].0 > 0.0).then(|| revolutions / out[m].0),
        cycles: None,
    };
    Ok(GearRating {
        gear_root: rating(0),
        gear_flank: rating(1),
    })
}
