//! Parquet series in wide form: a time column and one numeric column per channel, units from
//! `name (unit)` or a drivelanes name suffix. The columns come from `output::read`, the reader
//! `drivelanes rate` uses as well.

use super::{check_time, csv_name_unit, FileChannel, SeriesFile};
use crate::error::{InputError, Result};
use crate::output::read::parquet_columns;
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
