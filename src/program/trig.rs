//! Sine and cosine in the lane arithmetic: one Taylor polynomial that the CPU and the GPU kernels
//! both evaluate, so that their angles agree to the last bits the precision holds.

use super::lane::Lane;

/// Coefficients 1/(2k+1)! with alternating signs of the sine's Taylor series to degree 17, the
/// polynomial both kernels evaluate (the GPU kernel's generator inlines these).
pub const SIN_TAYLOR: [f64; 9] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362880.0,
    -1.0 / 39916800.0,
    1.0 / 6227020800.0,
    -1.0 / 1307674368000.0,
    1.0 / 355687428096000.0,
];

/// Odd Taylor polynomial of degree 17 for sin on [-pi/2, pi/2] (truncation error below 5e-14).
#[inline(always)]
fn sin_folded<L: Lane>(y: L) -> L {
    // Horner from the highest term.
    const C: [f64; 9] = SIN_TAYLOR;
    let y2 = y * y;
    let mut p = L::lit(C[8]);
    for k in (0..8).rev() {
        p = p * y2 + L::lit(C[k]);
    }
    p * y
}

/// Folds y in [-1.5 pi, 1.5 pi] onto [-pi/2, pi/2] with the same sine: pi - y above pi/2,
/// -pi - y below -pi/2. One subtraction with the sign of y chosen first, since a select pays for
/// both of its arms; either difference is exact (Sterbenz), so the fold adds no rounding.
#[inline(always)]
fn fold<L: Lane>(y: L) -> L {
    let pi = L::lit(std::f64::consts::PI);
    let half_pi = L::lit(std::f64::consts::FRAC_PI_2);
    let mirror = L::select(y.gt(L::zero()), pi, -pi);
    L::select(y.gt(half_pi) | y.lt(-half_pi), mirror - y, y)
}

/// x reduced to [-pi, pi].
#[inline(always)]
fn reduce<L: Lane>(x: L) -> L {
    let two_pi = L::lit(std::f64::consts::TAU);
    x - two_pi * (x * L::lit(1.0 / std::f64::consts::TAU) + L::lit(0.5)).floor()
}

/// sin(x) for any x by reduction to [-pi/2, pi/2] and a polynomial, branch-free so that it
/// vectorises across lanes. Phases in the kernel are kept wrapped, so the reduction never loses
/// digits.
#[inline(always)]
pub fn sin<L: Lane>(x: L) -> L {
    sin_folded(fold(reduce(x)))
}

#[inline(always)]
pub fn cos<L: Lane>(x: L) -> L {
    sin(x + L::lit(std::f64::consts::FRAC_PI_2))
}

/// (sin x, cos x) from one reduction.
#[inline(always)]
pub fn sin_cos<L: Lane>(x: L) -> (L, L) {
    let pi = L::lit(std::f64::consts::PI);
    let y = reduce(x);
    let yc = y + L::lit(std::f64::consts::FRAC_PI_2);
    let yc = L::select(yc.gt(pi), yc - L::lit(std::f64::consts::TAU), yc);
    (sin_folded(fold(y)), sin_folded(fold(yc)))
}

/// sin and cos of (k + 1) x from those of k x and of x: one step of the angle-addition recurrence
/// that gives every harmonic from a single sine and cosine.
#[inline(always)]
pub fn next_harmonic<L: Lane>((sk, ck): (L, L), (s1, c1): (L, L)) -> (L, L) {
    (sk * c1 + ck * s1, ck * c1 - sk * s1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_sine_matches_libm() {
        // Against the platform's libm over several periods: 1e-13 covers the polynomial's 5e-14
        // truncation plus the rounding of the reduction for |x| up to 20.
        let mut worst: f64 = 0.0;
        for i in 0..20001 {
            let x = -20.0 + 40.0 * i as f64 / 20000.0;
            worst = worst
                .max((sin(x) - x.sin()).abs())
                .max((cos(x) - x.cos()).abs());
        }
        assert!(worst < 1e-13, "worst error {worst}");
        // f32: within a few ulps of 1 (6e-8 each) after reduction in f32.
        let mut worst32: f64 = 0.0;
        for i in 0..2001 {
            let x = i as f64 * std::f64::consts::TAU / 2000.0;
            worst32 = worst32.max((sin(x as f32) as f64 - x.sin()).abs());
        }
        assert!(worst32 < 1e-6, "worst f32 error {worst32}");
    }
}
