//! Loads on the rotor beyond its torque: the thrust along its shaft and the gyroscopic moment of
//! the spinning rotor in a body that turns across its axis (a tilting shaft, a pitching
//! platform).

use super::super::lane::{sum_from_first, Lane};
use super::super::{LaneProgram, GROUND};

/// Momentum theory's Ct from the rotor's Cp: the axial induction a of an actuator disc with
/// Cp = 4 a (1 - a)^2 on the branch a <= 1/3, then Ct = 4 a (1 - a) (Burton et al., Wind
/// Energy Handbook, 3.2). Cp outside [0, 16/27] is held at the nearer bound, so a motoring
/// rotor has no thrust and no rotor more than Betz's. Bisection in a fixed number of halvings,
/// branch-free: 24 halvings of [0, 1/3] leave a within 2e-8, far below the theory's own error.
#[inline(always)]
pub fn momentum_thrust_coefficient<L: Lane>(cp: L) -> L {
    let f = L::lit;
    let c = cp.clamp_to(L::zero(), f(16.0 / 27.0));
    let (mut lo, mut hi) = (L::zero(), f(1.0 / 3.0));
    for _ in 0..24 {
        let mid = (lo + hi) * f(0.5);
        let one_less = L::one() - mid;
        let below = (f(4.0) * mid * one_less * one_less).lt(c);
        lo = L::select(below, mid, lo);
        hi = L::select(below, hi, mid);
    }
    let a = (lo + hi) * f(0.5);
    f(4.0) * a * (L::one() - a)
}

/// Where the thrust acts, in the lanes' precision.
pub struct Thrust<L: Lane> {
    pub terms: Vec<(usize, L::Scalar)>,
    pub source: u32,
}

impl<L: Lane> Thrust<L> {
    pub fn new(p: &LaneProgram, i: usize) -> Self {
        let t = &p.thrusts[i];
        Thrust {
            terms: t
                .dofs
                .iter()
                .zip(&t.coef)
                .filter(|(d, c)| **d != GROUND && **c != 0.0)
                .map(|(d, c)| (*d as usize, L::constant(*c)))
                .collect(),
            source: t.source,
        }
    }

    /// Puts thrust `t` on its DOFs.
    #[inline(always)]
    pub fn apply(&self, t: L, q: &mut [L]) {
        for &(d, c) in &self.terms {
            q[d] = q[d] + L::splat(c) * t;
        }
    }
}

/// The gyroscopic moment's DOFs and constants, in the lanes' precision.
pub struct Gyroscopic<L: Lane> {
    /// (DOF, its rate's share of omega about e_l), then about e_n; zero shares left out.
    lateral: Vec<(usize, L::Scalar)>,
    normal: Vec<(usize, L::Scalar)>,
    /// The DOFs the moments about e_l and e_n act on.
    on: [usize; 2],
    polar_inertia: L::Scalar,
}

/// The moment on the rotor's body about its shaft's normal and lateral axes, N m.
#[derive(Clone, Copy)]
pub struct GyroscopicMoment<L> {
    pub about_normal: L,
    pub about_lateral: L,
}

impl<L: Lane> Gyroscopic<L> {
    pub fn new(p: &LaneProgram, i: usize) -> Self {
        let g = &p.gyroscopics[i];
        let axis = |shares: &[f64; 6]| -> Vec<(usize, L::Scalar)> {
            (0..6)
                .filter(|&j| g.dofs[j] != GROUND && shares[j] != 0.0)
                .map(|j| (g.dofs[j] as usize, L::constant(shares[j])))
                .collect()
        };
        Gyroscopic {
            lateral: axis(&g.lateral),
            normal: axis(&g.normal),
            on: g.on.map(|d| d as usize),
            polar_inertia: L::constant(g.polar_inertia_kgm2),
        }
    }

    /// -omega x H for the rotor spinning at `spin` (rad/s) in a body whose DOFs move at `rate`
    /// (these DOFs do not follow the rotor: their stored rates are the shaft's own and the
    /// platform's), added to `q`: M_l = J Omega omega_n on `on[0]`, M_n = -J Omega omega_l on
    /// `on[1]`.
    #[inline(always)]
    pub fn apply(&self, spin: L, rate: &[L], q: &mut [L]) -> GyroscopicMoment<L> {
        let s = L::splat;
        let omega_l = sum_from_first(&self.lateral, |(d, c)| s(c) * rate[d]);
        let omega_n = sum_from_first(&self.normal, |(d, c)| s(c) * rate[d]);
        let h = s(self.polar_inertia) * spin;
        let moment = GyroscopicMoment {
            about_normal: -(h * omega_l),
            about_lateral: h * omega_n,
        };
        q[self.on[0]] = q[self.on[0]] + moment.about_lateral;
        q[self.on[1]] = q[self.on[1]] + moment.about_normal;
        moment
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Momentum theory's closed forms: Cp = 4a(1-a)^2 and Ct = 4a(1-a) at a few inductions
    /// (1e-7: the bisection leaves a within 2e-8 and Ct's slope is at most 4).
    #[test]
    fn momentum_thrust_inverts_the_actuator_disc() {
        for a in [0.0, 0.05, 0.1, 0.2, 0.3, 1.0 / 3.0] {
            let cp = 4.0 * a * (1.0f64 - a).powi(2);
            let ct = momentum_thrust_coefficient(cp);
            assert!((ct - 4.0 * a * (1.0 - a)).abs() < 1e-7, "a {a}: Ct {ct}");
        }
        // A motoring rotor: Cp held at 0, so a within the bisection's 2e-8 of 0.
        assert!(momentum_thrust_coefficient(-0.1f64).abs() < 1e-7);
        assert!((momentum_thrust_coefficient(0.9f64) - 8.0 / 9.0).abs() < 1e-7);
    }
}
