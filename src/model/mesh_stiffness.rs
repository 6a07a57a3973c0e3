//! A mesh's stiffness from its gear geometry: the mean by ISO 6336-1 (method B: the single
//! stiffness c' of a tooth pair and the mesh stiffness c_gamma_alpha per unit face width), and
//! its variation over a mesh cycle as the number of tooth pairs in contact changes, expanded in
//! the harmonics that the mesh law carries.
//!
//! The variation: in one face slice n pairs in contact are taken to be as stiff as
//! c' (0.75 n + 0.25). That is ISO 6336-1's own mean, c_gamma_alpha = c' (0.75 eps_alpha +
//! 0.25), read slice by slice: one pair in single contact near the pitch point carries c' (its
//! maximum), two pairs near the ends of their paths 1.75 c', and the time average over a cycle
//! in which the count is n or n + 1 is c_gamma_alpha for every eps_alpha. The profile is
//! rectangular (a pair's stiffness along its path is not resolved). A helical mesh is a stack of
//! such slices, each turned on by its share of the overlap: the stiffness is the slice profile
//! averaged over eps_beta base pitches, which scales harmonic h by sinc(h eps_beta), so that an
//! integer overlap ratio leaves no fluctuation at all.
//!
//! Mesh phase: phi = 0 when a pair passes the pitch point in the middle of the face width; phi
//! grows as the pair runs toward the end of its path at gear 1's tip.

use crate::program::MAX_STIFFNESS_HARMONICS;
use crate::scenario::gear::{GearPair, PairGeometry};
use std::f64::consts::PI;

/// ISO 6336-1's factors on the theoretical single stiffness, as this module takes them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessFactors {
    /// Theoretical correction factor C_M = 0.8 (solid gears).
    pub correction: f64,
    /// Gear blank factor C_R = 1 (solid blanks; a webbed or thin-rimmed gear is softer).
    pub blank: f64,
    /// Basic rack factor C_B = [1 + 0.5 (1.2 - h_fP / m_n)] [1 - 0.02 (20 deg - alpha_n)].
    pub basic_rack: f64,
}

impl StiffnessFactors {
    /// The factors for a solid gear cut by a basic rack of dedendum `dedendum_coefficient`
    /// (h_fP / m_n) and the pressure angle of its stage.
    pub fn solid(dedendum_coefficient: f64, pressure_angle_deg: f64) -> Self {
        StiffnessFactors {
            correction: 0.8,
            blank: 1.0,
            basic_rack: (1.0 + 0.5 * (1.2 - dedendum_coefficient))
                * (1.0 - 0.02 * (20.0 - pressure_angle_deg)),
        }
    }
}

/// A mesh's stiffness as its geometry gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshStiffness {
    pub geometry: PairGeometry,
    pub factors: StiffnessFactors,
    /// c', the single stiffness of one tooth pair, N/(mm um).
    pub single_stiffness: f64,
    /// c_gamma_alpha, the mean mesh stiffness per unit face width, N/(mm um).
    pub mean_stiffness_per_width: f64,
    /// The mean mesh stiffness c_gamma_alpha b, N/m.
    pub mean_npm: f64,
    /// Harmonics h = 1..=MAX_STIFFNESS_HARMONICS of the mesh phase as fractions of the mean:
    /// k(phi) = mean (1 + sum_h s_h sin(h phi) + c_h cos(h phi)), as (s_h, c_h).
    pub harmonics: [(f64, f64); MAX_STIFFNESS_HARMONICS],
}

/// ISO 6336-1 method B, eq. for q': the coefficients C1 to C9, mm um / N.
const Q_COEFFICIENTS: [f64; 9] = [
    0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182,
];

