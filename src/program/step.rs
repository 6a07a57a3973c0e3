//! The step around the laws, written over `Lane` as the laws are: RK4's stages and update, the
//! interpolation of the excitation and of the speed-tracking reference, the controller's
//! measured speed, the chunk's re-base, the angle wrap, and the reductions of every step (the
//! channels' moments, the LDD bins and revolutions, guards, contacts, the divergence test, the
//! block means of the series and the rainflow). The GPU kernel's generator traces them into
//! WGSL, so that it holds no arithmetic of its own; what stays with it is memory (where a value
//! is loaded from and stored to) and the branches that decide which lanes a reduction counts.
//!
//! The CPU kernel (solve/cpu) still spells the same operations out on its lane blocks, in the
//! same order (the GPU parity tests and the f64 CPU tables hold the two together): running these
//! functions on the blocks gave every table bit for bit but measured 0.61x the DT1 bench in f32
//! and 0.70x in f64 (docs/benchmarks.md), with the loss inside the one inlined block kernel, not
//! yet found. Until it is, the CPU keeps its own spelling and its speed.

use super::elements::{LaneInput, LaneProgram, EXCITATION_CHANNELS};
use super::lane::{sum_from_first, Lane};
use super::laws::{ControllerState, Held, Laws, Record, Scratch};
use super::real::Real;

/// The share of the way from one excitation sample to the next `r` steps into a sample,
/// `inv_sps` the inverse of its steps.
#[inline(always)]
pub fn sample_share<L: Lane>(r: L, inv_sps: L) -> L {
    r * inv_sps
}

/// The shares at RK4's stage times t_n, t_n + dt/2 and t_n + dt, computed from the integer step
/// count within the sample so that no rounding accumulates over a record.
#[inline(always)]
pub fn stage_shares<L: Lane>(r: L, inv_sps: L) -> [L; 3] {
    [
        sample_share(r, inv_sps),
        sample_share(r + L::lit(0.5), inv_sps),
        sample_share(r + L::one(), inv_sps),
    ]
}

/// A value a share `u` of the way from `a` to `b`: the excitation between its samples.
#[inline(always)]
pub fn lerp<L: Lane>(a: L, b: L, u: L) -> L {
    a + u * (b - a)
}

/// The generator speed the controller measures, less the rigid generator speed of the chunk's
/// base (`base_generator_speed`): both parts are small, so f32 keeps their digits.
#[inline(always)]
pub fn speed_deviation<L: Lane>(ratio_gen: L, reference_speed: L, generator_rate: L) -> L {
    ratio_gen * reference_speed + generator_rate
}

/// The generator's rigid speed at the rotor speed the chunk started from.
#[inline(always)]
pub fn base_generator_speed<L: Lane>(ratio_gen: L, base: L) -> L {
    ratio_gen * base
}

/// The generator's measured speed itself, as a start-up's connection compares it.
#[inline(always)]
pub fn generator_speed<L: Lane>(ratio_gen: L, reference_speed: L, generator_rate: L, base: L) -> L {
    speed_deviation(ratio_gen, reference_speed, generator_rate)
        + base_generator_speed(ratio_gen, base)
}

/// The re-base at a chunk's end: the state keeps only the reference speed's change within a chunk
/// (a single-precision speed near 1.3 rad/s has an ulp of 1.2e-7 rad/s, larger than the 1e-8
/// rad/s a step adds), so the change moves into the base; the controller's filter, a deviation
/// from the base's generator speed, moves with it. The new base and filter deviation; the state's
/// reference speed starts again from zero.
#[inline(always)]
pub fn rebase<L: Lane>(ratio_gen: L, base: L, reference_speed: L, filter_dev: L) -> (L, L) {
    let new_base = base + reference_speed;
    let moved = base_generator_speed(ratio_gen, new_base) - base_generator_speed(ratio_gen, base);
    (new_base, filter_dev - moved)
}

/// An angle wrapped into [0, 2 pi), so that f32 keeps its digits over a long record.
#[inline(always)]
pub fn wrap_angle<L: Lane>(p: L) -> L {
    let two_pi = L::lit(std::f64::consts::TAU);
    let inv_two_pi = L::lit(1.0 / std::f64::consts::TAU);
    p - two_pi * (p * inv_two_pi).floor()
}

