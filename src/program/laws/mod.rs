//! The program's laws, written once, generic over the lane arithmetic (program::lane): every
//! force element in its own file with its precomputed constants, and here the right-hand side
//! that assembles them and the channels read from it. The CPU backend runs `Laws` on its lane
//! blocks; the GPU backend traces the same functions into WGSL, so both compute the same
//! operations in the same order.

pub mod aero;
pub mod ball;
pub mod bearing;
pub mod controller;
pub mod events;
pub mod generator;
pub mod hub;
pub mod mesh;
pub mod mooring;
pub mod spring;
pub mod torque_limiter;
pub mod unbalance;

pub use aero::{
    aero_torque, aero_torque_and_thrust, aero_torque_tapered, cq_feather_taper, cq_heier, cq_table,
};
pub use ball::ball_contacts;
pub use bearing::bearing_equivalent_load;
pub use controller::{
    controller_sample, controller_step, torque_region, torque_schedule, tracking_sample, Command,
    ControllerState,
};
pub use events::{
    connect_step_at_speed, event_factors, event_factors_fixed_until, stopped, EventFactors,
    EventWindows,
};
pub use generator::dfig_rotor_current_reference;

use super::elements::*;
use super::lane::Lane;
use super::state::StateLayout;
use super::trig::{next_harmonic, sin_cos};

/// The program's laws with their constants in the lanes' precision.
pub struct Laws<L: Lane> {
    pub h: Header,
    pub ctl: Controller,
    pub layout: StateLayout,
    ratio: Vec<L::Scalar>,
    inv_inertia: Vec<L::Scalar>,
    springs: Vec<spring::Spring<L>>,
    meshes: Vec<mesh::Mesh<L>>,
    unbalances: Vec<unbalance::Unbalance<L>>,
    balls: Vec<ball::Ball<L>>,
    limiters: Vec<torque_limiter::TorqueLimiter<L>>,
    bearing_loads: Vec<BearingLoad>,
    body_forces: Vec<(usize, L::Scalar)>,
    thrust: Option<hub::Thrust<L>>,
    blade_thrust: Option<hub::BladeThrust<L>>,
    /// (DOF, coefficient) of the main shaft's torque on a floating platform.
    torque_reaction: Vec<(usize, L::Scalar)>,
    gyroscopics: Vec<hub::Gyroscopic<L>>,
    moorings: Vec<mooring::Mooring<L>>,
    /// (excitation slot, DOF, coefficient): hub loads read from the lane's series.
    input_loads: Vec<(usize, usize, L::Scalar)>,
    /// DOFs whose position a channel reads (ChannelKind::DofPosition).
    position_dofs: Vec<usize>,
    /// DOFs stored relative to a platform's rigid motion, with the platform DOFs they follow.
    follows: Vec<(usize, Vec<(usize, L::Scalar)>)>,
    groups: Vec<([usize; 2], [L::Scalar; 2])>,
    cq: Box<L::Table>,
    ripple: generator::Ripple,
    generator: generator::Generator<L>,
    pub n_harm: usize,
}

/// Values held over a step: the controller's outputs, the lane's ripple coefficients and event
/// factors.
#[derive(Clone)]
pub struct Held<L> {
    pub torque: L,
    pub pitch: L,
    /// The Cq table's taper to feather at the held pitch (aero::cq_feather_taper).
    pub cq_taper: L,
    pub ripple_cos: Vec<L>,
    pub ripple_sin: Vec<L>,
    pub ripple_ref_inv: L,
    /// The reference speed at the start of the chunk; the state holds only the change since.
    pub rotor_speed_base: L,
    /// This step's event factors: generator connection (0 to 1), grid voltage (per unit),
    /// brake engagement (0 to 1).
    pub connection: L,
    pub voltage: L,
    pub brake: L,
}

