//! The study file's schema. Every key is documented in scenarios/README.md; defaults that come
//! from a published source say so where they are defined.

use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    pub study: StudySection,
    pub turbine: Turbine,
    pub drivetrain: Drivetrain,
    #[serde(default)]
    pub controller: ControllerSection,
    pub wind: Wind,
    pub designs: BTreeMap<String, Design>,
    /// Named drivetrain variants: each a partial study merged over this one.
    #[serde(default)]
    pub variants: BTreeMap<String, toml::Table>,
    pub matrix: Matrix,
    /// Lifetime mean-wind distribution for bin probabilities.
    #[serde(default)]
    pub site: Option<Site>,
    #[serde(default)]
    pub ldd: LddSection,
    #[serde(default)]
    pub series: SeriesSection,
    #[serde(default)]
    pub run: RunSection,
    #[serde(default)]
    pub fatigue: FatigueSection,
    /// Grid faults and manoeuvres the matrix's `faults` axis names.
    #[serde(default)]
    pub faults: BTreeMap<String, Fault>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySection {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub seed: u64,
    pub duration_s: f64,
    pub time_step_s: f64,
    pub transient_s: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Turbine {
    pub rotor_radius_m: f64,
    pub air_density_kgpm3: f64,
    pub rotor_inertia_kgm2: f64,
    pub aero: Aero,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Aero {
    /// Cq(TSR, pitch) in the ROSCO rotor-performance text format.
    CqTable { file: String },
    /// Heier's Cp(lambda, beta); `tsr_scale` stretches lambda to move the optimum to a turbine's.
    Heier {
        #[serde(default = "one")]
        tsr_scale: f64,
    },
}

fn one() -> f64 {
    1.0
}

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
        sun_planet_stiffness_npm: f64,
        ring_planet_stiffness_npm: f64,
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
        mesh_stiffness_npm: f64,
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
    },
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

/// A grid fault or manoeuvre, one value of the matrix's fault axis; times from the case's start.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fault {
    /// Symmetric voltage dip to `remaining_voltage` of nominal.
    VoltageDip {
        start_s: f64,
        duration_s: f64,
        /// The duration varies uniformly by up to this much either way, per seed (a whole number
        /// of grid cycles nearly cancels the recovery transient, a half one doubles it).
        #[serde(default)]
        duration_jitter_s: f64,
        remaining_voltage: f64,
    },
    /// The generator is disconnected: its torque drops to zero.
    Disconnection { at_s: f64 },
    /// Disconnection, then pitch to feather and the mechanical brake ramped in.
    EmergencyStop {
        disconnect_s: f64,
        brake_start_s: f64,
        brake_full_s: f64,
        #[serde(default = "feather_rate")]
        pitch_rate_degps: f64,
    },
    /// The rotor runs up with the generator disengaged, which is then connected progressively.
    StartUp {
        connect_s: f64,
        connect_ramp_s: f64,
        #[serde(default = "idle_rpm")]
        initial_rotor_speed_rpm: f64,
    },
}

fn feather_rate() -> f64 {
    8.0
}
fn idle_rpm() -> f64 {
    3.0
}

/// Defaults are Jonkman's baseline controller (DISCON.F90, reference/excitation_models.md 2.4(a)).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSection {
    pub sample_period_s: f64,
    pub speed_filter_corner_radps: f64,
    pub cut_in_speed_radps: f64,
    pub region2_start_radps: f64,
    pub rated_speed_radps: f64,
    pub region2_gain_nm_per_radps2: f64,
    pub region25_slip_percent: f64,
    pub rated_power_w: f64,
    pub max_torque_nm: f64,
    pub max_torque_rate_nmps: f64,
    pub region3_min_pitch_rad: f64,
    pub pitch_ref_speed_radps: f64,
    pub pitch_kp_s: f64,
    pub pitch_ki: f64,
    pub pitch_kk_rad: f64,
    pub pitch_min_rad: f64,
    pub pitch_max_rad: f64,
    pub pitch_max_rate_radps: f64,
}

