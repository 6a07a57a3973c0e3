//! Checks of what carries the rotor: `[rotor_support]` and `[platform]`.

// `!(x < y)` is deliberate throughout: it also refuses NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::checker::{is_label, Checker, LABEL_RULE};
use crate::error::Result;
use crate::scenario::schema::{
    FileDrive, HubLoadFrame, HubLoads, Platform, RotorSupport, Study, WindModel,
};

pub(super) fn validate_supports(c: &Checker, s: &Study) -> Result<()> {
    if let Some(r) = &s.rotor_support {
        rotor_support(c, s, r)?;
    }
    if let Some(p) = &s.platform {
        platform(c, p)?;
    }
    if let WindModel::File {
        hub_loads: Some(h), ..
    } = &s.wind.model
    {
        hub_loads(c, s, h)?;
    }
    Ok(())
}

fn hub_loads(c: &Checker, s: &Study, h: &HubLoads) -> Result<()> {
    let Some(r) = &s.rotor_support else {
        return Err(c.fail(
            "wind.model.hub_loads",
            "hub loads need a main shaft to act on",
            "a `[rotor_support]` section with the shaft's bearings",
        ));
    };
    if s.platform.is_some() {
        return Err(c.fail(
            "wind.model.hub_loads",
            "a decoupled study's hub loads on a floating platform are not modelled: the file's \
             loads already carry the platform's motion",
            "hub loads on a fixed base (no `[platform]`)",
        ));
    }
    if h.thrust_channel.is_none() && h.shear_channels.is_none() && h.moment_channels.is_none() {
        return Err(c.fail(
            "wind.model.hub_loads",
            "names no load to read",
            "`thrust_channel`, `shear_channels` or `moment_channels`",
        ));
    }
    if h.thrust_channel.is_some() && r.thrust {
        return Err(c.fail(
            "rotor_support.thrust",
            "the thrust would be counted twice: from the aerodynamics and from the file",
            "`thrust = false` with `wind.model.hub_loads.thrust_channel`",
        ));
    }
    let names = h
        .thrust_channel
        .iter()
        .chain(h.shear_channels.iter().flatten())
        .chain(h.moment_channels.iter().flatten())
        .chain(h.azimuth_channel.iter())
        .chain(h.rotor_speed_channel.iter());
    for name in names {
        if name.trim().is_empty() {
            return Err(c.fail(
                "wind.model.hub_loads",
                "a channel name is empty",
                "the file's channel names, such as `RotThrust` or `LSShftFys`",
            ));
        }
    }
    match (h.frame, &h.azimuth_channel, &h.rotor_speed_channel) {
        (HubLoadFrame::Rotating, None, None) => {
            return Err(c.fail(
                "wind.model.hub_loads.azimuth_channel",
                "rotating loads need the rotor's azimuth to be turned into the shaft's fixed frame",
                "the file's azimuth channel, such as `Azimuth` (deg), or its `rotor_speed_channel` (`RotSpeed`) with `initial_azimuth_deg`",
            ))
        }
        (HubLoadFrame::Rotating, Some(_), Some(_)) => {
            return Err(c.fail(
                "wind.model.hub_loads.rotor_speed_channel",
                "the azimuth is given twice: by its channel and by the speed's integral",
                "`azimuth_channel` or `rotor_speed_channel`, not both",
            ))
        }
        (HubLoadFrame::Nonrotating, a, w) if a.is_some() || w.is_some() => {
            return Err(c.fail(
                if a.is_some() {
                    "wind.model.hub_loads.azimuth_channel"
                } else {
                    "wind.model.hub_loads.rotor_speed_channel"
                },
                "only rotating loads are turned by an azimuth",
                "no `azimuth_channel` or `rotor_speed_channel`, or `frame = \"rotating\"`",
            ))
        }
        _ => {}
    }
    c.range(
        "wind.model.hub_loads.initial_azimuth_deg",
        h.initial_azimuth_deg,
        -360.0,
        360.0,
    )?;
    c.range(
        "wind.model.hub_loads.azimuth_offset_deg",
        h.azimuth_offset_deg,
        -360.0,
        360.0,
    )?;
    if !h.point_m.is_finite() {
        return Err(c.fail(
            "wind.model.hub_loads.point_m",
            format!("must be a number, got {}", h.point_m),
            "the distance downwind of the hub along the shaft, m",
        ));
    }
    Ok(())
}

