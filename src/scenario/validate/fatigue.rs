//! The fatigue section's checks: design life, rainflow settings, S-N data, gear factors and
//! bearing positions and ratings.

// `!(x < y)` is deliberate throughout: it also refuses NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::Checker;
use crate::error::Result;
use crate::scenario::{BearingSpec, FatigueSection, GearFactors, MeshGear, Stage, Study};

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
        c.positive(&k("dynamic_rating_n"), b.dynamic_rating_n)?;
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
        if b.stage == "rotor_support" {
            main_bearing(s, c, b, &k)?;
        } else {
            gearbox_bearing(s, c, f, b, &k)?;
        }
    }
    Ok(())
}

/// A main-shaft bearing names one of `rotor_support.bearings` and nothing of a gear.
fn main_bearing(s: &Study, c: &Checker, b: &BearingSpec, k: &dyn Fn(&str) -> String) -> Result<()> {
    let names: Vec<&str> = s
        .rotor_support
        .iter()
        .flat_map(|r| r.bearings.iter().map(|b| b.name.as_str()))
        .collect();
    if !names.contains(&b.name.as_str()) {
        return Err(c.fail(
            &k("name"),
            format!("no bearing `{}` in rotor_support.bearings", b.name),
            if names.is_empty() {
                "a [rotor_support] section whose bearings name it".to_string()
            } else {
                format!("one of {}", names.join(", "))
            },
        ));
    }
    for (field, given) in [
        ("gear", b.gear.is_some()),
        ("position_m", b.position_m.is_some()),
    ] {
        if given {
            return Err(c.fail(
                &k(field),
                "a main-shaft bearing has no gear: its position is rotor_support's".to_string(),
                "leave it out for stage \"rotor_support\"",
            ));
        }
    }
    Ok(())
}

/// A gearbox bearing sits on a parallel stage's pinion or wheel shaft, with bearings on both
/// sides of the gear.
fn gearbox_bearing(
    s: &Study,
    c: &Checker,
    f: &FatigueSection,
    b: &BearingSpec,
    k: &dyn Fn(&str) -> String,
) -> Result<()> {
    if let Some(MeshGear::Carrier | MeshGear::Planet) = b.gear {
        let planetary = s
            .drivetrain
            .stages
            .iter()
            .any(|st| matches!(st, Stage::Planetary { name, .. } if *name == b.stage));
        if !planetary {
            return Err(c.fail(
                &k("stage"),
                format!(
                    "no planetary stage `{}` for a carrier or planet bearing",
                    b.stage
                ),
                "the name of a bending-torsional planetary stage",
            ));
        }
        if b.position_m.is_some() {
            return Err(c.fail(
                &k("position_m"),
                "a carrier or planet bearing has no position: its loads are its own support springs'",
                "leave it out for `gear = \"carrier\"` or `\"planet\"`",
            ));
        }
        return Ok(());
    }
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
            .chain(s.rotor_support.iter().map(|_| "rotor_support"))
            .collect();
        return Err(c.fail(
            &k("stage"),
            format!("no parallel stage `{}`", b.stage),
            format!(
                "the name of a parallel stage or \"rotor_support\": {}",
                names.join(", ")
            ),
        ));
    }
    let Some(gear) = b.gear else {
        return Err(c.fail(
            &k("gear"),
            "a gearbox bearing needs its shaft".to_string(),
            "`pinion` or `wheel`",
        ));
    };
    let position = b.position_m.unwrap_or(f64::NAN);
    if !(position.is_finite() && position != 0.0) {
        return Err(c.fail(
            &k("position_m"),
            format!("{} is not beside the gear", position),
            "a distance from the gear's centre plane, negative on one side, positive on the other",
        ));
    }
    let side = |sign: f64| {
        f.bearings.iter().any(|o| {
            o.stage == b.stage
                && o.gear == Some(gear)
                && o.position_m.is_some_and(|x| x.signum() == sign)
        })
    };
    if !(side(-1.0) && side(1.0)) {
        return Err(c.fail(
            &k("position_m"),
            format!("the {:?} shaft of stage `{}` has bearings on one side of its gear only", gear, b.stage),
            "bearings at negative and at positive positions, so that the shaft's reactions are defined",
        ));
    }
    Ok(())
}
