//! Defaults serde fills in where a study leaves a key out, shared by the schema's files.

/// A factor of one: no scaling.
pub(super) fn one() -> f64 {
    1.0
}
