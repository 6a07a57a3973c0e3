//! The schemas of the tables a run writes: column names carry their units, every table has
//! `case_id`, and the `cases` table maps it to the case's axes.

use super::writer::Kind;

pub const CASES: &[(&str, Kind)] = &[
    ("case_id", Kind::Str),
    ("design", Kind::Str),
    ("variant", Kind::Str),
    ("wind_speed_mps", Kind::F64),
    ("turbulence_intensity", Kind::OptF64),
    ("seed", Kind::I64),
    ("fault", Kind::Str),
    ("wind_bin_probability", Kind::OptF64),
    ("wind_bin_width_mps", Kind::OptF64),
    ("turbulence_probability", Kind::OptF64),
    ("duration_s", Kind::F64),
    ("status", Kind::Str),
    ("diverged_at_s", Kind::OptF64),
    ("nonphysical_at_s", Kind::OptF64),
    ("backend", Kind::Str),
    ("precision", Kind::Str),
    ("wall_s", Kind::F64),
];

pub const CHANNEL_STATS: &[(&str, Kind)] = &[
    ("case_id", Kind::Str),
    ("channel", Kind::Str),
    ("unit", Kind::Str),
    ("mean", Kind::F64),
    ("std", Kind::F64),
    ("min", Kind::F64),
    ("max", Kind::F64),
];

pub const LDD: &[(&str, Kind)] = &[
    ("case_id", Kind::Str),
    ("component", Kind::Str),
    ("quantity", Kind::Str),
    ("unit", Kind::Str),
    ("bin_lo", Kind::F64),
    ("bin_hi", Kind::F64),
    ("time_s", Kind::F64),
    ("revolutions", Kind::F64),
    ("shaft", Kind::Str),
];

pub const SERIES: &[(&str, Kind)] = &[
    ("case_id", Kind::Str),
    ("channel", Kind::Str),
    ("unit", Kind::Str),
    ("t_s", Kind::F64),
    ("value", Kind::F64),
];

pub const DAMAGE: &[(&str, Kind)] = &[
    ("case_id", Kind::Str),
    ("component", Kind::Str),
    ("mode", Kind::Str),
    ("exponent", Kind::F64),
    ("equivalent_load", Kind::F64),
    ("unit", Kind::Str),
    ("cycles", Kind::F64),
    ("damage", Kind::OptF64),
    ("equivalent_cycles", Kind::OptF64),
    ("damage_beyond_curve", Kind::OptF64),
];

/// damage.parquet columns of (case id, row) pairs.
pub fn damage_columns(rows: &[(String, crate::fatigue::assess::DamageRow)]) -> Vec<super::Column> {
    use super::Column;
    vec![
        Column::Str(rows.iter().map(|(c, _)| c.clone()).collect()),
        Column::Str(rows.iter().map(|(_, r)| r.component.clone()).collect()),
        Column::Str(rows.iter().map(|(_, r)| r.mode.to_string()).collect()),
        Column::F64(rows.iter().map(|(_, r)| r.exponent).collect()),
        Column::F64(rows.iter().map(|(_, r)| r.equivalent_load).collect()),
        Column::Str(rows.iter().map(|(_, r)| r.unit.clone()).collect()),
        Column::F64(rows.iter().map(|(_, r)| r.cycles).collect()),
        Column::OptF64(rows.iter().map(|(_, r)| r.damage).collect()),
        Column::OptF64(rows.iter().map(|(_, r)| r.equivalent_cycles).collect()),
        Column::OptF64(rows.iter().map(|(_, r)| r.damage_beyond_curve).collect()),
    ]
}

