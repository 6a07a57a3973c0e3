//! Value checks of a parsed study: everything non-physical or inconsistent is refused here, with
//! the key, its line and what is allowed. The step-size stability check needs the assembled
//! model and lives in the pipeline's preparation, which also runs before anything is written.

// `!(x < y)` is deliberate throughout: it also refuses NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{LoadedStudy, Stage, Study, WindModel};
use crate::error::{nearest, Result};
use crate::program::{MAX_RIPPLE_HARMONICS, MAX_RIPPLE_ORDER, MAX_STIFFNESS_HARMONICS};

struct Checker<'a> {
    study: &'a LoadedStudy,
    variant: Option<&'a str>,
}

impl Checker<'_> {
    fn fail(
        &self,
        key: &str,
        msg: impl Into<String>,
        help: impl Into<String>,
    ) -> crate::error::Error {
        let mut e = self.study.error_at(key, msg).help(help);
        if let Some(v) = self.variant {
            e.message = format!("{} (in variant `{v}`)", e.message);
        }
        e.into()
    }
    fn positive(&self, key: &str, v: f64) -> Result<()> {
        if !(v.is_finite() && v > 0.0) {
            return Err(self.fail(
                key,
                format!("must be a positive number, got {v}"),
                "a value > 0",
            ));
        }
        Ok(())
    }
    fn non_negative(&self, key: &str, v: f64) -> Result<()> {
        if !(v.is_finite() && v >= 0.0) {
            return Err(self.fail(
                key,
                format!("must not be negative, got {v}"),
                "a value >= 0",
            ));
        }
        Ok(())
    }
    fn range(&self, key: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(self.fail(
                key,
                format!("{v} is out of range"),
                format!("allowed: {lo} to {hi}"),
            ));
        }
        Ok(())
    }
}

/// `n` steps of `dt` make `span` exactly (to round-off), as the kernel counts time in steps.
pub fn whole_steps(span: f64, dt: f64) -> Option<u64> {
    let n = (span / dt).round();
    ((n * dt - span).abs() <= 1e-9 * span.abs().max(dt)).then_some(n as u64)
}

/// The largest round step (1, 2, 2.5, 4 or 5 times a power of ten) not above `dt` that divides
/// `period`, to suggest in a message.
fn round_step_below(dt: f64, period: f64) -> f64 {
    let mut decade = 10f64.powi(dt.log10().floor() as i32 + 1);
    for _ in 0..12 {
        for m in [5.0, 4.0, 2.5, 2.0, 1.0] {
            let cand = m * decade / 10.0;
            if cand <= dt * (1.0 + 1e-12) && whole_steps(period, cand).is_some() {
                return cand;
            }
        }
        decade /= 10.0;
    }
    period / (period / dt).ceil()
}

/// Most steps per case (the GPU kernel counts steps in 32 bits).
pub const MAX_STEPS: u64 = u32::MAX as u64 - 1;
/// Most cases per study (the matrix is expanded in memory, about 200 bytes a case).
pub const MAX_CASES: u64 = 100_000_000;
/// Most wind samples per case (a lane holds its excitation, 24 bytes a sample).
pub const MAX_WIND_SAMPLES: f64 = 2e7;

const LABEL_RULE: &str =
    "letters, digits, '-', '_' and '.', not starting with '.' (so no path can leave the run folder)";

/// A name that is safe as one path component: no separator, no `..`, not hidden.
fn is_label(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch))
}

