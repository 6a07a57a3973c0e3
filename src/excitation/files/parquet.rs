//! Parquet series: wide (a time column and one numeric column per channel, units from
//! `name (unit)` or a drivelanes name suffix) or long, as drivelanes writes `series.parquet`
//! (`case_id`, `channel`, `t_s`, `value`: one case picked, its channels side by side); and the
//! column reader behind both, which `drivelanes rate` uses as well.

use super::series::{check_time, csv_name_unit, FileChannel, SeriesFile};
use crate::error::{InputError, Result};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use std::path::Path;

/// A unit from a drivelanes-style name suffix (`rotor_torque_nm`), for columns without one.
fn suffix_unit(name: &str) -> (String, String) {
    const SUFFIXES: &[(&str, &str)] = &[
        ("_knm", "kN m"),
        ("_nm", "N m"),
        ("_mps", "m/s"),
        ("_rpm", "rpm"),
        ("_radps", "rad/s"),
        ("_n", "N"),
        ("_w", "W"),
        ("_rad", "rad"),
        ("_s", "s"),
    ];
    let (n, u) = csv_name_unit(name);
    if !u.is_empty() {
        return (n, u);
    }
    for (suf, unit) in SUFFIXES {
        if n.to_ascii_lowercase().ends_with(suf) {
            return (n, unit.to_string());
        }
    }
    (n, String::new())
}

/// One column of a Parquet file: numbers (any integer or float type, as f64) or text.
pub enum ParquetColumn {
    Numbers(Vec<f64>),
    Text(Vec<String>),
}

impl ParquetColumn {
    fn is_empty(&self) -> bool {
        match self {
            ParquetColumn::Numbers(v) => v.is_empty(),
            ParquetColumn::Text(v) => v.is_empty(),
        }
    }
}

/// Columns a drivelanes long series table has.
fn is_long_series(names: &[String]) -> bool {
    ["case_id", "channel", "value", "t_s"]
        .iter()
        .all(|k| names.iter().any(|n| n == k))
}

/// A Parquet series; `case` picks one case of a long drivelanes table.
pub(super) fn parse_parquet(src: &str, path: &Path, case: Option<&str>) -> Result<SeriesFile> {
    let (names, cols): (Vec<String>, Vec<ParquetColumn>) =
        parquet_table(src, path)?.into_iter().unzip();
    if is_long_series(&names) {
        return long_series(src, &names, cols, case);
    }
    if let Some(c) = case {
        return Err(InputError::new(
            src,
            format!("holds one series, so there is no case `{c}` to pick"),
        )
        .help("--case picks one case of a drivelanes series table (RUN/series: case_id, channel, t_s, value)")
        .into());
    }
    let mut numeric = Vec::with_capacity(cols.len());
    for (name, col) in names.iter().zip(cols) {
        match col {
            ParquetColumn::Numbers(v) => numeric.push((name.clone(), v)),
            ParquetColumn::Text(_) => {
                return Err(InputError::new(
                    src,
                    format!(
                        "column `{name}` holds text; a wide series needs numbers in every column"
                    ),
                )
                .into())
            }
        }
    }
    let heads: Vec<(String, String)> = numeric.iter().map(|(n, _)| csv_name_unit(n)).collect();
    let ti = super::series::time_index(src, &heads, None, false)?;
    let mut cols: Vec<Vec<f64>> = numeric.into_iter().map(|(_, v)| v).collect();
    let time = std::mem::take(&mut cols[ti]);
    let lines: Vec<usize> = (1..=time.len()).collect();
    check_time(src, &time, &lines)?;
    let channels = cols
        .into_iter()
        .zip(&names)
        .enumerate()
        .filter(|(j, _)| *j != ti)
        .map(|(_, (values, name))| {
            let (name, unit) = suffix_unit(name);
            FileChannel { name, unit, values }
        })
        .collect();
    Ok(SeriesFile {
        source: src.to_string(),
        time_s: time,
        channels,
    })
}