/// The theoretical single stiffness c'_th = 1 / q', N/(mm um), from the virtual numbers of teeth
/// and the profile shifts; an internal gear's virtual number is infinite (its terms vanish).
pub fn theoretical_single_stiffness(virtual_teeth: [f64; 2], profile_shift: [f64; 2]) -> f64 {
    let c = Q_COEFFICIENTS;
    let [zn1, zn2] = virtual_teeth;
    let [x1, x2] = profile_shift;
    let q = c[0]
        + c[1] / zn1
        + c[2] / zn2
        + c[3] * x1
        + c[4] * x1 / zn1
        + c[5] * x2
        + c[6] * x2 / zn2
        + c[7] * x1 * x1
        + c[8] * x2 * x2;
    1.0 / q
}

/// The mesh stiffness of `pair`, whose geometry validation has accepted.
pub fn mesh_stiffness(
    pair: &GearPair,
    geometry: PairGeometry,
    dedendum_coefficient: f64,
) -> MeshStiffness {
    let factors = StiffnessFactors::solid(dedendum_coefficient, pair.pressure_angle_deg);
    let single = theoretical_single_stiffness(geometry.virtual_teeth, pair.profile_shift)
        * factors.correction
        * factors.blank
        * factors.basic_rack
        * pair.helix_angle_deg.to_radians().cos();
    let eps_alpha = geometry.transverse_contact_ratio();
    let per_width = single * (0.75 * eps_alpha + 0.25);
    // N/(mm um) times mm is N/um.
    let mean_npm = per_width * pair.face_width_m * 1e3 * 1e6;
    MeshStiffness {
        geometry,
        factors,
        single_stiffness: single,
        mean_stiffness_per_width: per_width,
        mean_npm,
        harmonics: profile_harmonics(&geometry),
    }
}

/// Pairs in contact in the middle face slice at mesh phase `phi`: the pairs sit one base pitch
/// apart, and one is in contact while it is between the ends of the path, the stretch from
/// gear 2's tip end (behind the pitch point) to gear 1's tip end (ahead of it).
pub fn pairs_in_contact(geometry: &PairGeometry, phi: f64) -> u32 {
    let [g1, g2] = geometry.tip_paths_m.map(|g| g / geometry.base_pitch_m);
    let u = phi / (2.0 * PI);
    // Pair k sits at u + k base pitches from the pitch point.
    let first = (-g2 - u).ceil() as i64;
    let last = (g1 - u).floor() as i64;
    (last - first + 1).max(0) as u32
}

/// Stiffness per unit face width of one face slice with `pairs` pairs in contact, in units of
/// the single stiffness c'.
pub fn slice_stiffness(pairs: u32) -> f64 {
    0.75 * pairs as f64 + 0.25
}

/// The harmonics of the slice profile, averaged over the overlap, as fractions of the mean.
/// The count of pairs in contact is the periodic indicator of the path [-g2, g1] (in base
/// pitches, length eps_alpha): eps_alpha + sum_h (2 / (pi h)) sin(pi h eps_alpha)
/// cos(h (phi - psi)), psi = pi (g1 - g2) the phase of the path's centre; the face slices,
/// spread evenly over eps_beta base pitches about the middle one, multiply harmonic h by
/// sinc(h eps_beta).
fn profile_harmonics(g: &PairGeometry) -> [(f64, f64); MAX_STIFFNESS_HARMONICS] {
    let eps_alpha = g.transverse_contact_ratio();
    let [g1, g2] = g.tip_paths_m.map(|x| x / g.base_pitch_m);
    let psi = PI * (g1 - g2);
    let mean = slice_stiffness(0) + 0.75 * eps_alpha;
    let mut out = [(0.0, 0.0); MAX_STIFFNESS_HARMONICS];
    for (i, o) in out.iter_mut().enumerate() {
        let h = (i + 1) as f64;
        let overlap = sinc(h * g.overlap_ratio);
        let amplitude = 0.75 * 2.0 / (PI * h) * (PI * h * eps_alpha).sin() * overlap / mean;
        *o = (amplitude * (h * psi).sin(), amplitude * (h * psi).cos());
    }
    out
}

