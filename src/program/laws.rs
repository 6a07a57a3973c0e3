//! What the program's source fields mean: the aerodynamic torque and the controller, written once
//! and generic over precision, so that the kernels and the host's operating-point search agree.

use super::real::Real;
use super::{BearingLoad, Controller, Header, AERO_HEIER};

/// Bilinear Cq(TSR, pitch) on the uniform grid of the header. Above the table's TSR range the
/// last cell is extended linearly, so that a rotor spinning faster than the table still meets
/// falling Cq; below it (a rotor nearly at rest) Cq holds its value at the lowest TSR. Pitch is
/// held within the table, and beyond its last column Cq falls linearly to zero at feather
/// (90 deg): the ROSCO table stops at 30 deg, and a linear extrapolation to feather at low TSR
/// gives torques of twice rated on a feathered rotor (an assumption, U: no feathered data).
#[inline(always)]
pub fn cq_table<R: Real>(h: &Header, table: &[R], tsr: R, pitch_rad: R) -> R {
    let nt = h.cq_n_tsr as usize;
    let np = h.cq_n_pitch as usize;
    let ft = ((tsr - R::from_f64(h.cq_tsr0)) / R::from_f64(h.cq_dtsr)).max(R::zero());
    let top = R::from_f64((np - 1) as f64);
    let fp = ((pitch_rad - R::from_f64(h.cq_pitch0_rad)) / R::from_f64(h.cq_dpitch_rad))
        .clamp_to(R::zero(), top);
    let it = ft.floor().clamp_to(R::zero(), R::from_f64((nt - 2) as f64));
    let ip = fp.floor().clamp_to(R::zero(), R::from_f64((np - 2) as f64));
    let (ti, pi) = (it.to_f64() as usize, ip.to_f64() as usize);
    let (u, v) = (ft - it, fp - ip);
    let c00 = table[ti * np + pi];
    let c01 = table[ti * np + pi + 1];
    let c10 = table[(ti + 1) * np + pi];
    let c11 = table[(ti + 1) * np + pi + 1];
    let one = R::from_f64(1.0);
    let cq = (one - u) * ((one - v) * c00 + v * c01) + u * ((one - v) * c10 + v * c11);
    let last = h.cq_pitch0_rad + (np - 1) as f64 * h.cq_dpitch_rad;
    let feather = std::f64::consts::FRAC_PI_2;
    if pitch_rad > R::from_f64(last) {
        cq * ((R::from_f64(feather) - pitch_rad) * R::from_f64(1.0 / (feather - last)))
            .clamp_to(R::zero(), one)
    } else {
        cq
    }
}

/// Heier's Cp(lambda, beta), beta in degrees (reference/excitation_models.md 2.2), as Cq = Cp/lambda.
#[inline(always)]
pub fn cq_heier<R: Real>(tsr_scale: R, tsr: R, pitch_rad: R) -> R {
    let f = R::from_f64;
    let lam = (tsr * tsr_scale).max(f(1e-3));
    let beta = pitch_rad * f(180.0 / std::f64::consts::PI);
    let inv_li = f(1.0) / (lam + f(0.08) * beta) - f(0.035) / (beta * beta * beta + f(1.0));
    let cp = f(0.5176) * (f(116.0) * inv_li - f(0.4) * beta - f(5.0)) * (-f(21.0) * inv_li).exp()
        + f(0.0068) * lam;
    cp / tsr.max(f(1e-3))
}

/// Aerodynamic torque on the rotor, T = 1/2 rho pi R^3 Cq(lambda, beta) V^2 (AeroDyn's RtAeroCq).
#[inline(always)]
pub fn aero_torque<R: Real>(h: &Header, table: &[R], rotor_speed: R, wind: R, pitch_rad: R) -> R {
    let f = R::from_f64;
    let v = wind.max(f(1e-3));
    let tsr = rotor_speed * f(h.rotor_radius_m) / v;
    let cq = if h.aero_model == AERO_HEIER {
        cq_heier(f(h.heier_tsr_scale), tsr, pitch_rad)
    } else {
        cq_table(h, table, tsr, pitch_rad)
    };
    f(0.5 * h.air_density_kgpm3 * std::f64::consts::PI * h.rotor_radius_m.powi(3)) * cq * v * v
}

/// Region of the baseline torque law a generator speed falls in (1, 1.5, 2, 2.5, 3 as 10..30).
pub fn torque_region(c: &Controller, speed: f64, pitch_rad: f64) -> u32 {
    if speed >= c.rated_speed_radps || pitch_rad >= c.region3_min_pitch_rad {
        30
    } else if speed <= c.cut_in_speed_radps {
        10
    } else if speed < c.region2_start_radps {
        15
    } else if speed < c.region2_end_radps {
        20
    } else {
        25
    }
}

