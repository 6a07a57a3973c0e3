//! What the report reads back from a run folder (or a sharded run's parts): the manifests, the
//! per-case tables, lifetime.parquet and, where present, the modal tables. The series table can
//! hold tens of millions of rows, so it is read column by column in chunks and filtered to the
//! cases and channels the report draws; everything else is small and read row-wise.

use crate::error::{Error, Result};
use crate::output::layout::RunFolder;
use crate::output::manifest;
use crate::output::read::{failure_mode, number, read_table, text};
use parquet::column::reader::ColumnReader;
use parquet::data_type::ByteArray;
use parquet::file::reader::{FileReader, SerializedFileReader};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

pub struct CaseInfo {
    pub case_id: String,
    pub design: String,
    pub variant: String,
    pub wind_speed_mps: f64,
    pub fault: String,
    /// The wind bin's probability; None where the study has no Weibull weighting.
    pub probability: Option<f64>,
    pub duration_s: f64,
    pub status: String,
}

pub struct LifetimeEntry {
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: crate::fatigue::mode::FailureMode,
    pub exponent: f64,
    pub unit: String,
    pub damage: Option<f64>,
    pub damage_ci_low: Option<f64>,
    pub damage_ci_high: Option<f64>,
    pub equivalent_load: f64,
    pub seeds: i64,
    pub load_change_pct: Option<f64>,
    pub load_change_ci_low_pct: Option<f64>,
    pub load_change_ci_high_pct: Option<f64>,
    pub damage_change_pct: Option<f64>,
    pub damage_change_ci_low_pct: Option<f64>,
    pub damage_change_ci_high_pct: Option<f64>,
    pub equivalent_load_ci_low: Option<f64>,
    pub equivalent_load_ci_high: Option<f64>,
    pub damage_validated_share: Option<f64>,
    pub precision_noise_pct: Option<f64>,
    pub note: Option<String>,
}

impl LifetimeEntry {
    /// The row as the lifetime weighting made it, so that the report picks the verdict's lines
    /// as the run's summary does (`fatigue::verdict::headline`).
    pub fn as_row(&self) -> crate::fatigue::lifetime::LifetimeRow {
        use crate::fatigue::verdict::PairedChange;
        let pairs = self.seeds.max(0) as usize;
        let change = |c: Option<f64>, lo: Option<f64>, hi: Option<f64>| {
            c.map(|change_pct| PairedChange {
                change_pct,
                interval_pct: lo.zip(hi),
                pairs,
            })
        };
        crate::fatigue::lifetime::LifetimeRow {
            design: self.design.clone(),
            variant: self.variant.clone(),
            component: self.component.clone(),
            mode: self.mode,
            exponent: self.exponent,
            unit: self.unit.clone(),
            damage: self.damage,
            damage_ci: self.damage_ci_low.zip(self.damage_ci_high),
            damage_validated_share: self.damage_validated_share,
            equivalent_load: self.equivalent_load,
            equivalent_load_ci: self
                .equivalent_load_ci_low
                .zip(self.equivalent_load_ci_high),
            seeds: pairs,
            load_change: change(
                self.load_change_pct,
                self.load_change_ci_low_pct,
                self.load_change_ci_high_pct,
            ),
            damage_change: change(
                self.damage_change_pct,
                self.damage_change_ci_low_pct,
                self.damage_change_ci_high_pct,
            ),
            precision_noise_pct: self.precision_noise_pct,
            note: self.note.clone(),
            pairing: None,
        }
    }
}

pub struct LddRow {
    pub case_id: String,
    pub component: String,
    pub unit: String,
    pub bin_hi: f64,
    pub revolutions: f64,
}

pub struct SpectrumLine {
    pub frequency_hz: f64,
    pub amplitude: f64,
    pub excitations: String,
}

