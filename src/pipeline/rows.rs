//! The rows one batch adds to each table: what a case contributes to `cases`, `channel_stats`,
//! `ldd`, `contacts`, `series`, `spectra` and `vibration`, gathered column by column.

use super::{Prepared, VariantModel};
use crate::fatigue::assess::DamageRow;
use crate::output::{Column, Labels};
use crate::reduce::post::{self, WelchSampling};
use crate::reduce::LaneResult;
use crate::scenario::Case;
use crate::solve::Precision;

/// The rows one batch adds to each table.
#[derive(Default)]
pub(super) struct BatchRows {
    c_id: Vec<String>,
    c_design: Vec<String>,
    c_variant: Vec<String>,
    c_ws: Vec<f64>,
    c_seed: Vec<i64>,
    c_fault: Vec<String>,
    c_bin_p: Vec<Option<f64>>,
    c_bin_w: Vec<Option<f64>>,
    c_duration: Vec<f64>,
    c_status: Vec<String>,
    c_div: Vec<Option<f64>>,
    c_backend: Vec<String>,
    c_precision: Vec<String>,
    c_wall: Vec<f64>,
    s: [Labels; 3],
    s_v: [Vec<f64>; 4],
    l_s: [Labels; 5],
    l_v: [Vec<f64>; 4],
    pub(super) ts_s: [Labels; 2],
    ts_v: [Vec<f64>; 2],
    /// Spectra: case id, channel, unit, PSD unit, excitations marked; frequency, amplitude, PSD.
    sp_s: [Labels; 5],
    pub(super) sp_v: [Vec<f64>; 3],
    /// Housing vibration: case id, stage, axis; RMS, limit.
    vb_s: [Labels; 3],
    pub(super) vb_v: [Vec<f64>; 2],
    pub(super) damage: Vec<(String, DamageRow)>,
    k_id: Vec<String>,
    k_mesh: Vec<String>,
    k_events: Vec<i64>,
    k_time: Vec<f64>,
    k_first: Vec<Option<f64>>,
}

impl BatchRows {
    pub(super) fn add_case(
        &mut self,
        case: &Case,
        prep: &Prepared,
        status: &str,
        diverged_at_s: Option<f64>,
        wall: f64,
        (backend, precision): (&str, Precision),
    ) {
        self.c_id.push(case.id.clone());
        self.c_design.push(case.design.to_string());
        self.c_variant.push(case.variant.to_string());
        self.c_ws.push(case.wind_speed_mps);
        self.c_seed.push(case.seed as i64);
        self.c_fault.push(case.fault.to_string());
        self.c_bin_p.push(case.wind_bin_probability);
        self.c_bin_w.push(case.wind_bin_width_mps);
        self.c_duration.push(prep.study.base.study.duration_s);
        self.c_status.push(status.to_string());
        self.c_div.push(diverged_at_s);
        self.c_backend.push(backend.into());
        self.c_precision.push(precision.name().into());
        self.c_wall.push(wall);
    }

    pub(super) fn contacts(&mut self) -> Vec<Column> {
        vec![
            Column::Str(std::mem::take(&mut self.k_id)),
            Column::Str(std::mem::take(&mut self.k_mesh)),
            Column::I64(std::mem::take(&mut self.k_events)),
            Column::F64(std::mem::take(&mut self.k_time)),
            Column::OptF64(std::mem::take(&mut self.k_first)),
        ]
    }

    pub(super) fn add_results(
        &mut self,
        prep: &Prepared,
        v: &VariantModel,
        case: &Case,
        r: &LaneResult,
    ) {
        let dt = prep.study.base.study.time_step_s;
        for (m, name) in v.model.mesh_names.iter().enumerate() {
            self.k_id.push(case.id.clone());
            self.k_mesh.push(name.clone());
            self.k_events
                .push(r.contact_events.get(m).copied().unwrap_or(0) as i64);
            self.k_time
                .push(r.contact_steps.get(m).copied().unwrap_or(0) as f64 * dt);
            self.k_first.push(
                r.contact_first_step
                    .get(m)
                    .copied()
                    .flatten()
                    .map(|s| s as f64 * dt),
            );
        }
        for (ch, st) in v.model.channels.iter().zip(&r.stats) {
            self.s[0].push(&case.id);
            self.s[1].push(&ch.name);
            self.s[2].push(&ch.unit);
            self.s_v[0].push(st.mean);
            self.s_v[1].push(st.std());
            self.s_v[2].push(st.min);
            self.s_v[3].push(st.max);
        }
        let dt = prep.study.base.study.time_step_s;
        let mut at = 0;
        let id = self.l_s[0].key(&case.id);
        for (info, ldd) in v.model.ldds.iter().zip(&v.model.program.ldds) {
            let n = ldd.n_bins as usize + 2;
            let [l_id, comp, q, u, shaft] = &mut self.l_s;
            l_id.push_key(id, n);
            for (col, text) in [
                (comp, &info.component),
                (q, &info.quantity),
                (u, &info.unit),
                (shaft, &info.shaft),
            ] {
                let k = col.key(text);
                col.push_key(k, n);
            }
            for bin in 0..n {
                let lo = if bin == 0 {
                    f64::NEG_INFINITY
                } else {
                    ldd.lo + (bin - 1) as f64 * ldd.width
                };
                let hi = if bin == ldd.n_bins as usize + 1 {
                    f64::INFINITY
                } else {
                    ldd.lo + bin as f64 * ldd.width
                };
                self.l_v[0].push(lo);
                self.l_v[1].push(hi);
                self.l_v[2].push(r.ldd_steps[at + bin] as f64 * dt);
                self.l_v[3].push(r.ldd_revolutions[at + bin]);
            }
            at += ldd.n_bins as usize + 2;
        }
        if let Some(first) = r.series_first_block {
            let nc = v.model.channels.len();
            let every = prep.plan.series_every as f64;
            let keep = &prep.study.base.series.channels;
            for (b, values) in r.series.chunks(nc).enumerate() {
                let t = ((first + b as u64) as f64 * every + 0.5 * (every - 1.0)) * dt;
                for (ch, val) in v.model.channels.iter().zip(values) {
                    if !keep.is_empty() && !keep.contains(&ch.name) {
                        continue;
                    }
                    self.ts_s[0].push(&case.id);
                    self.ts_s[1].push(&ch.name);
                    self.ts_v[0].push(t);
                    self.ts_v[1].push(*val);
                }
            }
            self.add_spectra(prep, v, case, r);
            self.add_vibration(prep, v, case, r);
        }
    }