// DISCON.F90's own constants as published (PC_MaxPit = 1.570796 is its 90 deg, to 7 digits).
#[allow(clippy::approx_constant)]
impl Default for ControllerSection {
    fn default() -> Self {
        ControllerSection {
            sample_period_s: 2.5e-4,
            speed_filter_corner_radps: 1.570796,
            cut_in_speed_radps: 70.16224,
            region2_start_radps: 91.21091,
            rated_speed_radps: 121.6805,
            region2_gain_nm_per_radps2: 2.332287,
            region25_slip_percent: 10.0,
            rated_power_w: 5_296_610.0,
            max_torque_nm: 47_402.91,
            max_torque_rate_nmps: 15_000.0,
            region3_min_pitch_rad: 0.01745329,
            pitch_ref_speed_radps: 122.9096,
            pitch_kp_s: 0.01882681,
            pitch_ki: 0.008068634,
            pitch_kk_rad: 0.1099965,
            pitch_min_rad: 0.0,
            pitch_max_rad: 1.570796,
            pitch_max_rate_radps: 0.1396263,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wind {
    #[serde(default = "default_wind_rate")]
    pub sample_rate_hz: f64,
    pub model: WindModel,
}

fn default_wind_rate() -> f64 {
    20.0
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum WindModel {
    Constant,
    /// Paper 001: U(t) = U_mean [1 - a_1 cos(w_1 t + p_1) - a_2 cos(w_2 t + p_2)].
    Sinusoid {
        #[serde(default = "default_sinusoid_amplitudes")]
        amplitudes: Vec<f64>,
        angular_frequencies_radps: Vec<f64>,
        /// Draw each phase from the realisation's random stream (otherwise all phases are 0).
        #[serde(default)]
        random_phase: bool,
    },
    /// IEC 61400-1 normal turbulence model, synthesised by inverse FFT with random phases.
    IecTurbulence {
        /// I, II or III (V_ave = 10, 8.5, 7.5 m/s for lifetime bins when no [site] is given).
        turbine_class: String,
        /// A+, A, B or C (I_ref = 0.18, 0.16, 0.14, 0.12).
        turbulence_category: String,
        hub_height_m: f64,
        #[serde(default)]
        scaling: TurbulenceScaling,
        #[serde(default)]
        rotor_effective: RotorEffective,
        #[serde(default)]
        spectrum: SpectrumKind,
        #[serde(default)]
        random_amplitudes: bool,
    },
    /// Auto-regressive AR(p) process fitted by Yule-Walker to the IEC Kaimal target (paper 000),
    /// simulated at its own sample period and interpolated to the wind sample rate.
    Ar {
        /// I, II or III (V_ave = 10, 8.5, 7.5 m/s for lifetime bins when no [site] is given).
        turbine_class: String,
        /// A+, A, B or C (I_ref = 0.18, 0.16, 0.14, 0.12).
        turbulence_category: String,
        hub_height_m: f64,
        #[serde(default)]
        scaling: TurbulenceScaling,
        #[serde(default)]
        rotor_effective: RotorEffective,
        #[serde(default = "default_ar_order")]
        order: usize,
        #[serde(default = "default_ar_period")]
        sample_period_s: f64,
    },
    /// The decoupled method: the rotor is driven by a torque series from a file (OpenFAST .out or
    /// .outb, TurbSim .hh/.bts for the wind channel, CSV), or from every file of a folder, the
    /// seed axis then numbering the files in name order.
    File {
        path: String,
        /// `torque` (default): the file's rotor torque drives the rotor; `wind`: the file's wind
        /// (a TurbSim .hh or .bts, say) feeds the turbine's aerodynamics instead.
        #[serde(default)]
        drive: FileDrive,
        /// Rotor (aerodynamic) torque channel; OpenFAST's RtAeroMxh is in N m.
        #[serde(default = "default_rotor_torque_channel")]
        rotor_torque_channel: String,
        /// Optional: the generator torque (OpenFAST's GenTq, kN m at the HSS) replaces the
        /// controller's demand.
        #[serde(default)]
        generator_torque_channel: Option<String>,
        /// The wind the rotor sees: drives the aerodynamics with `drive = "wind"` (HorSpd of a
        /// .hh, u of a .bts), otherwise only reported as the wind_speed_mps channel.
        #[serde(default)]
        wind_channel: Option<String>,
        /// Optional: the generator follows this speed (OpenFAST's GenSpeed, rpm) through a PID
        /// speed controller with a low-pass filter (paper 003's decoupled method), instead of
        /// the baseline controller's torque law.
        #[serde(default)]
        generator_speed_channel: Option<String>,
        #[serde(default)]
        speed_tracking: SpeedTracking,
        /// Time in the file at which the run starts.
        #[serde(default)]
        start_s: f64,
    },
    /// AR(1): phi = exp(-dt V / L_u), the Ornstein-Uhlenbeck process with the Kaimal variance and
    /// zero-frequency density (rolls off as f^-2 instead of f^-5/3).
    Ar1 {
        /// I, II or III (V_ave = 10, 8.5, 7.5 m/s for lifetime bins when no [site] is given).
        turbine_class: String,
        /// A+, A, B or C (I_ref = 0.18, 0.16, 0.14, 0.12).
        turbulence_category: String,
        hub_height_m: f64,
        #[serde(default)]
        scaling: TurbulenceScaling,
        #[serde(default)]
        rotor_effective: RotorEffective,
        #[serde(default = "default_ar_period")]
        sample_period_s: f64,
    },
}

#[derive(Debug, Clone, Copy, Deserialize, Default, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum FileDrive {
    #[default]
    Torque,
    Wind,
}

/// The IEC normal turbulence model's parameters, shared by the stochastic wind models.
#[derive(Debug, Clone)]
pub struct IecTurbulence {
    pub turbine_class: String,
    pub turbulence_category: String,
    pub hub_height_m: f64,
    pub scaling: TurbulenceScaling,
    pub rotor_effective: RotorEffective,
}

impl WindModel {
    pub fn iec(&self) -> Option<IecTurbulence> {
        match self {
            WindModel::IecTurbulence {
                turbine_class,
                turbulence_category,
                hub_height_m,
                scaling,
                rotor_effective,
                ..
            }
            | WindModel::Ar {
                turbine_class,
                turbulence_category,
                hub_height_m,
                scaling,
                rotor_effective,
                ..
            }
            | WindModel::Ar1 {
                turbine_class,
                turbulence_category,
                hub_height_m,
                scaling,
                rotor_effective,
                ..
            } => Some(IecTurbulence {
                turbine_class: turbine_class.clone(),
                turbulence_category: turbulence_category.clone(),
                hub_height_m: *hub_height_m,
                scaling: *scaling,
                rotor_effective: *rotor_effective,
            }),
            _ => None,
        }
    }
}

#[derive(Debug, Clone, Copy, Deserialize, Default, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumKind {
    #[default]
    Kaimal,
    VonKarman,
}

/// Which sigma the synthesised point turbulence has.
#[derive(Debug, Clone, Copy, Deserialize, Default, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum TurbulenceScaling {
    /// Exactly sigma_1 of the NTM (TurbSim's ScaleIEC): the design value.
    #[default]
    IecSigma,
    /// As synthesised: the finite record misses the energy below 1/T (about 5 % low in sigma
    /// for 600 s at 11.4 m/s).
    BandLimited,
}

/// What the rotor sees of the point turbulence.
#[derive(Debug, Clone, Copy, Deserialize, Default, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum RotorEffective {
    /// The disk-averaged spectrum S(f) |H(f)|^2 under the IEC coherence.
    #[default]
    Spectral,
    /// First-order low-pass, tau = 1.2 R / V, gain 0.89.
    FirstOrder,
    /// The point series (hub-height wind as it is).
    None,
}

