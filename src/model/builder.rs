//! The builder that assembly fills: DOFs, springs, meshes, phase groups, bearing supports,
//! unbalances and ball bearings with their names, and the helpers that add each element with its
//! damping, harmonics, friction and translations.

use crate::program::*;
use crate::scenario::gear::transverse_angles;
use crate::scenario::{MeshFriction, ParallelBending, ShaftSpring};
use std::f64::consts::PI;

pub(super) struct Builder {
    pub(super) dofs: Vec<Dof>,
    pub(super) dof_names: Vec<String>,
    pub(super) springs: Vec<Spring>,
    pub(super) spring_names: Vec<String>,
    pub(super) meshes: Vec<Mesh>,
    pub(super) mesh_names: Vec<String>,
    /// For each mesh: the DOFs whose relative speed counts its revolutions, and their name.
    pub(super) mesh_shafts: Vec<([u32; 2], [f64; 2], String)>,
    pub(super) groups: Vec<PhaseGroup>,
    /// The current mesh's stiffness harmonics as (sin, cos) fractions of its mean.
    pub(super) harmonics: Vec<(f64, f64)>,
    pub(super) mesh_damping_ratio: f64,
    /// Per spring: what it is, which sets its channel's unit and whether it has an LDD.
    pub(super) spring_kinds: Vec<SpringKind>,
    /// The current stage's static transmission error per mesh harmonic, m.
    pub(super) transmission_error: Vec<f64>,
    pub(super) unbalances: Vec<Unbalance>,
    pub(super) ball_bearings: Vec<BallBearing>,
    /// Each translating gear's rotation DOF and its x, y, z support springs (GROUND: none).
    pub(super) supports: Vec<(u32, [u32; 3])>,
}

/// What a spring stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum SpringKind {
    /// A torsional shaft: its torque (N m) has an LDD over the shaft's revolutions.
    Shaft,
    /// A bearing's support of a translating body: a force, N.
    Support,
    /// A floating platform's restoring stiffness and damping: a force (N) or moment (N m), no LDD.
    Restoring { force: bool },
}

impl SpringKind {
    pub(super) fn is_force(self) -> bool {
        matches!(
            self,
            SpringKind::Support | SpringKind::Restoring { force: true }
        )
    }
}

impl Builder {
    /// A spring of `kind` named `name`; returns its index.
    pub(super) fn spring(&mut self, name: String, spring: Spring, kind: SpringKind) -> u32 {
        self.springs.push(spring);
        self.spring_names.push(name);
        self.spring_kinds.push(kind);
        (self.springs.len() - 1) as u32
    }

    pub(super) fn dof(&mut self, name: String, inertia: f64, ratio: f64) -> u32 {
        self.dofs.push(Dof { inertia, ratio });
        self.dof_names.push(name);
        (self.dofs.len() - 1) as u32
    }

    pub(super) fn shaft(&mut self, name: String, a: u32, b: u32, s: &ShaftSpring) {
        let (ja, jb) = (self.dofs[a as usize].inertia, self.dofs[b as usize].inertia);
        let j_eq = ja * jb / (ja + jb);
        let damping = match (s.damping_nms_per_rad, s.damping_ratio) {
            (Some(c), _) => c,
            (None, Some(z)) => 2.0 * z * (s.stiffness_nm_per_rad * j_eq).sqrt(),
            (None, None) => 0.0,
        };
        self.springs.push(Spring::between(
            a,
            b,
            1.0,
            1.0,
            s.stiffness_nm_per_rad,
            damping,
        ));
        self.spring_names.push(name);
        self.spring_kinds.push(SpringKind::Shaft);
    }

    /// A mass-centre offset on gear `rot` translating in `x`, `y`: a phase group of its own
    /// angle (the gear's own once-per-revolution sine and cosine) and the rotating force. In a
    /// carrier's frame the angle is the gear's less the carrier's (`frame`), from `phase0`.
    pub(super) fn unbalance(
        &mut self,
        [rot, x, y]: [u32; 3],
        frame: Option<(u32, f64)>,
        mass_eccentricity_kgm: f64,
    ) {
        let group = self.groups.len() as u32;
        self.groups.push(match frame {
            None => PhaseGroup {
                dofs: [rot, rot],
                rate: [1.0, 0.0],
                initial_phase_rad: 0.0,
            },
            Some((carrier, phase0)) => PhaseGroup {
                dofs: [rot, carrier],
                rate: [1.0, -1.0],
                initial_phase_rad: phase0,
            },
        });
        self.unbalances.push(Unbalance {
            dofs: [rot, x, y],
            phase_group: group,
            mass_eccentricity_kgm,
        });
    }

