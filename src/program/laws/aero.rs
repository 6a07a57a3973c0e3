//! The rotor's aerodynamic torque: a tabulated Cq(TSR, pitch) surface or Heier's Cp formula.

use super::super::elements::{Header, RotorAero, ThrustSource};
use super::super::lane::Lane;

/// Bilinear Cq(TSR, pitch) on the uniform grid of the header. Above the table's TSR range the
/// last cell is extended linearly, so that a rotor spinning faster than the table still meets
/// falling Cq; below it (a rotor nearly at rest) Cq holds its value at the lowest TSR. Pitch is
/// held within the table, and beyond its last column Cq falls linearly to zero at feather
/// (90 deg, `cq_feather_taper`): the ROSCO table stops at 30 deg, and a linear extrapolation to
/// feather at low TSR gives torques of twice rated on a feathered rotor (an assumption, U: no
/// feathered data).
#[inline(always)]
pub fn cq_table<L: Lane>(h: &Header, table: &L::Table, tsr: L, pitch_rad: L) -> L {
    let cache = &mut L::CellCache::default();
    table_in_pitch_range(h, table, tsr, pitch_rad, cache, 0) * cq_feather_taper(h, pitch_rad)
}

/// The bilinear interpolation of the table whose rows start at row `row0` of `table` (0: Cq;
/// the TSR count: the Ct rows that follow them) without its taper to feather, its cell's
/// corners through `cache` (`Lane::gather_cell_cached`).
#[inline(always)]
fn table_in_pitch_range<L: Lane>(
    h: &Header,
    table: &L::Table,
    tsr: L,
    pitch_rad: L,
    cache: &mut L::CellCache,
    row0: usize,
) -> L {
    let f = L::lit;
    let nt = h.cq_n_tsr as usize;
    let np = h.cq_n_pitch as usize;
    let ft = ((tsr - f(h.cq_tsr0)) / f(h.cq_dtsr)).max(L::zero());
    let top = f((np - 1) as f64);
    let fp = ((pitch_rad - f(h.cq_pitch0_rad)) / f(h.cq_dpitch_rad)).clamp_to(L::zero(), top);
    let it = ft.floor().clamp_to(L::zero(), f((nt - 2) as f64));
    let ip = fp.floor().clamp_to(L::zero(), f((np - 2) as f64));
    let (u, v) = (ft - it, fp - ip);
    // Cq's own rows index as they always have: no addition of a zero offset.
    let row = if row0 == 0 { it } else { it + f(row0 as f64) };
    let [c00, c01, c10, c11] = L::gather_cell_cached(table, row, ip, np, cache);
    let one = L::one();
    let (nu, nv) = (one - u, one - v);
    nu * (nv * c00 + v * c01) + u * (nv * c10 + v * c11)
}

/// The factor on the table's Cq beyond its last pitch column: 1 within the table, falling
/// linearly to 0 at feather. A function of the held pitch alone, so the kernels evaluate it once
/// per controller sample (`Held::cq_taper`), not at every stage; 1 within the table leaves Cq's
/// bits as they are.
#[inline(always)]
pub fn cq_feather_taper<L: Lane>(h: &Header, pitch_rad: L) -> L {
    let f = L::lit;
    if h.aero_model == RotorAero::Heier {
        return L::one();
    }
    let last = h.cq_pitch0_rad + (h.cq_n_pitch as f64 - 1.0) * h.cq_dpitch_rad;
    let feather = std::f64::consts::FRAC_PI_2;
    let falling =
        ((f(feather) - pitch_rad) * f(1.0 / (feather - last))).clamp_to(L::zero(), L::one());
    L::select(pitch_rad.gt(f(last)), falling, L::one())
}

