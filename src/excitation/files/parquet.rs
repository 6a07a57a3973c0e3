//! Parquet series in wide form: a time column and one numeric column per channel, units from
//! `name (unit)` or a drivelanes name suffix; and the column reader behind it, which
//! `drivelanes rate` uses as well.

use super::{check_time, csv_name_unit, FileChannel, SeriesFile};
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

/// Parquet in wide form: a time column (time, t, time_s or t_s) and one numeric column per
/// channel, named `name (unit)` or with a drivelanes unit suffix.
pub(super) fn parse_parquet(src: &str, path: &Path) -> Result<SeriesFile> {
    let fail = |m: String| -> crate::error::Error { InputError::new(src, m).into() };
    let (names, mut cols): (Vec<String>, Vec<Vec<f64>>) =
        parquet_columns(src, path)?.into_iter().unzip();
    let ti = names
        .iter()
        .position(|n| {
            ["time", "t", "time_s", "t_s"]
                .contains(&csv_name_unit(n).0.to_ascii_lowercase().as_str())
        })
        .ok_or_else(|| {
            InputError::new(src, "has no time column").help(format!(
                "name one column time, t, time_s or t_s; the columns are: {}",
                names.join(", ")
            ))
        })?;
    let time = std::mem::take(&mut cols[ti]);
    if time.len() < 2 {
        return Err(fail(format!(
            "has {} rows; a series needs at least 2",
            time.len()
        )));
    }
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

/// Every column of a Parquet file as finite f64 values, by name: the reader behind the wide
/// Parquet series (here) and behind `drivelanes rate`.
pub fn parquet_columns(src: &str, path: &Path) -> Result<Vec<(String, Vec<f64>)>> {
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
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let rows = reader
        .get_row_iter(None)
        .map_err(|e| fail(format!("cannot read its rows: {e}")))?;
    for (i, row) in rows.enumerate() {
        let row = row.map_err(|e| fail(format!("row {i}: {e}")))?;
        for (j, (_, field)) in row.get_column_iter().enumerate() {
            let v = match field {
                Field::Double(x) => *x,
                Field::Float(x) => *x as f64,
                Field::Long(x) => *x as f64,
                Field::Int(x) => *x as f64,
                other => {
                    return Err(fail(format!(
                        "column `{}` row {i} is not a number ({other})",
                        names[j]
                    )))
                }
            };
            if !v.is_finite() {
                return Err(fail(format!("column `{}` row {i} is not finite", names[j])));
            }
            cols[j].push(v);
        }
    }
    Ok(names.into_iter().zip(cols).collect())
}
