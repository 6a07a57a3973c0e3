//! The program's elements as plain `#[repr(C)]` data, and the program that holds them (see the
//! module's comment in `program`).

use bytemuck::{Pod, Zeroable};

/// Most DOFs one gear mesh projects onto (paper 002, eq. 2): two rotations and, for a
/// bending-torsional helical pair, both gear centres' x, y and axial translations.
pub const MAX_MESH_DOFS: usize = 8;
/// Mesh-stiffness harmonics per mesh, orders 1..=MAX_STIFFNESS_HARMONICS of the mesh phase.
pub const MAX_STIFFNESS_HARMONICS: usize = 3;
/// Torque-ripple harmonic slots per program (orders shared by every lane, amplitudes per lane).
pub const MAX_RIPPLE_HARMONICS: usize = 8;
/// Highest ripple order the kernel's angle recurrence supports.
pub const MAX_RIPPLE_ORDER: u32 = 96;
/// DOFs a spring's stretch takes beyond its two ends: a main bearing's on a floating platform
/// reads the platform's two translations and a rotation besides the shaft's own two terms.
pub const MAX_SPRING_EXTRA_DOFS: usize = 4;
/// Points of a mooring's force-displacement table (paper 002 table 2 has three).
pub const MAX_MOORING_POINTS: usize = 8;
/// A DOF index meaning "ground" (a fixed body such as the ring gear).
pub const GROUND: u32 = u32::MAX;

/// Where the rotor's aerodynamic torque comes from.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RotorAero {
    /// A tabulated Cq(TSR, pitch) surface.
    CqTable,
    /// Heier's empirical Cp(lambda, beta) formula.
    Heier,
    /// Given per lane as an input series (the decoupled method: OpenFAST's RtAeroMxh).
    Input,
}

/// Most values per sample of a lane's excitation series: wind speed (m/s), rotor torque (N m,
/// used with `RotorAero::Input`), generator torque demand (N m, used with `GeneratorDemand::Series`), and
/// with a decoupled method's hub loads (`InputLoad`) the five slots from EXC_THRUST on. A
/// program's series hold `LaneProgram::excitation_channels()` of them: three without hub loads,
/// so that a torque-only study's memory and interpolation stay what they were.
pub const EXCITATION_CHANNELS: usize = 8;
/// Values per sample of a series without hub loads.
pub const TORQUE_EXCITATION_CHANNELS: usize = 3;
/// Excitation slots of the hub loads, in OpenFAST's nonrotating shaft frame (x along the shaft
/// downwind, y to the left looking downwind, z up): thrust (N), shear forces along y and z (N),
/// bending moments about y and z (N m).
pub const EXC_THRUST: u32 = 3;
pub const EXC_SHEAR_Y: u32 = 4;
pub const EXC_SHEAR_Z: u32 = 5;
pub const EXC_MOMENT_Y: u32 = 6;
pub const EXC_MOMENT_Z: u32 = 7;

/// Program-wide sizes and constants.
#[repr(C)]
#[derive(Clone, Copy, Debug, Zeroable)]
pub struct Header {
    pub n_dof: u32,
    pub n_spring: u32,
    pub n_mesh: u32,
    pub n_phase_group: u32,
    pub n_channel: u32,
    pub n_ldd: u32,
    /// DOF that carries the generator torque and whose speed the controller measures.
    pub generator_dof: u32,
    pub aero_model: RotorAero,
    pub cq_n_tsr: u32,
    pub cq_n_pitch: u32,
    pub n_ripple: u32,
    /// Steps between controller updates (the controller is a sampled system held between samples).
    pub controller_every: u32,
    pub ripple_orders: [u32; MAX_RIPPLE_HARMONICS],
    pub generator_demand: GeneratorDemand,
    /// 1: some lane's start-up connects the generator when its speed reaches a value
    /// (LaneInput::connect_speed_radps), so the kernels test it at every step.
    pub connect_on_speed: u32,
    pub time_step_s: f64,
    pub air_density_kgpm3: f64,
    pub rotor_radius_m: f64,
    pub cq_tsr0: f64,
    pub cq_dtsr: f64,
    pub cq_pitch0_rad: f64,
    pub cq_dpitch_rad: f64,
    pub pole_pairs: f64,
    /// Heier model only: lambda is multiplied by this before the formula.
    pub heier_tsr_scale: f64,
}

