//! One case's fatigue: every rated gear (ISO 6336 root and flank, stresses recomputed per LDD
//! bin), every bearing (ISO 281 over its load-revolution distribution) and every rainflow shaft
//! channel (DEL), each as Miner damage over the case's record where an S-N curve exists.

use super::iso281;
use super::iso6336::{self, PairGeometry};
use super::ldd::LifeFactorCurve;
use super::mode::FailureMode;
use crate::model::Assembled;
use crate::reduce::rainflow::Residue;
use crate::reduce::LaneResult;
use crate::scenario::{BearingSpec, FatigueSection, ResidueName};

/// One row of damage.parquet.
#[derive(Debug, Clone, PartialEq)]
pub struct DamageRow {
    pub component: String,
    /// The failure mode rated.
    pub mode: FailureMode,
    /// The exponent of the equivalent load: the torque exponent of the S-N curve's finite-life
    /// line for gears (ISO 6336-6 Table A.1), 3 or 10/3 for bearings, the Wöhler exponent m for
    /// shafts.
    pub exponent: f64,
    /// Gears: equivalent torque T_eq = (sum n T^p / sum n)^(1/p) over tooth cycles; bearings:
    /// equivalent dynamic load P_eq over revolutions; shafts: the short-term DEL.
    pub equivalent_load: f64,
    pub unit: String,
    /// Tooth cycles (gears), revolutions (bearings), rainflow cycles (shafts).
    pub cycles: f64,
    /// Miner's damage over the record; none for shafts, which have no S-N curve here.
    pub damage: Option<f64>,
    /// N_eq of the DEL (record length x f_eq), shafts only.
    pub equivalent_cycles: Option<f64>,
    /// The part of `damage` from load bins whose cycles to failure lie beyond the S-N curve's
    /// validated end ([`LifeFactorCurve::VALIDATED_TO_CYCLES`]); gears only (ISO 281's life line
    /// has no end), none for shafts.
    pub damage_beyond_curve: Option<f64>,
}

/// What a study's bearing rows rest on, in words: the method, and whether the bearings are the
/// shipped reference gearbox's, whose positions and tapered-bearing factors are estimates.
pub fn bearing_rating_basis(bearings: &[BearingSpec]) -> String {
    let shipped = crate::scenario::default_bearings();
    let reference = bearings.len() == shipped.len()
        && bearings
            .iter()
            .zip(&shipped)
            .all(|(a, b)| a.name == b.name && a.position_m == b.position_m);
    format!(
        "ISO 281 basic rating life L10 = (C/P)^p per LDD bin, Miner over the bins; no a_ISO life modification; each bearing's load is its share of the static reactions of its shaft; {}",
        if reference {
            "the bearings are the NREL 5 MW reference gearbox's (C from Nejad et al. 2016), their positions along the shafts and the tapered bearings' e, X, Y are estimates"
        } else {
            "bearing positions, ratings and e, X, Y as the study's fatigue.bearings gives them"
        }
    )
}

pub fn residue(r: ResidueName) -> Residue {
    match r {
        ResidueName::Half => Residue::Half,
        ResidueName::Full => Residue::Full,
        ResidueName::Repeat => Residue::Repeat,
    }
}

/// (value, revolutions) per bin of LDD `index`. Inner bins stand for their centre; the underflow
/// and overflow bins, whose values are unbounded, for the case's minimum and maximum of the
/// channel (the most extreme value that bin can hold, so the estimate errs on the safe side).
pub fn ldd_bins(model: &Assembled, r: &LaneResult, index: usize) -> Vec<(f64, f64)> {
    let p = &model.program;
    let offset: usize = p.ldds[..index].iter().map(|l| l.n_bins as usize + 2).sum();
    let l = &p.ldds[index];
    let n = l.n_bins as usize;
    let stats = &r.stats[l.channel as usize];
    (0..n + 2)
        .map(|k| {
            let value = match k {
                0 => stats.min.min(l.lo),
                k if k == n + 1 => stats.max.max(l.lo + n as f64 * l.width),
                k => l.lo + (k as f64 - 0.5) * l.width,
            };
            (value, r.ldd_revolutions[offset + k])
        })
        .filter(|(_, revs)| *revs > 0.0)
        .collect()
}

/// Accumulates one gear's bins over its meshes.
#[derive(Default)]
struct GearSum {
    cycles: f64,
    damage: [f64; 2],
    /// The part of `damage` beyond the curve's validated end, per mode.
    beyond: [f64; 2],
    /// sum n T^p for the equivalent torque, per mode.
    weighted: [f64; 2],
    exponent: [f64; 2],
}