/// One case of a long table, each channel a column: every channel must have the same times.
fn long_series(
    src: &str,
    names: &[String],
    mut cols: Vec<ParquetColumn>,
    case: Option<&str>,
) -> Result<SeriesFile> {
    let fail = |m: String| -> crate::error::Error { InputError::new(src, m).into() };
    let mut take = |key: &str| {
        std::mem::replace(
            &mut cols[names.iter().position(|n| n == key).unwrap()],
            ParquetColumn::Text(vec![]),
        )
    };
    let (ParquetColumn::Text(ids), ParquetColumn::Text(chans)) = (take("case_id"), take("channel"))
    else {
        return Err(fail(
            "columns `case_id` and `channel` must hold text".into(),
        ));
    };
    let (ParquetColumn::Numbers(t), ParquetColumn::Numbers(v)) = (take("t_s"), take("value"))
    else {
        return Err(fail("columns `t_s` and `value` must hold numbers".into()));
    };
    // drivelanes' own series carry each row's unit; without the column it comes from the name.
    let units = names.iter().position(|n| n == "unit").and_then(|j| {
        match std::mem::replace(&mut cols[j], ParquetColumn::Text(vec![])) {
            ParquetColumn::Text(u) if u.len() == ids.len() => Some(u),
            _ => None,
        }
    });
    let cases: std::collections::BTreeSet<&str> = ids.iter().map(String::as_str).collect();
    let list = || {
        let mut l: Vec<&str> = cases.iter().copied().take(12).collect();
        if cases.len() > 12 {
            l.push("...");
        }
        l.join(", ")
    };
    let case = match case {
        Some(c) if cases.contains(c) => c,
        Some(c) => {
            return Err(InputError::new(src, format!("has no case `{c}`"))
                .help(format!("its cases: {}", list()))
                .into())
        }
        None if cases.len() == 1 => cases.iter().next().copied().unwrap_or_default(),
        None => {
            return Err(InputError::new(
                src,
                format!("holds {} cases; say which with --case", cases.len()),
            )
            .help(format!("its cases: {}", list()))
            .into())
        }
    };
    // Channels in the order the file first lists them, each with its own times.
    let mut channels: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut unit_of: Vec<Option<String>> = Vec::new();
    for i in (0..ids.len()).filter(|&i| ids[i] == case) {
        let k = match channels.iter().position(|c| c.0 == chans[i]) {
            Some(k) => k,
            None => {
                channels.push((chans[i].clone(), vec![], vec![]));
                unit_of.push(units.as_ref().map(|u| u[i].clone()));
                channels.len() - 1
            }
        };
        channels[k].1.push(t[i]);
        channels[k].2.push(v[i]);
    }
    let time = channels.first().map(|c| c.1.clone()).unwrap_or_default();
    if let Some(c) = channels.iter().find(|c| c.1 != time) {
        return Err(fail(format!(
            "case `{case}`: channel `{}` has other times than `{}` ({} samples against {})",
            c.0,
            channels[0].0,
            c.1.len(),
            time.len()
        )));
    }
    let lines: Vec<usize> = (1..=time.len()).collect();
    check_time(src, &time, &lines)?;
    Ok(SeriesFile {
        source: format!("{src} (case {case})"),
        time_s: time,
        channels: channels
            .into_iter()
            .zip(unit_of)
            .map(|((name, _, values), unit)| match unit {
                Some(unit) => FileChannel { name, unit, values },
                None => {
                    let (name, unit) = suffix_unit(&name);
                    FileChannel { name, unit, values }
                }
            })
            .collect(),
    })
}

thread_local! {
    /// Set while this thread decodes a Parquet file under [`decoding`].
    static DECODING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Decodes Parquet file `path` with `f`, a panic inside the decoder turned into an error that
/// names the file: the parquet crate indexes some buffers by values it read from the file, so a
/// damaged page can panic it where a user should get exit 2 and the file's name. The panic's
/// own message is kept off stderr.
pub fn decoding<T>(path: &Path, f: impl FnOnce() -> Result<T>) -> Result<T> {
    static QUIET: std::sync::Once = std::sync::Once::new();
    QUIET.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !DECODING.with(|d| d.get()) {
                previous(info);
            }
        }));
    });
    let was = DECODING.with(|d| d.replace(true));
    let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    DECODING.with(|d| d.set(was));
    out.unwrap_or_else(|panic| {
        let why = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(crate::error::InputError::new(
            &path.display().to_string(),
            format!("is damaged: its Parquet pages cannot be decoded ({why})"),
        )
        .help("a file a run wrote: `drivelanes run --resume` recomputes damaged batches; a merged table: run the study again")
        .into())
    })
}

