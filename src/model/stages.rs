//! The gear stages in the order the study lists them: each planetary or parallel stage adds its
//! gears' DOFs, its meshes (with phase, backlash, friction and bending translations), its output
//! shaft to the next stage, and what the LDDs and the bearing ratings need of it.

use super::builder::Builder;
use super::mesh_stiffness::{mesh_stiffness, MeshStiffness};
use super::parts::{GearInMesh, MeshGearing};
use crate::error::{Error, Result};
use crate::program::*;
use crate::scenario::gear::{base_radius, transverse_angles};
use crate::scenario::{Drivetrain, ShaftSpring, Stage};
use std::f64::consts::PI;

/// What the chain of stages carries from one stage to the next, and what it collects on the way.
pub(super) struct Chain {
    /// The next stage's input DOF when it is the previous output.
    pub(super) input: Option<u32>,
    /// The DOF the next input connects to through `pending_shaft`: after the last stage, the
    /// high-speed shaft.
    pub(super) upstream: u32,
    pub(super) pending_shaft: Option<(String, ShaftSpring)>,
    /// The kinematic ratio of `upstream` to the rotor.
    pub(super) ratio: f64,
    /// Speed channels beyond rotor and generator: (name, kind, index).
    pub(super) extra_channels: Vec<(String, ChannelKind, u32)>,
    pub(super) gearings: Vec<MeshGearing>,
    /// Parallel stages by name: mesh, pinion and wheel DOFs, pressure and helix angles, pinion
    /// base radius.
    pub(super) parallel: Vec<(String, usize, u32, u32, f64, f64, f64)>,
    /// Bending stages with a housing mass: stage, mass, the two gears' names.
    pub(super) housing_gears: Vec<(String, f64, [String; 2])>,
    /// Every kind of mesh of every stage with its stiffness: which, and how it was found.
    pub(super) mesh_laws: Vec<MeshLaw>,
}

/// One kind of mesh of a stage (a parallel mesh, a planetary stage's sun-planet or ring-planet
/// meshes): its mean stiffness and harmonics, from the study or from the gear geometry.
#[derive(Debug, Clone)]
pub struct MeshLaw {
    /// The stage's name and the mesh kind: `hss`, `stage1 sun-planet`, `stage1 ring-planet`.
    pub name: String,
    pub mean_npm: f64,
    /// (sin, cos) coefficients of harmonics 1, 2, ... of the mesh phase, fractions of the mean.
    pub harmonics: Vec<(f64, f64)>,
    /// The geometry's stiffness where the study gives no mean (ISO 6336-1); its harmonics are
    /// `harmonics` unless the stage gives its own.
    pub from_geometry: Option<MeshStiffness>,
    /// Where the harmonics came from: `geometry`, `stage`, `drivetrain`.
    pub harmonics_source: &'static str,
}

impl MeshLaw {
    /// Amplitude of each harmonic, fraction of the mean.
    pub fn amplitudes(&self) -> Vec<f64> {
        self.harmonics.iter().map(|(s, c)| s.hypot(*c)).collect()
    }

    /// One line for `check` and `modal`: the mean, where it came from, the harmonics.
    pub fn describe(&self) -> String {
        let amplitudes: Vec<String> = self
            .amplitudes()
            .iter()
            .map(|a| format!("{:.2} %", 100.0 * a))
            .collect();
        let harmonics = if amplitudes.is_empty() {
            "none".to_string()
        } else {
            amplitudes.join(", ")
        };
        let source = match &self.from_geometry {
            None => "given".to_string(),
            Some(s) => format!(
                "ISO 6336-1: c' {:.3} and c_gamma_alpha {:.3} N/(mm um) (C_M {}, C_R {}, C_B {:.4}), eps_alpha {:.3}, eps_beta {:.3}, working centre distance {:.2} mm",
                s.single_stiffness,
                s.mean_stiffness_per_width,
                s.factors.correction,
                s.factors.blank,
                s.factors.basic_rack,
                s.geometry.transverse_contact_ratio(),
                s.geometry.overlap_ratio,
                s.geometry.working_centre_distance_m * 1e3,
            ),
        };
        format!(
            "{}: {:.4e} N/m ({source}); harmonics {harmonics} of the mean (from the {})",
            self.name, self.mean_npm, self.harmonics_source
        )
    }

