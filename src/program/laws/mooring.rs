//! A floating platform's mooring lines as a non-linear restoring force on one of its
//! translations: the force-displacement table of an offline catenary analysis (paper 002,
//! section 2 and table 2), interpolated linearly.

use super::super::elements::LaneProgram;
use super::super::lane::Lane;

pub struct Mooring<L: Lane> {
    pub dof: usize,
    x0: L::Scalar,
    f0: L::Scalar,
    k0: L::Scalar,
    hinges: Vec<(L::Scalar, L::Scalar)>,
}

impl<L: Lane> Mooring<L> {
    pub fn new(p: &LaneProgram, i: usize) -> Self {
        Self::of(&p.moorings[i])
    }

    pub fn of(m: &super::super::elements::Mooring) -> Self {
        let f = L::constant;
        Mooring {
            dof: m.dof as usize,
            x0: f(m.x0_m),
            f0: f(m.f0_n),
            k0: f(m.k0_npm),
            hinges: (0..m.n_hinges as usize)
                .map(|h| (f(m.hinge_m[h]), f(m.hinge_dk_npm[h])))
                .collect(),
        }
    }

    /// The table's force at displacement `x`, as the hinge sum (program::Mooring): every
    /// interior point adds its change of slope beyond it, so no lane branches on its segment.
    #[inline(always)]
    pub fn force(&self, x: L) -> L {
        let s = L::splat;
        let mut force = s(self.f0) + s(self.k0) * (x - s(self.x0));
        for &(xh, dk) in &self.hinges {
            force = force + s(dk) * (x - s(xh)).max(L::zero());
        }
        force
    }
}

impl super::super::elements::Mooring {
    /// The force at x, in f64: the law itself.
    pub fn force_at(&self, x: f64) -> f64 {
        Mooring::<f64>::of(self).force(x)
    }
}
