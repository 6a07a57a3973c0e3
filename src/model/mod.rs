//! Drivetrain topologies assembled into a LaneProgram: rotor, main shaft, planetary and parallel
//! stages with their meshes, output shafts, coupling and generator.

pub mod campbell;
mod loads;
pub mod modal;

use crate::error::{Error, Result};
use crate::excitation::aero::AeroSurface;
use crate::excitation::controller::controller_program;
use crate::program::*;
use crate::scenario::{MeshFriction, ParallelBending, ShaftSpring, Stage, Study};
use std::f64::consts::PI;

/// What a channel is called and in which unit it is written.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    pub name: String,
    pub unit: String,
}

/// What an LDD describes.
#[derive(Debug, Clone, PartialEq)]
pub struct LddInfo {
    pub component: String,
    pub quantity: String,
    pub unit: String,
    /// The shaft whose revolutions are counted (relative to its carrier for planets).
    pub shaft: String,
}

/// One gear of a mesh, as the ISO 6336 rating sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct GearInMesh {
    /// The gear's component name (`stage1_sun`, `stage1_planet2`, `hss_pinion`, ...).
    pub name: String,
    pub teeth: u32,
    /// Its revolutions relative to its carrier per revolution the mesh's LDD counts.
    pub revolutions_per_ldd_revolution: f64,
    pub base_radius_m: f64,
}

/// What the gear rating needs of one mesh: its LDD and both gears' geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshGearing {
    pub mesh: String,
    pub ldd: usize,
    /// The pinion (the smaller gear of an external mesh, the planet of an internal one), then
    /// the wheel.
    pub gears: [GearInMesh; 2],
    pub normal_module_m: f64,
    pub pressure_angle_deg: f64,
    pub helix_angle_deg: f64,
    pub face_width_m: f64,
    /// A ring gear mesh: the flank curvatures subtract, (u - 1)/u in the contact stress.
    pub internal: bool,
}

/// A bearing whose equivalent dynamic load is a channel (static reactions of its shaft to its
/// stage's mesh force) with an LDD over its shaft's revolutions.
#[derive(Debug, Clone, PartialEq)]
pub struct BearingRating {
    pub name: String,
    pub channel: usize,
    pub ldd: usize,
    pub dynamic_rating_n: f64,
    pub life_exponent: f64,
    /// P over the mesh force: the static reaction and the X, Y of P = X F_r + Y F_a.
    pub load_per_mesh_force: f64,
}

/// A LaneProgram with the names the assembly gave its parts.
#[derive(Debug, Clone)]
pub struct Assembled {
    pub program: LaneProgram,
    pub dof_names: Vec<String>,
    pub spring_names: Vec<String>,
    pub mesh_names: Vec<String>,
    pub channels: Vec<ChannelInfo>,
    pub ldds: Vec<LddInfo>,
    /// Generator speed over rotor speed for a rigid rotation.
    pub gear_ratio: f64,
    /// Meshes of stages with a face width, for the ISO 6336 ratings.
    pub gearings: Vec<MeshGearing>,
    pub bearings: Vec<BearingRating>,
    /// Housings of bending-torsional stages with a housing mass.
    pub housings: Vec<Housing>,
}

/// A stage's housing as a rigid mass on which its bearings' support forces act.
#[derive(Debug, Clone, PartialEq)]
pub struct Housing {
    pub stage: String,
    pub mass_kg: f64,
    /// Per axis (x, y, z): the support-force channels whose sum acts on the housing.
    pub axes: Vec<(&'static str, Vec<usize>)>,
}

impl Assembled {
    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c.name == name)
    }
}

/// Base radius of a gear: pitch radius m_n z / (2 cos beta) times cos of the transverse pressure
/// angle, tan(alpha_t) = tan(alpha_n) / cos(beta).
pub fn base_radius(
    normal_module_m: f64,
    teeth: u32,
    pressure_angle_deg: f64,
    helix_angle_deg: f64,
) -> f64 {
    let (alpha_t, _) = transverse_angles(pressure_angle_deg, helix_angle_deg);
    normal_module_m * teeth as f64 / (2.0 * helix_angle_deg.to_radians().cos()) * alpha_t.cos()
}

/// The transverse pressure angle, tan(alpha_t) = tan(alpha_n) / cos(beta), and the base helix
/// angle, tan(beta_b) = tan(beta) cos(alpha_t), in radians.
fn transverse_angles(pressure_angle_deg: f64, helix_angle_deg: f64) -> (f64, f64) {
    let beta = helix_angle_deg.to_radians();
    let alpha_t = (pressure_angle_deg.to_radians().tan() / beta.cos()).atan();
    (alpha_t, (beta.tan() * alpha_t.cos()).atan())
}

/// Backlash along the transverse line of action from the normal backlash.
fn transverse_backlash(normal_backlash: f64, pressure_angle_deg: f64, helix_angle_deg: f64) -> f64 {
    let (_, beta_b) = transverse_angles(pressure_angle_deg, helix_angle_deg);
    normal_backlash / beta_b.cos()
}

const RPM_PER_RADPS: f64 = 30.0 / PI;