/// RK4's stage derivatives and the state of a stage, kept between steps.
pub struct Rk4<L: Lane> {
    k: [Vec<L>; 4],
    stage: Vec<L>,
    half_dt: L::Scalar,
    dt: L::Scalar,
    sixth_dt: L::Scalar,
    two: L::Scalar,
}

impl<L: Lane> Rk4<L> {
    pub fn new(laws: &Laws<L>) -> Self {
        let n = laws.n_state();
        let dt = laws.h.time_step_s;
        Rk4 {
            k: std::array::from_fn(|_| vec![L::zero(); n]),
            stage: vec![L::zero(); n],
            half_dt: L::constant(0.5 * dt),
            dt: L::constant(dt),
            sixth_dt: L::constant(dt / 6.0),
            two: L::constant(2.0),
        }
    }

    /// One step of `x` by classical RK4, the excitation `ex` at t_n, t_n + dt/2 and t_n + dt;
    /// the first stage records the channels' sources at t_n into `rec` (`dummy` takes the other
    /// stages'). The phases and the electrical angle come back wrapped.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn advance(
        &mut self,
        laws: &Laws<L>,
        x: &mut [L],
        ex: [&[L; EXCITATION_CHANNELS]; 3],
        held: &Held<L>,
        scratch: &mut Scratch<L>,
        rec: &mut Record<L>,
        dummy: &mut Record<L>,
    ) {
        let [k1, k2, k3, k4] = &mut self.k;
        let stage = &mut self.stage;
        let (half_dt, dt) = (L::splat(self.half_dt), L::splat(self.dt));
        laws.rhs::<true>(x, k1, ex[0], held, scratch, rec);
        axpy(stage, x, half_dt, k1);
        laws.rhs::<false>(stage, k2, ex[1], held, scratch, dummy);
        axpy(stage, x, half_dt, k2);
        laws.rhs::<false>(stage, k3, ex[1], held, scratch, dummy);
        axpy(stage, x, dt, k3);
        laws.rhs::<false>(stage, k4, ex[2], held, scratch, dummy);
        let (sixth_dt, two) = (L::splat(self.sixth_dt), L::splat(self.two));
        for i in 0..x.len() {
            x[i] = x[i] + sixth_dt * (k1[i] + two * (k2[i] + k3[i]) + k4[i]);
        }
        for i in laws.layout.wrapped_angles() {
            x[i] = wrap_angle(x[i]);
        }
    }
}

/// out = x + h k over the whole state.
#[inline(always)]
fn axpy<L: Lane>(out: &mut [L], x: &[L], h: L, k: &[L]) {
    for ((o, &x), &k) in out.iter_mut().zip(x).zip(k) {
        *o = x + h * k;
    }
}

/// The inverse of a count of samples, by which Welford's update scales.
#[inline(always)]
pub fn inverse_count<L: Lane>(count: L) -> L {
    L::one() / count
}

/// A channel's running moments over the counted steps: Welford's mean and sum of squared
/// deviations (M2), and the extremes.
#[derive(Clone, Copy, Debug)]
pub struct Moments<L> {
    pub mean: L,
    pub m2: L,
    pub min: L,
    pub max: L,
}

impl<L: Lane> Moments<L> {
    /// The moments with `v` counted, `inv` the inverse of the count with `v` included.
    #[inline(always)]
    pub fn with(self, v: L, inv: L) -> Moments<L> {
        let d = v - self.mean;
        let mean = self.mean + d * inv;
        Moments {
            mean,
            m2: self.m2 + d * (v - mean),
            min: self.min.min(v),
            max: self.max.max(v),
        }
    }
}

/// The LDD bin a value falls in: bin 0 holds what lies below the range, bin `top` what lies
/// above it, the range's own bins 1 to `top` - 1 between; a NaN goes to bin 0 (the select's).
#[inline(always)]
pub fn ldd_bin<L: Lane>(v: L, lo: L, inv_width: L, top: L) -> L {
    ((v - lo) * inv_width + L::one())
        .floor()
        .clamp_to(L::zero(), top)
}

