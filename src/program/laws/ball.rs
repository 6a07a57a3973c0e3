//! Hertzian ball bearings under a gear (paper 000): the balls' contacts in a turning cage.

use super::super::elements::LaneProgram;
use super::super::lane::Lane;

/// A ball bearing: its gear's x and y DOFs and support springs, the cage's phase group, each
/// ball's (cos, sin) of its place in the cage, contact stiffness and clearance.
pub struct Ball<L: Lane> {
    pub x: usize,
    pub y: usize,
    pub springs: [usize; 2],
    pub group: usize,
    places: Vec<(L::Scalar, L::Scalar)>,
    k: L::Scalar,
    clearance: L::Scalar,
}

impl<L: Lane> Ball<L> {
    pub fn new(p: &LaneProgram, i: usize) -> Self {
        let f = L::constant;
        let b = &p.ball_bearings[i];
        Ball {
            x: p.springs[b.springs[0] as usize].a as usize,
            y: p.springs[b.springs[1] as usize].a as usize,
            springs: b.springs.map(|s| s as usize),
            group: b.phase_group as usize,
            places: (0..b.n_balls)
                .map(|j| {
                    let a = std::f64::consts::TAU * j as f64 / b.n_balls as f64;
                    (f(a.cos()), f(a.sin()))
                })
                .collect(),
            k: f(b.contact_stiffness),
            clearance: f(b.radial_clearance_m),
        }
    }

    /// The support's load (x, y) from the gear centre at (x, y) and the cage angle's (cos, sin).
    #[inline(always)]
    pub fn load(&self, x: L, y: L, cage: (L, L)) -> (L, L) {
        ball_contacts(
            x,
            y,
            cage,
            &self.places,
            L::splat(self.k),
            L::splat(self.clearance),
        )
    }
}

/// The balls' Hertzian contact forces on a gear centre at (x, y), as the support's load (the
/// force on the gear is its negative): sum over balls of k delta^1.5 (cos, sin) theta_j where
/// delta = x cos theta_j + y sin theta_j - clearance > 0. `balls` holds each ball's (cos, sin)
/// of its place in the cage, 2 pi j / n; the cage angle comes as its cosine and sine.
#[inline(always)]
pub fn ball_contacts<L: Lane>(
    x: L,
    y: L,
    cage: (L, L),
    balls: &[(L::Scalar, L::Scalar)],
    k: L,
    clearance: L,
) -> (L, L) {
    let (cc, sc) = cage;
    let (mut lx, mut ly) = (L::zero(), L::zero());
    for &(cj, sj) in balls {
        let (cj, sj) = (L::splat(cj), L::splat(sj));
        let (c, s) = (cc * cj - sc * sj, sc * cj + cc * sj);
        let d = (x * c + y * s - clearance).max(L::zero());
        let f = k * d * d.sqrt();
        lx = lx + f * c;
        ly = ly + f * s;
    }
    (lx, ly)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stribeck: a radially loaded ball bearing without clearance carries F_r = Z Q_max / 4.37,
    /// Q_max = k delta^1.5 the load on the ball under the load line (Harris, Rolling Bearing
    /// Analysis; 4.37 is 2 pi / int_{-pi/2}^{pi/2} cos^2.5 = 2 pi Gamma(2.25) / (sqrt(pi)
    /// Gamma(1.75)) = 4.3700). With 360 balls the sum is that integral to 1e-6; Stribeck's
    /// constant is given to 3 significant digits, so the tolerance is half its last digit,
    /// 0.005 / 4.37 = 1.2e-3.
    #[test]
    fn ball_contacts_give_stribecks_load() {
        let n = 360;
        let balls: Vec<(f64, f64)> = (0..n)
            .map(|j| {
                let a = std::f64::consts::TAU * j as f64 / n as f64;
                (a.cos(), a.sin())
            })
            .collect();
        let (k, delta) = (1.0e10, 2.0e-5);
        // Displaced along y: the load line is y, and no net x force by symmetry.
        let (lx, ly) = ball_contacts::<f64>(0.0, delta, (1.0, 0.0), &balls, k, 0.0);
        let q_max = k * delta.powf(1.5);
        assert!(lx.abs() < 1e-9 * ly, "{lx}");
        let ratio = n as f64 * q_max / ly;
        assert!((ratio - 4.37).abs() < 0.005, "Z Q_max / F_r = {ratio}");
        // The same load whichever way the cage has turned, to the discreteness of 360 balls.
        let turned = std::f64::consts::TAU / n as f64 * 0.37;
        let (_, ly2) =
            ball_contacts::<f64>(0.0, delta, (turned.cos(), turned.sin()), &balls, k, 0.0);
        assert!((ly2 / ly - 1.0).abs() < 1e-5);
        // With clearance c the balls meet the race only beyond it: no load within it.
        let (lx0, ly0) = ball_contacts::<f64>(3.0e-6, -4.0e-6, (1.0, 0.0), &balls, k, 5.1e-6);
        assert_eq!((lx0, ly0), (0.0, 0.0));
    }
}
