//! Study files: parsing with located diagnostics, `--set` overrides, variants, validation and
//! the case matrix.

mod axes;
pub mod cases;
pub mod keys;
mod locate;
pub mod matrix;
mod patch;
pub mod reference;
pub mod schema;
mod validate;

pub use cases::{CaseMatrix, CaseSet, Selector};
pub use matrix::{stream_seed, Case, CaseFilter};
pub use patch::parse_override;
use patch::{apply_override, merge};
pub mod gear;
pub mod iec;
pub use schema::*;

use crate::error::{nearest, InputError, Result};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Scenarios compiled into the binary: (name, one-line summary, text).
pub const EMBEDDED: &[(&str, &str)] = &[
    (
        "nrel5mw-ripple",
        include_str!("../../scenarios/nrel5mw-ripple.toml"),
    ),
    (
        "nrel5mw-steady",
        include_str!("../../scenarios/nrel5mw-steady.toml"),
    ),
    (
        "nrel5mw-turbulent",
        include_str!("../../scenarios/nrel5mw-turbulent.toml"),
    ),
    ("grid-dip", include_str!("../../scenarios/grid-dip.toml")),
    (
        "emergency-stop",
        include_str!("../../scenarios/emergency-stop.toml"),
    ),
    ("start-up", include_str!("../../scenarios/start-up.toml")),
    (
        "nrel5mw-turbulent-short",
        include_str!("../../scenarios/nrel5mw-turbulent-short.toml"),
    ),
    (
        "helical-redesign",
        include_str!("../../scenarios/helical-redesign.toml"),
    ),
    (
        "nrel5mw-bending",
        include_str!("../../scenarios/nrel5mw-bending.toml"),
    ),
    (
        "hss-stage-friction",
        include_str!("../../scenarios/hss-stage-friction.toml"),
    ),
    ("grc750", include_str!("../../scenarios/grc750.toml")),
    (
        "grc750-floating",
        include_str!("../../scenarios/grc750-floating.toml"),
    ),
    (
        "nrel5mw-main-bearings",
        include_str!("../../scenarios/nrel5mw-main-bearings.toml"),
    ),
    (
        "nrel5mw-lifetime",
        include_str!("../../scenarios/nrel5mw-lifetime.toml"),
    ),
];

/// Data files the embedded scenarios refer to, by their path relative to scenarios/.
const EMBEDDED_DATA: &[(&str, &str)] = &[(
    "data/Cp_Ct_Cq.NREL5MW.txt",
    include_str!("../../scenarios/data/Cp_Ct_Cq.NREL5MW.txt"),
)];

pub const DEFAULT_SCENARIO: &str = "nrel5mw-ripple";

/// The first line of a scenario's leading comment block, for `drivelanes scenarios`.
pub fn summary(text: &str) -> String {
    text.lines()
        .map(|l| l.trim_start_matches('#').trim())
        .find(|l| !l.is_empty())
        .unwrap_or("")
        .to_string()
}

/// Where a study came from, so that its relative paths and its diagnostics can be resolved.
#[derive(Debug, Clone)]
pub enum Origin {
    File(PathBuf),
    Embedded(&'static str),
}

/// A study read, overridden, merged with each variant and validated.
#[derive(Debug, Clone)]
pub struct LoadedStudy {
    pub origin: Origin,
    pub label: String,
    pub text: String,
    pub overrides: Vec<(String, String)>,
    /// Each override's key as the study's reader reports it, list elements by index.
    pub override_paths: Vec<String>,
    /// SHA-256 of the scenario text followed by the overrides, one `key=value` per line.
    pub hash: String,
    pub base: Study,
    /// Each variant's complete study, in the order of `matrix.variants`.
    pub variants: Vec<(String, Study)>,
    /// The reference turbine's values the study takes because it does not give them (only a
    /// study with `turbine.reference` may).
    pub reference_defaults: Vec<reference::ReferenceDefault>,
}

impl LoadedStudy {
    /// Reads a data file named in the study, relative to the scenario's folder.
    pub fn read_data(&self, relative: &str, key: &str) -> Result<String> {
        let fail = |why: String| {
            locate::at_key(InputError::new(&self.label, why).key(key), &self.text, key)
                .help("paths are relative to the scenario file's folder")
        };
        match &self.origin {
            Origin::Embedded(_) => EMBEDDED_DATA
                .iter()
                .find(|(p, _)| *p == relative)
                .map(|(_, t)| t.to_string())
                .ok_or_else(|| fail(format!("no embedded data file `{relative}`")).into()),
            Origin::File(path) => {
                let dir = path.parent().unwrap_or(Path::new("."));
                let full = dir.join(relative);
                std::fs::read_to_string(&full)
                    .map_err(|e| fail(format!("cannot read `{}`: {e}", full.display())).into())
            }
        }
    }

