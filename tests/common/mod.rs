//! Helpers shared by the end-to-end tests: temporary folders, running the binary, reading the
//! Parquet it writes.
#![allow(dead_code)]

pub mod lanes;
pub mod resume;

use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::record::Field;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// Folder `from` copied to `to`, files and folders (`to` created).
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

/// A fresh, not yet existing path under the system's temporary folder.
pub fn temp_path(tag: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let p = std::env::temp_dir().join(format!("drivelanes-test-{}-{tag}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    p
}

pub fn drivelanes(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_drivelanes"))
        .args(args)
        .output()
        .expect("the binary runs")
}

pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Runs `drivelanes run SCENARIO --out FOLDER -q ARGS...` into a fresh folder, asserts that it
/// succeeded, and returns the folder.
pub fn run_study(tag: &str, scenario: &str, args: &[&str]) -> PathBuf {
    let out = temp_path(tag);
    let mut all = vec!["run", scenario, "--out", out.to_str().unwrap(), "-q"];
    all.extend_from_slice(args);
    let o = drivelanes(&all);
    assert!(o.status.success(), "{}", text(&o));
    out
}

/// The mean of each channel of the first case a run wrote, from channel_stats.parquet.
pub fn first_case_means(dir: &Path) -> impl Fn(&str) -> f64 {
    let st = stats(dir);
    let id = s(&rows(&dir.join("cases/data.parquet"))[0], "case_id");
    move |ch: &str| st[&(id.clone(), ch.to_string())][0]
}

/// A scenario file in its own folder, with the data files the shipped scenarios use beside it.
pub fn scenario_file(tag: &str, text: &str) -> PathBuf {
    let dir = temp_path(tag);
    std::fs::create_dir_all(dir.join("data")).unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::copy(
        root.join("scenarios/data/Cp_Ct_Cq.NREL5MW.txt"),
        dir.join("data/Cp_Ct_Cq.NREL5MW.txt"),
    )
    .unwrap();
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The rotor and a massless main shaft on two main bearings, 1 m and 3 m downwind of the hub
/// (the locating one in front), without the aerodynamics' thrust: the decoupled hub-load tests'
/// shaft, whose reactions are a beam's on two supports.
pub const TWO_MAIN_BEARINGS: &str = r#"
[rotor_support]
rotor_mass_kg = 110000.0
tilt_deg = 5.0
thrust = false

[[rotor_support.bearings]]
name = "front"
position_m = 1.0
radial_stiffness_npm = 1.5e10
axial_stiffness_npm = 4.06e8

[[rotor_support.bearings]]
name = "rear"
position_m = 3.0
radial_stiffness_npm = 1.54e10
"#;

pub fn shipped(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(format!("{name}.toml")),
    )
    .unwrap()
}

/// Rows of a Parquet file as column-name -> value maps.
pub fn rows(path: &Path) -> Vec<BTreeMap<String, Field>> {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let reader = SerializedFileReader::new(file).unwrap();
    reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| {
            r.unwrap()
                .get_column_iter()
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect()
        })
        .collect()
}

pub fn columns(path: &Path) -> Vec<String> {
    let file = std::fs::File::open(path).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    reader
        .metadata()
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect()
}

pub fn f(row: &BTreeMap<String, Field>, key: &str) -> f64 {
    match &row[key] {
        Field::Double(v) => *v,
        Field::Long(v) => *v as f64,
        other => panic!("{key} is {other:?}"),
    }
}

pub fn s(row: &BTreeMap<String, Field>, key: &str) -> String {
    match &row[key] {
        Field::Str(v) => v.clone(),
        other => panic!("{key} is {other:?}"),
    }
}

/// (case_id, channel) -> (mean, std, min, max) from channel_stats.parquet.
pub fn stats(dir: &Path) -> BTreeMap<(String, String), [f64; 4]> {
    rows(&dir.join("channel_stats/data.parquet"))
        .iter()
        .map(|r| {
            (
                (s(r, "case_id"), s(r, "channel")),
                [f(r, "mean"), f(r, "std"), f(r, "min"), f(r, "max")],
            )
        })
        .collect()
}

/// The files of a table in a run folder: `TABLE/data.parquet`, or each shard's
/// `TABLE/part=I/data.parquet`, in part order.
pub fn table_files(run: &Path, table: &str) -> Vec<PathBuf> {
    let whole = run.join(table).join("data.parquet");
    if whole.exists() {
        return vec![whole];
    }
    let mut parts: Vec<(u32, PathBuf)> = std::fs::read_dir(run.join(table))
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().to_string();
            let i = n.strip_prefix("part=")?.parse().ok()?;
            Some((i, e.path().join("data.parquet")))
        })
        .collect();
    parts.sort();
    parts.into_iter().map(|(_, p)| p).collect()
}