pub fn validate(study: &LoadedStudy) -> Result<()> {
    let c = Checker {
        study,
        variant: None,
    };
    let s = &study.base;
    let st = &s.study;
    if !is_label(&st.name) {
        return Err(c.fail(
            "study.name",
            format!("`{}` is not a usable study name", st.name),
            LABEL_RULE.to_string() + " (it names the output folder)",
        ));
    }
    c.positive("study.time_step_s", st.time_step_s)?;
    c.positive("study.duration_s", st.duration_s)?;
    c.non_negative("study.transient_s", st.transient_s)?;
    if st.transient_s >= st.duration_s {
        return Err(c.fail(
            "study.transient_s",
            format!(
                "the transient ({} s) leaves nothing of the {} s run",
                st.transient_s, st.duration_s
            ),
            "a transient shorter than study.duration_s",
        ));
    }
    // Steps are counted in 32 bits by the GPU kernel; anything longer is a typing slip.
    let steps = st.duration_s / st.time_step_s;
    if steps > MAX_STEPS as f64 {
        return Err(c.fail(
            "study.duration_s",
            format!(
                "{} s at {} s steps is {steps:.3e} steps per case",
                st.duration_s, st.time_step_s
            ),
            format!("at most {MAX_STEPS} steps per case (run long records as consecutive cases)"),
        ));
    }
    for (key, span) in [
        ("study.duration_s", st.duration_s),
        ("study.transient_s", st.transient_s),
    ] {
        if whole_steps(span, st.time_step_s).is_none() {
            return Err(c.fail(
                key,
                format!(
                    "{span} s is not a whole number of {} s time steps",
                    st.time_step_s
                ),
                "a multiple of study.time_step_s",
            ));
        }
    }
    c.positive("wind.sample_rate_hz", s.wind.sample_rate_hz)?;
    let samples = st.duration_s * s.wind.sample_rate_hz;
    if samples > MAX_WIND_SAMPLES {
        return Err(c.fail(
            "wind.sample_rate_hz",
            format!("{samples:.3e} wind samples per case"),
            format!("at most {MAX_WIND_SAMPLES:.0e} per case (each lane holds its series)"),
        ));
    }
    if whole_steps(1.0 / s.wind.sample_rate_hz, st.time_step_s).is_none_or(|n| n == 0) {
        let rate = s.wind.sample_rate_hz;
        return Err(c.fail(
            "study.time_step_s",
            format!(
                "the time step {} s does not divide the wind sample period 1/{rate} Hz",
                st.time_step_s
            ),
            format!(
                "a time step of (1/{rate} Hz)/n for a whole n, e.g. {} s",
                round_step_below(st.time_step_s, 1.0 / rate)
            ),
        ));
    }
    if let WindModel::Sinusoid {
        amplitudes,
        angular_frequencies_radps,
        ..
    } = &s.wind.model
    {
        if amplitudes.len() != angular_frequencies_radps.len() || amplitudes.is_empty() {
            return Err(c.fail(
                "wind.model.angular_frequencies_radps",
                format!(
                    "{} amplitudes but {} frequencies",
                    amplitudes.len(),
                    angular_frequencies_radps.len()
                ),
                "one angular frequency per amplitude",
            ));
        }
        for w in angular_frequencies_radps {
            c.positive("wind.model.angular_frequencies_radps", *w)?;
        }
        let total: f64 = amplitudes.iter().map(|a| a.abs()).sum();
        if !(total < 1.0) {
            return Err(c.fail(
                "wind.model.amplitudes",
                format!("amplitudes summing to {total} can make the wind speed negative"),
                "amplitudes (fractions of the mean) summing to less than 1",
            ));
        }
    }
    let ctl = &s.controller;
    c.positive("controller.sample_period_s", ctl.sample_period_s)?;
    if whole_steps(ctl.sample_period_s, st.time_step_s).is_none_or(|n| n == 0) {
        return Err(c.fail(
            "controller.sample_period_s",
            format!(
                "{} s is not a whole number of time steps",
                ctl.sample_period_s
            ),
            "a multiple of study.time_step_s",
        ));
    }
    for (k, v) in [
        (
            "controller.speed_filter_corner_radps",
            ctl.speed_filter_corner_radps,
        ),
        ("controller.rated_power_w", ctl.rated_power_w),
        ("controller.max_torque_nm", ctl.max_torque_nm),
        ("controller.max_torque_rate_nmps", ctl.max_torque_rate_nmps),
        (
            "controller.pitch_ref_speed_radps",
            ctl.pitch_ref_speed_radps,
        ),
        ("controller.pitch_kk_rad", ctl.pitch_kk_rad),
        ("controller.pitch_max_rate_radps", ctl.pitch_max_rate_radps),
        (
            "controller.region2_gain_nm_per_radps2",
            ctl.region2_gain_nm_per_radps2,
        ),
    ] {
        c.positive(k, v)?;
    }
    if !(ctl.cut_in_speed_radps < ctl.region2_start_radps
        && ctl.region2_start_radps < ctl.rated_speed_radps)
    {
        return Err(c.fail(
            "controller.region2_start_radps",
            "the torque regions are out of order",
            "cut_in_speed_radps < region2_start_radps < rated_speed_radps",
        ));
    }
    if !(ctl.pitch_min_rad < ctl.pitch_max_rad) {
        return Err(c.fail(
            "controller.pitch_max_rad",
            "pitch_max_rad must exceed pitch_min_rad",
            "pitch_min_rad < pitch_max_rad",
        ));
    }

    let m = &s.matrix;
    validate_wind_axis(&c, s)?;
    for (key, empty) in [
        ("matrix.designs", m.designs.is_empty()),
        ("matrix.variants", m.variants.is_empty()),
        ("matrix.faults", m.faults.is_empty()),
    ] {
        if empty {
            return Err(c.fail(
                key,
                "the list is empty, so the study has no case",
                "at least one entry",
            ));
        }
    }
    match &m.seeds {
        super::Seeds::Count(0) => {
            return Err(c.fail(
                "matrix.seeds",
                "0 seeds gives no case",
                "a count >= 1 or a list of seeds",
            ))
        }
        super::Seeds::List(v) if v.is_empty() => {
            return Err(c.fail(
                "matrix.seeds",
                "the list is empty",
                "a count >= 1 or a list of seeds",
            ))
        }
        _ => {}
    }
    if let Some(target) = m.target_ci_pct {
        c.positive("matrix.target_ci_pct", target)?;
        match &m.seeds {
            super::Seeds::Count(n) if *n >= 3 => {}
            super::Seeds::Count(n) => {
                return Err(c.fail(
                    "matrix.seeds",
                    format!(
                    "{n} seeds to start from: with target_ci_pct the first paired interval needs 3"
                ),
                    "a count >= 3",
                ))
            }
            super::Seeds::List(_) => {
                return Err(c.fail(
                    "matrix.seeds",
                    "a list of seeds cannot grow until the target is met",
                    "a count >= 3 with target_ci_pct",
                ))
            }
        }
    }
    if let (Some(max), super::Seeds::Count(n)) = (m.max_seeds, &m.seeds) {
        if max < *n {
            return Err(c.fail(
                "matrix.max_seeds",
                format!("{max} is below the {n} seeds the run starts with"),
                format!("at least {n}"),
            ));
        }
    }
    // The matrix is expanded in memory before anything runs: bound it, so that a slip such as a
    // seed count of 4294967296 is a message, not an exhausted machine.
    let n_seeds = m.seed_count() as f64;
    let n_cases = n_seeds
        * match &m.wind_bins {
            Some(b) => ((b.cut_out_mps - b.cut_in_mps) / b.width_mps)
                .abs()
                .round()
                .max(1.0),
            None => m.wind_speeds_mps.len().max(1) as f64,
        }
        * m.designs.len().max(1) as f64
        * m.variants.len().max(1) as f64
        * m.faults.len().max(1) as f64;
    if n_cases > MAX_CASES as f64 {
        return Err(c.fail(
            "matrix.seeds",
            format!("the matrix has {n_cases:.3e} cases"),
            format!("at most {MAX_CASES} cases per study; split it, or run shards of it"),
        ));
    }
    // Axis values make the case ids, which name files (series/<case_id>.out): none may leave
    // the run folder.
    for (key, names) in [
        ("matrix.designs", &m.designs),
        ("matrix.variants", &m.variants),
        ("matrix.faults", &m.faults),
    ] {
        if let Some(bad) = names.iter().find(|n| !is_label(n)) {
            return Err(c.fail(
                key,
                format!("`{bad}` is not a usable name: it becomes part of case ids and file names"),
                LABEL_RULE,
            ));
        }
    }
    let design_names: Vec<&str> = s.designs.keys().map(String::as_str).collect();
    for d in m.designs.iter().chain(m.baseline_design.iter()) {
        if !s.designs.contains_key(d) {
            let key = if m.designs.contains(d) {
                "matrix.designs"
            } else {
                "matrix.baseline_design"
            };
            let help = nearest(d, design_names.iter().copied())
                .map(|n| format!("did you mean `{n}`?"))
                .unwrap_or_else(|| format!("designs defined: {}", design_names.join(", ")));
            return Err(c.fail(
                key,
                format!("design `{d}` is not defined in [designs]"),
                help,
            ));
        }
    }
    for f in &m.faults {
        if f != "none" && !s.faults.contains_key(f) {
            let names: Vec<&str> = s.faults.keys().map(|k| k.as_str()).collect();
            let help = match nearest(f, names.iter().copied()) {
                Some(n) => format!("did you mean `{n}`? (\"none\" or a [faults.NAME])"),
                None => format!("\"none\" or one of [faults]: {}", names.join(", ")),
            };
            return Err(c.fail(
                "matrix.faults",
                format!("fault `{f}` is not defined in [faults]"),
                help,
            ));
        }
    }
    validate_faults(&c, s)?;
    let mut orders: Vec<u32> = Vec::new();
    for (name, d) in &s.designs {
        let base = format!("designs.{name}");
        c.positive(
            &format!("{base}.reference_torque_nm"),
            d.reference_torque_nm,
        )?;
        for h in &d.ripple {
            if h.order == 0 || h.order > MAX_RIPPLE_ORDER {
                return Err(c.fail(
                    &format!("{base}.ripple"),
                    format!("order {} is out of range", h.order),
                    format!("orders 1 to {MAX_RIPPLE_ORDER} of the electrical angle"),
                ));
            }
            if !h.amplitude_nm.is_finite() || !h.phase_deg.is_finite() {
                return Err(c.fail(
                    &format!("{base}.ripple"),
                    "amplitude and phase must be finite numbers",
                    "finite N m and degrees",
                ));
            }
            if !orders.contains(&h.order) {
                orders.push(h.order);
            }
        }
    }
    if orders.len() > MAX_RIPPLE_HARMONICS {
        return Err(c.fail(
            "designs",
            format!("the designs use {} distinct ripple orders", orders.len()),
            format!("at most {MAX_RIPPLE_HARMONICS} distinct orders across all designs"),
        ));
    }
    if !(1..=4096).contains(&s.ldd.bins) {
        return Err(c.fail("ldd.bins", format!("{} bins", s.ldd.bins), "1 to 4096 bins"));
    }
    if !(s.ldd.range_of_rated[0] < s.ldd.range_of_rated[1]) {
        return Err(c.fail(
            "ldd.range_of_rated",
            "the range is empty",
            "[low, high] with low < high",
        ));
    }
    c.non_negative("series.sample_rate_hz", s.series.sample_rate_hz)?;
    if s.series.sample_rate_hz > 0.0
        && whole_steps(1.0 / s.series.sample_rate_hz, st.time_step_s).is_none_or(|n| n == 0)
    {
        return Err(c.fail(
            "series.sample_rate_hz",
            format!(
                "1/{} Hz is not a whole number of time steps",
                s.series.sample_rate_hz
            ),
            "a rate whose period is a multiple of study.time_step_s, or 0 for every step",
        ));
    }
    for (k, v) in [
        ("series.start_s", s.series.start_s),
        ("series.end_s", s.series.end_s),
    ] {
        if let Some(v) = v {
            c.range(k, v, 0.0, st.duration_s)?;
        }
    }
    if s.run.batch_lanes == 0 {
        return Err(c.fail("run.batch_lanes", "0 lanes per batch", "at least 1"));
    }
    if s.run.chunk_steps == 0 {
        return Err(c.fail("run.chunk_steps", "0 steps per chunk", "at least 1"));
    }
    for (name, variant) in &study.variants {
        let vc = Checker {
            study,
            variant: Some(name),
        };
        validate_machine(&vc, variant)?;
    }
    Ok(())
}