/// One generalised coordinate.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Dof {
    /// Rotary inertia (kg m^2) or mass (kg).
    pub inertia: f64,
    /// Kinematic ratio to the reference rotation for a rigid rotation.
    pub ratio: f64,
}

/// Linear spring-damper on the stretch `s_a psi_a - s_b psi_b - sum_j s_c[j] psi_c[j]` (b may be
/// GROUND; a zero s_c leaves its DOF out). The further DOFs carry a planet's pin on a carrier
/// that translates as well as turns, and a main bearing between the rotor's shaft and a
/// floating platform that both translate and tilt.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Spring {
    pub a: u32,
    pub b: u32,
    pub c: [u32; MAX_SPRING_EXTRA_DOFS],
    pub s_a: f64,
    pub s_b: f64,
    pub s_c: [f64; MAX_SPRING_EXTRA_DOFS],
    pub stiffness: f64,
    pub damping: f64,
}

impl Spring {
    /// A spring on `s_a psi_a - s_b psi_b` alone.
    pub fn between(a: u32, b: u32, s_a: f64, s_b: f64, stiffness: f64, damping: f64) -> Self {
        Spring {
            a,
            b,
            c: [GROUND; MAX_SPRING_EXTRA_DOFS],
            s_a,
            s_b,
            s_c: [0.0; MAX_SPRING_EXTRA_DOFS],
            stiffness,
            damping,
        }
    }

    /// The stretch as (DOF, coefficient) terms; the spring's load pushes each DOF by
    /// -coefficient x load. Every backend and the linear analysis read the spring through this.
    pub fn terms(&self) -> Vec<(usize, f64)> {
        let mut t = vec![(self.a as usize, self.s_a)];
        if self.b != GROUND {
            t.push((self.b as usize, -self.s_b));
        }
        for (d, s) in self.c.iter().zip(&self.s_c) {
            if *s != 0.0 {
                t.push((*d as usize, -s));
            }
        }
        t
    }
}

/// Gear mesh: deflection `sum_j g_j psi_j` along the line of action, time-varying stiffness on the
/// phase of its phase group, symmetric backlash dead zone, viscous damping while in contact.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Mesh {
    pub dofs: [u32; MAX_MESH_DOFS],
    pub phase_group: u32,
    pub _pad: u32,
    pub g: [f64; MAX_MESH_DOFS],
    pub stiffness_mean: f64,
    /// k(phi) = k_mean (1 + sum_h (sin_coef_h sin(h phi) + cos_coef_h cos(h phi))): the mesh's
    /// own phase offset and each harmonic's amplitude and phase folded in by the assembly.
    pub sin_coef: [f64; MAX_STIFFNESS_HARMONICS],
    pub cos_coef: [f64; MAX_STIFFNESS_HARMONICS],
    /// Half the backlash along the line of action, m.
    pub half_backlash: f64,
    pub damping: f64,
    /// Sliding friction along the tooth (0: none). The contact point sits
    /// s = base_pitch (frac((phase + phase_offset) / 2 pi) - 1/2) from the pitch point; the
    /// sliding speed is v_s = sum_j (friction_h0_j + s friction_h1_j) omega_j over `dofs`
    /// (absolute speeds: the friction arms and the centres' velocities across the line of
    /// action), and the friction force mu |F| sigma(v_s / friction_speed) acts back on the DOFs
    /// as -F_f (h0_j + s h1_j), with sigma(x) = x / (1 + |x|) the smoothed sign.
    pub friction_coefficient: f64,
    pub friction_speed_mps: f64,
    pub base_pitch_m: f64,
    pub phase_offset_rad: f64,
    pub friction_h0: [f64; MAX_MESH_DOFS],
    pub friction_h1: [f64; MAX_MESH_DOFS],
    /// Static transmission error e(phi) = sum_h (ste_sin_h sin(h phi) + ste_cos_h cos(h phi)),
    /// m, on the group phase with the mesh's offset folded in like the stiffness's: the teeth's
    /// elastic deflection is delta - e (the damping stays on the rate of delta).
    pub ste_sin_m: [f64; MAX_STIFFNESS_HARMONICS],
    pub ste_cos_m: [f64; MAX_STIFFNESS_HARMONICS],
}

