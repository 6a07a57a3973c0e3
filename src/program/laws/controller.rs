//! Jonkman's NREL 5 MW baseline controller (DISCON) and the speed-tracking PID of the decoupled
//! method, sampled every `controller_every` steps and held between samples.

use super::super::elements::Controller;
use super::super::lane::Lane;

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

/// The baseline torque schedule without the rate limit (DISCON.F90 torque regions), every
/// region evaluated and the speed's selected.
#[inline(always)]
pub fn torque_schedule<L: Lane>(c: &Controller, speed: L, pitch_rad: L) -> L {
    let f = L::lit;
    let region3 = speed.ge(f(c.rated_speed_radps)) | pitch_rad.ge(f(c.region3_min_pitch_rad));
    let t = L::select(
        region3,
        f(c.rated_power_w) / speed,
        L::select(
            speed.le(f(c.cut_in_speed_radps)),
            L::zero(),
            L::select(
                speed.lt(f(c.region2_start_radps)),
                f(c.slope15) * (speed - f(c.cut_in_speed_radps)),
                L::select(
                    speed.lt(f(c.region2_end_radps)),
                    f(c.region2_gain) * speed * speed,
                    f(c.slope25) * (speed - f(c.sync_speed_radps)),
                ),
            ),
        ),
    );
    t.min(f(c.max_torque_nm))
}

/// The controller's state between samples.
#[derive(Clone, Copy, Debug, Default)]
pub struct ControllerState<L> {
    /// Filtered generator speed minus the caller's reference speed (the kernels use the rigid
    /// generator speed of the rotor speed their chunk started from). Kept as a small deviation so
    /// that single precision resolves the filter's increments: near 70 rad/s an f32 ulp is
    /// 7.6e-6 rad/s, while one sample moves the filter by 4e-4 of a speed change, about 4e-6 rad/s
    /// for a 0.01 rad/s change; a deviation from a fixed speed far away would swallow them.
    pub speed_filtered_dev: L,
    pub torque_nm: L,
    pub pitch_rad: L,
    pub speed_error_integral: L,
    /// Speed tracking only: the last sample's error, for the derivative term.
    pub error_prev: L,
}

impl<L: Copy> ControllerState<L> {
    /// The fields' names in the order a kernel keeps them, with `to_array` and `from_array`.
    pub const FIELDS: [&'static str; 5] = [
        "speed_filtered_dev",
        "torque_nm",
        "pitch_rad",
        "speed_error_integral",
        "error_prev",
    ];

    pub fn to_array(self) -> [L; 5] {
        [
            self.speed_filtered_dev,
            self.torque_nm,
            self.pitch_rad,
            self.speed_error_integral,
            self.error_prev,
        ]
    }

    pub fn from_array(
        [speed_filtered_dev, torque_nm, pitch_rad, speed_error_integral, error_prev]: [L; 5],
    ) -> Self {
        ControllerState {
            speed_filtered_dev,
            torque_nm,
            pitch_rad,
            speed_error_integral,
            error_prev,
        }
    }
}

impl<L: Lane> ControllerState<L> {
    /// Field by field, `a` where `m`, else `b`.
    #[inline(always)]
    fn select(m: L::Mask, a: Self, b: Self) -> Self {
        ControllerState {
            speed_filtered_dev: L::select(m, a.speed_filtered_dev, b.speed_filtered_dev),
            torque_nm: L::select(m, a.torque_nm, b.torque_nm),
            pitch_rad: L::select(m, a.pitch_rad, b.pitch_rad),
            speed_error_integral: L::select(m, a.speed_error_integral, b.speed_error_integral),
            error_prev: L::select(m, a.error_prev, b.error_prev),
        }
    }
}

/// One sample of the speed-tracking PID (paper 003's decoupled method): the filtered generator
/// speed follows `reference`; the torque is clamped to the controller's maximum. The filter and
/// the integrator use the states of the baseline controller, which does not run alongside.
#[inline(always)]
pub fn tracking_sample<L: Lane>(
    c: &Controller,
    s0: ControllerState<L>,
    speed_dev: L,
    ref_speed: L,
    reference: L,
) -> ControllerState<L> {
    let f = L::lit;
    let mut s = s0;
    let dt = f(c.sample_period_s);
    let alpha = f(c.track_filter_alpha);
    s.speed_filtered_dev = (f(1.0) - alpha) * speed_dev + alpha * s.speed_filtered_dev;
    let e = (ref_speed - reference) + s.speed_filtered_dev;
    s.speed_error_integral = s.speed_error_integral + e * dt;
    let d = (e - s.error_prev) / dt;
    s.error_prev = e;
    let t = f(c.track_kp) * e + f(c.track_ki) * s.speed_error_integral + f(c.track_kd) * d;
    s.torque_nm = t.clamp_to(-f(c.max_torque_nm), f(c.max_torque_nm));
    s
}

/// One controller sample: speed filter, torque law with its rate limit, gain-scheduled pitch PI
/// with its integrator clamp and rate limit, in the order DISCON.F90 evaluates them.
/// `speed_dev` is the measured generator speed minus `ref_speed`.
#[inline(always)]
pub fn controller_sample<L: Lane>(
    c: &Controller,
    s0: ControllerState<L>,
    speed_dev: L,
    ref_speed: L,
) -> ControllerState<L> {
    let f = L::lit;
    let mut s = s0;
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
    s
}

/// What drives the controller at a sample.
pub enum Command<L> {
    /// The baseline torque law and pitch loop.
    Baseline,
    /// Speed tracking of this reference generator speed, rad/s.
    Track(L),
}

/// One sample of the lane's controller: after an emergency stop (`stopped`) the blades go to
/// feather at `feather_rate` and the loops no longer act; otherwise the baseline controller or
/// the speed tracking runs. `speed_dev` is the generator speed minus `ref_speed`.
#[inline(always)]
pub fn controller_step<L: Lane>(
    c: &Controller,
    s: ControllerState<L>,
    command: Command<L>,
    stopped: L::Mask,
    feather_rate: L,
    speed_dev: L,
    ref_speed: L,
) -> ControllerState<L> {
    let running = match command {
        Command::Baseline => controller_sample(c, s, speed_dev, ref_speed),
        Command::Track(reference) => tracking_sample(c, s, speed_dev, ref_speed, reference),
    };
    let feathering = ControllerState {
        pitch_rad: (s.pitch_rad + feather_rate * L::lit(c.sample_period_s))
            .min(L::lit(c.pitch_max_rad)),
        ..s
    };
    ControllerState::select(stopped, feathering, running)
}