    /// A linear bearing support on axis `axis` of `support`: a spring from translation `d` to
    /// ground, or to `to` scaled by `s_b` (a planet's pin on the turning carrier). Returns the
    /// spring's index.
    pub(super) fn support(
        &mut self,
        name: String,
        d: u32,
        to: u32,
        s_b: f64,
        support: &crate::scenario::BearingSupport,
        axis: usize,
    ) -> u32 {
        self.springs.push(Spring::between(
            d,
            to,
            1.0,
            s_b,
            support.stiffness_npm[axis],
            support.damping_nspm[axis],
        ));
        self.spring_names.push(name);
        self.spring_kinds.push(SpringKind::Support);
        (self.springs.len() - 1) as u32
    }

    /// Replaces mesh `mesh`'s projection; its damping stays the one set from its first terms.
    pub(super) fn set_terms(&mut self, mesh: usize, terms: &[(u32, f64)]) {
        let m = &mut self.meshes[mesh];
        m.dofs = [0; MAX_MESH_DOFS];
        m.g = [0.0; MAX_MESH_DOFS];
        for (j, &(d, g)) in terms.iter().enumerate() {
            m.dofs[j] = d;
            m.g[j] = g;
        }
    }

    /// Gives mesh `mesh`'s two gears translations x, y, z on linear bearing supports (springs to
    /// ground) and projects them on its line of action (paper 002, eq. 2): the transverse line of
    /// action n at 90 deg - alpha_t from the centre line, so that the deflection gains
    /// (u_pinion - u_wheel) . n, and the axial displacements through the base helix angle,
    /// (z_pinion - z_wheel) tan(beta_b). The mesh force along the transverse line of action
    /// then pushes the centres along n and axially by F tan(beta_b) (eq. 3). The mesh damping
    /// stays the torsional pair's, so that stiff bearings give back the torsional model.
    /// Returns the pinion's and the wheel's x and y DOFs and the direction of the line of action.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn translations(
        &mut self,
        mesh: usize,
        pinion: &str,
        wheel: &str,
        [pinion_rot, wheel_rot]: [u32; 2],
        bt: &ParallelBending,
        alpha_deg: f64,
        beta_deg: f64,
    ) -> ([u32; 4], f64) {
        let mut xy = [0u32; 4];
        let (alpha_t, beta_b) = transverse_angles(alpha_deg, beta_deg);
        let phi = bt.centre_line_angle_deg.to_radians() + 0.5 * PI - alpha_t;
        let projection = [phi.cos(), phi.sin(), beta_b.tan()];
        let mut terms = vec![];
        for (gear, rot, mass, support, sign) in [
            (
                pinion,
                pinion_rot,
                bt.pinion_mass_kg,
                &bt.pinion_bearing,
                1.0,
            ),
            (wheel, wheel_rot, bt.wheel_mass_kg, &bt.wheel_bearing, -1.0),
        ] {
            let mut springs = [GROUND; 3];
            // A spur pair has no axial coupling: its gears get no axial DOF.
            let axes = if beta_b == 0.0 { 2 } else { 3 };
            for (axis, label) in ["x", "y", "z"].iter().enumerate().take(axes) {
                // Translations take no part in the rigid rotation: ratio 0.
                let d = self.dof(format!("{gear}_{label}"), mass, 0.0);
                if axis < 2 {
                    xy[if sign > 0.0 { axis } else { 2 + axis }] = d;
                }
                springs[axis] = self.support(
                    format!("{gear}_bearing_{label}"),
                    d,
                    GROUND,
                    0.0,
                    support,
                    axis,
                );
                if projection[axis] != 0.0 {
                    terms.push((d, sign * projection[axis]));
                }
            }
            self.supports.push((rot, springs));
            if let Some(ball) = &support.ball {
                // The cage turns with its own phase: the gear's angle times the train ratio.
                let group = self.groups.len() as u32;
                self.groups.push(PhaseGroup {
                    dofs: [rot, rot],
                    rate: [ball.cage_ratio(), 0.0],
                    initial_phase_rad: 0.0,
                });
                self.ball_bearings.push(BallBearing {
                    springs: [springs[0], springs[1]],
                    phase_group: group,
                    n_balls: ball.balls,
                    contact_stiffness: ball.contact_stiffness_npm15,
                    radial_clearance_m: ball.radial_clearance_m,
                });
            }
        }
        let m = &mut self.meshes[mesh];
        let used = m.g.iter().take_while(|g| **g != 0.0).count();
        for (j, (d, g)) in terms.into_iter().enumerate() {
            m.dofs[used + j] = d;
            m.g[used + j] = g;
        }
        (xy, phi)
    }

    /// Sliding friction on mesh `mesh` of a parallel pair (paper 000): the contact point runs
    /// along the line of action once per base pitch p_b = 2 pi r_b1 / z_1, s from the pitch
    /// point; the friction arms are X_1 = r_b1 tan(alpha_t) + s and X_2 = r_b2 tan(alpha_t) - s,
    /// the sliding speed v_s = omega_1 X_1 - omega_2 X_2 (zero at the pitch point, where it
    /// changes sign), plus the centres' velocities across the line of action where the gears
    /// translate. One tooth pair carries the whole force (no load sharing over the contact
    /// ratio) and the friction acts in the transverse plane only.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn friction(
        &mut self,
        mesh: usize,
        [pinion, wheel]: [u32; 2],
        [rbp, rbw]: [f64; 2],
        zp: u32,
        alpha_deg: f64,
        beta_deg: f64,
        fr: &MeshFriction,
        across: Option<([u32; 4], f64)>,
    ) {
        let (alpha_t, _) = transverse_angles(alpha_deg, beta_deg);
        let mut terms = vec![
            (pinion, rbp * alpha_t.tan(), 1.0),
            (wheel, -rbw * alpha_t.tan(), 1.0),
        ];
        if let Some((xy, phi)) = across {
            // Across the line of action: n turned by +90 deg.
            let t = [-phi.sin(), phi.cos()];
            for (k, &d) in xy.iter().enumerate() {
                let sign = if k < 2 { 1.0 } else { -1.0 };
                terms.push((d, sign * t[k % 2], 0.0));
            }
        }
        self.mesh_friction(mesh, &terms, 2.0 * PI * rbp / zp as f64, fr);
    }

    /// Sliding friction on mesh `mesh` with the sliding speed sum_d omega_d (h0_d + s h1_d) over
    /// `terms` (DOF, h0, h1), s the contact's place on a base pitch `base_pitch`; a DOF the mesh
    /// does not push takes a free slot for the friction alone.
    pub(super) fn mesh_friction(
        &mut self,
        mesh: usize,
        terms: &[(u32, f64, f64)],
        base_pitch: f64,
        fr: &MeshFriction,
    ) {
        let m = &mut self.meshes[mesh];
        m.friction_coefficient = fr.coefficient;
        m.friction_speed_mps = fr.smoothing_speed_mps;
        m.base_pitch_m = base_pitch;
        for &(d, h0, h1) in terms {
            let j = (0..MAX_MESH_DOFS)
                .find(|&j| m.dofs[j] == d && m.g[j] != 0.0)
                .or_else(|| {
                    (0..MAX_MESH_DOFS).find(|&j| {
                        m.g[j] == 0.0 && m.friction_h0[j] == 0.0 && m.friction_h1[j] == 0.0
                    })
                })
                .expect("validation leaves a slot for every friction term");
            m.dofs[j] = d;
            m.friction_h0[j] = h0;
            m.friction_h1[j] = h1;
        }
    }

    /// A mesh on up to MAX_MESH_DOFS DOFs; `offset` is its phase within the group, in radians
    /// of mesh phase.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn mesh(
        &mut self,
        name: String,
        terms: &[(u32, f64)],
        group: u32,
        offset: f64,
        k: f64,
        backlash: f64,
        shaft: ([u32; 2], [f64; 2], String),
    ) {
        let mut dofs = [0u32; MAX_MESH_DOFS];
        let mut g = [0.0; MAX_MESH_DOFS];
        let mut inv_m = 0.0;
        for (j, &(d, coef)) in terms.iter().enumerate() {
            dofs[j] = d;
            g[j] = coef;
            inv_m += coef * coef / self.dofs[d as usize].inertia;
        }
        let mut sin_coef = [0.0; MAX_STIFFNESS_HARMONICS];
        let mut cos_coef = [0.0; MAX_STIFFNESS_HARMONICS];
        for (h, &(a, c)) in self.harmonics.iter().enumerate() {
            // a sin(h (phi + o)) + c cos(h (phi + o)) on the group's phase phi; with c = 0 the
            // terms c so and c co are zeros, which leave a sine-only profile's coefficients as
            // they were.
            let order = (h + 1) as f64;
            let (so, co) = ((order * offset).sin(), (order * offset).cos());
            sin_coef[h] = a * co - c * so;
            cos_coef[h] = a * so + c * co;
        }
        let damping = 2.0 * self.mesh_damping_ratio * (k / inv_m).sqrt();
        // The transmission error is folded on the mesh's phase offset as the stiffness is.
        let mut ste_sin_m = [0.0; MAX_STIFFNESS_HARMONICS];
        let mut ste_cos_m = [0.0; MAX_STIFFNESS_HARMONICS];
        for (h, a) in self.transmission_error.iter().enumerate() {
            let order = (h + 1) as f64;
            ste_sin_m[h] = a * (order * offset).cos();
            ste_cos_m[h] = a * (order * offset).sin();
        }
        self.meshes.push(Mesh {
            dofs,
            phase_group: group,
            _pad: 0,
            g,
            stiffness_mean: k,
            sin_coef,
            cos_coef,
            half_backlash: 0.5 * backlash,
            damping,
            friction_coefficient: 0.0,
            friction_speed_mps: 0.0,
            base_pitch_m: 0.0,
            phase_offset_rad: offset,
            friction_h0: [0.0; MAX_MESH_DOFS],
            friction_h1: [0.0; MAX_MESH_DOFS],
            ste_sin_m,
            ste_cos_m,
        });
        self.mesh_names.push(name);
        self.mesh_shafts.push(shaft);
    }
}