impl Mesh {
    /// The DOFs the mesh force acts on, with their projections g (unused slots left out).
    pub fn terms(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.dofs
            .iter()
            .zip(&self.g)
            .filter(|(_, g)| **g != 0.0)
            .map(|(d, g)| (*d as usize, *g))
    }

    /// The DOFs the friction acts on, with (h0, h1) of the sliding speed; none without friction.
    pub fn friction_terms(&self) -> Vec<(usize, f64, f64)> {
        if self.friction_coefficient == 0.0 {
            return vec![];
        }
        (0..MAX_MESH_DOFS)
            .filter(|&j| self.friction_h0[j] != 0.0 || self.friction_h1[j] != 0.0)
            .map(|j| {
                (
                    self.dofs[j] as usize,
                    self.friction_h0[j],
                    self.friction_h1[j],
                )
            })
            .collect()
    }

    /// The transmission error's non-zero harmonics: (harmonic index, sin, cos coefficient), m.
    pub fn ste_terms(&self) -> Vec<(usize, f64, f64)> {
        (0..MAX_STIFFNESS_HARMONICS)
            .filter(|&h| self.ste_sin_m[h] != 0.0 || self.ste_cos_m[h] != 0.0)
            .map(|h| (h, self.ste_sin_m[h], self.ste_cos_m[h]))
            .collect()
    }
}

/// A mesh phase shared by the meshes of one stage: it advances at `sum_j rate_j omega_j`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct PhaseGroup {
    pub dofs: [u32; 2],
    pub rate: [f64; 2],
    pub initial_phase_rad: f64,
}

/// What a channel reads: `Channel::index` names which element of the kind.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChannelKind {
    DofSpeed,
    SpringLoad,
    MeshForce,
    AeroTorque,
    GeneratorTorque,
    WindSpeed,
    Pitch,
    GeneratorPower,
    /// The mechanical brake's torque on the generator shaft.
    BrakeTorque,
    /// The grid voltage as a fraction of nominal (1 outside dips).
    GridVoltage,
    /// ISO 281's equivalent dynamic load of one bearing from its gear's support forces (`index`
    /// into `LaneProgram::bearing_loads`).
    BearingLoad,
    /// A torque limiter's slip angle (rad) and the energy its slipping has dissipated (J).
    SlipAngle,
    SlipEnergy,
    /// The generator's and its brake's torque together: what a rigid high-speed shaft carries
    /// between the pinion and a generator on the same DOF.
    GeneratorShaftTorque,
    /// The rotor's thrust along its shaft (N).
    Thrust,
    /// The rotor's gyroscopic moment on its shaft (N m): index 0 about the shaft's normal (the
    /// yaw axis for an untilted shaft), 1 about its lateral axis (tilt).
    GyroscopicMoment,
    /// A DOF's position (m or rad: a translation or a rotation that does not follow the rotor).
    DofPosition,
    /// A mooring's restoring force (N).
    MooringForce,
    /// A hub load read from the lane's series, index i: excitation slot EXC_THRUST + i.
    HubLoad,
}

/// Where the rotor's thrust coefficient comes from.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ThrustSource {
    /// The Ct rows that follow the Cq rows of `LaneProgram::cq_table`.
    Table,
    /// Momentum theory on the rotor's own Cp (no Ct given, Heier's formula):
    /// Ct = 4 a (1 - a) with a from Cp = 4 a (1 - a)^2.
    Momentum,
}

/// The generator's electrical model.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeneratorKind {
    /// A converter-fed machine whose torque is the converter's demand.
    Pmsg,
    /// A grid-connected induction machine on its slip law.
    Induction,
    /// A doubly fed induction generator with its stator flux and rotor currents as states.
    Dfig,
}

/// Where the generator's torque demand comes from.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeneratorDemand {
    /// The lane's controller.
    Controller,
    /// The lane's excitation series (a decoupled run's generator torque).
    Series,
    /// The controller's PID following the generator speed the series holds (rad/s).
    SpeedTracking,
}

// SAFETY: discriminant 0 is a variant of each (Pmsg, Controller, Table, CqTable), so the
// all-zero value that `Zeroable::zeroed` makes of the structs holding them is valid.
unsafe impl Zeroable for RotorAero {}
unsafe impl Zeroable for GeneratorKind {}
unsafe impl Zeroable for GeneratorDemand {}
unsafe impl Zeroable for ThrustSource {}