    pub(super) fn cases(&mut self) -> Vec<Column> {
        vec![
            Column::Str(std::mem::take(&mut self.c_id)),
            Column::Str(std::mem::take(&mut self.c_design)),
            Column::Str(std::mem::take(&mut self.c_variant)),
            Column::F64(std::mem::take(&mut self.c_ws)),
            Column::I64(std::mem::take(&mut self.c_seed)),
            Column::Str(std::mem::take(&mut self.c_fault)),
            Column::OptF64(std::mem::take(&mut self.c_bin_p)),
            Column::OptF64(std::mem::take(&mut self.c_bin_w)),
            Column::F64(std::mem::take(&mut self.c_duration)),
            Column::Str(std::mem::take(&mut self.c_status)),
            Column::OptF64(std::mem::take(&mut self.c_div)),
            Column::Str(std::mem::take(&mut self.c_backend)),
            Column::Str(std::mem::take(&mut self.c_precision)),
            Column::F64(std::mem::take(&mut self.c_wall)),
        ]
    }
    pub(super) fn stats(&mut self) -> Vec<Column> {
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
    pub(super) fn ldd(&mut self) -> Vec<Column> {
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
    pub(super) fn vibration(&mut self) -> Vec<Column> {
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

    /// Each housing axis's VDI 3834 acceleration RMS and its limit.
    pub(super) fn add_vibration(
        &mut self,
        prep: &Prepared,
        v: &VariantModel,
        case: &Case,
        r: &LaneResult,
    ) {
        for h in post::housing_vibration(&v.model, r, welch_sampling(prep)) {
            self.vb_s[0].push(&case.id);
            self.vb_s[1].push(h.stage);
            self.vb_s[2].push(h.axis);
            self.vb_v[0].push(h.acceleration_rms_mps2);
            self.vb_v[1].push(h.limit_mps2);
        }
    }

    pub(super) fn spectra(&mut self) -> Vec<Column> {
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

    /// Welch spectra of the study's `series.spectra` channels of a series case, each bin nearest
    /// an excitation at the case's mean rotor speed marked with its names.
    pub(super) fn add_spectra(
        &mut self,
        prep: &Prepared,
        v: &VariantModel,
        case: &Case,
        r: &LaneResult,
    ) {
        let orders: Vec<u32> = v
            .study
            .designs
            .get(&*case.design)
            .map(|d| d.ripple.iter().map(|h| h.order).collect())
            .unwrap_or_default();
        let spectra = post::channel_spectra(
            &v.model,
            &prep.study.base.series.spectra,
            &orders,
            crate::modal::MESH_HARMONICS,
            r,
            welch_sampling(prep),
        );
        for s in spectra {
            let sp = &s.spectrum;
            let psd_unit = format!("({})^2/Hz", s.unit);
            let [id_l, ch_l, unit_l, psd_l, mark_l] = &mut self.sp_s;
            let n = sp.frequency_hz.len();
            let k = id_l.key(&case.id);
            id_l.push_key(k, n);
            let k = ch_l.key(s.channel);
            ch_l.push_key(k, n);
            let k = unit_l.key(s.unit);
            unit_l.push_key(k, n);
            let k = psd_l.key(&psd_unit);
            psd_l.push_key(k, n);
            for m in &s.marks {
                mark_l.push(m);
            }
            self.sp_v[0].extend(&sp.frequency_hz);
            self.sp_v[1].extend(&sp.amplitude);
            self.sp_v[2].extend(&sp.psd);
        }
    }

    pub(super) fn series(&mut self) -> Vec<Column> {
        let [id, ch] = std::mem::take(&mut self.ts_s);
        let [t, v] = std::mem::take(&mut self.ts_v);
        vec![
            Column::Labels(id),
            Column::Labels(ch),
            Column::F64(t),
            Column::F64(v),
        ]
    }
}

/// The run's series sampling for Welch's method.
fn welch_sampling(prep: &Prepared) -> WelchSampling {
    WelchSampling::of(
        prep.plan.series_every,
        prep.study.base.study.time_step_s,
        prep.study.base.series.spectrum_segment_s,
    )
}
