//! A bearing's ISO 281 equivalent dynamic load: from its gear's support forces in the kernels (a
//! channel), and the host's general form that the quasi-static ratings use.

use super::super::elements::BearingLoad;
use super::super::lane::Lane;

/// ISO 281's equivalent dynamic load P of one bearing from its gear's support forces; the
/// switch at e is `fatigue::iso281::equivalent_dynamic_load`'s.
#[inline(always)]
pub fn bearing_equivalent_load<L: Lane>(b: &BearingLoad, fx: L, fy: L, fz: L) -> L {
    let f = L::lit;
    let radial = f(b.radial_share) * (fx * fx + fy * fy).sqrt();
    // A bearing that takes no axial load has no axial term at all: its F_z may be no force
    // (a literal zero, whose abs() WGSL refuses in f64).
    let axial = if b.axial_share == 0.0 {
        L::zero()
    } else {
        f(b.axial_share) * fz.abs()
    };
    let pure_radial = axial.eq(L::zero()) | (radial.gt(L::zero()) & axial.le(f(b.e) * radial));
    L::select(pure_radial, radial, f(b.x) * radial + f(b.y) * axial)
}

/// ISO 281: P = X F_r + Y F_a, with the (X, Y) pair for F_a / F_r <= e or the one for F_a / F_r > e.
pub fn equivalent_dynamic_load(
    radial: f64,
    axial: f64,
    e: f64,
    low: (f64, f64),
    high: (f64, f64),
) -> f64 {
    // No axial load, or little of it against the radial: the first pair.
    let (x, y) = if axial == 0.0 || (radial > 0.0 && axial.abs() / radial <= e) {
        low
    } else {
        high
    };
    x * radial + y * axial.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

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
            let expect = equivalent_dynamic_load(fr, fa, 0.28, (1.0, 0.0), (0.67, 3.6));
            let got = bearing_equivalent_load(&b, fx, fy, fz);
            assert!(
                (got - expect).abs() <= 1e-12 * expect.abs(),
                "{got} {expect}"
            );
        }
    }
}