/// Electrical states of a DFIG: stator flux d and q, rotor current d and q (synchronous frame
/// aligned with the nominal stator voltage, rotor quantities referred to the stator).
pub const DFIG_STATES: usize = 4;
/// A step index meaning "never" in a lane's event windows.
pub const NEVER: u32 = u32::MAX;
/// A start-up's connect step while it waits for its connection speed; the kernels replace it
/// with the step at which the generator reaches the speed. Far above any run's step count and
/// far below NEVER, so that `connect + connect_ramp` cannot wrap in u32.
pub const CONNECT_ON_SPEED: u32 = 1 << 31;

/// The generator's electrical model and the brake, SI units on the generator shaft.
#[repr(C)]
#[derive(Clone, Copy, Debug, Zeroable)]
pub struct Electrical {
    pub model: GeneratorKind,
    /// Extra states after the electrical angle: DFIG_STATES for a DFIG, else 0.
    pub n_states: u32,
    pub induction_slope_nms: f64,
    pub induction_sync_radps: f64,
    pub induction_pull_out_nm: f64,
    pub induction_connect_radps: f64,
    pub dfig_stator_resistance_ohm: f64,
    pub dfig_stator_inductance_h: f64,
    pub dfig_magnetizing_h: f64,
    pub dfig_grid_radps: f64,
    /// Peak phase voltage (amplitude-invariant Park transform): sqrt(2/3) V_LL.
    pub dfig_voltage_peak_v: f64,
    /// 0: ideal current control.
    pub dfig_current_bandwidth_radps: f64,
    pub brake_torque_nm: f64,
    pub brake_full_speed_radps: f64,
    pub brake_off_speed_radps: f64,
}

/// A named output the reductions consume: `scale * quantity(kind, index)`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct Channel {
    pub kind: ChannelKind,
    pub index: u32,
    pub scale: f64,
}

/// A load-duration distribution: time and revolutions of a shaft per bin of a channel's value.
/// Bin 0 is the underflow and bin n_bins + 1 the overflow of [lo, lo + n_bins * width).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Ldd {
    pub channel: u32,
    pub n_bins: u32,
    /// The shaft's speed is `sum_j speed_coef_j omega_j` (a gear relative to its carrier).
    pub speed_dofs: [u32; 2],
    pub speed_coef: [f64; 2],
    pub lo: f64,
    pub width: f64,
}

/// Jonkman's NREL 5 MW baseline controller (DISCON), all on the generator side, SI units.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Controller {
    /// exp(-sample_period * corner_frequency) of the generator-speed low-pass filter.
    pub filter_alpha: f64,
    pub sample_period_s: f64,
    pub cut_in_speed_radps: f64,
    pub region2_start_radps: f64,
    pub region2_end_radps: f64,
    pub rated_speed_radps: f64,
    pub region2_gain: f64,
    pub slope15: f64,
    pub slope25: f64,
    pub sync_speed_radps: f64,
    pub rated_power_w: f64,
    pub max_torque_nm: f64,
    pub max_torque_rate_nmps: f64,
    pub region3_min_pitch_rad: f64,
    pub pitch_ref_speed_radps: f64,
    pub pitch_kp: f64,
    pub pitch_ki: f64,
    pub pitch_kk_rad: f64,
    pub pitch_min_rad: f64,
    pub pitch_max_rad: f64,
    pub pitch_max_rate_radps: f64,
    /// Speed tracking (`GeneratorDemand::SpeedTracking`): PID gains on the generator speed's
    /// error and exp(-sample_period * corner) of its low-pass filter.
    pub track_kp: f64,
    pub track_ki: f64,
    pub track_kd: f64,
    pub track_filter_alpha: f64,
}

