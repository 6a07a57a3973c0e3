//! The wind's checks: the wind model, the wind-speed bins of the matrix and the site's
//! distribution, and IEC turbine classes.

// `!(x < y)` is deliberate throughout: it also refuses NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::checker::{whole_steps, Checker};
use crate::error::Result;
use crate::scenario::schema::{Study, WindModel};

pub(super) fn validate_wind_axis(c: &Checker, s: &Study) -> Result<()> {
    let m = &s.matrix;
    match (&m.wind_bins, m.wind_speeds_mps.is_empty()) {
        (Some(_), false) => {
            return Err(c.fail(
                "matrix.wind_bins",
                "both wind_bins and wind_speeds_mps are given",
                "one of the two: bins from cut-in to cut-out, or a list of speeds",
            ))
        }
        (None, true) => {
            return Err(c.fail(
                "matrix.wind_speeds_mps",
                "no wind speed: the study has no case",
                "a list of mean wind speeds, or matrix.wind_bins",
            ))
        }
        _ => {}
    }
    /// The most a study's mean wind may be: above IEC class I's 50 m/s reference, with room for
    /// a parked case beyond it.
    const MAX_MEAN_WIND_MPS: f64 = 70.0;
    for ws in &m.wind_speeds_mps {
        c.positive("matrix.wind_speeds_mps", *ws)?;
        // A 10-minute mean above any turbine's survival wind (IEC 61400-1 class I: V_ref 50 m/s)
        // is a typing error, not a load case.
        if *ws > MAX_MEAN_WIND_MPS {
            return Err(c.fail(
                "matrix.wind_speeds_mps",
                format!("{ws:e} m/s is no mean wind speed a turbine meets"),
                format!("values > 0 and at most {MAX_MEAN_WIND_MPS} m/s"),
            ));
        }
    }
    if let Some(b) = &m.wind_bins {
        if b.cut_out_mps > MAX_MEAN_WIND_MPS {
            return Err(c.fail(
                "matrix.wind_bins.cut_out_mps",
                format!(
                    "{:e} m/s is no mean wind speed a turbine meets",
                    b.cut_out_mps
                ),
                format!("> `cut_in_mps` and at most {MAX_MEAN_WIND_MPS} m/s"),
            ));
        }
    }
    if let Some(b) = &m.wind_bins {
        c.positive("matrix.wind_bins.cut_in_mps", b.cut_in_mps)?;
        c.positive("matrix.wind_bins.width_mps", b.width_mps)?;
        if !(b.cut_out_mps > b.cut_in_mps) {
            return Err(c.fail(
                "matrix.wind_bins.cut_out_mps",
                "cut-out must exceed cut-in",
                "cut_in_mps < cut_out_mps",
            ));
        }
        if whole_steps(b.cut_out_mps - b.cut_in_mps, b.width_mps).is_none() {
            return Err(c.fail(
                "matrix.wind_bins.width_mps",
                format!(
                    "{} m/s bins do not tile {} to {} m/s",
                    b.width_mps, b.cut_in_mps, b.cut_out_mps
                ),
                "a width that divides cut_out_mps - cut_in_mps",
            ));
        }
        if crate::scenario::matrix::site_distribution(s).is_none() {
            return Err(c.fail("matrix.wind_bins", "bin probabilities need a mean-wind distribution", "add [site] distribution = { kind = \"rayleigh\", mean_mps = ... } (or weibull, or iec_class), or use an IEC wind model, whose turbine_class gives V_ave"));
        }
    }
    validate_turbulence_axis(c, s)?;
    if let Some(site) = &s.site {
        match &site.distribution {
            crate::scenario::schema::WindDistribution::Rayleigh { mean_mps } => {
                c.positive("site.distribution.mean_mps", *mean_mps)?
            }
            crate::scenario::schema::WindDistribution::Weibull { scale_mps, shape } => {
                c.positive("site.distribution.scale_mps", *scale_mps)?;
                c.positive("site.distribution.shape", *shape)?;
            }
            crate::scenario::schema::WindDistribution::IecClass { turbine_class } => {
                iec_class(c, "site.distribution.turbine_class", turbine_class)?
            }
        }
    }
    if let Some(iec) = s.wind.model.iec() {
        iec_class(c, "wind.model.turbine_class", &iec.turbine_class)?;
        if crate::scenario::iec::reference_intensity(&iec.turbulence_category).is_none() {
            return Err(c.fail(
                "wind.model.turbulence_category",
                format!(
                    "`{}` is not an IEC turbulence category",
                    iec.turbulence_category
                ),
                "A+, A, B or C",
            ));
        }
        c.positive("wind.model.hub_height_m", iec.hub_height_m)?;
    }
    if let WindModel::File {
        speed_tracking: st,
        start_s,
        ..
    } = &s.wind.model
    {
        let tracking = "wind.model.speed_tracking";
        c.non_negative(&format!("{tracking}.kp_nms_per_rad"), st.kp_nms_per_rad)?;
        c.non_negative(&format!("{tracking}.ki_nm_per_rad"), st.ki_nm_per_rad)?;
        c.non_negative(&format!("{tracking}.kd_nms2_per_rad"), st.kd_nms2_per_rad)?;
        c.positive(&format!("{tracking}.filter_corner_hz"), st.filter_corner_hz)?;
        c.non_negative("wind.model.start_s", *start_s)?;
    }
    match &s.wind.model {
        WindModel::Ar {
            order,
            sample_period_s,
            ..
        } => {
            if !(1..=2000).contains(order) {
                return Err(c.fail("wind.model.order", format!("order {order}"), "1 to 2000 (p dt of 5-10 integral time scales fits Kaimal; 50 at 1 s is the default)"));
            }
            c.positive("wind.model.sample_period_s", *sample_period_s)?;
        }
        WindModel::File {
            drive: crate::scenario::schema::FileDrive::Wind,
            wind_channel: None,
            ..
        } => {
            return Err(c.fail("wind.model.wind_channel", "drive = \"wind\" needs the file's wind channel", "e.g. wind_channel = \"HorSpd\" for a TurbSim .hh, \"u\" for a .bts, \"Wind1VelX\" for OpenFAST"));
        }
        WindModel::Ar1 {
            sample_period_s,
            rotor_effective,
            ..
        } => {
            c.positive("wind.model.sample_period_s", *sample_period_s)?;
            if *rotor_effective == crate::scenario::schema::RotorEffective::Spectral {
                return Err(c.fail(
                    "wind.model.rotor_effective",
                    "AR(1) cannot be shaped by the disk-averaged spectrum",
                    "first_order or none",
                ));
            }
        }
        _ => {}
    }
    Ok(())
}