/// lifetime.parquet: per design, variant, component and failure mode, the lifetime damage and
/// equivalent load over the seeds with their log-scale 95 % intervals, and their paired changes
/// against the baseline design in percent (fatigue::verdict).
pub const LIFETIME: &[(&str, Kind)] = &[
    ("design", Kind::Str),
    ("variant", Kind::Str),
    ("component", Kind::Str),
    ("mode", Kind::Str),
    ("exponent", Kind::F64),
    ("unit", Kind::Str),
    ("damage", Kind::OptF64),
    ("damage_ci_low", Kind::OptF64),
    ("damage_ci_high", Kind::OptF64),
    ("damage_validated_share", Kind::OptF64),
    ("equivalent_load", Kind::F64),
    ("equivalent_load_ci_low", Kind::OptF64),
    ("equivalent_load_ci_high", Kind::OptF64),
    ("seeds", Kind::I64),
    ("load_change_pct", Kind::OptF64),
    ("load_change_ci_low_pct", Kind::OptF64),
    ("load_change_ci_high_pct", Kind::OptF64),
    ("load_change_distinguishable", Kind::OptBool),
    ("precision_noise_pct", Kind::OptF64),
    ("load_change_resolved", Kind::OptBool),
    ("damage_change_pct", Kind::OptF64),
    ("damage_change_ci_low_pct", Kind::OptF64),
    ("damage_change_ci_high_pct", Kind::OptF64),
    ("note", Kind::OptStr),
];

/// lifetime.parquet columns.
pub fn lifetime_columns(rows: &[crate::fatigue::lifetime::LifetimeRow]) -> Vec<super::Column> {
    use super::Column;
    let f = |g: &dyn Fn(&crate::fatigue::lifetime::LifetimeRow) -> Option<f64>| {
        Column::OptF64(rows.iter().map(g).collect())
    };
    vec![
        Column::Str(rows.iter().map(|r| r.design.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.variant.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.component.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.mode.name().to_string()).collect()),
        Column::F64(rows.iter().map(|r| r.exponent).collect()),
        Column::Str(rows.iter().map(|r| r.unit.clone()).collect()),
        f(&|r| r.damage),
        f(&|r| r.damage_ci.map(|c| c.0)),
        f(&|r| r.damage_ci.map(|c| c.1)),
        f(&|r| r.damage_validated_share),
        Column::F64(rows.iter().map(|r| r.equivalent_load).collect()),
        f(&|r| r.equivalent_load_ci.map(|c| c.0)),
        f(&|r| r.equivalent_load_ci.map(|c| c.1)),
        Column::I64(rows.iter().map(|r| r.seeds as i64).collect()),
        f(&|r| r.load_change.map(|c| c.change_pct)),
        f(&|r| r.load_change.and_then(|c| c.interval_pct).map(|c| c.0)),
        f(&|r| r.load_change.and_then(|c| c.interval_pct).map(|c| c.1)),
        Column::OptBool(
            rows.iter()
                .map(|r| r.load_change.and_then(|c| c.distinguishable()))
                .collect(),
        ),
        f(&|r| r.precision_noise_pct),
        Column::OptBool(rows.iter().map(|r| r.load_change_resolved()).collect()),
        f(&|r| r.damage_change.map(|c| c.change_pct)),
        f(&|r| r.damage_change.and_then(|c| c.interval_pct).map(|c| c.0)),
        f(&|r| r.damage_change.and_then(|c| c.interval_pct).map(|c| c.1)),
        Column::OptStr(rows.iter().map(|r| r.note.clone()).collect()),
    ]
}

/// lifetime_seeds.parquet: every seed's lifetime damage and equivalent load, the values the
/// intervals and paired changes of lifetime.parquet come from.
pub const LIFETIME_SEEDS: &[(&str, Kind)] = &[
    ("design", Kind::Str),
    ("variant", Kind::Str),
    ("component", Kind::Str),
    ("mode", Kind::Str),
    ("unit", Kind::Str),
    ("seed", Kind::I64),
    ("damage", Kind::OptF64),
    ("damage_beyond_curve", Kind::OptF64),
    ("equivalent_load", Kind::F64),
];

