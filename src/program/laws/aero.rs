//! The rotor's aerodynamic torque: a tabulated Cq(TSR, pitch) surface or Heier's Cp formula.

use super::super::lane::Lane;
use super::super::{Header, AERO_HEIER};

/// Bilinear Cq(TSR, pitch) on the uniform grid of the header. Above the table's TSR range the
/// last cell is extended linearly, so that a rotor spinning faster than the table still meets
/// falling Cq; below it (a rotor nearly at rest) Cq holds its value at the lowest TSR. Pitch is
/// held within the table, and beyond its last column Cq falls linearly to zero at feather
/// (90 deg, `cq_feather_taper`): the ROSCO table stops at 30 deg, and a linear extrapolation to
/// feather at low TSR gives torques of twice rated on a feathered rotor (an assumption, U: no
/// feathered data).
#[inline(always)]
pub fn cq_table<L: Lane>(h: &Header, table: &L::Table, tsr: L, pitch_rad: L) -> L {
    cq_table_in_pitch_range(h, table, tsr, pitch_rad) * cq_feather_taper(h, pitch_rad)
}

/// The bilinear interpolation of `cq_table` without its taper to feather.
#[inline(always)]
fn cq_table_in_pitch_range<L: Lane>(h: &Header, table: &L::Table, tsr: L, pitch_rad: L) -> L {
    let f = L::lit;
    let nt = h.cq_n_tsr as usize;
    let np = h.cq_n_pitch as usize;
    let ft = ((tsr - f(h.cq_tsr0)) / f(h.cq_dtsr)).max(L::zero());
    let top = f((np - 1) as f64);
    let fp = ((pitch_rad - f(h.cq_pitch0_rad)) / f(h.cq_dpitch_rad)).clamp_to(L::zero(), top);
    let it = ft.floor().clamp_to(L::zero(), f((nt - 2) as f64));
    let ip = fp.floor().clamp_to(L::zero(), f((np - 2) as f64));
    let (u, v) = (ft - it, fp - ip);
    let c00 = L::gather(table, it, ip, np, (0, 0));
    let c01 = L::gather(table, it, ip, np, (0, 1));
    let c10 = L::gather(table, it, ip, np, (1, 0));
    let c11 = L::gather(table, it, ip, np, (1, 1));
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
    if h.aero_model == AERO_HEIER {
        return L::one();
    }
    let last = h.cq_pitch0_rad + (h.cq_n_pitch as f64 - 1.0) * h.cq_dpitch_rad;
    let feather = std::f64::consts::FRAC_PI_2;
    let falling =
        ((f(feather) - pitch_rad) * f(1.0 / (feather - last))).clamp_to(L::zero(), L::one());
    L::select(pitch_rad.gt(f(last)), falling, L::one())
}

/// Heier's Cp(lambda, beta), beta in degrees (reference/excitation_models.md 2.2), as Cq = Cp/lambda.
#[inline(always)]
pub fn cq_heier<L: Lane>(tsr_scale: L, tsr: L, pitch_rad: L) -> L {
    let f = L::lit;
    let lam = (tsr * tsr_scale).max(f(1e-3));
    let beta = pitch_rad * f(180.0 / std::f64::consts::PI);
    let inv_li = f(1.0) / (lam + f(0.08) * beta) - f(0.035) / (beta * beta * beta + f(1.0));
    let cp = f(0.5176) * (f(116.0) * inv_li - f(0.4) * beta - f(5.0)) * (-f(21.0) * inv_li).exp()
        + f(0.0068) * lam;
    cp / tsr.max(f(1e-3))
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
    )
}

/// `aero_torque` with the table's taper to feather at this pitch given (`cq_feather_taper`).
#[inline(always)]
pub fn aero_torque_tapered<L: Lane>(
    h: &Header,
    table: &L::Table,
    rotor_speed: L,
    wind: L,
    pitch_rad: L,
    cq_taper: L,
) -> L {
    let f = L::lit;
    let v = wind.max(f(1e-3));
    let tsr = rotor_speed * f(h.rotor_radius_m) / v;
    let cq = if h.aero_model == AERO_HEIER {
        cq_heier(f(h.heier_tsr_scale), tsr, pitch_rad)
    } else {
        cq_table_in_pitch_range(h, table, tsr, pitch_rad) * cq_taper
    };
    f(0.5 * h.air_density_kgpm3 * std::f64::consts::PI * h.rotor_radius_m.powi(3)) * cq * v * v
}