/// Per-lane values: what differs between the cases of one batch without changing the program.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct LaneInput {
    /// Ripple term j is `cos_amp_j cos(o_j theta_e) + sin_amp_j sin(o_j theta_e)`, N m.
    pub ripple_cos_nm: [f64; MAX_RIPPLE_HARMONICS],
    pub ripple_sin_nm: [f64; MAX_RIPPLE_HARMONICS],
    /// Torque at which the ripple amplitudes hold; they scale with the controller's torque over
    /// it. 0 means absolute amplitudes.
    pub ripple_reference_torque_nm: f64,
    pub rotor_speed_radps: f64,
    pub pitch_rad: f64,
    pub generator_torque_nm: f64,
    pub pitch_integral: f64,
    pub electrical_angle_rad: f64,
    /// Event windows in steps (NEVER: not in this case): the grid voltage is `dip_voltage` in
    /// [dip_start, dip_end); the generator is disconnected from `disconnect_step`; from
    /// `estop_step` the blades pitch to feather and the brake ramps in over `brake_ramp_steps`;
    /// a start-up connects the generator from `connect_step` over `connect_ramp_steps`.
    pub dip_start_step: u32,
    pub dip_end_step: u32,
    pub disconnect_step: u32,
    pub estop_step: u32,
    pub connect_step: u32,
    pub connect_ramp_steps: u32,
    pub brake_ramp_steps: u32,
    pub _pad: u32,
    pub dip_voltage: f64,
    /// Feathering rate of an emergency stop, rad/s.
    pub feather_rate_radps: f64,
    /// With `connect_step` = CONNECT_ON_SPEED: the generator speed at which the start-up's
    /// connection begins, rad/s.
    pub connect_speed_radps: f64,
    /// Initial electrical states (DFIG: stator flux d, q in Wb; rotor current d, q in A).
    pub electrical_state: [f64; DFIG_STATES],
}

impl LaneInput {
    /// A lane with no events.
    pub fn no_events() -> Self {
        LaneInput {
            dip_start_step: NEVER,
            dip_end_step: NEVER,
            disconnect_step: NEVER,
            estop_step: NEVER,
            connect_step: 0,
            connect_ramp_steps: 0,
            brake_ramp_steps: 1,
            dip_voltage: 1.0,
            ..Zeroable::zeroed()
        }
    }
}

/// The whole program of one batch.
#[derive(Clone, Debug)]
pub struct LaneProgram {
    pub header: Header,
    pub controller: Controller,
    pub dofs: Vec<Dof>,
    pub springs: Vec<Spring>,
    pub meshes: Vec<Mesh>,
    pub phase_groups: Vec<PhaseGroup>,
    pub channels: Vec<Channel>,
    pub ldds: Vec<Ldd>,
    /// Cq values, row-major over TSR (rows) and pitch (columns).
    pub cq_table: Vec<f64>,
    pub electrical: Electrical,
    /// Mass-centre offsets of translating gears.
    pub unbalances: Vec<Unbalance>,
    /// Bearings rated from the dynamic support forces (`ChannelKind::BearingLoad` channels).
    pub bearing_loads: Vec<BearingLoad>,
    /// Gear supports whose x and y stiffness is a rolling-element ball bearing's contacts.
    pub ball_bearings: Vec<BallBearing>,
    /// Slip couplings in series with a shaft spring.
    pub torque_limiters: Vec<TorqueLimiter>,
    /// Physical bounds on channels, tested at every step: the first step outside marks the lane
    /// non-physical (its numbers are finite but describe no machine).
    pub guards: Vec<Guard>,
    /// Constant generalised forces: the weight of the rotor on its shaft and the buoyancy that
    /// carries it on a floating platform.
    pub body_forces: Vec<BodyForce>,
    /// The rotor's thrust (none: a torque-only drivetrain).
    pub thrusts: Vec<Thrust>,
    /// The spinning rotor's gyroscopic moment on the body that carries it.
    pub gyroscopics: Vec<Gyroscopic>,
    /// Non-linear restoring forces of a floating platform's mooring lines.
    pub moorings: Vec<Mooring>,
    /// DOFs whose coordinates follow a floating platform's rigid motion.
    pub follows: Vec<Follow>,
    /// Generalised forces read from the lane's excitation series (the decoupled hub loads).
    pub input_loads: Vec<InputLoad>,
    /// The thrust's spread over the blades (aerodynamic imbalance, wind shear) and the hub
    /// moments it makes: none, or one with the rotor's thrust.
    pub blade_thrusts: Vec<BladeThrust>,
    /// The drivetrain's torque reaction on the floating platform that carries its housing.
    pub torque_reactions: Vec<TorqueReaction>,
}

