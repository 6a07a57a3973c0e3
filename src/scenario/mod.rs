//! Study files: parsing with located diagnostics, `--set` overrides, variants, validation and
//! the case matrix.

mod axes;
pub mod cases;
mod embedded;
mod filter;
pub mod keys;
mod loaded;
mod locate;
pub mod matrix;
mod patch;
pub mod reference;
pub mod schema;
pub mod uncertain;
mod validate;

pub use cases::{CaseMatrix, CaseSet, Selector};
pub use embedded::{export, summary, DEFAULT_SCENARIO, EMBEDDED};
pub use filter::CaseFilter;
pub use loaded::{LoadedStudy, Origin};
pub use matrix::{stream_seed, Case};
pub use patch::parse_override;
use patch::{apply_override, merge};
pub mod gear;
pub mod iec;
pub use schema::*;

use crate::error::{nearest, InputError, Result};
use sha2::{Digest, Sha256};
use std::path::Path;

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
    let mut loaded = load_unchecked_uncertain(origin, label, text, overrides)?;
    loaded.uncertain = uncertain::checked(&loaded, |more| {
        load_unchecked_uncertain(
            loaded.origin.clone(),
            loaded.label.clone(),
            loaded.text.clone(),
            more,
        )
    })?;
    Ok(loaded)
}

/// The study of one seed: the study's text and overrides with that seed's draws set after them
/// (`uncertain::seed_overrides`), validated as every study is.
pub fn load_drawn(study: &LoadedStudy, overrides: &[(String, String)]) -> Result<LoadedStudy> {
    load_unchecked_uncertain(
        study.origin.clone(),
        study.label.clone(),
        study.text.clone(),
        overrides,
    )
}

/// `load_text` but for `[uncertain]`'s keys, which are checked by loading the study at their
/// ends with this.
fn load_unchecked_uncertain(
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
        uncertain: vec![],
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