fn default_rotor_torque_channel() -> String {
    "RtAeroMxh".into()
}

fn default_ar_order() -> usize {
    // reference 1.4: p dt about 5-10 integral time scales (~30 s); AR(50) at 1 s fits Kaimal
    // within ~10 % from 0.003 Hz up.
    50
}

fn default_ar_period() -> f64 {
    1.0
}

fn default_sinusoid_amplitudes() -> Vec<f64> {
    vec![0.2, 0.05]
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Design {
    #[serde(default)]
    pub ripple: Vec<RippleHarmonic>,
    /// `torque`: amplitudes scale with the generator torque over `reference_torque_nm`;
    /// `absolute`: amplitudes in N m as given, whatever the load.
    #[serde(default)]
    pub ripple_scaling: RippleScaling,
    #[serde(default = "default_reference_torque")]
    pub reference_torque_nm: f64,
}

fn default_reference_torque() -> f64 {
    // Rated HSS torque of the NREL 5 MW, VS_RtPwr / PC_RefSpd (drivetrain_data.md 1.4, V1).
    43_093.55
}

#[derive(Debug, Clone, Copy, Deserialize, Default, PartialEq)]
#[serde(rename_all = "snake_case")]
pub enum RippleScaling {
    #[default]
    Torque,
    Absolute,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RippleHarmonic {
    /// Order on the generator's electrical angle.
    pub order: u32,
    pub amplitude_nm: f64,
    #[serde(default)]
    pub phase_deg: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum Seeds {
    Count(u32),
    List(Vec<u64>),
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Matrix {
    /// Mean wind speeds, or (with `wind_bins`) none.
    #[serde(default)]
    pub wind_speeds_mps: Vec<f64>,
    /// Bins from cut-in to cut-out of equal width: their centres become the wind speeds.
    #[serde(default)]
    pub wind_bins: Option<WindBins>,
    pub seeds: Seeds,
    pub designs: Vec<String>,
    pub variants: Vec<String>,
    #[serde(default = "default_faults")]
    pub faults: Vec<String>,
    /// The design that changes are reported against; the first design when absent.
    #[serde(default)]
    pub baseline_design: Option<String>,
    /// Seeds until the answer is known: with a target, `seeds` (a count, at least 3) is where the
    /// run starts, and it adds one seed at a time until the paired 95 % interval of every
    /// headline change spans less than this many percentage points, or `max_seeds` are run.
    #[serde(default)]
    pub target_ci_pct: Option<f64>,
    /// The most seeds a run with `target_ci_pct` takes (default four times `seeds`).
    #[serde(default)]
    pub max_seeds: Option<u32>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindBins {
    pub cut_in_mps: f64,
    pub cut_out_mps: f64,
    pub width_mps: f64,
}

impl WindBins {
    pub fn centres(&self) -> Vec<f64> {
        let n = ((self.cut_out_mps - self.cut_in_mps) / self.width_mps).round() as usize;
        (0..n)
            .map(|i| self.cut_in_mps + (i as f64 + 0.5) * self.width_mps)
            .collect()
    }
}

impl Matrix {
    /// The wind-speed axis: the bin centres, or the listed speeds.
    pub fn wind_speeds(&self) -> Vec<f64> {
        match &self.wind_bins {
            Some(b) => b.centres(),
            None => self.wind_speeds_mps.clone(),
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Site {
    pub distribution: WindDistribution,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum WindDistribution {
    /// P(V < v) = 1 - exp(-pi (v / (2 V_ave))^2).
    Rayleigh { mean_mps: f64 },
    /// P(V < v) = 1 - exp(-(v / C)^k).
    Weibull { scale_mps: f64, shape: f64 },
    /// Rayleigh with the class's V_ave = 0.2 V_ref.
    IecClass { turbine_class: String },
}

fn default_faults() -> Vec<String> {
    vec!["none".into()]
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LddSection {
    pub bins: u32,
    /// Bin range as multiples of each component's load at rated torque.
    pub range_of_rated: [f64; 2],
}

impl Default for LddSection {
    fn default() -> Self {
        LddSection {
            bins: 64,
            range_of_rated: [-0.25, 2.0],
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SeriesSection {
    /// Output rate of block means; 0 writes every step.
    pub sample_rate_hz: f64,
    /// Channels written; empty means every channel.
    pub channels: Vec<String>,
    /// Also write each series case as an OpenFAST text file, series/<case_id>.out.
    pub openfast: bool,
    /// Window; absent means from the end of the transient to the end of the run.
    pub start_s: Option<f64>,
    pub end_s: Option<f64>,
    /// Channels whose amplitude spectrum and PSD (Welch) go to spectra.parquet for series cases.
    pub spectra: Vec<String>,
    /// Welch segment length, s (the bin width is its inverse).
    pub spectrum_segment_s: f64,
}

impl Default for SeriesSection {
    fn default() -> Self {
        SeriesSection {
            sample_rate_hz: 1000.0,
            channels: vec![],
            openfast: false,
            start_s: None,
            end_s: None,
            spectra: vec!["hss_mesh_force_n".into()],
            spectrum_segment_s: 1.0,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunSection {
    /// Lanes integrated together; results are written after every batch.
    pub batch_lanes: u32,
    /// Steps per chunk: the unit of partial reductions and of progress.
    pub chunk_steps: u32,
    /// Lanes per batch on a GPU; 0: as many as the device holds (tens of thousands keep a GPU
    /// busy). A smaller batch bounds the results a device failure can take with it.
    pub gpu_batch_lanes: u32,
}

impl Default for RunSection {
    fn default() -> Self {
        RunSection {
            batch_lanes: 256,
            chunk_steps: 2000,
            gpu_batch_lanes: 0,
        }
    }
}

/// The PID that makes the generator follow a file's speed: T = Kp e + Ki int(e) + Kd de/dt on
/// e = (low-pass filtered generator speed) - (reference), clamped to the controller's maximum
/// torque, sampled with the controller. Defaults (U): a PI placing the speed loop of the 5 MW DT1
/// drivetrain (about 4200 kg m^2 on the generator side) at 0.5 Hz with damping 0.7, and a 10 Hz
/// filter.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpeedTracking {
    pub kp_nms_per_rad: f64,
    pub ki_nm_per_rad: f64,
    pub kd_nms2_per_rad: f64,
    pub filter_corner_hz: f64,
}

impl Default for SpeedTracking {
    fn default() -> Self {
        SpeedTracking {
            kp_nms_per_rad: 1.84e4,
            ki_nm_per_rad: 4.1e4,
            kd_nms2_per_rad: 0.0,
            filter_corner_hz: 10.0,
        }
    }
}

/// What the fatigue assessment needs beyond the model: design life, rainflow settings, the
/// gears' ISO 6336 factors and the bearings' positions and ratings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FatigueSection {
    pub design_life_years: f64,
    /// Share of the design life the turbine produces power in the cases' conditions.
    pub availability: f64,
    /// f_eq of the short-term DEL: N_eq = record length x f_eq.
    pub equivalent_frequency_hz: f64,
    /// Rate of the block means the shaft rainflow counts (every lane, streamed chunk by chunk);
    /// none (the default) counts every step of the kernel. A lower rate averages over blocks and
    /// so removes the mesh and ripple content above it from the DEL.
    pub rainflow_sample_rate_hz: Option<f64>,
    pub residue: ResidueName,
    /// The S-N curve beyond the knee: the ISO reference line (sloped, no endurance limit) or an
    /// endurance limit (no damage below the knee's stress).
    pub sn_beyond_knee: BeyondKnee,
    pub shafts: Vec<ShaftFatigue>,
    /// ISO 6336 factors of every gear, unless `gears.NAME` overrides them.
    pub gear: GearFactors,
    pub gears: BTreeMap<String, GearOverride>,
    pub bearings: Vec<BearingSpec>,
}

impl Default for FatigueSection {
    fn default() -> Self {
        FatigueSection {
            design_life_years: 20.0,
            availability: 1.0,
            equivalent_frequency_hz: 1.0,
            rainflow_sample_rate_hz: None,
            residue: ResidueName::Half,
            sn_beyond_knee: BeyondKnee::IsoReference,
            shafts: vec![
                ShaftFatigue {
                    channel: "lss_torque_nm".into(),
                    wohler_exponent: 4.0,
                },
                ShaftFatigue {
                    channel: "hss_torque_nm".into(),
                    wohler_exponent: 4.0,
                },
            ],
            gear: GearFactors::default(),
            gears: BTreeMap::new(),
            bearings: default_bearings(),
        }
    }
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ResidueName {
    Half,
    Full,
    Repeat,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BeyondKnee {
    IsoReference,
    EnduranceLimit,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftFatigue {
    /// A torque channel, rainflow-counted per case.
    pub channel: String,
    /// Wöhler exponent m of the DEL.
    pub wohler_exponent: f64,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum GearMaterial {
    /// Case-hardened (carburised) steel, Eh / IF.
    CaseHardened,
    /// Through-hardened steel, V.
    ThroughHardened,
    /// Nitrided steel, NT / NV.
    Nitrided,
}

/// ISO 6336-2/-3 factors of a gear; K_A = K_v = 1 because the dynamics are simulated.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GearFactors {
    pub material: GearMaterial,
    pub sigma_flim_mpa: f64,
    pub sigma_hlim_mpa: f64,
    pub form_factor_y_f: f64,
    pub stress_correction_y_s: f64,
    pub rim_y_b: f64,
    pub deep_tooth_y_dt: f64,
    pub k_f_beta: f64,
    pub k_f_alpha: f64,
    pub k_h_beta: f64,
    pub k_h_alpha: f64,
    pub elasticity_z_e: f64,
    pub contact_ratio_z_epsilon: f64,
    pub single_contact_z_b: f64,
    /// Z_H; without it, computed from the pressure and helix angles without profile shift.
    pub zone_factor_z_h: Option<f64>,
    /// Z_L Z_v Z_R Z_W Z_X together.
    pub flank_life_factors: f64,
    /// Y_ST, the stress correction of the reference test gear.
    pub y_st: f64,
    /// Y_deltarelT Y_RrelT Y_X together.
    pub root_life_factors: f64,
}

impl Default for GearFactors {
    fn default() -> Self {
        GearFactors {
            material: GearMaterial::CaseHardened,
            sigma_flim_mpa: 500.0,
            sigma_hlim_mpa: 1500.0,
            form_factor_y_f: 2.4,
            stress_correction_y_s: 1.8,
            rim_y_b: 1.0,
            deep_tooth_y_dt: 1.0,
            k_f_beta: 1.15,
            k_f_alpha: 1.0,
            k_h_beta: 1.15,
            k_h_alpha: 1.0,
            elasticity_z_e: 189.8,
            contact_ratio_z_epsilon: 0.9,
            single_contact_z_b: 1.0,
            zone_factor_z_h: None,
            flank_life_factors: 1.0,
            y_st: 2.0,
            root_life_factors: 1.0,
        }
    }
}

/// Per-gear changes to `fatigue.gear`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearOverride {
    pub material: Option<GearMaterial>,
    pub sigma_flim_mpa: Option<f64>,
    pub sigma_hlim_mpa: Option<f64>,
    pub form_factor_y_f: Option<f64>,
    pub stress_correction_y_s: Option<f64>,
    pub rim_y_b: Option<f64>,
    pub deep_tooth_y_dt: Option<f64>,
    pub k_f_beta: Option<f64>,
    pub k_f_alpha: Option<f64>,
    pub k_h_beta: Option<f64>,
    pub k_h_alpha: Option<f64>,
    pub elasticity_z_e: Option<f64>,
    pub contact_ratio_z_epsilon: Option<f64>,
    pub single_contact_z_b: Option<f64>,
    pub zone_factor_z_h: Option<f64>,
    pub flank_life_factors: Option<f64>,
    pub y_st: Option<f64>,
    pub root_life_factors: Option<f64>,
}

impl GearFactors {
    pub fn with(&self, o: &GearOverride) -> GearFactors {
        GearFactors {
            material: o.material.unwrap_or(self.material),
            sigma_flim_mpa: o.sigma_flim_mpa.unwrap_or(self.sigma_flim_mpa),
            sigma_hlim_mpa: o.sigma_hlim_mpa.unwrap_or(self.sigma_hlim_mpa),
            form_factor_y_f: o.form_factor_y_f.unwrap_or(self.form_factor_y_f),
            stress_correction_y_s: o
                .stress_correction_y_s
                .unwrap_or(self.stress_correction_y_s),
            rim_y_b: o.rim_y_b.unwrap_or(self.rim_y_b),
            deep_tooth_y_dt: o.deep_tooth_y_dt.unwrap_or(self.deep_tooth_y_dt),
            k_f_beta: o.k_f_beta.unwrap_or(self.k_f_beta),
            k_f_alpha: o.k_f_alpha.unwrap_or(self.k_f_alpha),
            k_h_beta: o.k_h_beta.unwrap_or(self.k_h_beta),
            k_h_alpha: o.k_h_alpha.unwrap_or(self.k_h_alpha),
            elasticity_z_e: o.elasticity_z_e.unwrap_or(self.elasticity_z_e),
            contact_ratio_z_epsilon: o
                .contact_ratio_z_epsilon
                .unwrap_or(self.contact_ratio_z_epsilon),
            single_contact_z_b: o.single_contact_z_b.unwrap_or(self.single_contact_z_b),
            zone_factor_z_h: o.zone_factor_z_h.or(self.zone_factor_z_h),
            flank_life_factors: o.flank_life_factors.unwrap_or(self.flank_life_factors),
            y_st: o.y_st.unwrap_or(self.y_st),
            root_life_factors: o.root_life_factors.unwrap_or(self.root_life_factors),
        }
    }
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BearingType {
    Ball,
    Roller,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MeshGear {
    Pinion,
    Wheel,
}

/// A bearing of a parallel stage's shaft, loaded by that stage's mesh through the shaft's static
/// reactions.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSpec {
    pub name: String,
    /// The parallel stage whose gear the shaft carries.
    pub stage: String,
    pub gear: MeshGear,
    /// Axial position along the shaft from the gear's centre plane, m (either sign; a shaft needs
    /// bearings on both sides).
    pub position_m: f64,
    #[serde(rename = "type")]
    pub kind: BearingType,
    /// Basic dynamic load rating C, N.
    pub dynamic_rating_n: f64,
    /// Whether it takes the helix's axial force (shared equally with the shaft's other axial
    /// bearings).
    #[serde(default)]
    pub axial: bool,
    /// P = F_r when F_a / F_r <= e, else X F_r + Y F_a.
    #[serde(default)]
    pub e: f64,
    #[serde(default = "one")]
    pub x: f64,
    #[serde(default)]
    pub y: f64,
}

/// The NREL 5 MW reference gearbox's HSS and IMS bearings (reference/drivetrain_data.md 2.3:
/// names, types, C; positions and the tapered bearings' e, X, Y are this project's estimates).
pub fn default_bearings() -> Vec<BearingSpec> {
    let b = |name: &str, gear, position_m, kind, c_kn: f64, axial, e, x, y| BearingSpec {
        name: name.into(),
        stage: "hss".into(),
        gear,
        position_m,
        kind,
        dynamic_rating_n: c_kn * 1e3,
        axial,
        e,
        x,
        y,
    };
    use BearingType::Roller;
    use MeshGear::{Pinion, Wheel};
    vec![
        b("hs_a", Pinion, -0.35, Roller, 1460.0, false, 0.0, 1.0, 0.0),
        b("hs_b", Pinion, 0.30, Roller, 1644.0, true, 0.43, 0.4, 1.4),
        b("hs_c", Pinion, 0.45, Roller, 1644.0, true, 0.43, 0.4, 1.4),
        b("ims_a", Wheel, -0.45, Roller, 1420.0, false, 0.0, 1.0, 0.0),
        b("ims_b", Wheel, 0.40, Roller, 1467.0, true, 0.40, 0.4, 1.5),
        b("ims_c", Wheel, 0.60, Roller, 1467.0, true, 0.40, 0.4, 1.5),
    ]
}
