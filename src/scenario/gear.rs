//! Involute gear geometry from a stage's data (ISO 21771): what validation checks of a stage and
//! what the assembly builds its meshes from.

/// Base radius of a gear: pitch radius m_n z / (2 cos beta) times cos of the transverse pressure
/// angle, tan(alpha_t) = tan(alpha_n) / cos(beta).
pub fn base_radius(
    normal_module_m: f64,
    teeth: u32,
    pressure_angle_deg: f64,
    helix_angle_deg: f64,
) -> f64 {
    let (alpha_t, _) = transverse_angles(pressure_angle_deg, helix_angle_deg);
    normal_module_m * teeth as f64 / (2.0 * helix_angle_deg.to_radians().cos()) * alpha_t.cos()
}

/// The transverse pressure angle, tan(alpha_t) = tan(alpha_n) / cos(beta), and the base helix
/// angle, tan(beta_b) = tan(beta) cos(alpha_t), in radians.
pub fn transverse_angles(pressure_angle_deg: f64, helix_angle_deg: f64) -> (f64, f64) {
    let beta = helix_angle_deg.to_radians();
    let alpha_t = (pressure_angle_deg.to_radians().tan() / beta.cos()).atan();
    (alpha_t, (beta.tan() * alpha_t.cos()).atan())
}

/// The involute function, inv(a) = tan(a) - a.
fn involute(a: f64) -> f64 {
    a.tan() - a
}

/// A gear pair as its stage gives it: what its contact ratios and its mesh stiffness
/// (model::mesh_stiffness) follow from. Gear 1 is the pinion of an external pair (the one with
/// fewer teeth) and the planet of a ring mesh; gear 2 the wheel, or the ring (internal teeth).
#[derive(Debug, Clone, PartialEq)]
pub struct GearPair {
    pub teeth: [u32; 2],
    pub internal: bool,
    pub normal_module_m: f64,
    pub pressure_angle_deg: f64,
    pub helix_angle_deg: f64,
    pub face_width_m: f64,
    /// Profile shift coefficients x1, x2 (an internal gear's is zero: planetary stages give none).
    pub profile_shift: [f64; 2],
    /// Tip height over the reference circle, h_a / m_n (no tip shortening).
    pub addendum_coefficient: f64,
    /// The working centre distance where the stage gives it (a planetary stage's planet orbit);
    /// absent, it follows from the profile shifts (an external pair).
    pub centre_distance_m: Option<f64>,
}

/// A gear pair's transverse geometry at its working centre distance (ISO 21771).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairGeometry {
    pub working_centre_distance_m: f64,
    /// Working transverse pressure angle alpha_wt, rad.
    pub working_pressure_angle_rad: f64,
    /// Transverse base pitch p_bt = pi m_n cos(alpha_t) / cos(beta), m.
    pub base_pitch_m: f64,
    /// Length of the path of contact from the pitch point to its end at gear 1's tip, and to its
    /// end at gear 2's tip, m: their sum over the base pitch is the transverse contact ratio.
    pub tip_paths_m: [f64; 2],
    /// Overlap ratio eps_beta = b sin(beta) / (pi m_n).
    pub overlap_ratio: f64,
    /// Virtual numbers of teeth z_n = z / (cos^2(beta_b) cos(beta)) (ISO 6336-1), an internal
    /// gear's infinite.
    pub virtual_teeth: [f64; 2],
}

impl PairGeometry {
    /// Transverse contact ratio eps_alpha: mean number of tooth pairs in contact in a face slice.
    pub fn transverse_contact_ratio(&self) -> f64 {
        (self.tip_paths_m[0] + self.tip_paths_m[1]) / self.base_pitch_m
    }
}

