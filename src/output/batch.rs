//! The tables every batch of a run writes, each declared once here: its name, its schema, the
//! metadata it carries, when a batch and a run have it, and how the batch's rows become its
//! columns. The journal writes a batch by this list, the merge splices the run's tables by it,
//! and `--overwrite` and the manifest's file list name the tables from it.

use super::writer::Kind;
use super::{tables, Column, Labels};
use crate::fatigue::assess::DamageRow;

/// Which key-value metadata a table carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metadata {
    /// The run's: tool version, study, scenario hash.
    Run,
    /// The run's and the lifetime weighting's, which `aggregate` recomputes lifetime from.
    Fatigue,
}

/// When a batch and a run have a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Presence {
    /// Every batch and every run, with rows or without.
    Always,
    /// A batch with rows; a run that selects series cases, with rows or without.
    SeriesCases,
    /// A batch with rows; a run that selects series cases and has a batch with rows.
    SeriesRows,
}

/// One table a batch writes.
pub struct BatchTable {
    pub name: &'static str,
    pub schema: &'static [(&'static str, Kind)],
    pub metadata: Metadata,
    pub presence: Presence,
    /// The batch's rows of the table, taken out as columns in the schema's order.
    pub columns: fn(&mut BatchRows) -> Vec<Column>,
    /// Whether the batch has no rows of the table.
    pub is_empty: fn(&BatchRows) -> bool,
}

impl BatchTable {
    /// The table's file in a journal's batch folder.
    pub fn file_name(&self) -> String {
        format!("{}.parquet", self.name)
    }
}

/// The tables of a batch, in the order they are written, committed and merged.
pub const BATCH_TABLES: &[BatchTable] = &[
    BatchTable {
        name: "cases",
        schema: tables::CASES,
        metadata: Metadata::Run,
        presence: Presence::Always,
        columns: BatchRows::cases,
        is_empty: |r| r.c_id.is_empty(),
    },
    BatchTable {
        name: "channel_stats",
        schema: tables::CHANNEL_STATS,
        metadata: Metadata::Run,
        presence: Presence::Always,
        columns: BatchRows::stats,
        is_empty: |r| r.s_v[0].is_empty(),
    },
    BatchTable {
        name: "ldd",
        schema: tables::LDD,
        metadata: Metadata::Run,
        presence: Presence::Always,
        columns: BatchRows::ldd,
        is_empty: |r| r.l_v[0].is_empty(),
    },
    BatchTable {
        name: "damage",
        schema: tables::DAMAGE,
        metadata: Metadata::Fatigue,
        presence: Presence::Always,
        columns: |r| tables::damage_columns(&std::mem::take(&mut r.damage)),
        is_empty: |r| r.damage.is_empty(),
    },
    BatchTable {
        name: "contacts",
        schema: tables::CONTACTS,
        metadata: Metadata::Run,
        presence: Presence::Always,
        columns: BatchRows::contacts,
        is_empty: |r| r.k_id.is_empty(),
    },
    BatchTable {
        name: "series",
        schema: tables::SERIES,
        metadata: Metadata::Run,
        presence: Presence::SeriesCases,
        columns: BatchRows::series,
        is_empty: |r| r.ts_s[0].is_empty(),
    },
    BatchTable {
        name: "spectra",
        schema: tables::SPECTRA,
        metadata: Metadata::Run,
        presence: Presence::SeriesRows,
        columns: BatchRows::spectra,
        is_empty: |r| r.sp_v[0].is_empty(),
    },
    BatchTable {
        name: "vibration",
        schema: tables::VIBRATION,
        metadata: Metadata::Run,
        presence: Presence::SeriesRows,
        columns: BatchRows::vibration,
        is_empty: |r| r.vb_v[0].is_empty(),
    },
];

/// Every table a run folder may hold: what `--overwrite` clears (besides the OpenFAST files,
/// the manifest and the journal).
pub fn run_tables() -> impl Iterator<Item = &'static str> {
    BATCH_TABLES
        .iter()
        .map(|t| t.name)
        .chain(tables::LIFETIME_TABLES.iter().copied())
        .chain(std::iter::once(tables::DRAWS_TABLE))
}

/// The rows one batch adds to each table.
#[derive(Default)]
pub struct BatchRows {
    pub(crate) c_id: Vec<String>,
    pub(crate) c_design: Vec<String>,
    pub(crate) c_variant: Vec<String>,
    pub(crate) c_ws: Vec<f64>,
    pub(crate) c_ti: Vec<Option<f64>>,
    pub(crate) c_seed: Vec<i64>,
    pub(crate) c_fault: Vec<String>,
    pub(crate) c_bin_p: Vec<Option<f64>>,
    pub(crate) c_bin_w: Vec<Option<f64>>,
    pub(crate) c_ti_p: Vec<Option<f64>>,
    pub(crate) c_duration: Vec<f64>,
    pub(crate) c_status: Vec<String>,
    pub(crate) c_div: Vec<Option<f64>>,
    pub(crate) c_nonphysical: Vec<Option<f64>>,
    pub(crate) c_backend: Vec<String>,
    pub(crate) c_precision: Vec<String>,
    pub(crate) c_wall: Vec<f64>,
    pub(crate) s: [Labels; 3],
    pub(crate) s_v: [Vec<f64>; 4],
    pub(crate) l_s: [Labels; 5],
    pub(crate) l_v: [Vec<f64>; 4],
    pub(crate) ts_s: [Labels; 3],
    pub(crate) ts_v: [Vec<f64>; 2],
    /// Spectra: case id, channel, unit, PSD unit, excitations marked; frequency, amplitude, PSD.
    pub(crate) sp_s: [Labels; 5],
    pub(crate) sp_v: [Vec<f64>; 3],
    /// Housing vibration: case id, stage, axis; RMS, limit.
    pub(crate) vb_s: [Labels; 3],
    pub(crate) vb_v: [Vec<f64>; 2],
    pub(crate) damage: Vec<(String, DamageRow)>,
    pub(crate) k_id: Vec<String>,
    pub(crate) k_mesh: Vec<String>,
    pub(crate) k_events: Vec<i64>,
    pub(crate) k_time: Vec<f64>,
    pub(crate) k_first: Vec<Option<f64>>,
}

