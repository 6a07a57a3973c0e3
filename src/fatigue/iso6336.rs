//! ISO 6336 tooth stresses of a gear pair from the mesh force, and the life-factor curves of each
//! material class (reference/fatigue_methods.md 2.1 to 2.4). The dynamics are simulated, so the
//! application and dynamic factors K_A and K_v are 1: the load a bin holds is the dynamic load.

use super::ldd::LifeFactorCurve;
use crate::scenario::{BeyondKnee, GearFactors, GearMaterial};

/// The geometry the stresses need: the pinion is the smaller gear of an external pair and the
/// planet of an internal (ring) pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairGeometry {
    pub normal_module_m: f64,
    pub pressure_angle_deg: f64,
    pub helix_angle_deg: f64,
    pub face_width_m: f64,
    pub pinion_teeth: u32,
    pub wheel_teeth: u32,
    pub internal: bool,
}

impl PairGeometry {
    /// The geometry of one of the model's meshes.
    pub fn of(g: &crate::model::MeshGearing) -> Self {
        PairGeometry {
            normal_module_m: g.normal_module_m,
            pressure_angle_deg: g.pressure_angle_deg,
            helix_angle_deg: g.helix_angle_deg,
            face_width_m: g.face_width_m,
            pinion_teeth: g.gears[0].teeth,
            wheel_teeth: g.gears[1].teeth,
            internal: g.internal,
        }
    }

    fn beta(&self) -> f64 {
        self.helix_angle_deg.to_radians()
    }
    /// Transverse pressure angle, tan(alpha_t) = tan(alpha_n) / cos(beta).
    pub fn alpha_t(&self) -> f64 {
        (self.pressure_angle_deg.to_radians().tan() / self.beta().cos()).atan()
    }
    /// Reference (pitch) diameter of the pinion, m: z m_n / cos(beta).
    pub fn pinion_diameter_m(&self) -> f64 {
        self.pinion_teeth as f64 * self.normal_module_m / self.beta().cos()
    }
    /// Gear ratio u = z_wheel / z_pinion, negative for an internal pair (ISO 6336-2).
    pub fn ratio(&self) -> f64 {
        let u = self.wheel_teeth as f64 / self.pinion_teeth as f64;
        if self.internal {
            -u
        } else {
            u
        }
    }
    /// Tangential force at the reference circle from the force along the transverse line of
    /// action (the simulated mesh force): F_t = F_bt cos(alpha_t).
    pub fn tangential_force(&self, line_of_action_force_n: f64) -> f64 {
        line_of_action_force_n.abs() * self.alpha_t().cos()
    }
    /// Zone factor without profile shift (alpha_wt = alpha_t):
    /// Z_H = sqrt(2 cos(beta_b) / (cos(alpha_t) sin(alpha_t))).
    pub fn zone_factor(&self) -> f64 {
        let at = self.alpha_t();
        let beta_b = (self.beta().tan() * at.cos()).atan();
        (2.0 * beta_b.cos() / (at.cos() * at.sin())).sqrt()
    }
    /// Helix factor of the contact stress, Z_beta = 1 / sqrt(cos(beta)).
    pub fn helix_factor_contact(&self) -> f64 {
        1.0 / self.beta().cos().sqrt()
    }
    /// Helix factor of the root stress, Y_beta = 1 - eps_beta beta / 120 deg with the overlap
    /// ratio eps_beta = b sin(beta) / (pi m_n) taken at most 1 (ISO 6336-3).
    pub fn helix_factor_root(&self) -> f64 {
        let eps_beta = (self.face_width_m * self.beta().sin()
            / (std::f64::consts::PI * self.normal_module_m))
            .min(1.0);
        1.0 - eps_beta * self.helix_angle_deg.min(30.0) / 120.0
    }
}