    pub fn to_json(&self) -> serde_json::Value {
        let g = self.from_geometry.as_ref().map(|s| {
            serde_json::json!({
                "single_stiffness_n_per_mm_um": s.single_stiffness,
                "mean_stiffness_per_width_n_per_mm_um": s.mean_stiffness_per_width,
                "correction_factor_c_m": s.factors.correction,
                "blank_factor_c_r": s.factors.blank,
                "basic_rack_factor_c_b": s.factors.basic_rack,
                "transverse_contact_ratio": s.geometry.transverse_contact_ratio(),
                "overlap_ratio": s.geometry.overlap_ratio,
                "working_centre_distance_m": s.geometry.working_centre_distance_m,
                "working_pressure_angle_deg": s.geometry.working_pressure_angle_rad.to_degrees(),
            })
        });
        serde_json::json!({
            "mesh": self.name,
            "mean_stiffness_npm": self.mean_npm,
            "stiffness_source": if g.is_some() { "iso6336_1" } else { "given" },
            "iso6336_1": g,
            "harmonics_sin_cos": self.harmonics.iter().map(|(s, c)| [s, c]).collect::<Vec<_>>(),
            "harmonic_amplitudes": self.amplitudes(),
            "harmonics_source": self.harmonics_source,
        })
    }
}

/// Harmonic amplitudes of sin(h phi) alone, as the study's `stiffness_harmonics` give them.
pub(super) fn sine_profile(a: &[f64]) -> Vec<(f64, f64)> {
    a.iter().map(|&a| (a, 0.0)).collect()
}

/// The laws of a stage's kinds of mesh, in the order of `Stage::meshes`.
fn mesh_laws(stage: &Stage, drivetrain_harmonics: &[f64]) -> Result<Vec<MeshLaw>> {
    let own = stage.own_stiffness_harmonics();
    let kinds: &[&str] = match stage {
        Stage::Planetary { .. } => &[" sun-planet", " ring-planet"],
        Stage::Parallel { .. } => &[""],
    };
    stage
        .meshes()
        .into_iter()
        .enumerate()
        .map(|(i, m)| {
            let name = format!("{}{}", stage.name(), kinds[i]);
            let (mean_npm, from_geometry) = match (m.given_npm, &m.pair) {
                (Some(k), _) => (k, None),
                (None, Some(pair)) => {
                    let g = pair
                        .geometry()
                        .map_err(|e| Error::Model(format!("stage `{}`: {e}", stage.name())))?;
                    let s = mesh_stiffness(pair, g, m.dedendum_coefficient);
                    (s.mean_npm, Some(s))
                }
                (None, None) => {
                    return Err(Error::Model(format!(
                        "stage `{}` gives neither {} nor face_width_m",
                        stage.name(),
                        m.stiffness_key
                    )))
                }
            };
            let (harmonics, harmonics_source) = match (own[i], &from_geometry) {
                (Some(h), _) => (sine_profile(h), "stage"),
                (None, Some(s)) => (s.harmonics.to_vec(), "geometry"),
                (None, None) => (sine_profile(drivetrain_harmonics), "drivetrain"),
            };
            Ok(MeshLaw {
                name,
                mean_npm,
                harmonics,
                from_geometry,
                harmonics_source,
            })
        })
        .collect()
}

