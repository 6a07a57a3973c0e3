//! The drivetrain's schema: the main shaft, gear stages with their bending, friction and
//! bearing options, the coupling, the generator models, the brake and the torque limiter.

use crate::scenario::gear::GearPair;
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftSpring {
    pub stiffness_nm_per_rad: f64,
    /// Either an absolute damping or a ratio of critical damping of the shaft's own two-body mode.
    #[serde(default)]
    pub damping_nms_per_rad: Option<f64>,
    #[serde(default)]
    pub damping_ratio: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drivetrain {
    pub main_shaft: ShaftSpring,
    /// Ratio of critical damping of each mesh's own two-body mode.
    pub mesh_damping_ratio: f64,
    /// Normal backlash of every mesh, m.
    pub backlash_m: f64,
    /// Mesh-stiffness harmonics of the mesh phase, as fractions of the mean stiffness (orders 1, 2, 3).
    #[serde(default)]
    pub stiffness_harmonics: Vec<f64>,
    pub stages: Vec<Stage>,
    pub coupling: Coupling,
    pub generator: GeneratorSection,
    /// Mechanical brake on the generator shaft, used by emergency stops.
    #[serde(default)]
    pub brake: BrakeSection,
    /// A slip coupling in series with one of the coupling's springs.
    #[serde(default)]
    pub torque_limiter: Option<TorqueLimiterSection>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueLimiterSection {
    /// Torque at which the clutch starts to slip, N m on its shaft.
    pub slip_torque_nm: f64,
    /// Where it sits: "hss" (the coupling's first spring, next to the gearbox) or a coupling
    /// spring by name ("coupling1", "coupling2", ...). Needs drivetrain.coupling.enabled.
    #[serde(default = "default_limiter_position")]
    pub position: String,
    /// Slip speed at which the clutch carries twice its slip torque, rad/s: how sharply the
    /// friction saturates. Large values need a smaller time step (check says which).
    #[serde(default = "default_limiter_smoothing")]
    pub smoothing_speed_radps: f64,
}

fn default_limiter_position() -> String {
    "hss".into()
}

fn default_limiter_smoothing() -> f64 {
    10.0
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BrakeSection {
    /// Full brake torque (its rating), N m on the generator shaft.
    pub torque_nm: f64,
    /// Generator speeds over which the brake is released (paper 002: from 10 down to 1 rad/s).
    pub full_speed_radps: f64,
    pub off_speed_radps: f64,
}

impl Default for BrakeSection {
    fn default() -> Self {
        BrakeSection {
            torque_nm: 0.0,
            full_speed_radps: 10.0,
            off_speed_radps: 1.0,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Stage {
    /// Fixed ring, carrier as input, sun as output.
    Planetary {
        name: String,
        planets: u32,
        teeth_sun: u32,
        teeth_planet: u32,
        teeth_ring: u32,
        normal_module_m: f64,
        pressure_angle_deg: f64,
        helix_angle_deg: f64,
        centre_distance_m: f64,
        carrier_inertia_kgm2: f64,
        planet_inertia_kgm2: f64,
        planet_mass_kg: f64,
        sun_inertia_kgm2: f64,
        /// Mean stiffness of the sun-planet and the ring-planet meshes; absent: from the gear
        /// geometry (ISO 6336-1, with `face_width_m`).
        #[serde(default)]
        sun_planet_stiffness_npm: Option<f64>,
        #[serde(default)]
        ring_planet_stiffness_npm: Option<f64>,
        /// The basic rack's tip and root heights over m_n, for a stiffness from the geometry.
        #[serde(default = "default_addendum")]
        addendum_coefficient: f64,
        #[serde(default = "default_dedendum")]
        dedendum_coefficient: f64,
        /// The shaft from the sun to the next stage's input; absent means the next stage's input
        /// is the sun itself.
        #[serde(default)]
        output_shaft: Option<ShaftSpring>,
        /// Face width, m; the stage's gears are rated (ISO 6336) only when it is given.
        #[serde(default)]
        face_width_m: Option<f64>,
        /// Static transmission error per mesh-frequency harmonic (orders 1, 2, 3), m.
        #[serde(default)]
        transmission_error_m: Vec<f64>,
        /// This stage's sun-planet mesh-stiffness harmonics (fractions of the mean, orders 1, 2,
        /// 3), and its ring-planet meshes' too unless given apart; absent: the drivetrain's.
        #[serde(default)]
        stiffness_harmonics: Option<Vec<f64>>,
        /// The ring-planet meshes' harmonics; absent: the stage's `stiffness_harmonics`.
        #[serde(default)]
        ring_planet_stiffness_harmonics: Option<Vec<f64>>,
        /// Bending-torsional: the sun and the planets translate on their bearings.
        #[serde(default)]
        bending: Option<Box<PlanetaryBending>>,
        /// Sliding friction along the teeth of every sun and ring mesh.
        #[serde(default)]
        friction: Option<MeshFriction>,
    },
    /// Wheel as input, pinion as output.
    Parallel {
        name: String,
        teeth_wheel: u32,
        teeth_pinion: u32,
        normal_module_m: f64,
        pressure_angle_deg: f64,
        helix_angle_deg: f64,
        wheel_inertia_kgm2: f64,
        pinion_inertia_kgm2: f64,
        /// Mean mesh stiffness; absent: from the gear geometry (ISO 6336-1, with
        /// `face_width_m`).
        #[serde(default)]
        mesh_stiffness_npm: Option<f64>,
        /// Profile shift coefficients of the pinion and the wheel; they set the working centre
        /// distance and the tips.
        #[serde(default)]
        profile_shift_pinion: f64,
        #[serde(default)]
        profile_shift_wheel: f64,
        #[serde(default = "default_addendum")]
        addendum_coefficient: f64,
        #[serde(default = "default_dedendum")]
        dedendum_coefficient: f64,
        #[serde(default)]
        output_shaft: Option<ShaftSpring>,
        /// Face width, m; the stage's gears are rated (ISO 6336) only when it is given.
        #[serde(default)]
        face_width_m: Option<f64>,
        /// Bending-torsional: the gear centres translate on their bearings.
        #[serde(default)]
        bending: Option<Box<ParallelBending>>,
        /// Sliding friction along the teeth.
        #[serde(default)]
        friction: Option<MeshFriction>,
        /// Static transmission error per mesh-frequency harmonic (orders 1, 2, 3), m.
        #[serde(default)]
        transmission_error_m: Vec<f64>,
        /// This mesh's stiffness harmonics (fractions of the mean, orders 1, 2, 3); absent:
        /// the drivetrain's `stiffness_harmonics`.
        #[serde(default)]
        stiffness_harmonics: Option<Vec<f64>>,
    },
}

/// The basic rack of ISO 53 profile A: tips m_n over the reference circle, roots 1.25 m_n below.
fn default_addendum() -> f64 {
    1.0
}

fn default_dedendum() -> f64 {
    1.25
}

/// Coulomb friction between the teeth: mu times the normal force, against the sliding, with the
/// sign smoothed over `smoothing_speed_mps` (paper 000).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshFriction {
    pub coefficient: f64,
    #[serde(default = "default_smoothing_speed")]
    pub smoothing_speed_mps: f64,
}

fn default_smoothing_speed() -> f64 {
    1e-3
}

/// A parallel stage's gears as bodies that translate (x, y in the transverse plane, z along the
/// shafts) on linear bearing supports, beside their rotation; the mesh deflection is the
/// projection of the centres' displacements on the line of action (paper 002, eq. 2).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParallelBending {
    pub pinion_mass_kg: f64,
    pub wheel_mass_kg: f64,
    /// Direction of the line from the pinion's centre to the wheel's in the transverse plane,
    /// from the x axis, deg.
    #[serde(default)]
    pub centre_line_angle_deg: f64,
    pub pinion_bearing: BearingSupport,
    pub wheel_bearing: BearingSupport,
    /// Mass-centre offsets from the axes (eccentricity), m: a once-per-revolution force.
    #[serde(default)]
    pub pinion_eccentricity_m: f64,
    #[serde(default)]
    pub wheel_eccentricity_m: f64,
    /// Mass of the housing that carries the stage's bearings, kg: when given, series cases get
    /// its acceleration (the bearing forces over this mass, a rigid housing on a soft mount) as
    /// an RMS in the VDI 3834 gearbox band in vibration.parquet.
    #[serde(default)]
    pub housing_mass_kg: Option<f64>,
}

/// A planetary stage's sun, planets and carrier as bodies that translate beside their rotation,
/// in the frame of the carrier (Lin and Parker 1999, without the gyroscopic and centripetal
/// terms): the sun in x and y on its bearing to the housing, each planet radially and
/// tangentially on its bearing to the carrier pin, sun and planets axially where the teeth are
/// helical, and the carrier in x and y on its bearings where `carrier_mass_kg` and
/// `carrier_bearing` are given (else its translation is rigid). The ring stays rigid.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanetaryBending {
    pub sun_mass_kg: f64,
    /// The sun's support [x, y, z]: x and y equal (the sun's translations are taken in the
    /// carrier's turning frame, where only an isotropic support stays constant).
    pub sun_bearing: BearingSupport,
    /// Each planet's support on its pin [radial, tangential, axial].
    pub planet_bearing: BearingSupport,
    #[serde(default)]
    pub carrier_mass_kg: Option<f64>,
    /// The carrier's support [x, y, z]: x and y equal, as the sun's; z is not used.
    #[serde(default)]
    pub carrier_bearing: Option<BearingSupport>,
    /// Mass-centre offsets from the axes, m: the sun's, and every planet's.
    #[serde(default)]
    pub sun_eccentricity_m: f64,
    #[serde(default)]
    pub planet_eccentricity_m: f64,
}

/// The combined linear support of a shaft's bearings at its gear: stiffness and damping in x,
/// y and z (axial).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSupport {
    pub stiffness_npm: [f64; 3],
    pub damping_nspm: [f64; 3],
    /// A rolling-element ball bearing in place of the x and y stiffness in the time domain
    /// (paper 000); `stiffness_npm` stays its linearisation for the modal analysis.
    #[serde(default)]
    pub ball: Option<BallBearingSpec>,
}

/// A deep-groove ball bearing: Hertzian ball contacts in a turning cage, outer ring fixed.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallBearingSpec {
    pub balls: u32,
    /// One ball's Hertzian contact stiffness between both races, N/m^1.5.
    pub contact_stiffness_npm15: f64,
    #[serde(default)]
    pub radial_clearance_m: f64,
    pub ball_diameter_m: f64,
    pub pitch_diameter_m: f64,
    #[serde(default)]
    pub contact_angle_deg: f64,
}

impl BallBearingSpec {
    /// The cage's speed over the inner ring's (the fundamental train frequency over the shaft's),
    /// outer ring fixed: (1 - d cos(alpha) / D) / 2.
    pub fn cage_ratio(&self) -> f64 {
        0.5 * (1.0
            - self.ball_diameter_m * self.contact_angle_deg.to_radians().cos()
                / self.pitch_diameter_m)
    }
}

impl Stage {
    pub fn name(&self) -> &str {
        match self {
            Stage::Planetary { name, .. } | Stage::Parallel { name, .. } => name,
        }
    }
    /// The stiffness harmonics of the stage's meshes, the ring-planet meshes' second (the same
    /// for a parallel stage), each falling back to `drivetrain` (the drivetrain's list).
    pub fn stiffness_harmonics<'a>(&'a self, drivetrain: &'a [f64]) -> [&'a [f64]; 2] {
        self.own_stiffness_harmonics()
            .map(|h| h.unwrap_or(drivetrain))
    }

    /// The harmonics lists the stage itself gives its meshes, sun-planet (or the parallel
    /// mesh) first and ring-planet second, in the fallback order of `stiffness_harmonics`
    /// without the drivetrain's: what overrides a stiffness profile from the geometry.
    pub fn own_stiffness_harmonics(&self) -> [Option<&[f64]>; 2] {
        match self {
            Stage::Planetary {
                stiffness_harmonics,
                ring_planet_stiffness_harmonics,
                ..
            } => {
                let stage = stiffness_harmonics.as_deref();
                [stage, ring_planet_stiffness_harmonics.as_deref().or(stage)]
            }
            Stage::Parallel {
                stiffness_harmonics,
                ..
            } => [stiffness_harmonics.as_deref(); 2],
        }
    }

    /// The stage's kinds of mesh: a planetary stage's sun-planet mesh first and its
    /// ring-planet mesh second, a parallel stage's one mesh.
    pub fn meshes(&self) -> Vec<StageMesh> {
        match self {
            Stage::Planetary {
                teeth_sun,
                teeth_planet,
                teeth_ring,
                normal_module_m,
                pressure_angle_deg,
                helix_angle_deg,
                centre_distance_m,
                sun_planet_stiffness_npm,
                ring_planet_stiffness_npm,
                face_width_m,
                addendum_coefficient,
                dedendum_coefficient,
                ..
            } => {
                let pair = |teeth: [u32; 2], internal: bool| {
                    face_width_m.map(|b| GearPair {
                        teeth,
                        internal,
                        normal_module_m: *normal_module_m,
                        pressure_angle_deg: *pressure_angle_deg,
                        helix_angle_deg: *helix_angle_deg,
                        face_width_m: b,
                        profile_shift: [0.0, 0.0],
                        addendum_coefficient: *addendum_coefficient,
                        centre_distance_m: Some(*centre_distance_m),
                    })
                };
                // ISO 6336's gear 1 of an external pair is the one with fewer teeth.
                let sun_pair = if teeth_sun <= teeth_planet {
                    [*teeth_sun, *teeth_planet]
                } else {
                    [*teeth_planet, *teeth_sun]
                };
                vec![
                    StageMesh {
                        stiffness_key: "sun_planet_stiffness_npm",
                        given_npm: *sun_planet_stiffness_npm,
                        pair: pair(sun_pair, false),
                        dedendum_coefficient: *dedendum_coefficient,
                    },
                    StageMesh {
                        stiffness_key: "ring_planet_stiffness_npm",
                        given_npm: *ring_planet_stiffness_npm,
                        pair: pair([*teeth_planet, *teeth_ring], true),
                        dedendum_coefficient: *dedendum_coefficient,
                    },
                ]
            }
            Stage::Parallel {
                teeth_wheel,
                teeth_pinion,
                normal_module_m,
                pressure_angle_deg,
                helix_angle_deg,
                mesh_stiffness_npm,
                face_width_m,
                profile_shift_pinion,
                profile_shift_wheel,
                addendum_coefficient,
                dedendum_coefficient,
                ..
            } => vec![StageMesh {
                stiffness_key: "mesh_stiffness_npm",
                given_npm: *mesh_stiffness_npm,
                pair: face_width_m.map(|b| GearPair {
                    teeth: [*teeth_pinion, *teeth_wheel],
                    internal: false,
                    normal_module_m: *normal_module_m,
                    pressure_angle_deg: *pressure_angle_deg,
                    helix_angle_deg: *helix_angle_deg,
                    face_width_m: b,
                    profile_shift: [*profile_shift_pinion, *profile_shift_wheel],
                    addendum_coefficient: *addendum_coefficient,
                    centre_distance_m: None,
                }),
                dedendum_coefficient: *dedendum_coefficient,
            }],
        }
    }

    pub fn transmission_error_m(&self) -> &[f64] {
        match self {
            Stage::Planetary {
                transmission_error_m,
                ..
            }
            | Stage::Parallel {
                transmission_error_m,
                ..
            } => transmission_error_m,
        }
    }
}