pub struct CampbellLine {
    pub variant: String,
    pub excitation: String,
    pub kind: String,
    pub hz_per_rotor_rpm: f64,
    pub rated_rotor_speed_rpm: f64,
    pub min_rotor_speed_rpm: f64,
    /// A crossing of this excitation with a mode: (mode frequency, rotor speed, near rated).
    pub crossing: Option<(f64, f64, bool)>,
}

pub struct Modal {
    pub folder: PathBuf,
    /// Per variant: the natural frequencies with their labels.
    pub modes: BTreeMap<String, Vec<(f64, String)>>,
    pub campbell: Vec<CampbellLine>,
}

pub struct RunData {
    pub dir: PathBuf,
    /// The folders holding per-case tables: the run, or its parts.
    pub folders: Vec<RunFolder>,
    pub manifests: Vec<serde_json::Value>,
    pub cases: Vec<CaseInfo>,
    pub lifetime: Vec<LifetimeEntry>,
    pub baseline: String,
    /// The lifetime table's weighting (its `drivelanes.lifetime_weighting` metadata); none in
    /// tables written before it was recorded.
    pub weighting: Option<crate::fatigue::lifetime::Weighting>,
    pub ldd: Vec<LddRow>,
    /// Per case and channel: (mean, std) from channel_stats.parquet.
    pub stats: HashMap<(String, String), (f64, f64)>,
    /// Per case and channel: the Welch spectrum's lines with their excitation marks.
    pub spectra: BTreeMap<(String, String, String), Vec<SpectrumLine>>,
    /// Cases with a time series (from series.parquet's row-group statistics and cases).
    pub has_series: bool,
    pub modal: Option<Modal>,
    /// lifetime_classes' rows, where the study has event classes.
    pub classes: Vec<ClassEntry>,
}

impl ClassEntry {
    /// (design, variant, component, mode).
    pub fn key(&self) -> [&str; 4] {
        [&self.design, &self.variant, &self.component, &self.mode]
    }
}

/// One row of lifetime_classes as the report draws it.
#[derive(Debug, Clone)]
pub struct ClassEntry {
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: String,
    pub class: String,
    pub dlc: Option<String>,
    pub damage: Option<f64>,
    pub damage_share: f64,
}

fn need(v: Option<f64>, key: &str, path: &Path, i: usize) -> Result<f64> {
    v.ok_or_else(|| Error::Usage(format!("{} row {i}: `{key}` is null", path.display())))
}

pub fn load(dir: &Path) -> Result<RunData> {
    if !dir.is_dir() {
        return Err(Error::Usage(format!(
            "report: {} is not a folder; give a run folder (the one holding _manifest.json, or a sharded run's _part=I folders)",
            dir.display()
        )));
    }
    let folders = match crate::output::run_damage::parts_of(dir)? {
        Some(parts) => parts,
        None => vec![RunFolder::whole(dir)],
    };
    let mut manifests = vec![];
    for f in &folders {
        let m = f.state_dir().join(manifest::FILE);
        let text = std::fs::read_to_string(&m).map_err(|_| {
            Error::Usage(format!(
                "report: {} has no {}: it is not a finished run folder",
                f.describe(),
                manifest::FILE
            ))
        })?;
        manifests.push(
            serde_json::from_str(&text)
                .map_err(|e| Error::Usage(format!("report: {}: {e}", m.display())))?,
        );
    }
    let lifetime_path = RunFolder::whole(dir).table("lifetime");
    if !lifetime_path.exists() {
        return Err(Error::Usage(format!(
            "report: {} has no lifetime table (lifetime/data.parquet); for a sharded run, run `drivelanes aggregate {}` first",
            dir.display(),
            dir.display()
        )));
    }
    let (lifetime, baseline, weighting) = read_lifetime(&lifetime_path)?;
    let mut data = RunData {
        dir: dir.to_path_buf(),
        folders: folders.clone(),
        manifests,
        cases: vec![],
        lifetime,
        baseline,
        weighting,
        ldd: vec![],
        stats: HashMap::new(),
        spectra: BTreeMap::new(),
        has_series: false,
        modal: None,
        classes: vec![],
    };
    let classes = RunFolder::whole(dir).table("lifetime_classes");
    if classes.exists() {
        let t = read_table(&classes)?;
        for (i, r) in t.rows.iter().enumerate() {
            data.classes.push(ClassEntry {
                design: text(r, "design", &classes, i)?,
                variant: text(r, "variant", &classes, i)?,
                component: text(r, "component", &classes, i)?,
                mode: text(r, "mode", &classes, i)?,
                class: text(r, "class", &classes, i)?,
                dlc: match r.get("dlc") {
                    Some(parquet::record::Field::Str(s)) => Some(s.clone()),
                    _ => None,
                },
                damage: number(r, "damage", &classes, i)?,
                damage_share: need(
                    number(r, "damage_share", &classes, i)?,
                    "damage_share",
                    &classes,
                    i,
                )?,
            });
        }
    }
    for f in &folders {
        // Each table's folder: a table of many batches continues over several files.
        read_cases(&f.table_dir("cases"), &mut data.cases)?;
        read_ldd(&f.table_dir("ldd"), &mut data.ldd)?;
        read_stats(&f.table_dir("channel_stats"), &mut data.stats)?;
        let spectra = f.table_dir("spectra");
        if spectra.exists() {
            read_spectra(&spectra, &mut data.spectra)?;
        }
        data.has_series |= f.table("series").exists();
    }
    data.modal = [dir.join("modal"), dir.to_path_buf()]
        .into_iter()
        .map(RunFolder::whole)
        .find(|f| f.table("campbell").exists() && f.table("modes").exists())
        .map(|f| read_modal(&f))
        .transpose()?;
    Ok(data)
}