/// Adds every stage to `b`, from the rotor through the main shaft to the high-speed shaft.
pub(super) fn stages(b: &mut Builder, d: &Drivetrain, rotor: u32) -> Result<Chain> {
    let mut chain = Chain {
        input: None,
        upstream: rotor,
        pending_shaft: Some(("lss".into(), d.main_shaft.clone())),
        ratio: 1.0,
        extra_channels: vec![],
        gearings: vec![],
        parallel: vec![],
        housing_gears: vec![],
        mesh_laws: vec![],
    };
    let n_stages = d.stages.len();
    for (si, stage) in d.stages.iter().enumerate() {
        let last = si + 1 == n_stages;
        b.transmission_error = stage.transmission_error_m().to_vec();
        let laws = mesh_laws(stage, &d.stiffness_harmonics)?;
        match stage {
            Stage::Planetary { .. } => {
                planetary_stage(b, &mut chain, d, stage, [&laws[0], &laws[1]], si, last)?
            }
            Stage::Parallel { .. } => parallel_stage(b, &mut chain, d, stage, &laws[0], si, last)?,
        }
        chain.mesh_laws.extend(laws);
    }
    Ok(chain)
}

/// A planetary stage: carrier (the input), sun (the output), the planets with their sun and ring
/// meshes, and with bending the gears' translations on their bearings.
fn planetary_stage(
    b: &mut Builder,
    chain: &mut Chain,
    d: &Drivetrain,
    stage: &Stage,
    [sun_law, ring_law]: [&MeshLaw; 2],
    si: usize,
    last: bool,
) -> Result<()> {
    let Stage::Planetary {
        name,
        planets,
        teeth_sun: zs,
        teeth_planet: zp,
        teeth_ring: zr,
        normal_module_m: m,
        pressure_angle_deg: alpha,
        helix_angle_deg: beta,
        centre_distance_m: rc,
        carrier_inertia_kgm2,
        planet_inertia_kgm2,
        planet_mass_kg,
        sun_inertia_kgm2,
        output_shaft,
        face_width_m,
        bending,
        friction,
        ..
    } = stage
    else {
        unreachable!("planetary_stage takes a planetary stage")
    };
    let bt = bending.as_deref();
    // Bending-torsional, the planets' tangential translations carry their mass
    // round with the carrier; torsional, the carrier does.
    let carrier_j = carrier_inertia_kgm2
        + if bt.is_some() {
            0.0
        } else {
            *planets as f64 * planet_mass_kg * rc * rc
        };
    let carrier = match chain.input.take() {
        Some(dof) => {
            b.dofs[dof as usize].inertia += carrier_j;
            dof
        }
        None => b.dof(format!("{name}_carrier"), carrier_j, chain.ratio),
    };
    if let Some((sname, s)) = chain.pending_shaft.take() {
        b.shaft(sname, chain.upstream, carrier, &s);
    }
    let (rbs, rbp, rbr) = (
        base_radius(*m, *zs, *alpha, *beta),
        base_radius(*m, *zp, *alpha, *beta),
        base_radius(*m, *zr, *alpha, *beta),
    );
    let (zs_n, zp_n, zr_n) = (*zs, *zp, *zr);
    let (zs, zp, zr) = (*zs as f64, *zp as f64, *zr as f64);
    let backlash = transverse_backlash(d.backlash_m, *alpha, *beta);
    let sun_ratio = chain.ratio * (1.0 + zr / zs);
    let planet_ratio = chain.ratio * (1.0 - zr / zp);
    let sun = b.dof(format!("{name}_sun"), *sun_inertia_kgm2, sun_ratio);
    let (_, beta_b) = transverse_angles(*alpha, *beta);
    // The sun's translations, x, y (and z where the teeth are helical).
    let sun_xyz: Option<Vec<u32>> = bt.map(|bt| {
        let axes = if beta_b == 0.0 { 2 } else { 3 };
        let mut dofs = vec![];
        let mut springs = [GROUND; 3];
        for (axis, label) in ["x", "y", "z"].iter().enumerate().take(axes) {
            let d = b.dof(format!("{name}_sun_{label}"), bt.sun_mass_kg, 0.0);
            springs[axis] = b.support(
                format!("{name}_sun_bearing_{label}"),
                d,
                GROUND,
                1.0,
                &bt.sun_bearing,
                axis,
            );
            dofs.push(d);
        }
        b.supports.push((sun, springs));
        if bt.sun_eccentricity_m != 0.0 {
            // Its offset mass centre turns at the sun's angle in the carrier's
            // frame.
            b.unbalance(
                [sun, dofs[0], dofs[1]],
                Some((carrier, 0.0)),
                bt.sun_mass_kg * bt.sun_eccentricity_m,
            );
        }
        dofs
    });
    // The carrier's translations, x and y, where it has bearings of its own.
    let carrier_xy: Option<[u32; 2]> = bt.and_then(|bt| {
        let (mass, support) = (bt.carrier_mass_kg?, bt.carrier_bearing.as_ref()?);
        let mut dofs = [GROUND; 2];
        let mut springs = [GROUND; 3];
        for (axis, label) in ["x", "y"].iter().enumerate() {
            dofs[axis] = b.dof(format!("{name}_carrier_{label}"), mass, 0.0);
            springs[axis] = b.support(
                format!("{name}_carrier_bearing_{label}"),
                dofs[axis],
                GROUND,
                0.0,
                support,
                axis,
            );
        }
        b.supports.push((carrier, springs));
        Some(dofs)
    });
    // Operating pressure angles of the two meshes, from the centre distance.
    let alpha_ws = ((rbs + rbp) / rc).acos();
    let alpha_wr = ((rbr - rbp) / rc).acos();
    let group = b.groups.len() as u32;
    b.groups.push(PhaseGroup {
        dofs: [carrier, carrier],
        rate: [zr, 0.0],
        initial_phase_rad: 0.0,
    });
    for p in 0..*planets {
        let planet = b.dof(
            format!("{name}_planet{}", p + 1),
            *planet_inertia_kgm2,
            planet_ratio,
        );
        let psi = 2.0 * PI * p as f64 / *planets as f64;
        // The planet's centre radially and tangentially in the carrier's frame (and
        // axially): its tangential bearing runs to the carrier's pin, which the
        // carrier's rotation carries round at the radius rc.
        let planet_rtz: Option<Vec<u32>> = bt.map(|bt| {
            let axes = if beta_b == 0.0 { 2 } else { 3 };
            let mut dofs = vec![];
            let mut springs = [GROUND; 3];
            for (axis, label) in ["r", "t", "z"].iter().enumerate().take(axes) {
                let (ratio_d, to, s_b) = if axis == 1 {
                    (rc * chain.ratio, carrier, *rc)
                } else {
                    (0.0, GROUND, 0.0)
                };
                let d = b.dof(
                    format!("{name}_planet{}_{label}", p + 1),
                    *planet_mass_kg,
                    ratio_d,
                );
                let spring = b.support(
                    format!("{name}_planet{}_bearing_{label}", p + 1),
                    d,
                    to,
                    s_b,
                    &bt.planet_bearing,
                    axis,
                ) as usize;
                if let (Some(cxy), true) = (carrier_xy, axis < 2) {
                    // The pin moves with the carrier's centre too: the bearing
                    // stretches by the planet's translation less the carrier's
                    // along e_r (radial) or e_t (tangential).
                    let along = if axis == 0 {
                        [psi.cos(), psi.sin()]
                    } else {
                        [-psi.sin(), psi.cos()]
                    };
                    b.springs[spring].c[..2].copy_from_slice(&cxy);
                    b.springs[spring].s_c[..2].copy_from_slice(&along);
                }
                springs[axis] = spring as u32;
                dofs.push(d);
            }
            b.supports.push((planet, springs));
            if bt.planet_eccentricity_m != 0.0 {
                // In the planet's radial and tangential frame, turned by psi from
                // the carrier's x and y.
                b.unbalance(
                    [planet, dofs[0], dofs[1]],
                    Some((carrier, -psi)),
                    planet_mass_kg * bt.planet_eccentricity_m,
                );
            }
            dofs
        });
        let shaft = (
            [planet, carrier],
            [1.0, -1.0],
            format!("{name}_planet{}", p + 1),
        );
        // Signs make the deflection positive on the drive flank in power production.
        b.harmonics = sun_law.harmonics.clone();
        b.mesh(
            format!("{name}_sun_planet{}_mesh", p + 1),
            &[(sun, -rbs), (planet, -rbp), (carrier, rbs + rbp)],
            group,
            zs * psi,
            sun_law.mean_npm,
            backlash,
            shaft.clone(),
        );
        b.harmonics = ring_law.harmonics.clone();
        b.mesh(
            format!("{name}_ring_planet{}_mesh", p + 1),
            &[(planet, rbp), (carrier, rbr - rbp)],
            group,
            -zr * psi,
            ring_law.mean_npm,
            backlash,
            shaft,
        );
        if let (Some(sun_xyz), Some(rtz)) = (&sun_xyz, &planet_rtz) {
            // Lines of action in the carrier's frame at the planet's angle psi:
            // n_s = cos(a_ws) e_t - sin(a_ws) e_r toward the planet from the sun's
            // contact, n_r = cos(a_wr) e_t + sin(a_wr) e_r; each gear's
            // translation enters its mesh with the sign of its rotation term, and
            // the carrier's rotation now reaches the mesh through the planet's
            // tangential translation (its pin).
            let (er, et) = ([psi.cos(), psi.sin()], [-psi.sin(), psi.cos()]);
            let ns = [
                alpha_ws.cos() * et[0] - alpha_ws.sin() * er[0],
                alpha_ws.cos() * et[1] - alpha_ws.sin() * er[1],
            ];
            let mut sun_terms = vec![
                (sun, -rbs),
                (planet, -rbp),
                (rtz[0], -alpha_ws.sin()),
                (rtz[1], alpha_ws.cos()),
                (sun_xyz[0], -ns[0]),
                (sun_xyz[1], -ns[1]),
            ];
            let mut ring_terms = vec![
                (planet, rbp),
                (rtz[0], alpha_wr.sin()),
                (rtz[1], alpha_wr.cos()),
            ];
            if let (Some(&sz), Some(&pz)) = (sun_xyz.get(2), rtz.get(2)) {
                // Axially through the base helix angle; the ring's mesh pushes the
                // planet the other way, so that a planet carries no net axial force.
                sun_terms.push((sz, -beta_b.tan()));
                sun_terms.push((pz, beta_b.tan()));
                ring_terms.push((pz, -beta_b.tan()));
            }
            let n = b.meshes.len();
            b.set_terms(n - 2, &sun_terms);
            b.set_terms(n - 1, &ring_terms);
        }
        if let Some(fr) = friction {
            // In the carrier's frame the sun and the planet turn against each other
            // on the sun mesh, the planet and the ring (at -omega_c) the same way on
            // the ring mesh; with s the contact's place from the pitch point, the
            // arms to it are r_b tan(a_w) +- s, and the sliding speed is
            //   sun mesh:  w_s' (r_bs tan a_ws + s) + w_p' (r_bp tan a_ws - s),
            //   ring mesh: w_p' (r_bp tan a_wr + s) + w_c (r_br tan a_wr + s),
            // w' = w - w_c, zero at the pitch point for rigid rolling.
            let (ts, tr) = (alpha_ws.tan(), alpha_wr.tan());
            let pitch = 2.0 * PI * rbp / zp;
            let n = b.meshes.len();
            b.mesh_friction(
                n - 2,
                &[
                    (sun, rbs * ts, 1.0),
                    (planet, rbp * ts, -1.0),
                    (carrier, -(rbs + rbp) * ts, 0.0),
                ],
                pitch,
                fr,
            );
            b.mesh_friction(
                n - 1,
                &[(planet, rbp * tr, 1.0), (carrier, (rbr - rbp) * tr, 0.0)],
                pitch,
                fr,
            );
        }
        if let Some(width) = face_width_m {
            // The LDDs count the planet's revolutions relative to the carrier; the
            // sun and the ring turn zp/zs and zp/zr times as much relative to it.
            let gear = |n: String, z: u32, revs: f64, rb: f64| GearInMesh {
                name: n,
                teeth: z,
                revolutions_per_ldd_revolution: revs,
                base_radius_m: rb,
            };
            let planet_gear = gear(format!("{name}_planet{}", p + 1), zp_n, 1.0, rbp);
            let sun_gear = gear(format!("{name}_sun"), zs_n, zp / zs, rbs);
            let ring_gear = gear(format!("{name}_ring"), zr_n, zp / zr, rbr);
            let n_mesh = b.meshes.len();
            let sun_mesh = if zp_n <= zs_n {
                [planet_gear.clone(), sun_gear]
            } else {
                [sun_gear, planet_gear.clone()]
            };
            for (k, (gears, internal)) in [(sun_mesh, false), ([planet_gear, ring_gear], true)]
                .into_iter()
                .enumerate()
            {
                let mesh_index = n_mesh - 2 + k;
                chain.gearings.push(MeshGearing {
                    mesh: b.mesh_names[mesh_index].clone(),
                    ldd: 1 + mesh_index,
                    gears,
                    normal_module_m: *m,
                    pressure_angle_deg: *alpha,
                    helix_angle_deg: *beta,
                    face_width_m: *width,
                    internal,
                });
            }
        }
    }
    chain.ratio = sun_ratio;
    chain.upstream = sun;
    match output_shaft {
                    Some(s) if !last => chain.pending_shaft = Some((format!("{name}_shaft"), s.clone())),
                    Some(_) => return Err(Error::Model(format!("drivetrain.stages[{si}].output_shaft: stage `{name}` is the last stage: its output is the high-speed shaft, so it takes no output_shaft (model the flexibility with drivetrain.coupling)"))),
                    None => chain.input = Some(sun),
                }
    Ok(())
}