/// A table's rows keyed by their identifying columns, without the timing column `wall_s`, from
/// every part of each run folder.
pub fn keyed(
    runs: &[&Path],
    table: &str,
    key: &[&str],
) -> BTreeMap<Vec<String>, Vec<(String, Field)>> {
    let mut out = BTreeMap::new();
    for run in runs {
        for p in table_files(run, table) {
            for r in rows(&p) {
                let k: Vec<String> = key.iter().map(|c| format!("{}", r[*c])).collect();
                let v: Vec<(String, Field)> =
                    r.into_iter().filter(|(c, _)| c != "wall_s").collect();
                assert!(out.insert(k.clone(), v).is_none(), "{table}: {k:?} twice");
            }
        }
    }
    out
}

/// Every per-case table of a sharded run's parts holds the whole run's rows, value for value
/// (the per-case wall time aside).
pub fn assert_sharded_rows_equal(whole: &Path, sharded: &Path) {
    for (table, key) in [
        ("cases", &["case_id"][..]),
        ("channel_stats", &["case_id", "channel"][..]),
        ("ldd", &["case_id", "component", "bin_lo"][..]),
        ("damage", &["case_id", "component", "mode"][..]),
        ("contacts", &["case_id", "component"][..]),
    ] {
        assert!(
            table_files(sharded, table).len() > 1,
            "{table}: one part only"
        );
        let a = keyed(&[whole], table, key);
        let b = keyed(&[sharded], table, key);
        assert_eq!(a.len(), b.len(), "{table}: row counts");
        assert!(a == b, "{table}: the sharded rows differ");
    }
}

/// python3 with these modules, or None (a skip) unless DRIVELANES_REQUIRE_PYARROW=1, when it is a
/// failure: CI installs them.
pub fn python_with(modules: &str) -> Option<()> {
    let required = std::env::var("DRIVELANES_REQUIRE_PYARROW").is_ok_and(|v| v == "1");
    let probe = std::process::Command::new("python3")
        .args(["-c", &format!("import {modules}")])
        .output();
    if probe.is_ok_and(|o| o.status.success()) {
        return Some(());
    }
    assert!(
        !required,
        "DRIVELANES_REQUIRE_PYARROW=1 but python3 cannot import {modules}"
    );
    eprintln!("skipped: python3 with {modules} is not available");
    None
}

pub fn python(script: &str, args: &[&str]) -> String {
    let o = std::process::Command::new("python3")
        .arg("-c")
        .arg(script)
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    String::from_utf8_lossy(&o.stdout).to_string()
}

/// From `drivelanes modal --json` of a study with several variants: the entry named `name` of
/// a variant's list `list` (`meshes` by `mesh`, `excitations` by `name`, ...).
#[allow(dead_code)]
pub fn modal_entry(
    j: &serde_json::Value,
    variant: &str,
    list: &str,
    field: &str,
    name: &str,
) -> serde_json::Value {
    j[variant][list]
        .as_array()
        .unwrap_or_else(|| panic!("{variant} has no {list}"))
        .iter()
        .find(|m| m[field] == name)
        .unwrap_or_else(|| panic!("{variant}: no {name} in {list}"))
        .clone()
}