/// The revolutions an LDD's shaft turns in one step: `coef` weighs the two DOFs' speeds whose
/// combination is the shaft's speed, `rev_per_rad_step` = dt / (2 pi).
#[inline(always)]
pub fn ldd_revolutions<L: Lane>(coef: [L; 2], omega: [L; 2], rev_per_rad_step: L) -> L {
    (coef[0] * omega[0] + coef[1] * omega[1]).abs() * rev_per_rad_step
}

/// Where a guarded channel leaves its physical bounds; `!(inside)` also catches NaN.
#[inline(always)]
pub fn outside<L: Lane>(v: L, lo: L, hi: L) -> L::Mask {
    !(v.ge(lo) & v.le(hi))
}

/// The least margin of `v` to its bounds: negative exactly where `outside` holds for a finite
/// `v` (a rounded difference of two floats has the sign of the exact one), so that a block tests
/// every guard in one pass before it looks lane by lane.
#[inline(always)]
pub fn guard_margin<L: Lane>(margin: L, v: L, lo: L, hi: L) -> L {
    margin.min(v - lo).min(hi - v)
}

/// Counter-flank contact: a mesh's deflection beyond its backlash is negative.
#[inline(always)]
pub fn in_contact<L: Lane>(over: L) -> L::Mask {
    over.lt(L::zero())
}

/// Where a step's channel values are not all finite: their sum is non-finite exactly where one
/// of them is (or where the finite ones overflow together, which a diverging lane does first).
#[inline(always)]
pub fn diverging<L: Lane>(values: &[L]) -> L::Mask {
    !sum_from_first(values, |v| v).finite()
}

/// A block mean of a series or a rainflow channel: the block's sum times the inverse of its
/// steps.
#[inline(always)]
pub fn block_mean<L: Lane>(sum: L, inv_steps: L) -> L {
    sum * inv_steps
}

/// A lane's state at step 0 in the lanes' precision, computed once for both backends: the
/// state vector (StateLayout, the reference speed's change zero), the base rotor speed, the
/// controller, and the ripple coefficients with the inverse of their reference torque.
pub struct LaneStart<R> {
    pub x: Vec<R>,
    pub base: R,
    pub controller: ControllerState<R>,
    pub ripple_cos: Vec<R>,
    pub ripple_sin: Vec<R>,
    pub ripple_ref_inv: R,
}

