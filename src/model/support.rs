//! What carries the rotor beyond its torque: the rotor and main shaft as one rigid body on its
//! bearings, and a floating platform under the tower. Both are DOFs and springs like the
//! gearbox's, with the loads that only they feel: weight, thrust, the gyroscopic moment and the
//! mooring.
//!
//! Frames. The platform's DOFs are the global surge X (downwind), heave Y (up), sway Z = X x Y,
//! and rotations about X (roll), Z (pitch) and Y (yaw), about its centre of mass; a rotation
//! about Z turns a point (X, Y) by theta (-Y, X). The rotor body's DOFs are its centre of mass's
//! translations along the shaft's axis e_a = (cos tau, -sin tau) (downwind, the hub raised by
//! the tilt tau), its normal e_n = (sin tau, cos tau) and its lateral e_l = Z, and its rotations
//! about e_l (tilt) and e_n (yaw). A point s along e_a from the body's centre moves by
//! (u_a, u_n + s beta, u_l - s gamma). The bearings' stretches are those of the shaft's point
//! less the platform's point under it, projected on the shaft's axes, so that any rigid motion
//! of both together leaves every bearing unloaded (tests/support.rs).

use super::builder::{Builder, SpringKind};
use crate::program::*;
use crate::scenario::{HubLoads, Platform, RotorSupport, Study, WindModel};