/// sin(pi x) / (pi x), 1 at 0.
fn sinc(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        (PI * x).sin() / (PI * x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO/TR 6336-30:2017 example 1 as reference/fatigue_methods.md 6.5 transcribes it:
    /// m_n 8 mm, alpha_n 20 deg, z 17/103, b 100 mm, x 0.145/0, beta 15.8 deg, a 500 mm.
    fn example_1() -> GearPair {
        GearPair {
            teeth: [17, 103],
            internal: false,
            normal_module_m: 0.008,
            pressure_angle_deg: 20.0,
            helix_angle_deg: 15.8,
            face_width_m: 0.1,
            profile_shift: [0.145, 0.0],
            addendum_coefficient: 1.0,
            centre_distance_m: Some(0.5),
        }
    }

    #[test]
    fn single_stiffness_of_iso_tr_6336_30_example_1() {
        let pair = example_1();
        let g = pair.geometry().unwrap();
        // The example's virtual numbers of teeth, printed to 3 decimals.
        assert!(
            (g.virtual_teeth[0] - 18.905).abs() < 5e-4,
            "{:?}",
            g.virtual_teeth
        );
        assert!(
            (g.virtual_teeth[1] - 114.543).abs() < 5e-4,
            "{:?}",
            g.virtual_teeth
        );
        // Its c' = 12.37047 N/(mm um) with a basic rack of dedendum 1.4 m_n (C_B = 0.9): to
        // the example's 7 digits.
        let s = mesh_stiffness(&pair, g, 1.4);
        assert!((s.factors.basic_rack - 0.9).abs() < 1e-12);
        assert!(
            (s.single_stiffness / 12.37047 - 1.0).abs() < 1e-6,
            "c' {}",
            s.single_stiffness
        );
        // Its c_gamma_alpha = 17.46485 N/(mm um): eps_alpha here comes from tips of
        // (1 + x) m_n over the reference circle, which the example does not print; 2e-4 is
        // a tip diameter 0.01 mm off (the example's tips are rounded to 0.1 mm or shortened).
        assert!(
            (s.mean_stiffness_per_width / 17.46485 - 1.0).abs() < 2e-4,
            "c_gamma_alpha {}",
            s.mean_stiffness_per_width
        );
    }

    /// A spur pair whose tips give eps_alpha = 1.6 exactly: module 1, 20 and 40 teeth, the
    /// addendum solved for it.
    fn spur_with_contact_ratio(eps: f64) -> (GearPair, PairGeometry) {
        let mut pair = GearPair {
            teeth: [20, 40],
            internal: false,
            normal_module_m: 0.001,
            pressure_angle_deg: 20.0,
            helix_angle_deg: 0.0,
            face_width_m: 0.02,
            profile_shift: [0.0, 0.0],
            addendum_coefficient: 1.0,
            centre_distance_m: None,
        };
        // eps grows with the addendum: bisect.
        let (mut lo, mut hi) = (0.5, 1.2);
        for _ in 0..200 {
            pair.addendum_coefficient = 0.5 * (lo + hi);
            let e = pair.geometry().unwrap().transverse_contact_ratio();
            if e < eps {
                lo = pair.addendum_coefficient;
            } else {
                hi = pair.addendum_coefficient;
            }
        }
        let g = pair.geometry().unwrap();
        assert!((g.transverse_contact_ratio() - eps).abs() < 1e-12);
        (pair, g)
    }

    #[test]
    fn spur_pair_alternates_single_and_double_contact_about_iso_mean() {
        let (pair, g) = spur_with_contact_ratio(1.6);
        let s = mesh_stiffness(&pair, g, 1.25);
        // Brute force over one mesh cycle: one or two pairs, two for 60 % of the cycle, and
        // the mean of c' (0.75 n + 0.25) equals ISO 6336-1's c_gamma_alpha = c' (0.75 x 1.6
        // + 0.25). The midpoint rule on a profile with two jumps of 0.75 c' errs by at most
        // 2 x 0.75 / N of the mean: 4e-7 at N = 2^22, inside the 1e-6 asked.
        let n = 1usize << 22;
        let (mut sum, mut double, mut other) = (0.0, 0usize, 0usize);
        for i in 0..n {
            let phi = 2.0 * PI * (i as f64 + 0.5) / n as f64;
            let pairs = pairs_in_contact(&g, phi);
            match pairs {
                2 => double += 1,
                1 => {}
                _ => other += 1,
            }
            sum += s.single_stiffness * slice_stiffness(pairs);
        }
        assert_eq!(other, 0, "only single and double contact at eps_alpha 1.6");
        assert!((double as f64 / n as f64 - 0.6).abs() < 1e-6);
        let mean = sum / n as f64;
        let iso = s.single_stiffness * (0.75 * 1.6 + 0.25);
        assert!((mean / iso - 1.0).abs() < 1e-6, "{mean} against {iso}");
        assert!((s.mean_stiffness_per_width / iso - 1.0).abs() < 1e-12);
        // Single contact at c', double at 1.75 c'.
        assert_eq!(slice_stiffness(1), 1.0);
        assert_eq!(slice_stiffness(2), 1.75);
    }

    /// The closed-form harmonics against a brute-force Fourier projection of the profile,
    /// helical slices summed one by one across the face.
    fn brute_force_harmonics(g: &PairGeometry, slices: usize, n: usize) -> Vec<(f64, f64)> {
        let mut acc = vec![(0.0, 0.0); MAX_STIFFNESS_HARMONICS];
        let mut mean = 0.0;
        for i in 0..n {
            let phi = 2.0 * PI * (i as f64 + 0.5) / n as f64;
            let mut k = 0.0;
            for j in 0..slices {
                // Slice j's pairs pass the pitch point this many base pitches ahead of the
                // middle slice's.
                let shift = g.overlap_ratio * ((j as f64 + 0.5) / slices as f64 - 0.5);
                k += slice_stiffness(pairs_in_contact(g, phi + 2.0 * PI * shift));
            }
            k /= slices as f64;
            mean += k;
            for (h, a) in acc.iter_mut().enumerate() {
                let o = (h + 1) as f64;
                a.0 += k * (o * phi).sin();
                a.1 += k * (o * phi).cos();
            }
        }
        mean /= n as f64;
        acc.iter()
            .map(|(s, c)| (2.0 * s / n as f64 / mean, 2.0 * c / n as f64 / mean))
            .collect()
    }

    #[test]
    fn harmonics_agree_with_a_brute_force_projection() {
        let (pair, g) = spur_with_contact_ratio(1.6);
        let spur = mesh_stiffness(&pair, g, 1.25);
        // Spur: one slice. The rectangle's jumps make the midpoint rule's projection err by
        // about 1 / N: 2e-5 at N = 2^16 against amplitudes of 0.1.
        let b = brute_force_harmonics(&g, 1, 1 << 16);
        for (h, (c, f)) in spur.harmonics.iter().zip(&b).enumerate() {
            assert!(
                (c.0 - f.0).abs() < 2e-5 && (c.1 - f.1).abs() < 2e-5,
                "h {h}: {c:?} {f:?}"
            );
        }
        // The first harmonic of the rectangle is 0.75 (2/pi) sin(1.6 pi) / 1.45 of the mean.
        let a1 = spur.harmonics[0].0.hypot(spur.harmonics[0].1);
        assert!((a1 - 0.75 * 2.0 / PI * (1.6 * PI).sin().abs() / 1.45).abs() < 1e-12);
        // Helical, a non-integer overlap: 400 slices average the slice profile with a step
        // of 1/400 of the overlap, which errs by about the square of it against the sinc.
        let mut helical = pair.clone();
        helical.helix_angle_deg = 12.0;
        helical.face_width_m = 0.0052;
        let gh = helical.geometry().unwrap();
        let h = mesh_stiffness(&helical, gh, 1.25);
        assert!(gh.overlap_ratio > 0.3 && gh.overlap_ratio < 0.4);
        let b = brute_force_harmonics(&gh, 400, 1 << 14);
        for (i, (c, f)) in h.harmonics.iter().zip(&b).enumerate() {
            assert!(
                (c.0 - f.0).abs() < 2e-4 && (c.1 - f.1).abs() < 2e-4,
                "h {i}: {c:?} {f:?}"
            );
        }
    }

    #[test]
    fn an_integer_overlap_ratio_leaves_almost_no_fluctuation() {
        // Helical, 15 deg, the face width chosen for eps_beta = 2 exactly.
        let (mut pair, _) = spur_with_contact_ratio(1.6);
        pair.helix_angle_deg = 15.0;
        pair.face_width_m = 2.0 * PI * pair.normal_module_m / 15f64.to_radians().sin();
        let g = pair.geometry().unwrap();
        assert!((g.overlap_ratio - 2.0).abs() < 1e-12);
        let s = mesh_stiffness(&pair, g, 1.25);
        let a1 = s.harmonics[0].0.hypot(s.harmonics[0].1);
        assert!(a1 < 0.01, "first harmonic {a1} of the mean");
        // Brute force, slice by slice (400 across the face): the profile is flat to the
        // slicing's resolution, 1/400 of a pair's 0.75 c' step over the mean.
        let b = brute_force_harmonics(&g, 400, 1 << 14);
        let f1 = b[0].0.hypot(b[0].1);
        assert!(f1 < 0.01, "brute-force first harmonic {f1}");
        // And the same pair with eps_beta = 1.5 fluctuates: sinc(1.5) = -0.21 of the spur's.
        pair.face_width_m *= 0.75;
        let g = pair.geometry().unwrap();
        let s15 = mesh_stiffness(&pair, g, 1.25);
        assert!(s15.harmonics[0].0.hypot(s15.harmonics[0].1) > 0.02);
    }

    #[test]
    fn an_internal_pair_has_a_ring_with_infinite_virtual_teeth() {
        // A planet of 39 teeth in a ring of 102 at the standard centre distance.
        let pair = GearPair {
            teeth: [39, 102],
            internal: true,
            normal_module_m: 0.016,
            pressure_angle_deg: 20.0,
            helix_angle_deg: 0.0,
            face_width_m: 0.3,
            profile_shift: [0.0, 0.0],
            addendum_coefficient: 1.0,
            centre_distance_m: Some(0.016 * (102.0 - 39.0) / 2.0),
        };
        let g = pair.geometry().unwrap();
        assert!(g.virtual_teeth[1].is_infinite());
        // At the standard centre distance alpha_wt is the profile's own 20 deg.
        assert!((g.working_pressure_angle_rad - 20f64.to_radians()).abs() < 1e-6);
        // Closed form of the internal path: sqrt(ra1^2 - rb1^2) - sqrt(ra2^2 - rb2^2)
        // + a sin(alpha_w).
        let (r1, r2) = (0.016 * 39.0 / 2.0, 0.016 * 102.0 / 2.0);
        let c = 20f64.to_radians().cos();
        let (ra1, ra2) = (r1 + 0.016, r2 - 0.016);
        let path = (ra1 * ra1 - (r1 * c).powi(2)).sqrt() - (ra2 * ra2 - (r2 * c).powi(2)).sqrt()
            + (r2 - r1) * 20f64.to_radians().sin();
        let eps = path / (PI * 0.016 * c);
        assert!(
            (g.transverse_contact_ratio() - eps).abs() < 1e-6,
            "{} {eps}",
            g.transverse_contact_ratio()
        );
    }
}
