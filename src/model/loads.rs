//! The loads the fatigue ratings count: each bearing's share of its gear's mesh force, and the
//! load-duration distributions (which channel, over which shaft's revolutions, in which bins).

use super::modal;
use super::parts::{BearingRating, ChannelInfo, LddInfo};
use crate::error::{Error, Result};
use crate::program::{BearingLoad, LaneProgram, Ldd};
use crate::scenario::gear::transverse_angles;

/// The element names the assembly gave, and each mesh's shaft (speed DOFs, coefficients, name).
pub(super) struct Names<'a> {
    pub dofs: &'a [String],
    pub springs: &'a [String],
    /// A spring is a bearing support (a force, N) rather than a shaft (a torque, N m).
    pub spring_kinds: &'a [super::builder::SpringKind],
    pub meshes: &'a [String],
    pub mesh_shafts: &'a [([u32; 2], [f64; 2], String)],
}

/// The LDDs of an assembled program and the bearings' ratings that read them: the main shaft,
/// every mesh, every bearing (their places are what the ratings know: a mesh's is 1 + its
/// index), then the torque of every torsional shaft element and of the HSS. `first` holds the
/// rotor DOF, the first mesh-force channel and the first bearing-load channel.
pub(super) fn ldd_layout(
    b: &Names,
    program: &LaneProgram,
    infos: &[ChannelInfo],
    psi: &[f64],
    ldd: &crate::scenario::LddSection,
    bearing_loads: &[RatedBearing],
    first: [usize; 3],
) -> (Vec<Ldd>, Vec<LddInfo>, Vec<BearingRating>) {
    let [rotor, first_mesh_channel, first_bearing_channel] = first;
    let rotor = rotor as u32;
    let [r0, r1] = ldd.range_of_rated;
    let bins = ldd.bins;
    let mut ldds: Vec<Ldd> = vec![];
    let mut ldd_infos: Vec<LddInfo> = vec![];
    let span = |rated: f64| if rated.abs() > 1e-9 { rated.abs() } else { 1.0 };
    // One LDD: `bins` bins over [r0, r1] times the load at rated, counted over the revolutions
    // of `speed` (DOFs and their coefficients).
    let mut push_ldd = |channel: usize,
                        speed: ([u32; 2], [f64; 2]),
                        rated: f64,
                        component: &str,
                        quantity: &str,
                        unit: &str,
                        shaft: &str| {
        ldds.push(Ldd {
            channel: channel as u32,
            n_bins: bins,
            speed_dofs: speed.0,
            speed_coef: speed.1,
            lo: r0 * span(rated),
            width: (r1 - r0) * span(rated) / bins as f64,
        });
        ldd_infos.push(LddInfo {
            component: component.into(),
            quantity: quantity.into(),
            unit: unit.into(),
            shaft: shaft.into(),
        });
    };
    let lss_channel = infos
        .iter()
        .position(|c| c.name == "lss_torque_nm")
        .expect("the main shaft is spring 0");
    push_ldd(
        lss_channel,
        ([rotor, rotor], [1.0, 0.0]),
        modal::spring_load(&program.springs[0], psi),
        "lss",
        "torque",
        "N m",
        "rotor",
    );
    for (i, mesh) in program.meshes.iter().enumerate() {
        let (sd, sc, shaft) = &b.mesh_shafts[i];
        push_ldd(
            first_mesh_channel + i,
            (*sd, *sc),
            modal::mesh_force_static(mesh, psi),
            &b.meshes[i],
            "force",
            "N",
            shaft,
        );
    }
    let mut bearings = vec![];
    for (i, bl) in bearing_loads.iter().enumerate() {
        bearings.push(BearingRating {
            name: bl.name.clone(),
            channel: first_bearing_channel + i,
            ldd: 1 + program.meshes.len() + i,
            dynamic_rating_n: bl.dynamic_rating_n,
            life_exponent: bl.life_exponent,
            load_per_mesh_force: bl.load_per_mesh_force,
        });
        let at_rest = match (bl.mesh, &bl.dynamic) {
            (Some(mesh), _) => {
                bl.load_per_mesh_force * modal::mesh_force_static(&program.meshes[mesh], psi)
            }
            // A main-shaft bearing: its springs' static loads under the rotor's weight and the
            // thrust the static deflection carries.
            (None, Some(load)) => {
                let [fx, fy, fz] = load.springs.map(|s| {
                    if s == crate::program::GROUND {
                        0.0
                    } else {
                        modal::spring_load(&program.springs[s as usize], psi)
                    }
                });
                crate::program::laws::bearing_equivalent_load(load, fx, fy, fz)
            }
            (None, None) => unreachable!("a bearing without a mesh has its own springs"),
        };
        push_ldd(
            first_bearing_channel + i,
            bl.speed,
            at_rest,
            &bl.name,
            "force",
            "N",
            &b.dofs[bl.shaft_dof as usize],
        );
    }
    // After the mesh and bearing LDDs, whose places the ratings know (the gears: 1 + mesh
    // index): torque LDDs over revolutions of every torsional shaft element after the main
    // shaft (the stage output shafts, the coupling's elements), the load gear-rating tools and
    // `drivelanes rate gear` take; a shaft turns with its input end.
    for (i, spring) in program.springs.iter().enumerate().skip(1) {
        if b.spring_kinds[i] != super::builder::SpringKind::Shaft {
            continue;
        }
        let channel = infos
            .iter()
            .position(|c| c.name == format!("{}_torque_nm", b.springs[i]))
            .expect("every torsional spring has its torque channel");
        push_ldd(
            channel,
            ([spring.a, spring.a], [1.0, 0.0]),
            modal::spring_load(spring, psi),
            &b.springs[i],
            "torque",
            "N m",
            &b.dofs[spring.a as usize],
        );
    }
    // The high-speed shaft's torque as the mesh puts it on the pinion, over the pinion's
    // revolutions: the HSS pinion's own duty cycle in N m.
    if let Some(channel) = infos.iter().position(|c| c.name == "hss_pinion_torque_nm") {
        let ch = &program.channels[channel];
        let mesh = ch.index as usize;
        let (sd, sc, shaft) = &b.mesh_shafts[mesh];
        push_ldd(
            channel,
            (*sd, *sc),
            ch.scale * modal::mesh_force_static(&program.meshes[mesh], psi),
            "hss",
            "torque",
            "N m",
            shaft,
        );
    }
    (ldds, ldd_infos, bearings)
}

