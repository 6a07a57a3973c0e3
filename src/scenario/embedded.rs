//! The scenarios compiled into the binary, with the data files they read, and their export.

use crate::error::{nearest, InputError, Result};
use std::path::Path;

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
pub(super) const EMBEDDED_DATA: &[(&str, &str)] = &[(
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