/// The damage rows of one solved case. `record_s` is the statistics window the LDDs and the
/// rainflow counts cover.
pub fn case_damage(
    model: &Assembled,
    fatigue: &FatigueSection,
    rainflow: &[(usize, f64)],
    r: &LaneResult,
    record_s: f64,
) -> Vec<DamageRow> {
    let mut rows = vec![];
    // Gears, in the order the model lists them, each summed over its meshes.
    let mut order: Vec<String> = vec![];
    let mut sums: Vec<GearSum> = vec![];
    for g in &model.gearings {
        let geometry = PairGeometry::of(g);
        let bins = ldd_bins(model, r, g.ldd);
        for gear in &g.gears {
            let factors = match fatigue.gears.get(&gear.name) {
                Some(o) => fatigue.gear.with(o),
                None => fatigue.gear.clone(),
            };
            let (pitting, root) = iso6336::life_curves(factors.material, fatigue.sn_beyond_knee);
            let exponent = [root.stress_exponent(), pitting.stress_exponent() / 2.0];
            let at = match order.iter().position(|n| *n == gear.name) {
                Some(i) => i,
                None => {
                    order.push(gear.name.clone());
                    sums.push(GearSum {
                        exponent,
                        ..Default::default()
                    });
                    order.len() - 1
                }
            };
            let s = &mut sums[at];
            for &(force, revs) in &bins {
                // One contact of this mesh per revolution of the gear relative to its carrier.
                let n = revs * gear.revolutions_per_ldd_revolution;
                let torque = force.abs() * gear.base_radius_m;
                let ratio_root = iso6336::root_stress_mpa(force, &geometry, &factors)
                    / (factors.sigma_flim_mpa * factors.y_st * factors.root_life_factors);
                let ratio_flank = iso6336::contact_stress_mpa(force, &geometry, &factors)
                    / (factors.sigma_hlim_mpa * factors.flank_life_factors);
                s.cycles += n;
                let to_failure = [
                    root.cycles_to_failure(ratio_root),
                    pitting.cycles_to_failure(ratio_flank),
                ];
                for (m, nf) in to_failure.into_iter().enumerate() {
                    s.damage[m] += n / nf;
                    if nf > LifeFactorCurve::VALIDATED_TO_CYCLES {
                        s.beyond[m] += n / nf;
                    }
                }
                for m in 0..2 {
                    s.weighted[m] += n * torque.powf(s.exponent[m]);
                }
            }
        }
    }
    for (name, s) in order.iter().zip(&sums) {
        for (m, mode) in [FailureMode::GearRoot, FailureMode::GearFlank]
            .into_iter()
            .enumerate()
        {
            rows.push(DamageRow {
                component: name.clone(),
                mode,
                exponent: s.exponent[m],
                equivalent_load: if s.cycles > 0.0 {
                    (s.weighted[m] / s.cycles).powf(1.0 / s.exponent[m])
                } else {
                    0.0
                },
                unit: "N m".into(),
                cycles: s.cycles,
                damage: Some(s.damage[m]),
                equivalent_cycles: None,
                damage_beyond_curve: Some(s.beyond[m]),
            });
        }
    }
    for b in &model.bearings {
        let bins = ldd_bins(model, r, b.ldd);
        rows.push(DamageRow {
            component: b.name.clone(),
            mode: FailureMode::Bearing,
            exponent: b.life_exponent,
            equivalent_load: iso281::equivalent_load(&bins, b.life_exponent),
            unit: "N".into(),
            cycles: bins.iter().map(|(_, n)| n).sum(),
            damage: Some(iso281::miner_damage(
                &bins,
                b.dynamic_rating_n,
                b.life_exponent,
            )),
            equivalent_cycles: None,
            damage_beyond_curve: None,
        });
    }
    let n_eq = record_s * fatigue.equivalent_frequency_hz;
    for ((channel, m), counter) in rainflow.iter().zip(&r.rainflow) {
        let sum = counter.clone().finish(residue(fatigue.residue));
        let name = &model.channels[*channel].name;
        rows.push(DamageRow {
            component: name.strip_suffix("_torque_nm").unwrap_or(name).to_string(),
            mode: FailureMode::ShaftDel,
            exponent: *m,
            equivalent_load: if n_eq > 0.0 {
                sum.equivalent_load(n_eq)
            } else {
                0.0
            },
            unit: model.channels[*channel].unit.clone(),
            cycles: sum.cycles(),
            damage: None,
            equivalent_cycles: Some(n_eq),
            damage_beyond_curve: None,
        });
    }
    rows
}
