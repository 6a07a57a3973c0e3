//! One key of one stage changed by name, in a variant and with `--set`, without restating the
//! stage list (scenario/patch.rs).

use drivelanes::scenario;

const RIPPLE: &str = include_str!("../scenarios/nrel5mw-ripple.toml");

fn set(key: &str, value: &str) -> Vec<(String, String)> {
    vec![(key.to_string(), value.to_string())]
}

/// The variant's study as the reader gives it, for comparison field by field.
fn variant<'a>(loaded: &'a scenario::LoadedStudy, name: &str) -> &'a scenario::Study {
    &loaded.variants.iter().find(|(n, _)| n == name).unwrap().1
}

#[test]
fn a_variant_and_set_patch_one_key_of_a_stage_by_its_name() {
    // The same change three ways: restating the whole stage list in the file (the independent
    // expectation), a variant that names the stage, and --set on the stage's name.
    let restated = RIPPLE.replacen(
        "face_width_m = 0.360                  # Nejad Table V (V2)",
        "face_width_m = 0.42",
        1,
    );
    assert_ne!(
        restated, RIPPLE,
        "the HSS stage's face width line is in the scenario"
    );
    let expected = scenario::from_str(&restated).unwrap();

    let with_variant = RIPPLE
        .replacen(
            "[variants.DT1]\n",
            "[variants.DT1]\n\n[variants.WIDE.drivetrain.stages.hss]\nface_width_m = 0.42\n",
            1,
        )
        .replacen(
            "variants = [\"DT1\", \"DT2\"]",
            "variants = [\"DT1\", \"DT2\", \"WIDE\"]",
            1,
        );
    let patched = scenario::from_str(&with_variant).unwrap();
    let wide = format!("{:?}", variant(&patched, "WIDE").drivetrain);
    assert_eq!(wide, format!("{:?}", variant(&expected, "DT1").drivetrain));
    // DT1 of the same file keeps its width: the variant patched only its own copy.
    assert_eq!(
        format!("{:?}", variant(&patched, "DT1").drivetrain),
        format!(
            "{:?}",
            variant(&scenario::from_str(RIPPLE).unwrap(), "DT1").drivetrain
        )
    );
    assert_ne!(wide, format!("{:?}", variant(&patched, "DT1").drivetrain));

    let by_set = scenario::load(
        Some("nrel5mw-ripple"),
        &set("drivetrain.stages.hss.face_width_m", "0.42"),
    )
    .unwrap();
    assert_eq!(
        format!("{:?}", variant(&by_set, "DT1").drivetrain),
        format!("{:?}", variant(&expected, "DT1").drivetrain)
    );
}

#[test]
fn a_stage_name_that_does_not_exist_is_refused_with_the_names_there_are() {
    let err = scenario::load(
        Some("nrel5mw-ripple"),
        &set("drivetrain.stages.hs.face_width_m", "0.42"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("--set drivetrain.stages.hs.face_width_m=0.42"),
        "{err}"
    );
    assert!(
        err.contains("no element named `hs`") && err.contains("stage1, stage2, hss"),
        "{err}"
    );
    assert!(err.contains("did you mean `hss`?"), "{err}");

    let with_variant = RIPPLE
        .replacen(
            "[variants.DT1]\n",
            "[variants.DT1]\n\n[variants.WIDE.drivetrain.stages.hs]\nface_width_m = 0.42\n",
            1,
        )
        .replacen(
            "variants = [\"DT1\", \"DT2\"]",
            "variants = [\"DT1\", \"DT2\", \"WIDE\"]",
            1,
        );
    let err = scenario::from_str(&with_variant).unwrap_err().to_string();
    assert!(err.contains("variants.WIDE.drivetrain.stages.hs"), "{err}");
    assert!(err.contains("(in variant `WIDE`)"), "{err}");

    // A value from --set that the validation refuses is reported at the --set, not at the file.
    let err = scenario::load(
        Some("nrel5mw-ripple"),
        &set("drivetrain.stages.hss.face_width_m", "-1"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.starts_with("--set drivetrain.stages.hss.face_width_m=-1"),
        "{err}"
    );
}