impl BatchRows {
    fn cases(&mut self) -> Vec<Column> {
        vec![
            Column::Str(std::mem::take(&mut self.c_id)),
            Column::Str(std::mem::take(&mut self.c_design)),
            Column::Str(std::mem::take(&mut self.c_variant)),
            Column::F64(std::mem::take(&mut self.c_ws)),
            Column::OptF64(std::mem::take(&mut self.c_ti)),
            Column::I64(std::mem::take(&mut self.c_seed)),
            Column::Str(std::mem::take(&mut self.c_fault)),
            Column::OptF64(std::mem::take(&mut self.c_bin_p)),
            Column::OptF64(std::mem::take(&mut self.c_bin_w)),
            Column::OptF64(std::mem::take(&mut self.c_ti_p)),
            Column::F64(std::mem::take(&mut self.c_duration)),
            Column::Str(std::mem::take(&mut self.c_status)),
            Column::OptF64(std::mem::take(&mut self.c_div)),
            Column::OptF64(std::mem::take(&mut self.c_nonphysical)),
            Column::Str(std::mem::take(&mut self.c_backend)),
            Column::Str(std::mem::take(&mut self.c_precision)),
            Column::F64(std::mem::take(&mut self.c_wall)),
        ]
    }
    fn stats(&mut self) -> Vec<Column> {
        let [a, b, c] = std::mem::take(&mut self.s);
        let [m, s, lo, hi] = std::mem::take(&mut self.s_v);
        vec![
            Column::Labels(a),
            Column::Labels(b),
            Column::Labels(c),
            Column::F64(m),
            Column::F64(s),
            Column::F64(lo),
            Column::F64(hi),
        ]
    }
    fn ldd(&mut self) -> Vec<Column> {
        let [id, comp, q, u, shaft] = std::mem::take(&mut self.l_s);
        let [lo, hi, t, r] = std::mem::take(&mut self.l_v);
        vec![
            Column::Labels(id),
            Column::Labels(comp),
            Column::Labels(q),
            Column::Labels(u),
            Column::F64(lo),
            Column::F64(hi),
            Column::F64(t),
            Column::F64(r),
            Column::Labels(shaft),
        ]
    }
    fn contacts(&mut self) -> Vec<Column> {
        vec![
            Column::Str(std::mem::take(&mut self.k_id)),
            Column::Str(std::mem::take(&mut self.k_mesh)),
            Column::I64(std::mem::take(&mut self.k_events)),
            Column::F64(std::mem::take(&mut self.k_time)),
            Column::OptF64(std::mem::take(&mut self.k_first)),
        ]
    }

    fn series(&mut self) -> Vec<Column> {
        let [id, ch, unit] = std::mem::take(&mut self.ts_s);
        let [t, v] = std::mem::take(&mut self.ts_v);
        vec![
            Column::Labels(id),
            Column::Labels(ch),
            Column::Labels(unit),
            Column::F64(t),
            Column::F64(v),
        ]
    }
    fn spectra(&mut self) -> Vec<Column> {
        let [id, ch, unit, psd_unit, marks] = std::mem::take(&mut self.sp_s);
        let [f, a, p] = std::mem::take(&mut self.sp_v);
        vec![
            Column::Labels(id),
            Column::Labels(ch),
            Column::Labels(unit),
            Column::F64(f),
            Column::F64(a),
            Column::F64(p),
            Column::Labels(psd_unit),
            Column::Labels(marks),
        ]
    }

    fn vibration(&mut self) -> Vec<Column> {
        let [id, stage, axis] = std::mem::take(&mut self.vb_s);
        let [rms, limit] = std::mem::take(&mut self.vb_v);
        vec![
            Column::Labels(id),
            Column::Labels(stage),
            Column::Labels(axis),
            Column::F64(rms),
            Column::F64(limit),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A batch's columns are tied to their schema by position: the same count, each of the
    /// schema's kind.
    #[test]
    fn every_batch_table_takes_the_columns_of_its_schema() {
        for t in BATCH_TABLES {
            let mut rows = BatchRows::default();
            assert!((t.is_empty)(&rows), "{}", t.name);
            let cols = (t.columns)(&mut rows);
            assert_eq!(cols.len(), t.schema.len(), "{}", t.name);
            for (c, (name, kind)) in cols.iter().zip(t.schema) {
                let ok = matches!(
                    (c, kind),
                    (Column::Str(_) | Column::Labels(_), Kind::Str)
                        | (Column::F64(_), Kind::F64)
                        | (Column::OptF64(_), Kind::OptF64)
                        | (Column::I64(_), Kind::I64)
                        | (Column::OptStr(_), Kind::OptStr)
                        | (Column::OptBool(_), Kind::OptBool)
                );
                assert!(ok, "{}.{name}", t.name);
            }
        }
    }
}
