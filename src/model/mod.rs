//! Drivetrain topologies assembled into a LaneProgram: rotor, main shaft, planetary and parallel
//! stages with their meshes, output shafts, coupling and generator.
//!
//! `assemble` runs the steps in order, each in its own file: `stages` (the gear stages),
//! `coupling` (coupling, generator DOF, torque limiter), `channels`, `electrical` (generator model
//! and brake); then the kinematic check, the LDDs (`loads`) and the housings. `builder` holds the
//! element store the steps fill.

pub mod assembled;
mod builder;
pub mod campbell;
mod channels;
mod coupling;
mod electrical;
pub mod guards;
mod loads;
pub mod mesh_stiffness;
pub mod modal;
pub mod parts;
mod stages;
mod support;

pub use electrical::dfig_steady_state;
pub use support::steady_thrust;

use crate::error::{Error, Result};
use crate::excitation::aero::AeroSurface;
use crate::excitation::controller::controller_program;
use crate::program::*;
use crate::scenario::Study;
use builder::Builder;
use electrical::electrical;
use stages::sine_profile;
pub use stages::MeshLaw;

pub use assembled::Assembled;
pub use parts::{BearingRating, ChannelInfo, GearInMesh, Housing, LddInfo, MeshGearing};

pub use crate::scenario::gear::{base_radius, transverse_angles};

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
        harmonics: sine_profile(&d.stiffness_harmonics),
        mesh_damping_ratio: d.mesh_damping_ratio,
        spring_kinds: vec![],
        transmission_error: vec![],
        unbalances: vec![],
        ball_bearings: vec![],
        supports: vec![],
    };
    let rotor = b.dof("rotor".into(), study.turbine.rotor_inertia_kgm2, 1.0);
    let stages::Chain {
        upstream: hss,
        ratio,
        mut extra_channels,
        gearings,
        parallel,
        housing_gears,
        mesh_laws,
        ..
    } = stages::stages(&mut b, d, rotor)?;
    extra_channels.push(("hss_speed_rpm".into(), ChannelKind::DofSpeed, hss));
    let generator = coupling::coupling(&mut b, d, hss, ratio);
    let torque_limiters = match &d.torque_limiter {
        None => vec![],
        Some(t) => vec![coupling::torque_limiter(
            t,
            d.coupling.enabled,
            &b.spring_names,
        )?],
    };

    let thrust_source = match aero.model {
        RotorAero::CqTable if !aero.ct.is_empty() => ThrustSource::Table,
        _ => ThrustSource::Momentum,
    };
    let supported = support::supports(&mut b, study, thrust_source);
    let mut cq_table = aero.cq.clone();
    if supported
        .thrusts
        .iter()
        .any(|t| t.source == ThrustSource::Table)
    {
        // The Ct rows follow the Cq rows in the one table both kernels gather from.
        cq_table.extend_from_slice(&aero.ct);
    }

    let ctl = controller_program(&study.controller);
    let dt = study.study.time_step_s;
    let mut orders = [0u32; MAX_RIPPLE_HARMONICS];
    let ripple = crate::excitation::ripple::RippleOrders::of(&study.designs);
    orders[..ripple.study.len()].copy_from_slice(&ripple.study);

    let channels::Channels {
        channels,
        infos,
        first_mesh_channel,
        first_bearing_channel,
        dynamic_bearings,
        bearing_loads,
    } = channels::channels(
        &b,
        study,
        [rotor, generator],
        &extra_channels,
        torque_limiters.len(),
        &parallel,
        &supported,
    )?;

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
        n_ripple: ripple.study.len() as u32,
        controller_every: (study.controller.sample_period_s / dt).round() as u32,
        ripple_orders: orders,
        generator_demand: GeneratorDemand::Controller,
        connect_on_speed: u32::from(study.matrix.faults.iter().any(|f| {
            matches!(
                study.faults.get(f),
                Some(crate::scenario::Fault::StartUp {
                    connect_speed_rpm: Some(_),
                    ..
                })
            )
        })),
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
        cq_table,
        electrical: electrical(study, &ctl),
        unbalances: std::mem::take(&mut b.unbalances),
        bearing_loads: dynamic_bearings,
        ball_bearings: std::mem::take(&mut b.ball_bearings),
        torque_limiters,
        guards: vec![],
        body_forces: supported.body_forces,
        thrusts: supported.thrusts,
        gyroscopics: supported.gyroscopics,
        moorings: supported.moorings,
        follows: supported.follows,
        input_loads: supported.input_loads,
        blade_thrusts: supported.blade_thrusts,
        torque_reactions: supported.torque_reactions,
    };
    check_kinematics(&program, &b.dof_names, &b.spring_names, &b.mesh_names)?;
    let (guard_program, guard_infos) = guards::guards(
        &study.guards,
        &program,
        &infos,
        &b.mesh_names,
        first_mesh_channel,
        ratio,
    );
    program.guards = guard_program;

    // LDD bins span multiples of each component's load at rated generator torque.
    let rated_gen = program.controller.rated_power_w / program.controller.pitch_ref_speed_radps;
    // The main bearings' bins span their load under the largest steady thrust of the study's
    // wind speeds as well as the rotor's weight.
    let thrust = if program.thrusts.is_empty() {
        0.0
    } else {
        study
            .matrix
            .wind_speeds()
            .iter()
            .filter_map(|&v| {
                let op = crate::excitation::controller::operating_point_of(&program, ratio, v);
                op.ok()
                    .map(|op| steady_thrust(&program, op.rotor_speed_radps, v, op.pitch_rad))
            })
            .fold(0.0, f64::max)
    };
    let psi = modal::static_deflection_with_thrust(&program, ratio * rated_gen, rated_gen, thrust);
    let names = loads::Names {
        dofs: &b.dof_names,
        springs: &b.spring_names,
        spring_kinds: &b.spring_kinds,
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
        guards: guard_infos,
        dof_names: b.dof_names,
        spring_names: b.spring_names,
        mesh_names: b.mesh_names,
        channels: infos,
        ldds: ldd_infos,
        gear_ratio: ratio,
        gearings,
        bearings,
        ripple,
        mesh_laws,
    })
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
