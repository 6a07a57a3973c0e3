//! The fatigue section's checks: design life, rainflow settings, S-N data, gear factors and
//! bearing positions and ratings.

// `!(x < y)` is deliberate throughout: it also refuses NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::checker::{is_label, Checker};
use crate::error::Result;
use crate::scenario::schema::{BearingSpec, FatigueSection, GearFactors, MeshGear, Stage, Study};

/// The design load spectrum's event classes: each names a fault the matrix runs, is counted one
/// way, and picks wind speeds the matrix has.
pub(super) fn validate_lifetime(c: &Checker, s: &Study) -> Result<()> {
    let speeds = s.matrix.wind_speeds();
    let mut faults_counted: Vec<(&str, &str)> = vec![];
    for (name, e) in &s.lifetime.events {
        let key = |k: &str| format!("lifetime.events.{name}.{k}");
        if !is_label(name) || name == crate::scenario::schema::PRODUCTION_CLASS {
            return Err(c.fail(
                &format!("lifetime.events.{name}"),
                format!("`{name}` cannot name an event class"),
                format!(
                    "{} and not `production` (the class of normal production)",
                    super::checker::LABEL_RULE
                ),
            ));
        }
        if e.fault == "none" || !s.matrix.faults.contains(&e.fault) {
            let runs: Vec<&str> = s
                .matrix
                .faults
                .iter()
                .map(String::as_str)
                .filter(|f| *f != "none")
                .collect();
            return Err(c.fail(
                &key("fault"),
                if e.fault == "none" {
                    "`none` is production, weighted by the wind bins, not an event".to_string()
                } else {
                    format!("fault `{}` is not on the matrix's fault axis", e.fault)
                },
                if runs.is_empty() {
                    "a fault of matrix.faults; the matrix runs none: add the fault to matrix.faults"
                        .to_string()
                } else {
                    format!("a fault of matrix.faults: {}", runs.join(", "))
                },
            ));
        }
        if let Some((other, _)) = faults_counted.iter().find(|f| f.1 == e.fault) {
            return Err(c.fail(
                &key("fault"),
                format!("fault `{}` is already counted by class `{other}`", e.fault),
                "one class per fault (a class's `wind = \"site\"` or `wind_speeds_mps` says where it happens)",
            ));
        }
        faults_counted.push((name, &e.fault));
        let counts = [
            ("count_per_year", e.count_per_year),
            ("count_per_life", e.count_per_life),
            ("hours_per_year", e.hours_per_year),
        ];
        let given: Vec<&str> = counts
            .iter()
            .filter(|x| x.1.is_some())
            .map(|x| x.0)
            .collect();
        if given.len() != 1 {
            return Err(c.fail(
                &format!("lifetime.events.{name}"),
                if given.is_empty() {
                    "the class gives no count".to_string()
                } else {
                    format!("the class gives {}", given.join(" and "))
                },
                "one of count_per_year, count_per_life (occurrences) and hours_per_year (time in the condition)",
            ));
        }
        for (k, v) in counts {
            if let Some(v) = v {
                c.non_negative(&key(k), v)?;
            }
        }
        if e.hours_per_year.is_some_and(|h| h > 8766.0) {
            return Err(c.fail(
                &key("hours_per_year"),
                format!("{} h is more than a year", e.hours_per_year.unwrap_or(0.0)),
                "at most 8766 h a year",
            ));
        }
        if let Some(ws) = &e.wind_speeds_mps {
            let listed = speeds
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(", ");
            if ws.is_empty() {
                return Err(c.fail(
                    &key("wind_speeds_mps"),
                    "no wind speed: the class would have no case",
                    format!("wind speeds of the matrix ({listed} m/s), or leave the key out for every one"),
                ));
            }
            for v in ws {
                if !speeds.iter().any(|m| (m - v).abs() <= 1e-9) {
                    return Err(c.fail(
                        &key("wind_speeds_mps"),
                        format!("{v} m/s is not a wind speed of the matrix"),
                        format!("the matrix's wind speeds: {listed} m/s"),
                    ));
                }
            }
        }
        if e.wind == crate::scenario::schema::EventWind::Site && s.matrix.wind_bins.is_none() {
            return Err(c.fail(
                &key("wind"),
                "`site` weights by the wind bins' probabilities, but the matrix lists wind speeds without bins",
                "`uniform`, or matrix.wind_bins with a [site]",
            ));
        }
    }
    Ok(())
}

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