/// The baseline torque schedule without the rate limit (DISCON.F90 torque regions).
#[inline(always)]
pub fn torque_schedule<R: Real>(c: &Controller, speed: R, pitch_rad: R) -> R {
    let f = R::from_f64;
    let t = if speed >= f(c.rated_speed_radps) || pitch_rad >= f(c.region3_min_pitch_rad) {
        f(c.rated_power_w) / speed
    } else if speed <= f(c.cut_in_speed_radps) {
        R::zero()
    } else if speed < f(c.region2_start_radps) {
        f(c.slope15) * (speed - f(c.cut_in_speed_radps))
    } else if speed < f(c.region2_end_radps) {
        f(c.region2_gain) * speed * speed
    } else {
        f(c.slope25) * (speed - f(c.sync_speed_radps))
    };
    t.min(f(c.max_torque_nm))
}

/// The controller's state between samples.
#[derive(Clone, Copy, Debug, Default)]
pub struct ControllerState<R> {
    /// Filtered generator speed minus the caller's reference speed (the kernels use the rigid
    /// generator speed of the rotor speed their chunk started from). Kept as a small deviation so
    /// that single precision resolves the filter's increments: near 70 rad/s an f32 ulp is
    /// 7.6e-6 rad/s, while one sample moves the filter by 4e-4 of a speed change, about 4e-6 rad/s
    /// for a 0.01 rad/s change; a deviation from a fixed speed far away would swallow them.
    pub speed_filtered_dev: R,
    pub torque_nm: R,
    pub pitch_rad: R,
    pub speed_error_integral: R,
    /// Speed tracking only: the last sample's error, for the derivative term.
    pub error_prev: R,
}

/// One sample of the speed-tracking PID (paper 003's decoupled method): the filtered generator
/// speed follows `reference`; the torque is clamped to the controller's maximum. The filter and
/// the integrator use the states of the baseline controller, which does not run alongside.
#[inline(always)]
pub fn tracking_sample<R: Real>(
    c: &Controller,
    s: &mut ControllerState<R>,
    speed_dev: R,
    ref_speed: R,
    reference: R,
) {
    let f = R::from_f64;
    let dt = f(c.sample_period_s);
    let alpha = f(c.track_filter_alpha);
    s.speed_filtered_dev = (f(1.0) - alpha) * speed_dev + alpha * s.speed_filtered_dev;
    let e = (ref_speed - reference) + s.speed_filtered_dev;
    s.speed_error_integral += e * dt;
    let d = (e - s.error_prev) / dt;
    s.error_prev = e;
    let t = f(c.track_kp) * e + f(c.track_ki) * s.speed_error_integral + f(c.track_kd) * d;
    s.torque_nm = t.clamp_to(-f(c.max_torque_nm), f(c.max_torque_nm));
}

/// One controller sample: speed filter, torque law with its rate limit, gain-scheduled pitch PI
/// with its integrator clamp and rate limit, in the order DISCON.F90 evaluates them.
/// `speed_dev` is the measured generator speed minus `ref_speed`.
#[inline(always)]
pub fn controller_sample<R: Real>(
    c: &Controller,
    s: &mut ControllerState<R>,
    speed_dev: R,
    ref_speed: R,
) {
    let f = R::from_f64;
    let dt = f(c.sample_period_s);
    let alpha = f(c.filter_alpha);
    s.speed_filtered_dev = (f(1.0) - alpha) * speed_dev + alpha * s.speed_filtered_dev;
    let w = ref_speed + s.speed_filtered_dev;
    // Speed error of the pitch loop: the large parts cancel before the small deviation is added.
    let err = (ref_speed - f(c.pitch_ref_speed_radps)) + s.speed_filtered_dev;

    let demand = torque_schedule(c, w, s.pitch_rad);
    let max_step = f(c.max_torque_rate_nmps) * dt;
    s.torque_nm = s.torque_nm + (demand - s.torque_nm).clamp_to(-max_step, max_step);

    let gk = f(1.0) / (f(1.0) + s.pitch_rad / f(c.pitch_kk_rad));
    let ki = gk * f(c.pitch_ki);
    s.speed_error_integral = (s.speed_error_integral + err * dt)
        .clamp_to(f(c.pitch_min_rad) / ki, f(c.pitch_max_rad) / ki);
    let command = (gk * f(c.pitch_kp) * err + ki * s.speed_error_integral)
        .clamp_to(f(c.pitch_min_rad), f(c.pitch_max_rad));
    let max_pitch_step = f(c.pitch_max_rate_radps) * dt;
    s.pitch_rad = (s.pitch_rad + (command - s.pitch_rad).clamp_to(-max_pitch_step, max_pitch_step))
        .clamp_to(f(c.pitch_min_rad), f(c.pitch_max_rad));
}

