//! The baseline controller's settings and the steady operating point of a mean wind speed.

use crate::program::laws::generator::slip_torque;
use crate::program::laws::{aero_torque, torque_schedule};
use crate::program::{Controller, Electrical, GeneratorKind, Header, LaneProgram};
use crate::scenario::ControllerSection;

/// DISCON.F90's derived constants (reference/excitation_models.md 2.4(a)) from the study's values.
pub fn controller_program(c: &ControllerSection) -> Controller {
    let sync = c.rated_speed_radps / (1.0 + 0.01 * c.region25_slip_percent);
    let slope15 = c.region2_gain_nm_per_radps2 * c.region2_start_radps.powi(2)
        / (c.region2_start_radps - c.cut_in_speed_radps);
    let slope25 = (c.rated_power_w / c.rated_speed_radps) / (c.rated_speed_radps - sync);
    let k = c.region2_gain_nm_per_radps2;
    let region2_end = (slope25 - (slope25 * (slope25 - 4.0 * k * sync)).sqrt()) / (2.0 * k);
    Controller {
        filter_alpha: (-c.sample_period_s * c.speed_filter_corner_radps).exp(),
        sample_period_s: c.sample_period_s,
        cut_in_speed_radps: c.cut_in_speed_radps,
        region2_start_radps: c.region2_start_radps,
        region2_end_radps: region2_end,
        rated_speed_radps: c.rated_speed_radps,
        region2_gain: k,
        slope15,
        slope25,
        sync_speed_radps: sync,
        rated_power_w: c.rated_power_w,
        max_torque_nm: c.max_torque_nm,
        max_torque_rate_nmps: c.max_torque_rate_nmps,
        region3_min_pitch_rad: c.region3_min_pitch_rad,
        pitch_ref_speed_radps: c.pitch_ref_speed_radps,
        pitch_kp: c.pitch_kp_s,
        pitch_ki: c.pitch_ki,
        pitch_kk_rad: c.pitch_kk_rad,
        pitch_min_rad: c.pitch_min_rad,
        pitch_max_rad: c.pitch_max_rad,
        pitch_max_rate_radps: c.pitch_max_rate_radps,
        track_kp: 0.0,
        track_ki: 0.0,
        track_kd: 0.0,
        track_filter_alpha: 0.0,
    }
}

/// Where the turbine settles at a constant wind speed.
#[derive(Debug, Clone, Copy)]
pub struct OperatingPoint {
    pub rotor_speed_radps: f64,
    pub pitch_rad: f64,
    pub generator_torque_nm: f64,
    pub aero_torque_nm: f64,
    /// Integrator value that holds the pitch PI's command at `pitch_rad` with zero speed error.
    pub pitch_integral: f64,
}

fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let flo = f(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (flo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The steady state of rotor, controller and pitch at wind speed `v`, for a lossless drivetrain
/// of ratio `ratio` (generator speed over rotor speed). Below rated the torque law balances the
/// rotor at zero pitch; above it the speed sits at the pitch reference and pitch sheds the excess.
pub fn operating_point(
    h: &Header,
    cq: &[f64],
    c: &Controller,
    ratio: f64,
    v: f64,
) -> Option<OperatingPoint> {
    let rotor_ref = c.pitch_ref_speed_radps / ratio;
    let excess = |rotor: f64, pitch: f64| {
        aero_torque(h, cq, rotor, v, pitch) - ratio * torque_schedule(c, rotor * ratio, pitch)
    };
    let (rotor, pitch) = if excess(rotor_ref, 0.0) > 0.0 {
        let demand = ratio * c.rated_power_w / c.pitch_ref_speed_radps;
        let shed = |p: f64| aero_torque(h, cq, rotor_ref, v, p) - demand;
        if shed(c.pitch_max_rad) > 0.0 {
            return None;
        }
        (
            rotor_ref,
            bisect(c.pitch_min_rad.max(0.0), c.pitch_max_rad, shed),
        )
    } else {
        // The stable balance is the fastest speed at which aerodynamic torque still exceeds the
        // torque law: scan down from the pitch reference, then bisect the crossing.
        let steps = 400;
        let below = (1..=steps)
            .map(|i| rotor_ref * (1.0 - i as f64 / steps as f64))
            .find(|&w| w > 0.0 && excess(w, 0.0) > 0.0)?;
        (
            bisect(below, below + rotor_ref / steps as f64, |w| excess(w, 0.0)),
            0.0,
        )
    };
    let gen_torque = torque_schedule(c, rotor * ratio, pitch);
    let gk = 1.0 / (1.0 + pitch / c.pitch_kk_rad);
    Some(OperatingPoint {
        rotor_speed_radps: rotor,
        pitch_rad: pitch,
        generator_torque_nm: gen_torque,
        aero_torque_nm: aero_torque(h, cq, rotor, v, pitch),
        pitch_integral: pitch / (gk * c.pitch_ki),
    })
}

/// The steady state at wind speed `v` of the program's own generator model: the induction
/// machine's slip law where the program has one, the baseline torque law otherwise
/// (`operating_point`). A reason in words where there is none.
pub fn operating_point_of(p: &LaneProgram, ratio: f64, v: f64) -> Result<OperatingPoint, String> {
    if p.electrical.model == GeneratorKind::Induction {
        return induction_operating_point(
            &p.header,
            &p.cq_table,
            &p.controller,
            &p.electrical,
            ratio,
            v,
        );
    }
    operating_point(&p.header, &p.cq_table, &p.controller, ratio, v).ok_or_else(|| {
        format!("no steady operating point at {v} m/s (below what the rotor can turn at, or beyond what pitch can shed)")
    })
}

/// An induction machine's steady state: the rotor turns where the aerodynamic torque equals the
/// slip law's through the gear ratio, with the blades at their lowest pitch; where that speed
/// lies above the pitch loop's reference, pitch holds the reference speed and sheds the excess,
/// as the controller's pitch loop does in the kernel. The connected range runs from the
/// connection (or synchronous) speed to pull-out.
pub fn induction_operating_point(
    h: &Header,
    cq: &[f64],
    c: &Controller,
    e: &Electrical,
    ratio: f64,
    v: f64,
) -> Result<OperatingPoint, String> {
    let rpm = 30.0 / std::f64::consts::PI;
    let pitch0 = c.pitch_min_rad.max(0.0);
    let excess = |rotor: f64, pitch: f64| {
        aero_torque(h, cq, rotor, v, pitch) - ratio * slip_torque(e, rotor * ratio)
    };
    let lo = e.induction_connect_radps.max(e.induction_sync_radps) / ratio;
    let hi = (e.induction_sync_radps + e.induction_pull_out_nm / e.induction_slope_nms) / ratio;
    if excess(lo, pitch0) <= 0.0 {
        return Err(format!(
            "no steady operating point at {v} m/s: the rotor's aerodynamic torque at the connection speed ({:.1} rpm at the generator) is below the slip law's, so the machine would motor",
            lo * ratio * rpm
        ));
    }
    // Beyond pull-out at the lowest pitch the rotor would run away: only pitch can hold it.
    let runaway = excess(hi, pitch0) >= 0.0;
    let balance = if runaway {
        hi
    } else {
        bisect(lo, hi, |w| excess(w, pitch0))
    };
    let rotor_ref = c.pitch_ref_speed_radps / ratio;
    let (rotor, pitch) = if runaway || balance > rotor_ref {
        if !(lo..hi).contains(&rotor_ref) {
            return Err(format!(
                "no steady operating point at {v} m/s: the pitch loop's reference ({:.1} rpm at the generator) lies outside the induction machine's connected range, {:.1} to {:.1} rpm up to pull-out",
                c.pitch_ref_speed_radps * rpm,
                lo * ratio * rpm,
                hi * ratio * rpm
            ));
        }
        let demand = ratio * slip_torque(e, c.pitch_ref_speed_radps);
        let shed = |p: f64| aero_torque(h, cq, rotor_ref, v, p) - demand;
        if shed(c.pitch_max_rad) > 0.0 {
            return Err(format!(
                "no steady operating point at {v} m/s: beyond what pitch can shed at the slip law's torque"
            ));
        }
        (rotor_ref, bisect(pitch0, c.pitch_max_rad, shed))
    } else {
        (balance, pitch0)
    };
    let gk = 1.0 / (1.0 + pitch / c.pitch_kk_rad);
    Ok(OperatingPoint {
        rotor_speed_radps: rotor,
        pitch_rad: pitch,
        generator_torque_nm: slip_torque(e, rotor * ratio),
        aero_torque_nm: aero_torque(h, cq, rotor, v, pitch),
        pitch_integral: pitch / (gk * c.pitch_ki),
    })
}