/// lifetime_seeds.parquet columns.
pub fn lifetime_seed_columns(rows: &[crate::fatigue::lifetime::SeedRow]) -> Vec<super::Column> {
    use super::Column;
    vec![
        Column::Str(rows.iter().map(|r| r.design.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.variant.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.component.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.mode.name().to_string()).collect()),
        Column::Str(rows.iter().map(|r| r.unit.clone()).collect()),
        Column::I64(rows.iter().map(|r| r.seed as i64).collect()),
        Column::OptF64(rows.iter().map(|r| r.damage).collect()),
        Column::OptF64(rows.iter().map(|r| r.damage_beyond_curve).collect()),
        Column::F64(rows.iter().map(|r| r.equivalent_load).collect()),
    ]
}

/// lifetime_classes.parquet: each class's share of the lifetime (studies with event classes).
pub const LIFETIME_CLASSES: &[(&str, Kind)] = &[
    ("design", Kind::Str),
    ("variant", Kind::Str),
    ("component", Kind::Str),
    ("mode", Kind::Str),
    ("unit", Kind::Str),
    ("class", Kind::Str),
    ("dlc", Kind::OptStr),
    ("counted_by", Kind::Str),
    ("occurrences", Kind::OptF64),
    ("hours", Kind::OptF64),
    ("cases_per_seed", Kind::I64),
    ("damage", Kind::OptF64),
    ("damage_ci_low", Kind::OptF64),
    ("damage_ci_high", Kind::OptF64),
    ("damage_share", Kind::F64),
    ("seeds", Kind::I64),
    ("damage_change_pct", Kind::OptF64),
    ("damage_change_ci_low_pct", Kind::OptF64),
    ("damage_change_ci_high_pct", Kind::OptF64),
];

/// lifetime_classes.parquet columns.
pub fn lifetime_class_columns(
    rows: &[crate::fatigue::lifetime_tables::ClassRow],
) -> Vec<super::Column> {
    use super::Column;
    let change = |f: fn(&crate::fatigue::verdict::PairedChange) -> Option<f64>| {
        Column::OptF64(
            rows.iter()
                .map(|r| r.damage_change.as_ref().and_then(f))
                .collect(),
        )
    };
    vec![
        Column::Str(rows.iter().map(|r| r.design.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.variant.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.component.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.mode.name().to_string()).collect()),
        Column::Str(rows.iter().map(|r| r.unit.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.class.clone()).collect()),
        Column::OptStr(rows.iter().map(|r| r.dlc.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.counted_by.to_string()).collect()),
        Column::OptF64(rows.iter().map(|r| r.occurrences).collect()),
        Column::OptF64(rows.iter().map(|r| r.hours).collect()),
        Column::I64(rows.iter().map(|r| r.cases_per_seed as i64).collect()),
        Column::OptF64(rows.iter().map(|r| r.damage).collect()),
        Column::OptF64(rows.iter().map(|r| r.damage_ci.map(|c| c.0)).collect()),
        Column::OptF64(rows.iter().map(|r| r.damage_ci.map(|c| c.1)).collect()),
        Column::F64(rows.iter().map(|r| r.damage_share).collect()),
        Column::I64(rows.iter().map(|r| r.seeds as i64).collect()),
        change(|c| Some(c.change_pct)),
        change(|c| c.interval_pct.map(|i| i.0)),
        change(|c| c.interval_pct.map(|i| i.1)),
    ]
}

/// lifetime_class_seeds.parquet: every seed's share of every class.
pub const LIFETIME_CLASS_SEEDS: &[(&str, Kind)] = &[
    ("design", Kind::Str),
    ("variant", Kind::Str),
    ("component", Kind::Str),
    ("mode", Kind::Str),
    ("unit", Kind::Str),
    ("class", Kind::Str),
    ("seed", Kind::I64),
    ("damage", Kind::OptF64),
    ("damage_beyond_curve", Kind::OptF64),
    ("damage_share", Kind::F64),
];