/// Every column of a Parquet file, or of a table's dataset folder (its parts one after the
/// other), by name: numbers as finite f64, text as strings. A null, a non-finite number or
/// another type is refused with its column and row.
pub fn parquet_table(src: &str, path: &Path) -> Result<Vec<(String, ParquetColumn)>> {
    let files = super::dataset::dataset_files(path)?;
    let mut table: Option<Vec<(String, ParquetColumn)>> = None;
    for f in &files {
        let part_src = if files.len() > 1 {
            f.display().to_string()
        } else {
            src.to_string()
        };
        let next = decoding(f, || parquet_file_table(&part_src, f))?;
        let Some(t) = table.as_mut() else {
            table = Some(next);
            continue;
        };
        let same = t.len() == next.len() && t.iter().zip(&next).all(|(a, b)| a.0 == b.0);
        if !same {
            return Err(InputError::new(
                &part_src,
                "has other columns than the dataset's first file",
            )
            .into());
        }
        for ((name, all), (_, more)) in t.iter_mut().zip(next) {
            match (all, more) {
                (ParquetColumn::Numbers(a), ParquetColumn::Numbers(b)) => a.extend(b),
                (ParquetColumn::Text(a), ParquetColumn::Text(b)) => a.extend(b),
                // A file without rows types its columns as numbers.
                (_, b) if b.is_empty() => {}
                (a, b) if a.is_empty() => *a = b,
                _ => {
                    return Err(InputError::new(
                        &part_src,
                        format!("column `{name}` holds numbers in one part and text in another"),
                    )
                    .into())
                }
            }
        }
    }
    Ok(table.unwrap_or_default())
}

fn parquet_file_table(src: &str, path: &Path) -> Result<Vec<(String, ParquetColumn)>> {
    let fail = |m: String| -> crate::error::Error { InputError::new(src, m).into() };
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
    let reader = SerializedFileReader::new(file)
        .map_err(|e| fail(format!("is not a readable Parquet file: {e}")))?;
    let names: Vec<String> = reader
        .metadata()
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    let mut cols: Vec<Option<ParquetColumn>> = (0..names.len()).map(|_| None).collect();
    let rows = reader
        .get_row_iter(None)
        .map_err(|e| fail(format!("cannot read its rows: {e}")))?;
    for (i, row) in rows.enumerate() {
        let row = row.map_err(|e| fail(format!("row {i}: {e}")))?;
        for (j, (_, field)) in row.get_column_iter().enumerate() {
            let number = match field {
                Field::Double(x) => Some(*x),
                Field::Float(x) => Some(*x as f64),
                Field::Long(x) => Some(*x as f64),
                Field::Int(x) => Some(*x as f64),
                Field::Str(_) => None,
                other => {
                    return Err(fail(format!(
                        "column `{}` row {i} is neither a number nor text ({other})",
                        names[j]
                    )))
                }
            };
            let col = cols[j].get_or_insert_with(|| match number {
                Some(_) => ParquetColumn::Numbers(vec![]),
                None => ParquetColumn::Text(vec![]),
            });
            match (col, number, field) {
                (ParquetColumn::Numbers(c), Some(v), _) if v.is_finite() => c.push(v),
                (ParquetColumn::Numbers(_), Some(_), _) => {
                    return Err(fail(format!("column `{}` row {i} is not finite", names[j])))
                }
                (ParquetColumn::Text(c), None, Field::Str(s)) => c.push(s.clone()),
                _ => {
                    return Err(fail(format!(
                        "column `{}` row {i} mixes numbers and text",
                        names[j]
                    )))
                }
            }
        }
    }
    Ok(names
        .into_iter()
        .zip(cols)
        .map(|(n, c)| (n, c.unwrap_or(ParquetColumn::Numbers(vec![]))))
        .collect())
}
