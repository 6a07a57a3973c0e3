//! Linear springs and dampers between DOFs: shafts, couplings, gear supports, planet pins.

use super::super::elements::{LaneProgram, GROUND};
use super::super::lane::{sum_from_first, Lane};

/// A spring on two DOFs (a, b or ground), the common case kept in its own body, or on more (a
/// planet's pin on a translating carrier) as its stretch's (DOF, coefficient) terms.
pub enum Spring<L: Lane> {
    Two {
        a: usize,
        b: Option<usize>,
        s_a: L::Scalar,
        s_b: L::Scalar,
        k: L::Scalar,
        c: L::Scalar,
    },
    Many {
        terms: Vec<(usize, L::Scalar)>,
        k: L::Scalar,
        c: L::Scalar,
    },
}

impl<L: Lane> Spring<L> {
    pub fn new(p: &LaneProgram, i: usize) -> Self {
        let f = L::constant;
        let s = &p.springs[i];
        // A ball bearing's contacts stand in for its springs' stiffness; a torque limiter
        // carries its spring's whole load.
        let balls = p.ball_bearing_of_spring(i).is_some();
        let limited = p.torque_limiter_of_spring(i).is_some();
        let k = f(if balls || limited { 0.0 } else { s.stiffness });
        let c = f(if limited { 0.0 } else { s.damping });
        if s.s_c.iter().all(|c| *c == 0.0) {
            let b = (s.b != GROUND).then_some(s.b as usize);
            Spring::Two {
                a: s.a as usize,
                b,
                s_a: f(s.s_a),
                s_b: f(s.s_b),
                k,
                c,
            }
        } else {
            Spring::Many {
                terms: s.terms().into_iter().map(|(d, g)| (d, f(g))).collect(),
                k,
                c,
            }
        }
    }

    /// The spring's load k stretch + c stretch rate, applied to the generalised forces `q`.
    #[inline(always)]
    pub fn load(&self, psi: &[L], psid: &[L], q: &mut [L]) -> L {
        let s = L::splat;
        match *self {
            Spring::Two {
                a,
                b,
                s_a,
                s_b,
                k,
                c,
            } => {
                let (sa, sb, k, c) = (s(s_a), s(s_b), s(k), s(c));
                let load = match b {
                    Some(b) => {
                        let stretch = sa * psi[a] - sb * psi[b];
                        let rate = sa * psid[a] - sb * psid[b];
                        let load = k * stretch + c * rate;
                        q[b] = q[b] + sb * load;
                        load
                    }
                    None => k * sa * psi[a] + c * sa * psid[a],
                };
                q[a] = q[a] - sa * load;
                load
            }
            Spring::Many { ref terms, k, c } => {
                let stretch = sum_from_first(terms, |(d, g)| s(g) * psi[d]);
                let rate = sum_from_first(terms, |(d, g)| s(g) * psid[d]);
                let load = s(k) * stretch + s(c) * rate;
                for &(d, g) in terms {
                    q[d] = q[d] - s(g) * load;
                }
                load
            }
        }
    }
}
