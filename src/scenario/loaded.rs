//! A study as it was read: its text, origin and overrides beside the parsed study and its variants.

use super::embedded::EMBEDDED_DATA;
use super::locate;
use super::reference;
use super::schema::Study;
use crate::error::{InputError, Result};
use std::path::{Path, PathBuf};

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
    /// `[uncertain]`'s keys, checked; each seed runs with its own draws of them.
    pub uncertain: Vec<UncertainKey>,
}

/// One uncertain key, checked against the study.
#[derive(Debug, Clone, PartialEq)]
pub struct UncertainKey {
    /// As the study writes it: `drivetrain.mesh_damping_ratio`,
    /// `drivetrain.stages.hss.pinion_inertia_kgm2`, `drivetrain.stiffness_harmonics[0]`.
    pub key: String,
    /// The key a draw sets, without an element's index.
    pub path: String,
    /// The element of a list of numbers it draws, with the list's values in the study.
    pub element: Option<(usize, Vec<f64>)>,
    pub unit: String,
    pub distribution: super::schema::Distribution,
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
