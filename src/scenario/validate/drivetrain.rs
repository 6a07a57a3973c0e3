//! The machine's checks: main shaft, gear stages (geometry, friction, bending and bearings),
//! coupling, generator, brake and torque limiter, for the study and each variant.

// `!(x < y)` is deliberate throughout: it also refuses NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::checker::Checker;
use super::fatigue::validate_fatigue;
use crate::error::Result;
use crate::program::MAX_STIFFNESS_HARMONICS;
use crate::scenario::schema::{Aero, BearingSupport, MeshFriction, ShaftSpring, Stage, Study};

pub(super) fn validate_machine(c: &Checker, s: &Study) -> Result<()> {
    validate_fatigue(c, s)?;
    super::support::validate_supports(c, s)?;
    let t = &s.turbine;
    c.positive("turbine.rotor_radius_m", t.rotor_radius_m)?;
    c.positive("turbine.air_density_kgpm3", t.air_density_kgpm3)?;
    c.positive("turbine.rotor_inertia_kgm2", t.rotor_inertia_kgm2)?;
    if let Aero::Heier { tsr_scale } = t.aero {
        c.positive("turbine.aero.tsr_scale", tsr_scale)?;
    }
    let d = &s.drivetrain;
    shaft_spring(c, "drivetrain.main_shaft", &d.main_shaft)?;
    c.range(
        "drivetrain.mesh_damping_ratio",
        d.mesh_damping_ratio,
        0.0,
        1.0,
    )?;
    c.non_negative("drivetrain.backlash_m", d.backlash_m)?;
    stiffness_harmonics(c, "drivetrain.stiffness_harmonics", &d.stiffness_harmonics)?;
    if d.stages.is_empty() {
        return Err(c.fail(
            "drivetrain.stages",
            "no gear stage",
            "at least one [[drivetrain.stages]]",
        ));
    }
    for (i, stage) in d.stages.iter().enumerate() {
        let k = |f: &str| format!("drivetrain.stages[{i}].{f}");
        // Stages are addressed by name in --set, variants and channel names.
        if d.stages[..i].iter().any(|o| o.name() == stage.name()) {
            return Err(c.fail(
                &k("name"),
                format!("a second stage named `{}`", stage.name()),
                "a name no other stage has",
            ));
        }
        let [sun, ring] = stage.stiffness_harmonics(&d.stiffness_harmonics);
        stiffness_harmonics(c, &k("stiffness_harmonics"), sun)?;
        stiffness_harmonics(c, &k("ring_planet_stiffness_harmonics"), ring)?;
        let ste = stage.transmission_error_m();
        if ste.len() > MAX_STIFFNESS_HARMONICS
            || ste.iter().any(|e| !e.is_finite() || e.abs() > 1e-3)
        {
            return Err(c.fail(
                &k("transmission_error_m"),
                format!("{ste:?} is not a usable transmission error"),
                format!("up to {MAX_STIFFNESS_HARMONICS} amplitudes in m, one per mesh-frequency harmonic, each within +-1 mm"),
            ));
        }
        let face_width = match stage {
            Stage::Planetary { face_width_m, .. } | Stage::Parallel { face_width_m, .. } => {
                *face_width_m
            }
        };
        if let Some(b) = face_width {
            c.positive(&k("face_width_m"), b)?;
        }
        mesh_stiffness_inputs(c, &k, stage)?;
        match stage {
            Stage::Planetary {
                planets,
                teeth_sun,
                teeth_planet,
                teeth_ring,
                normal_module_m,
                pressure_angle_deg,
                helix_angle_deg,
                centre_distance_m,
                carrier_inertia_kgm2,
                planet_inertia_kgm2,
                planet_mass_kg,
                sun_inertia_kgm2,
                output_shaft,
                bending,
                friction,
                ..
            } => {
                if let Some(fr) = friction {
                    mesh_friction(c, &k, fr)?;
                    if bending.is_some() && *helix_angle_deg != 0.0 {
                        return Err(c.fail(
                            &k("friction"),
                            "tooth friction on a helical bending-torsional planetary stage",
                            "friction on a spur or torsional planetary stage: a helical sun mesh that translates already takes all 8 mesh DOFs, and its friction would need the carrier's too",
                        ));
                    }
                }
                if *planets == 0 || *planets > 12 {
                    return Err(c.fail(
                        &k("planets"),
                        format!("{planets} planets"),
                        "1 to 12 planets",
                    ));
                }
                for (f, z) in [
                    ("teeth_sun", teeth_sun),
                    ("teeth_planet", teeth_planet),
                    ("teeth_ring", teeth_ring),
                ] {
                    if *z < 5 {
                        return Err(c.fail(&k(f), format!("{z} teeth"), "at least 5 teeth"));
                    }
                }
                if teeth_ring <= teeth_sun {
                    return Err(c.fail(
                        &k("teeth_ring"),
                        "the ring must have more teeth than the sun",
                        "teeth_ring > teeth_sun",
                    ));
                }
                gear_geometry(
                    c,
                    &k,
                    *normal_module_m,
                    *pressure_angle_deg,
                    *helix_angle_deg,
                )?;
                c.non_negative(&k("centre_distance_m"), *centre_distance_m)?;
                c.positive(&k("carrier_inertia_kgm2"), *carrier_inertia_kgm2)?;
                c.positive(&k("planet_inertia_kgm2"), *planet_inertia_kgm2)?;
                c.non_negative(&k("planet_mass_kg"), *planet_mass_kg)?;
                c.positive(&k("sun_inertia_kgm2"), *sun_inertia_kgm2)?;
                if let Some(sh) = output_shaft {
                    shaft_spring(c, &k("output_shaft"), sh)?;
                }
                if let Some(bt) = bending {
                    c.positive(&k("bending.sun_mass_kg"), bt.sun_mass_kg)?;
                    c.range(
                        &k("bending.sun_eccentricity_m"),
                        bt.sun_eccentricity_m,
                        0.0,
                        0.01,
                    )?;
                    c.range(
                        &k("bending.planet_eccentricity_m"),
                        bt.planet_eccentricity_m,
                        0.0,
                        0.01,
                    )?;
                    c.positive(&k("planet_mass_kg"), *planet_mass_kg)?;
                    bearing_support(c, &k("bending.sun_bearing"), &bt.sun_bearing)?;
                    bearing_support(c, &k("bending.planet_bearing"), &bt.planet_bearing)?;
                    let [sx, sy, _] = bt.sun_bearing.stiffness_npm;
                    let [dx, dy, _] = bt.sun_bearing.damping_nspm;
                    if sx != sy || dx != dy {
                        return Err(c.fail(
                            &k("bending.sun_bearing"),
                            format!("x and y differ ({sx} and {sy} N/m, {dx} and {dy} N s/m)"),
                            "equal x and y stiffness and damping: the sun translates in the carrier's turning frame, where only an isotropic support stays constant",
                        ));
                    }
                    match (bt.carrier_mass_kg, &bt.carrier_bearing) {
                        (Some(m), Some(b)) => {
                            c.positive(&k("bending.carrier_mass_kg"), m)?;
                            bearing_support(c, &k("bending.carrier_bearing"), b)?;
                            let ([sx, sy, _], [dx, dy, _]) = (b.stiffness_npm, b.damping_nspm);
                            if sx != sy || dx != dy {
                                return Err(c.fail(
                                    &k("bending.carrier_bearing"),
                                    format!("x and y differ ({sx} and {sy} N/m, {dx} and {dy} N s/m)"),
                                    "equal x and y stiffness and damping: the carrier translates in its own turning frame",
                                ));
                            }
                        }
                        (None, None) => {}
                        _ => {
                            return Err(c.fail(
                                &k("bending.carrier_mass_kg"),
                                "only one of carrier_mass_kg and carrier_bearing is given",
                                "both (the carrier translates on its bearings) or neither (its translation is rigid)",
                            ))
                        }
                    }
                    let carrier = bt.carrier_bearing.iter().map(|b| ("carrier_bearing", b));
                    for (key, b) in [
                        ("sun_bearing", &bt.sun_bearing),
                        ("planet_bearing", &bt.planet_bearing),
                    ]
                    .into_iter()
                    .chain(carrier)
                    {
                        if b.ball.is_some() {
                            return Err(c.fail(
                                &k(&format!("bending.{key}.ball")),
                                "a ball bearing in a planetary stage",
                                "linear supports in planetary stages (ball bearings are for parallel stages)",
                            ));
                        }
                    }
                }
                if bending.is_some() || friction.is_some() {
                    // The operating pressure angles come from the centre distance.
                    let rb = |z: u32| {
                        crate::scenario::gear::base_radius(
                            *normal_module_m,
                            z,
                            *pressure_angle_deg,
                            *helix_angle_deg,
                        )
                    };
                    let (rbs, rbp, rbr) = (rb(*teeth_sun), rb(*teeth_planet), rb(*teeth_ring));
                    for (what, sum) in [
                        ("sun and planet", rbs + rbp),
                        ("ring less planet", rbr - rbp),
                    ] {
                        if !(sum < *centre_distance_m) {
                            return Err(c.fail(
                                    &k("centre_distance_m"),
                                    format!("{centre_distance_m} m is not more than the base radii of {what} ({sum:.4} m)"),
                                    "a centre distance beyond the base radii, so that the mesh has an operating pressure angle",
                                ));
                        }
                    }
                }
            }
            Stage::Parallel {
                teeth_wheel,
                teeth_pinion,
                normal_module_m,
                pressure_angle_deg,
                helix_angle_deg,
                wheel_inertia_kgm2,
                pinion_inertia_kgm2,
                output_shaft,
                bending,
                friction,
                ..
            } => {
                if let Some(fr) = friction {
                    mesh_friction(c, &k, fr)?;
                }
                if let Some(bt) = bending {
                    c.positive(&k("bending.pinion_mass_kg"), bt.pinion_mass_kg)?;
                    c.positive(&k("bending.wheel_mass_kg"), bt.wheel_mass_kg)?;
                    c.range(
                        &k("bending.pinion_eccentricity_m"),
                        bt.pinion_eccentricity_m,
                        0.0,
                        0.01,
                    )?;
                    c.range(
                        &k("bending.wheel_eccentricity_m"),
                        bt.wheel_eccentricity_m,
                        0.0,
                        0.01,
                    )?;
                    if let Some(m) = bt.housing_mass_kg {
                        c.positive(&k("bending.housing_mass_kg"), m)?;
                    }
                    if !bt.centre_line_angle_deg.is_finite() {
                        return Err(c.fail(
                            &k("bending.centre_line_angle_deg"),
                            "the angle is not a number",
                            "degrees from the x axis",
                        ));
                    }
                    for (gear, b) in [("pinion", &bt.pinion_bearing), ("wheel", &bt.wheel_bearing)]
                    {
                        bearing_support(c, &k(&format!("bending.{gear}_bearing")), b)?;
                    }
                }
                for (f, z) in [("teeth_wheel", teeth_wheel), ("teeth_pinion", teeth_pinion)] {
                    if *z < 5 {
                        return Err(c.fail(&k(f), format!("{z} teeth"), "at least 5 teeth"));
                    }
                }
                gear_geometry(
                    c,
                    &k,
                    *normal_module_m,
                    *pressure_angle_deg,
                    *helix_angle_deg,
                )?;
                c.positive(&k("wheel_inertia_kgm2"), *wheel_inertia_kgm2)?;
                c.positive(&k("pinion_inertia_kgm2"), *pinion_inertia_kgm2)?;
                if let Some(sh) = output_shaft {
                    shaft_spring(c, &k("output_shaft"), sh)?;
                }
            }
        }
    }
    let cp = &d.coupling;
    if cp.enabled {
        if cp.stiffness_nm_per_rad.is_empty()
            || cp.stiffness_nm_per_rad.len() != cp.body_inertia_kgm2.len() + 1
        {
            return Err(c.fail(
                "drivetrain.coupling.body_inertia_kgm2",
                format!(
                    "{} springs need {} bodies between them, got {}",
                    cp.stiffness_nm_per_rad.len(),
                    cp.stiffness_nm_per_rad.len().saturating_sub(1),
                    cp.body_inertia_kgm2.len()
                ),
                "one body fewer than springs, at least one spring",
            ));
        }
        for v in &cp.stiffness_nm_per_rad {
            c.positive("drivetrain.coupling.stiffness_nm_per_rad", *v)?;
        }
        for v in &cp.body_inertia_kgm2 {
            c.positive("drivetrain.coupling.body_inertia_kgm2", *v)?;
        }
        c.range(
            "drivetrain.coupling.damping_ratio",
            cp.damping_ratio,
            0.0,
            1.0,
        )?;
    }
    c.positive(
        "drivetrain.generator.inertia_kgm2",
        d.generator.inertia_kgm2,
    )?;
    if d.generator.pole_pairs == 0 {
        return Err(c.fail(
            "drivetrain.generator.pole_pairs",
            "0 pole pairs",
            "at least 1",
        ));
    }
    Ok(())
}