/// A parallel stage: wheel (the input) and pinion (the output, the high-speed shaft when last)
/// with their mesh, and with bending their translations on their bearings.
fn parallel_stage(
    b: &mut Builder,
    chain: &mut Chain,
    d: &Drivetrain,
    stage: &Stage,
    law: &MeshLaw,
    si: usize,
    last: bool,
) -> Result<()> {
    let Stage::Parallel {
        name,
        teeth_wheel: zw,
        teeth_pinion: zp,
        normal_module_m: m,
        pressure_angle_deg: alpha,
        helix_angle_deg: beta,
        wheel_inertia_kgm2,
        pinion_inertia_kgm2,
        output_shaft,
        face_width_m,
        bending,
        friction,
        ..
    } = stage
    else {
        unreachable!("parallel_stage takes a parallel stage")
    };
    let wheel = match chain.input.take() {
        Some(dof) => {
            b.dofs[dof as usize].inertia += wheel_inertia_kgm2;
            dof
        }
        None => b.dof(format!("{name}_wheel"), *wheel_inertia_kgm2, chain.ratio),
    };
    if let Some((sname, s)) = chain.pending_shaft.take() {
        b.shaft(sname, chain.upstream, wheel, &s);
    }
    let (rbw, rbp) = (
        base_radius(*m, *zw, *alpha, *beta),
        base_radius(*m, *zp, *alpha, *beta),
    );
    let pinion_ratio = chain.ratio * *zw as f64 / *zp as f64;
    let pinion_name = if last {
        "hss".to_string()
    } else {
        format!("{name}_pinion")
    };
    let pinion = b.dof(pinion_name.clone(), *pinion_inertia_kgm2, pinion_ratio);
    let group = b.groups.len() as u32;
    b.groups.push(PhaseGroup {
        dofs: [pinion, pinion],
        rate: [*zp as f64, 0.0],
        initial_phase_rad: 0.0,
    });
    let mesh_name = if last {
        "hss_mesh".to_string()
    } else {
        format!("{name}_mesh")
    };
    let backlash = transverse_backlash(d.backlash_m, *alpha, *beta);
    b.harmonics = law.harmonics.clone();
    b.mesh(
        mesh_name,
        &[(wheel, rbw), (pinion, -rbp)],
        group,
        0.0,
        law.mean_npm,
        backlash,
        ([pinion, pinion], [1.0, 0.0], pinion_name.clone()),
    );
    let mesh_index = b.meshes.len() - 1;
    let across = bending.as_ref().map(|bt| {
        b.translations(
            mesh_index,
            &pinion_name,
            &format!("{name}_wheel"),
            [pinion, wheel],
            bt,
            *alpha,
            *beta,
        )
    });
    if let Some(mass_kg) = bending.as_ref().and_then(|bt| bt.housing_mass_kg) {
        chain.housing_gears.push((
            name.clone(),
            mass_kg,
            [pinion_name.clone(), format!("{name}_wheel")],
        ));
    }
    if let (Some(bt), Some((xy, _))) = (bending, across) {
        for (rot, x, y, m, e) in [
            (
                pinion,
                xy[0],
                xy[1],
                bt.pinion_mass_kg,
                bt.pinion_eccentricity_m,
            ),
            (
                wheel,
                xy[2],
                xy[3],
                bt.wheel_mass_kg,
                bt.wheel_eccentricity_m,
            ),
        ] {
            if e != 0.0 {
                b.unbalance([rot, x, y], None, m * e);
            }
        }
    }
    if let Some(fr) = friction {
        b.friction(
            mesh_index,
            [pinion, wheel],
            [rbp, rbw],
            *zp,
            *alpha,
            *beta,
            fr,
            across,
        );
    }
    chain
        .parallel
        .push((name.clone(), mesh_index, pinion, wheel, *alpha, *beta, rbp));
    if let Some(width) = face_width_m {
        chain.gearings.push(MeshGearing {
            mesh: b.mesh_names[mesh_index].clone(),
            ldd: 1 + mesh_index,
            gears: [
                GearInMesh {
                    name: format!("{name}_pinion"),
                    teeth: *zp,
                    revolutions_per_ldd_revolution: 1.0,
                    base_radius_m: rbp,
                },
                GearInMesh {
                    name: format!("{name}_wheel"),
                    teeth: *zw,
                    revolutions_per_ldd_revolution: *zp as f64 / *zw as f64,
                    base_radius_m: rbw,
                },
            ],
            normal_module_m: *m,
            pressure_angle_deg: *alpha,
            helix_angle_deg: *beta,
            face_width_m: *width,
            internal: false,
        });
    }
    chain.ratio = pinion_ratio;
    chain.upstream = pinion;
    match output_shaft {
                    Some(s) if !last => chain.pending_shaft = Some((format!("{name}_shaft"), s.clone())),
                    Some(_) => return Err(Error::Model(format!("drivetrain.stages[{si}].output_shaft: stage `{name}` is the last stage: its output is the high-speed shaft, so it takes no output_shaft (model the flexibility with drivetrain.coupling)"))),
                    None => chain.input = Some(pinion),
                }
    Ok(())
}

/// Backlash along the transverse line of action from the normal backlash.
fn transverse_backlash(normal_backlash: f64, pressure_angle_deg: f64, helix_angle_deg: f64) -> f64 {
    let (_, beta_b) = transverse_angles(pressure_angle_deg, helix_angle_deg);
    normal_backlash / beta_b.cos()
}