impl GearPair {
    /// The pair's geometry, or what makes it unusable (no working pressure angle, a tip that
    /// reaches past the other gear's base circle, a contact ratio below one).
    pub fn geometry(&self) -> Result<PairGeometry, String> {
        let m = self.normal_module_m;
        let beta = self.helix_angle_deg.to_radians();
        let alpha_n = self.pressure_angle_deg.to_radians();
        let (alpha_t, beta_b) = transverse_angles(self.pressure_angle_deg, self.helix_angle_deg);
        let [z1, z2] = self.teeth.map(|z| z as f64);
        let r = [z1, z2].map(|z| m * z / (2.0 * beta.cos()));
        let rb = self
            .teeth
            .map(|z| base_radius(m, z, self.pressure_angle_deg, self.helix_angle_deg));
        let [x1, x2] = self.profile_shift;
        // Rolling on base circles that turn the same way (internal) their distance is a
        // difference.
        let rb_sum = if self.internal {
            rb[1] - rb[0]
        } else {
            rb[0] + rb[1]
        };
        let (a_w, alpha_wt) = match self.centre_distance_m {
            Some(a_w) => {
                if !(a_w > rb_sum) {
                    return Err(format!(
                        "the centre distance {a_w} m is not beyond the base radii's {} ({rb_sum:.5} m), so the teeth have no working pressure angle",
                        if self.internal { "difference" } else { "sum" }
                    ));
                }
                (a_w, (rb_sum / a_w).acos())
            }
            None => {
                if self.internal {
                    return Err("an internal pair needs its centre distance".into());
                }
                // inv(alpha_wt) = inv(alpha_t) + 2 (x1 + x2) tan(alpha_n) / (z1 + z2), solved
                // by Newton's method: inv is convex and increasing on (0, pi/2).
                let target = involute(alpha_t) + 2.0 * (x1 + x2) * alpha_n.tan() / (z1 + z2);
                if !(target > 0.0) {
                    return Err(format!(
                        "profile shifts summing to {} leave no working pressure angle",
                        x1 + x2
                    ));
                }
                let mut a = alpha_t;
                for _ in 0..60 {
                    let step = (involute(a) - target) / a.tan().powi(2);
                    a = (a - step).clamp(1e-6, 1.5);
                    if step.abs() < 1e-15 {
                        break;
                    }
                }
                (rb_sum / a.cos(), a)
            }
        };
        let h = self.addendum_coefficient;
        let tan_w = alpha_wt.tan();
        // Gear 1's tip, and gear 2's: an internal gear's tip circle lies inside its reference
        // circle.
        let ra1 = r[0] + m * (h + x1);
        let g1 = (ra1 * ra1 - rb[0] * rb[0]).sqrt() - rb[0] * tan_w;
        let g2 = if self.internal {
            let ra2 = r[1] - m * (h - x2);
            if !(ra2 > rb[1]) {
                return Err(format!(
                    "the ring's tip circle ({:.5} m) lies inside its base circle ({:.5} m)",
                    ra2, rb[1]
                ));
            }
            rb[1] * tan_w - (ra2 * ra2 - rb[1] * rb[1]).sqrt()
        } else {
            let ra2 = r[1] + m * (h + x2);
            (ra2 * ra2 - rb[1] * rb[1]).sqrt() - rb[1] * tan_w
        };
        // Beyond the tangent point of the other gear's base circle the tip would cut into
        // that gear's flank below its involute (interference). A ring's base-circle tangent
        // point lies beyond the planet's on the same side of the pitch point, away from the
        // planet's tip side, so only the ring's tip is bounded there.
        let reach = if self.internal {
            [f64::INFINITY, rb[0] * tan_w]
        } else {
            [rb[1] * tan_w, rb[0] * tan_w]
        };
        for (i, (g, lim)) in [g1, g2].iter().zip(reach).enumerate() {
            if !(*g <= lim) {
                return Err(format!(
                    "gear {}'s tip reaches {:.3} mm past the pitch point, beyond the other gear's base circle at {:.3} mm: the teeth interfere",
                    i + 1,
                    g * 1e3,
                    lim * 1e3
                ));
            }
        }
        let base_pitch_m = std::f64::consts::PI * m * alpha_t.cos() / beta.cos();
        let zn = |z: f64| z / (beta_b.cos().powi(2) * beta.cos());
        let geometry = PairGeometry {
            working_centre_distance_m: a_w,
            working_pressure_angle_rad: alpha_wt,
            base_pitch_m,
            tip_paths_m: [g1, g2],
            overlap_ratio: self.face_width_m * beta.sin() / (std::f64::consts::PI * m),
            virtual_teeth: [zn(z1), if self.internal { f64::INFINITY } else { zn(z2) }],
        };
        if !(geometry.transverse_contact_ratio() >= 1.0) {
            return Err(format!(
                "its transverse contact ratio is {:.3}: fewer than one pair of teeth in contact",
                geometry.transverse_contact_ratio()
            ));
        }
        Ok(geometry)
    }
}