fn mesh_friction(c: &Checker, k: &dyn Fn(&str) -> String, fr: &MeshFriction) -> Result<()> {
    c.range(&k("friction.coefficient"), fr.coefficient, 0.0, 1.0)?;
    c.positive(&k("friction.smoothing_speed_mps"), fr.smoothing_speed_mps)
}

/// A bearing support [x, y, z]: positive stiffness, non-negative damping, and the ball
/// bearing's geometry where it has one.
fn bearing_support(c: &Checker, key: &str, b: &BearingSupport) -> Result<()> {
    for (axis, label) in ["x", "y", "z (axial)"].iter().enumerate() {
        let (kv, cv) = (b.stiffness_npm[axis], b.damping_nspm[axis]);
        if !(kv.is_finite() && kv > 0.0) {
            return Err(c.fail(
                &format!("{key}.stiffness_npm"),
                format!("the {label} stiffness must be a positive number, got {kv}"),
                "[x, y, z] in N/m, each > 0",
            ));
        }
        if !(cv.is_finite() && cv >= 0.0) {
            return Err(c.fail(
                &format!("{key}.damping_nspm"),
                format!("the {label} damping must not be negative, got {cv}"),
                "[x, y, z] in N s/m, each >= 0",
            ));
        }
    }
    if let Some(ball) = &b.ball {
        let kb = |f: &str| format!("{key}.ball.{f}");
        if !(3..=64).contains(&ball.balls) {
            return Err(c.fail(
                &kb("balls"),
                format!("{} balls", ball.balls),
                "3 to 64 balls",
            ));
        }
        c.positive(&kb("contact_stiffness_npm15"), ball.contact_stiffness_npm15)?;
        c.range(
            &kb("radial_clearance_m"),
            ball.radial_clearance_m,
            0.0,
            1e-3,
        )?;
        c.positive(&kb("ball_diameter_m"), ball.ball_diameter_m)?;
        c.positive(&kb("pitch_diameter_m"), ball.pitch_diameter_m)?;
        if ball.ball_diameter_m >= ball.pitch_diameter_m {
            return Err(c.fail(
                &kb("ball_diameter_m"),
                format!(
                    "balls of {} m on a pitch circle of {} m",
                    ball.ball_diameter_m, ball.pitch_diameter_m
                ),
                "a ball diameter smaller than the pitch diameter",
            ));
        }
        c.range(&kb("contact_angle_deg"), ball.contact_angle_deg, 0.0, 45.0)?;
    }
    Ok(())
}