/// lifetime_class_seeds.parquet columns.
pub fn lifetime_class_seed_columns(
    rows: &[crate::fatigue::lifetime_tables::ClassSeedRow],
) -> Vec<super::Column> {
    use super::Column;
    vec![
        Column::Str(rows.iter().map(|r| r.design.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.variant.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.component.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.mode.name().to_string()).collect()),
        Column::Str(rows.iter().map(|r| r.unit.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.class.clone()).collect()),
        Column::I64(rows.iter().map(|r| r.seed as i64).collect()),
        Column::OptF64(rows.iter().map(|r| r.damage).collect()),
        Column::OptF64(rows.iter().map(|r| r.damage_beyond_curve).collect()),
        Column::F64(rows.iter().map(|r| r.damage_share).collect()),
    ]
}

/// draws.parquet: each seed's value of each `[uncertain]` key (studies with uncertain keys).
pub const DRAWS: &[(&str, Kind)] = &[
    ("seed", Kind::I64),
    ("key", Kind::Str),
    ("value", Kind::F64),
    ("unit", Kind::Str),
];

/// draws.parquet columns.
pub fn draw_columns(rows: &[crate::scenario::uncertain::Draw]) -> Vec<super::Column> {
    use super::Column;
    vec![
        Column::I64(rows.iter().map(|r| r.seed as i64).collect()),
        Column::Str(rows.iter().map(|r| r.key.clone()).collect()),
        Column::F64(rows.iter().map(|r| r.value).collect()),
        Column::Str(rows.iter().map(|r| r.unit.clone()).collect()),
    ]
}

/// sensitivity.parquet: every paired change of lifetime.parquet against every uncertain key
/// (fatigue::sensitivity).
pub const SENSITIVITY: &[(&str, Kind)] = &[
    ("design", Kind::Str),
    ("variant", Kind::Str),
    ("component", Kind::Str),
    ("mode", Kind::Str),
    ("key", Kind::Str),
    ("key_unit", Kind::Str),
    ("enters_model", Kind::OptBool),
    ("seeds", Kind::I64),
    ("first_order_index", Kind::OptF64),
    ("first_order_index_se", Kind::OptF64),
    ("groups", Kind::I64),
    ("rank_correlation", Kind::OptF64),
    ("partial_rank_correlation", Kind::OptF64),
    ("low_value", Kind::F64),
    ("high_value", Kind::F64),
    ("change_at_low_pct", Kind::OptF64),
    ("change_at_low_ci_low_pct", Kind::OptF64),
    ("change_at_low_ci_high_pct", Kind::OptF64),
    ("change_at_high_pct", Kind::OptF64),
    ("change_at_high_ci_low_pct", Kind::OptF64),
    ("change_at_high_ci_high_pct", Kind::OptF64),
    ("standing", Kind::OptStr),
];

/// sensitivity.parquet columns.
pub fn sensitivity_columns(
    rows: &[crate::fatigue::lifetime_tables::SensitivityRow],
) -> Vec<super::Column> {
    use super::Column;
    type Row = crate::fatigue::lifetime_tables::SensitivityRow;
    let f = |g: &dyn Fn(&Row) -> Option<f64>| Column::OptF64(rows.iter().map(g).collect());
    vec![
        Column::Str(rows.iter().map(|r| r.design.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.variant.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.component.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.mode.name().to_string()).collect()),
        Column::Str(rows.iter().map(|r| r.key.clone()).collect()),
        Column::Str(rows.iter().map(|r| r.key_unit.clone()).collect()),
        Column::OptBool(rows.iter().map(|r| Some(r.enters_model)).collect()),
        Column::I64(rows.iter().map(|r| r.seeds as i64).collect()),
        f(&|r| r.first_order_index),
        f(&|r| r.first_order_index_se),
        Column::I64(rows.iter().map(|r| r.groups as i64).collect()),
        f(&|r| r.rank_correlation),
        f(&|r| r.partial_rank_correlation),
        Column::F64(rows.iter().map(|r| r.low_value).collect()),
        Column::F64(rows.iter().map(|r| r.high_value).collect()),
        f(&|r| r.change_at_low_pct.map(|c| c.0)),
        f(&|r| r.change_at_low_pct.map(|c| c.1 .0)),
        f(&|r| r.change_at_low_pct.map(|c| c.1 .1)),
        f(&|r| r.change_at_high_pct.map(|c| c.0)),
        f(&|r| r.change_at_high_pct.map(|c| c.1 .0)),
        f(&|r| r.change_at_high_pct.map(|c| c.1 .1)),
        Column::OptStr(
            rows.iter()
                .map(|r| r.standing.map(|s| s.name().to_string()))
                .collect(),
        ),
    ]
}