/// The blades' thrust shares need the rotor's thrust to share, and the shear a hub high enough
/// that no blade's thrust centre reaches the ground.
fn blade_thrust(c: &Checker, s: &Study, r: &RotorSupport) -> Result<()> {
    c.range("rotor_support.aero_imbalance", r.aero_imbalance, 0.0, 1.0)?;
    c.range(
        "rotor_support.wind_shear_exponent",
        r.wind_shear_exponent,
        0.0,
        1.0,
    )?;
    c.range(
        "rotor_support.thrust_radius_fraction",
        r.thrust_radius_fraction,
        0.0,
        1.0,
    )?;
    let (key, what) = if r.aero_imbalance > 0.0 {
        ("rotor_support.aero_imbalance", "an aerodynamic imbalance")
    } else if r.wind_shear_exponent > 0.0 {
        ("rotor_support.wind_shear_exponent", "a wind shear")
    } else {
        return Ok(());
    };
    if !r.thrust || matches!(s.wind.model, WindModel::File { .. }) {
        return Err(c.fail(
            key,
            format!("{what} spreads the rotor's thrust over its blades, and this study has none from its aerodynamics"),
            "`rotor_support.thrust = true` with simulated wind (a decoupled file's hub moments already hold the blades' spread)",
        ));
    }
    if r.wind_shear_exponent > 0.0 {
        let radius = r.thrust_radius_fraction * s.turbine.rotor_radius_m;
        match r.hub_height_m {
            None => {
                return Err(c.fail(
                    "rotor_support.hub_height_m",
                    "a wind shear's power law needs the hub's height",
                    "the hub's height above the ground, m",
                ))
            }
            Some(h) if !(h.is_finite() && h > radius) => {
                return Err(c.fail(
                    "rotor_support.hub_height_m",
                    format!("{h} m: a blade's thrust centre at {radius} m from the hub would reach the ground"),
                    format!("more than {radius} m (`thrust_radius_fraction` times `turbine.rotor_radius_m`)"),
                ))
            }
            Some(_) => {}
        }
    }
    Ok(())
}

fn rotor_support(c: &Checker, s: &Study, r: &RotorSupport) -> Result<()> {
    c.positive("rotor_support.rotor_mass_kg", r.rotor_mass_kg)?;
    if let Some(i) = r.rotor_diametral_inertia_kgm2 {
        c.positive("rotor_support.rotor_diametral_inertia_kgm2", i)?;
    }
    c.non_negative("rotor_support.shaft_mass_kg", r.shaft_mass_kg)?;
    c.non_negative("rotor_support.shaft_length_m", r.shaft_length_m)?;
    if r.shaft_mass_kg > 0.0 && r.shaft_length_m == 0.0 {
        return Err(c.fail(
            "rotor_support.shaft_length_m",
            "a shaft with mass needs a length, to place its centre of mass",
            "the shaft's length from the hub, m (> 0)",
        ));
    }
    c.range("rotor_support.tilt_deg", r.tilt_deg, -30.0, 30.0)?;
    c.non_negative("rotor_support.gravity_mps2", r.gravity_mps2)?;
    c.non_negative("rotor_support.mass_imbalance_kgm", r.mass_imbalance_kgm)?;
    blade_thrust(c, s, r)?;
    if let WindModel::File {
        drive: FileDrive::Torque,
        ..
    } = &s.wind.model
    {
        if r.thrust {
            return Err(c.fail(
                "rotor_support.thrust",
                "the decoupled method reads the rotor's torque from its file, not its thrust",
                "`thrust = false` with `wind.model.drive = \"torque\"`",
            ));
        }
    }
    if r.bearings.len() < 2 {
        return Err(c.fail(
            "rotor_support.bearings",
            format!(
                "{} support(s): the shaft's tilt needs two, at different positions",
                r.bearings.len()
            ),
            "two main bearings, or a main bearing and the gearbox's torque arms",
        ));
    }
    for (i, b) in r.bearings.iter().enumerate() {
        let k = |field: &str| format!("rotor_support.bearings[{i}].{field}");
        if !is_label(&b.name) {
            return Err(c.fail(
                &k("name"),
                format!("`{}` is not a usable name", b.name),
                LABEL_RULE,
            ));
        }
        if r.bearings[..i].iter().any(|o| o.name == b.name) {
            return Err(c.fail(
                &k("name"),
                format!("`{}` is named twice", b.name),
                "a name per support",
            ));
        }
        if !b.position_m.is_finite() {
            return Err(c.fail(
                &k("position_m"),
                format!("must be a number, got {}", b.position_m),
                "the distance downwind of the hub along the shaft, m",
            ));
        }
        c.positive(&k("radial_stiffness_npm"), b.radial_stiffness_npm)?;
        c.non_negative(&k("axial_stiffness_npm"), b.axial_stiffness_npm)?;
        if let Some(d) = b.radial_damping_nspm {
            c.non_negative(&k("radial_damping_nspm"), d)?;
        }
        if let Some(d) = b.axial_damping_nspm {
            c.non_negative(&k("axial_damping_nspm"), d)?;
        }
        c.range(&k("damping_ratio"), b.damping_ratio, 0.0, 1.0)?;
        if let Some(stage) = &b.carrier {
            carrier_support(c, s, &k("carrier"), stage)?;
            if r.bearings[..i]
                .iter()
                .any(|o| o.carrier.as_ref() == Some(stage))
            {
                return Err(c.fail(
                    &k("carrier"),
                    format!("stage `{stage}`'s carrier is a support twice"),
                    "one support per carrier",
                ));
            }
        }
    }
    let first = r.bearings[0].position_m;
    if r.bearings.iter().all(|b| b.position_m == first) {
        return Err(c.fail(
            "rotor_support.bearings[1].position_m",
            format!("every support sits at {first} m: the shaft could tilt freely"),
            "supports at two different positions along the shaft",
        ));
    }
    if r.bearings.iter().all(|b| b.axial_stiffness_npm == 0.0) {
        return Err(c.fail(
            "rotor_support.bearings[0].axial_stiffness_npm",
            "no support takes the thrust: every axial stiffness is 0",
            "an axial stiffness > 0 on the locating main bearing",
        ));
    }
    Ok(())
}

