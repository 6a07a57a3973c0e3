//! A table given on the command line as a file or as its dataset folder (RUN/<table>/, its
//! parts `part=I/` inside), read the way Arrow and Hive readers read one: every Parquet file
//! under it whose name does not start with `_` or `.`.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Whether a file or folder name is one that dataset readers skip.
fn hidden(name: &str) -> bool {
    name.starts_with('.') || name.starts_with('_')
}

/// The Parquet files a path given on the command line stands for: the file itself, or, for a
/// table's dataset folder, every `*.parquet` under it that dataset readers would read, in
/// order (a part's number compared as a number).
pub fn dataset_files(path: &Path) -> Result<Vec<PathBuf>> {
    if !path.is_dir() {
        return Ok(vec![path.to_path_buf()]);
    }
    let mut found = vec![];
    collect_parquet(path, &mut found)?;
    if found.is_empty() {
        return Err(Error::Usage(format!(
            "{} is a folder without Parquet files; give a table's file or its dataset folder (RUN/<table>)",
            path.display()
        )));
    }
    let key = |p: &PathBuf| -> Vec<(u32, String)> {
        p.iter()
            .map(|c| {
                let c = c.to_string_lossy();
                let n = c
                    .strip_prefix("part=")
                    .and_then(|i| i.parse().ok())
                    .unwrap_or(0);
                (n, c.into_owned())
            })
            .collect()
    };
    found.sort_by_key(key);
    Ok(found)
}

fn collect_parquet(dir: &Path, found: &mut Vec<PathBuf>) -> Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::output(dir, e))?;
    for e in entries.filter_map(|e| e.ok()) {
        let name = e.file_name().to_string_lossy().into_owned();
        if hidden(&name) {
            continue;
        }
        let p = e.path();
        if p.is_dir() {
            collect_parquet(&p, found)?;
        } else if name.ends_with(".parquet") {
            found.push(p);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn hidden_names_are_those_dataset_readers_skip() {
        assert!(super::hidden("_part=3") && super::hidden(".batches"));
        assert!(!super::hidden("part=3") && !super::hidden("data.parquet"));
    }
}
