//! The fatigue section's checks: design life, rainflow settings, S-N data, gear factors and
//! bearing positions and ratings.

// `!(x < y)` is deliberate throughout: it also refuses NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::Checker;
use crate::error::Result;
use crate::scenario::{GearFactors, Stage, Study};

pub(super) fn validate_fatigue(c: &Checker, s: &Study) -> Result<()> {
    let f = &s.fatigue;
    c.positive("fatigue.design_life_years", f.design_life_years)?;
    if !(f.availability > 0.0 && f.availability <= 1.0) {
        return Err(c.fail(
            "fatigue.availability",
            format!("{} is not a share of the design life", f.availability),
            "a value in (0, 1]",
        ));
    }
    c.positive("fatigue.equivalent_frequency_hz", f.equivalent_frequency_hz)?;
    if let Some(rate) = f.rainflow_sample_rate_hz {
        c.positive("fatigue.rainflow_sample_rate_hz", rate)?;
        let dt = s.study.time_step_s;
        if rate * dt > 1.0 + 1e-9 {
            return Err(c.fail(
                "fatigue.rainflow_sample_rate_hz",
                format!("{rate} Hz is faster than the time step ({} Hz)", 1.0 / dt),
                format!(
                    "at most {} Hz, or leave it out to count every step",
                    1.0 / dt
                ),
            ));
        }
    }
    for (i, sh) in f.shafts.iter().enumerate() {
        c.positive(
            &format!("fatigue.shafts[{i}].wohler_exponent"),
            sh.wohler_exponent,
        )?;
    }
    let gear_checks = |key: &str, g: &GearFactors| -> Result<()> {
        for (name, v) in [
            ("sigma_flim_mpa", g.sigma_flim_mpa),
            ("sigma_hlim_mpa", g.sigma_hlim_mpa),
            ("form_factor_y_f", g.form_factor_y_f),
            ("stress_correction_y_s", g.stress_correction_y_s),
            ("rim_y_b", g.rim_y_b),
            ("deep_tooth_y_dt", g.deep_tooth_y_dt),
            ("k_f_beta", g.k_f_beta),
            ("k_f_alpha", g.k_f_alpha),
            ("k_h_beta", g.k_h_beta),
            ("k_h_alpha", g.k_h_alpha),
            ("elasticity_z_e", g.elasticity_z_e),
            ("contact_ratio_z_epsilon", g.contact_ratio_z_epsilon),
            ("single_contact_z_b", g.single_contact_z_b),
            ("zone_factor_z_h", g.zone_factor_z_h.unwrap_or(1.0)),
            ("flank_life_factors", g.flank_life_factors),
            ("y_st", g.y_st),
            ("root_life_factors", g.root_life_factors),
        ] {
            c.positive(&format!("{key}.{name}"), v)?;
        }
        Ok(())
    };
    gear_checks("fatigue.gear", &f.gear)?;
    for (name, o) in &f.gears {
        gear_checks(&format!("fatigue.gears.{name}"), &f.gear.with(o))?;
    }
    for (i, b) in f.bearings.iter().enumerate() {
        let k = |field: &str| format!("fatigue.bearings[{i}].{field}");
        let parallel = s
            .drivetrain
            .stages
            .iter()
            .any(|st| matches!(st, Stage::Parallel { name, .. } if *name == b.stage));
        if !parallel {
            let names: Vec<&str> = s
                .drivetrain
                .stages
                .iter()
                .filter(|st| matches!(st, Stage::Parallel { .. }))
                .map(|st| st.name())
                .collect();
            return Err(c.fail(
                &k("stage"),
                format!("no parallel stage `{}`", b.stage),
                format!("the name of a parallel stage: {}", names.join(", ")),
            ));
        }
        c.positive(&k("dynamic_rating_n"), b.dynamic_rating_n)?;
        if !(b.position_m.is_finite() && b.position_m != 0.0) {
            return Err(c.fail(
                &k("position_m"),
                format!("{} is not beside the gear", b.position_m),
                "a distance from the gear's centre plane, negative on one side, positive on the other",
            ));
        }
        for (field, v) in [("e", b.e), ("x", b.x), ("y", b.y)] {
            c.non_negative(&k(field), v)?;
        }
        if f.bearings[..i].iter().any(|o| o.name == b.name) {
            return Err(c.fail(
                &k("name"),
                format!("`{}` is named twice", b.name),
                "a name per bearing",
            ));
        }
        let side = |sign: f64| {
            f.bearings
                .iter()
                .any(|o| o.stage == b.stage && o.gear == b.gear && o.position_m.signum() == sign)
        };
        if !(side(-1.0) && side(1.0)) {
            return Err(c.fail(
                &k("position_m"),
                format!("the {:?} shaft of stage `{}` has bearings on one side of its gear only", b.gear, b.stage),
                "bearings at negative and at positive positions, so that the shaft's reactions are defined",
            ));
        }
    }
    Ok(())
}
