//! Campbell diagram and resonance check: the excitation frequencies of a drivetrain against rotor
//! speed (mesh frequencies and their harmonics, shaft orders, generator ripple orders), each a
//! straight line through the origin, against the natural frequencies of its linearised model;
//! every crossing inside the operating range is listed with how far it lies from rated speed.

use super::assembled::Assembled;
use super::modal::Mode;

/// Mesh harmonics drawn and checked: the Campbell diagram's and the spectra's mesh lines.
pub const MESH_HARMONICS: u32 = 3;

/// One excitation: a frequency proportional to the rotor speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    /// e.g. `hss_mesh_1x`, `stage1_mesh_2x`, `hss_pinion_1x`, `ripple_6e`.
    pub name: String,
    /// `mesh`, `shaft` or `ripple`.
    pub kind: &'static str,
    /// Multiple of the base frequency (mesh harmonic, shaft order, electrical order).
    pub harmonic: u32,
    /// Hz per rotor rpm.
    pub hz_per_rotor_rpm: f64,
}

impl Excitation {
    pub fn frequency_hz(&self, rotor_rpm: f64) -> f64 {
        self.hz_per_rotor_rpm * rotor_rpm
    }
}

/// An excitation line meeting a natural frequency at a rotor speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    pub excitation: String,
    /// Index into the modes (ascending frequency, rigid-body mode 0).
    pub mode: usize,
    pub mode_frequency_hz: f64,
    pub speed_rpm: f64,
    /// Distance of the crossing from rated speed, 100 (n / n_rated - 1); since the excitation
    /// is proportional to speed, also the mode's distance from the excitation at rated speed.
    pub margin_pct: f64,
    /// |margin_pct| below the check's margin: the excitation sits on the mode at rated speed.
    pub near_rated: bool,
}

/// The rotor speeds the check covers, rpm: cut-in to rated, the top of a variable-speed range.
/// Rated is the speed the run regulates to above rated wind, the pitch loop's reference
/// (NREL 5 MW: 1173.7 rpm at the generator), not the torque law's region-3 threshold
/// (VS_RtGnSp, 1161.96 rpm): the mesh and ripple lines sit 1 % higher there, enough to move a
/// crossing across a 5 % margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingRange {
    pub min_rpm: f64,
    pub rated_rpm: f64,
}

impl OperatingRange {
    /// From the controller: cut-in to the regulated generator speed, referred to the rotor.
    pub fn of(a: &Assembled) -> Self {
        let c = &a.program.controller;
        let to_rotor_rpm = 60.0 / std::f64::consts::TAU / a.gear_ratio;
        OperatingRange {
            min_rpm: c.cut_in_speed_radps * to_rotor_rpm,
            rated_rpm: c.pitch_ref_speed_radps.max(c.rated_speed_radps) * to_rotor_rpm,
        }
    }
}

/// The longest common prefix of names, without trailing underscores.
fn common_prefix(names: &[&str]) -> String {
    let first = names[0];
    let mut len = first.len();
    for n in &names[1..] {
        len = first
            .bytes()
            .zip(n.bytes())
            .take(len)
            .take_while(|(a, b)| a == b)
            .count();
    }
    first[..len].trim_end_matches('_').to_string()
}

/// Mesh frequencies (each phase group: one tooth pass per cycle of its phase, with `harmonics`
/// multiples), 1x shaft orders (one per distinct shaft speed, planets included), and the
/// generator's ripple orders on its electrical angle.
pub fn excitations(a: &Assembled, ripple_orders: &[u32], harmonics: u32) -> Vec<Excitation> {
    let p = &a.program;
    let per_rpm = 1.0 / 60.0; // rev/s per rpm
    let mut out = vec![];
    for (gi, g) in p.phase_groups.iter().enumerate() {
        let names: Vec<&str> = p
            .meshes
            .iter()
            .zip(&a.mesh_names)
            .filter(|(m, _)| m.phase_group as usize == gi)
            .map(|(_, n)| n.as_str())
            .collect();
        if names.is_empty() {
            continue;
        }
        let base = if names.len() == 1 {
            names[0].trim_end_matches("_mesh").to_string()
        } else {
            common_prefix(&names)
        };
        // The phase advances rate . (DOF speeds) radians per second; a DOF turns `ratio`
        // times the rotor in a rigid rotation, and one tooth passes per radian of phase / 2 pi.
        let teeth_per_rev: f64 = (0..2)
            .map(|k| g.rate[k] * p.dofs[g.dofs[k] as usize].ratio)
            .sum::<f64>()
            .abs();
        for h in 1..=harmonics {
            out.push(Excitation {
                name: format!("{base}_mesh_{h}x"),
                kind: "mesh",
                harmonic: h,
                hz_per_rotor_rpm: h as f64 * teeth_per_rev * per_rpm,
            });
        }
    }
    let mut speeds: Vec<f64> = vec![];
    for (d, name) in p.dofs.iter().zip(&a.dof_names) {
        let r = d.ratio.abs();
        if speeds.iter().any(|s| (s - r).abs() <= 1e-12 * r) {
            continue;
        }
        speeds.push(r);
        out.push(Excitation {
            name: format!("{name}_1x"),
            kind: "shaft",
            harmonic: 1,
            hz_per_rotor_rpm: r * per_rpm,
        });
    }
    let mut orders = ripple_orders.to_vec();
    orders.sort_unstable();
    orders.dedup();
    let generator_ratio = p.dofs[p.header.generator_dof as usize].ratio.abs();
    for o in orders {
        out.push(Excitation {
            name: format!("ripple_{o}e"),
            kind: "ripple",
            harmonic: o,
            hz_per_rotor_rpm: o as f64 * p.header.pole_pairs * generator_ratio * per_rpm,
        });
    }
    out
}

/// Every crossing of an excitation with a (non-rigid) mode at a rotor speed inside the
/// operating range widened by `margin_pct` on both sides, in excitation then mode order.
pub fn crossings(
    excitations: &[Excitation],
    modes: &[Mode],
    range: OperatingRange,
    margin_pct: f64,
) -> Vec<Crossing> {
    let (lo, hi) = (
        range.min_rpm * (1.0 - margin_pct / 100.0),
        range.rated_rpm * (1.0 + margin_pct / 100.0),
    );
    let mut out = vec![];
    for e in excitations {
        for (k, m) in modes.iter().enumerate() {
            if m.frequency_hz <= 0.0 || e.hz_per_rotor_rpm <= 0.0 {
                continue;
            }
            let n = m.frequency_hz / e.hz_per_rotor_rpm;
            if n < lo || n > hi {
                continue;
            }
            let margin = 100.0 * (n / range.rated_rpm - 1.0);
            out.push(Crossing {
                excitation: e.name.clone(),
                mode: k,
                mode_frequency_hz: m.frequency_hz,
                speed_rpm: n,
                margin_pct: margin,
                near_rated: margin.abs() < margin_pct,
            });
        }
    }
    out
}
