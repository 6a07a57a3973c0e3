//! Where each continuous state of a lane lives in its state vector: the one place that knows.

use super::elements::LaneProgram;
use std::ops::Range;

/// psi[n], psi'[n], the reference speed's change within a chunk, one phase per phase group, the
/// generator's electrical angle, the electrical model's states, then each torque limiter's slip
/// angle and slip energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateLayout {
    pub n_dof: usize,
    pub n_phase_groups: usize,
    pub n_electrical: usize,
    pub n_torque_limiters: usize,
}

impl StateLayout {
    pub fn of(p: &LaneProgram) -> Self {
        StateLayout {
            n_dof: p.dofs.len(),
            n_phase_groups: p.phase_groups.len(),
            n_electrical: p.electrical.n_states as usize,
            n_torque_limiters: p.torque_limiters.len(),
        }
    }
    /// Deviation angle of DOF i from its rigid rotation.
    #[inline(always)]
    pub fn psi(&self, i: usize) -> usize {
        i
    }
    /// Its rate.
    #[inline(always)]
    pub fn psi_rate(&self, i: usize) -> usize {
        self.n_dof + i
    }
    /// The reference (rotor) speed's change since the chunk began.
    #[inline(always)]
    pub fn reference_speed(&self) -> usize {
        2 * self.n_dof
    }
    #[inline(always)]
    pub fn phase(&self, g: usize) -> usize {
        2 * self.n_dof + 1 + g
    }
    /// The angles kept wrapped in [0, 2 pi): the phases and the electrical angle after them.
    pub fn wrapped_angles(&self) -> Range<usize> {
        self.phase(0)..self.electrical_angle() + 1
    }
    #[inline(always)]
    pub fn electrical_angle(&self) -> usize {
        2 * self.n_dof + 1 + self.n_phase_groups
    }
    #[inline(always)]
    pub fn electrical(&self, j: usize) -> usize {
        self.electrical_angle() + 1 + j
    }
    /// Torque limiter i's slip angle, rad.
    #[inline(always)]
    pub fn slip_angle(&self, i: usize) -> usize {
        self.electrical(self.n_electrical) + 2 * i
    }
    /// Torque limiter i's dissipated energy, J.
    #[inline(always)]
    pub fn slip_energy(&self, i: usize) -> usize {
        self.slip_angle(i) + 1
    }
    pub fn len(&self) -> usize {
        self.slip_angle(self.n_torque_limiters)
    }
    pub fn is_empty(&self) -> bool {
        false
    }
}

impl LaneProgram {
    /// Number of continuous states per lane: psi and psi' per DOF, the reference speed, one phase
    /// per phase group, the generator's electrical angle, then the electrical model's states.
    pub fn n_state(&self) -> usize {
        StateLayout::of(self).len()
    }
}