/// The torque the drivetrain passes to its housing, taken as the main shaft's (the torque the
/// rotor's DOF receives from the drivetrain, negated): the gearbox's and generator's reactions
/// cancel on one nacelle but for their own parts' changes of angular momentum, which this leaves
/// out (for the NREL 5 MW the generator's is 1/680 of the rotor's). It acts about the shaft's
/// axis e_a in the rotor's sense of rotation, as coef[j] times it on `dofs[j]`: the platform's
/// roll cos(tilt) and yaw -sin(tilt).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct TorqueReaction {
    pub dofs: [u32; 2],
    pub coef: [f64; 2],
}

/// The rotor's thrust T spread over three blades, each blade's share acting at its thrust centre
/// r from the hub: blade i at azimuth psi_i = theta + 2 pi i / 3 (theta: phase group
/// `phase_group`, 0 with blade 1 up, turning from e_n towards e_l, the rotor's sense), its share
/// T w_i / sum_j w_j with w_i = (1 + imbalance [i = 0]) (1 + height_ratio cos psi_i)^shear_power.
/// A quasi-steady model: a blade's thrust follows the dynamic pressure of the power-law wind
/// V (z / H)^alpha at its thrust centre's height (shear_power = 2 alpha, height_ratio = r / H),
/// and the total stays the Ct table's at the rotor-effective wind. The hub moments in
/// OpenFAST's nonrotating shaft frame, M_y = sum_i F_i r cos psi_i (y = -e_l) and
/// M_z = sum_i F_i r sin psi_i (z = e_n), act as -M_y on the tilt DOF `on[0]` and M_z on the yaw
/// DOF `on[1]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct BladeThrust {
    pub on: [u32; 2],
    pub phase_group: u32,
    pub _pad: u32,
    pub imbalance: f64,
    pub shear_power: f64,
    pub height_ratio: f64,
    pub radius_m: f64,
}

/// `coef` times excitation slot `slot` as a generalised force on `dof`: one term of a hub load
/// from a file, projected on the body that carries the rotor.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct InputLoad {
    pub slot: u32,
    pub dof: u32,
    pub coef: f64,
}

/// A constant generalised force on one DOF (N or N m).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct BodyForce {
    pub dof: u32,
    pub _pad: u32,
    pub force: f64,
}

/// The rotor's thrust T = 1/2 rho pi R^2 Ct(lambda, beta) V^2 along its shaft, acting as
/// `coef[j] T` on `dofs[j]` (GROUND: unused): the shaft's axial translation, or without a main
/// shaft the platform's surge, heave and pitch through the hub's lever.
#[repr(C)]
#[derive(Clone, Copy, Debug, Zeroable)]
pub struct Thrust {
    pub dofs: [u32; 3],
    pub source: ThrustSource,
    pub coef: [f64; 3],
}

/// The gyroscopic moment of a rotor of polar inertia J spinning at Omega (the reference speed)
/// in a body that turns at omega across its axis: -omega x H with H = J Omega e_a. omega's
/// components about the shaft's lateral axis e_l and normal e_n are sum_j lateral[j] q'_j and
/// sum_j normal[j] q'_j over `dofs` (the shaft's own rates and, where its coordinates follow a
/// platform, the platform's), and the moment J Omega omega_n about e_l acts on DOF `on[0]`,
/// -J Omega omega_l about e_n on `on[1]`: on a rigid body it does no work.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Gyroscopic {
    pub dofs: [u32; 6],
    pub on: [u32; 2],
    pub lateral: [f64; 6],
    pub normal: [f64; 6],
    pub polar_inertia_kgm2: f64,
}

/// A DOF stored as its deviation from the rigid motion of a floating platform, as the gear
/// rotations are stored as deviations from the rotor's: the body's absolute coordinate is
/// psi + sum_j coef[j] psi_platform[j] (GROUND: unused), so that a bearing's stretch never
/// subtracts the platform's metres of surge from the shaft's. Its acceleration is its absolute
/// one less sum_j coef[j] times the platform DOFs' (`Laws::rhs`), and the forces that springs
/// put on it reach the platform as -coef[j] times them (the bearings' reactions).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Follow {
    pub dof: u32,
    pub platform: [u32; 3],
    pub coef: [f64; 3],
}