fn iec_class(c: &Checker, key: &str, class: &str) -> Result<()> {
    if crate::scenario::iec::reference_speed(class).is_none() {
        return Err(c.fail(
            key,
            format!("`{class}` is not an IEC turbine class"),
            "I, II or III",
        ));
    }
    Ok(())
}

fn validate_turbulence_axis(c: &Checker, s: &Study) -> Result<()> {
    let t = &s.matrix.turbulence_intensities;
    if t.is_empty() {
        return Ok(());
    }
    let key = "matrix.turbulence_intensities";
    if s.wind.model.iec().is_none() {
        return Err(c.fail(
            key,
            "a turbulence-intensity axis needs a turbulent wind model",
            "wind.model kind = \"iec_turbulence\", \"ar\" or \"ar1\" (its turbulence_category gives \
             I_ref, which weights the intensities over a lifetime), or drop the key",
        ));
    }
    for &ti in t {
        if !(ti > 0.0 && ti < 1.0) {
            return Err(c.fail(
                key,
                format!("{ti} is not a turbulence intensity"),
                "fractions sigma_1 / V between 0 and 1, for example [0.08, 0.12, 0.16]",
            ));
        }
    }
    if let Some(w) = t.windows(2).find(|w| !(w[1] > w[0])) {
        return Err(c.fail(
            key,
            format!(
                "{} follows {}: the intensities must ascend without repeats",
                w[1], w[0]
            ),
            "each intensity stands for the bin between the midpoints to its neighbours, so list \
             them in ascending order",
        ));
    }
    Ok(())
}