type LifetimeRead = (
    Vec<LifetimeEntry>,
    String,
    Option<crate::fatigue::lifetime::Weighting>,
);

fn read_lifetime(path: &Path) -> Result<LifetimeRead> {
    let t = read_table(path)?;
    let weighting = t
        .metadata
        .get("drivelanes.lifetime_weighting")
        .and_then(|s| serde_json::from_str(s).ok());
    let baseline = t
        .metadata
        .get("drivelanes.lifetime")
        .and_then(|s| serde_json::from_str::<serde_json::Value>(s).ok())
        .and_then(|v| v["baseline"].as_str().map(str::to_string))
        .unwrap_or_default();
    let mut out = vec![];
    for (i, r) in t.rows.iter().enumerate() {
        out.push(LifetimeEntry {
            design: text(r, "design", path, i)?,
            variant: text(r, "variant", path, i)?,
            component: text(r, "component", path, i)?,
            mode: failure_mode(r, "mode", path, i)?,
            exponent: number(r, "exponent", path, i)?.unwrap_or(f64::NAN),
            unit: text(r, "unit", path, i)?,
            damage: number(r, "damage", path, i)?,
            damage_ci_low: number(r, "damage_ci_low", path, i)?,
            damage_ci_high: number(r, "damage_ci_high", path, i)?,
            equivalent_load: need(
                number(r, "equivalent_load", path, i)?,
                "equivalent_load",
                path,
                i,
            )?,
            seeds: need(number(r, "seeds", path, i)?, "seeds", path, i)? as i64,
            load_change_pct: number(r, "load_change_pct", path, i)?,
            load_change_ci_low_pct: number(r, "load_change_ci_low_pct", path, i)?,
            load_change_ci_high_pct: number(r, "load_change_ci_high_pct", path, i)?,
            damage_change_pct: number(r, "damage_change_pct", path, i)?,
            damage_change_ci_low_pct: number(r, "damage_change_ci_low_pct", path, i)?,
            damage_change_ci_high_pct: number(r, "damage_change_ci_high_pct", path, i)?,
            equivalent_load_ci_low: number(r, "equivalent_load_ci_low", path, i)?,
            equivalent_load_ci_high: number(r, "equivalent_load_ci_high", path, i)?,
            damage_validated_share: number(r, "damage_validated_share", path, i)?,
            precision_noise_pct: number(r, "precision_noise_pct", path, i)?,
            note: match r.get("note") {
                Some(parquet::record::Field::Str(s)) => Some(s.clone()),
                _ => None,
            },
        });
    }
    Ok((out, baseline, weighting))
}