pub(super) struct RatedBearing {
    pub(super) name: String,
    /// The mesh whose force loads it; None for a main-shaft bearing, loaded by its own springs.
    pub(super) mesh: Option<usize>,
    pub(super) shaft_dof: u32,
    /// The speed its LDD counts revolutions of: sum of coef x omega over the two DOFs (a planet
    /// relative to its carrier).
    pub(super) speed: ([u32; 2], [f64; 2]),
    pub(super) load_per_mesh_force: f64,
    pub(super) dynamic_rating_n: f64,
    pub(super) life_exponent: f64,
    /// Where the gear translates on its supports: the load from their forces.
    pub(super) dynamic: Option<BearingLoad>,
}

/// Each bearing's equivalent dynamic load per unit mesh force. The mesh force along the
/// transverse line of action is the gear's whole in-plane force, so its shaft's bearings share it
/// by the static reactions of a beam on two supports: the bearings on either side of the gear act
/// as one support at their mean position and share its reaction equally (three bearings on a
/// shaft are statically indeterminate; this is the simplest split that keeps the total). The
/// helix's axial force F_t tan(beta), F_t = F_bt cos(alpha_t), goes to the bearings marked axial,
/// shared equally. P = X F_r + Y F_a (ISO 281) is then a fixed multiple of |F_bt|.
/// Where the gear translates on bearing supports (a bending-torsional stage), the same shares
/// apply to its support forces instead: F_r = share |(F_x, F_y)|, F_a = |F_z| / n_axial, which
/// in equilibrium are the quasi-static values (|F_xy| = F_bt, F_z = F_bt tan(beta_b)) and
/// otherwise carry the bearing's own dynamics.
pub(super) fn bearing_loads(
    specs: &[crate::scenario::BearingSpec],
    parallel: &[(String, usize, u32, u32, f64, f64, f64)],
    supports: &[(u32, [u32; 3])],
    shaft_bearings: &[(String, [u32; 3])],
    springs: (&[String], &[crate::program::Spring]),
) -> Result<Vec<RatedBearing>> {
    use crate::scenario::{BearingType, MeshGear};
    let life_exponent = |kind: BearingType| match kind {
        BearingType::Ball => 3.0,
        BearingType::Roller => 10.0 / 3.0,
    };
    let mut out = vec![];
    for (i, spec) in specs.iter().enumerate() {
        if spec.stage == "rotor_support" {
            let Some((_, springs)) = shaft_bearings.iter().find(|(n, _)| *n == spec.name) else {
                return Err(Error::Model(format!(
                    "fatigue.bearings[{i}].name: no main-shaft bearing `{}` in rotor_support.bearings",
                    spec.name
                )));
            };
            // Its own springs' forces: radial |(F_n, F_l)|, axial where it locates the shaft.
            out.push(RatedBearing {
                name: spec.name.clone(),
                mesh: None,
                shaft_dof: 0,
                speed: ([0, 0], [1.0, 0.0]),
                dynamic: Some(BearingLoad {
                    springs: *springs,
                    _pad: 0,
                    radial_share: 1.0,
                    axial_share: if springs[2] == crate::program::GROUND {
                        0.0
                    } else {
                        1.0
                    },
                    e: spec.e,
                    x: spec.x,
                    y: spec.y,
                }),
                load_per_mesh_force: 0.0,
                dynamic_rating_n: spec.dynamic_rating_n,
                life_exponent: life_exponent(spec.kind),
            });
            continue;
        }
        if let Some(gear @ (MeshGear::Carrier | MeshGear::Planet)) = spec.gear {
            out.push(planetary_bearing(
                i,
                spec,
                gear,
                supports,
                springs,
                life_exponent(spec.kind),
            )?);
            continue;
        }
        let (Some(gear), Some(position_m)) = (spec.gear, spec.position_m) else {
            return Err(Error::Model(format!(
                "fatigue.bearings[{i}]: bearing `{}` on stage `{}` needs `gear` and `position_m`",
                spec.name, spec.stage
            )));
        };
        let Some(&(_, mesh, pinion, wheel, alpha, beta, _)) =
            parallel.iter().find(|p| p.0 == spec.stage)
        else {
            return Err(Error::Model(format!(
                "fatigue.bearings[{i}].stage: bearing `{}`: stage `{}` is not a parallel stage of this drivetrain",
                spec.name, spec.stage
            )));
        };
        let shaft: Vec<&crate::scenario::BearingSpec> = specs
            .iter()
            .filter(|o| o.stage == spec.stage && o.gear == Some(gear))
            .collect();
        let side = |s: f64| -> Vec<f64> {
            shaft
                .iter()
                .filter_map(|o| o.position_m)
                .filter(|x| x.signum() == s)
                .collect()
        };
        let (left, right) = (side(-1.0), side(1.0));
        if left.is_empty() || right.is_empty() {
            return Err(Error::Model(format!("fatigue.bearings[{i}].position_m: bearing `{}`: the {:?} shaft of stage `{}` needs bearings on both sides of its gear (positions of either sign)", spec.name, gear, spec.stage)));
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (xl, xr) = (mean(&left), mean(&right));
        let fr = if position_m < 0.0 {
            xr / (xr - xl) / left.len() as f64
        } else {
            -xl / (xr - xl) / right.len() as f64
        };
        let (alpha_t, _) = transverse_angles(alpha, beta);
        let bt = beta.to_radians();
        let n_axial = shaft.iter().filter(|o| o.axial).count().max(1) as f64;
        let fa = if spec.axial {
            alpha_t.cos() * bt.tan() / n_axial
        } else {
            0.0
        };
        let p = crate::program::laws::bearing::equivalent_dynamic_load(
            fr,
            fa,
            spec.e,
            (1.0, 0.0),
            (spec.x, spec.y),
        );
        let shaft_dof = match gear {
            MeshGear::Pinion => pinion,
            _ => wheel,
        };
        let dynamic = supports
            .iter()
            .find(|(rot, _)| *rot == shaft_dof)
            .map(|&(_, springs)| BearingLoad {
                springs,
                _pad: 0,
                radial_share: fr.abs(),
                axial_share: if spec.axial { 1.0 / n_axial } else { 0.0 },
                e: spec.e,
                x: spec.x,
                y: spec.y,
            });
        out.push(RatedBearing {
            name: spec.name.clone(),
            mesh: Some(mesh),
            shaft_dof,
            speed: ([shaft_dof, shaft_dof], [1.0, 0.0]),
            dynamic,
            load_per_mesh_force: p,
            dynamic_rating_n: spec.dynamic_rating_n,
            life_exponent: life_exponent(spec.kind),
        });
    }
    Ok(out)
}

/// A bending-torsional planetary stage's carrier bearing or planet 1's pin bearing, loaded by
/// its own support springs: radial |(F_x, F_y)| (the carrier) or |(F_r, F_t)| (the planet, in
/// the carrier's frame), axial where the planet has its axial spring; its LDD over the
/// carrier's revolutions, or the planet's relative to its carrier.
fn planetary_bearing(
    i: usize,
    spec: &crate::scenario::BearingSpec,
    gear: crate::scenario::MeshGear,
    supports: &[(u32, [u32; 3])],
    (names, springs): (&[String], &[crate::program::Spring]),
    life_exponent: f64,
) -> Result<RatedBearing> {
    use crate::program::GROUND;
    use crate::scenario::MeshGear;
    let first = match gear {
        MeshGear::Carrier => format!("{}_carrier_bearing_x", spec.stage),
        _ => format!("{}_planet1_bearing_r", spec.stage),
    };
    let Some(&(rot, support)) = supports
        .iter()
        .find(|(_, s)| s[0] != GROUND && names[s[0] as usize] == first)
    else {
        return Err(Error::Model(format!(
            "fatigue.bearings[{i}].gear: bearing `{}`: stage `{}` has no {:?} bearing (a bending-torsional planetary stage with `carrier_bearing` and a carrier mass, or `planet_bearing`)",
            spec.name, spec.stage, gear
        )));
    };
    let speed = match gear {
        // The tangential pin spring runs to the carrier's rotation.
        MeshGear::Planet => ([rot, springs[support[1] as usize].b], [1.0, -1.0]),
        _ => ([rot, rot], [1.0, 0.0]),
    };
    Ok(RatedBearing {
        name: spec.name.clone(),
        mesh: None,
        shaft_dof: rot,
        speed,
        dynamic: Some(BearingLoad {
            springs: support,
            _pad: 0,
            radial_share: 1.0,
            axial_share: if support[2] == GROUND { 0.0 } else { 1.0 },
            e: spec.e,
            x: spec.x,
            y: spec.y,
        }),
        load_per_mesh_force: 0.0,
        dynamic_rating_n: spec.dynamic_rating_n,
        life_exponent,
    })
}