/// The tables written from the lifetime accumulator at the end of a whole run (or by
/// `aggregate`), in the order `write_lifetime` writes them; the class tables only where the
/// study has event classes, sensitivity only where it has uncertain keys.
pub const LIFETIME_TABLES: &[&str] = &[
    "lifetime",
    "lifetime_seeds",
    "lifetime_classes",
    "lifetime_class_seeds",
    "sensitivity",
];

/// The draws of a study with uncertain keys: every run and every part writes its seeds' (the
/// draws are the study's, so parts never disagree), with what `aggregate` needs to rate the
/// sensitivity again in the metadata `drivelanes.uncertain` (`UncertainMeta`).
pub const DRAWS_TABLE: &str = "draws";

pub use crate::fatigue::sensitivity::{UncertainKeyMeta, UncertainMeta};

/// The metadata key of [`UncertainMeta`].
pub const UNCERTAIN_METADATA: &str = "drivelanes.uncertain";

/// Writes draws.parquet of run folder `run` (a part's, for a shard); returns its file.
pub fn write_draws(
    run: &super::layout::RunFolder,
    draws: &[crate::scenario::uncertain::Draw],
    uncertain: &UncertainMeta,
    metadata: &[(String, String)],
) -> crate::error::Result<String> {
    let mut meta = metadata.to_vec();
    meta.push((
        UNCERTAIN_METADATA.into(),
        serde_json::to_string(uncertain).unwrap_or_default(),
    ));
    write_sliced(
        run,
        DRAWS_TABLE,
        DRAWS,
        &meta,
        draws.iter().cloned(),
        draw_columns,
    )?;
    Ok(run.relative(DRAWS_TABLE))
}

/// Writes the lifetime tables of run folder `run`; returns their files, relative to it.
pub fn write_lifetime(
    run: &super::layout::RunFolder,
    l: &crate::fatigue::lifetime::LifetimeTables,
    metadata: &[(String, String)],
) -> crate::error::Result<Vec<String>> {
    let [rows, seeds, classes, class_seeds, sensitivity] = LIFETIME_TABLES else {
        unreachable!("five lifetime tables")
    };
    // The weighting the rows come from, for whoever reads the table without the run's output.
    let mut lifetime_meta = metadata.to_vec();
    if let Some(w) = &l.weighting {
        lifetime_meta.push((
            "drivelanes.lifetime_weighting".into(),
            serde_json::to_string(w).unwrap_or_default(),
        ));
    }
    let mut written = vec![*rows, *seeds];
    let mut t = super::TableWriter::create(&run.table(rows), rows, LIFETIME, &lifetime_meta)?;
    t.write(&lifetime_columns(&l.rows))?;
    t.finish()?;
    write_sliced(
        run,
        seeds,
        LIFETIME_SEEDS,
        metadata,
        l.seed_rows(),
        lifetime_seed_columns,
    )?;
    if !l.classes.is_empty() {
        let mut t = super::TableWriter::create(
            &run.table(classes),
            classes,
            LIFETIME_CLASSES,
            &lifetime_meta,
        )?;
        t.write(&lifetime_class_columns(&l.classes))?;
        t.finish()?;
        write_sliced(
            run,
            class_seeds,
            LIFETIME_CLASS_SEEDS,
            metadata,
            l.class_seed_rows(),
            lifetime_class_seed_columns,
        )?;
        written.extend([*classes, *class_seeds]);
    }
    if !l.sensitivity.is_empty() {
        let mut t = super::TableWriter::create(
            &run.table(sensitivity),
            sensitivity,
            SENSITIVITY,
            metadata,
        )?;
        t.write(&sensitivity_columns(&l.sensitivity))?;
        t.finish()?;
        written.push(*sensitivity);
    }
    Ok(written.iter().map(|n| run.relative(n)).collect())
}