fn read_cases(path: &Path, out: &mut Vec<CaseInfo>) -> Result<()> {
    let t = read_table(path)?;
    for (i, r) in t.rows.iter().enumerate() {
        out.push(CaseInfo {
            case_id: text(r, "case_id", path, i)?,
            design: text(r, "design", path, i)?,
            variant: text(r, "variant", path, i)?,
            wind_speed_mps: number(r, "wind_speed_mps", path, i)?.unwrap_or(f64::NAN),
            fault: text(r, "fault", path, i)?,
            probability: number(r, "wind_bin_probability", path, i)?,
            duration_s: need(number(r, "duration_s", path, i)?, "duration_s", path, i)?,
            status: text(r, "status", path, i)?,
        });
    }
    Ok(())
}

fn read_ldd(path: &Path, out: &mut Vec<LddRow>) -> Result<()> {
    let t = read_table(path)?;
    for (i, r) in t.rows.iter().enumerate() {
        out.push(LddRow {
            case_id: text(r, "case_id", path, i)?,
            component: text(r, "component", path, i)?,
            unit: text(r, "unit", path, i)?,
            bin_hi: number(r, "bin_hi", path, i)?.unwrap_or(f64::INFINITY),
            revolutions: need(number(r, "revolutions", path, i)?, "revolutions", path, i)?,
        });
    }
    Ok(())
}

fn read_stats(path: &Path, out: &mut HashMap<(String, String), (f64, f64)>) -> Result<()> {
    let t = read_table(path)?;
    for (i, r) in t.rows.iter().enumerate() {
        let key = (text(r, "case_id", path, i)?, text(r, "channel", path, i)?);
        let mean = number(r, "mean", path, i)?.unwrap_or(f64::NAN);
        let std = number(r, "std", path, i)?.unwrap_or(f64::NAN);
        out.insert(key, (mean, std));
    }
    Ok(())
}

fn read_spectra(
    path: &Path,
    out: &mut BTreeMap<(String, String, String), Vec<SpectrumLine>>,
) -> Result<()> {
    let t = read_table(path)?;
    for (i, r) in t.rows.iter().enumerate() {
        let key = (
            text(r, "case_id", path, i)?,
            text(r, "channel", path, i)?,
            text(r, "unit", path, i)?,
        );
        out.entry(key).or_default().push(SpectrumLine {
            frequency_hz: need(number(r, "frequency_hz", path, i)?, "frequency_hz", path, i)?,
            amplitude: need(number(r, "amplitude", path, i)?, "amplitude", path, i)?,
            excitations: text(r, "excitations", path, i)?,
        });
    }
    Ok(())
}

fn read_modal(folder: &RunFolder) -> Result<Modal> {
    let mp = folder.table("modes");
    let t = read_table(&mp)?;
    let mut modes: BTreeMap<String, Vec<(f64, String)>> = BTreeMap::new();
    for (i, r) in t.rows.iter().enumerate() {
        modes.entry(text(r, "variant", &mp, i)?).or_default().push((
            need(number(r, "frequency_hz", &mp, i)?, "frequency_hz", &mp, i)?,
            text(r, "label", &mp, i)?,
        ));
    }
    let cp = folder.table("campbell");
    let t = read_table(&cp)?;
    let mut campbell = vec![];
    for (i, r) in t.rows.iter().enumerate() {
        let f = |k: &str| -> Result<f64> { need(number(r, k, &cp, i)?, k, &cp, i) };
        let crossing = match (
            number(r, "mode_frequency_hz", &cp, i)?,
            number(r, "crossing_rotor_speed_rpm", &cp, i)?,
        ) {
            (Some(fm), Some(n)) => Some((fm, n, f("near_rated")? != 0.0)),
            _ => None,
        };
        campbell.push(CampbellLine {
            variant: text(r, "variant", &cp, i)?,
            excitation: text(r, "excitation", &cp, i)?,
            kind: text(r, "kind", &cp, i)?,
            hz_per_rotor_rpm: f("hz_per_rotor_rpm")?,
            rated_rotor_speed_rpm: f("rated_rotor_speed_rpm")?,
            min_rotor_speed_rpm: f("min_rotor_speed_rpm")?,
            crossing,
        });
    }
    Ok(Modal {
        folder: folder.root().to_path_buf(),
        modes,
        campbell,
    })
}

