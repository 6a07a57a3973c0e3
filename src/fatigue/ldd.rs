//! Equivalent loads from load-duration and load-revolution distributions, and ISO 6336 life
//! factors as S-N curves (reference/fatigue_methods.md sections 1 and 2). For gears and bearings
//! a damaging cycle is a tooth contact or an over-roll, so cycles are revolutions times contacts
//! per revolution, not time.

/// T_eq = (sum n_i T_i^p / sum n_i)^(1/p) with n_i the cycles of bin i; |T| is used.
pub fn equivalent_load(bins: &[(f64, f64)], exponent: f64) -> f64 {
    crate::fatigue::iso281::equivalent_load(bins, exponent)
}

/// Cycles of one tooth of a gear per bin: revolutions relative to its carrier times the contacts
/// per relative revolution (sun: one per planet; planet: one with the sun and one with the ring;
/// ring: one per planet; a parallel-stage gear: one).
pub fn tooth_cycles(relative_revolutions: f64, contacts_per_revolution: u32) -> f64 {
    relative_revolutions * contacts_per_revolution as f64
}

/// An ISO 6336 life-factor curve (Z_NT for pitting, Y_NT for root bending): the factor is
/// `static_factor` up to `n_static` cycles, falls as (n_knee / N)^finite_slope to 1 at the knee,
/// and beyond it either stays 1 (an endurance limit) or follows (n_knee / N)^beyond_slope (the
/// ISO reference line, 0.85 at 1e10 for Z_NT of case-hardened steel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LifeFactorCurve {
    pub static_factor: f64,
    pub n_static: f64,
    pub n_knee: f64,
    pub finite_slope: f64,
    pub beyond_slope: Option<f64>,
}

impl LifeFactorCurve {
    /// Where the ISO 6336 life-factor curves end: their lines beyond the knee are given to 1e10
    /// cycles (reference/fatigue_methods.md 2.3, "beyond knee (to 10^10)"). Damage from cycles to
    /// failure past this is the curve extrapolated, not the standard.
    pub const VALIDATED_TO_CYCLES: f64 = 1e10;

    /// Z_NT of case-hardened steel (Eh, IF), no pitting permitted.
    pub const PITTING_CASE_HARDENED: LifeFactorCurve = LifeFactorCurve {
        static_factor: 1.6,
        n_static: 1e5,
        n_knee: 5e7,
        finite_slope: 0.0756,
        beyond_slope: Some(0.0306),
    };
    /// Y_NT of case-hardened steel (Eh, IF).
    pub const ROOT_CASE_HARDENED: LifeFactorCurve = LifeFactorCurve {
        static_factor: 2.5,
        n_static: 1e3,
        n_knee: 3e6,
        finite_slope: 0.115,
        beyond_slope: Some(0.02),
    };

    /// The factor at N cycles.
    pub fn factor(&self, n: f64) -> f64 {
        let n = n.max(1.0);
        if n <= self.n_static {
            self.static_factor
        } else if n <= self.n_knee {
            (self.n_knee / n)
                .powf(self.finite_slope)
                .min(self.static_factor)
        } else {
            match self.beyond_slope {
                Some(b) => (self.n_knee / n).powf(b),
                None => 1.0,
            }
        }
    }

    /// Cycles to failure at a stress `ratio` of the endurance limit (sigma / sigma_lim): the
    /// inverse of `factor`. Infinite below the endurance limit, n_static above the static factor.
    pub fn cycles_to_failure(&self, ratio: f64) -> f64 {
        if ratio >= self.static_factor {
            self.n_static
        } else if ratio > 1.0 {
            self.n_knee * ratio.powf(-1.0 / self.finite_slope)
        } else {
            match self.beyond_slope {
                Some(b) if ratio > 0.0 => self.n_knee * ratio.powf(-1.0 / b),
                _ => f64::INFINITY,
            }
        }
    }