impl Follow {
    /// The platform DOFs it follows, with their coefficients.
    pub fn terms(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.platform
            .iter()
            .zip(&self.coef)
            .filter(|(d, c)| **d != GROUND && **c != 0.0)
            .map(|(d, c)| (*d as usize, *c))
    }
}

/// A piecewise-linear restoring force F(x) on DOF `dof` through `n_points` points of its
/// force-displacement table (x ascending), extended linearly beyond its ends, written as the
/// hinge sum F(x) = f0 + k0 (x - x0) + sum_i dk_i max(x - x_i, 0) so that it is branch-free.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Mooring {
    pub dof: u32,
    pub n_hinges: u32,
    pub x0_m: f64,
    pub f0_n: f64,
    pub k0_npm: f64,
    pub hinge_m: [f64; MAX_MOORING_POINTS],
    pub hinge_dk_npm: [f64; MAX_MOORING_POINTS],
}

impl Mooring {
    /// The hinge sum through the table's points (x ascending, at least two).
    pub fn through(dof: u32, x: &[f64], f: &[f64]) -> Self {
        let slope = |i: usize| (f[i + 1] - f[i]) / (x[i + 1] - x[i]);
        let mut m = Mooring {
            dof,
            n_hinges: (x.len() - 2) as u32,
            x0_m: x[0],
            f0_n: f[0],
            k0_npm: slope(0),
            ..Zeroable::zeroed()
        };
        for i in 1..x.len() - 1 {
            m.hinge_m[i - 1] = x[i];
            m.hinge_dk_npm[i - 1] = slope(i) - slope(i - 1);
        }
        m
    }

    /// The slope dF/dx at x: the linearised stiffness the modal analysis takes.
    pub fn stiffness_at(&self, x: f64) -> f64 {
        let mut k = self.k0_npm;
        for i in 0..self.n_hinges as usize {
            if x > self.hinge_m[i] {
                k += self.hinge_dk_npm[i];
            }
        }
        k
    }
}

/// Channel `channel` must stay within [lo, hi] (its scaled value, as written); a lane records the
/// first step it does not (NaN included: a diverged lane is also outside).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Guard {
    pub channel: u32,
    pub _pad: u32,
    pub lo: f64,
    pub hi: f64,
}

/// A torque limiter (slip coupling) in series with shaft spring `spring`: a friction clutch
/// that holds below `slip_torque_nm` and slips above it (program/laws/torque_limiter.rs). Each
/// adds two states: its slip angle and the energy slipping has dissipated.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct TorqueLimiter {
    pub spring: u32,
    pub _pad: u32,
    pub slip_torque_nm: f64,
    /// The slip speed at which the clutch carries twice its slip torque: the regularisation of
    /// Coulomb friction that keeps the law continuous (large: sharp saturation).
    pub smoothing_speed_radps: f64,
}

/// One bearing's share of its gear's support forces and its ISO 281 factors: F_r =
/// radial_share |(F_x, F_y)|, F_a = axial_share |F_z|, and P = F_r where F_a / F_r <= e, else
/// x F_r + y F_a. The shares are the static reactions of the shaft on its bearings (a beam on
/// two supports), so that in equilibrium P is the quasi-static rating's load.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct BearingLoad {
    /// The gear's x, y and axial support springs; GROUND where the gear has no axial DOF.
    pub springs: [u32; 3],
    pub _pad: u32,
    pub radial_share: f64,
    pub axial_share: f64,
    pub e: f64,
    pub x: f64,
    pub y: f64,
}

/// A deep-groove ball bearing under a gear (paper 000): `n_balls` balls spaced evenly in a cage
/// that turns at the phase of `phase_group` (the fundamental train frequency of the inner ring's
/// shaft, outer ring fixed). Ball j at theta_j = cage + 2 pi j / n_balls is compressed by
/// delta_j = x cos theta_j + y sin theta_j - radial_clearance and pushes back with the Hertzian
/// point contact k delta_j^1.5 where delta_j > 0. In the time domain this replaces the x and y
/// stiffness of the two support springs (their damping stays); the modal analysis and the static
/// deflection keep the springs' linear stiffness as the bearing's linearisation.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct BallBearing {
    /// The x and y support springs of the gear (to ground, on its x and y DOFs).
    pub springs: [u32; 2],
    pub phase_group: u32,
    pub n_balls: u32,
    /// Hertzian contact stiffness of one ball between both races, N/m^1.5.
    pub contact_stiffness: f64,
    pub radial_clearance_m: f64,
}