impl<R: Real> LaneStart<R> {
    /// `initial_psi` holds the lane's deviations of every DOF.
    pub fn of(p: &LaneProgram, input: &LaneInput, initial_psi: &[f64]) -> LaneStart<R> {
        let f = R::from_f64;
        let lay = super::state::StateLayout::of(p);
        let mut x = vec![R::zero(); p.n_state()];
        for (i, &psi) in initial_psi.iter().enumerate().take(lay.n_dof) {
            x[lay.psi(i)] = f(psi);
        }
        for (gi, g) in p.phase_groups.iter().enumerate() {
            x[lay.phase(gi)] = f(g.initial_phase_rad);
        }
        x[lay.electrical_angle()] = f(input.electrical_angle_rad);
        for j in 0..lay.n_electrical {
            x[lay.electrical(j)] = f(input.electrical_state[j]);
        }
        let ratio_gen = p.dofs[p.header.generator_dof as usize].ratio;
        let base = f(input.rotor_speed_radps);
        // The filter starts at the rigid generator speed, as a deviation from the base's
        // generator speed computed as the kernels compute it.
        let gen_ref = base_generator_speed(f(ratio_gen), base);
        let n_ripple = p.header.n_ripple as usize;
        LaneStart {
            x,
            base,
            controller: ControllerState {
                speed_filtered_dev: f(ratio_gen * input.rotor_speed_radps - gen_ref.to_f64()),
                torque_nm: f(input.generator_torque_nm),
                pitch_rad: f(input.pitch_rad),
                speed_error_integral: f(input.pitch_integral),
                error_prev: R::zero(),
            },
            ripple_cos: input.ripple_cos_nm[..n_ripple]
                .iter()
                .map(|&c| f(c))
                .collect(),
            ripple_sin: input.ripple_sin_nm[..n_ripple]
                .iter()
                .map(|&s| f(s))
                .collect(),
            ripple_ref_inv: if input.ripple_reference_torque_nm > 0.0 {
                f(1.0 / input.ripple_reference_torque_nm)
            } else {
                R::zero()
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Welford's update against the two-pass mean and M2 of the same values, and the extremes
    /// against a scan: the one-pass sums are exact for these dyadic values, so the two agree to
    /// the last bit.
    #[test]
    fn moments_match_the_two_pass_sums() {
        let v = [3.0f64, -1.5, 8.25, 0.5, 2.0, -4.75, 6.0];
        let mut m = Moments {
            mean: 0.0,
            m2: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        };
        for (i, &x) in v.iter().enumerate() {
            m = m.with(x, inverse_count((i + 1) as f64));
        }
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let m2: f64 = v.iter().map(|x| (x - mean).powi(2)).sum();
        assert!(
            (m.mean - mean).abs() <= 1e-15 * mean.abs(),
            "{} {mean}",
            m.mean
        );
        // Rounding of the running mean leaves M2 within a few ulps of the two-pass value.
        assert!((m.m2 - m2).abs() <= 1e-13 * m2, "{} {m2}", m.m2);
        assert_eq!((m.min, m.max), (-4.75, 8.25));
    }

    /// An LDD of 4 bins over [10, 14): below, inside, on a bin's edge, above, and NaN.
    #[test]
    fn ldd_bins_hold_the_range_and_its_outside() {
        let bin = |v: f64| ldd_bin(v, 10.0, 1.0, 5.0);
        assert_eq!(bin(9.99), 0.0);
        assert_eq!(bin(10.0), 1.0);
        assert_eq!(bin(11.5), 2.0);
        assert_eq!(bin(13.999), 4.0);
        assert_eq!(bin(14.0), 5.0);
        assert_eq!(bin(1e30), 5.0);
        assert_eq!(bin(f64::NAN), 0.0);
        // One revolution per 2 pi rad: a shaft at 2 pi rad/s over one step of 0.5 s turns 0.5.
        let dt = 0.5;
        let revs = ldd_revolutions(
            [1.0, -2.0],
            [std::f64::consts::TAU, 0.0],
            dt / std::f64::consts::TAU,
        );
        assert!((revs - 0.5).abs() < 1e-15);
    }

    /// The re-base moves the chunk's speed change into the base and leaves the filter's value,
    /// the base's generator speed plus the filter's deviation, where it was. 1e-12 relative: a
    /// few roundings of values near 120 rad/s.
    #[test]
    fn rebase_keeps_the_filtered_speed() {
        let (ratio, base, change, dev) = (97.0f64, 1.25, 0.003, 0.04);
        let (new_base, new_dev) = rebase(ratio, base, change, dev);
        assert_eq!(new_base, base + change);
        let before = ratio * base + dev;
        let after = ratio * new_base + new_dev;
        assert!((before - after).abs() < 1e-12 * before, "{before} {after}");
    }

    /// Guards: inside, on a bound, outside, NaN; the margin's sign agrees with the test.
    #[test]
    fn guards_catch_bounds_and_nan() {
        for (v, out) in [
            (0.0, false),
            (-1.0, false),
            (2.0, false),
            (2.5, true),
            (-3.0, true),
        ] {
            assert_eq!(outside(v, -1.0f64, 2.0), out, "{v}");
            assert_eq!(guard_margin(f64::INFINITY, v, -1.0, 2.0) < 0.0, out, "{v}");
        }
        assert!(outside(f64::NAN, -1.0f64, 2.0));
        assert_eq!(wrap_angle(-0.5f64), std::f64::consts::TAU - 0.5);
        assert!(diverging(&[1.0f64, f64::INFINITY]) && !diverging(&[1.0f64, -2.0]));
        assert!(!diverging::<f64>(&[]));
    }

    /// The stage shares at t_n, t_n + dt/2 and t_n + dt, 3 steps into a sample of 8.
    #[test]
    fn stage_shares_are_the_stage_times() {
        assert_eq!(stage_shares(3.0f64, 0.125), [0.375, 0.4375, 0.5]);
        assert_eq!(lerp(2.0f64, 6.0, 0.25), 3.0);
    }
}
