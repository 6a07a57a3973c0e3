//! The generator's torque on its shaft: the converter's demand with the PMSG's torque ripple, the
//! induction machine's slip law (paper 002), or the DFIG's stator-flux model with its
//! rotor-current control; and the mechanical brake on the generator shaft.

use super::super::elements::{Electrical, GeneratorKind, Header};
use super::super::lane::Lane;

/// Paper 002's slip law on the generator shaft at generator speed `w`: T = slope (w - sync),
/// saturated at pull-out, connected only at and above the connection speed.
#[inline(always)]
pub fn slip_law<L: Lane>(w: L, slope: L, sync: L, pull_out: L, connect: L) -> L {
    let t = (slope * (w - sync)).clamp_to(-pull_out, pull_out);
    L::select(w.ge(connect), t, L::zero())
}

/// The slip law of the program's induction machine in f64, for the host's operating point.
pub fn slip_torque(e: &Electrical, w: f64) -> f64 {
    slip_law(
        w,
        e.induction_slope_nms,
        e.induction_sync_radps,
        e.induction_pull_out_nm,
        e.induction_connect_radps,
    )
}

/// Rotor-current references for a generator torque: i_rd = T L_s w / (1.5 p V L_m) makes the
/// torque, i_rq = -V / (w L_m) magnetises the machine from the rotor side (no stator reactive
/// power).
pub fn dfig_rotor_current_reference(e: &Electrical, pole_pairs: f64, torque_nm: f64) -> (f64, f64) {
    let (ls, lm, w, v) = (
        e.dfig_stator_inductance_h,
        e.dfig_magnetizing_h,
        e.dfig_grid_radps,
        e.dfig_voltage_peak_v,
    );
    (
        torque_nm * ls * w / (1.5 * pole_pairs * v * lm),
        -v / (w * lm),
    )
}

/// The electrical model's constants, each computed in f64 and rounded once.
pub struct Generator<L: Lane> {
    model: GeneratorKind,
    /// DFIG: whether the rotor currents lag their references (first order) or follow ideally.
    lagging: bool,
    slope: L::Scalar,
    sync: L::Scalar,
    pull_out: L::Scalar,
    connect_speed: L::Scalar,
    rs: L::Scalar,
    inv_ls: L::Scalar,
    lm: L::Scalar,
    w_grid: L::Scalar,
    v_peak: L::Scalar,
    bandwidth: L::Scalar,
    /// i_rd per N m of torque demand, and i_rq: the rotor-current references.
    ird_per_nm: L::Scalar,
    irq_ref: L::Scalar,
    torque_factor: L::Scalar,
    brake: L::Scalar,
    brake_full: L::Scalar,
    inv_brake_span: L::Scalar,
}

/// The torque-ripple harmonics of a program: orders as multiples of their greatest common
/// divisor, so that one sine and cosine and the angle-addition recurrence give them all.
pub struct Ripple {
    pub base: u32,
    pub steps: Vec<u32>,
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

impl Ripple {
    pub fn new(h: &Header) -> Self {
        let orders = &h.ripple_orders[..h.n_ripple as usize];
        let base = orders.iter().fold(0, |a, &o| gcd(a, o)).max(1);
        Ripple {
            base,
            steps: orders.iter().map(|o| o / base).collect(),
        }
    }

