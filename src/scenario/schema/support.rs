//! The schema of what carries the rotor beyond its torque: the rotor's mass on its main shaft
//! and that shaft's bearings (`[rotor_support]`), and a floating platform under the tower
//! (`[platform]`). Both absent: the torsional drivetrain alone, as before either existed.

use serde::Deserialize;

/// The rotor and its main shaft as one rigid body on its bearings (or a main bearing and the
/// gearbox's torque arms): its weight at the hub, the rotor's thrust along the shaft and the
/// spinning rotor's gyroscopic moment, with the bearings' radial and axial loads as channels.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorSupport {
    /// Blades and hub, at the hub centre.
    pub rotor_mass_kg: f64,
    /// The rotor's inertia about a diameter through the hub; absent: half its polar inertia
    /// (`turbine.rotor_inertia_kgm2`), a thin disc's.
    #[serde(default)]
    pub rotor_diametral_inertia_kgm2: Option<f64>,
    /// The main shaft's own mass, a uniform bar from the hub to `shaft_length_m`.
    #[serde(default)]
    pub shaft_mass_kg: f64,
    #[serde(default)]
    pub shaft_length_m: f64,
    /// The shaft's tilt, the hub raised, degrees.
    #[serde(default)]
    pub tilt_deg: f64,
    /// The rotor's thrust from the aerodynamics (the Ct rows of a Cp/Ct/Cq file, or momentum
    /// theory on Heier's Cp); false: no thrust.
    #[serde(default = "yes")]
    pub thrust: bool,
    #[serde(default = "standard_gravity")]
    pub gravity_mps2: f64,
    /// The rotor's mass imbalance m e at the hub, kg m: a force m e Omega^2 that turns with the
    /// rotor (1P). 0: a balanced rotor.
    #[serde(default)]
    pub mass_imbalance_kgm: f64,
    /// Blade 1's thrust beyond each other blade's, as a fraction: the aerodynamic imbalance of a
    /// pitch error or a blade's own aerofoil (1P on the hub's moments). 0: three equal blades.
    #[serde(default)]
    pub aero_imbalance: f64,
    /// The power-law exponent alpha of the mean wind's rise with height across the rotor, V (z /
    /// H)^alpha: the blades' thrust follows it (a tilt moment and its 3P). 0: a uniform wind.
    #[serde(default)]
    pub wind_shear_exponent: f64,
    /// The hub's height above the ground, H in the shear's power law.
    #[serde(default)]
    pub hub_height_m: Option<f64>,
    /// Where a blade's thrust acts, as a fraction of `turbine.rotor_radius_m`.
    #[serde(default = "two_thirds")]
    pub thrust_radius_fraction: f64,
    pub bearings: Vec<ShaftBearing>,
}

/// One support of the main shaft, at `position_m` downwind of the hub along the shaft.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftBearing {
    pub name: String,
    pub position_m: f64,
    pub radial_stiffness_npm: f64,
    /// 0: a floating bearing or a torque arm, which takes no axial load.
    #[serde(default)]
    pub axial_stiffness_npm: f64,
    /// Absent: `damping_ratio` of critical on the rotor and shaft's mass.
    #[serde(default)]
    pub radial_damping_nspm: Option<f64>,
    #[serde(default)]
    pub axial_damping_nspm: Option<f64>,
    #[serde(default = "default_support_damping_ratio")]
    pub damping_ratio: f64,
    /// The bending-torsional planetary stage whose carrier this support is (a three-point
    /// suspension's gearbox end): the shaft's point joins the carrier's centre through this
    /// support's radial stiffness, and the carrier's own bearings carry it to ground.
    #[serde(default)]
    pub carrier: Option<String>,
}