    /// The torque exponent of the finite-life line, log(N_knee / N_static) / log(static factor),
    /// halved for pitting, where stress goes as the square root of the load (ISO 6336-6 Table A.1).
    pub fn stress_exponent(&self) -> f64 {
        (self.n_knee / self.n_static).ln() / self.static_factor.ln()
    }
}

/// Miner's damage of (stress ratio, cycles) bins on a life-factor curve.
pub fn miner_damage(bins: &[(f64, f64)], curve: &LifeFactorCurve) -> f64 {
    bins.iter()
        .filter(|(_, n)| *n > 0.0)
        .map(|(r, n)| n / curve.cycles_to_failure(*r))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn revolution_weighting_differs_from_time_weighting_as_the_hand_example() {
        // Reference 6.3: 30 s at 1000 N m and 12 rpm, 10 s at 2000 N m and 6 rpm.
        let by_revs = [(1000.0, 6.0), (2000.0, 1.0)];
        let by_time = [(1000.0, 30.0), (2000.0, 10.0)];
        for (p, want) in [
            (3.0, 1259.9210),
            (10.0 / 3.0, 1283.3682),
            (6.61, 1503.4716),
            (8.738, 1603.2760),
        ] {
            // Quoted to 4 decimals.
            assert!(
                (equivalent_load(&by_revs, p) - want).abs() < 1e-4,
                "p {p}: {}",
                equivalent_load(&by_revs, p)
            );
        }
        assert!((equivalent_load(&by_time, 3.0) - 1401.0197).abs() < 1e-4);
    }

    #[test]
    fn constant_load_is_its_own_equivalent_for_every_exponent() {
        for p in [3.0, 6.611, 8.738, 17.035] {
            let t = equivalent_load(&[(4.2e4, 10.0), (4.2e4, 3.0), (4.2e4, 0.5)], p);
            assert!((t / 4.2e4 - 1.0).abs() < 1e-12, "{p}: {t}");
        }
    }

    #[test]
    fn life_factors_match_the_iso_tr_example() {
        // ISO/TR 6336-30 example 1: N_L = 1.08e9 and 1.783e8 give Z_NT = 0.910 and 0.962.
        let z = LifeFactorCurve::PITTING_CASE_HARDENED;
        assert!(
            (z.factor(1.08e9) - 0.910).abs() < 5e-4 && (z.factor(1.783e8) - 0.962).abs() < 5e-4
        );
        // ISO 6336-6 Table A.1: torque exponent 6.611 for pitting (half the stress exponent
        // 13.222) and 8.738 for the root of case-hardened steel, to 3 decimals.
        assert!((z.stress_exponent() / 2.0 - 6.611).abs() < 1e-3);
        assert!((LifeFactorCurve::ROOT_CASE_HARDENED.stress_exponent() - 8.738).abs() < 1e-3);
        // cycles_to_failure inverts factor on both lines.
        for n in [3e5, 4e6, 2e8, 5e9] {
            let r = z.factor(n);
            assert!((z.cycles_to_failure(r) / n - 1.0).abs() < 1e-9, "{n}");
        }
    }

    #[test]
    fn doubling_the_cycles_doubles_the_damage() {
        let curve = LifeFactorCurve::ROOT_CASE_HARDENED;
        let bins = [(1.3, 1e5), (0.9, 1e8)];
        let twice: Vec<(f64, f64)> = bins.iter().map(|(r, n)| (*r, 2.0 * n)).collect();
        let (d1, d2) = (miner_damage(&bins, &curve), miner_damage(&twice, &curve));
        assert!(d1 > 0.0 && (d2 / d1 - 2.0).abs() < 1e-12);
        // Planetary cycles follow the relative speed: a planet meshes twice per revolution
        // relative to its carrier, a sun once per planet.
        assert_eq!(tooth_cycles(100.0, 2), 200.0);
        assert_eq!(tooth_cycles(100.0, 3), 300.0);
    }
}
