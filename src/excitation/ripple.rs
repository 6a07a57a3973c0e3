//! Generator torque ripple: a design's harmonics of the electrical angle as per-lane coefficients.

use crate::program::{LaneInput, MAX_RIPPLE_HARMONICS};
use crate::scenario::{Design, RippleScaling};
use std::collections::BTreeMap;

/// A study's ripple orders, derived once from its designs when the model is assembled, in the
/// three senses its readers need.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RippleOrders {
    /// Every design's orders, ascending and distinct: the harmonics the kernel evaluates for
    /// every lane, each lane's coefficients in this order.
    pub study: Vec<u32>,
    /// Each design's own orders, ascending and distinct: the lines its spectra mark.
    by_design: BTreeMap<String, Vec<u32>>,
    /// The orders some design gives an amplitude, ascending and distinct: the Campbell check's
    /// excitations (a zero amplitude excites nothing).
    pub excited: Vec<u32>,
}

impl RippleOrders {
    pub fn of(designs: &BTreeMap<String, Design>) -> RippleOrders {
        let distinct = |mut v: Vec<u32>| {
            v.sort_unstable();
            v.dedup();
            v
        };
        let all = |keep: fn(&crate::scenario::RippleHarmonic) -> bool| {
            distinct(
                designs
                    .values()
                    .flat_map(|d| d.ripple.iter().filter(|h| keep(h)).map(|h| h.order))
                    .collect(),
            )
        };
        RippleOrders {
            study: all(|_| true),
            by_design: designs
                .iter()
                .map(|(name, d)| {
                    (
                        name.clone(),
                        distinct(d.ripple.iter().map(|h| h.order).collect()),
                    )
                })
                .collect(),
            excited: all(|h| h.amplitude_nm != 0.0),
        }
    }

    /// Design `name`'s orders; none for a design the study does not have.
    pub fn of_design(&self, name: &str) -> &[u32] {
        self.by_design.get(name).map_or(&[], Vec::as_slice)
    }
}

/// Writes the design's ripple into a lane: A cos(o theta_e + phi) = A cos(phi) cos(o theta_e)
/// - A sin(phi) sin(o theta_e).
pub fn fill_lane(design: &Design, orders: &[u32], lane: &mut LaneInput) {
    lane.ripple_cos_nm = [0.0; MAX_RIPPLE_HARMONICS];
    lane.ripple_sin_nm = [0.0; MAX_RIPPLE_HARMONICS];
    for h in &design.ripple {
        let j = orders
            .iter()
            .position(|&o| o == h.order)
            .expect("orders come from the designs");
        let phi = h.phase_deg.to_radians();
        lane.ripple_cos_nm[j] += h.amplitude_nm * phi.cos();
        lane.ripple_sin_nm[j] -= h.amplitude_nm * phi.sin();
    }
    lane.ripple_reference_torque_nm = match design.ripple_scaling {
        RippleScaling::Torque => design.reference_torque_nm,
        RippleScaling::Absolute => 0.0,
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Design, RippleHarmonic, RippleScaling};

    fn design(harmonics: &[(u32, f64)]) -> Design {
        Design {
            ripple: harmonics
                .iter()
                .map(|&(order, amplitude_nm)| RippleHarmonic {
                    order,
                    amplitude_nm,
                    phase_deg: 0.0,
                })
                .collect(),
            ripple_scaling: RippleScaling::Torque,
            reference_torque_nm: 1.0,
        }
    }

    #[test]
    fn the_orders_are_the_kernels_each_designs_and_the_excited_ones() {
        // Hand-built: B lists 12 twice and 6 with no amplitude; C has no ripple.
        let designs: BTreeMap<String, Design> = [
            ("A".to_string(), design(&[(24, 1.0), (6, 2.0)])),
            (
                "B".to_string(),
                design(&[(12, 1.0), (6, 0.0), (12, 3.0), (36, 0.0)]),
            ),
            ("C".to_string(), design(&[])),
        ]
        .into();
        let r = RippleOrders::of(&designs);
        assert_eq!(r.study, vec![6, 12, 24, 36]);
        assert_eq!(r.of_design("A"), &[6, 24]);
        assert_eq!(r.of_design("B"), &[6, 12, 36]);
        assert_eq!(r.of_design("C"), &[] as &[u32]);
        assert_eq!(r.of_design("D"), &[] as &[u32]);
        // 36 has no amplitude in any design; 6 has one in A.
        assert_eq!(r.excited, vec![6, 12, 24]);
    }
}
