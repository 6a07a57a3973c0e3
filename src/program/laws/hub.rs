//! Loads on the rotor beyond its torque: the thrust along its shaft and the gyroscopic moment of
//! the spinning rotor in a body that turns across its axis (a tilting shaft, a pitching
//! platform).

use super::super::elements::{LaneProgram, ThrustSource, GROUND};
use super::super::lane::{sum_from_first, Lane};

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
    pub source: ThrustSource,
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

/// The blades' thrust shares and their hub moments (program::BladeThrust), in the lanes'
/// precision.
pub struct BladeThrust<L: Lane> {
    on: [usize; 2],
    pub group: usize,
    imbalance: L::Scalar,
    /// None: a uniform wind, every blade's weight 1 but blade 1's imbalance.
    shear: Option<(L::Scalar, L::Scalar)>,
    radius: L::Scalar,
}

/// M_y and M_z at the hub, N m, in OpenFAST's nonrotating shaft frame.
#[derive(Clone, Copy)]
pub struct HubMoment<L> {
    pub y: L,
    pub z: L,
}

impl<L: Lane> BladeThrust<L> {
    pub fn of(b: &crate::program::elements::BladeThrust) -> Self {
        let f = L::constant;
        BladeThrust {
            on: b.on.map(|d| d as usize),
            group: b.phase_group as usize,
            imbalance: f(b.imbalance),
            shear: (b.shear_power != 0.0).then(|| (f(b.shear_power), f(b.height_ratio))),
            radius: f(b.radius_m),
        }
    }

    pub fn new(p: &LaneProgram, i: usize) -> Self {
        Self::of(&p.blade_thrusts[i])
    }

    /// The hub moments of thrust `t` with blade 1 at azimuth (cos, sin): blades 2 and 3 at
    /// +120 and +240 degrees by the angle-addition identities, their weights
    /// (1 + h cos psi)^p as exp(p ln(1 + h cos psi)) (h < 1: validation keeps the argument
    /// positive).
    #[inline(always)]
    pub fn moments(&self, t: L, (cos, sin): (L, L)) -> HubMoment<L> {
        let f = L::lit;
        let (c120, s120) = (f(-0.5), f(0.75f64.sqrt()));
        let c = [cos, cos * c120 - sin * s120, cos * c120 + sin * s120];
        let s = [sin, sin * c120 + cos * s120, sin * c120 - cos * s120];
        let mut w = [L::one(); 3];
        if let Some((power, height)) = self.shear {
            for i in 0..3 {
                let arg = L::one() + L::splat(height) * c[i];
                w[i] = (L::splat(power) * arg.ln()).exp();
            }
        }
        w[0] = w[0] * (L::one() + L::splat(self.imbalance));
        let share = t * L::splat(self.radius) / (w[0] + w[1] + w[2]);
        HubMoment {
            y: share * (w[0] * c[0] + w[1] * c[1] + w[2] * c[2]),
            z: share * (w[0] * s[0] + w[1] * s[1] + w[2] * s[2]),
        }
    }

    /// Puts the moments on the tilt and yaw DOFs.
    #[inline(always)]
    pub fn apply(&self, t: L, angle: (L, L), q: &mut [L]) -> HubMoment<L> {
        let m = self.moments(t, angle);
        q[self.on[0]] = q[self.on[0]] - m.y;
        q[self.on[1]] = q[self.on[1]] + m.z;
        m
    }

    /// The DOFs the moments act on: tilt, yaw.
    pub fn on(&self) -> [usize; 2] {
        self.on
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An imbalance delta alone: a 1P moment of amplitude T r delta / (3 + delta) turning with
    /// blade 1 (the other two blades' shares cancel but for their common part); shear alone
    /// to first order in h: a steady tilt moment alpha h T r, and by symmetry no mean yaw moment
    /// (the test's own quadrature over the azimuth; 1e-12: the three shares are exact in f64).
    #[test]
    fn blade_thrust_moments_have_their_closed_forms() {
        let program = |imbalance: f64, alpha: f64, h: f64| crate::program::elements::BladeThrust {
            on: [0, 1],
            phase_group: 0,
            _pad: 0,
            imbalance,
            shear_power: 2.0 * alpha,
            height_ratio: h,
            radius_m: 42.0,
        };
        let (t, r, delta) = (7.0e5, 42.0, 0.03);
        let b = BladeThrust::<f64>::of(&program(delta, 0.0, 0.0));
        for k in 0..12 {
            let theta = k as f64 * 0.523_598_775_598_298_9;
            let m = b.moments(t, (theta.cos(), theta.sin()));
            let a = t * r * delta / (3.0 + delta);
            assert!(
                (m.y - a * theta.cos()).abs() < 1e-12 * t * r,
                "theta {theta}: {}",
                m.y
            );
            assert!(
                (m.z - a * theta.sin()).abs() < 1e-12 * t * r,
                "theta {theta}: {}",
                m.z
            );
        }
        // Shear: the mean over a revolution against alpha h T r, whose next terms are of
        // relative order h^2 (the odd powers of cos average out over three blades): 1e-6 here.
        let (alpha, h) = (0.2, 1e-3);
        let b = BladeThrust::<f64>::of(&program(0.0, alpha, h));
        let n = 360;
        let (mut my, mut mz) = (0.0, 0.0);
        for k in 0..n {
            let theta = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let m = b.moments(t, (theta.cos(), theta.sin()));
            my += m.y / n as f64;
            mz += m.z / n as f64;
        }
        assert!(
            (my / (alpha * h * t * r) - 1.0).abs() < 1e-5,
            "mean M_y {my}"
        );
        assert!(mz.abs() < 1e-12 * t * r, "mean M_z {mz}");
    }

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
