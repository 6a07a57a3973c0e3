//! What a run's tables carry besides their rows: the key-value metadata, and each case's
//! lifetime weight.

use super::prepare::Prepared;
use crate::fatigue::assess;
use crate::fatigue::lifetime::{CaseWeight, LifetimeSettings};
use crate::scenario::Case;

/// The key-value metadata of a run's tables: every table's, and the fatigue tables' (damage,
/// lifetime), which add what `aggregate` and readers need of the lifetime weighting.
pub(super) struct TableMeta {
    pub(super) all: Vec<(String, String)>,
    pub(super) fatigue: Vec<(String, String)>,
}

impl TableMeta {
    pub(super) fn of(prep: &Prepared, settings: &LifetimeSettings, baseline: &str) -> Self {
        let all = vec![
            (
                "drivelanes.version".to_string(),
                env!("CARGO_PKG_VERSION").to_string(),
            ),
            (
                "drivelanes.study".to_string(),
                prep.study.base.study.name.clone(),
            ),
            (
                "drivelanes.scenario_sha256".to_string(),
                prep.study.hash.clone(),
            ),
            // `rate shaft` reads it to say when a series' DEL cannot equal the run's.
            (
                "drivelanes.series_sampling".to_string(),
                prep.series_sampling(),
            ),
        ];
        // What `aggregate` needs to recompute the lifetime tables from damage.parquet alone.
        let mut fatigue = all.clone();
        fatigue.push((
            "drivelanes.lifetime".into(),
            serde_json::json!({"settings": settings, "baseline": baseline}).to_string(),
        ));
        // What the bearing rows rest on, with the table, for whoever reads it without the docs.
        fatigue.push((
            "drivelanes.bearing_rating".into(),
            assess::bearing_rating_basis(&prep.study.base.fatigue.bearings),
        ));
        TableMeta { all, fatigue }
    }
}

/// What lifetime weighting needs of a case.
pub(super) fn weight_of(case: &Case) -> CaseWeight {
    CaseWeight {
        case_id: case.id.clone(),
        design: case.design.to_string(),
        variant: case.variant.to_string(),
        wind_speed_mps: case.wind_speed_mps,
        turbulence_intensity: case.turbulence_intensity,
        seed: case.seed,
        probability: case.wind_bin_probability,
        turbulence_probability: case.turbulence_probability,
        fault: case.fault.to_string(),
    }
}