/// A rigid floating platform (spar buoy) with the tower and nacelle, in six DOFs about its
/// centre of mass: linear hydrostatic restoring in heave, roll, pitch and yaw, a mooring's
/// force-displacement table in surge and sway, added mass and linear damping per DOF.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Platform {
    /// Platform, tower and nacelle: everything but the rotor and its shaft.
    pub mass_kg: f64,
    /// About the centre of mass: roll, pitch, yaw.
    pub inertia_kgm2: [f64; 3],
    /// Surge, sway, heave.
    #[serde(default)]
    pub added_mass_kg: [f64; 3],
    /// Roll, pitch, yaw.
    #[serde(default)]
    pub added_inertia_kgm2: [f64; 3],
    pub heave_stiffness_npm: f64,
    /// Roll, pitch, yaw.
    pub rotation_stiffness_nm_per_rad: [f64; 3],
    /// Surge, sway, heave.
    #[serde(default)]
    pub translation_damping_ns_per_m: [f64; 3],
    /// Roll, pitch, yaw.
    #[serde(default)]
    pub rotation_damping_nms_per_rad: [f64; 3],
    /// The mooring lines' horizontal restoring force against the platform's horizontal
    /// displacement, in surge and in sway alike: points ascending in displacement.
    pub mooring_displacement_m: Vec<f64>,
    pub mooring_force_n: Vec<f64>,
    /// The hub centre from the platform's centre of mass: downwind (negative upwind) and up.
    pub hub_downwind_m: f64,
    pub hub_height_m: f64,
}

/// The decoupled method's loads beyond torque: the forces and moments the rotor puts on the
/// main shaft, read from the same file as its torque (OpenFAST's shaft loads), in OpenFAST's
/// shaft frame: x along the shaft downwind, y to the left looking downwind, z up. Each component
/// is optional; one that is given must be in the file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HubLoads {
    /// `nonrotating` (OpenFAST's `s` channels: LSShftFys, LSSTipMys) or `rotating` (its `a`
    /// channels, LSSGagMya, turned into the nonrotating frame by `azimuth_channel`).
    #[serde(default)]
    pub frame: HubLoadFrame,
    /// Along the shaft: RotThrust or LSShftFxa.
    #[serde(default)]
    pub thrust_channel: Option<String>,
    /// Shear forces along y and z: LSShftFys, LSShftFzs (or LSShftFya, LSShftFza rotating).
    #[serde(default)]
    pub shear_channels: Option<[String; 2]>,
    /// Bending moments about y and z: LSSTipMys, LSSTipMzs, or LSSGagMya, LSSGagMza rotating.
    #[serde(default)]
    pub moment_channels: Option<[String; 2]>,
    /// The rotor's azimuth, degrees (OpenFAST's Azimuth or LSSTipPxa); `rotating` only.
    #[serde(default)]
    pub azimuth_channel: Option<String>,
    /// Where the file has no azimuth: the rotor's speed (OpenFAST's RotSpeed), integrated from
    /// `initial_azimuth_deg` at the file's samples; `rotating` only.
    #[serde(default)]
    pub rotor_speed_channel: Option<String>,
    /// The azimuth at the file's first sample: ElastoDyn's initial Azimuth.
    #[serde(default)]
    pub initial_azimuth_deg: f64,
    /// The azimuth at which the rotating frame lines up with the nonrotating one: ElastoDyn's
    /// AzimB1Up (its Azimuth output is the rotating frame's angle plus AzimB1Up).
    #[serde(default)]
    pub azimuth_offset_deg: f64,
    /// Where along the shaft the file's moments are taken, downwind of the hub: 0 for the shaft
    /// tip (LSSTip), ElastoDyn's ShftGagL for the strain gauge (LSSGag).
    #[serde(default)]
    pub point_m: f64,
}

/// The frame of a file's shear forces and bending moments.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HubLoadFrame {
    #[default]
    Nonrotating,
    Rotating,
}

fn yes() -> bool {
    true
}

/// An actuator disc of uniform induction: its thrust per unit radius grows as r, so it acts at
/// 2 R / 3 (momentum theory, Burton et al., Wind Energy Handbook, 3.2-3.5).
fn two_thirds() -> f64 {
    2.0 / 3.0
}

fn standard_gravity() -> f64 {
    9.80665
}

fn default_support_damping_ratio() -> f64 {
    0.02
}