/// ISO 281's equivalent dynamic load P of one bearing from its gear's support forces; the
/// switch at e is `fatigue::iso281::equivalent_dynamic_load`'s.
#[inline(always)]
pub fn bearing_equivalent_load<R: Real>(b: &BearingLoad, fx: R, fy: R, fz: R) -> R {
    let radial = R::from_f64(b.radial_share) * (fx * fx + fy * fy).sqrt();
    let axial = R::from_f64(b.axial_share) * fz.abs();
    if axial == R::zero() || (radial > R::zero() && axial <= R::from_f64(b.e) * radial) {
        radial
    } else {
        R::from_f64(b.x) * radial + R::from_f64(b.y) * axial
    }
}

/// The balls' Hertzian contact forces on a gear centre at (x, y), as the support's load (the
/// force on the gear is its negative): sum over balls of k delta^1.5 (cos, sin) theta_j where
/// delta = x cos theta_j + y sin theta_j - clearance > 0. `balls` holds each ball's (cos, sin)
/// of its place in the cage, 2 pi j / n; the cage angle comes as its cosine and sine.
#[inline(always)]
pub fn ball_contacts<R: Real>(
    x: R,
    y: R,
    cage: (R, R),
    balls: &[(R, R)],
    k: R,
    clearance: R,
) -> (R, R) {
    let (cc, sc) = cage;
    let (mut lx, mut ly) = (R::zero(), R::zero());
    for &(cj, sj) in balls {
        let (c, s) = (cc * cj - sc * sj, sc * cj + cc * sj);
        let d = (x * c + y * s - clearance).max(R::zero());
        let f = k * d * d.sqrt();
        lx += f * c;
        ly += f * s;
    }
    (lx, ly)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stribeck: a radially loaded ball bearing without clearance carries F_r = Z Q_max / 4.37,
    /// Q_max = k delta^1.5 the load on the ball under the load line (Harris, Rolling Bearing
    /// Analysis; 4.37 is 2 pi / int_{-pi/2}^{pi/2} cos^2.5 = 2 pi Gamma(2.25) / (sqrt(pi)
    /// Gamma(1.75)) = 4.3700). With 360 balls the sum is that integral to 1e-6; Stribeck's
    /// constant is given to 3 significant digits, so the tolerance is half its last digit,
    /// 0.005 / 4.37 = 1.2e-3.
    #[test]
    fn ball_contacts_give_stribecks_load() {
        let n = 360;
        let balls: Vec<(f64, f64)> = (0..n)
            .map(|j| {
                let a = std::f64::consts::TAU * j as f64 / n as f64;
                (a.cos(), a.sin())
            })
            .collect();
        let (k, delta) = (1.0e10, 2.0e-5);
        // Displaced along y: the load line is y, and no net x force by symmetry.
        let (lx, ly) = ball_contacts(0.0, delta, (1.0, 0.0), &balls, k, 0.0);
        let q_max = k * delta.powf(1.5);
        assert!(lx.abs() < 1e-9 * ly, "{lx}");
        let ratio = n as f64 * q_max / ly;
        assert!((ratio - 4.37).abs() < 0.005, "Z Q_max / F_r = {ratio}");
        // The same load whichever way the cage has turned, to the discreteness of 360 balls.
        let turned = std::f64::consts::TAU / n as f64 * 0.37;
        let (_, ly2) = ball_contacts(0.0, delta, (turned.cos(), turned.sin()), &balls, k, 0.0);
        assert!((ly2 / ly - 1.0).abs() < 1e-5);
        // With clearance c the balls meet the race only beyond it: no load within it.
        let (lx0, ly0) = ball_contacts(3.0e-6, -4.0e-6, (1.0, 0.0), &balls, k, 5.1e-6);
        assert_eq!((lx0, ly0), (0.0, 0.0));
    }

    #[test]
    fn bearing_load_switches_like_iso281() {
        let b = BearingLoad {
            springs: [0, 1, 2],
            _pad: 0,
            radial_share: 0.6,
            axial_share: 0.5,
            e: 0.28,
            x: 0.67,
            y: 3.6,
        };
        for (fx, fy, fz) in [
            (300.0, 400.0, 40.0),
            (300.0, 400.0, 400.0),
            (0.0, 0.0, 10.0),
        ] {
            let (fr, fa) = (0.6 * f64::hypot(fx, fy), 0.5 * fz);
            let expect = crate::fatigue::iso281::equivalent_dynamic_load(
                fr,
                fa,
                0.28,
                (1.0, 0.0),
                (0.67, 3.6),
            );
            let got = bearing_equivalent_load(&b, fx, fy, fz);
            assert!(
                (got - expect).abs() <= 1e-12 * expect.abs(),
                "{got} {expect}"
            );
        }
    }
}