struct Builder {
    dofs: Vec<Dof>,
    dof_names: Vec<String>,
    springs: Vec<Spring>,
    spring_names: Vec<String>,
    meshes: Vec<Mesh>,
    mesh_names: Vec<String>,
    /// For each mesh: the DOFs whose relative speed counts its revolutions, and their name.
    mesh_shafts: Vec<([u32; 2], [f64; 2], String)>,
    groups: Vec<PhaseGroup>,
    harmonics: Vec<f64>,
    mesh_damping_ratio: f64,
    /// Per spring: a translational support (force, N) rather than a torsional shaft (N m).
    spring_is_force: Vec<bool>,
    /// The current stage's static transmission error per mesh harmonic, m.
    transmission_error: Vec<f64>,
    unbalances: Vec<Unbalance>,
    ball_bearings: Vec<BallBearing>,
    /// Each translating gear's rotation DOF and its x, y, z support springs (GROUND: none).
    supports: Vec<(u32, [u32; 3])>,
}

impl Builder {
    fn dof(&mut self, name: String, inertia: f64, ratio: f64) -> u32 {
        self.dofs.push(Dof { inertia, ratio });
        self.dof_names.push(name);
        (self.dofs.len() - 1) as u32
    }

    fn shaft(&mut self, name: String, a: u32, b: u32, s: &ShaftSpring) {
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
        self.spring_is_force.push(false);
    }