/// Quantities of the stage that channels are read from.
#[derive(Clone)]
pub struct Record<L> {
    pub omega: Vec<L>,
    pub spring: Vec<L>,
    pub mesh: Vec<L>,
    pub aero: L,
    pub gen: L,
    pub wind: L,
    pub brake: L,
    /// Each mesh's deflection beyond the backlash (negative: counter-flank contact).
    pub over: Vec<L>,
    /// Each torque limiter's slip angle and dissipated energy.
    pub slip_angle: Vec<L>,
    pub slip_energy: Vec<L>,
    pub thrust: L,
    /// The gyroscopic moment about the shaft's normal and lateral axes.
    pub gyroscopic: [L; 2],
    /// Positions of the DOFs a channel reads (the others stay zero).
    pub position: Vec<L>,
    pub mooring: Vec<L>,
    /// The hub loads read from the series (ChannelKind::HubLoad).
    pub hub: [L; 5],
}

/// Scratch space of one right-hand-side evaluation.
pub struct Scratch<L: Lane> {
    omega: Vec<L>,
    q: Vec<L>,
    harm_sin: Vec<[L; MAX_STIFFNESS_HARMONICS]>,
    harm_cos: Vec<[L; MAX_STIFFNESS_HARMONICS]>,
    /// The Cq table's last cell, kept over stages and steps, and the Ct table's.
    cq_cell: L::CellCache,
    ct_cell: L::CellCache,
}

impl<L: Lane> Laws<L> {
    pub fn new(p: &LaneProgram) -> Self {
        let f = L::constant;
        Laws {
            h: p.header,
            ctl: p.controller,
            layout: StateLayout::of(p),
            ratio: p.dofs.iter().map(|d| f(d.ratio)).collect(),
            inv_inertia: p.dofs.iter().map(|d| f(1.0 / d.inertia)).collect(),
            springs: (0..p.springs.len())
                .map(|i| spring::Spring::new(p, i))
                .collect(),
            meshes: (0..p.meshes.len()).map(|i| mesh::Mesh::new(p, i)).collect(),
            unbalances: (0..p.unbalances.len())
                .map(|i| unbalance::Unbalance::new(p, i))
                .collect(),
            balls: (0..p.ball_bearings.len())
                .map(|i| ball::Ball::new(p, i))
                .collect(),
            limiters: (0..p.torque_limiters.len())
                .map(|i| torque_limiter::TorqueLimiter::new(p, i))
                .collect(),
            bearing_loads: p.bearing_loads.clone(),
            body_forces: p
                .body_forces
                .iter()
                .map(|b| (b.dof as usize, f(b.force)))
                .collect(),
            thrust: (!p.thrusts.is_empty()).then(|| hub::Thrust::new(p, 0)),
            blade_thrust: (!p.blade_thrusts.is_empty()).then(|| hub::BladeThrust::new(p, 0)),
            torque_reaction: p
                .torque_reactions
                .iter()
                .flat_map(|r| r.dofs.into_iter().zip(r.coef))
                .filter(|(d, c)| *d != GROUND && *c != 0.0)
                .map(|(d, c)| (d as usize, f(c)))
                .collect(),
            gyroscopics: (0..p.gyroscopics.len())
                .map(|i| hub::Gyroscopic::new(p, i))
                .collect(),
            moorings: (0..p.moorings.len())
                .map(|i| mooring::Mooring::new(p, i))
                .collect(),
            input_loads: p
                .input_loads
                .iter()
                .map(|l| (l.slot as usize, l.dof as usize, f(l.coef)))
                .collect(),
            follows: p
                .follows
                .iter()
                .map(|fl| {
                    (
                        fl.dof as usize,
                        fl.terms().map(|(d, c)| (d, f(c))).collect(),
                    )
                })
                .collect(),
            position_dofs: p
                .channels
                .iter()
                .filter(|c| c.kind == ChannelKind::DofPosition)
                .map(|c| c.index as usize)
                .collect(),
            groups: p
                .phase_groups
                .iter()
                .map(|g| ([g.dofs[0] as usize, g.dofs[1] as usize], g.rate.map(f)))
                .collect(),
            cq: L::table(&p.cq_table),
            ripple: generator::Ripple::new(&p.header),
            generator: generator::Generator::new(&p.electrical, p.header.pole_pairs),
            n_harm: p.n_stiffness_harmonics(),
        }
    }

