//! A gear's mass-centre offset: the centrifugal force m e omega^2 turning with the gear.

use super::super::elements::LaneProgram;
use super::super::lane::Lane;

pub struct Unbalance<L: Lane> {
    /// Rotation, x and y DOFs of the gear and the phase group of its own angle.
    pub rotation: usize,
    pub x: usize,
    pub y: usize,
    pub group: usize,
    mass_eccentricity: L::Scalar,
}

impl<L: Lane> Unbalance<L> {
    pub fn new(p: &LaneProgram, i: usize) -> Self {
        let u = &p.unbalances[i];
        Unbalance {
            rotation: u.dofs[0] as usize,
            x: u.dofs[1] as usize,
            y: u.dofs[2] as usize,
            group: u.phase_group as usize,
            mass_eccentricity: L::constant(u.mass_eccentricity_kgm),
        }
    }

    /// Adds the force at gear speed `omega` and gear angle (cos, sin) to `q`.
    #[inline(always)]
    pub fn apply(&self, omega: L, (cos, sin): (L, L), q: &mut [L]) {
        let f = L::splat(self.mass_eccentricity) * omega * omega;
        q[self.x] = q[self.x] + f * cos;
        q[self.y] = q[self.y] + f * sin;
    }
}