/// A shaft support on a carrier needs the carrier's translations: a bending-torsional planetary
/// stage with the carrier's mass and bearings, on a fixed base (the gearbox's ground is not the
/// platform's).
fn carrier_support(c: &Checker, s: &Study, key: &str, stage: &str) -> Result<()> {
    let found = s.drivetrain.stages.iter().find(|st| st.name() == stage);
    let translates = matches!(
        found,
        Some(crate::scenario::schema::Stage::Planetary { bending: Some(bt), .. })
            if bt.carrier_mass_kg.is_some() && bt.carrier_bearing.is_some()
    );
    if !translates {
        let names: Vec<&str> = s.drivetrain.stages.iter().map(|st| st.name()).collect();
        return Err(c.fail(
            key,
            format!("`{stage}` is not a planetary stage whose carrier translates"),
            format!(
                "a planetary stage with `bending.carrier_mass_kg` and `bending.carrier_bearing` (stages: {})",
                names.join(", ")
            ),
        ));
    }
    if s.platform.is_some() {
        return Err(c.fail(
            key,
            "a carrier's bearings stand on the gearbox's fixed ground, not on the platform",
            "a support to the carrier on a fixed base (no `[platform]`)",
        ));
    }
    Ok(())
}

fn platform(c: &Checker, p: &Platform) -> Result<()> {
    c.positive("platform.mass_kg", p.mass_kg)?;
    for (i, v) in p.inertia_kgm2.iter().enumerate() {
        c.positive(&format!("platform.inertia_kgm2[{i}]"), *v)?;
    }
    for (key, values) in [
        ("platform.added_mass_kg", p.added_mass_kg),
        ("platform.added_inertia_kgm2", p.added_inertia_kgm2),
        (
            "platform.translation_damping_ns_per_m",
            p.translation_damping_ns_per_m,
        ),
        (
            "platform.rotation_damping_nms_per_rad",
            p.rotation_damping_nms_per_rad,
        ),
    ] {
        for (i, v) in values.iter().enumerate() {
            c.non_negative(&format!("{key}[{i}]"), *v)?;
        }
    }
    c.positive("platform.heave_stiffness_npm", p.heave_stiffness_npm)?;
    for (i, v) in p.rotation_stiffness_nm_per_rad.iter().enumerate() {
        c.positive(&format!("platform.rotation_stiffness_nm_per_rad[{i}]"), *v)?;
    }
    let (x, f) = (&p.mooring_displacement_m, &p.mooring_force_n);
    let most = crate::program::MAX_MOORING_POINTS + 1;
    if x.len() < 2 || x.len() > most {
        return Err(c.fail(
            "platform.mooring_displacement_m",
            format!("{} points", x.len()),
            format!("2 to {most} displacements, ascending"),
        ));
    }
    if f.len() != x.len() {
        return Err(c.fail(
            "platform.mooring_force_n",
            format!("{} forces for {} displacements", f.len(), x.len()),
            "one force per displacement",
        ));
    }
    if let Some(i) = (1..x.len()).find(|&i| !(x[i] > x[i - 1]) || !x[i].is_finite()) {
        return Err(c.fail(
            "platform.mooring_displacement_m",
            format!("point {i} ({} m) does not follow {} m", x[i], x[i - 1]),
            "displacements strictly ascending",
        ));
    }
    if let Some(i) = (0..f.len()).find(|&i| !f[i].is_finite()) {
        return Err(c.fail(
            "platform.mooring_force_n",
            format!("point {i} is {}", f[i]),
            "finite forces, N",
        ));
    }
    // The table's slope at rest is the platform's horizontal stiffness in `modal` and the start
    // of the static solution: it must hold the platform.
    let m = crate::program::Mooring::through(0, x, f);
    if !(m.stiffness_at(0.0) > 0.0) {
        return Err(c.fail(
            "platform.mooring_force_n",
            format!("the table's slope at rest is {} N/m", m.stiffness_at(0.0)),
            "forces that rise with displacement through 0 m",
        ));
    }
    for key in ["platform.hub_downwind_m", "platform.hub_height_m"] {
        let v = if key.ends_with("downwind_m") {
            p.hub_downwind_m
        } else {
            p.hub_height_m
        };
        if !v.is_finite() {
            return Err(c.fail(
                key,
                format!("must be a number, got {v}"),
                "metres from the platform's centre of mass",
            ));
        }
    }
    Ok(())
}
