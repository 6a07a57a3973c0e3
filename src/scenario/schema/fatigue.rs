//! The fatigue assessment's schema: design life and rainflow settings, shaft S-N data, the
//! gears' ISO 6336 factors and overrides, and the bearings' positions, types and ratings.

use super::defaults::one;
use serde::Deserialize;
use std::collections::BTreeMap;

/// What the fatigue assessment needs beyond the model: design life, rainflow settings, the
/// gears' ISO 6336 factors and the bearings' positions and ratings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FatigueSection {
    pub design_life_years: f64,
    /// Share of the design life the turbine produces power in the cases' conditions.
    pub availability: f64,
    /// f_eq of the short-term DEL: N_eq = record length x f_eq.
    pub equivalent_frequency_hz: f64,
    /// Rate of the block means the shaft rainflow counts (every lane, streamed chunk by chunk);
    /// none (the default) counts every step of the kernel. A lower rate averages over blocks and
    /// so removes the mesh and ripple content above it from the DEL.
    pub rainflow_sample_rate_hz: Option<f64>,
    pub residue: ResidueName,
    /// The S-N curve beyond the knee: the ISO reference line (sloped, no endurance limit) or an
    /// endurance limit (no damage below the knee's stress).
    pub sn_beyond_knee: BeyondKnee,
    pub shafts: Vec<ShaftFatigue>,
    /// ISO 6336 factors of every gear, unless `gears.NAME` overrides them.
    pub gear: GearFactors,
    pub gears: BTreeMap<String, GearOverride>,
    pub bearings: Vec<BearingSpec>,
}

impl Default for FatigueSection {
    fn default() -> Self {
        FatigueSection {
            design_life_years: 20.0,
            availability: 1.0,
            equivalent_frequency_hz: 1.0,
            rainflow_sample_rate_hz: None,
            residue: ResidueName::Half,
            sn_beyond_knee: BeyondKnee::IsoReference,
            shafts: vec![
                ShaftFatigue {
                    channel: "lss_torque_nm".into(),
                    wohler_exponent: 4.0,
                },
                ShaftFatigue {
                    channel: "hss_torque_nm".into(),
                    wohler_exponent: 4.0,
                },
            ],
            gear: GearFactors::default(),
            gears: BTreeMap::new(),
            bearings: default_bearings(),
        }
    }
}

/// The design load spectrum beyond production (IEC 61400-1's fatigue load cases): production is
/// the `none` cases weighted by their wind bins over `fatigue.design_life_years` at
/// `fatigue.availability`; each event class counts a fault's cases by occurrences or hours.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LifetimeSection {
    /// The design load case label of production (`"1.2"`), for the tables and the verdict.
    pub production_dlc: Option<String>,
    pub events: BTreeMap<String, EventClassSpec>,
}

/// The class name of normal production in the lifetime's class tables: no event class may take it.
pub const PRODUCTION_CLASS: &str = "production";

/// One event class as the study declares it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventClassSpec {
    /// The fault of `matrix.faults` whose cases represent the class.
    pub fault: String,
    #[serde(default)]
    pub count_per_year: Option<f64>,
    #[serde(default)]
    pub count_per_life: Option<f64>,
    /// Hours a year in the class's condition (idling, parked): weighted by time, not occurrence.
    #[serde(default)]
    pub hours_per_year: Option<f64>,
    /// How the class's occurrences spread over the wind speeds of its cases.
    #[serde(default)]
    pub wind: EventWind,
    /// Only the fault's cases at these wind speeds represent the class; none: every one.
    #[serde(default)]
    pub wind_speeds_mps: Option<Vec<f64>>,
    /// The design load case label (`"3.1"`).
    #[serde(default)]
    pub dlc: Option<String>,
}