/// What the supports add to the program, and the channels that read them.
#[derive(Default)]
pub(super) struct Supported {
    pub(super) body_forces: Vec<BodyForce>,
    pub(super) thrusts: Vec<Thrust>,
    pub(super) gyroscopics: Vec<Gyroscopic>,
    pub(super) moorings: Vec<Mooring>,
    pub(super) follows: Vec<Follow>,
    pub(super) input_loads: Vec<InputLoad>,
    pub(super) blade_thrusts: Vec<BladeThrust>,
    pub(super) torque_reactions: Vec<TorqueReaction>,
    /// (name, unit, kind, index, scale) beyond the springs' own channels.
    pub(super) channels: Vec<(String, &'static str, ChannelKind, u32, f64)>,
    /// Each shaft bearing's name and its normal, lateral and axial springs (GROUND: no axial).
    pub(super) bearings: Vec<(String, [u32; 3])>,
}

/// The rotor body's DOFs.
struct RotorBody {
    axial: u32,
    normal: u32,
    lateral: u32,
    tilt: u32,
    yaw: u32,
    mass_kg: f64,
    /// Its centre of mass downwind of the hub along the shaft, m.
    centre_m: f64,
}

/// The platform's DOFs: surge, sway, heave, roll, pitch, yaw.
struct PlatformBody {
    dofs: [u32; 6],
}

const SURGE: usize = 0;
const SWAY: usize = 1;
const HEAVE: usize = 2;
const ROLL: usize = 3;
const PITCH: usize = 4;
const YAW: usize = 5;

/// Adds the rotor support and the platform the study has, with their loads. `thrust_source` is
/// the aerodynamics' (validation refuses a thrust for a decoupled torque drive).
pub(super) fn supports(b: &mut Builder, study: &Study, thrust_source: ThrustSource) -> Supported {
    let mut out = Supported::default();
    let polar = study.turbine.rotor_inertia_kgm2;
    let rotor = study
        .rotor_support
        .as_ref()
        .map(|r| rotor_body(b, r, polar));
    let platform = study.platform.as_ref().map(|p| platform_body(b, p));
    if let (Some(p), Some(spec)) = (&platform, &study.platform) {
        platform_loads(b, p, spec, &mut out);
    }
    let tilt = study
        .rotor_support
        .as_ref()
        .map_or(0.0, |r| r.tilt_deg.to_radians());
    let (st, ct) = tilt.sin_cos();
    if let Some(p) = &platform {
        // The shaft's axis e_a = (cos tilt, -sin tilt) on (X, Y): roll and yaw.
        out.torque_reactions.push(TorqueReaction {
            dofs: [p.dofs[ROLL], p.dofs[YAW]],
            coef: [ct, -st],
        });
    }
    let hub = study
        .platform
        .as_ref()
        .map_or((0.0, 0.0), |p| (p.hub_downwind_m, p.hub_height_m));
    let thrust_on = study.rotor_support.as_ref().is_none_or(|r| r.thrust);
    let source = thrust_on.then_some(thrust_source);
    let hub_loads = match &study.wind.model {
        WindModel::File { hub_loads, .. } => hub_loads.as_ref(),
        _ => None,
    };
    if let (Some(r), Some(spec)) = (&rotor, &study.rotor_support) {
        let weight = r.mass_kg * spec.gravity_mps2;
        // OpenFAST's shaft loads are the rotor's whole action on the shaft, its weight
        // included: the body then weighs only its shaft.
        let carried = match hub_loads {
            Some(h) if h.shear_channels.is_some() || h.moment_channels.is_some() => {
                spec.shaft_mass_kg * spec.gravity_mps2
            }
            _ => weight,
        };
        // The body's centre of mass from the platform's.
        let centre = (hub.0 + r.centre_m * ct, hub.1 - r.centre_m * st);
        out.body_forces.push(BodyForce {
            dof: r.axial,
            _pad: 0,
            force: carried * st,
        });
        out.body_forces.push(BodyForce {
            dof: r.normal,
            _pad: 0,
            force: -carried * ct,
        });
        if let Some(h) = hub_loads {
            hub_input_loads(r, h, &mut out);
        }
        if let Some(p) = &platform {
            // The platform's buoyancy carries the rotor too: its zero is the whole turbine's
            // equilibrium, so the rotor's weight through the bearings meets its share here.
            out.body_forces.push(BodyForce {
                dof: p.dofs[HEAVE],
                _pad: 0,
                force: weight,
            });
            out.body_forces.push(BodyForce {
                dof: p.dofs[PITCH],
                _pad: 0,
                force: weight * centre.0,
            });
        }
        shaft_bearings(b, r, spec, &mut out);
        if spec.mass_imbalance_kgm > 0.0 {
            rotor_imbalance(b, r, spec.mass_imbalance_kgm);
        }
        if let Some(source) = source {
            out.thrusts.push(Thrust {
                dofs: [r.axial, GROUND, GROUND],
                source,
                coef: [1.0, 0.0, 0.0],
            });
            if spec.aero_imbalance > 0.0 || spec.wind_shear_exponent > 0.0 {
                blade_thrust(b, r, spec, study.turbine.rotor_radius_m, &mut out);
            }
        }
        let mut gyroscopic = Gyroscopic {
            dofs: [r.tilt, r.yaw, GROUND, GROUND, GROUND, GROUND],
            on: [r.tilt, r.yaw],
            lateral: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            normal: [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            polar_inertia_kgm2: polar,
        };
        if let Some(p) = &platform {
            out.follows = follows(r, p, (st, ct), centre);
            // The shaft's absolute rates: its own and the platform's pitch, roll and yaw.
            let d = p.dofs;
            gyroscopic.dofs[2..5].copy_from_slice(&[d[PITCH], d[ROLL], d[YAW]]);
            gyroscopic.lateral[2] = 1.0;
            gyroscopic.normal[3] = st;
            gyroscopic.normal[4] = ct;
        }
        out.gyroscopics.push(gyroscopic);
    } else if let Some(p) = &platform {
        // No main shaft: the rotor sits rigidly in the nacelle, on an untilted axis at the hub.
        if let Some(source) = source {
            out.thrusts.push(Thrust {
                dofs: [p.dofs[SURGE], p.dofs[PITCH], GROUND],
                source,
                coef: [1.0, -hub.1, 0.0],
            });
        }
        out.gyroscopics.push(Gyroscopic {
            dofs: [p.dofs[PITCH], p.dofs[YAW], GROUND, GROUND, GROUND, GROUND],
            on: [p.dofs[PITCH], p.dofs[YAW]],
            lateral: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            normal: [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            polar_inertia_kgm2: polar,
        });
    }
    if !out.thrusts.is_empty() {
        out.channels
            .push(("rotor_thrust_n".into(), "N", ChannelKind::Thrust, 0, 1.0));
    }
    if !out.gyroscopics.is_empty() {
        out.channels.push((
            "rotor_gyroscopic_moment_normal_nm".into(),
            "N m",
            ChannelKind::GyroscopicMoment,
            0,
            1.0,
        ));
        out.channels.push((
            "rotor_gyroscopic_moment_lateral_nm".into(),
            "N m",
            ChannelKind::GyroscopicMoment,
            1,
            1.0,
        ));
    }
    out
}

fn rotor_body(b: &mut Builder, r: &RotorSupport, polar: f64) -> RotorBody {
    let mass_kg = r.rotor_mass_kg + r.shaft_mass_kg;
    let half = 0.5 * r.shaft_length_m;
    let centre_m = r.shaft_mass_kg * half / mass_kg;
    let diametral = r.rotor_diametral_inertia_kgm2.unwrap_or(0.5 * polar)
        + r.rotor_mass_kg * centre_m * centre_m
        + r.shaft_mass_kg * (r.shaft_length_m.powi(2) / 12.0 + (half - centre_m).powi(2));
    RotorBody {
        axial: b.dof("rotor_axial".into(), mass_kg, 0.0),
        normal: b.dof("rotor_normal".into(), mass_kg, 0.0),
        lateral: b.dof("rotor_lateral".into(), mass_kg, 0.0),
        tilt: b.dof("rotor_tilt".into(), diametral, 0.0),
        yaw: b.dof("rotor_yaw".into(), diametral, 0.0),
        mass_kg,
        centre_m,
    }
}

fn platform_body(b: &mut Builder, p: &Platform) -> PlatformBody {
    let names = ["surge", "sway", "heave", "roll", "pitch", "yaw"];
    let inertia = [
        p.mass_kg + p.added_mass_kg[0],
        p.mass_kg + p.added_mass_kg[1],
        p.mass_kg + p.added_mass_kg[2],
        p.inertia_kgm2[0] + p.added_inertia_kgm2[0],
        p.inertia_kgm2[1] + p.added_inertia_kgm2[1],
        p.inertia_kgm2[2] + p.added_inertia_kgm2[2],
    ];
    PlatformBody {
        dofs: std::array::from_fn(|i| b.dof(format!("platform_{}", names[i]), inertia[i], 0.0)),
    }
}

/// Hydrostatic restoring and damping as springs to ground, the mooring in surge and sway, and
/// the platform's positions as channels in OpenFAST's signs (PtfmSurge ... PtfmYaw: y to port,
/// so sway and pitch read with the opposite sign of this frame's Z).
fn platform_loads(b: &mut Builder, p: &PlatformBody, spec: &Platform, out: &mut Supported) {
    let d = p.dofs;
    let restoring = [
        (SURGE, 0.0, spec.translation_damping_ns_per_m[0], true),
        (SWAY, 0.0, spec.translation_damping_ns_per_m[1], true),
        (
            HEAVE,
            spec.heave_stiffness_npm,
            spec.translation_damping_ns_per_m[2],
            true,
        ),
        (
            ROLL,
            spec.rotation_stiffness_nm_per_rad[0],
            spec.rotation_damping_nms_per_rad[0],
            false,
        ),
        (
            PITCH,
            spec.rotation_stiffness_nm_per_rad[1],
            spec.rotation_damping_nms_per_rad[1],
            false,
        ),
        (
            YAW,
            spec.rotation_stiffness_nm_per_rad[2],
            spec.rotation_damping_nms_per_rad[2],
            false,
        ),
    ];
    let names = ["surge", "sway", "heave", "roll", "pitch", "yaw"];
    for (axis, k, c, force) in restoring {
        if k == 0.0 && c == 0.0 {
            continue;
        }
        b.spring(
            format!("platform_{}_restoring", names[axis]),
            Spring::between(d[axis], GROUND, 1.0, 1.0, k, c),
            SpringKind::Restoring { force },
        );
    }
    for (axis, name) in [(SURGE, "surge"), (SWAY, "sway")] {
        out.channels.push((
            format!("platform_mooring_{name}_force_n"),
            "N",
            ChannelKind::MooringForce,
            out.moorings.len() as u32,
            1.0,
        ));
        out.moorings.push(Mooring::through(
            d[axis],
            &spec.mooring_displacement_m,
            &spec.mooring_force_n,
        ));
    }
    for (axis, name, unit, sign) in [
        (SURGE, "surge_m", "m", 1.0),
        (SWAY, "sway_m", "m", -1.0),
        (HEAVE, "heave_m", "m", 1.0),
        (ROLL, "roll_rad", "rad", 1.0),
        (PITCH, "pitch_rad", "rad", -1.0),
        (YAW, "yaw_rad", "rad", 1.0),
    ] {
        out.channels.push((
            format!("platform_{name}"),
            unit,
            ChannelKind::DofPosition,
            d[axis],
            sign,
        ));
    }
}

/// The rotor body's coordinates as deviations from the platform's rigid motion: for the
/// platform's translation t and rotation Omega = (roll, yaw, pitch) about (X, Y, Z), the body's
/// centre at R moves by D = t + Omega x R = (surge - pitch R_Y, heave + pitch R_X,
/// sway + roll R_Y - yaw R_X), which projected on e_a, e_n and e_l, with the body turning by
/// pitch about e_l and by Omega . e_n about e_n, is what each DOF follows.
fn follows(
    r: &RotorBody,
    p: &PlatformBody,
    (st, ct): (f64, f64),
    centre: (f64, f64),
) -> Vec<Follow> {
    let d = p.dofs;
    let (x, y) = centre;
    let follow = |dof: u32, terms: &[(usize, f64)]| {
        let mut f = Follow {
            dof,
            platform: [GROUND; 3],
            coef: [0.0; 3],
        };
        for (j, &(axis, c)) in terms.iter().enumerate() {
            f.platform[j] = d[axis];
            f.coef[j] = c;
        }
        f
    };
    vec![
        follow(
            r.axial,
            &[(SURGE, ct), (HEAVE, -st), (PITCH, -ct * y - st * x)],
        ),
        follow(
            r.normal,
            &[(SURGE, st), (HEAVE, ct), (PITCH, -st * y + ct * x)],
        ),
        follow(r.lateral, &[(SWAY, 1.0), (ROLL, y), (YAW, -x)]),
        follow(r.tilt, &[(PITCH, 1.0)]),
        follow(r.yaw, &[(ROLL, st), (YAW, ct)]),
    ]
}

/// A decoupled file's hub loads on the rotor body. The file's frame has x = e_a, y = -e_l and
/// z = e_n; its forces act, and its moments are taken, at `point_m` downwind of the hub, s along
/// e_a from the body's centre, where a point moves by (u_a, u_n + s beta, u_l - s gamma): a force
/// F there does F_n s on the tilt and -F_l s on the yaw besides its own direction's DOF.
fn hub_input_loads(r: &RotorBody, h: &HubLoads, out: &mut Supported) {
    let s = h.point_m - r.centre_m;
    let mut load =
        |slot: u32, dof: u32, coef: f64| out.input_loads.push(InputLoad { slot, dof, coef });
    if h.thrust_channel.is_some() {
        load(EXC_THRUST, r.axial, 1.0);
    }
    if h.shear_channels.is_some() {
        load(EXC_SHEAR_Y, r.lateral, -1.0);
        load(EXC_SHEAR_Y, r.yaw, s);
        load(EXC_SHEAR_Z, r.normal, 1.0);
        load(EXC_SHEAR_Z, r.tilt, s);
    }
    if h.moment_channels.is_some() {
        load(EXC_MOMENT_Y, r.tilt, -1.0);
        load(EXC_MOMENT_Z, r.yaw, 1.0);
    }
    let named = [
        (h.thrust_channel.is_some(), "rotor_thrust_n", "N", 0),
        (h.shear_channels.is_some(), "hub_force_y_n", "N", 1),
        (h.shear_channels.is_some(), "hub_force_z_n", "N", 2),
        (h.moment_channels.is_some(), "hub_moment_y_nm", "N m", 3),
        (h.moment_channels.is_some(), "hub_moment_z_nm", "N m", 4),
    ];
    for (given, name, unit, i) in named {
        if given {
            out.channels
                .push((name.into(), unit, ChannelKind::HubLoad, i, 1.0));
        }
    }
}

/// The rotor's mass imbalance: m e Omega^2 at the hub turning with the rotor's angle theta,
/// (cos theta, sin theta) on (e_n, e_l), as a gear's unbalance is. At s = -centre from the
/// body's centre it also does s F_n on the tilt and -s F_l on the yaw: a second unbalance on
/// (tilt, yaw) of m e s turning at -theta, whose sine carries the yaw's sign.
fn rotor_imbalance(b: &mut Builder, r: &RotorBody, mass_eccentricity_kgm: f64) {
    b.unbalance([0, r.normal, r.lateral], None, mass_eccentricity_kgm);
    if r.centre_m != 0.0 {
        let group = b.groups.len() as u32;
        b.groups.push(PhaseGroup {
            dofs: [0, 0],
            rate: [-1.0, 0.0],
            initial_phase_rad: 0.0,
        });
        b.unbalances.push(Unbalance {
            dofs: [0, r.tilt, r.yaw],
            phase_group: group,
            mass_eccentricity_kgm: -mass_eccentricity_kgm * r.centre_m,
        });
    }
}

/// The thrust's spread over the blades on the tilt and yaw, blade 1's azimuth the rotor's
/// angle (as the mass imbalance's), with its hub moments as the decoupled method's channels.
fn blade_thrust(
    b: &mut Builder,
    r: &RotorBody,
    spec: &RotorSupport,
    rotor_radius_m: f64,
    out: &mut Supported,
) {
    let group = b.groups.len() as u32;
    b.groups.push(PhaseGroup {
        dofs: [0, 0],
        rate: [1.0, 0.0],
        initial_phase_rad: 0.0,
    });
    let radius_m = spec.thrust_radius_fraction * rotor_radius_m;
    let sheared = spec.wind_shear_exponent > 0.0;
    out.blade_thrusts.push(BladeThrust {
        on: [r.tilt, r.yaw],
        phase_group: group,
        _pad: 0,
        imbalance: spec.aero_imbalance,
        shear_power: 2.0 * spec.wind_shear_exponent,
        height_ratio: if sheared {
            radius_m
                / spec
                    .hub_height_m
                    .expect("validated: a shear has its hub height")
        } else {
            0.0
        },
        radius_m,
    });
    for (name, i) in [("hub_moment_y_nm", 3), ("hub_moment_z_nm", 4)] {
        out.channels
            .push((name.into(), "N m", ChannelKind::HubLoad, i, 1.0));
    }
}

/// The shaft's bearings as springs from the shaft's point to ground: on a platform the shaft's
/// coordinates follow it (`follows`), so the same springs stretch by the shaft's motion relative
/// to the platform's point under it. Each has its radial force as a channel.
fn shaft_bearings(b: &mut Builder, r: &RotorBody, spec: &RotorSupport, out: &mut Supported) {
    for bearing in &spec.bearings {
        let s = bearing.position_m - r.centre_m;
        let damping = |given: Option<f64>, k: f64| {
            given.unwrap_or(2.0 * bearing.damping_ratio * (k * r.mass_kg).sqrt())
        };
        let kr = bearing.radial_stiffness_npm;
        let cr = damping(bearing.radial_damping_nspm, kr);
        let name = &bearing.name;
        // On a carrier the stretch is the shaft's point's less the carrier's centre's (validation
        // makes sure the carrier translates).
        let (mut normal, mut lateral) = (
            vec![(r.normal, 1.0), (r.tilt, s)],
            vec![(r.lateral, 1.0), (r.yaw, -s)],
        );
        if let Some(stage) = &bearing.carrier {
            let dof = |axis: &str| {
                let name = format!("{stage}_carrier_{axis}");
                b.dof_names
                    .iter()
                    .position(|n| *n == name)
                    .expect("a translating carrier") as u32
            };
            lateral.push((dof("x"), -1.0));
            normal.push((dof("y"), -1.0));
        }
        let n = b.spring(
            format!("{name}_normal"),
            stretch_spring(&normal, kr, cr),
            SpringKind::Support,
        );
        let l = b.spring(
            format!("{name}_lateral"),
            stretch_spring(&lateral, kr, cr),
            SpringKind::Support,
        );
        let ka = bearing.axial_stiffness_npm;
        let a = if ka > 0.0 {
            let ca = damping(bearing.axial_damping_nspm, ka);
            b.spring(
                format!("{name}_axial"),
                stretch_spring(&[(r.axial, 1.0)], ka, ca),
                SpringKind::Support,
            )
        } else {
            GROUND
        };
        out.bearings.push((name.clone(), [n, l, a]));
    }
}

/// A spring on stretch sum_j g_j q_j: the first term is its `a`, the rest its further DOFs.
fn stretch_spring(terms: &[(u32, f64)], k: f64, c: f64) -> Spring {
    let mut s = Spring::between(terms[0].0, GROUND, terms[0].1, 1.0, k, c);
    for (j, &(d, g)) in terms[1..].iter().enumerate() {
        s.c[j] = d;
        s.s_c[j] = -g;
    }
    s
}

/// The rotor's thrust at a steady operating point, from the program's own law in f64.
pub fn steady_thrust(
    p: &LaneProgram,
    rotor_speed_radps: f64,
    wind_mps: f64,
    pitch_rad: f64,
) -> f64 {
    let Some(t) = p.thrusts.first() else {
        return 0.0;
    };
    let taper = laws::cq_feather_taper(&p.header, pitch_rad);
    let (_, thrust) = laws::aero_torque_and_thrust::<f64>(
        &p.header,
        &p.cq_table,
        rotor_speed_radps,
        wind_mps,
        pitch_rad,
        taper,
        &mut (),
        &mut (),
        t.source,
    );
    thrust
}
