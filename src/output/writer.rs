//! A columnar table written as Parquet through parquet's low-level writer, one row group per
//! batch, to a hidden `.FILE.partial` beside its final name until `finish` renames it. The file also
//! carries its Arrow schema (`ARROW:schema`, as pyarrow writes it), so that Arrow readers give
//! text columns as dictionaries (pandas: categoricals) and find each number's unit in its
//! field's metadata (`output::units::unit_of`); zstd compresses the pages.

use crate::error::{Error, Result};
use parquet::basic::{Compression, ZstdLevel};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One column's values for a batch of rows.
#[derive(Debug, Clone)]
pub enum Column {
    Str(Vec<String>),
    F64(Vec<f64>),
    /// Nullable doubles (written OPTIONAL).
    OptF64(Vec<Option<f64>>),
    I64(Vec<i64>),
    /// Nullable strings (written OPTIONAL).
    OptStr(Vec<Option<String>>),
    /// Nullable booleans (written OPTIONAL).
    OptBool(Vec<Option<bool>>),
    /// Strings that repeat down the column, each held once (written like `Str`).
    Labels(Labels),
}

/// A string column whose values repeat (case ids, component names, units down an LDD's bins):
/// each distinct string is held once and a row costs four bytes, where a `String` per row would
/// cost an allocation and several times the memory in the tables of a wide batch.
#[derive(Debug, Clone, Default)]
pub struct Labels {
    dict: Vec<ByteArray>,
    index: HashMap<String, u32>,
    keys: Vec<u32>,
}

impl Labels {
    /// The key of `s`, adding it to the dictionary if new.
    pub fn key(&mut self, s: &str) -> u32 {
        if let Some(&k) = self.index.get(s) {
            return k;
        }
        let k = self.dict.len() as u32;
        self.dict.push(ByteArray::from(s));
        self.index.insert(s.to_string(), k);
        k
    }
    /// Appends `n` rows of the string with key `k`.
    pub fn push_key(&mut self, k: u32, n: usize) {
        debug_assert!((k as usize) < self.dict.len());
        self.keys.extend(std::iter::repeat_n(k, n));
    }
    pub fn push(&mut self, s: &str) {
        let k = self.key(s);
        self.keys.push(k);
    }
    pub fn len(&self) -> usize {
        self.keys.len()
    }
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::Str(v) => v.len(),
            Column::F64(v) => v.len(),
            Column::OptF64(v) => v.len(),
            Column::I64(v) => v.len(),
            Column::OptStr(v) => v.len(),
            Column::OptBool(v) => v.len(),
            Column::Labels(l) => l.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The kinds a schema declares, matching `Column`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    Str,
    F64,
    OptF64,
    I64,
    OptStr,
    OptBool,
}

/// The Arrow schema of a table: text as dictionary-encoded UTF-8 (its values repeat down the
/// column), numbers with their unit in the field metadata.
fn arrow_schema(table: &str, columns: &[(&str, Kind)]) -> arrow_schema::Schema {
    use arrow_schema::{DataType, Field};
    let text = DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8));
    let fields: Vec<Field> = columns
        .iter()
        .map(|&(c, k)| {
            let (dt, nullable) = match k {
                Kind::Str => (text.clone(), false),
                Kind::OptStr => (text.clone(), true),
                Kind::F64 => (DataType::Float64, false),
                Kind::OptF64 => (DataType::Float64, true),
                Kind::I64 => (DataType::Int64, false),
                Kind::OptBool => (DataType::Boolean, true),
            };
            let field = Field::new(c, dt, nullable);
            match super::units::unit_of(table, c) {
                Some((key, unit)) => {
                    field.with_metadata(HashMap::from([(key.to_string(), unit.to_string())]))
                }
                None => field,
            }
        })
        .collect();
    arrow_schema::Schema::new(fields)
}