    /// A mass-centre offset on gear `rot` translating in `x`, `y`: a phase group of its own
    /// angle (the gear's own once-per-revolution sine and cosine) and the rotating force. In a
    /// carrier's frame the angle is the gear's less the carrier's (`frame`), from `phase0`.
    fn unbalance(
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
    fn support(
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
        self.spring_is_force.push(true);
        (self.springs.len() - 1) as u32
    }

    /// Replaces mesh `mesh`'s projection; its damping stays the one set from its first terms.
    fn set_terms(&mut self, mesh: usize, terms: &[(u32, f64)]) {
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
    fn translations(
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
    fn friction(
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
    fn mesh_friction(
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
    fn mesh(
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
        for (h, a) in self.harmonics.iter().enumerate() {
            let order = (h + 1) as f64;
            sin_coef[h] = a * (order * offset).cos();
            cos_coef[h] = a * (order * offset).sin();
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

/// Assembles one variant's study into its program. `aero` is the parsed aerodynamic surface.
pub fn assemble(study: &Study, aero: &AeroSurface) -> Result<Assembled> {
    let d = &study.drivetrain;
    let mut b = Builder {
        dofs: vec![],
        dof_names: vec![],
        springs: vec![],
        spring_names: vec![],
        meshes: vec![],
        mesh_names: vec![],
        mesh_shafts: vec![],
        groups: vec![],
        harmonics: d.stiffness_harmonics.clone(),
        mesh_damping_ratio: d.mesh_damping_ratio,
        spring_is_force: vec![],
        transmission_error: vec![],
        unbalances: vec![],
        ball_bearings: vec![],
        supports: vec![],
    };
    let rotor = b.dof("rotor".into(), study.turbine.rotor_inertia_kgm2, 1.0);
    let mut input: Option<u32> = None; // the next stage's input DOF when it is the previous output
    let mut upstream = rotor; // the DOF the next input connects to through `pending_shaft`
    let mut pending_shaft: Option<(String, ShaftSpring)> =
        Some(("lss".into(), d.main_shaft.clone()));
    let mut ratio = 1.0;
    let n_stages = d.stages.len();
    let mut extra_channels: Vec<(String, u32, u32)> = vec![]; // (name, kind, index)
    let mut gearings: Vec<MeshGearing> = vec![];
    // Parallel stages by name: mesh, pinion and wheel DOFs, pressure and helix angles, pinion
    // base radius.
    let mut parallel: Vec<(String, usize, u32, u32, f64, f64, f64)> = vec![];
    // Bending stages with a housing mass: stage, mass, the two gears' names.
    let mut housing_gears: Vec<(String, f64, [String; 2])> = vec![];
    for (si, stage) in d.stages.iter().enumerate() {
        let last = si + 1 == n_stages;
        b.transmission_error = stage.transmission_error_m().to_vec();
        match stage {
            Stage::Planetary {
                name,
                planets,
                teeth_sun: zs,
                teeth_planet: zp,
                teeth_ring: zr,
                normal_module_m: m,
                pressure_angle_deg: alpha,
                helix_angle_deg: beta,
                centre_distance_m: rc,
                carrier_inertia_kgm2,
                planet_inertia_kgm2,
                planet_mass_kg,
                sun_inertia_kgm2,
                sun_planet_stiffness_npm,
                ring_planet_stiffness_npm,
                output_shaft,
                face_width_m,
                bending,
                friction,
                ..
            } => {
                let bt = bending.as_deref();
                // Bending-torsional, the planets' tangential translations carry their mass
                // round with the carrier; torsional, the carrier does.
                let carrier_j = carrier_inertia_kgm2
                    + if bt.is_some() {
                        0.0
                    } else {
                        *planets as f64 * planet_mass_kg * rc * rc
                    };
                let carrier = match input.take() {
                    Some(dof) => {
                        b.dofs[dof as usize].inertia += carrier_j;
                        dof
                    }
                    None => b.dof(format!("{name}_carrier"), carrier_j, ratio),
                };
                if let Some((sname, s)) = pending_shaft.take() {
                    b.shaft(sname, upstream, carrier, &s);
                }
                let (rbs, rbp, rbr) = (
                    base_radius(*m, *zs, *alpha, *beta),
                    base_radius(*m, *zp, *alpha, *beta),
                    base_radius(*m, *zr, *alpha, *beta),
                );
                let (zs_n, zp_n, zr_n) = (*zs, *zp, *zr);
                let (zs, zp, zr) = (*zs as f64, *zp as f64, *zr as f64);
                let backlash = transverse_backlash(d.backlash_m, *alpha, *beta);
                let sun_ratio = ratio * (1.0 + zr / zs);
                let planet_ratio = ratio * (1.0 - zr / zp);
                let sun = b.dof(format!("{name}_sun"), *sun_inertia_kgm2, sun_ratio);
                let (_, beta_b) = transverse_angles(*alpha, *beta);
                // The sun's translations, x, y (and z where the teeth are helical).
                let sun_xyz: Option<Vec<u32>> = bt.map(|bt| {
                    let axes = if beta_b == 0.0 { 2 } else { 3 };
                    let mut dofs = vec![];
                    let mut springs = [GROUND; 3];
                    for (axis, label) in ["x", "y", "z"].iter().enumerate().take(axes) {
                        let d = b.dof(format!("{name}_sun_{label}"), bt.sun_mass_kg, 0.0);
                        springs[axis] = b.support(
                            format!("{name}_sun_bearing_{label}"),
                            d,
                            GROUND,
                            1.0,
                            &bt.sun_bearing,
                            axis,
                        );
                        dofs.push(d);
                    }
                    b.supports.push((sun, springs));
                    if bt.sun_eccentricity_m != 0.0 {
                        // Its offset mass centre turns at the sun's angle in the carrier's
                        // frame.
                        b.unbalance(
                            [sun, dofs[0], dofs[1]],
                            Some((carrier, 0.0)),
                            bt.sun_mass_kg * bt.sun_eccentricity_m,
                        );
                    }
                    dofs
                });
                // The carrier's translations, x and y, where it has bearings of its own.
                let carrier_xy: Option<[u32; 2]> = bt.and_then(|bt| {
                    let (mass, support) = (bt.carrier_mass_kg?, bt.carrier_bearing.as_ref()?);
                    let mut dofs = [GROUND; 2];
                    for (axis, label) in ["x", "y"].iter().enumerate() {
                        dofs[axis] = b.dof(format!("{name}_carrier_{label}"), mass, 0.0);
                        b.support(
                            format!("{name}_carrier_bearing_{label}"),
                            dofs[axis],
                            GROUND,
                            0.0,
                            support,
                            axis,
                        );
                    }
                    Some(dofs)
                });
                // Operating pressure angles of the two meshes, from the centre distance.
                let alpha_ws = ((rbs + rbp) / rc).acos();
                let alpha_wr = ((rbr - rbp) / rc).acos();
                let group = b.groups.len() as u32;
                b.groups.push(PhaseGroup {
                    dofs: [carrier, carrier],
                    rate: [zr, 0.0],
                    initial_phase_rad: 0.0,
                });
                for p in 0..*planets {
                    let planet = b.dof(
                        format!("{name}_planet{}", p + 1),
                        *planet_inertia_kgm2,
                        planet_ratio,
                    );
                    let psi = 2.0 * PI * p as f64 / *planets as f64;
                    // The planet's centre radially and tangentially in the carrier's frame (and
                    // axially): its tangential bearing runs to the carrier's pin, which the
                    // carrier's rotation carries round at the radius rc.
                    let planet_rtz: Option<Vec<u32>> = bt.map(|bt| {
                        let axes = if beta_b == 0.0 { 2 } else { 3 };
                        let mut dofs = vec![];
                        for (axis, label) in ["r", "t", "z"].iter().enumerate().take(axes) {
                            let (ratio_d, to, s_b) = if axis == 1 {
                                (rc * ratio, carrier, *rc)
                            } else {
                                (0.0, GROUND, 0.0)
                            };
                            let d = b.dof(
                                format!("{name}_planet{}_{label}", p + 1),
                                *planet_mass_kg,
                                ratio_d,
                            );
                            let spring = b.support(
                                format!("{name}_planet{}_bearing_{label}", p + 1),
                                d,
                                to,
                                s_b,
                                &bt.planet_bearing,
                                axis,
                            ) as usize;
                            if let (Some(cxy), true) = (carrier_xy, axis < 2) {
                                // The pin moves with the carrier's centre too: the bearing
                                // stretches by the planet's translation less the carrier's
                                // along e_r (radial) or e_t (tangential).
                                let along = if axis == 0 {
                                    [psi.cos(), psi.sin()]
                                } else {
                                    [-psi.sin(), psi.cos()]
                                };
                                b.springs[spring].c = cxy;
                                b.springs[spring].s_c = along;
                            }
                            dofs.push(d);
                        }
                        if bt.planet_eccentricity_m != 0.0 {
                            // In the planet's radial and tangential frame, turned by psi from
                            // the carrier's x and y.
                            b.unbalance(
                                [planet, dofs[0], dofs[1]],
                                Some((carrier, -psi)),
                                planet_mass_kg * bt.planet_eccentricity_m,
                            );
                        }
                        dofs
                    });
                    let shaft = (
                        [planet, carrier],
                        [1.0, -1.0],
                        format!("{name}_planet{}", p + 1),
                    );
                    // Signs make the deflection positive on the drive flank in power production.
                    b.mesh(
                        format!("{name}_sun_planet{}_mesh", p + 1),
                        &[(sun, -rbs), (planet, -rbp), (carrier, rbs + rbp)],
                        group,
                        zs * psi,
                        *sun_planet_stiffness_npm,
                        backlash,
                        shaft.clone(),
                    );
                    b.mesh(
                        format!("{name}_ring_planet{}_mesh", p + 1),
                        &[(planet, rbp), (carrier, rbr - rbp)],
                        group,
                        -zr * psi,
                        *ring_planet_stiffness_npm,
                        backlash,
                        shaft,
                    );
                    if let (Some(sun_xyz), Some(rtz)) = (&sun_xyz, &planet_rtz) {
                        // Lines of action in the carrier's frame at the planet's angle psi:
                        // n_s = cos(a_ws) e_t - sin(a_ws) e_r toward the planet from the sun's
                        // contact, n_r = cos(a_wr) e_t + sin(a_wr) e_r; each gear's
                        // translation enters its mesh with the sign of its rotation term, and
                        // the carrier's rotation now reaches the mesh through the planet's
                        // tangential translation (its pin).
                        let (er, et) = ([psi.cos(), psi.sin()], [-psi.sin(), psi.cos()]);
                        let ns = [
                            alpha_ws.cos() * et[0] - alpha_ws.sin() * er[0],
                            alpha_ws.cos() * et[1] - alpha_ws.sin() * er[1],
                        ];
                        let mut sun_terms = vec![
                            (sun, -rbs),
                            (planet, -rbp),
                            (rtz[0], -alpha_ws.sin()),
                            (rtz[1], alpha_ws.cos()),
                            (sun_xyz[0], -ns[0]),
                            (sun_xyz[1], -ns[1]),
                        ];
                        let mut ring_terms = vec![
                            (planet, rbp),
                            (rtz[0], alpha_wr.sin()),
                            (rtz[1], alpha_wr.cos()),
                        ];
                        if let (Some(&sz), Some(&pz)) = (sun_xyz.get(2), rtz.get(2)) {
                            // Axially through the base helix angle; the ring's mesh pushes the
                            // planet the other way, so that a planet carries no net axial force.
                            sun_terms.push((sz, -beta_b.tan()));
                            sun_terms.push((pz, beta_b.tan()));
                            ring_terms.push((pz, -beta_b.tan()));
                        }
                        let n = b.meshes.len();
                        b.set_terms(n - 2, &sun_terms);
                        b.set_terms(n - 1, &ring_terms);
                    }
                    if let Some(fr) = friction {
                        // In the carrier's frame the sun and the planet turn against each other
                        // on the sun mesh, the planet and the ring (at -omega_c) the same way on
                        // the ring mesh; with s the contact's place from the pitch point, the
                        // arms to it are r_b tan(a_w) +- s, and the sliding speed is
                        //   sun mesh:  w_s' (r_bs tan a_ws + s) + w_p' (r_bp tan a_ws - s),
                        //   ring mesh: w_p' (r_bp tan a_wr + s) + w_c (r_br tan a_wr + s),
                        // w' = w - w_c, zero at the pitch point for rigid rolling.
                        let (ts, tr) = (alpha_ws.tan(), alpha_wr.tan());
                        let pitch = 2.0 * PI * rbp / zp;
                        let n = b.meshes.len();
                        b.mesh_friction(
                            n - 2,
                            &[
                                (sun, rbs * ts, 1.0),
                                (planet, rbp * ts, -1.0),
                                (carrier, -(rbs + rbp) * ts, 0.0),
                            ],
                            pitch,
                            fr,
                        );
                        b.mesh_friction(
                            n - 1,
                            &[(planet, rbp * tr, 1.0), (carrier, (rbr - rbp) * tr, 0.0)],
                            pitch,
                            fr,
                        );
                    }
                    if let Some(width) = face_width_m {
                        // The LDDs count the planet's revolutions relative to the carrier; the
                        // sun and the ring turn zp/zs and zp/zr times as much relative to it.
                        let gear = |n: String, z: u32, revs: f64, rb: f64| GearInMesh {
                            name: n,
                            teeth: z,
                            revolutions_per_ldd_revolution: revs,
                            base_radius_m: rb,
                        };
                        let planet_gear = gear(format!("{name}_planet{}", p + 1), zp_n, 1.0, rbp);
                        let sun_gear = gear(format!("{name}_sun"), zs_n, zp / zs, rbs);
                        let ring_gear = gear(format!("{name}_ring"), zr_n, zp / zr, rbr);
                        let n_mesh = b.meshes.len();
                        let sun_mesh = if zp_n <= zs_n {
                            [planet_gear.clone(), sun_gear]
                        } else {
                            [sun_gear, planet_gear.clone()]
                        };
                        for (k, (gears, internal)) in
                            [(sun_mesh, false), ([planet_gear, ring_gear], true)]
                                .into_iter()
                                .enumerate()
                        {
                            let mesh_index = n_mesh - 2 + k;
                            gearings.push(MeshGearing {
                                mesh: b.mesh_names[mesh_index].clone(),
                                ldd: 1 + mesh_index,
                                gears,
                                normal_module_m: *m,
                                pressure_angle_deg: *alpha,
                                helix_angle_deg: *beta,
                                face_width_m: *width,
                                internal,
                            });
                        }
                    }
                }
                ratio = sun_ratio;
                upstream = sun;
                match output_shaft {
                    Some(s) if !last => pending_shaft = Some((format!("{name}_shaft"), s.clone())),
                    Some(_) => return Err(Error::Model(format!("stage `{name}` is the last stage: its output is the high-speed shaft, so it takes no output_shaft (model the flexibility with drivetrain.coupling)"))),
                    None => input = Some(sun),
                }
            }
            Stage::Parallel {
                name,
                teeth_wheel: zw,
                teeth_pinion: zp,
                normal_module_m: m,
                pressure_angle_deg: alpha,
                helix_angle_deg: beta,
                wheel_inertia_kgm2,
                pinion_inertia_kgm2,
                mesh_stiffness_npm,
                output_shaft,
                face_width_m,
                bending,
                friction,
                ..
            } => {
                let wheel = match input.take() {
                    Some(dof) => {
                        b.dofs[dof as usize].inertia += wheel_inertia_kgm2;
                        dof
                    }
                    None => b.dof(format!("{name}_wheel"), *wheel_inertia_kgm2, ratio),
                };
                if let Some((sname, s)) = pending_shaft.take() {
                    b.shaft(sname, upstream, wheel, &s);
                }
                let (rbw, rbp) = (
                    base_radius(*m, *zw, *alpha, *beta),
                    base_radius(*m, *zp, *alpha, *beta),
                );
                let pinion_ratio = ratio * *zw as f64 / *zp as f64;
                let pinion_name = if last {
                    "hss".to_string()
                } else {
                    format!("{name}_pinion")
                };
                let pinion = b.dof(pinion_name.clone(), *pinion_inertia_kgm2, pinion_ratio);
                let group = b.groups.len() as u32;
                b.groups.push(PhaseGroup {
                    dofs: [pinion, pinion],
                    rate: [*zp as f64, 0.0],
                    initial_phase_rad: 0.0,
                });
                let mesh_name = if last {
                    "hss_mesh".to_string()
                } else {
                    format!("{name}_mesh")
                };
                let backlash = transverse_backlash(d.backlash_m, *alpha, *beta);
                b.mesh(
                    mesh_name,
                    &[(wheel, rbw), (pinion, -rbp)],
                    group,
                    0.0,
                    *mesh_stiffness_npm,
                    backlash,
                    ([pinion, pinion], [1.0, 0.0], pinion_name.clone()),
                );
                let mesh_index = b.meshes.len() - 1;
                let across = bending.as_ref().map(|bt| {
                    b.translations(
                        mesh_index,
                        &pinion_name,
                        &format!("{name}_wheel"),
                        [pinion, wheel],
                        bt,
                        *alpha,
                        *beta,
                    )
                });
                if let Some(mass_kg) = bending.as_ref().and_then(|bt| bt.housing_mass_kg) {
                    housing_gears.push((
                        name.clone(),
                        mass_kg,
                        [pinion_name.clone(), format!("{name}_wheel")],
                    ));
                }
                if let (Some(bt), Some((xy, _))) = (bending, across) {
                    for (rot, x, y, m, e) in [
                        (
                            pinion,
                            xy[0],
                            xy[1],
                            bt.pinion_mass_kg,
                            bt.pinion_eccentricity_m,
                        ),
                        (
                            wheel,
                            xy[2],
                            xy[3],
                            bt.wheel_mass_kg,
                            bt.wheel_eccentricity_m,
                        ),
                    ] {
                        if e != 0.0 {
                            b.unbalance([rot, x, y], None, m * e);
                        }
                    }
                }
                if let Some(fr) = friction {
                    b.friction(
                        mesh_index,
                        [pinion, wheel],
                        [rbp, rbw],
                        *zp,
                        *alpha,
                        *beta,
                        fr,
                        across,
                    );
                }
                parallel.push((name.clone(), mesh_index, pinion, wheel, *alpha, *beta, rbp));
                if let Some(width) = face_width_m {
                    gearings.push(MeshGearing {
                        mesh: b.mesh_names[mesh_index].clone(),
                        ldd: 1 + mesh_index,
                        gears: [
                            GearInMesh {
                                name: format!("{name}_pinion"),
                                teeth: *zp,
                                revolutions_per_ldd_revolution: 1.0,
                                base_radius_m: rbp,
                            },
                            GearInMesh {
                                name: format!("{name}_wheel"),
                                teeth: *zw,
                                revolutions_per_ldd_revolution: *zp as f64 / *zw as f64,
                                base_radius_m: rbw,
                            },
                        ],
                        normal_module_m: *m,
                        pressure_angle_deg: *alpha,
                        helix_angle_deg: *beta,
                        face_width_m: *width,
                        internal: false,
                    });
                }
                ratio = pinion_ratio;
                upstream = pinion;
                match output_shaft {
                    Some(s) if !last => pending_shaft = Some((format!("{name}_shaft"), s.clone())),
                    Some(_) => return Err(Error::Model(format!("stage `{name}` is the last stage: its output is the high-speed shaft, so it takes no output_shaft (model the flexibility with drivetrain.coupling)"))),
                    None => input = Some(pinion),
                }
            }
        }
    }
    let hss = upstream;
    extra_channels.push(("hss_speed_rpm".into(), CH_DOF_SPEED, hss));
    let generator = if d.coupling.enabled {
        let mut prev = hss;
        let cp = &d.coupling;
        for (i, k) in cp.stiffness_nm_per_rad.iter().enumerate() {
            let next = if i < cp.body_inertia_kgm2.len() {
                b.dof(
                    format!("coupling_body{}", i + 1),
                    cp.body_inertia_kgm2[i],
                    ratio,
                )
            } else {
                b.dof("generator".into(), d.generator.inertia_kgm2, ratio)
            };
            let s = ShaftSpring {
                stiffness_nm_per_rad: *k,
                damping_nms_per_rad: None,
                damping_ratio: Some(cp.damping_ratio),
            };
            b.shaft(format!("coupling{}", i + 1), prev, next, &s);
            prev = next;
        }
        prev
    } else {
        hss
    };
    let torque_limiters = match &d.torque_limiter {
        None => vec![],
        Some(t) => vec![torque_limiter(t, d.coupling.enabled, &b.spring_names)?],
    };

    let ctl = controller_program(&study.controller);
    let dt = study.study.time_step_s;
    let mut orders = [0u32; MAX_RIPPLE_HARMONICS];
    let study_orders = crate::excitation::ripple::study_orders(&study.designs);
    orders[..study_orders.len()].copy_from_slice(&study_orders);

    // Channels: the names the README lists, then every spring and mesh by its element name.
    let mut channels = vec![];
    let mut infos = vec![];
    // A macro rather than a closure, so that the channel count can be read between pushes.
    macro_rules! push {
        ($name:expr, $unit:expr, $kind:expr, $index:expr, $scale:expr $(,)?) => {{
            channels.push(Channel {
                kind: $kind,
                index: $index,
                scale: $scale,
            });
            infos.push(ChannelInfo {
                name: String::from($name),
                unit: String::from($unit),
            });
        }};
    }
    push!("wind_speed_mps", "m/s", CH_WIND_SPEED, 0, 1.0);
    push!("rotor_speed_rpm", "rpm", CH_DOF_SPEED, rotor, RPM_PER_RADPS);
    push!(
        "generator_speed_rpm",
        "rpm",
        CH_DOF_SPEED,
        generator,
        RPM_PER_RADPS,
    );
    for (name, kind, idx) in &extra_channels {
        push!(name.as_str(), "rpm", *kind, *idx, RPM_PER_RADPS);
    }
    push!("aero_torque_nm", "N m", CH_AERO_TORQUE, 0, 1.0);
    push!("generator_torque_nm", "N m", CH_GENERATOR_TORQUE, 0, 1.0);
    push!("generator_power_w", "W", CH_GENERATOR_POWER, 0, 1.0);
    push!("pitch_angle_rad", "rad", CH_PITCH, 0, 1.0);
    push!("brake_torque_nm", "N m", CH_BRAKE_TORQUE, 0, 1.0);
    push!("grid_voltage_pu", "1", CH_GRID_VOLTAGE, 0, 1.0);
    for i in 0..torque_limiters.len() as u32 {
        push!(
            "torque_limiter_slip_angle_rad",
            "rad",
            CH_SLIP_ANGLE,
            i,
            1.0
        );
        push!("torque_limiter_slip_energy_j", "J", CH_SLIP_ENERGY, i, 1.0);
    }
    for (i, name) in b.spring_names.iter().enumerate() {
        // A bearing support's force on its gear centre is the spring's load, N.
        let (suffix, unit) = if b.spring_is_force[i] {
            ("force_n", "N")
        } else {
            ("torque_nm", "N m")
        };
        push!(
            &format!("{name}_{suffix}"),
            unit,
            CH_SPRING_LOAD,
            i as u32,
            1.0,
        );
    }
    for (i, name) in b.mesh_names.iter().enumerate() {
        push!(
            &format!("{name}_force_n"),
            "N",
            CH_MESH_FORCE,
            i as u32,
            1.0,
        );
    }
    let first_mesh_channel = channels.len() - b.mesh_names.len();
    if let (Some(Stage::Parallel { .. }), Some(&(_, mesh, _, _, _, _, rbp))) =
        (d.stages.last(), parallel.last())
    {
        // The high-speed shaft's torque as the mesh puts it on the pinion.
        push!("hss_torque_nm", "N m", CH_MESH_FORCE, mesh as u32, rbp);
    }
    let bearing_loads = loads::bearing_loads(&study.fatigue.bearings, &parallel, &b.supports)?;
    let first_bearing_channel = channels.len();
    let mut dynamic_bearings = vec![];
    for bl in &bearing_loads {
        let name = format!("{}_load_n", bl.name);
        match bl.dynamic {
            // The gear translates: its support forces load the bearing as they come.
            Some(load) => {
                push!(
                    &name,
                    "N",
                    CH_BEARING_LOAD,
                    dynamic_bearings.len() as u32,
                    1.0
                );
                dynamic_bearings.push(load);
            }
            None => push!(
                &name,
                "N",
                CH_MESH_FORCE,
                bl.mesh as u32,
                bl.load_per_mesh_force,
            ),
        }
    }

    let header = Header {
        n_dof: b.dofs.len() as u32,
        n_spring: b.springs.len() as u32,
        n_mesh: b.meshes.len() as u32,
        n_phase_group: b.groups.len() as u32,
        n_channel: channels.len() as u32,
        n_ldd: 0,
        generator_dof: generator,
        aero_model: aero.model,
        cq_n_tsr: aero.n_tsr as u32,
        cq_n_pitch: aero.n_pitch as u32,
        n_ripple: study_orders.len() as u32,
        controller_every: (study.controller.sample_period_s / dt).round() as u32,
        ripple_orders: orders,
        generator_from_input: 0,
        _pad: 0,
        time_step_s: dt,
        air_density_kgpm3: study.turbine.air_density_kgpm3,
        rotor_radius_m: study.turbine.rotor_radius_m,
        cq_tsr0: aero.tsr0,
        cq_dtsr: aero.dtsr,
        cq_pitch0_rad: aero.pitch0_rad,
        cq_dpitch_rad: aero.dpitch_rad,
        pole_pairs: d.generator.pole_pairs as f64,
        heier_tsr_scale: aero.heier_tsr_scale,
    };
    let mut program = LaneProgram {
        header,
        controller: ctl,
        dofs: b.dofs,
        springs: b.springs,
        meshes: b.meshes,
        phase_groups: b.groups,
        channels,
        ldds: vec![],
        cq_table: aero.cq.clone(),
        electrical: electrical(study, &ctl),
        unbalances: std::mem::take(&mut b.unbalances),
        bearing_loads: dynamic_bearings,
        ball_bearings: std::mem::take(&mut b.ball_bearings),
        torque_limiters,
    };
    check_kinematics(&program, &b.dof_names, &b.spring_names, &b.mesh_names)?;

    // LDD bins span multiples of each component's load at rated generator torque.
    let rated_gen = program.controller.rated_power_w / program.controller.pitch_ref_speed_radps;
    let psi = modal::static_deflection(&program, ratio * rated_gen, rated_gen);
    let names = loads::Names {
        dofs: &b.dof_names,
        springs: &b.spring_names,
        spring_is_force: &b.spring_is_force,
        meshes: &b.mesh_names,
        mesh_shafts: &b.mesh_shafts,
    };
    let (ldds, ldd_infos, bearings) = loads::ldd_layout(
        &names,
        &program,
        &infos,
        &psi,
        &study.ldd,
        &bearing_loads,
        [rotor as usize, first_mesh_channel, first_bearing_channel],
    );
    program.header.n_ldd = ldds.len() as u32;
    program.ldds = ldds;
    // Housings: the bearing support forces of both gears of each bending stage with a mass.
    let housings = housing_gears
        .into_iter()
        .map(|(stage, mass_kg, gears)| Housing {
            stage,
            mass_kg,
            axes: ["x", "y", "z"]
                .into_iter()
                .map(|axis| {
                    let chans: Vec<usize> = gears
                        .iter()
                        .filter_map(|g| {
                            let n = format!("{g}_bearing_{axis}_force_n");
                            infos.iter().position(|c| c.name == n)
                        })
                        .collect();
                    (axis, chans)
                })
                .filter(|(_, chans)| !chans.is_empty())
                .collect(),
        })
        .collect();
    Ok(Assembled {
        program,
        housings,
        dof_names: b.dof_names,
        spring_names: b.spring_names,
        mesh_names: b.mesh_names,
        channels: infos,
        ldds: ldd_infos,
        gear_ratio: ratio,
        gearings,
        bearings,
    })
}

/// The torque limiter on the coupling spring its position names.
fn torque_limiter(
    t: &crate::scenario::TorqueLimiterSection,
    coupling: bool,
    springs: &[String],
) -> Result<TorqueLimiter> {
    let key = "drivetrain.torque_limiter";
    if !(t.slip_torque_nm.is_finite() && t.slip_torque_nm > 0.0) {
        return Err(Error::Model(format!(
            "{key}.slip_torque_nm is {}: a torque in N m above zero",
            t.slip_torque_nm
        )));
    }
    if !(t.smoothing_speed_radps.is_finite() && t.smoothing_speed_radps > 0.0) {
        return Err(Error::Model(format!(
            "{key}.smoothing_speed_radps is {}: a speed in rad/s above zero",
            t.smoothing_speed_radps
        )));
    }
    if !coupling {
        return Err(Error::Model(format!(
            "{key} needs drivetrain.coupling.enabled = true: the limiter slips in series with a coupling spring"
        )));
    }
    let name = if t.position == "hss" {
        "coupling1"
    } else {
        t.position.as_str()
    };
    let spring = springs.iter().position(|s| s == name).ok_or_else(|| {
        let couplings: Vec<&str> = springs
            .iter()
            .filter(|s| s.starts_with("coupling"))
            .map(|s| s.as_str())
            .collect();
        Error::Model(format!(
            "{key}.position `{}` is not a coupling spring: \"hss\" or one of {}",
            t.position,
            couplings.join(", ")
        ))
    })?;
    Ok(TorqueLimiter {
        spring: spring as u32,
        _pad: 0,
        slip_torque_nm: t.slip_torque_nm,
        smoothing_speed_radps: t.smoothing_speed_radps,
    })
}

/// The generator model and the brake as the kernels read them. The DFIG's impedances are scaled
/// from the rating they were given for to the turbine's rated power at equal per-unit values:
/// Z_base = V^2 / S, so at the same voltage every resistance and inductance goes as 1 / S.
fn electrical(study: &Study, ctl: &Controller) -> Electrical {
    use crate::scenario::GeneratorModel;
    let g = &study.drivetrain.generator;
    let brake = &study.drivetrain.brake;
    let mut e = Electrical {
        model: GEN_PMSG,
        n_states: 0,
        brake_torque_nm: brake.torque_nm,
        brake_full_speed_radps: brake.full_speed_radps,
        brake_off_speed_radps: brake.off_speed_radps,
        ..bytemuck::Zeroable::zeroed()
    };
    let rpm = PI / 30.0;
    match g.model {
        GeneratorModel::Pmsg => {}
        GeneratorModel::Induction => {
            let i = g
                .induction
                .as_ref()
                .expect("validated: model = induction has its section");
            e.model = GEN_INDUCTION;
            e.induction_slope_nms = i.slip_slope_nms_per_rad;
            e.induction_sync_radps = i.sync_speed_rpm * rpm;
            e.induction_pull_out_nm = i.pull_out_torque_nm;
            e.induction_connect_radps = i.connect_speed_rpm * rpm;
        }
        GeneratorModel::Dfig => {
            let d = &g.dfig;
            let k = d.parameter_power_w / ctl.rated_power_w;
            e.model = GEN_DFIG;
            e.n_states = DFIG_STATES as u32;
            e.dfig_stator_resistance_ohm = d.stator_resistance_ohm * k;
            e.dfig_stator_inductance_h = (d.stator_leakage_h + d.magnetizing_h) * k;
            e.dfig_magnetizing_h = d.magnetizing_h * k;
            e.dfig_grid_radps = 2.0 * PI * d.grid_frequency_hz;
            e.dfig_voltage_peak_v = (2.0f64 / 3.0).sqrt() * d.line_voltage_v;
            e.dfig_current_bandwidth_radps = d.current_bandwidth_radps;
        }
    }
    e
}

/// Steady stator fluxes and rotor currents of a DFIG delivering `torque_nm` (generator
/// convention) at nominal voltage with no stator reactive power: the rotor-current references the
/// kernels use (stator-flux orientation, R_s neglected in the references), and the fluxes that
/// hold them in equilibrium with R_s: [psi_d, psi_q, i_rd, i_rq].
pub fn dfig_steady_state(e: &Electrical, pole_pairs: f64, torque_nm: f64) -> [f64; DFIG_STATES] {
    let (rs, ls, lm, w, v) = (
        e.dfig_stator_resistance_ohm,
        e.dfig_stator_inductance_h,
        e.dfig_magnetizing_h,
        e.dfig_grid_radps,
        e.dfig_voltage_peak_v,
    );
    let (ird, irq) = dfig_rotor_current_reference(e, pole_pairs, torque_nm);
    // 0 = v - a (psi_d - lm i_rd) + w psi_q ; 0 = -a (psi_q - lm i_rq) - w psi_d, a = rs / ls.
    let a = rs / ls;
    let (b1, b2) = (-v - a * lm * ird, -a * lm * irq);
    // [-a, w; -w, -a] [psi_d; psi_q] = [b1; b2]
    let det = a * a + w * w;
    let psi_d = (-a * b1 - w * b2) / det;
    let psi_q = (w * b1 - a * b2) / det;
    [psi_d, psi_q, ird, irq]
}

/// Rotor-current references for a generator torque: i_rd = T L_s w / (1.5 p V L_m) makes the
/// torque, i_rq = -V / (w L_m) magnetises the machine from the rotor side (no stator reactive
/// power).
pub fn dfig_rotor_current_reference(e: &Electrical, pole_pairs: f64, torque_nm: f64) -> (f64, f64) {
    let (ls, lm, w, v) = (
        e.dfig_stator_inductance_h,
        e.dfig_magnetizing_h,
        e.dfig_grid_radps,
        e.dfig_voltage_peak_v,
    );
    (
        torque_nm * ls * w / (1.5 * pole_pairs * v * lm),
        -v / (w * lm),
    )
}

/// For the rigid rotation q_i = ratio_i theta, every spring stretch and mesh deflection must
/// vanish; otherwise the model would load itself as it turns. Tolerance: 1e-9 of the element's
/// largest term, far above f64 round-off of tooth-count ratios and far below any real mismatch.
pub fn check_kinematics(
    p: &LaneProgram,
    dofs: &[String],
    springs: &[String],
    meshes: &[String],
) -> Result<()> {
    let ratio = |d: u32| {
        if d == GROUND {
            0.0
        } else {
            p.dofs[d as usize].ratio
        }
    };
    for (i, s) in p.springs.iter().enumerate() {
        let terms: Vec<f64> = s
            .terms()
            .iter()
            .map(|(d, g)| g * ratio(*d as u32))
            .collect();
        let stretch: f64 = terms.iter().sum();
        let scale = terms.iter().fold(0.0f64, |a, t| a.max(t.abs()));
        if stretch.abs() > 1e-9 * scale {
            return Err(Error::Model(format!("spring `{}` between `{}` and `{}` stretches by {:.3e} per radian of rigid rotation", springs[i], dofs[s.a as usize], name_or_ground(dofs, s.b), stretch)));
        }
    }
    for (i, m) in p.meshes.iter().enumerate() {
        let terms: Vec<f64> =
            m.g.iter()
                .zip(&m.dofs)
                .filter(|(g, _)| **g != 0.0)
                .map(|(g, d)| g * ratio(*d))
                .collect();
        let sum: f64 = terms.iter().sum();
        let scale = terms.iter().fold(0.0f64, |a, t| a.max(t.abs()));
        if sum.abs() > 1e-9 * scale {
            return Err(Error::Model(format!("mesh `{}` deflects by {:.3e} m per radian of rigid rotation: its base radii do not match the DOFs' kinematic ratios", meshes[i], sum)));
        }
    }
    Ok(())
}

fn name_or_ground(dofs: &[String], d: u32) -> &str {
    if d == GROUND {
        "ground"
    } else {
        &dofs[d as usize]
    }
}