    pub fn n_dof(&self) -> usize {
        self.layout.n_dof
    }
    pub fn n_state(&self) -> usize {
        self.layout.len()
    }
    pub fn n_mesh(&self) -> usize {
        self.meshes.len()
    }
    pub fn n_ripple(&self) -> usize {
        self.ripple.steps.len()
    }
    /// DOF i's gear ratio to the reference.
    pub fn ratio(&self, i: usize) -> L::Scalar {
        self.ratio[i]
    }

    pub fn record(&self) -> Record<L> {
        let z = L::zero();
        Record {
            omega: vec![z; self.n_dof()],
            spring: vec![z; self.springs.len()],
            mesh: vec![z; self.meshes.len()],
            aero: z,
            gen: z,
            wind: z,
            brake: z,
            over: vec![z; self.meshes.len()],
            slip_angle: vec![z; self.limiters.len()],
            slip_energy: vec![z; self.limiters.len()],
            thrust: z,
            gyroscopic: [z; 2],
            position: vec![z; self.n_dof()],
            mooring: vec![z; self.moorings.len()],
            hub: [z; 5],
        }
    }

    pub fn scratch(&self) -> Scratch<L> {
        let z = L::zero();
        let g = self.groups.len();
        Scratch {
            omega: vec![z; self.n_dof()],
            q: vec![z; self.n_dof()],
            harm_sin: vec![[z; MAX_STIFFNESS_HARMONICS]; g],
            harm_cos: vec![[z; MAX_STIFFNESS_HARMONICS]; g],
            cq_cell: L::CellCache::default(),
            ct_cell: L::CellCache::default(),
        }
    }