pub struct TableWriter {
    name: String,
    columns: Vec<(String, Kind)>,
    partial: PathBuf,
    final_path: PathBuf,
    writer: Option<SerializedFileWriter<File>>,
    rows: u64,
}

impl TableWriter {
    /// A writer of table `name` (its schema's and its units' key) to `path`, written under a
    /// hidden temporary name beside it (`.FILE.partial`, which dataset readers skip) and
    /// renamed by `finish`; the folder is created.
    pub fn create(
        path: &Path,
        name: &str,
        columns: &[(&str, Kind)],
        metadata: &[(String, String)],
    ) -> Result<Self> {
        let fields: Vec<String> = columns
            .iter()
            .map(|(c, k)| match k {
                Kind::Str => format!("REQUIRED BYTE_ARRAY {c} (UTF8);"),
                Kind::F64 => format!("REQUIRED DOUBLE {c};"),
                Kind::OptF64 => format!("OPTIONAL DOUBLE {c};"),
                Kind::I64 => format!("REQUIRED INT64 {c};"),
                Kind::OptStr => format!("OPTIONAL BYTE_ARRAY {c} (UTF8);"),
                Kind::OptBool => format!("OPTIONAL BOOLEAN {c};"),
            })
            .collect();
        let schema = parse_message_type(&format!("message {name} {{ {} }}", fields.join(" ")))
            .map_err(|e| Error::output(path, e))?;
        let kv = metadata
            .iter()
            .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
            .collect();
        let mut props = WriterProperties::builder()
            .set_compression(Compression::ZSTD(ZstdLevel::default()))
            .set_key_value_metadata(Some(kv))
            .build();
        parquet::arrow::add_encoded_arrow_schema_to_metadata(
            &arrow_schema(name, columns),
            &mut props,
        );
        let final_path = path.to_path_buf();
        let dir = path.parent().unwrap_or(Path::new("."));
        std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
        let file_name = path
            .file_name()
            .map_or_else(|| name.to_string(), |f| f.to_string_lossy().into_owned());
        let partial = dir.join(format!(".{file_name}.partial"));
        let file = File::create(&partial).map_err(|e| Error::output(&partial, e))?;
        let writer = SerializedFileWriter::new(file, Arc::new(schema), Arc::new(props))
            .map_err(|e| Error::output(&partial, e))?;
        Ok(TableWriter {
            name: name.into(),
            columns: columns.iter().map(|(c, k)| (c.to_string(), *k)).collect(),
            partial,
            final_path,
            writer: Some(writer),
            rows: 0,
        })
    }

    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Appends one row group; the columns come in schema order.
    pub fn write(&mut self, cols: &[Column]) -> Result<()> {
        assert_eq!(
            cols.len(),
            self.columns.len(),
            "table {} takes {} columns",
            self.name,
            self.columns.len()
        );
        let n = cols.first().map_or(0, Column::len);
        if n == 0 {
            return Ok(());
        }
        let path = self.partial.clone();
        let fail = |e: parquet::errors::ParquetError| Error::output(&path, e);
        let w = self.writer.as_mut().expect("write after finish");
        let mut rg = w.next_row_group().map_err(fail)?;
        for (col, (cname, kind)) in cols.iter().zip(&self.columns) {
            assert_eq!(
                col.len(),
                n,
                "column {cname} of {} has {} rows, not {n}",
                self.name,
                col.len()
            );
            let mut cw = rg
                .next_column()
                .map_err(fail)?
                .expect("schema and columns agree");
            match (col, kind) {
                (Column::Str(v), Kind::Str) => {
                    let vals: Vec<ByteArray> =
                        v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                    cw.typed::<ByteArrayType>()
                        .write_batch(&vals, None, None)
                        .map_err(fail)?;
                }
                (Column::Labels(l), Kind::Str) => {
                    // The values are reference-counted: expanding a slice at a time copies no
                    // string and keeps the expansion small.
                    let typed = cw.typed::<ByteArrayType>();
                    for keys in l.keys.chunks(1 << 16) {
                        let vals: Vec<ByteArray> =
                            keys.iter().map(|&k| l.dict[k as usize].clone()).collect();
                        typed.write_batch(&vals, None, None).map_err(fail)?;
                    }
                }
                (Column::F64(v), Kind::F64) => {
                    cw.typed::<DoubleType>()
                        .write_batch(v, None, None)
                        .map_err(fail)?;
                }
                (Column::OptF64(v), Kind::OptF64) => {
                    let vals: Vec<f64> = v.iter().flatten().copied().collect();
                    let defs: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                    cw.typed::<DoubleType>()
                        .write_batch(&vals, Some(&defs), None)
                        .map_err(fail)?;
                }
                (Column::OptStr(v), Kind::OptStr) => {
                    let vals: Vec<ByteArray> = v
                        .iter()
                        .flatten()
                        .map(|s| ByteArray::from(s.as_str()))
                        .collect();
                    let defs: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                    cw.typed::<ByteArrayType>()
                        .write_batch(&vals, Some(&defs), None)
                        .map_err(fail)?;
                }
                (Column::OptBool(v), Kind::OptBool) => {
                    let vals: Vec<bool> = v.iter().flatten().copied().collect();
                    let defs: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                    cw.typed::<BoolType>()
                        .write_batch(&vals, Some(&defs), None)
                        .map_err(fail)?;
                }
                (Column::I64(v), Kind::I64) => {
                    cw.typed::<Int64Type>()
                        .write_batch(v, None, None)
                        .map_err(fail)?;
                }
                _ => panic!("column {cname} of {} has the wrong kind", self.name),
            }
            cw.close().map_err(fail)?;
        }
        rg.close().map_err(fail)?;
        self.rows += n as u64;
        Ok(())
    }