/// Module and angles of a gear stage.
fn gear_geometry(
    c: &Checker,
    k: &dyn Fn(&str) -> String,
    module: f64,
    pressure_angle: f64,
    helix_angle: f64,
) -> Result<()> {
    // From a watch gear to the largest wind-turbine planetary stages, in metres.
    c.range(&k("normal_module_m"), module, 1e-4, 0.2)?;
    c.range(&k("pressure_angle_deg"), pressure_angle, 10.0, 35.0)?;
    c.range(&k("helix_angle_deg"), helix_angle, 0.0, 45.0)
}

fn shaft_spring(c: &Checker, base: &str, sh: &ShaftSpring) -> Result<()> {
    c.positive(
        &format!("{base}.stiffness_nm_per_rad"),
        sh.stiffness_nm_per_rad,
    )?;
    shaft_damping(c, base, sh)
}

fn shaft_damping(c: &Checker, base: &str, sh: &ShaftSpring) -> Result<()> {
    match (sh.damping_nms_per_rad, sh.damping_ratio) {
        (Some(_), Some(_)) => Err(c.fail(
            &format!("{base}.damping_ratio"),
            "both damping_nms_per_rad and damping_ratio are given",
            "one of the two",
        )),
        (Some(v), None) => c.non_negative(&format!("{base}.damping_nms_per_rad"), v),
        (None, Some(v)) => c.range(&format!("{base}.damping_ratio"), v, 0.0, 1.0),
        (None, None) => Ok(()),
    }
}

