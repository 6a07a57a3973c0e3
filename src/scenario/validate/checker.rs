//! The checker every part of the validation refuses through: the key, its line, the variant and
//! what the key's declaration allows; and the rules several parts share.

use crate::error::Result;
use crate::scenario::loaded::LoadedStudy;

pub(super) struct Checker<'a> {
    pub(super) study: &'a LoadedStudy,
    pub(super) variant: Option<&'a str>,
}

impl Checker<'_> {
    pub(super) fn fail(
        &self,
        key: &str,
        msg: impl Into<String>,
        help: impl Into<String>,
    ) -> crate::error::Error {
        let mut e = self.study.error_at(key, msg).help(help);
        if let Some(v) = self.variant {
            e.message = format!("{} (in variant `{v}`)", e.message);
        }
        e.into()
    }
    /// What a message says is allowed: the key's declaration (`scenario::keys`, the source of
    /// docs/reference.md), so that a key's range and unit are written once; `fallback` for a
    /// key the declaration does not name the same way.
    pub(super) fn allowed(key: &str, fallback: String) -> String {
        match crate::scenario::keys::find(key) {
            Some(k) => format!("allowed: {}", k.allowed_text()),
            None => fallback,
        }
    }
    pub(super) fn positive(&self, key: &str, v: f64) -> Result<()> {
        if !(v.is_finite() && v > 0.0) {
            return Err(self.fail(
                key,
                format!("must be a positive number, got {v}"),
                Self::allowed(key, "a value > 0".into()),
            ));
        }
        Ok(())
    }
    pub(super) fn non_negative(&self, key: &str, v: f64) -> Result<()> {
        if !(v.is_finite() && v >= 0.0) {
            return Err(self.fail(
                key,
                format!("must not be negative, got {v}"),
                Self::allowed(key, "a value >= 0".into()),
            ));
        }
        Ok(())
    }
    pub(super) fn range(&self, key: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(self.fail(
                key,
                format!("{v} is out of range"),
                Self::allowed(key, format!("allowed: {lo} to {hi}")),
            ));
        }
        Ok(())
    }
}

/// `n` steps of `dt` make `span` exactly (to round-off), as the kernel counts time in steps.
pub fn whole_steps(span: f64, dt: f64) -> Option<u64> {
    let n = (span / dt).round();
    ((n * dt - span).abs() <= 1e-9 * span.abs().max(dt)).then_some(n as u64)
}

pub(super) const LABEL_RULE: &str =
    "letters, digits, '-', '_' and '.', not starting with '.' (so no path can leave the run folder)";

/// A name that is safe as one path component: no separator, no `..`, not hidden.
pub(super) fn is_label(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch))
}
