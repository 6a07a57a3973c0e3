//! Reading Parquet: the tables a run wrote, as rows of named fields with the file's key-value
//! metadata, for `aggregate`. Any file's numeric columns are excitation::files::parquet's. Row-wise reading is slow next to columnar readers but these tables are
//! small (one row per case and component).

use crate::error::{Error, Result};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use std::collections::BTreeMap;
use std::path::Path;

pub struct Table {
    pub rows: Vec<BTreeMap<String, Field>>,
    pub metadata: BTreeMap<String, String>,
}

pub fn read_table(path: &Path) -> Result<Table> {
    let files = crate::excitation::files::dataset::dataset_files(path)?;
    let mut all = Table {
        rows: vec![],
        metadata: BTreeMap::new(),
    };
    for f in &files {
        let t = crate::excitation::files::parquet::decoding(f, || read_file_table(f))?;
        if all.metadata.is_empty() {
            all.metadata = t.metadata;
        }
        all.rows.extend(t.rows);
    }
    Ok(all)
}

fn read_file_table(path: &Path) -> Result<Table> {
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

/// A failure mode field: one of the names `fatigue::mode::FailureMode` writes.
pub fn failure_mode(
    row: &BTreeMap<String, Field>,
    key: &str,
    path: &Path,
    i: usize,
) -> Result<crate::fatigue::mode::FailureMode> {
    use crate::fatigue::mode::FailureMode;
    let name = text(row, key, path, i)?;
    FailureMode::parse(&name).ok_or_else(|| {
        let names: Vec<&str> = FailureMode::ALL.iter().map(|m| m.name()).collect();
        Error::Usage(format!(
            "{} row {i}: unknown mode `{name}` (one of {})",
            path.display(),
            names.join(", ")
        ))
    })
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

/// A number field that older tables may not have: None where the column is absent.
pub fn optional_number(
    row: &BTreeMap<String, Field>,
    key: &str,
    path: &Path,
    i: usize,
) -> Result<Option<f64>> {
    if row.contains_key(key) {
        number(row, key, path, i)
    } else {
        Ok(None)
    }
}
