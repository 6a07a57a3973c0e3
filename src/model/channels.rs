//! The channels a study's lanes write: the fixed ones docs/outputs.md lists, the torque limiter's,
//! every spring and mesh by its element name, the high-speed shaft torque, and the rated
//! bearings' loads.

use super::builder::Builder;
use super::loads::{self, RatedBearing};
use super::parts::ChannelInfo;
use crate::error::Result;
use crate::program::*;
use crate::scenario::{Stage, Study};
use std::f64::consts::PI;

const RPM_PER_RADPS: f64 = 30.0 / PI;

/// The channels in kernel and output order, with where the LDDs find their inputs.
pub(super) struct Channels {
    pub(super) channels: Vec<Channel>,
    pub(super) infos: Vec<ChannelInfo>,
    pub(super) first_mesh_channel: usize,
    pub(super) first_bearing_channel: usize,
    /// The loads of bearings on translating gears, for the kernels.
    pub(super) dynamic_bearings: Vec<BearingLoad>,
    pub(super) bearing_loads: Vec<RatedBearing>,
}

/// The channels, in this order: the names docs/outputs.md lists, then every spring and mesh by its
/// element name, then the high-speed shaft torque and the rated bearings' loads.
pub(super) fn channels(
    b: &Builder,
    study: &Study,
    speeds: [u32; 2],
    extra_channels: &[(String, ChannelKind, u32)],
    n_torque_limiters: usize,
    parallel: &[(String, usize, u32, u32, f64, f64, f64)],
    supported: &super::support::Supported,
) -> Result<Channels> {
    let d = &study.drivetrain;
    let [rotor, generator] = speeds;
    // Channels: the names docs/outputs.md lists, then every spring and mesh by its element name.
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
    push!("wind_speed_mps", "m/s", ChannelKind::WindSpeed, 0, 1.0);
    push!(
        "rotor_speed_rpm",
        "rpm",
        ChannelKind::DofSpeed,
        rotor,
        RPM_PER_RADPS
    );
    push!(
        "generator_speed_rpm",
        "rpm",
        ChannelKind::DofSpeed,
        generator,
        RPM_PER_RADPS,
    );
    for (name, kind, idx) in extra_channels {
        push!(name.as_str(), "rpm", *kind, *idx, RPM_PER_RADPS);
    }
    push!("aero_torque_nm", "N m", ChannelKind::AeroTorque, 0, 1.0);
    push!(
        "generator_torque_nm",
        "N m",
        ChannelKind::GeneratorTorque,
        0,
        1.0
    );
    push!(
        "generator_power_w",
        "W",
        ChannelKind::GeneratorPower,
        0,
        1.0
    );
    push!("pitch_angle_rad", "rad", ChannelKind::Pitch, 0, 1.0);
    push!("brake_torque_nm", "N m", ChannelKind::BrakeTorque, 0, 1.0);
    push!("grid_voltage_pu", "1", ChannelKind::GridVoltage, 0, 1.0);
    for i in 0..n_torque_limiters as u32 {
        push!(
            "torque_limiter_slip_angle_rad",
            "rad",
            ChannelKind::SlipAngle,
            i,
            1.0
        );
        push!(
            "torque_limiter_slip_energy_j",
            "J",
            ChannelKind::SlipEnergy,
            i,
            1.0
        );
    }
    for (i, name) in b.spring_names.iter().enumerate() {
        // A bearing support's force on its gear centre is the spring's load, N.
        let (suffix, unit) = if b.spring_kinds[i].is_force() {
            ("force_n", "N")
        } else {
            ("torque_nm", "N m")
        };
        push!(
            &format!("{name}_{suffix}"),
            unit,
            ChannelKind::SpringLoad,
            i as u32,
            1.0,
        );
    }
    for (i, name) in b.mesh_names.iter().enumerate() {
        push!(
            &format!("{name}_force_n"),
            "N",
            ChannelKind::MeshForce,
            i as u32,
            1.0,
        );
    }
    let first_mesh_channel = channels.len() - b.mesh_names.len();
    if let (Some(Stage::Parallel { .. }), Some(&(_, mesh, _, _, _, _, rbp))) =
        (d.stages.last(), parallel.last())
    {
        // The torque the last mesh puts on the pinion: a mesh quantity (the pinion's duty
        // cycle), with the mesh stiffness's harmonics in it.
        push!(
            "hss_pinion_torque_nm",
            "N m",
            ChannelKind::MeshForce,
            mesh as u32,
            rbp
        );
        // The high-speed shaft's own section torque, on the generator side of the pinion: the
        // first coupling element where there is a coupling, else what the generator and its
        // brake hold the rigid shaft with. Its DEL is the shaft's, not the mesh's.
        match b.spring_names.iter().position(|n| n == "coupling1") {
            Some(spring) => push!(
                "hss_torque_nm",
                "N m",
                ChannelKind::SpringLoad,
                spring as u32,
                1.0
            ),
            None => push!(
                "hss_torque_nm",
                "N m",
                ChannelKind::GeneratorShaftTorque,
                0,
                1.0
            ),
        }
    }
    for (name, unit, kind, index, scale) in &supported.channels {
        push!(name.as_str(), *unit, *kind, *index, *scale);
    }
    let mut dynamic_bearings = vec![];
    for (name, [normal, lateral, _]) in &supported.bearings {
        // The shaft bearing's radial force, |(F_n, F_l)|: an equivalent load with X = 1, Y = 0.
        push!(
            &format!("{name}_radial_force_n"),
            "N",
            ChannelKind::BearingLoad,
            dynamic_bearings.len() as u32,
            1.0
        );
        dynamic_bearings.push(BearingLoad {
            springs: [*normal, *lateral, GROUND],
            _pad: 0,
            radial_share: 1.0,
            axial_share: 0.0,
            e: 0.0,
            x: 1.0,
            y: 0.0,
        });
    }
    let bearing_loads = loads::bearing_loads(
        &study.fatigue.bearings,
        parallel,
        &b.supports,
        &supported.bearings,
        (&b.spring_names, &b.springs),
    )?;
    let first_bearing_channel = channels.len();
    for bl in &bearing_loads {
        let name = format!("{}_load_n", bl.name);
        match bl.dynamic {
            // The gear translates: its support forces load the bearing as they come.
            Some(load) => {
                push!(
                    &name,
                    "N",
                    ChannelKind::BearingLoad,
                    dynamic_bearings.len() as u32,
                    1.0
                );
                dynamic_bearings.push(load);
            }
            None => push!(
                &name,
                "N",
                ChannelKind::MeshForce,
                bl.mesh
                    .expect("a bearing without springs is loaded by its mesh")
                    as u32,
                bl.load_per_mesh_force,
            ),
        }
    }
    Ok(Channels {
        channels,
        infos,
        first_mesh_channel,
        first_bearing_channel,
        dynamic_bearings,
        bearing_loads,
    })
}
