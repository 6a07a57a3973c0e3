//! IEC 61400-1's wind turbine classes and turbulence categories: what the study's keys
//! `turbine_class` and `turbulence_category` mean, for validation and for the wind model.

/// IEC turbine class: V_ref 50, 42.5, 37.5 m/s; V_ave = 0.2 V_ref.
pub fn reference_speed(class: &str) -> Option<f64> {
    match class {
        "I" => Some(50.0),
        "II" => Some(42.5),
        "III" => Some(37.5),
        _ => None,
    }
}

/// IEC turbulence category: I_ref A+ 0.18 (ed. 4), A 0.16, B 0.14, C 0.12.
pub fn reference_intensity(category: &str) -> Option<f64> {
    match category {
        "A+" => Some(0.18),
        "A" => Some(0.16),
        "B" => Some(0.14),
        "C" => Some(0.12),
        _ => None,
    }
}
