//! Reading Parquet: the tables a run wrote, as rows of named fields with the file's key-value
//! metadata, for `aggregate`; and any file's numeric columns, for `drivelanes rate` and the wide
//! Parquet series reader. Row-wise reading is slow next to columnar readers but these tables are
//! small (one row per case and component).

use crate::error::{Error, InputError, Result};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use std::collections::BTreeMap;
use std::path::Path;

pub struct Table {
    pub rows: Vec<BTreeMap<String, Field>>,
    pub metadata: BTreeMap<String, String>,
}

pub fn read_table(path: &Path) -> Result<Table> {
    let fail = |m: String| Error::Usage(format!("{}: {m}", path.display()));
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
    let reader = SerializedFileReader::new(file)
        .map_err(|e| fail(format!("is not a readable Parquet file: {e}")))?;
    let metadata = reader
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .filter_map(|k| k.value.clone().map(|v| (k.key.clone(), v)))
                .collect()
        })
        .unwrap_or_default();
    let mut rows = vec![];
    for (i, row) in reader
        .get_row_iter(None)
        .map_err(|e| fail(format!("cannot read its rows: {e}")))?
        .enumerate()
    {
        let row = row.map_err(|e| fail(format!("row {i}: {e}")))?;
        rows.push(
            row.get_column_iter()
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect(),
        );
    }
    Ok(Table { rows, metadata })
}

/// A string field, or a message naming the file, row and column.
pub fn text(row: &BTreeMap<String, Field>, key: &str, path: &Path, i: usize) -> Result<String> {
    match row.get(key) {
        Some(Field::Str(s)) => Ok(s.clone()),
        other => Err(Error::Usage(format!(
            "{} row {i}: column `{key}` is {other:?}, not text",
            path.display()
        ))),
    }
}

/// A number field (null as None).
pub fn number(
    row: &BTreeMap<String, Field>,
    key: &str,
    path: &Path,
    i: usize,
) -> Result<Option<f64>> {
    match row.get(key) {
        Some(Field::Double(x)) => Ok(Some(*x)),
        Some(Field::Long(x)) => Ok(Some(*x as f64)),
        Some(Field::Int(x)) => Ok(Some(*x as f64)),
        Some(Field::Null) => Ok(None),
        other => Err(Error::Usage(format!(
            "{} row {i}: column `{key}` is {other:?}, not a number",
            path.display()
        ))),
    }
}

/// Every column of a Parquet file as finite f64 values, by name: the reader behind the wide
/// Parquet series (`excitation::files`) and behind `drivelanes rate`.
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