/// (case id, channel).
type TraceKey = (String, String);

/// One channel's samples of one case: times (s) and values.
#[derive(Default)]
pub struct Trace {
    pub t_s: Vec<f64>,
    pub value: Vec<f64>,
}

/// Reads the samples of `cases` x `channels` from every folder's series.parquet, in chunks of
/// the four columns side by side so that memory stays with what is kept.
pub fn read_series(
    folders: &[RunFolder],
    cases: &BTreeSet<String>,
    channels: &BTreeSet<String>,
) -> Result<HashMap<(String, String), Trace>> {
    let mut out: HashMap<(String, String), Trace> = HashMap::new();
    for f in folders {
        for path in series_files(f)? {
            crate::excitation::files::parquet::decoding(&path, || {
                read_series_file(&path, cases, channels, &mut out)
            })?;
        }
    }
    Ok(out)
}

fn read_series_file(
    path: &Path,
    cases: &BTreeSet<String>,
    channels: &BTreeSet<String>,
    out: &mut HashMap<(String, String), Trace>,
) -> Result<()> {
    let fail = |m: String| Error::Usage(format!("{}: {m}", path.display()));
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
    let reader = SerializedFileReader::new(file)
        .map_err(|e| fail(format!("is not a readable Parquet file: {e}")))?;
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let column = |name: &str| {
        (0..schema.num_columns())
            .find(|&i| schema.column(i).name() == name)
            .ok_or_else(|| fail(format!("has no column `{name}`")))
    };
    let idx = [
        column("case_id")?,
        column("channel")?,
        column("t_s")?,
        column("value")?,
    ];
    const CHUNK: usize = 1 << 16;
    for g in 0..reader.num_row_groups() {
        let rg = reader
            .get_row_group(g)
            .map_err(|e| fail(format!("row group {g}: {e}")))?;
        let reader_of = |i: usize| {
            rg.get_column_reader(i)
                .map_err(|e| fail(format!("row group {g}, column {i}: {e}")))
        };
        let (
            ColumnReader::ByteArrayColumnReader(mut case_r),
            ColumnReader::ByteArrayColumnReader(mut chan_r),
            ColumnReader::DoubleColumnReader(mut t_r),
            ColumnReader::DoubleColumnReader(mut v_r),
        ) = (
            reader_of(idx[0])?,
            reader_of(idx[1])?,
            reader_of(idx[2])?,
            reader_of(idx[3])?,
        )
        else {
            return Err(fail(
                "columns case_id, channel, t_s, value are not text, text, double, double".into(),
            ));
        };
        let (mut case_v, mut chan_v, mut t_v, mut v_v): (
            Vec<ByteArray>,
            Vec<ByteArray>,
            Vec<f64>,
            Vec<f64>,
        ) = (vec![], vec![], vec![], vec![]);
        // The trace of the last (case, channel) pair seen, so that a run of rows of one trace
        // is looked up once.
        let mut last: Option<(ByteArray, ByteArray, Option<TraceKey>)> = None;
        loop {
            case_v.clear();
            chan_v.clear();
            t_v.clear();
            v_v.clear();
            let read = |e: parquet::errors::ParquetError| fail(format!("row group {g}: {e}"));
            let (n, _, _) = case_r
                .read_records(CHUNK, None, None, &mut case_v)
                .map_err(read)?;
            if n == 0 {
                break;
            }
            chan_r
                .read_records(n, None, None, &mut chan_v)
                .map_err(read)?;
            t_r.read_records(n, None, None, &mut t_v).map_err(read)?;
            v_r.read_records(n, None, None, &mut v_v).map_err(read)?;
            if chan_v.len() != n || t_v.len() != n || v_v.len() != n {
                return Err(fail(format!(
                    "row group {g}: its columns have different lengths"
                )));
            }
            let mut k = 0;
            while k < n {
                let same = matches!(&last, Some((c, h, _)) if *c == case_v[k] && *h == chan_v[k]);
                if !same {
                    let key = match (
                        std::str::from_utf8(case_v[k].data()),
                        std::str::from_utf8(chan_v[k].data()),
                    ) {
                        (Ok(c), Ok(h)) if cases.contains(c) && channels.contains(h) => {
                            Some((c.to_string(), h.to_string()))
                        }
                        _ => None,
                    };
                    last = Some((case_v[k].clone(), chan_v[k].clone(), key));
                }
                // The run of rows from k that belongs to the same trace.
                let mut end = k + 1;
                while end < n && case_v[end] == case_v[k] && chan_v[end] == chan_v[k] {
                    end += 1;
                }
                if let Some((_, _, Some(key))) = &last {
                    let tr = out.entry(key.clone()).or_default();
                    tr.t_s.extend_from_slice(&t_v[k..end]);
                    tr.value.extend_from_slice(&v_v[k..end]);
                }
                k = end;
            }
        }
    }
    Ok(())
}

