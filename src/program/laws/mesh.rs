//! Gear meshes (paper 002, eq. 2): the line-of-action deflection less the static transmission
//! error, the stiffness k(phi) over the mesh phase, backlash with its counter-flank contact,
//! contact damping and smoothed Coulomb tooth friction.

use super::super::elements::{LaneProgram, MAX_STIFFNESS_HARMONICS};
use super::super::lane::{sum_from_first, Lane};

pub struct Mesh<L: Lane> {
    terms: Vec<(usize, L::Scalar)>,
    /// Friction: (DOF, h0, h1) of the sliding speed, coefficient, 1 / smoothing speed, base
    /// pitch, phase offset in turns; `friction` is empty without it.
    friction: Vec<(usize, L::Scalar, L::Scalar)>,
    mu: L::Scalar,
    inv_slide: L::Scalar,
    base_pitch: L::Scalar,
    offset_turns: L::Scalar,
    /// Static transmission error: (harmonic, sin coefficient, cos coefficient), non-zero ones.
    ste: Vec<(usize, L::Scalar, L::Scalar)>,
    pub group: usize,
    k: L::Scalar,
    sin_coef: [L::Scalar; MAX_STIFFNESS_HARMONICS],
    cos_coef: [L::Scalar; MAX_STIFFNESS_HARMONICS],
    half_backlash: L::Scalar,
    damping: L::Scalar,
}

/// What a mesh hands the channels: its force and its deflection beyond the backlash (negative:
/// counter-flank contact).
#[derive(Clone, Copy)]
pub struct MeshLoad<L> {
    pub force: L,
    pub over: L,
}

impl<L: Lane> Mesh<L> {
    pub fn new(p: &LaneProgram, i: usize) -> Self {
        let f = L::constant;
        let m = &p.meshes[i];
        Mesh {
            terms: m.terms().map(|(d, g)| (d, f(g))).collect(),
            friction: m
                .friction_terms()
                .into_iter()
                .map(|(d, h0, h1)| (d, f(h0), f(h1)))
                .collect(),
            mu: f(m.friction_coefficient),
            inv_slide: f(if m.friction_speed_mps > 0.0 {
                1.0 / m.friction_speed_mps
            } else {
                0.0
            }),
            base_pitch: f(m.base_pitch_m),
            ste: m
                .ste_terms()
                .into_iter()
                .map(|(h, a, b)| (h, f(a), f(b)))
                .collect(),
            offset_turns: f(m.phase_offset_rad / std::f64::consts::TAU),
            group: m.phase_group as usize,
            k: f(m.stiffness_mean),
            sin_coef: m.sin_coef.map(f),
            cos_coef: m.cos_coef.map(f),
            half_backlash: f(m.half_backlash),
            damping: f(m.damping),
        }
    }

    /// The mesh's force, applied to `q`. `phase` is its phase group's angle, `harm_sin` and
    /// `harm_cos` that angle's harmonics, `omega` the DOFs' absolute speeds.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn load(
        &self,
        psi: &[L],
        psid: &[L],
        omega: &[L],
        phase: L,
        harm_sin: &[L; MAX_STIFFNESS_HARMONICS],
        harm_cos: &[L; MAX_STIFFNESS_HARMONICS],
        n_harm: usize,
        q: &mut [L],
    ) -> MeshLoad<L> {
        let s = L::splat;
        let mut delta = sum_from_first(&self.terms, |(d, gj)| s(gj) * psi[d]);
        let rate = sum_from_first(&self.terms, |(d, gj)| s(gj) * psid[d]);
        if !self.ste.is_empty() {
            // The teeth deflect by delta less the transmission error on the mesh phase.
            let e = sum_from_first(&self.ste, |(h, a, b)| {
                s(a) * harm_sin[h] + s(b) * harm_cos[h]
            });
            delta = delta - e;
        }
        let mut kf = L::one();
        for h in 0..n_harm {
            kf = kf + (s(self.sin_coef[h]) * harm_sin[h] + s(self.cos_coef[h]) * harm_cos[h]);
        }
        let (b, k, c) = (s(self.half_backlash), s(self.k), s(self.damping));
        let over = (delta - b).max(L::zero()) + (delta + b).min(L::zero());
        let damp = L::select(over.ne(L::zero()), c * rate, L::zero());
        let force = k * kf * over + damp;
        for &(d, gj) in &self.terms {
            q[d] = q[d] - s(gj) * force;
        }
        if !self.friction.is_empty() {
            // The contact point's distance from the pitch point, a sawtooth over one base
            // pitch per mesh cycle; then the sliding speed and the smoothed Coulomb force.
            let u = phase * L::lit(1.0 / std::f64::consts::TAU) + s(self.offset_turns);
            let sc = s(self.base_pitch) * (u - u.floor() - L::lit(0.5));
            let vs = sum_from_first(&self.friction, |(d, h0, h1)| {
                omega[d] * (s(h0) + sc * s(h1))
            });
            let x = vs * s(self.inv_slide);
            let ff = s(self.mu) * force.abs() * (x / (L::one() + x.abs()));
            for &(d, h0, h1) in &self.friction {
                q[d] = q[d] - ff * (s(h0) + sc * s(h1));
            }
        }
        MeshLoad { force, over }
    }
}
