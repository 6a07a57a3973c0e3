//! ISO 281 rolling-bearing rating life (reference/fatigue_methods.md section 3): L10 = (C/P)^p
//! million revolutions, p = 3 for ball and 10/3 for roller bearings; the equivalent load over a
//! duty cycle weighted by revolutions; and Miner's damage bin by bin, which gives the same life.

/// The life exponent of ISO 281.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BearingKind {
    Ball,
    Roller,
}

impl BearingKind {
    pub fn exponent(self) -> f64 {
        match self {
            BearingKind::Ball => 3.0,
            BearingKind::Roller => 10.0 / 3.0,
        }
    }
}

/// Basic rating life in revolutions at constant equivalent load `p` (same unit as `c`).
pub fn rating_life_revolutions(c: f64, p: f64, exponent: f64) -> f64 {
    1e6 * (c / p).powf(exponent)
}

/// L10h = 10^6 / (60 n) L10, with L10 in millions of revolutions and n in rpm.
pub fn rating_life_hours(life_revolutions: f64, rpm: f64) -> f64 {
    life_revolutions / (60.0 * rpm)
}

pub use crate::program::laws::bearing::equivalent_dynamic_load;

/// P_eq = (sum n_i P_i^p / sum n_i)^(1/p) over (load, revolutions) bins; |P| is used.
pub fn equivalent_load(bins: &[(f64, f64)], exponent: f64) -> f64 {
    let total: f64 = bins.iter().map(|(_, n)| n).sum();
    if total <= 0.0 {
        return 0.0;
    }
    let weighted: f64 = bins.iter().map(|(p, n)| n * p.abs().powf(exponent)).sum();
    (weighted / total).powf(1.0 / exponent)
}

/// Miner's damage sum_i n_i / L10(P_i): the revolutions in each bin over the life at its load.
pub fn miner_damage(bins: &[(f64, f64)], c: f64, exponent: f64) -> f64 {
    bins.iter()
        .filter(|(p, n)| *n > 0.0 && p.abs() > 0.0)
        .map(|(p, n)| n / rating_life_revolutions(c, p.abs(), exponent))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skf_catalogue_example() {
        // SKF 6309 deep-groove ball bearing, C = 55.3 kN, P = 10 kN, 3000 rpm: 169 million
        // revolutions and about 940 h (reference 6.4: 169.11 / 939.5).
        let l = rating_life_revolutions(55.3e3, 10e3, BearingKind::Ball.exponent());
        assert!((l / 1e6 - 169.11).abs() < 0.01, "{l}");
        assert!((rating_life_hours(l, 3000.0) - 939.5).abs() < 0.1);
    }

    #[test]
    fn duty_cycle_life_by_equivalent_load_equals_miner() {
        // Reference 6.4: P = 10/20/5 kN with revolution shares 0.5/0.2/0.3, C = 100 kN.
        let bins = [(10e3, 0.5), (20e3, 0.2), (5e3, 0.3)];
        for (p, pm, life) in [
            (3.0, 12.88157e3, 467.8363e6),
            (10.0 / 3.0, 13.23546e3, 846.3242e6),
        ] {
            let got = equivalent_load(&bins, p);
            // The reference quotes 7 digits.
            assert!((got / pm - 1.0).abs() < 1e-6, "P_m {got} vs {pm}");
            let by_peq = rating_life_revolutions(100e3, got, p);
            // Miner over one revolution of duty gives the damage per revolution: life = 1/D.
            let by_miner = 1.0 / miner_damage(&bins, 100e3, p);
            assert!(
                (by_peq / life - 1.0).abs() < 1e-6 && (by_miner / by_peq - 1.0).abs() < 1e-12,
                "{by_peq} {by_miner} {life}"
            );
        }
    }

    #[test]
    fn equivalent_dynamic_load_switches_at_e() {
        // INP-B spherical roller bearing (reference 3): e = 0.28, X/Y = 1/2.4 below, 0.67/3.6 above.
        let (low, high) = ((1.0, 2.4), (0.67, 3.6));
        assert_eq!(
            equivalent_dynamic_load(100.0, 20.0, 0.28, low, high),
            100.0 + 48.0
        );
        assert!(
            (equivalent_dynamic_load(100.0, 40.0, 0.28, low, high) - (67.0 + 144.0)).abs() < 1e-12
        );
        assert_eq!(equivalent_dynamic_load(100.0, 0.0, 0.28, low, high), 100.0);
    }
}