/// The tip-speed ratio below which Heier's Cq is held, and the pitch beyond which it tapers to
/// zero at feather. Heier's formula (reference/excitation_models.md 2.2) is a fit for a rotor in
/// power production, given without its range; outside that, Cq = Cp / lambda diverges as a
/// feathered rotor stops (-2.7e9 N m on a GRC 750 kW stop) and its magnitude reaches several
/// times rated torque at high pitch and low speed. Below lambda = 2, Cq keeps its value there
/// (a stopped, idling or reversing rotor meets a torque proportional to V^2 only); beyond
/// 30 deg it falls linearly to zero at 90 deg, as the Cq table does beyond its last column;
/// negative pitch is taken as 0 (the formula's 1/(beta^3 + 1) is singular at -1 deg). The two
/// bounds are this project's assumption (U), not the source's.
pub const HEIER_MIN_TSR: f64 = 2.0;
pub const HEIER_MAX_PITCH_DEG: f64 = 30.0;

/// Heier's Cp(lambda, beta), beta in degrees (reference/excitation_models.md 2.2), as Cq = Cp/lambda,
/// bounded outside the fit's range (`HEIER_MIN_TSR`, `HEIER_MAX_PITCH_DEG`).
#[inline(always)]
pub fn cq_heier<L: Lane>(tsr_scale: L, tsr: L, pitch_rad: L) -> L {
    let f = L::lit;
    let lam = (tsr * tsr_scale).max(f(HEIER_MIN_TSR));
    let beta_full = pitch_rad * f(180.0 / std::f64::consts::PI);
    let beta = beta_full.clamp_to(L::zero(), f(HEIER_MAX_PITCH_DEG));
    let inv_li = f(1.0) / (lam + f(0.08) * beta) - f(0.035) / (beta * beta * beta + f(1.0));
    let cp = f(0.5176) * (f(116.0) * inv_li - f(0.4) * beta - f(5.0)) * (-f(21.0) * inv_li).exp()
        + f(0.0068) * lam;
    let taper = ((f(90.0) - beta_full) * f(1.0 / (90.0 - HEIER_MAX_PITCH_DEG)))
        .clamp_to(L::zero(), L::one());
    cp / lam * tsr_scale * taper
}

/// Aerodynamic torque on the rotor, T = 1/2 rho pi R^3 Cq(lambda, beta) V^2 (AeroDyn's RtAeroCq).
#[inline(always)]
pub fn aero_torque<L: Lane>(
    h: &Header,
    table: &L::Table,
    rotor_speed: L,
    wind: L,
    pitch_rad: L,
) -> L {
    aero_torque_tapered(
        h,
        table,
        rotor_speed,
        wind,
        pitch_rad,
        cq_feather_taper(h, pitch_rad),
        &mut L::CellCache::default(),
    )
}

/// `aero_torque` with the table's taper to feather at this pitch given (`cq_feather_taper`),
/// and the table's cell kept in `cache` between calls.
#[inline(always)]
pub fn aero_torque_tapered<L: Lane>(
    h: &Header,
    table: &L::Table,
    rotor_speed: L,
    wind: L,
    pitch_rad: L,
    cq_taper: L,
    cache: &mut L::CellCache,
) -> L {
    let (cq, _, v) = rotor_cq(h, table, rotor_speed, wind, pitch_rad, cq_taper, cache);
    torque_of(h, cq, v)
}

/// T = 1/2 rho pi R^3 Cq V^2.
#[inline(always)]
fn torque_of<L: Lane>(h: &Header, cq: L, v: L) -> L {
    L::lit(0.5 * h.air_density_kgpm3 * std::f64::consts::PI * h.rotor_radius_m.powi(3)) * cq * v * v
}

/// Cq at the rotor's tip-speed ratio and pitch, with the TSR and the wind speed it used.
#[inline(always)]
fn rotor_cq<L: Lane>(
    h: &Header,
    table: &L::Table,
    rotor_speed: L,
    wind: L,
    pitch_rad: L,
    cq_taper: L,
    cache: &mut L::CellCache,
) -> (L, L, L) {
    let f = L::lit;
    let v = wind.max(f(1e-3));
    let tsr = rotor_speed * f(h.rotor_radius_m) / v;
    let cq = if h.aero_model == RotorAero::Heier {
        cq_heier(f(h.heier_tsr_scale), tsr, pitch_rad)
    } else {
        table_in_pitch_range(h, table, tsr, pitch_rad, cache, 0) * cq_taper
    };
    (cq, tsr, v)
}