    /// An error about `key`, located in the file, or at the `--set` that gave the key its value.
    pub fn error_at(&self, key: &str, message: impl Into<String>) -> InputError {
        if let Some((k, v)) = self
            .overrides
            .iter()
            .zip(&self.override_paths)
            .find(|((k, _), path)| k == key || *path == key)
            .map(|(kv, _)| kv)
        {
            return InputError::new(format!("--set {k}={v}"), message).key(key);
        }
        locate::at_key(
            InputError::new(&self.label, message).key(key),
            &self.text,
            key,
        )
    }
}

/// Writes embedded scenario `name` to `dir/NAME.toml`, with the data files it reads beside it
/// (`dir/data/...`), so that the copy runs as it is and can be edited. Nothing is overwritten:
/// a file already there is refused before anything is written. Returns the files written.
pub fn export(name: &str, dir: &Path) -> Result<Vec<std::path::PathBuf>> {
    let Some((n, text)) = EMBEDDED.iter().find(|(n, _)| *n == name) else {
        let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
        let mut err = InputError::new(name, "is no embedded scenario");
        err = match nearest(name, names.iter().copied()) {
            Some(n) => err.help(format!("did you mean `{n}`?")),
            None => err.help(format!("embedded scenarios: {}", names.join(", "))),
        };
        return Err(err.into());
    };
    let mut files = vec![(dir.join(format!("{n}.toml")), *text)];
    files.extend(
        EMBEDDED_DATA
            .iter()
            .filter(|(p, _)| text.contains(p))
            .map(|(p, t)| (dir.join(p), *t)),
    );
    if let Some((p, _)) = files.iter().find(|(p, _)| p.exists()) {
        return Err(InputError::new(
            p.display().to_string(),
            "exists already; drivelanes does not overwrite it",
        )
        .help("give another folder with --out, or move the file")
        .into());
    }
    for (p, t) in &files {
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).map_err(|e| crate::error::Error::output(parent, e))?;
        }
        std::fs::write(p, t).map_err(|e| crate::error::Error::output(p, e))?;
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

/// The largest scenario file read: the shipped ones are a few kB.
pub const MAX_SCENARIO_BYTES: u64 = 4 << 20;

/// Resolves SCENARIO: an existing path, or the name of an embedded scenario.
pub fn resolve(scenario: Option<&str>) -> Result<(Origin, String, String)> {
    let name = scenario.unwrap_or(DEFAULT_SCENARIO);
    let path = Path::new(name);
    if path.exists() {
        // Parsed, a study's text takes some 300 bytes a value: a 5.6 M-entry list took 1.7 GB
        // before any check could refuse it.
        let bytes = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        if bytes > MAX_SCENARIO_BYTES {
            return Err(InputError::new(
                name,
                format!(
                    "the scenario is {:.1} MiB; a scenario is at most {} MiB",
                    bytes as f64 / (1 << 20) as f64,
                    MAX_SCENARIO_BYTES >> 20
                ),
            )
            .help("long series (wind, loads) belong in files the study names, not in its lists")
            .into());
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(name, format!("cannot read the scenario: {e}")))?;
        return Ok((Origin::File(path.to_path_buf()), name.to_string(), text));
    }
    if let Some((n, text)) = EMBEDDED.iter().find(|(n, _)| *n == name) {
        return Ok((
            Origin::Embedded(n),
            format!("<embedded {n}>"),
            text.to_string(),
        ));
    }
    let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
    let mut err = InputError::new(name, "no such file, and no embedded scenario of that name");
    err = match nearest(name, names.iter().copied()) {
        Some(n) => err.help(format!("did you mean the embedded scenario `{n}`?")),
        None => err.help(format!("embedded scenarios: {}", names.join(", "))),
    };
    Err(err.into())
}

/// Parses, overrides, merges variants and validates a study. Nothing runs before this succeeds.
pub fn load(scenario: Option<&str>, overrides: &[(String, String)]) -> Result<LoadedStudy> {
    let (origin, label, text) = resolve(scenario)?;
    load_text(origin, label, text, overrides)
}

pub fn load_text(
    origin: Origin,
    label: String,
    text: String,
    overrides: &[(String, String)],
) -> Result<LoadedStudy> {
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| {
        let err = InputError::new(&label, format!("not valid TOML: {}", e.message().trim()));
        match e.span() {
            Some(span) => err.span(&text, span),
            None => err,
        }
    })?;
    let mut override_paths = Vec::new();
    for (key, value) in overrides {
        override_paths.push(apply_override(&mut table, key, value)?);
    }
    let given: Vec<(String, String)> = overrides
        .iter()
        .zip(&override_paths)
        .map(|((k, v), path)| (path.clone(), format!("{k}={v}")))
        .collect();
    let base = deserialize(&table, &label, &text, None, &given)?;
    let reference_defaults = reference::require_given(&table, &base, &label, &text)?;
    let mut variants = Vec::new();
    for name in &base.matrix.variants {
        let Some(partial) = base.variants.get(name) else {
            let key = "matrix.variants";
            let known: Vec<&str> = base.variants.keys().map(String::as_str).collect();
            let mut err = locate::at_key(
                InputError::new(
                    &label,
                    format!("variant `{name}` is not defined in [variants]"),
                )
                .key(key),
                &text,
                key,
            );
            if let Some(n) = nearest(name, known.iter().copied()) {
                err = err.help(format!("did you mean `{n}`?"));
            } else {
                err = err.help(format!("add a [variants.{name}] table (it may be empty)"));
            }
            return Err(err.into());
        };
        let mut merged = table.clone();
        let at = format!("variants.{name}");
        merge(&mut merged, partial, &at).map_err(|mut e| {
            e.source = label.clone();
            e.line = e
                .key
                .as_deref()
                .and_then(|k| locate::key_line(&text, k))
                .or_else(|| locate::key_line(&text, &at));
            e.message = format!("{} (in variant `{name}`)", e.message);
            e
        })?;
        let study = deserialize(&merged, &label, &text, Some(name), &given)?;
        reference::require_given(&merged, &study, &label, &text).map_err(|mut e| {
            e.message = format!("{} (in variant `{name}`)", e.message);
            e
        })?;
        variants.push((name.clone(), study));
    }
    let mut hasher = Sha256::new();
    hasher.update(text.as_bytes());
    for (k, v) in overrides {
        hasher.update(format!("\n{k}={v}").as_bytes());
    }
    let hash = hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let loaded = LoadedStudy {
        origin,
        label,
        text,
        overrides: overrides.to_vec(),
        override_paths,
        hash,
        base,
        variants,
        reference_defaults,
    };
    validate::validate(&loaded)?;
    Ok(loaded)
}