/// Tooth-root stress, N/mm^2 (ISO 6336-3 method B):
/// sigma_F = F_t / (b m_n) Y_F Y_S Y_beta Y_B Y_DT K_Fbeta K_Falpha.
pub fn root_stress_mpa(line_of_action_force_n: f64, g: &PairGeometry, k: &GearFactors) -> f64 {
    let ft = g.tangential_force(line_of_action_force_n);
    let b_mm = g.face_width_m * 1e3;
    let mn_mm = g.normal_module_m * 1e3;
    ft / (b_mm * mn_mm)
        * k.form_factor_y_f
        * k.stress_correction_y_s
        * g.helix_factor_root()
        * k.rim_y_b
        * k.deep_tooth_y_dt
        * k.k_f_beta
        * k.k_f_alpha
}

/// Contact stress, N/mm^2 (ISO 6336-2):
/// sigma_H = Z_B Z_H Z_E Z_eps Z_beta sqrt(F_t (u + 1) / (d_1 b u)) sqrt(K_Hbeta K_Halpha).
pub fn contact_stress_mpa(line_of_action_force_n: f64, g: &PairGeometry, k: &GearFactors) -> f64 {
    let ft = g.tangential_force(line_of_action_force_n);
    let u = g.ratio();
    let (d1, b) = (g.pinion_diameter_m() * 1e3, g.face_width_m * 1e3);
    let z_h = k.zone_factor_z_h.unwrap_or_else(|| g.zone_factor());
    let sigma_h0 = z_h
        * k.elasticity_z_e
        * k.contact_ratio_z_epsilon
        * g.helix_factor_contact()
        * (ft * (u + 1.0) / (d1 * b * u)).sqrt();
    k.single_contact_z_b * sigma_h0 * (k.k_h_beta * k.k_h_alpha).sqrt()
}

