//! Each written column's unit as its Arrow field metadata states it, by table and column name.

/// The unit of column `column` of table `table`, as the Arrow field metadata of the written
/// file states it: `("unit", U)` where every row has unit U (SI, `1` for a pure number), or
/// `("unit_column", C)` where each row's unit is in column C (a load-duration bin's edges are in
/// its component's unit, newtons or newton metres). None for text and for indices (seed,
/// mode number, harmonic order).
pub fn unit_of(table: &str, column: &str) -> Option<(&'static str, &'static str)> {
    let per_row = match (table, column) {
        ("ldd", "bin_lo" | "bin_hi") => Some("unit"),
        ("channel_stats", "mean" | "std" | "min" | "max") => Some("unit"),
        ("series", "value") => Some("unit"),
        ("damage" | "lifetime" | "lifetime_seeds" | "fleet", c)
            if c.starts_with("equivalent_load") =>
        {
            Some("unit")
        }
        ("spectra", "amplitude") => Some("unit"),
        ("spectra", "psd") => Some("psd_unit"),
        _ => None,
    };
    if let Some(c) = per_row {
        return Some(("unit_column", c));
    }
    if table == "fleet" {
        let unit = match column {
            "hours" | "uncovered_hours" => Some("h"),
            "damage_per_year" => Some("1/year"),
            c if c.contains("years") => Some("year"),
            _ => None,
        };
        if let Some(u) = unit {
            return Some(("unit", u));
        }
    }
    if table == "lifetime_classes" {
        match column {
            "hours" => return Some(("unit", "h")),
            "occurrences" => return Some(("unit", "1")),
            _ => {}
        }
    }
    const SUFFIXES: &[(&str, &str)] = &[
        ("_hz_per_rotor_rpm", "Hz/rpm"),
        ("hz_per_rotor_rpm", "Hz/rpm"),
        ("_mps2", "m/s^2"),
        ("_mps", "m/s"),
        ("_rpm", "rpm"),
        ("_pct", "%"),
        ("_hz", "Hz"),
        ("_s", "s"),
    ];
    if let Some((_, u)) = SUFFIXES.iter().find(|(suf, _)| column.ends_with(suf)) {
        return Some(("unit", u));
    }
    // Pure numbers: Miner sums, ratios, exponents and counts.
    let number = column.starts_with("damage")
        || matches!(
            column,
            "damping_ratio"
                | "wind_bin_probability"
                | "turbulence_intensity"
                | "turbulence_probability"
                | "kinetic_energy_fraction"
                | "exponent"
                | "cycles"
                | "equivalent_cycles"
                | "revolutions"
                | "events"
                | "amplitude"
        );
    number.then_some(("unit", "1"))
}