    /// dx/dt at state x (StateLayout), excitation `ex` (wind, rotor torque, generator demand)
    /// and the values held over the step; with RECORD, the stage's channel sources go to `rec`.
    #[inline(always)]
    pub fn rhs<const RECORD: bool>(
        &self,
        x: &[L],
        dx: &mut [L],
        ex: &[L; EXCITATION_CHANNELS],
        held: &Held<L>,
        s: &mut Scratch<L>,
        rec: &mut Record<L>,
    ) {
        let lay = &self.layout;
        let n = lay.n_dof;
        let g = self.groups.len();
        let (psi, psid) = (&x[..n], &x[n..2 * n]);
        let wref = held.rotor_speed_base + x[lay.reference_speed()];
        let theta_e = x[lay.electrical_angle()];
        for i in 0..n {
            s.omega[i] = L::splat(self.ratio[i]) * wref + psid[i];
            s.q[i] = L::zero();
        }
        for (si, spring) in self.springs.iter().enumerate() {
            let load = spring.load(psi, psid, &mut s.q);
            if RECORD {
                rec.spring[si] = load;
            }
        }
        // A following body's bearings push the platform back: -coef times what they put on the
        // body, here where its generalised force holds only the springs' (the weight, thrust and
        // gyroscopic moment come after and stay on the body).
        for (d, platform) in &self.follows {
            for &(p, c) in platform {
                s.q[p] = s.q[p] - L::splat(c) * s.q[*d];
            }
        }
        for (i, t) in self.limiters.iter().enumerate() {
            // In series with its spring, whose own law the assembly leaves without stiffness.
            let (phi, energy) = (x[lay.slip_angle(i)], x[lay.slip_energy(i)]);
            let slip = t.load(psi, psid, phi, &mut s.q);
            dx[lay.slip_angle(i)] = slip.slip_rate;
            dx[lay.slip_energy(i)] = slip.power;
            if RECORD {
                rec.spring[t.spring] = slip.torque;
                rec.slip_angle[i] = phi;
                rec.slip_energy[i] = energy;
            }
        }
        // One sine and cosine per phase group; higher orders by the angle-addition recurrence.
        for gi in 0..g {
            let (s1, c1) = sin_cos(x[lay.phase(gi)]);
            let (mut ps, mut pc) = (s1, c1);
            for h in 0..self.n_harm {
                s.harm_sin[gi][h] = ps;
                s.harm_cos[gi][h] = pc;
                (ps, pc) = next_harmonic((ps, pc), (s1, c1));
            }
        }
        for b in &self.balls {
            let cage = (s.harm_cos[b.group][0], s.harm_sin[b.group][0]);
            let (lx, ly) = b.load(psi[b.x], psi[b.y], cage);
            s.q[b.x] = s.q[b.x] - lx;
            s.q[b.y] = s.q[b.y] - ly;
            if RECORD {
                // The support's load is the contacts' and the springs' damping together.
                rec.spring[b.springs[0]] = rec.spring[b.springs[0]] + lx;
                rec.spring[b.springs[1]] = rec.spring[b.springs[1]] + ly;
            }
        }
        for (mi, m) in self.meshes.iter().enumerate() {
            let load = m.load(
                psi,
                psid,
                &s.omega,
                x[lay.phase(m.group)],
                &s.harm_sin[m.group],
                &s.harm_cos[m.group],
                self.n_harm,
                &mut s.q,
            );
            if RECORD {
                rec.mesh[mi] = load.force;
                rec.over[mi] = load.over;
            }
        }
        for u in &self.unbalances {
            let angle = (s.harm_cos[u.group][0], s.harm_sin[u.group][0]);
            u.apply(s.omega[u.rotation], angle, &mut s.q);
        }
        for &(d, force) in &self.body_forces {
            s.q[d] = s.q[d] + L::splat(force);
        }
        for &(slot, d, c) in &self.input_loads {
            s.q[d] = s.q[d] + L::splat(c) * ex[slot];
        }
        for (i, m) in self.moorings.iter().enumerate() {
            let force = m.force(psi[m.dof]);
            s.q[m.dof] = s.q[m.dof] - force;
            if RECORD {
                rec.mooring[i] = force;
            }
        }
        for g in &self.gyroscopics {
            // The body's DOFs do not follow the rotor: their stored rates, with the platform's
            // where they follow it, make its absolute rates (program::Gyroscopic).
            let moment = g.apply(wref, psid, &mut s.q);
            if RECORD {
                rec.gyroscopic = [moment.about_normal, moment.about_lateral];
            }
        }
        let gen = self.h.generator_dof as usize;
        let wind = ex[0];
        let aero = match (&self.thrust, self.h.aero_model == RotorAero::Input) {
            (_, true) => ex[1],
            (None, false) => aero_torque_tapered(
                &self.h,
                &*self.cq,
                wref,
                wind,
                held.pitch,
                held.cq_taper,
                &mut s.cq_cell,
            ),
            (Some(thrust), false) => {
                let (torque, t) = aero_torque_and_thrust(
                    &self.h,
                    &*self.cq,
                    wref,
                    wind,
                    held.pitch,
                    held.cq_taper,
                    &mut s.cq_cell,
                    &mut s.ct_cell,
                    thrust.source,
                );
                thrust.apply(t, &mut s.q);
                if RECORD {
                    rec.thrust = t;
                }
                if let Some(b) = &self.blade_thrust {
                    let angle = (s.harm_cos[b.group][0], s.harm_sin[b.group][0]);
                    let m = b.apply(t, angle, &mut s.q);
                    if RECORD {
                        rec.hub[3] = m.y;
                        rec.hub[4] = m.z;
                    }
                }
                torque
            }
        };
        let ripple = self
            .ripple
            .torque(theta_e, &held.ripple_cos, &held.ripple_sin);
        let demand = if self.h.generator_demand == GeneratorDemand::Series {
            ex[2]
        } else {
            held.torque
        };
        let demand = generator::demand_with_ripple(demand, held.ripple_ref_inv, ripple);
        let w_gen = s.omega[gen];
        let el0 = lay.electrical(0);
        let (el, d_el) = (&x[el0..], &mut dx[el0..]);
        let gen_torque =
            self.generator.torque(w_gen, demand, held.voltage, el, d_el) * held.connection;
        let brake = self.generator.brake(w_gen, held.brake);
        // What the rotor's DOF has so far is the drivetrain's torque on it: its reaction goes to
        // the housing (program::TorqueReaction).
        if !self.torque_reaction.is_empty() {
            let shaft = -s.q[0];
            for &(d, c) in &self.torque_reaction {
                s.q[d] = s.q[d] + L::splat(c) * shaft;
            }
        }
        s.q[0] = s.q[0] + aero;
        s.q[gen] = s.q[gen] - gen_torque;
        s.q[gen] = s.q[gen] - brake;

        let alpha = s.q[0] * L::splat(self.inv_inertia[0]);
        dx[lay.reference_speed()] = alpha;
        dx[lay.psi(0)] = L::zero();
        dx[lay.psi_rate(0)] = L::zero();
        for i in 1..n {
            dx[lay.psi(i)] = psid[i];
        }
        for i in 1..n {
            let (inv_j, r) = (L::splat(self.inv_inertia[i]), L::splat(self.ratio[i]));
            dx[lay.psi_rate(i)] = s.q[i] * inv_j - r * alpha;
        }
        for (d, platform) in &self.follows {
            let a = lay.psi_rate(*d);
            for &(p, c) in platform {
                dx[a] = dx[a] - L::splat(c) * (s.q[p] * L::splat(self.inv_inertia[p]));
            }
        }
        for (gi, (dofs, rate)) in self.groups.iter().enumerate() {
            let (r0, r1) = (L::splat(rate[0]), L::splat(rate[1]));
            dx[lay.phase(gi)] = r0 * s.omega[dofs[0]] + r1 * s.omega[dofs[1]];
        }
        dx[lay.electrical_angle()] = L::lit(self.h.pole_pairs) * s.omega[gen];
        if RECORD {
            rec.omega.clone_from(&s.omega);
            rec.aero = aero;
            rec.gen = gen_torque;
            rec.brake = brake;
            rec.wind = wind;
            if !self.input_loads.is_empty() {
                rec.hub = std::array::from_fn(|i| ex[EXC_THRUST as usize + i]);
            }
            for &d in &self.position_dofs {
                rec.position[d] = psi[d];
            }
        }
    }