fn validate_faults(c: &Checker, s: &Study) -> Result<()> {
    use super::Fault;
    let dur = s.study.duration_s;
    for (name, f) in &s.faults {
        let k = |field: &str| format!("faults.{name}.{field}");
        match f {
            Fault::VoltageDip {
                start_s,
                duration_s,
                duration_jitter_s,
                remaining_voltage,
            } => {
                c.range(&k("start_s"), *start_s, 0.0, dur)?;
                c.positive(&k("duration_s"), *duration_s)?;
                c.range(
                    &k("duration_jitter_s"),
                    *duration_jitter_s,
                    0.0,
                    *duration_s,
                )?;
                c.range(&k("remaining_voltage"), *remaining_voltage, 0.0, 1.0)?;
                if s.drivetrain.generator.model != super::GeneratorModel::Dfig {
                    return Err(c.fail(
                        &format!("faults.{name}"),
                        "a voltage dip acts through the DFIG's stator flux",
                        "drivetrain.generator.model = \"dfig\" (the PMSG and induction models have no grid voltage)",
                    ));
                }
            }
            Fault::Disconnection { at_s } => c.range(&k("at_s"), *at_s, 0.0, dur)?,
            Fault::EmergencyStop {
                disconnect_s,
                brake_start_s,
                brake_full_s,
                pitch_rate_degps,
            } => {
                c.range(&k("disconnect_s"), *disconnect_s, 0.0, dur)?;
                c.range(&k("brake_start_s"), *brake_start_s, *disconnect_s, dur)?;
                c.range(&k("brake_full_s"), *brake_full_s, *brake_start_s, dur)?;
                c.positive(&k("pitch_rate_degps"), *pitch_rate_degps)?;
                if !(s.drivetrain.brake.torque_nm > 0.0) {
                    return Err(c.fail(
                        "drivetrain.brake.torque_nm",
                        format!(
                            "fault `{name}` brakes, but the brake's torque is {}",
                            s.drivetrain.brake.torque_nm
                        ),
                        "the brake's rating in N m on the generator shaft, > 0",
                    ));
                }
            }
            Fault::StartUp {
                connect_s,
                connect_ramp_s,
                initial_rotor_speed_rpm,
            } => {
                c.range(&k("connect_s"), *connect_s, 0.0, dur)?;
                c.non_negative(&k("connect_ramp_s"), *connect_ramp_s)?;
                c.positive(&k("initial_rotor_speed_rpm"), *initial_rotor_speed_rpm)?;
            }
        }
    }
    let b = &s.drivetrain.brake;
    c.non_negative("drivetrain.brake.torque_nm", b.torque_nm)?;
    c.non_negative("drivetrain.brake.off_speed_radps", b.off_speed_radps)?;
    if !(b.full_speed_radps > b.off_speed_radps) {
        return Err(c.fail(
            "drivetrain.brake.full_speed_radps",
            format!(
                "{} rad/s is not above off_speed_radps ({})",
                b.full_speed_radps, b.off_speed_radps
            ),
            "the speed above which the brake acts fully, above the one where it lets go",
        ));
    }
    let g = &s.drivetrain.generator;
    match g.model {
        super::GeneratorModel::Induction => match &g.induction {
            None => {
                return Err(c.fail(
                    "drivetrain.generator.induction",
                    "model = \"induction\" needs its slip law",
                    "[drivetrain.generator.induction] with slip_slope_nms_per_rad, sync_speed_rpm, pull_out_torque_nm (and connect_speed_rpm)",
                ))
            }
            Some(i) => {
                c.positive("drivetrain.generator.induction.slip_slope_nms_per_rad", i.slip_slope_nms_per_rad)?;
                c.positive("drivetrain.generator.induction.sync_speed_rpm", i.sync_speed_rpm)?;
                c.positive("drivetrain.generator.induction.pull_out_torque_nm", i.pull_out_torque_nm)?;
                c.non_negative("drivetrain.generator.induction.connect_speed_rpm", i.connect_speed_rpm)?;
            }
        },
        super::GeneratorModel::Dfig => {
            let d = &g.dfig;
            for (key, v) in [
                ("line_voltage_v", d.line_voltage_v),
                ("grid_frequency_hz", d.grid_frequency_hz),
                ("stator_resistance_ohm", d.stator_resistance_ohm),
                ("stator_leakage_h", d.stator_leakage_h),
                ("magnetizing_h", d.magnetizing_h),
                ("parameter_power_w", d.parameter_power_w),
            ] {
                c.positive(&format!("drivetrain.generator.dfig.{key}"), v)?;
            }
            c.non_negative("drivetrain.generator.dfig.current_bandwidth_radps", d.current_bandwidth_radps)?;
            if d.current_bandwidth_radps * s.study.time_step_s > 1.0 {
                return Err(c.fail(
                    "drivetrain.generator.dfig.current_bandwidth_radps",
                    format!("{} rad/s is too fast for RK4 at a {} s step", d.current_bandwidth_radps, s.study.time_step_s),
                    format!("at most {:.0} rad/s, or 0 for ideal current control", 1.0 / s.study.time_step_s),
                ));
            }
        }
        super::GeneratorModel::Pmsg => {}
    }
    Ok(())
}