fn deserialize(
    table: &toml::Table,
    label: &str,
    text: &str,
    variant: Option<&str>,
    // (key as the reader reports it, `KEY=VALUE` as given)
    overrides: &[(String, String)],
) -> Result<Study> {
    let value = toml::Value::Table(table.clone());
    serde_path_to_error::deserialize::<_, Study>(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.inner().to_string();
        let path = refine_tagged(table, &path, &inner).unwrap_or(path);
        let (key, help) = explain_serde(&path, &inner);
        let mut err = locate::at_key(
            InputError::new(label, in_domain_words(&key, &first_sentence(&inner))).key(&key),
            text,
            &key,
        );
        if let Some(v) = variant {
            err.message = format!("{} (in variant `{v}`)", err.message);
        }
        // A key that came from the command line is reported there, not at a line of the file.
        if let Some((_, given)) = overrides.iter().find(|(k, _)| {
            key == *k || key.starts_with(&format!("{k}.")) || k.starts_with(&format!("{key}."))
        }) {
            err.source = format!("--set {given}");
            err.line = None;
            err.excerpt = None;
        }
        if let Some(h) = help {
            err = err.help(h);
        }
        err.into()
    })
}

/// The key under `path` that a type error is about. serde reads a table of an internally
/// tagged enum (a stage's `kind`, a fault's, a wind model's) whole before it picks the variant,
/// so its path ends at that table; the value serde names (`string "wide"`) tells which of the
/// table's keys it was. None where the path is already a leaf or no key holds that value.
fn refine_tagged(table: &toml::Table, path: &str, msg: &str) -> Option<String> {
    let found = first_sentence(msg)
        .strip_prefix("invalid type: ")?
        .split_once(", expected ")?
        .0
        .to_string();
    let mut at: &toml::Table = table;
    let mut value: Option<&toml::Value> = None;
    for segment in path.split('.').filter(|s| !s.is_empty()) {
        let (name, indices) = match segment.find('[') {
            Some(i) => (&segment[..i], &segment[i..]),
            None => (segment, ""),
        };
        let mut v = at.get(name)?;
        for index in indices.split(['[', ']']).filter(|s| !s.is_empty()) {
            v = v.as_array()?.get(index.parse::<usize>().ok()?)?;
        }
        value = Some(v);
        if let toml::Value::Table(inner) = v {
            at = inner;
        }
    }
    let Some(toml::Value::Table(t)) = value else {
        return None;
    };
    fn unexpected(v: &toml::Value) -> String {
        match v {
            toml::Value::String(s) => format!("string {s:?}"),
            toml::Value::Integer(i) => format!("integer `{i}`"),
            toml::Value::Float(x) => format!("floating point `{x}`"),
            toml::Value::Boolean(b) => format!("boolean `{b}`"),
            toml::Value::Array(_) => "sequence".into(),
            toml::Value::Table(_) => "map".into(),
            toml::Value::Datetime(d) => format!("string \"{d}\""),
        }
    }
    fn leaves(t: &toml::Table, prefix: &str, out: &mut Vec<(String, String)>) {
        for (k, v) in t {
            let key = format!("{prefix}.{k}");
            match v {
                toml::Value::Table(inner) => leaves(inner, &key, out),
                toml::Value::Array(items) if items.iter().all(toml::Value::is_table) => {
                    for (i, item) in items.iter().enumerate() {
                        if let toml::Value::Table(inner) = item {
                            leaves(inner, &format!("{key}[{i}]"), out);
                        }
                    }
                }
                _ => out.push((key, unexpected(v))),
            }
        }
    }
    let mut all = vec![];
    leaves(t, path, &mut all);
    all.into_iter()
        .find(|(_, shown)| *shown == found)
        .map(|(k, _)| k)
}