/// Each mesh's stiffness: given and positive, or derivable from a gear geometry that meshes and
/// lies where ISO 6336-1's mean stiffness holds.
fn mesh_stiffness_inputs(c: &Checker, k: &dyn Fn(&str) -> String, stage: &Stage) -> Result<()> {
    let (addendum, dedendum, shifts) = match stage {
        Stage::Planetary {
            addendum_coefficient,
            dedendum_coefficient,
            ..
        } => (*addendum_coefficient, *dedendum_coefficient, vec![]),
        Stage::Parallel {
            addendum_coefficient,
            dedendum_coefficient,
            profile_shift_pinion,
            profile_shift_wheel,
            ..
        } => (
            *addendum_coefficient,
            *dedendum_coefficient,
            vec![
                ("profile_shift_pinion", *profile_shift_pinion),
                ("profile_shift_wheel", *profile_shift_wheel),
            ],
        ),
    };
    c.range(&k("addendum_coefficient"), addendum, 0.5, 1.5)?;
    // ISO 6336-1's basic rack factor is written for dedenda about 1.2 to 1.4 m_n.
    c.range(&k("dedendum_coefficient"), dedendum, 1.0, 1.6)?;
    for (key, x) in shifts {
        c.range(&k(key), x, -1.0, 1.5)?;
    }
    for m in stage.meshes() {
        let key = k(m.stiffness_key);
        match (m.given_npm, &m.pair) {
            (Some(v), _) => c.positive(&key, v)?,
            (None, None) => {
                return Err(c.fail(
                    &key,
                    "is absent and the stage gives no face_width_m to derive it from",
                    "a mean mesh stiffness in N/m, or the stage's face_width_m so that it follows from the gear geometry (ISO 6336-1)",
                ))
            }
            (None, Some(pair)) => {
                let g = pair.geometry().map_err(|e| {
                    c.fail(
                        &key,
                        format!("is absent, and the gear geometry it would follow from does not mesh: {e}"),
                        "a geometry whose teeth mesh (tooth counts, module, profile shifts, addendum, centre distance), or the stiffness given",
                    )
                })?;
                let eps = g.transverse_contact_ratio();
                if eps < 1.2 {
                    return Err(c.fail(
                        &key,
                        format!("is absent, and the gear geometry gives a transverse contact ratio of {eps:.3}"),
                        "a geometry with eps_alpha >= 1.2, where ISO 6336-1's mean stiffness c' (0.75 eps_alpha + 0.25) holds, or the stiffness given",
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Mesh-stiffness harmonics as fractions of the mean: at most MAX_STIFFNESS_HARMONICS, and
/// together below 1 so that the stiffness stays positive.
fn stiffness_harmonics(c: &Checker, key: &str, h: &[f64]) -> Result<()> {
    if h.len() > MAX_STIFFNESS_HARMONICS {
        return Err(c.fail(
            key,
            format!("{} harmonics", h.len()),
            format!("at most {MAX_STIFFNESS_HARMONICS} (orders 1 to {MAX_STIFFNESS_HARMONICS})"),
        ));
    }
    if !(h.iter().map(|a| a.abs()).sum::<f64>() < 1.0) {
        return Err(c.fail(
            key,
            "the harmonics can make the mesh stiffness negative",
            "fractions of the mean stiffness summing to less than 1",
        ));
    }
    Ok(())
}
