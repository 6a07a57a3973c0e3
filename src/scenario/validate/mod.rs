//! Value checks of a parsed study: everything non-physical or inconsistent is refused here, with
//! the key, its line and what is allowed. The step-size stability check needs the assembled
//! model and lives in the pipeline's preparation, which also runs before anything is written.
//!
//! This file holds the checker, the study-level and output checks and the fault catalogue;
//! `drivetrain` checks the machine (shafts, stages, bearings, coupling, generator, limiter),
//! `fatigue` the fatigue section and `wind` the wind model and the wind-speed axis.

// `!(x < y)` is deliberate throughout: it also refuses NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod checker;
mod drivetrain;
mod fatigue;
mod support;
mod wind;

use super::loaded::LoadedStudy;
use super::schema::{Fault, GeneratorModel, Seeds, Study, WindModel};
use crate::error::{nearest, Result};
use crate::program::{MAX_RIPPLE_HARMONICS, MAX_RIPPLE_ORDER};
pub use checker::whole_steps;
use checker::{is_label, Checker, LABEL_RULE};
use drivetrain::validate_machine;
use wind::validate_wind_axis;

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
    // A step longer than the period is the step's fault, and may be above the stability limit
    // as well: the assembly, which knows the limit, says which (pipeline::prepare).
    if st.time_step_s <= ctl.sample_period_s
        && whole_steps(ctl.sample_period_s, st.time_step_s).is_none_or(|n| n == 0)
    {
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
        ("controller.cut_in_speed_radps", ctl.cut_in_speed_radps),
        ("controller.region2_start_radps", ctl.region2_start_radps),
        ("controller.rated_speed_radps", ctl.rated_speed_radps),
        (
            "controller.region25_slip_percent",
            ctl.region25_slip_percent,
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
        Seeds::Count(0) => {
            return Err(c.fail(
                "matrix.seeds",
                "0 seeds gives no case",
                "a count >= 1 or a list of seeds",
            ))
        }
        Seeds::List(v) if v.is_empty() => {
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
            Seeds::Count(n) if *n >= 3 => {}
            Seeds::Count(n) => {
                return Err(c.fail(
                    "matrix.seeds",
                    format!(
                    "{n} seeds to start from: with target_ci_pct the first paired interval needs 3"
                ),
                    "a count >= 3",
                ))
            }
            Seeds::List(_) => {
                return Err(c.fail(
                    "matrix.seeds",
                    "a list of seeds cannot grow until the target is met",
                    "a count >= 3 with target_ci_pct",
                ))
            }
        }
    }
    if let (Some(max), Seeds::Count(n)) = (m.max_seeds, &m.seeds) {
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
    let axes = [
        ("matrix.seeds", m.seed_count() as f64),
        (
            match m.wind_bins {
                Some(_) => "matrix.wind_bins",
                None => "matrix.wind_speeds_mps",
            },
            match &m.wind_bins {
                Some(b) => ((b.cut_out_mps - b.cut_in_mps) / b.width_mps)
                    .abs()
                    .round()
                    .max(1.0),
                None => m.wind_speeds_mps.len().max(1) as f64,
            },
        ),
        (
            "matrix.turbulence_intensities",
            m.turbulence_intensities.len().max(1) as f64,
        ),
        ("matrix.designs", m.designs.len().max(1) as f64),
        ("matrix.variants", m.variants.len().max(1) as f64),
        ("matrix.faults", m.faults.len().max(1) as f64),
    ];
    let n_cases: f64 = axes.iter().map(|(_, n)| n).product();
    if n_cases > MAX_CASES as f64 {
        // Said at the longest axis, the one to cut.
        let (key, _) = axes
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("six axes");
        let sizes: Vec<String> = axes.iter().map(|(k, n)| format!("{n} {k}")).collect();
        return Err(c.fail(
            key,
            format!("the matrix has {n_cases:.3e} cases ({})", sizes.join(" x ")),
            format!("at most {MAX_CASES} cases per study; split it, or run shards of it"),
        ));
    }
    // Axis values make the case ids, which name files (openfast/<case_id>.out): none may leave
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
    fatigue::validate_lifetime(&c, s)?;
    let g = &s.guards;
    for (key, v) in [
        (
            "reverse_rotor_speed_of_rated",
            g.reverse_rotor_speed_of_rated,
        ),
        (
            "generator_overspeed_of_rated",
            g.generator_overspeed_of_rated,
        ),
        ("aero_torque_of_rated", g.aero_torque_of_rated),
        ("mesh_deflection_of_backlash", g.mesh_deflection_of_backlash),
    ] {
        c.positive(&format!("guards.{key}"), v)?;
    }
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
    let window_start = s.series.start_s.unwrap_or(st.transient_s);
    if let Some(end) = s.series.end_s {
        if end <= window_start {
            return Err(c.fail(
                "series.end_s",
                format!(
                    "the series window ends at {end} s, not after its start at {window_start} s"
                ),
                "an end after series.start_s (default: the transient's end)",
            ));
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
    let dur = s.study.duration_s;
    // Only the faults the matrix runs: their times are checked against the study's duration,
    // which a shortened study (`--set study.duration_s`) may put before an unused one's.
    for (name, f) in s.faults.iter().filter(|(n, _)| s.matrix.faults.contains(n)) {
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
                if s.drivetrain.generator.model != GeneratorModel::Dfig {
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
                connect_speed_rpm,
                connect_ramp_s,
                initial_rotor_speed_rpm,
            } => {
                match (connect_s, connect_speed_rpm) {
                    (Some(t), None) => c.range(&k("connect_s"), *t, 0.0, dur)?,
                    (None, Some(n)) => c.positive(&k("connect_speed_rpm"), *n)?,
                    (both, _) => {
                        return Err(c.fail(
                            &format!("faults.{name}"),
                            if both.is_some() {
                                "a start-up gives both connect_s and connect_speed_rpm"
                            } else {
                                "a start-up gives neither connect_s nor connect_speed_rpm"
                            },
                            "one of them: the time at which the generator connects, s, or the generator speed at which it does, rpm",
                        ))
                    }
                }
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
        GeneratorModel::Induction => match &g.induction {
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
        GeneratorModel::Dfig => {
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
        GeneratorModel::Pmsg => {}
    }
    Ok(())
}