    /// A support spring's load as recorded: with a ball bearing's contacts where it has them.
    fn support(&self, rec: &Record<L>, spring: u32) -> L {
        if spring == GROUND {
            L::zero()
        } else {
            rec.spring[spring as usize]
        }
    }

    /// Channel `c`'s value from the recorded stage.
    #[inline(always)]
    pub fn channel(&self, c: &Channel, rec: &Record<L>, held: &Held<L>) -> L {
        let scale = L::lit(c.scale);
        let i = c.index as usize;
        let q = match c.kind {
            ChannelKind::DofSpeed => rec.omega[i],
            ChannelKind::SpringLoad => rec.spring[i],
            ChannelKind::MeshForce => rec.mesh[i],
            ChannelKind::AeroTorque => rec.aero,
            ChannelKind::GeneratorTorque => rec.gen,
            ChannelKind::WindSpeed => rec.wind,
            ChannelKind::Pitch => held.pitch,
            ChannelKind::BrakeTorque => rec.brake,
            ChannelKind::GeneratorShaftTorque => rec.gen + rec.brake,
            ChannelKind::GridVoltage => held.voltage,
            ChannelKind::SlipAngle => rec.slip_angle[i],
            ChannelKind::SlipEnergy => rec.slip_energy[i],
            ChannelKind::Thrust => rec.thrust,
            ChannelKind::GyroscopicMoment => rec.gyroscopic[i],
            ChannelKind::DofPosition => rec.position[i],
            ChannelKind::MooringForce => rec.mooring[i],
            ChannelKind::HubLoad => rec.hub[i],
            ChannelKind::GeneratorPower => {
                return scale * rec.gen * rec.omega[self.h.generator_dof as usize];
            }
            ChannelKind::BearingLoad => {
                let b = &self.bearing_loads[i];
                let [fx, fy, fz] = b.springs.map(|sp| self.support(rec, sp));
                bearing_equivalent_load(b, fx, fy, fz)
            }
        };
        scale * q
    }
}