/// The files of a folder's series table, in row order (none where it has no series).
fn series_files(f: &RunFolder) -> Result<Vec<std::path::PathBuf>> {
    let dir = f.table_dir("series");
    if !dir.exists() {
        return Ok(vec![]);
    }
    crate::excitation::files::dataset::dataset_files(&dir)
}

/// The case ids that series.parquet holds, from its case_id column alone.
pub fn series_cases(folders: &[RunFolder]) -> Result<BTreeSet<String>> {
    let mut out = BTreeSet::new();
    for path in folders
        .iter()
        .map(series_files)
        .collect::<Result<Vec<_>>>()?
        .concat()
    {
        crate::excitation::files::parquet::decoding(&path, || {
            let fail = |m: String| Error::Usage(format!("{}: {m}", path.display()));
            let file = std::fs::File::open(&path)
                .map_err(|e| fail(format!("cannot read the file: {e}")))?;
            let reader = SerializedFileReader::new(file)
                .map_err(|e| fail(format!("is not a readable Parquet file: {e}")))?;
            let schema = reader.metadata().file_metadata().schema_descr_ptr();
            let Some(col) =
                (0..schema.num_columns()).find(|&i| schema.column(i).name() == "case_id")
            else {
                return Err(fail("has no column `case_id`".into()));
            };
            for g in 0..reader.num_row_groups() {
                let rg = reader
                    .get_row_group(g)
                    .map_err(|e| fail(format!("row group {g}: {e}")))?;
                let ColumnReader::ByteArrayColumnReader(mut r) = rg
                    .get_column_reader(col)
                    .map_err(|e| fail(format!("row group {g}: {e}")))?
                else {
                    return Err(fail("column case_id is not text".into()));
                };
                let mut values: Vec<ByteArray> = vec![];
                loop {
                    values.clear();
                    let (n, _, _) = r
                        .read_records(1 << 16, None, None, &mut values)
                        .map_err(|e| fail(format!("row group {g}: {e}")))?;
                    if n == 0 {
                        break;
                    }
                    let mut last: Option<&ByteArray> = None;
                    for v in &values {
                        if last != Some(v) {
                            out.insert(String::from_utf8_lossy(v.data()).into_owned());
                            last = Some(v);
                        }
                    }
                }
            }
            Ok(())
        })?;
    }
    Ok(out)
}
