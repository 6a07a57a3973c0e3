//! Values that belong to one published turbine, the NREL 5 MW, and apply to a study only where
//! it names that turbine (`turbine.reference = "nrel5mw"`). A study of another drivetrain that
//! leaves one of them out is refused with the key, instead of running on the 5 MW's controller,
//! bearings or speed loop without a word; `check` lists those a reference study takes.

use super::schema::{RippleScaling, Study, WindModel};
use crate::error::InputError;

/// Where the NREL 5 MW's controller values come from.
const DISCON: &str =
    "NREL 5 MW baseline controller, DISCON.F90 (reference/excitation_models.md 2.4(a))";

/// The controller keys, all DISCON's constants or derived from them.
const CONTROLLER_KEYS: &[&str] = &[
    "sample_period_s",
    "speed_filter_corner_radps",
    "cut_in_speed_radps",
    "region2_start_radps",
    "rated_speed_radps",
    "region2_gain_nm_per_radps2",
    "region25_slip_percent",
    "rated_power_w",
    "max_torque_nm",
    "max_torque_rate_nmps",
    "region3_min_pitch_rad",
    "pitch_ref_speed_radps",
    "pitch_kp_s",
    "pitch_ki",
    "pitch_kk_rad",
    "pitch_min_rad",
    "pitch_max_rad",
    "pitch_max_rate_radps",
];

/// A reference value a study leaves in effect: its key and where the value comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceDefault {
    pub key: String,
    pub source: &'static str,
}

/// Whether the study file (its table, overrides and variant merged) gives the key at `path`.
fn given(table: &toml::Table, path: &str) -> bool {
    let parts: Vec<&str> = path.split('.').collect();
    let mut at = table;
    for (i, p) in parts.iter().enumerate() {
        match at.get(*p) {
            None => return false,
            Some(_) if i + 1 == parts.len() => return true,
            Some(toml::Value::Table(t)) => at = t,
            Some(_) => return false,
        }
    }
    true
}

/// Every NREL 5 MW value `study` (read from `table`) would take because it does not give it.
pub fn defaults_in_effect(table: &toml::Table, study: &Study) -> Vec<ReferenceDefault> {
    let mut out = vec![];
    let mut need = |key: String, source: &'static str| {
        if !given(table, &key) {
            out.push(ReferenceDefault { key, source });
        }
    };
    for k in CONTROLLER_KEYS {
        need(format!("controller.{k}"), DISCON);
    }
    need(
        "fatigue.bearings".into(),
        "the NREL 5 MW gearbox's HS-A/B/C and IMS-A/B/C bearings on the stage named `hss` (reference/drivetrain_data.md 2.3)",
    );
    for (name, d) in &study.designs {
        // The reference torque scales torque-proportional ripple; without ripple it is unused.
        if !d.ripple.is_empty() && d.ripple_scaling == RippleScaling::Torque {
            need(
                format!("designs.{name}.reference_torque_nm"),
                "the NREL 5 MW's rated HSS torque, VS_RtPwr / PC_RefSpd = 43,093.55 N m (reference/drivetrain_data.md 1.4)",
            );
        }
    }
    if let WindModel::File {
        generator_speed_channel: Some(_),
        ..
    } = &study.wind.model
    {
        need(
            "wind.model.speed_tracking".into(),
            "a PI placing the speed loop of the NREL 5 MW DT1 drivetrain at 0.5 Hz, damping 0.7 (scenario schema)",
        );
    }
    out
}

/// Refuses a study that names no reference turbine but leaves a reference value out.
pub fn require_given(
    table: &toml::Table,
    study: &Study,
    label: &str,
    text: &str,
) -> Result<Vec<ReferenceDefault>, InputError> {
    let missing = defaults_in_effect(table, study);
    if study.turbine.reference.is_some() || missing.is_empty() {
        return Ok(missing);
    }
    let first = &missing[0];
    let more = if missing.len() > 1 {
        format!(
            " (and {} more: {})",
            missing.len() - 1,
            missing[1..]
                .iter()
                .map(|m| m.key.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    } else {
        String::new()
    };
    Err(InputError::new(
        label,
        format!(
            "`{}` is not given, and a study that names no reference turbine has no default for it: the value there is {}{more}",
            first.key, first.source
        ),
    )
    .key(&first.key)
    .line(super::locate::key_line(text, "turbine"))
    .help(format!(
        "give `{}` for this drivetrain, or set turbine.reference = \"nrel5mw\" to take the NREL 5 MW's values (`drivelanes check` lists them)",
        first.key
    )))
}
