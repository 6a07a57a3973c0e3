//! The coupling between the high-speed shaft and the generator (its springs and intermediate
//! bodies) and the torque limiter that slips in series with one of its springs.

use super::builder::Builder;
use crate::error::{Error, Result};
use crate::program::*;
use crate::scenario::{Drivetrain, ShaftSpring};

/// Adds the coupling's bodies, springs and the generator's DOF after `hss`, when the coupling is
/// enabled; returns the generator's DOF (`hss` itself without a coupling).
pub(super) fn coupling(b: &mut Builder, d: &Drivetrain, hss: u32, ratio: f64) -> u32 {
    if d.coupling.enabled {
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
    }
}

/// The torque limiter on the coupling spring its position names.
pub(super) fn torque_limiter(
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
    // Only the coupling's springs: a limiter elsewhere (the main shaft) is not this element.
    let is_coupling = |s: &str| {
        s.strip_prefix("coupling")
            .is_some_and(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()))
    };
    let spring = springs
        .iter()
        .position(|s| s == name && is_coupling(s))
        .ok_or_else(|| {
            let couplings: Vec<&str> = springs
                .iter()
                .filter(|s| is_coupling(s))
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
