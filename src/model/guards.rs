//! The physical bounds a case must stay within (scenario::GuardSection), as guards on the
//! channels the kernels already compute: no quantity is added to the step, one comparison is.

use super::parts::ChannelInfo;
use crate::program::{Guard, LaneProgram};
use crate::scenario::GuardSection;
use std::f64::consts::PI;

/// What a guard bounds, for the case's status.
#[derive(Debug, Clone, PartialEq)]
pub struct GuardInfo {
    /// The bound in words with its value and unit, e.g. "generator speed above 1.5 x rated
    /// (1760.7 rpm)".
    pub bound: String,
}

/// One-sided bounds use this instead of infinity: WGSL has no infinite literal, and it is finite
/// in f32 (3.4e38) and beyond any channel's physical value.
const UNBOUNDED: f64 = 1e30;

/// The guards of a program whose channels are `infos`, meshes named `mesh_names` with their force
/// channels from `first_mesh_channel`, and gear ratio `ratio`.
pub(super) fn guards(
    g: &GuardSection,
    p: &LaneProgram,
    infos: &[ChannelInfo],
    mesh_names: &[String],
    first_mesh_channel: usize,
    ratio: f64,
) -> (Vec<Guard>, Vec<GuardInfo>) {
    let rated_gen_speed = p.controller.pitch_ref_speed_radps;
    let rated_rotor_torque = ratio * p.controller.rated_power_w / rated_gen_speed;
    let rpm = 30.0 / PI;
    let channel = |name: &str| infos.iter().position(|c| c.name == name);
    let mut out = vec![];
    let mut push = |c: Option<usize>, lo: f64, hi: f64, bound: String| {
        if let Some(c) = c {
            out.push((
                Guard {
                    channel: c as u32,
                    _pad: 0,
                    lo,
                    hi,
                },
                GuardInfo { bound },
            ));
        }
    };
    let reverse = g.reverse_rotor_speed_of_rated * rated_gen_speed / ratio * rpm;
    push(
        channel("rotor_speed_rpm"),
        -reverse,
        UNBOUNDED,
        format!(
            "rotor turning backwards, faster than {} x rated ({reverse:.3} rpm)",
            g.reverse_rotor_speed_of_rated
        ),
    );
    let over = g.generator_overspeed_of_rated * rated_gen_speed * rpm;
    push(
        channel("generator_speed_rpm"),
        -UNBOUNDED,
        over,
        format!(
            "generator speed above {} x rated ({over:.1} rpm)",
            g.generator_overspeed_of_rated
        ),
    );
    let aero = g.aero_torque_of_rated * rated_rotor_torque;
    push(
        channel("aero_torque_nm"),
        -aero,
        aero,
        format!(
            "aerodynamic torque beyond {} x rated ({aero:.4e} N m)",
            g.aero_torque_of_rated
        ),
    );
    for (m, mesh) in p.meshes.iter().enumerate() {
        if mesh.half_backlash <= 0.0 {
            continue;
        }
        // Deflection d beyond the free play hb loads the flank with k (|d| - hb).
        let limit = g.mesh_deflection_of_backlash * 2.0 * mesh.half_backlash;
        let force = mesh.stiffness_mean * (limit - mesh.half_backlash);
        push(
            Some(first_mesh_channel + m),
            -force,
            force,
            format!(
                "mesh `{}` deflected beyond {} backlashes ({limit:.3e} m, {force:.4e} N)",
                mesh_names[m], g.mesh_deflection_of_backlash
            ),
        );
    }
    out.into_iter().unzip()
}
