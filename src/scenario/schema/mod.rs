//! The study file's schema. Every key is declared with its unit, default and allowed values in
//! `scenario::keys` (docs/reference.md is printed from it); defaults that come
//! from a published source say so where they are defined.
//!
//! This file holds the study's top level, the wind, faults, matrix, site and output sections;
//! `drivetrain` holds the drivetrain's parts (stages, coupling, generator, brake, torque
//! limiter) and `fatigue` the fatigue assessment's settings (ISO 6336 factors, bearings).

mod defaults;
mod drivetrain;
mod fatigue;
mod support;

use defaults::one;
pub use drivetrain::*;
pub use fatigue::*;
pub use support::*;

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
    /// The design load spectrum's events: faults and manoeuvres counted by occurrences or hours.
    #[serde(default)]
    pub lifetime: LifetimeSection,
    /// Grid faults and manoeuvres the matrix's `faults` axis names.
    #[serde(default)]
    pub faults: BTreeMap<String, Fault>,
    /// Bounds outside which a case describes no machine and is marked `nonphysical`.
    #[serde(default)]
    pub guards: GuardSection,
    /// The rotor's mass, thrust and gyroscopic moment on its main shaft's bearings.
    #[serde(default)]
    pub rotor_support: Option<RotorSupport>,
    /// A floating platform under the tower.
    #[serde(default)]
    pub platform: Option<Platform>,
    /// Values no source gives, each drawn once per seed from its distribution
    /// (`scenario::uncertain`); keyed by the study key they replace.
    #[serde(default)]
    pub uncertain: BTreeMap<String, Distribution>,
}

/// What an uncertain key's value is drawn from (drawn by `scenario::uncertain`).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "distribution", rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    Uniform {
        low: f64,
        high: f64,
    },
    /// Truncated to [low, high] where given.
    Normal {
        mean: f64,
        std: f64,
        #[serde(default)]
        low: Option<f64>,
        #[serde(default)]
        high: Option<f64>,
    },
    /// ln X normal about ln(median) with standard deviation `sigma_ln`; truncated where given.
    LogNormal {
        median: f64,
        sigma_ln: f64,
        #[serde(default)]
        low: Option<f64>,
        #[serde(default)]
        high: Option<f64>,
    },
    /// One of the values, each as likely.
    Values {
        values: Vec<f64>,
    },
}

/// Physical bounds on every step of every case, as multiples of the rated point the controller
/// section gives (rated power at `pitch_ref_speed_radps`, the same point the LDD ranges use).
/// A case that leaves one is marked `nonphysical` with the time and the quantity: its numbers
/// are finite but belong to no turbine (a rotor spun backwards by an aerodynamic model beyond
/// its range, a generator far beyond any overspeed trip, teeth passing through each other).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuardSection {
    /// The rotor turning backwards faster than this fraction of its rated speed: it turns
    /// against the wind.
    pub reverse_rotor_speed_of_rated: f64,
    /// The generator above this multiple of its rated speed (overspeed trips sit at 1.1 to 1.3).
    pub generator_overspeed_of_rated: f64,
    /// The aerodynamic torque's magnitude above this multiple of the rated rotor torque.
    pub aero_torque_of_rated: f64,
    /// A mesh with backlash deflected by more than this many backlashes (its force over its mean
    /// stiffness, beyond the free play).
    pub mesh_deflection_of_backlash: f64,
}

impl Default for GuardSection {
    fn default() -> Self {
        GuardSection {
            reverse_rotor_speed_of_rated: 0.1,
            generator_overspeed_of_rated: 1.5,
            aero_torque_of_rated: 3.0,
            mesh_deflection_of_backlash: 10.0,
        }
    }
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
    /// The published turbine whose values (controller, bearings, speed loop) apply where the
    /// study leaves them out; without it, leaving one out is an error (scenario/reference.rs).
    #[serde(default)]
    pub reference: Option<ReferenceTurbine>,
    pub rotor_radius_m: f64,
    pub air_density_kgpm3: f64,
    pub rotor_inertia_kgm2: f64,
    pub aero: Aero,
}

/// A published reference turbine.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
pub enum ReferenceTurbine {
    /// Jonkman et al. 2009, NREL/TP-500-38060, with the Nejad et al. 2016 gearbox.
    #[serde(rename = "nrel5mw")]
    Nrel5mw,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum Aero {
    /// Cq(TSR, pitch) in the ROSCO rotor-performance text format.
    CqTable { file: String },
    /// Cp(TSR, pitch) as CSV in long form (`tsr`, `pitch_deg`, `cp`), used as Cq = Cp / TSR.
    CpCsv { file: String },
    /// Heier's Cp(lambda, beta); `tsr_scale` stretches lambda to move the optimum to a turbine's.
    Heier {
        #[serde(default = "one")]
        tsr_scale: f64,
    },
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
    /// The rotor runs up with the generator disengaged, which is then connected progressively:
    /// at a time (`connect_s`) or when the generator reaches a speed (`connect_speed_rpm`, as
    /// paper 002's induction machine connects), one of the two.
    StartUp {
        #[serde(default)]
        connect_s: Option<f64>,
        #[serde(default)]
        connect_speed_rpm: Option<f64>,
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
        /// The rotor's thrust, shear forces and bending moments on the main shaft from the same
        /// file (needs `[rotor_support]`).
        #[serde(default)]
        hub_loads: Option<HubLoads>,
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
    /// Turbulence intensities sigma_1 / V (fractions, ascending): with a turbulent wind model,
    /// every wind speed runs at each of them, and the lifetime weights them by IEC 61400-1's
    /// log-normal sigma_1 given V; none: the wind model's normal turbulence model.
    #[serde(default)]
    pub turbulence_intensities: Vec<f64>,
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
    /// Also write each series case as an OpenFAST text file, openfast/<case_id>.out.
    pub openfast: bool,
    /// Also write each series case as an OpenFAST binary file, openfast/<case_id>.outb (int16
    /// channels, FileID 2, or 4 where a name is longer than 10 characters).
    pub openfast_binary: bool,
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
            openfast_binary: false,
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