/// Writes `rows` as table `name` in slices of 8,192 rows, a row group each: a study of many seeds
/// never holds its per-seed rows all at once.
fn write_sliced<R>(
    run: &super::layout::RunFolder,
    name: &str,
    schema: &[(&str, Kind)],
    metadata: &[(String, String)],
    rows: impl Iterator<Item = R>,
    columns: fn(&[R]) -> Vec<super::Column>,
) -> crate::error::Result<()> {
    let mut t = super::TableWriter::create(&run.table(name), name, schema, metadata)?;
    let mut rows = rows.peekable();
    loop {
        let slice: Vec<R> = rows.by_ref().take(1 << 13).collect();
        t.write(&columns(&slice))?;
        if rows.peek().is_none() {
            break;
        }
    }
    t.finish().map(|_| ())
}

pub const CONTACTS: &[(&str, Kind)] = &[
    ("case_id", Kind::Str),
    ("component", Kind::Str),
    ("events", Kind::I64),
    ("time_s", Kind::F64),
    ("first_t_s", Kind::OptF64),
];

/// modes.parquet: one row per variant and mode of the linearised model.
pub const MODES: &[(&str, Kind)] = &[
    ("variant", Kind::Str),
    ("mode", Kind::I64),
    ("frequency_hz", Kind::F64),
    ("damping_ratio", Kind::F64),
    ("label", Kind::Str),
];

/// mode_shapes.parquet: the long table of shape entries, one row per variant, mode and DOF.
pub const MODE_SHAPES: &[(&str, Kind)] = &[
    ("variant", Kind::Str),
    ("mode", Kind::I64),
    ("dof", Kind::Str),
    ("amplitude", Kind::F64),
    ("kinetic_energy_fraction", Kind::F64),
];

/// campbell.parquet: per variant, every excitation line (Hz per rotor rpm) and, where it
/// crosses a mode inside the operating range, one row per crossing (else one row with nulls).
pub const CAMPBELL: &[(&str, Kind)] = &[
    ("variant", Kind::Str),
    ("excitation", Kind::Str),
    ("kind", Kind::Str),
    ("harmonic", Kind::I64),
    ("hz_per_rotor_rpm", Kind::F64),
    ("frequency_hz_at_rated", Kind::F64),
    ("rated_rotor_speed_rpm", Kind::F64),
    ("min_rotor_speed_rpm", Kind::F64),
    ("mode", Kind::OptF64),
    ("mode_frequency_hz", Kind::OptF64),
    ("crossing_rotor_speed_rpm", Kind::OptF64),
    ("margin_pct", Kind::OptF64),
    ("near_rated", Kind::I64),
];

/// spectra.parquet: Welch spectra of series cases, one row per case, channel and frequency bin;
/// `amplitude` is in `unit`, `psd` in `psd_unit`; `excitations` names the mesh, shaft and ripple
/// orders whose frequency at the case's mean rotor speed falls nearest this bin.
pub const SPECTRA: &[(&str, Kind)] = &[
    ("case_id", Kind::Str),
    ("channel", Kind::Str),
    ("unit", Kind::Str),
    ("frequency_hz", Kind::F64),
    ("amplitude", Kind::F64),
    ("psd", Kind::F64),
    ("psd_unit", Kind::Str),
    ("excitations", Kind::Str),
];