    /// Appends every row group of a table file written with this table's schema, as its encoded
    /// bytes: the pages are spliced, not decoded, so merging costs a copy and no memory per row.
    pub fn append_file(&mut self, source: &Path) -> Result<()> {
        use parquet::column::writer::ColumnCloseResult;
        use parquet::file::reader::{FileReader, SerializedFileReader};
        let fail_src = |e: parquet::errors::ParquetError| Error::output(source, e);
        let file = File::open(source).map_err(|e| Error::output(source, e))?;
        let reader =
            SerializedFileReader::new(file.try_clone().map_err(|e| Error::output(source, e))?)
                .map_err(fail_src)?;
        let path = self.partial.clone();
        let fail = |e: parquet::errors::ParquetError| Error::output(&path, e);
        let w = self.writer.as_mut().expect("append after finish");
        for rg_meta in reader.metadata().row_groups() {
            let mut rg = w.next_row_group().map_err(fail)?;
            for col in rg_meta.columns() {
                rg.append_column(
                    &file,
                    ColumnCloseResult {
                        bytes_written: col.compressed_size() as u64,
                        rows_written: rg_meta.num_rows() as u64,
                        metadata: col.clone(),
                        bloom_filter: None,
                        column_index: None,
                        offset_index: None,
                    },
                )
                .map_err(|e| {
                    Error::output(
                        source,
                        format!("cannot merge it into {}: {e}", self.final_path.display()),
                    )
                })?;
            }
            rg.close().map_err(fail)?;
            self.rows += rg_meta.num_rows() as u64;
        }
        Ok(())
    }

    /// Writes the footer and renames the file to its final name.
    pub fn finish(mut self) -> Result<PathBuf> {
        let w = self.writer.take().expect("finish once");
        w.close().map_err(|e| Error::output(&self.partial, e))?;
        std::fs::rename(&self.partial, &self.final_path)
            .map_err(|e| Error::output(&self.final_path, e))?;
        Ok(self.final_path.clone())
    }
}

impl Drop for TableWriter {
    fn drop(&mut self) {
        // A table that was never finished is not a result: leave no torn file behind.
        if self.writer.is_some() {
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}
