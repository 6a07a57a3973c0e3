//! No silent reference defaults: a study of another drivetrain that leaves out a value only the
//! NREL 5 MW has (a controller set point, its bearings) or the aerodynamics is refused with the
//! key; a study that names the 5 MW takes them, and `check` lists each with its source.

mod common;

use common::*;

/// `drivelanes check` on a study text: (exit status, everything it printed).
fn check(tag: &str, text: &str) -> (Option<i32>, String) {
    let path = scenario_file(tag, text);
    let o = drivelanes(&["check", path.to_str().unwrap()]);
    (o.status.code(), common::text(&o))
}

/// The GRC study with every line for which `drop` is true removed.
fn grc_without(mut drop: impl FnMut(&str) -> bool) -> String {
    shipped("grc750")
        .lines()
        .filter(|l| !drop(l))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn a_study_of_another_turbine_that_omits_a_controller_set_point_is_refused_naming_it() {
    let (code, out) = check(
        "no-rated-power",
        &grc_without(|l| l.starts_with("rated_power_w")),
    );
    assert_eq!(code, Some(2), "{out}");
    assert!(
        out.contains("key `controller.rated_power_w`") && out.contains("turbine.reference"),
        "{out}"
    );
    // The whole GRC study as shipped gives every value: it is accepted.
    let (code, out) = check("grc-whole", &shipped("grc750"));
    assert_eq!(code, Some(0), "{out}");
    assert!(!out.contains("defaults "), "{out}");
}

#[test]
fn a_study_of_another_turbine_that_omits_its_bearings_or_a_rating_is_refused_naming_it() {
    // Without any [[fatigue.bearings]], the 5 MW's would attach to its `hss` stage.
    let text = shipped("grc750");
    let first = text.find("[[fatigue.bearings]]").unwrap();
    let end = text.find("[ldd]").unwrap();
    let none = format!("{}{}", &text[..first], &text[end..]);
    let (code, out) = check("no-bearings", &none);
    assert_eq!(code, Some(2), "{out}");
    assert!(out.contains("key `fatigue.bearings`"), "{out}");
    assert!(out.contains("HS-A/B/C"), "{out}");
    // One bearing without its rating: the schema has no default for it at all.
    let mut seen = false;
    let one = grc_without(|l| {
        let hit = !seen && l.starts_with("dynamic_rating_n");
        seen |= hit;
        hit
    });
    let (code, out) = check("no-rating", &one);
    assert_eq!(code, Some(2), "{out}");
    assert!(out.contains("dynamic_rating_n"), "{out}");
    assert!(out.contains("fatigue.bearings"), "{out}");
}

#[test]
fn a_study_without_aerodynamics_is_refused_naming_the_key() {
    let (code, out) = check("no-aero", &grc_without(|l| l.starts_with("aero =")));
    assert_eq!(code, Some(2), "{out}");
    assert!(out.contains("aero"), "{out}");
    assert!(out.contains("turbine"), "{out}");
}

#[test]
fn a_5_mw_study_that_drops_its_reference_is_refused_and_check_lists_the_defaults_of_one_that_names_it(
) {
    let steady = shipped("nrel5mw-steady");
    let line = steady
        .lines()
        .find(|l| l.starts_with("reference = \"nrel5mw\""))
        .unwrap();
    let (code, out) = check("steady-no-ref", &steady.replace(line, ""));
    assert_eq!(code, Some(2), "{out}");
    assert!(out.contains("key `controller."), "{out}");
    // Named, the 5 MW's values apply and `check` lists them by source: the 18 DISCON constants
    // the file does not give (it gives sample_period_s) and the 5 MW gearbox's bearings.
    let (code, out) = check("steady-ref", &steady);
    assert_eq!(code, Some(0), "{out}");
    let listed = out
        .lines()
        .find(|l| l.starts_with("defaults "))
        .unwrap_or_else(|| panic!("{out}"));
    assert!(listed.starts_with("defaults        18 values"), "{listed}");
    let discon = out.lines().find(|l| l.contains("DISCON.F90")).unwrap();
    for key in ["controller.rated_power_w", "controller.pitch_kp_s"] {
        assert!(discon.contains(key), "{discon}");
    }
    assert!(!discon.contains("controller.sample_period_s"), "{discon}");
    assert!(out
        .lines()
        .any(|l| l.contains("HS-A/B/C") && l.ends_with(": fatigue.bearings")));
}
