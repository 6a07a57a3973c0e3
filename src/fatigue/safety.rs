//! ISO 6336 safety factors of the gears at a wind bin: S_F = sigma_FG / sigma_F for the root and
//! S_H = sigma_HG / sigma_H for the flank, each at the gear's equivalent torque of the bin's
//! record and the life factor of the tooth cycles a whole design life at that bin would give.
//!
//! A case's damage row gives its gear's T_eq over its tooth cycles n (the torque exponent of the
//! curve's finite-life line, so that Miner's damage of the spectrum equals that of n cycles at
//! T_eq on that line). With N_L = n T_life A / T_record, the permissible stresses are
//! sigma_FG = sigma_Flim Y_ST Y_NT(N_L) Y_relT and sigma_HG = sigma_Hlim Z_NT(N_L) Z_LvRWX, and the
//! stresses sigma_F, sigma_H those of ISO 6336-3 and -2 at the mesh force T_eq / r_b
//! (reference/fatigue_methods.md 2.1 to 2.4). Per bin the smallest factor over the seeds is
//! kept (the least favourable realisation, and a result independent of the order the cases come
//! in); the bin where the root's factor is smallest, the most loaded one (at and above rated wind
//! in a variable-speed turbine, where the torque is at its rated value), is reported.

use super::assess::DamageRow;
use super::iso6336::{self, PairGeometry};
use super::ldd::LifeFactorCurve;
use super::mode::FailureMode;
use super::weighting::CaseWeight;
use crate::model::Assembled;
use crate::scenario::{FatigueSection, GearFactors};
use std::collections::BTreeMap;

/// What a gear's safety factors need: its first mesh's geometry, its base radius, its factors
/// and its life curves (root, flank).
struct RatedGear {
    geometry: PairGeometry,
    base_radius_m: f64,
    factors: GearFactors,
    curves: (LifeFactorCurve, LifeFactorCurve),
}

impl RatedGear {
    /// (S_F, S_H) at equivalent torques (root, flank), N m, over `n_l` tooth cycles.
    fn safety(&self, t_root: f64, t_flank: f64, n_l: f64) -> (f64, f64) {
        let k = &self.factors;
        let (pitting, root) = self.curves;
        let sigma_f = iso6336::root_stress_mpa(t_root / self.base_radius_m, &self.geometry, k);
        let sigma_h = iso6336::contact_stress_mpa(t_flank / self.base_radius_m, &self.geometry, k);
        let sigma_fg = k.sigma_flim_mpa * k.y_st * root.factor(n_l) * k.root_life_factors;
        let sigma_hg = k.sigma_hlim_mpa * pitting.factor(n_l) * k.flank_life_factors;
        (sigma_fg / sigma_f, sigma_hg / sigma_h)
    }
}

/// One gear's safety factors at its most loaded wind bin, per design and variant.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GearSafety {
    pub variant: String,
    pub design: String,
    pub gear: String,
    pub wind_speed_mps: f64,
    pub turbulence_intensity: Option<f64>,
    /// Tooth root, ISO 6336-3.
    pub s_f: f64,
    /// Flank (pitting), ISO 6336-2.
    pub s_h: f64,
}

/// The gears' safety factors of a run, gathered case by case.
pub struct SafetyFactors {
    /// (variant, gear) -> its rating data.
    gears: BTreeMap<(String, String), RatedGear>,
    /// Design-life seconds of production per second of record.
    time_factor: f64,
    /// (variant, design, gear, wind bits, intensity bits) -> the smallest (S_F, S_H) over seeds.
    least: BTreeMap<(String, String, String, u64, Option<u64>), (f64, f64)>,
}

impl SafetyFactors {
    /// For each variant's model and fatigue settings.
    pub fn new<'a>(
        variants: impl IntoIterator<Item = (&'a str, &'a Assembled, &'a FatigueSection)>,
        time_factor: f64,
    ) -> Self {
        let mut gears = BTreeMap::new();
        for (variant, model, fatigue) in variants {
            for g in &model.gearings {
                let geometry = PairGeometry::of(g);
                for gear in &g.gears {
                    let factors = match fatigue.gears.get(&gear.name) {
                        Some(o) => fatigue.gear.with(o),
                        None => fatigue.gear.clone(),
                    };
                    let curves = iso6336::life_curves(factors.material, fatigue.sn_beyond_knee);
                    // A gear in several meshes (a sun and its planets) is rated on the first,
                    // as its damage rows are over all of them alike.
                    gears
                        .entry((variant.to_string(), gear.name.clone()))
                        .or_insert(RatedGear {
                            geometry,
                            base_radius_m: gear.base_radius_m,
                            factors,
                            curves,
                        });
                }
            }
        }
        SafetyFactors {
            gears,
            time_factor,
            least: BTreeMap::new(),
        }
    }

    /// One production case's damage rows.
    pub fn add(&mut self, case: &CaseWeight, rows: &[DamageRow]) {
        if case.fault != "none" {
            return;
        }
        let flank: BTreeMap<&str, f64> = rows
            .iter()
            .filter(|r| r.mode == FailureMode::GearFlank)
            .map(|r| (r.component.as_str(), r.equivalent_load))
            .collect();
        for r in rows.iter().filter(|r| r.mode == FailureMode::GearRoot) {
            let Some(g) = self.gears.get(&(case.variant.clone(), r.component.clone())) else {
                continue;
            };
            let Some(&t_flank) = flank.get(r.component.as_str()) else {
                continue;
            };
            if !(r.equivalent_load > 0.0 && t_flank > 0.0 && r.cycles > 0.0) {
                continue;
            }
            let s = g.safety(r.equivalent_load, t_flank, r.cycles * self.time_factor);
            let key = (
                case.variant.clone(),
                case.design.clone(),
                r.component.clone(),
                case.wind_speed_mps.to_bits(),
                case.turbulence_intensity.map(f64::to_bits),
            );
            let e = self.least.entry(key).or_insert(s);
            *e = (e.0.min(s.0), e.1.min(s.1));
        }
    }

    /// Per variant, design and gear: the factors at the bin where S_F is smallest.
    pub fn rows(&self) -> Vec<GearSafety> {
        let mut best: BTreeMap<(&str, &str, &str), GearSafety> = BTreeMap::new();
        for ((variant, design, gear, ws, ti), &(s_f, s_h)) in &self.least {
            let row = GearSafety {
                variant: variant.clone(),
                design: design.clone(),
                gear: gear.clone(),
                wind_speed_mps: f64::from_bits(*ws),
                turbulence_intensity: ti.map(f64::from_bits),
                s_f,
                s_h,
            };
            let e = best.entry((variant, design, gear)).or_insert(row.clone());
            if s_f < e.s_f {
                *e = row;
            }
        }
        best.into_values().collect()
    }
}
