//! A torque limiter (slip coupling): a friction clutch in series with a shaft spring, the part
//! of many wind-turbine drivetrains that keeps grid-fault torque peaks out of the gearbox.
//!
//! The spring carries T = k (stretch - phi) + c (stretch rate - phi'), phi the clutch's slip
//! angle. The clutch holds (phi' = 0) while |T| <= T_s; above, it slips with
//! phi' = w_s (|T| / T_s - 1) sign T, so that the torque it carries rises from T_s by T_s per
//! w_s of slip speed (w_s the smoothing speed; large w_s: a sharp Coulomb saturation). With
//! T0 = k (stretch - phi) + c stretch rate, the torque were the clutch stuck, the two give
//! T = (T0 + c w_s sign T0) / (1 + c w_s / T_s) where |T0| > T_s, in closed form. The energy
//! slipping dissipates, E' = T phi' >= 0, is a state too.

use super::super::elements::LaneProgram;
use super::super::lane::Lane;

pub struct TorqueLimiter<L: Lane> {
    pub spring: usize,
    a: usize,
    b: Option<usize>,
    s_a: L::Scalar,
    s_b: L::Scalar,
    k: L::Scalar,
    c: L::Scalar,
    slip_torque: L::Scalar,
    inv_slip_torque: L::Scalar,
    smoothing: L::Scalar,
    /// c w_s and 1 / (1 + c w_s / T_s).
    c_smoothing: L::Scalar,
    inv_slip_gain: L::Scalar,
}

/// What the limiter hands the kernel: the torque it carries and the rates of its two states.
#[derive(Clone, Copy)]
pub struct Slip<L> {
    pub torque: L,
    pub slip_rate: L,
    pub power: L,
}

impl<L: Lane> TorqueLimiter<L> {
    pub fn new(p: &LaneProgram, i: usize) -> Self {
        let f = L::constant;
        let t = &p.torque_limiters[i];
        let s = &p.springs[t.spring as usize];
        let (ts, ws, c) = (t.slip_torque_nm, t.smoothing_speed_radps, s.damping);
        TorqueLimiter {
            spring: t.spring as usize,
            a: s.a as usize,
            b: (s.b != super::super::elements::GROUND).then_some(s.b as usize),
            s_a: f(s.s_a),
            s_b: f(s.s_b),
            k: f(s.stiffness),
            c: f(c),
            slip_torque: f(ts),
            inv_slip_torque: f(1.0 / ts),
            smoothing: f(ws),
            c_smoothing: f(c * ws),
            inv_slip_gain: f(1.0 / (1.0 + c * ws / ts)),
        }
    }

    /// The torque through spring and clutch at slip angle `phi`, applied to `q` as the spring's
    /// load would be.
    #[inline(always)]
    pub fn load(&self, psi: &[L], psid: &[L], phi: L, q: &mut [L]) -> Slip<L> {
        let s = L::splat;
        let (sa, sb) = (s(self.s_a), s(self.s_b));
        let (stretch, rate) = match self.b {
            Some(b) => (
                sa * psi[self.a] - sb * psi[b],
                sa * psid[self.a] - sb * psid[b],
            ),
            None => (sa * psi[self.a], sa * psid[self.a]),
        };
        let slip = slip_law(
            s(self.k) * (stretch - phi) + s(self.c) * rate,
            s(self.slip_torque),
            s(self.inv_slip_torque),
            s(self.smoothing),
            s(self.c_smoothing),
            s(self.inv_slip_gain),
        );
        if let Some(b) = self.b {
            q[b] = q[b] + sb * slip.torque;
        }
        q[self.a] = q[self.a] - sa * slip.torque;
        slip
    }
}

/// The clutch's law from the stuck torque `t0` (see the module's comment).
#[inline(always)]
pub fn slip_law<L: Lane>(
    t0: L,
    slip_torque: L,
    inv_slip_torque: L,
    smoothing: L,
    c_smoothing: L,
    inv_slip_gain: L,
) -> Slip<L> {
    let sign = L::select(t0.gt(L::zero()), L::one(), -L::one());
    let slipping = t0.abs().gt(slip_torque);
    let torque = L::select(slipping, (t0 + c_smoothing * sign) * inv_slip_gain, t0);
    let slip_rate = L::select(
        slipping,
        smoothing * (torque * inv_slip_torque - sign),
        L::zero(),
    );
    Slip {
        torque,
        slip_rate,
        power: torque * slip_rate,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law(t0: f64, ts: f64, ws: f64, c: f64) -> Slip<f64> {
        slip_law(t0, ts, 1.0 / ts, ws, c * ws, 1.0 / (1.0 + c * ws / ts))
    }

    /// Below the slip torque the clutch holds; at and above it the torque it carries is
    /// T_s (1 + phi' / w_s) and the spring's equation T = T0 - c phi' holds (closed form, to
    /// f64 rounding: 1e-12 relative).
    #[test]
    fn the_clutch_holds_below_the_slip_torque_and_slips_above() {
        let (ts, ws, c) = (60.0e3, 10.0, 2.0e3);
        for t0 in [-59.9e3, -1.0e3, 0.0, 30.0e3, 59.999e3, 60.0e3] {
            let s = law(t0, ts, ws, c);
            assert_eq!((s.torque, s.slip_rate), (t0, 0.0), "{t0}");
        }
        for t0 in [60.5e3, 90.0e3, -75.0e3, 4.0e5] {
            let s = law(t0, ts, ws, c);
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
            assert!(s.slip_rate * t0 > 0.0, "slips the way the torque pulls");
            assert!(
                rel(s.torque.abs(), ts * (1.0 + s.slip_rate.abs() / ws)) < 1e-12,
                "{t0}"
            );
            assert!(rel(s.torque, t0 - c * s.slip_rate) < 1e-12, "{t0}");
            assert!(s.power > 0.0);
        }
    }
}