/// A gear whose mass centre sits `mass_eccentricity_kgm / m` off its axis: the centrifugal force
/// m e omega^2 turns with the gear, (cos theta, sin theta) on its x and y DOFs, theta the phase of
/// `phase_group` (the gear's own angle). The coupling back on the rotation (m e x the centre's
/// acceleration) is left out: it is second order in the small displacements.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Unbalance {
    /// Rotation, x and y DOFs of the gear.
    pub dofs: [u32; 3],
    pub phase_group: u32,
    pub mass_eccentricity_kgm: f64,
}

impl LaneProgram {
    /// Values per sample of this program's excitation series.
    pub fn excitation_channels(&self) -> usize {
        if self.input_loads.is_empty() {
            TORQUE_EXCITATION_CHANNELS
        } else {
            EXCITATION_CHANNELS
        }
    }

    /// Highest mesh-stiffness harmonic any mesh uses: both kernels compute this many.
    pub fn n_stiffness_harmonics(&self) -> usize {
        // An unbalance needs its group's first harmonic: the gear's own sine and cosine.
        // So does a ball bearing: the cage's.
        // And the blades' thrust: the rotor's.
        let unbalanced = usize::from(
            !self.unbalances.is_empty()
                || !self.ball_bearings.is_empty()
                || !self.blade_thrusts.is_empty(),
        );
        self.meshes
            .iter()
            .flat_map(|m| {
                (0..MAX_STIFFNESS_HARMONICS)
                    .filter(|&h| {
                        [m.sin_coef[h], m.cos_coef[h], m.ste_sin_m[h], m.ste_cos_m[h]]
                            .iter()
                            .any(|c| *c != 0.0)
                    })
                    .map(|h| h + 1)
            })
            .max()
            .unwrap_or(0)
            .max(unbalanced)
    }

    /// The ball bearing whose contacts stand in for spring `si`'s stiffness in the time domain,
    /// and its axis there (0 x, 1 y).
    pub fn ball_bearing_of_spring(&self, si: usize) -> Option<(usize, usize)> {
        self.ball_bearings.iter().enumerate().find_map(|(bi, b)| {
            b.springs
                .iter()
                .position(|&s| s as usize == si)
                .map(|axis| (bi, axis))
        })
    }

    /// The torque limiter in series with spring `si`.
    pub fn torque_limiter_of_spring(&self, si: usize) -> Option<usize> {
        self.torque_limiters
            .iter()
            .position(|t| t.spring as usize == si)
    }

    /// Spring `si`'s stretch in absolute coordinates, where its DOFs' stored ones follow the
    /// platform (`Follow`): each following term g psi_i brings -g coef_j on platform DOF j, so
    /// that the linear analysis sees the platform's stiffness against the shaft; else its terms.
    pub fn absolute_terms(&self, si: usize) -> Vec<(usize, f64)> {
        let mut terms = self.springs[si].terms();
        for (d, g) in self.springs[si].terms() {
            if let Some(f) = self.follows.iter().find(|f| f.dof as usize == d) {
                terms.extend(f.terms().map(|(p, c)| (p, -g * c)));
            }
        }
        terms
    }

    /// Absolute coordinates from stored ones (the following DOFs' platform part added).
    pub fn absolute(&self, psi: &[f64]) -> Vec<f64> {
        let mut abs = psi.to_vec();
        for f in &self.follows {
            abs[f.dof as usize] += f.terms().map(|(p, c)| c * psi[p]).sum::<f64>();
        }
        abs
    }

    /// Stored coordinates from absolute ones.
    pub fn stored(&self, abs: &[f64]) -> Vec<f64> {
        let mut psi = abs.to_vec();
        for f in &self.follows {
            psi[f.dof as usize] -= f.terms().map(|(p, c)| c * abs[p]).sum::<f64>();
        }
        psi
    }

    /// Total LDD bins, underflow and overflow included.
    pub fn n_ldd_bins(&self) -> usize {
        self.ldds.iter().map(|l| l.n_bins as usize + 2).sum()
    }
}