/// The rotor's torque and its thrust T = 1/2 rho pi R^2 Ct V^2 (AeroDyn's RtAeroFxh), Ct from
/// the table's Ct rows at the same TSR and pitch (tapered to feather as Cq is), or from
/// momentum theory on Cp = Cq lambda (`source`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn aero_torque_and_thrust<L: Lane>(
    h: &Header,
    table: &L::Table,
    rotor_speed: L,
    wind: L,
    pitch_rad: L,
    cq_taper: L,
    cache: &mut L::CellCache,
    ct_cache: &mut L::CellCache,
    source: ThrustSource,
) -> (L, L) {
    let f = L::lit;
    let (cq, tsr, v) = rotor_cq(h, table, rotor_speed, wind, pitch_rad, cq_taper, cache);
    let torque = torque_of(h, cq, v);
    let ct = if source == ThrustSource::Table {
        let rows = h.cq_n_tsr as usize;
        table_in_pitch_range(h, table, tsr, pitch_rad, ct_cache, rows) * cq_taper
    } else {
        super::hub::momentum_thrust_coefficient(cq * tsr)
    };
    let pi = std::f64::consts::PI;
    let thrust = f(0.5 * h.air_density_kgpm3 * pi * h.rotor_radius_m.powi(2)) * ct * v * v;
    (torque, thrust)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The published formula itself, for comparison within the bounds.
    fn heier_as_published(lam: f64, beta_deg: f64) -> f64 {
        let inv_li = 1.0 / (lam + 0.08 * beta_deg) - 0.035 / (beta_deg.powi(3) + 1.0);
        0.5176 * (116.0 * inv_li - 0.4 * beta_deg - 5.0) * (-21.0 * inv_li).exp() + 0.0068 * lam
    }

    #[test]
    fn heiers_cq_is_the_formula_within_its_bounds_and_bounded_outside() {
        let deg = std::f64::consts::PI / 180.0;
        let mut worst_in: f64 = 0.0;
        let mut largest_out: f64 = 0.0;
        let mut largest_in: f64 = 0.0;
        for i in 0..=400 {
            let tsr = -20.0 + 50.0 * i as f64 / 400.0;
            for j in 0..=90 {
                let beta = j as f64;
                let cq = cq_heier(1.3, tsr, beta * deg);
                assert!(cq.is_finite(), "Cq({tsr}, {beta}) = {cq}");
                let lam = 1.3 * tsr;
                if lam >= HEIER_MIN_TSR && beta <= HEIER_MAX_PITCH_DEG {
                    // Within the bounds: the published Cp divided by the rotor's own TSR (1e-12:
                    // the same operations up to the order of one division).
                    let expect = heier_as_published(lam, beta) / tsr;
                    worst_in = worst_in.max((cq - expect).abs());
                    largest_in = largest_in.max(cq.abs());
                } else {
                    largest_out = largest_out.max(cq.abs());
                }
            }
        }
        assert!(worst_in < 1e-12, "{worst_in}");
        // Outside, |Cq| stays within what the formula gives inside (the held and tapered
        // values are values from inside).
        assert!(largest_out <= largest_in, "{largest_out} > {largest_in}");
        // Feathered: no torque at any speed, stopped included.
        for tsr in [-3.0, 0.0, 0.5, 5.0] {
            assert_eq!(cq_heier(1.0, tsr, 90.0 * deg), 0.0);
        }
        // Continuous across both bounds.
        let at = |tsr: f64, b: f64| cq_heier(1.0, tsr, b * deg);
        assert!((at(HEIER_MIN_TSR - 1e-9, 10.0) - at(HEIER_MIN_TSR, 10.0)).abs() < 1e-9);
        assert!((at(6.0, HEIER_MAX_PITCH_DEG + 1e-9) - at(6.0, HEIER_MAX_PITCH_DEG)).abs() < 1e-9);
    }
}