/// One kind of mesh of a stage: its stiffness as given, or the gear pair to derive it from.
#[derive(Debug, Clone, PartialEq)]
pub struct StageMesh {
    /// The stage's key that gives this mesh's stiffness.
    pub stiffness_key: &'static str,
    pub given_npm: Option<f64>,
    /// The pair's geometry where the stage has a face width.
    pub pair: Option<GearPair>,
    /// h_fP / m_n of the basic rack, for ISO 6336-1's basic rack factor.
    pub dedendum_coefficient: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coupling {
    /// Off: the generator torque acts on the last stage's output (DT1). On: springs in series
    /// with bodies between them, then the generator inertia as its own DOF (DT2).
    pub enabled: bool,
    #[serde(default)]
    pub stiffness_nm_per_rad: Vec<f64>,
    #[serde(default)]
    pub body_inertia_kgm2: Vec<f64>,
    #[serde(default)]
    pub damping_ratio: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneratorSection {
    pub inertia_kgm2: f64,
    pub pole_pairs: u32,
    #[serde(default)]
    pub model: GeneratorModel,
    /// The induction generator's slip law (model = "induction").
    #[serde(default)]
    pub induction: Option<InductionSection>,
    /// The DFIG's machine (model = "dfig").
    #[serde(default)]
    pub dfig: DfigSection,
}

#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum GeneratorModel {
    /// Permanent magnet: the controller's torque plus the design's ripple harmonics.
    #[default]
    Pmsg,
    /// Squirrel-cage induction: T = slope (omega - omega_sync), saturated at pull-out.
    Induction,
    /// Doubly fed induction generator: stator flux dynamics, rotor currents from the converter.
    Dfig,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InductionSection {
    /// R_T of paper 002, T = R_T (omega - omega_sync) on the generator shaft, N m s/rad.
    pub slip_slope_nms_per_rad: f64,
    pub sync_speed_rpm: f64,
    pub pull_out_torque_nm: f64,
    /// Connected only above this generator speed.
    #[serde(default)]
    pub connect_speed_rpm: f64,
}

/// Defaults: the 2 MW machine of Abad et al. (2011, ch. 3; reference/excitation_models.md 3.1),
/// scaled to the turbine's rated power at the same per-unit impedances.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DfigSection {
    pub line_voltage_v: f64,
    pub grid_frequency_hz: f64,
    pub stator_resistance_ohm: f64,
    pub stator_leakage_h: f64,
    pub magnetizing_h: f64,
    /// The rating the impedances above are for; they scale by this over the turbine's rated
    /// power (Z_base = V^2 / S).
    pub parameter_power_w: f64,
    /// Bandwidth of the rotor-side current control, rad/s; 0: ideal (rotor currents follow
    /// their references at once).
    pub current_bandwidth_radps: f64,
}

impl Default for DfigSection {
    fn default() -> Self {
        DfigSection {
            line_voltage_v: 690.0,
            grid_frequency_hz: 50.0,
            stator_resistance_ohm: 2.6e-3,
            stator_leakage_h: 87e-6,
            magnetizing_h: 2.5e-3,
            parameter_power_w: 2.0e6,
            current_bandwidth_radps: 0.0,
        }
    }
}
