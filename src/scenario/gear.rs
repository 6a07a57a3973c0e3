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
