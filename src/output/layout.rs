//! Where a run's files lie. Each table is a dataset in the layout Hive, Spark and Arrow readers
//! share: a folder per table (`RUN/cases/`, `RUN/ldd/`, ...) holding `data.parquet`, or, in a
//! sharded run, one `part=I/data.parquet` per shard, so that one call of pandas, pyarrow,
//! polars, DuckDB or Spark reads a whole table. What those readers must not see (a part's
//! manifest and journal, a table being written) starts with `_` or `.`, which they skip.

use std::path::{Path, PathBuf};

/// The one file of a table in a run, or in a part of a sharded run.
pub const TABLE_FILE: &str = "data.parquet";
/// The folder of a shard's manifest and journal: `RUN/_part=I/`.
const STATE_PREFIX: &str = "_part=";
/// The folder of a shard's rows in each table: `RUN/<table>/part=I/`.
const PART_PREFIX: &str = "part=";

/// A run folder, or one shard's part of it: the unit that one `drivelanes run` writes, with its
/// own manifest and journal.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunFolder {
    root: PathBuf,
    part: Option<u32>,
}

impl RunFolder {
    /// An unsharded run's folder.
    pub fn whole(root: impl Into<PathBuf>) -> Self {
        RunFolder {
            root: root.into(),
            part: None,
        }
    }

    /// Part `index` (1-based) of a sharded run in `root`.
    pub fn part(root: impl Into<PathBuf>, index: u32) -> Self {
        RunFolder {
            root: root.into(),
            part: Some(index),
        }
    }

    /// The run folder itself, where every table's dataset folder lies.
    pub fn root(&self) -> &Path {
        &self.root
    }

    pub fn part_index(&self) -> Option<u32> {
        self.part
    }

    /// The folder of this run's (or part's) rows of table `name`.
    pub fn table_dir(&self, name: &str) -> PathBuf {
        let dir = self.root.join(name);
        match self.part {
            Some(i) => dir.join(format!("{PART_PREFIX}{i}")),
            None => dir,
        }
    }

    /// The file of this run's (or part's) rows of table `name`.
    pub fn table(&self, name: &str) -> PathBuf {
        self.table_dir(name).join(TABLE_FILE)
    }

    /// File `n` of table `name`: `data.parquet` first, then `data_00001.parquet`, ... for a table
    /// of more batches than one file's footer should hold (names that sort in row order).
    pub fn table_file(&self, name: &str, n: usize) -> PathBuf {
        self.table_dir(name).join(continuation(n))
    }

    /// `table_file(name, n)` relative to the run folder, as the manifest lists it.
    pub fn relative_file(&self, name: &str, n: usize) -> String {
        match self.part {
            Some(i) => format!("{name}/{PART_PREFIX}{i}/{}", continuation(n)),
            None => format!("{name}/{}", continuation(n)),
        }
    }

    /// `table(name)` relative to the run folder, as the manifest lists it.
    pub fn relative(&self, name: &str) -> String {
        match self.part {
            Some(i) => format!("{name}/{PART_PREFIX}{i}/{TABLE_FILE}"),
            None => format!("{name}/{TABLE_FILE}"),
        }
    }

    /// Where this run's manifest and journal live: the run folder, or a part's `_part=I/`.
    pub fn state_dir(&self) -> PathBuf {
        match self.part {
            Some(i) => self.root.join(format!("{STATE_PREFIX}{i}")),
            None => self.root.clone(),
        }
    }

    /// The folder and, for a part, which one: for messages.
    pub fn describe(&self) -> String {
        match self.part {
            Some(i) => format!("{} (part {i})", self.root.display()),
            None => self.root.display().to_string(),
        }
    }
}

/// The part numbers of the sharded run in `root`, ascending: those with a `_part=I/` folder.
pub fn parts(root: &Path) -> Vec<u32> {
    numbered(root, STATE_PREFIX)
}

fn numbered(dir: &Path, prefix: &str) -> Vec<u32> {
    let mut found: Vec<u32> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .filter_map(|e| {
            e.file_name()
                .to_string_lossy()
                .strip_prefix(prefix)
                .and_then(|i| i.parse().ok())
        })
        .collect();
    found.sort_unstable();
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_part_writes_inside_each_table_and_keeps_its_state_hidden() {
        let w = RunFolder::whole("R");
        let p = RunFolder::part("R", 3);
        assert_eq!(w.table("ldd"), Path::new("R/ldd/data.parquet"));
        assert_eq!(p.table("ldd"), Path::new("R/ldd/part=3/data.parquet"));
        assert_eq!(p.relative("ldd"), "ldd/part=3/data.parquet");
        assert_eq!(w.state_dir(), Path::new("R"));
        assert_eq!(p.state_dir(), Path::new("R/_part=3"));
    }

    #[test]
    fn parts_sort_by_number_not_by_name() {
        let root = std::env::temp_dir().join(format!("drivelanes-layout-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        for i in [10, 2, 1] {
            let part = RunFolder::part(&root, i);
            std::fs::create_dir_all(part.state_dir()).unwrap();
            std::fs::create_dir_all(part.table_dir("cases")).unwrap();
            std::fs::write(part.table("cases"), b"x").unwrap();
        }
        std::fs::write(root.join("cases").join(".data.parquet.partial"), b"x").unwrap();
        assert_eq!(parts(&root), vec![1, 2, 10]);
        let listed = crate::excitation::files::dataset::dataset_files(&root.join("cases")).unwrap();
        let want: Vec<PathBuf> = [1, 2, 10]
            .map(|i| RunFolder::part(&root, i).table("cases"))
            .into();
        assert_eq!(
            listed, want,
            "the partial file is skipped, parts in number order"
        );
        std::fs::remove_dir_all(&root).unwrap();
    }
}

/// The name of a table's file `n`.
fn continuation(n: usize) -> String {
    if n == 0 {
        TABLE_FILE.to_string()
    } else {
        format!("data_{n:05}.parquet")
    }
}

/// Whether `name` is a continuation file of a table (`data_NNNNN.parquet`).
pub fn is_continuation(name: &str) -> bool {
    name.strip_prefix("data_")
        .and_then(|r| r.strip_suffix(".parquet"))
        .is_some_and(|d| d.len() == 5 && d.bytes().all(|b| b.is_ascii_digit()))
}