/// vibration.parquet: per series case and housing axis, the housing acceleration (its bearings'
/// support forces over its mass) as an RMS in the VDI 3834-1 gearbox band, 10 Hz to 2 kHz, and
/// the limit it is held to.
pub const VIBRATION: &[(&str, Kind)] = &[
    ("case_id", Kind::Str),
    ("stage", Kind::Str),
    ("axis", Kind::Str),
    ("acceleration_rms_mps2", Kind::F64),
    ("limit_mps2", Kind::F64),
];

/// fleet.parquet: per turbine, design and variant, component and failure mode, the damage its
/// wind history consumed and the years it has left (`fatigue::turbine_life`).
pub const FLEET: &[(&str, Kind)] = &[
    ("turbine", Kind::Str),
    ("design", Kind::Str),
    ("variant", Kind::Str),
    ("component", Kind::Str),
    ("mode", Kind::Str),
    ("unit", Kind::Str),
    ("hours", Kind::F64),
    ("uncovered_hours", Kind::F64),
    ("history_years", Kind::F64),
    ("damage", Kind::OptF64),
    ("damage_ci_low", Kind::OptF64),
    ("damage_ci_high", Kind::OptF64),
    ("damage_per_year", Kind::OptF64),
    ("life_years", Kind::OptF64),
    ("years_to_failure", Kind::OptF64),
    ("years_to_failure_ci_low", Kind::OptF64),
    ("years_to_failure_ci_high", Kind::OptF64),
    ("damage_limit", Kind::F64),
    ("years_to_limit", Kind::OptF64),
    ("equivalent_load", Kind::F64),
    ("equivalent_load_ci_low", Kind::OptF64),
    ("equivalent_load_ci_high", Kind::OptF64),
    ("seeds", Kind::I64),
    ("note", Kind::OptStr),
];

/// fleet.parquet columns.
pub fn fleet_columns(rows: &[crate::fatigue::turbine_life::FleetRow]) -> Vec<super::Column> {
    use super::Column;
    let text = |f: &dyn Fn(&crate::fatigue::turbine_life::FleetRow) -> &str| {
        let mut l = super::writer::Labels::default();
        for r in rows {
            l.push(f(r));
        }
        Column::Labels(l)
    };
    let opt = |f: &dyn Fn(&crate::fatigue::turbine_life::FleetRow) -> Option<f64>| {
        Column::OptF64(rows.iter().map(f).collect())
    };
    let num = |f: &dyn Fn(&crate::fatigue::turbine_life::FleetRow) -> f64| {
        Column::F64(rows.iter().map(f).collect())
    };
    vec![
        text(&|r| &r.turbine),
        text(&|r| &r.design),
        text(&|r| &r.variant),
        text(&|r| &r.component),
        text(&|r| r.mode.name()),
        text(&|r| &r.unit),
        num(&|r| r.hours),
        num(&|r| r.uncovered_hours),
        num(&|r| r.history_years),
        opt(&|r| r.damage),
        opt(&|r| r.damage_ci.map(|c| c.0)),
        opt(&|r| r.damage_ci.map(|c| c.1)),
        opt(&|r| r.damage_per_year),
        opt(&|r| r.life_years),
        opt(&|r| r.years_to_failure),
        opt(&|r| r.years_to_failure_ci.map(|c| c.0)),
        opt(&|r| r.years_to_failure_ci.map(|c| c.1)),
        num(&|r| r.damage_limit),
        opt(&|r| r.years_to_limit),
        num(&|r| r.equivalent_load),
        opt(&|r| r.equivalent_load_ci.map(|c| c.0)),
        opt(&|r| r.equivalent_load_ci.map(|c| c.1)),
        Column::I64(rows.iter().map(|r| r.seeds as i64).collect()),
        Column::OptStr(rows.iter().map(|r| r.note.clone()).collect()),
    ]
}