/// serde's message in the words of a study file: what the value is, what the key takes.
fn in_domain_words(key: &str, msg: &str) -> String {
    if msg.contains("did not match any variant of untagged enum Seeds") {
        return "takes a number of seeds (a whole number, at least 1) or a list of seed numbers, \
                e.g. 4 or [1, 2, 7]"
            .into();
    }
    let Some(rest) = msg.strip_prefix("invalid type: ") else {
        return msg.to_string();
    };
    let Some((found, expected)) = rest.split_once(", expected ") else {
        return msg.to_string();
    };
    let wanted = match expected.trim() {
        "u8" | "u16" | "u32" | "u64" | "usize" => "a whole number, 0 or more".to_string(),
        "i8" | "i16" | "i32" | "i64" | "isize" => "a whole number".into(),
        "f32" | "f64" => "a number".into(),
        "a boolean" => "true or false".into(),
        "a string" => "text in quotes".into(),
        "a sequence" => "a list, [a, b, ...]".into(),
        e if e.starts_with("struct ") || e == "a map" => "a table of keys".into(),
        e => e.to_string(),
    };
    let what = key.rsplit('.').next().unwrap_or(key);
    format!("`{what}` is {found}; it takes {wanted}")
}

fn first_sentence(msg: &str) -> String {
    msg.lines().next().unwrap_or(msg).trim().to_string()
}

/// Turns serde's message into the key it is about and a suggestion where one helps.
fn explain_serde(path: &str, msg: &str) -> (String, Option<String>) {
    let path = if path == "." {
        String::new()
    } else {
        path.to_string()
    };
    let join = |field: &str| {
        if path.is_empty() {
            field.to_string()
        } else {
            format!("{path}.{field}")
        }
    };
    let msg = first_sentence(msg);
    let quoted = |text: &str| -> Vec<String> {
        text.split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect()
    };
    if msg.starts_with("unknown field") || msg.starts_with("unknown variant") {
        let (head, tail) = msg.split_once("expected").unwrap_or((&msg, ""));
        let word = quoted(head).first().cloned().unwrap_or_default();
        let expected = quoted(tail);
        // serde_path_to_error's path already ends at an unknown field; not at an unknown variant.
        let key = if path.ends_with(&word) {
            path.clone()
        } else if msg.starts_with("unknown field") {
            join(&word)
        } else {
            path.clone()
        };
        let word = word.as_str();
        let help = match nearest(word, expected.iter().map(String::as_str)) {
            Some(n) => format!("did you mean `{n}`? allowed: {}", expected.join(", ")),
            None if expected.is_empty() => "this table takes no keys".to_string(),
            None => format!("allowed: {}", expected.join(", ")),
        };
        return (key, Some(help));
    }
    if msg.starts_with("missing field") {
        let q = quoted(&msg);
        let word = q.first().map(String::as_str).unwrap_or("");
        let key = join(word);
        let help = match keys::find(&key) {
            Some(k) => format!(
                "this key is required: {} {}; see docs/reference.md",
                k.kind,
                k.allowed_text()
            ),
            None => "this key is required; see docs/reference.md".into(),
        };
        return (key, Some(help));
    }
    let help = match keys::find(&path) {
        Some(k) => format!("{}: {}; see docs/reference.md", k.kind, k.allowed_text()),
        None => "see docs/reference.md for the key's type and allowed values".into(),
    };
    (path, Some(help))
}

/// Deserialization helper used by tests and tools that want a study from a string.
pub fn from_str(text: &str) -> Result<LoadedStudy> {
    load_text(
        Origin::Embedded("inline"),
        "<inline>".into(),
        text.to_string(),
        &[],
    )
}
