//! What a case contributes to its batch's tables (`cases`, `channel_stats`, `ldd`, `contacts`,
//! `series`, `spectra`, `vibration`): its results pushed into the rows that output/batch.rs
//! declares with their tables.

use super::prepare::{Prepared, VariantModel};
use crate::output::batch::BatchRows;
use crate::reduce::post::{self, WelchSampling};
use crate::reduce::LaneResult;
use crate::scenario::Case;
use crate::solve::Precision;

impl BatchRows {
    pub(super) fn add_case(
        &mut self,
        case: &Case,
        prep: &Prepared,
        status: &str,
        [diverged_at_s, nonphysical_at_s]: [Option<f64>; 2],
        wall: f64,
        (backend, precision): (&str, Precision),
    ) {
        self.c_id.push(case.id.clone());
        self.c_design.push(case.design.to_string());
        self.c_variant.push(case.variant.to_string());
        self.c_ws.push(case.wind_speed_mps);
        self.c_ti.push(case.turbulence_intensity);
        self.c_seed.push(case.seed as i64);
        self.c_fault.push(case.fault.to_string());
        self.c_bin_p.push(case.wind_bin_probability);
        self.c_bin_w.push(case.wind_bin_width_mps);
        self.c_ti_p.push(case.turbulence_probability);
        self.c_duration.push(prep.study.base.study.duration_s);
        self.c_status.push(status.to_string());
        self.c_div.push(diverged_at_s);
        self.c_nonphysical.push(nonphysical_at_s);
        self.c_backend.push(backend.into());
        self.c_precision.push(precision.name().into());
        self.c_wall.push(wall);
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
                    self.ts_s[2].push(&ch.unit);
                    self.ts_v[0].push(t);
                    self.ts_v[1].push(*val);
                }
            }
            self.add_spectra(prep, v, case, r);
            self.add_vibration(prep, v, case, r);
        }
    }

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

    pub(super) fn add_spectra(
        &mut self,
        prep: &Prepared,
        v: &VariantModel,
        case: &Case,
        r: &LaneResult,
    ) {
        let orders = v.model.ripple.of_design(&case.design);
        let spectra = post::channel_spectra(
            &v.model,
            &prep.study.base.series.spectra,
            orders,
            crate::model::campbell::MESH_HARMONICS,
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
}

/// The run's series sampling for Welch's method.
fn welch_sampling(prep: &Prepared) -> WelchSampling {
    WelchSampling::of(
        prep.plan.series_every,
        prep.study.base.study.time_step_s,
        prep.study.base.series.spectrum_segment_s,
    )
}