fn validate_fatigue(c: &Checker, s: &Study) -> Result<()> {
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
    let gear_checks = |key: &str, g: &super::GearFactors| -> Result<()> {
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

fn validate_machine(c: &Checker, s: &Study) -> Result<()> {
    validate_fatigue(c, s)?;
    let t = &s.turbine;
    c.positive("turbine.rotor_radius_m", t.rotor_radius_m)?;
    c.positive("turbine.air_density_kgpm3", t.air_density_kgpm3)?;
    c.positive("turbine.rotor_inertia_kgm2", t.rotor_inertia_kgm2)?;
    if let super::Aero::Heier { tsr_scale } = t.aero {
        c.positive("turbine.aero.tsr_scale", tsr_scale)?;
    }
    let d = &s.drivetrain;
    shaft_spring(c, "drivetrain.main_shaft", &d.main_shaft)?;
    c.range(
        "drivetrain.mesh_damping_ratio",
        d.mesh_damping_ratio,
        0.0,
        1.0,
    )?;
    c.non_negative("drivetrain.backlash_m", d.backlash_m)?;
    if d.stiffness_harmonics.len() > MAX_STIFFNESS_HARMONICS {
        return Err(c.fail(
            "drivetrain.stiffness_harmonics",
            format!("{} harmonics", d.stiffness_harmonics.len()),
            format!("at most {MAX_STIFFNESS_HARMONICS} (orders 1 to {MAX_STIFFNESS_HARMONICS})"),
        ));
    }
    if d.stiffness_harmonics.iter().map(|a| a.abs()).sum::<f64>() >= 1.0 {
        return Err(c.fail(
            "drivetrain.stiffness_harmonics",
            "the harmonics can make the mesh stiffness negative",
            "fractions of the mean stiffness summing to less than 1",
        ));
    }
    if d.stages.is_empty() {
        return Err(c.fail(
            "drivetrain.stages",
            "no gear stage",
            "at least one [[drivetrain.stages]]",
        ));
    }
    for (i, stage) in d.stages.iter().enumerate() {
        let k = |f: &str| format!("drivetrain.stages[{i}].{f}");
        let ste = stage.transmission_error_m();
        if ste.len() > MAX_STIFFNESS_HARMONICS
            || ste.iter().any(|e| !e.is_finite() || e.abs() > 1e-3)
        {
            return Err(c.fail(
                &k("transmission_error_m"),
                format!("{ste:?} is not a usable transmission error"),
                format!("up to {MAX_STIFFNESS_HARMONICS} amplitudes in m, one per mesh-frequency harmonic, each within +-1 mm"),
            ));
        }
        let face_width = match stage {
            Stage::Planetary { face_width_m, .. } | Stage::Parallel { face_width_m, .. } => {
                *face_width_m
            }
        };
        if let Some(b) = face_width {
            c.positive(&k("face_width_m"), b)?;
        }
        match stage {
            Stage::Planetary {
                planets,
                teeth_sun,
                teeth_planet,
                teeth_ring,
                normal_module_m,
                pressure_angle_deg,
                helix_angle_deg,
                centre_distance_m,
                carrier_inertia_kgm2,
                planet_inertia_kgm2,
                planet_mass_kg,
                sun_inertia_kgm2,
                sun_planet_stiffness_npm,
                ring_planet_stiffness_npm,
                output_shaft,
                bending,
                friction,
                ..
            } => {
                if let Some(fr) = friction {
                    mesh_friction(c, &k, fr)?;
                    if bending.is_some() && *helix_angle_deg != 0.0 {
                        return Err(c.fail(
                            &k("friction"),
                            "tooth friction on a helical bending-torsional planetary stage",
                            "friction on a spur or torsional planetary stage: a helical sun mesh that translates already takes all 8 mesh DOFs, and its friction would need the carrier's too",
                        ));
                    }
                }
                if *planets == 0 || *planets > 12 {
                    return Err(c.fail(
                        &k("planets"),
                        format!("{planets} planets"),
                        "1 to 12 planets",
                    ));
                }
                for (f, z) in [
                    ("teeth_sun", teeth_sun),
                    ("teeth_planet", teeth_planet),
                    ("teeth_ring", teeth_ring),
                ] {
                    if *z < 5 {
                        return Err(c.fail(&k(f), format!("{z} teeth"), "at least 5 teeth"));
                    }
                }
                if teeth_ring <= teeth_sun {
                    return Err(c.fail(
                        &k("teeth_ring"),
                        "the ring must have more teeth than the sun",
                        "teeth_ring > teeth_sun",
                    ));
                }
                gear_geometry(
                    c,
                    &k,
                    *normal_module_m,
                    *pressure_angle_deg,
                    *helix_angle_deg,
                )?;
                c.non_negative(&k("centre_distance_m"), *centre_distance_m)?;
                c.positive(&k("carrier_inertia_kgm2"), *carrier_inertia_kgm2)?;
                c.positive(&k("planet_inertia_kgm2"), *planet_inertia_kgm2)?;
                c.non_negative(&k("planet_mass_kg"), *planet_mass_kg)?;
                c.positive(&k("sun_inertia_kgm2"), *sun_inertia_kgm2)?;
                c.positive(&k("sun_planet_stiffness_npm"), *sun_planet_stiffness_npm)?;
                c.positive(&k("ring_planet_stiffness_npm"), *ring_planet_stiffness_npm)?;
                if let Some(sh) = output_shaft {
                    shaft_spring(c, &k("output_shaft"), sh)?;
                }
                if let Some(bt) = bending {
                    c.positive(&k("bending.sun_mass_kg"), bt.sun_mass_kg)?;
                    c.range(
                        &k("bending.sun_eccentricity_m"),
                        bt.sun_eccentricity_m,
                        0.0,
                        0.01,
                    )?;
                    c.range(
                        &k("bending.planet_eccentricity_m"),
                        bt.planet_eccentricity_m,
                        0.0,
                        0.01,
                    )?;
                    c.positive(&k("planet_mass_kg"), *planet_mass_kg)?;
                    bearing_support(c, &k("bending.sun_bearing"), &bt.sun_bearing)?;
                    bearing_support(c, &k("bending.planet_bearing"), &bt.planet_bearing)?;
                    let [sx, sy, _] = bt.sun_bearing.stiffness_npm;
                    let [dx, dy, _] = bt.sun_bearing.damping_nspm;
                    if sx != sy || dx != dy {
                        return Err(c.fail(
                            &k("bending.sun_bearing"),
                            format!("x and y differ ({sx} and {sy} N/m, {dx} and {dy} N s/m)"),
                            "equal x and y stiffness and damping: the sun translates in the carrier's turning frame, where only an isotropic support stays constant",
                        ));
                    }
                    match (bt.carrier_mass_kg, &bt.carrier_bearing) {
                        (Some(m), Some(b)) => {
                            c.positive(&k("bending.carrier_mass_kg"), m)?;
                            bearing_support(c, &k("bending.carrier_bearing"), b)?;
                            let ([sx, sy, _], [dx, dy, _]) = (b.stiffness_npm, b.damping_nspm);
                            if sx != sy || dx != dy {
                                return Err(c.fail(
                                    &k("bending.carrier_bearing"),
                                    format!("x and y differ ({sx} and {sy} N/m, {dx} and {dy} N s/m)"),
                                    "equal x and y stiffness and damping: the carrier translates in its own turning frame",
                                ));
                            }
                        }
                        (None, None) => {}
                        _ => {
                            return Err(c.fail(
                                &k("bending.carrier_mass_kg"),
                                "only one of carrier_mass_kg and carrier_bearing is given",
                                "both (the carrier translates on its bearings) or neither (its translation is rigid)",
                            ))
                        }
                    }
                    let carrier = bt.carrier_bearing.iter().map(|b| ("carrier_bearing", b));
                    for (key, b) in [
                        ("sun_bearing", &bt.sun_bearing),
                        ("planet_bearing", &bt.planet_bearing),
                    ]
                    .into_iter()
                    .chain(carrier)
                    {
                        if b.ball.is_some() {
                            return Err(c.fail(
                                &k(&format!("bending.{key}.ball")),
                                "a ball bearing in a planetary stage",
                                "linear supports in planetary stages (ball bearings are for parallel stages)",
                            ));
                        }
                    }
                }
                if bending.is_some() || friction.is_some() {
                    // The operating pressure angles come from the centre distance.
                    let rb = |z: u32| {
                        crate::model::base_radius(
                            *normal_module_m,
                            z,
                            *pressure_angle_deg,
                            *helix_angle_deg,
                        )
                    };
                    let (rbs, rbp, rbr) = (rb(*teeth_sun), rb(*teeth_planet), rb(*teeth_ring));
                    for (what, sum) in [
                        ("sun and planet", rbs + rbp),
                        ("ring less planet", rbr - rbp),
                    ] {
                        if !(sum < *centre_distance_m) {
                            return Err(c.fail(
                                    &k("centre_distance_m"),
                                    format!("{centre_distance_m} m is not more than the base radii of {what} ({sum:.4} m)"),
                                    "a centre distance beyond the base radii, so that the mesh has an operating pressure angle",
                                ));
                        }
                    }
                }
            }
            Stage::Parallel {
                teeth_wheel,
                teeth_pinion,
                normal_module_m,
                pressure_angle_deg,
                helix_angle_deg,
                wheel_inertia_kgm2,
                pinion_inertia_kgm2,
                mesh_stiffness_npm,
                output_shaft,
                bending,
                friction,
                ..
            } => {
                if let Some(fr) = friction {
                    mesh_friction(c, &k, fr)?;
                }
                if let Some(bt) = bending {
                    c.positive(&k("bending.pinion_mass_kg"), bt.pinion_mass_kg)?;
                    c.positive(&k("bending.wheel_mass_kg"), bt.wheel_mass_kg)?;
                    c.range(
                        &k("bending.pinion_eccentricity_m"),
                        bt.pinion_eccentricity_m,
                        0.0,
                        0.01,
                    )?;
                    c.range(
                        &k("bending.wheel_eccentricity_m"),
                        bt.wheel_eccentricity_m,
                        0.0,
                        0.01,
                    )?;
                    if let Some(m) = bt.housing_mass_kg {
                        c.positive(&k("bending.housing_mass_kg"), m)?;
                    }
                    if !bt.centre_line_angle_deg.is_finite() {
                        return Err(c.fail(
                            &k("bending.centre_line_angle_deg"),
                            "the angle is not a number",
                            "degrees from the x axis",
                        ));
                    }
                    for (gear, b) in [("pinion", &bt.pinion_bearing), ("wheel", &bt.wheel_bearing)]
                    {
                        bearing_support(c, &k(&format!("bending.{gear}_bearing")), b)?;
                    }
                }
                for (f, z) in [("teeth_wheel", teeth_wheel), ("teeth_pinion", teeth_pinion)] {
                    if *z < 5 {
                        return Err(c.fail(&k(f), format!("{z} teeth"), "at least 5 teeth"));
                    }
                }
                gear_geometry(
                    c,
                    &k,
                    *normal_module_m,
                    *pressure_angle_deg,
                    *helix_angle_deg,
                )?;
                c.positive(&k("wheel_inertia_kgm2"), *wheel_inertia_kgm2)?;
                c.positive(&k("pinion_inertia_kgm2"), *pinion_inertia_kgm2)?;
                c.positive(&k("mesh_stiffness_npm"), *mesh_stiffness_npm)?;
                if let Some(sh) = output_shaft {
                    shaft_spring(c, &k("output_shaft"), sh)?;
                }
            }
        }
    }
    let cp = &d.coupling;
    if cp.enabled {
        if cp.stiffness_nm_per_rad.is_empty()
            || cp.stiffness_nm_per_rad.len() != cp.body_inertia_kgm2.len() + 1
        {
            return Err(c.fail(
                "drivetrain.coupling.body_inertia_kgm2",
                format!(
                    "{} springs need {} bodies between them, got {}",
                    cp.stiffness_nm_per_rad.len(),
                    cp.stiffness_nm_per_rad.len().saturating_sub(1),
                    cp.body_inertia_kgm2.len()
                ),
                "one body fewer than springs, at least one spring",
            ));
        }
        for v in &cp.stiffness_nm_per_rad {
            c.positive("drivetrain.coupling.stiffness_nm_per_rad", *v)?;
        }
        for v in &cp.body_inertia_kgm2 {
            c.positive("drivetrain.coupling.body_inertia_kgm2", *v)?;
        }
        c.range(
            "drivetrain.coupling.damping_ratio",
            cp.damping_ratio,
            0.0,
            1.0,
        )?;
        c.positive(
            "drivetrain.generator.inertia_kgm2",
            d.generator.inertia_kgm2,
        )?;
    }
    if d.generator.pole_pairs == 0 {
        return Err(c.fail(
            "drivetrain.generator.pole_pairs",
            "0 pole pairs",
            "at least 1",
        ));
    }
    Ok(())
}

/// The wind-speed axis (listed speeds or lifetime bins), the site distribution, and the IEC
/// turbulence parameters.
fn validate_wind_axis(c: &Checker, s: &Study) -> Result<()> {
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
    for ws in &m.wind_speeds_mps {
        c.positive("matrix.wind_speeds_mps", *ws)?;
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
        if super::matrix::site_distribution(s).is_none() {
            return Err(c.fail("matrix.wind_bins", "bin probabilities need a mean-wind distribution", "add [site] distribution = { kind = \"rayleigh\", mean_mps = ... } (or weibull, or iec_class), or use an IEC wind model, whose turbine_class gives V_ave"));
        }
    }
    if let Some(site) = &s.site {
        match &site.distribution {
            super::WindDistribution::Rayleigh { mean_mps } => {
                c.positive("site.distribution.mean_mps", *mean_mps)?
            }
            super::WindDistribution::Weibull { scale_mps, shape } => {
                c.positive("site.distribution.scale_mps", *scale_mps)?;
                c.positive("site.distribution.shape", *shape)?;
            }
            super::WindDistribution::IecClass { turbine_class } => {
                iec_class(c, "site.distribution.turbine_class", turbine_class)?
            }
        }
    }
    if let Some(iec) = s.wind.model.iec() {
        iec_class(c, "wind.model.turbine_class", &iec.turbine_class)?;
        if crate::excitation::turbulence::reference_intensity(&iec.turbulence_category).is_none() {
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
            drive: super::FileDrive::Wind,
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
            if *rotor_effective == super::RotorEffective::Spectral {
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
    if crate::excitation::turbulence::reference_speed(class).is_none() {
        return Err(c.fail(
            key,
            format!("`{class}` is not an IEC turbine class"),
            "I, II or III",
        ));
    }
    Ok(())
}

/// Module and angles of a gear stage.
fn mesh_friction(c: &Checker, k: &dyn Fn(&str) -> String, fr: &super::MeshFriction) -> Result<()> {
    c.range(&k("friction.coefficient"), fr.coefficient, 0.0, 1.0)?;
    c.positive(&k("friction.smoothing_speed_mps"), fr.smoothing_speed_mps)
}

/// A bearing support [x, y, z]: positive stiffness, non-negative damping, and the ball
/// bearing's geometry where it has one.
fn bearing_support(c: &Checker, key: &str, b: &super::BearingSupport) -> Result<()> {
    for (axis, label) in ["x", "y", "z (axial)"].iter().enumerate() {
        let (kv, cv) = (b.stiffness_npm[axis], b.damping_nspm[axis]);
        if !(kv.is_finite() && kv > 0.0) {
            return Err(c.fail(
                &format!("{key}.stiffness_npm"),
                format!("the {label} stiffness must be a positive number, got {kv}"),
                "[x, y, z] in N/m, each > 0",
            ));
        }
        if !(cv.is_finite() && cv >= 0.0) {
            return Err(c.fail(
                &format!("{key}.damping_nspm"),
                format!("the {label} damping must not be negative, got {cv}"),
                "[x, y, z] in N s/m, each >= 0",
            ));
        }
    }
    if let Some(ball) = &b.ball {
        let kb = |f: &str| format!("{key}.ball.{f}");
        if !(3..=64).contains(&ball.balls) {
            return Err(c.fail(
                &kb("balls"),
                format!("{} balls", ball.balls),
                "3 to 64 balls",
            ));
        }
        c.positive(&kb("contact_stiffness_npm15"), ball.contact_stiffness_npm15)?;
        c.range(
            &kb("radial_clearance_m"),
            ball.radial_clearance_m,
            0.0,
            1e-3,
        )?;
        c.positive(&kb("ball_diameter_m"), ball.ball_diameter_m)?;
        c.positive(&kb("pitch_diameter_m"), ball.pitch_diameter_m)?;
        if ball.ball_diameter_m >= ball.pitch_diameter_m {
            return Err(c.fail(
                &kb("ball_diameter_m"),
                format!(
                    "balls of {} m on a pitch circle of {} m",
                    ball.ball_diameter_m, ball.pitch_diameter_m
                ),
                "a ball diameter smaller than the pitch diameter",
            ));
        }
        c.range(&kb("contact_angle_deg"), ball.contact_angle_deg, 0.0, 45.0)?;
    }
    Ok(())
}

fn gear_geometry(
    c: &Checker,
    k: &dyn Fn(&str) -> String,
    module: f64,
    pressure_angle: f64,
    helix_angle: f64,
) -> Result<()> {
    // From a watch gear to the largest wind-turbine planetary stages, in metres.
    c.range(&k("normal_module_m"), module, 1e-4, 0.2)?;
    c.range(&k("pressure_angle_deg"), pressure_angle, 10.0, 35.0)?;
    c.range(&k("helix_angle_deg"), helix_angle, 0.0, 45.0)
}

fn shaft_spring(c: &Checker, base: &str, sh: &super::ShaftSpring) -> Result<()> {
    c.positive(
        &format!("{base}.stiffness_nm_per_rad"),
        sh.stiffness_nm_per_rad,
    )?;
    shaft_damping(c, base, sh)
}

fn shaft_damping(c: &Checker, base: &str, sh: &super::ShaftSpring) -> Result<()> {
    match (sh.damping_nms_per_rad, sh.damping_ratio) {
        (Some(_), Some(_)) => Err(c.fail(
            &format!("{base}.damping_ratio"),
            "both damping_nms_per_rad and damping_ratio are given",
            "one of the two",
        )),
        (Some(v), None) => c.non_negative(&format!("{base}.damping_nms_per_rad"), v),
        (None, Some(v)) => c.range(&format!("{base}.damping_ratio"), v, 0.0, 1.0),
        (None, None) => Ok(()),
    }
}