/// The ISO 6336 life-factor curves (Z_NT for pitting, Y_NT for the root) of a material class,
/// with the chosen treatment beyond the knee.
pub fn life_curves(
    material: GearMaterial,
    beyond: BeyondKnee,
) -> (LifeFactorCurve, LifeFactorCurve) {
    let (pitting, root) = match material {
        GearMaterial::CaseHardened => (
            LifeFactorCurve::PITTING_CASE_HARDENED,
            LifeFactorCurve::ROOT_CASE_HARDENED,
        ),
        // St, V (and Eh without pitting) share the pitting curve; V's root curve.
        GearMaterial::ThroughHardened => (
            LifeFactorCurve::PITTING_CASE_HARDENED,
            LifeFactorCurve {
                static_factor: 2.5,
                n_static: 1e4,
                n_knee: 3e6,
                finite_slope: 0.16,
                beyond_slope: Some(0.02),
            },
        ),
        // NT, NV (nitrided): the GG / NT / NV pitting curve and the St / NT / NV root curve.
        GearMaterial::Nitrided => (
            LifeFactorCurve {
                static_factor: 1.3,
                n_static: 1e5,
                n_knee: 2e6,
                finite_slope: 0.0875,
                beyond_slope: Some(0.0191),
            },
            LifeFactorCurve {
                static_factor: 1.6,
                n_static: 1e3,
                n_knee: 3e6,
                finite_slope: 0.05875,
                beyond_slope: Some(0.02),
            },
        ),
    };
    let cut = |c: LifeFactorCurve| match beyond {
        BeyondKnee::IsoReference => c,
        BeyondKnee::EnduranceLimit => LifeFactorCurve {
            beyond_slope: None,
            ..c
        },
    };
    (cut(pitting), cut(root))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ISO/TR 6336-30 example 1 (reference 6.5): m_n 8 mm, alpha_n 20 deg, z 17/103, b 100 mm,
    /// beta 15.8 deg, T_1 9000 N m.
    fn example() -> (PairGeometry, f64) {
        let g = PairGeometry {
            normal_module_m: 0.008,
            pressure_angle_deg: 20.0,
            helix_angle_deg: 15.8,
            face_width_m: 0.100,
            pinion_teeth: 17,
            wheel_teeth: 103,
            internal: false,
        };
        // The simulated force is along the line of action: F_bt = T / r_b.
        let r_b = g.pinion_diameter_m() / 2.0 * g.alpha_t().cos();
        (g, 9000.0 / r_b)
    }

    #[test]
    fn contact_stress_reproduces_the_iso_tr_example() {
        let (g, f_bt) = example();
        // F_t = 2000 T / d_1 = 127 352 N (reference, to the newton).
        assert!((g.tangential_force(f_bt) - 127_352.4).abs() < 1.0);
        // With the example's Z_H (profile-shifted), Z_E and Z_eps and K = 1, sigma_H0: the
        // reference's independent recomputation gives 1205.89 N/mm^2 (the report 1206.58); 1e-3
        // covers both and the rounding of the transcribed factors.
        let k = GearFactors {
            zone_factor_z_h: Some(2.39533),
            elasticity_z_e: 189.8117,
            contact_ratio_z_epsilon: 0.803,
            k_h_beta: 1.0,
            k_h_alpha: 1.0,
            ..GearFactors::default()
        };
        let s0 = contact_stress_mpa(f_bt, &g, &k);
        assert!((s0 / 1205.89 - 1.0).abs() < 1e-3, "{s0}");
        // Z_beta of the example, 1.01944, to its 5 digits.
        assert!((g.helix_factor_contact() - 1.01944).abs() < 1e-5);
        // sigma_H = sigma_H0 sqrt(K_Hbeta): with the example's K_Hbeta 1.16 and K_v 1.003 the
        // reference has 1301.35 (1300.73 recomputed); K_v = 1 here, so 1300.73 / sqrt(1.003).
        let kh = GearFactors {
            k_h_beta: 1.16,
            ..k
        };
        let s = contact_stress_mpa(f_bt, &g, &kh);
        assert!((s / (1300.73 / 1.003f64.sqrt()) - 1.0).abs() < 1e-3, "{s}");
        // Contact stress goes as the square root of the load.
        assert!((contact_stress_mpa(4.0 * f_bt, &g, &k) / s0 - 2.0).abs() < 1e-12);
    }

    #[test]
    fn zone_factor_of_a_spur_pair_is_the_textbook_value() {
        // alpha 20 deg, beta 0, no profile shift: Z_H = sqrt(2 / (cos 20 sin 20)) = 2.4946.
        let g = PairGeometry {
            helix_angle_deg: 0.0,
            ..example().0
        };
        assert!((g.zone_factor() - 2.4946).abs() < 1e-4);
        assert_eq!(g.helix_factor_root(), 1.0);
    }

    #[test]
    fn root_stress_is_the_closed_form() {
        let (g, f_bt) = example();
        let k = GearFactors::default();
        // F_t / (b m_n) times the factors, by hand: eps_beta = 100 sin(15.8 deg) / (8 pi) > 1, so
        // Y_beta = 1 - 15.8 / 120.
        let y_beta = 1.0 - 15.8 / 120.0;
        let want = 127_352.4 / (100.0 * 8.0) * 2.4 * 1.8 * y_beta * 1.15;
        let got = root_stress_mpa(f_bt, &g, &k);
        assert!((got / want - 1.0).abs() < 1e-5, "{got} vs {want}");
        // Linear in the load, and blind to its sign (the counter flank bends the tooth as much).
        assert!((root_stress_mpa(-2.0 * f_bt, &g, &k) / got - 2.0).abs() < 1e-12);
    }

    #[test]
    fn an_endurance_limit_removes_the_damage_below_the_knee() {
        let (iso, _) = life_curves(GearMaterial::CaseHardened, BeyondKnee::IsoReference);
        let (lim, _) = life_curves(GearMaterial::CaseHardened, BeyondKnee::EnduranceLimit);
        assert!(iso.cycles_to_failure(0.95).is_finite());
        assert!(lim.cycles_to_failure(0.95).is_infinite());
        assert_eq!(iso.cycles_to_failure(1.2), lim.cycles_to_failure(1.2));
    }
}