/// The wind an event class happens in.
#[derive(Debug, Clone, Copy, Default, Deserialize, serde::Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum EventWind {
    /// Equally often at every wind speed of its cases.
    #[default]
    Uniform,
    /// As often as the site's wind is in each bin of its cases (the bins' probabilities).
    Site,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ResidueName {
    Half,
    Full,
    Repeat,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BeyondKnee {
    IsoReference,
    EnduranceLimit,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftFatigue {
    /// A torque channel, rainflow-counted per case.
    pub channel: String,
    /// Wöhler exponent m of the DEL.
    pub wohler_exponent: f64,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum GearMaterial {
    /// Case-hardened (carburised) steel, Eh / IF.
    CaseHardened,
    /// Through-hardened steel, V.
    ThroughHardened,
    /// Nitrided steel, NT / NV.
    Nitrided,
}

/// ISO 6336-2/-3 factors of a gear; K_A = K_v = 1 because the dynamics are simulated.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GearFactors {
    pub material: GearMaterial,
    pub sigma_flim_mpa: f64,
    pub sigma_hlim_mpa: f64,
    pub form_factor_y_f: f64,
    pub stress_correction_y_s: f64,
    pub rim_y_b: f64,
    pub deep_tooth_y_dt: f64,
    pub k_f_beta: f64,
    pub k_f_alpha: f64,
    pub k_h_beta: f64,
    pub k_h_alpha: f64,
    pub elasticity_z_e: f64,
    pub contact_ratio_z_epsilon: f64,
    pub single_contact_z_b: f64,
    /// Z_H; without it, computed from the pressure and helix angles without profile shift.
    pub zone_factor_z_h: Option<f64>,
    /// Z_L Z_v Z_R Z_W Z_X together.
    pub flank_life_factors: f64,
    /// Y_ST, the stress correction of the reference test gear.
    pub y_st: f64,
    /// Y_deltarelT Y_RrelT Y_X together.
    pub root_life_factors: f64,
}

impl Default for GearFactors {
    fn default() -> Self {
        GearFactors {
            material: GearMaterial::CaseHardened,
            sigma_flim_mpa: 500.0,
            sigma_hlim_mpa: 1500.0,
            form_factor_y_f: 2.4,
            stress_correction_y_s: 1.8,
            rim_y_b: 1.0,
            deep_tooth_y_dt: 1.0,
            k_f_beta: 1.15,
            k_f_alpha: 1.0,
            k_h_beta: 1.15,
            k_h_alpha: 1.0,
            elasticity_z_e: 189.8,
            contact_ratio_z_epsilon: 0.9,
            single_contact_z_b: 1.0,
            zone_factor_z_h: None,
            flank_life_factors: 1.0,
            y_st: 2.0,
            root_life_factors: 1.0,
        }
    }
}

/// Per-gear changes to `fatigue.gear`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearOverride {
    pub material: Option<GearMaterial>,
    pub sigma_flim_mpa: Option<f64>,
    pub sigma_hlim_mpa: Option<f64>,
    pub form_factor_y_f: Option<f64>,
    pub stress_correction_y_s: Option<f64>,
    pub rim_y_b: Option<f64>,
    pub deep_tooth_y_dt: Option<f64>,
    pub k_f_beta: Option<f64>,
    pub k_f_alpha: Option<f64>,
    pub k_h_beta: Option<f64>,
    pub k_h_alpha: Option<f64>,
    pub elasticity_z_e: Option<f64>,
    pub contact_ratio_z_epsilon: Option<f64>,
    pub single_contact_z_b: Option<f64>,
    pub zone_factor_z_h: Option<f64>,
    pub flank_life_factors: Option<f64>,
    pub y_st: Option<f64>,
    pub root_life_factors: Option<f64>,
}

impl GearFactors {
    pub fn with(&self, o: &GearOverride) -> GearFactors {
        GearFactors {
            material: o.material.unwrap_or(self.material),
            sigma_flim_mpa: o.sigma_flim_mpa.unwrap_or(self.sigma_flim_mpa),
            sigma_hlim_mpa: o.sigma_hlim_mpa.unwrap_or(self.sigma_hlim_mpa),
            form_factor_y_f: o.form_factor_y_f.unwrap_or(self.form_factor_y_f),
            stress_correction_y_s: o
                .stress_correction_y_s
                .unwrap_or(self.stress_correction_y_s),
            rim_y_b: o.rim_y_b.unwrap_or(self.rim_y_b),
            deep_tooth_y_dt: o.deep_tooth_y_dt.unwrap_or(self.deep_tooth_y_dt),
            k_f_beta: o.k_f_beta.unwrap_or(self.k_f_beta),
            k_f_alpha: o.k_f_alpha.unwrap_or(self.k_f_alpha),
            k_h_beta: o.k_h_beta.unwrap_or(self.k_h_beta),
            k_h_alpha: o.k_h_alpha.unwrap_or(self.k_h_alpha),
            elasticity_z_e: o.elasticity_z_e.unwrap_or(self.elasticity_z_e),
            contact_ratio_z_epsilon: o
                .contact_ratio_z_epsilon
                .unwrap_or(self.contact_ratio_z_epsilon),
            single_contact_z_b: o.single_contact_z_b.unwrap_or(self.single_contact_z_b),
            zone_factor_z_h: o.zone_factor_z_h.or(self.zone_factor_z_h),
            flank_life_factors: o.flank_life_factors.unwrap_or(self.flank_life_factors),
            y_st: o.y_st.unwrap_or(self.y_st),
            root_life_factors: o.root_life_factors.unwrap_or(self.root_life_factors),
        }
    }
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BearingType {
    Ball,
    Roller,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MeshGear {
    Pinion,
    Wheel,
    /// A bending-torsional planetary stage's carrier, on its carrier bearings.
    Carrier,
    /// Planet 1 of a bending-torsional planetary stage, on its pin (the planets share their load
    /// alike in this model, so planet 1 stands for each).
    Planet,
}

/// A bearing of a parallel stage's shaft, loaded by that stage's mesh through the shaft's static
/// reactions, or a main-shaft bearing of `rotor_support` (stage "rotor_support"), loaded by the
/// rotor's weight, thrust and moments through its own springs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSpec {
    pub name: String,
    /// The parallel stage whose gear the shaft carries, or "rotor_support".
    pub stage: String,
    /// Parallel stages only.
    #[serde(default)]
    pub gear: Option<MeshGear>,
    /// Parallel stages only: axial position along the shaft from the gear's centre plane, m
    /// (either sign; a shaft needs bearings on both sides).
    #[serde(default)]
    pub position_m: Option<f64>,
    #[serde(rename = "type")]
    pub kind: BearingType,
    /// Basic dynamic load rating C, N.
    pub dynamic_rating_n: f64,
    /// Whether it takes the helix's axial force (shared equally with the shaft's other axial
    /// bearings).
    #[serde(default)]
    pub axial: bool,
    /// P = F_r when F_a / F_r <= e, else X F_r + Y F_a.
    #[serde(default)]
    pub e: f64,
    #[serde(default = "one")]
    pub x: f64,
    #[serde(default)]
    pub y: f64,
}

/// The NREL 5 MW reference gearbox's HSS and IMS bearings (reference/drivetrain_data.md 2.3:
/// names, types, C; positions and the tapered bearings' e, X, Y are this project's estimates).
pub fn default_bearings() -> Vec<BearingSpec> {
    let b = |name: &str, gear, position_m, kind, c_kn: f64, axial, e, x, y| BearingSpec {
        name: name.into(),
        stage: "hss".into(),
        gear: Some(gear),
        position_m: Some(position_m),
        kind,
        dynamic_rating_n: c_kn * 1e3,
        axial,
        e,
        x,
        y,
    };
    use BearingType::Roller;
    use MeshGear::{Pinion, Wheel};
    vec![
        b("hs_a", Pinion, -0.35, Roller, 1460.0, false, 0.0, 1.0, 0.0),
        b("hs_b", Pinion, 0.30, Roller, 1644.0, true, 0.43, 0.4, 1.4),
        b("hs_c", Pinion, 0.45, Roller, 1644.0, true, 0.43, 0.4, 1.4),
        b("ims_a", Wheel, -0.45, Roller, 1420.0, false, 0.0, 1.0, 0.0),
        b("ims_b", Wheel, 0.40, Roller, 1467.0, true, 0.40, 0.4, 1.5),
        b("ims_c", Wheel, 0.60, Roller, 1467.0, true, 0.40, 0.4, 1.5),
    ]
}