    /// The ripple torque sum_j (c_j cos o_j theta_e + s_j sin o_j theta_e), N m.
    #[inline(always)]
    pub fn torque<L: Lane>(&self, theta_e: L, cos_nm: &[L], sin_nm: &[L]) -> L {
        if self.steps.is_empty() {
            return L::zero();
        }
        let (s1, c1) = crate::program::trig::sin_cos(L::lit(self.base as f64) * theta_e);
        let (mut sk, mut ck) = (s1, c1);
        let mut k = 1;
        let mut ripple = None;
        for (j, &step) in self.steps.iter().enumerate() {
            while k < step {
                (sk, ck) = crate::program::trig::next_harmonic((sk, ck), (s1, c1));
                k += 1;
            }
            let term = cos_nm[j] * ck + sin_nm[j] * sk;
            // From the first term, not from zero (program::lane::sum_from_first).
            ripple = Some(ripple.map_or(term, |r| r + term));
        }
        ripple.unwrap_or_else(L::zero)
    }
}

/// The converter's torque demand with the ripple added: amplitudes given at a reference torque
/// (`ref_inv` its inverse, 0 for absolute amplitudes) scale with the demand.
#[inline(always)]
pub fn demand_with_ripple<L: Lane>(demand: L, ref_inv: L, ripple: L) -> L {
    let scale = L::select(ref_inv.gt(L::zero()), demand * ref_inv, L::one());
    demand + scale * ripple
}

impl<L: Lane> Generator<L> {
    pub fn new(e: &Electrical, pole_pairs: f64) -> Self {
        let f = L::constant;
        let (ird, irq) = dfig_rotor_current_reference(e, pole_pairs, 1.0);
        let dfig = e.model == GeneratorKind::Dfig;
        Generator {
            model: e.model,
            lagging: e.dfig_current_bandwidth_radps > 0.0,
            slope: f(e.induction_slope_nms),
            sync: f(e.induction_sync_radps),
            pull_out: f(e.induction_pull_out_nm),
            connect_speed: f(e.induction_connect_radps),
            rs: f(e.dfig_stator_resistance_ohm),
            inv_ls: f(if dfig {
                1.0 / e.dfig_stator_inductance_h
            } else {
                0.0
            }),
            lm: f(e.dfig_magnetizing_h),
            w_grid: f(e.dfig_grid_radps),
            v_peak: f(e.dfig_voltage_peak_v),
            bandwidth: f(e.dfig_current_bandwidth_radps),
            ird_per_nm: f(if dfig { ird } else { 0.0 }),
            irq_ref: f(if dfig { irq } else { 0.0 }),
            torque_factor: f(1.5 * pole_pairs),
            brake: f(e.brake_torque_nm),
            brake_full: f(e.brake_full_speed_radps),
            inv_brake_span: f(1.0 / (e.brake_full_speed_radps - e.brake_off_speed_radps).max(1e-9)),
        }
    }

    /// The generator's load torque on its shaft at generator speed `w_gen` for the converter's
    /// `demand`, before the connection factor. A DFIG reads its electrical states `el` (stator
    /// flux d, q; rotor current d, q) and writes their rates to `d_el`; `voltage` is the grid's
    /// per-unit voltage.
    #[inline(always)]
    pub fn torque(&self, w_gen: L, demand: L, voltage: L, el: &[L], d_el: &mut [L]) -> L {
        let s = L::splat;
        match self.model {
            GeneratorKind::Induction => slip_law(
                w_gen,
                s(self.slope),
                s(self.sync),
                s(self.pull_out),
                s(self.connect_speed),
            ),
            GeneratorKind::Dfig => {
                // Stator flux in the synchronous frame aligned with the nominal voltage (d);
                // the rotor-side converter sets the rotor currents (ideal, or a first-order lag).
                let (psd, psq) = (el[0], el[1]);
                let (ird, irq) = if self.lagging {
                    (el[2], el[3])
                } else {
                    (demand * s(self.ird_per_nm), s(self.irq_ref))
                };
                let (lm, inv_ls, rs, w) = (s(self.lm), s(self.inv_ls), s(self.rs), s(self.w_grid));
                let isd = (psd - lm * ird) * inv_ls;
                let isq = (psq - lm * irq) * inv_ls;
                let vd = voltage * s(self.v_peak);
                d_el[0] = vd - rs * isd + w * psq;
                d_el[1] = -(rs * isq) - w * psd;
                if self.lagging {
                    let b = s(self.bandwidth);
                    d_el[2] = b * (demand * s(self.ird_per_nm) - ird);
                    d_el[3] = b * (s(self.irq_ref) - irq);
                } else {
                    d_el[2] = L::zero();
                    d_el[3] = L::zero();
                }
                // T_e = 1.5 p (psi_d i_q - psi_q i_d), motor convention: the generator's load
                // on the shaft is -T_e.
                let te = psd * isq - psq * isd;
                -(s(self.torque_factor) * te)
            }
            GeneratorKind::Pmsg => demand,
        }
    }

    /// The brake's torque against the rotation at generator speed `w_gen` and engagement
    /// `engaged` (0 to 1): it lets go between its two speeds.
    #[inline(always)]
    pub fn brake(&self, w_gen: L, engaged: L) -> L {
        let s = L::splat;
        let engage = ((w_gen - s(self.brake_full)) * s(self.inv_brake_span) + L::one())
            .clamp_to(L::zero(), L::one());
        s(self.brake) * engaged * engage
    }
}
