//! Reading Parquet: the tables a run wrote, as rows of named fields with the file's key-value
//! metadata, for `aggregate`. Any file's numeric columns are excitation::files::parquet's. Row-wise reading is slow next to columnar readers but these tables are
//! small (one row per case and component).

use crate::error::{Error, Result};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use std::collections::BTreeMap;
use std::path::Path;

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
        let t = decoding(f, || read_file_table(f))?;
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
