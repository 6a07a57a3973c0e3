//! Every kind of bad input gets a message that names the file, the key and the line, says what
//! is allowed, exits non-zero, and writes nothing.

mod common;
use common::*;

/// Runs a modified copy of the steady scenario and returns the combined output, asserting the
/// failure and that no output folder appeared.
fn refused(tag: &str, edit: impl Fn(String) -> String, extra: &[&str]) -> String {
    let path = scenario_file(tag, &edit(shipped("nrel5mw-steady")));
    let out = temp_path(&format!("{tag}-out"));
    let mut args = vec![
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = drivelanes(&args);
    let t = text(&o);
    assert!(!o.status.success(), "{tag}: accepted\n{t}");
    assert_eq!(
        o.status.code(),
        Some(2),
        "{tag}: input errors exit with 2\n{t}"
    );
    assert!(!out.exists(), "{tag}: wrote {}", out.display());
    assert!(
        t.contains("study.toml"),
        "{tag}: the file is not named\n{t}"
    );
    assert!(!t.contains("panicked"), "{tag}: {t}");
    t
}

fn line_of(text: &str, needle: &str) -> usize {
    shipped("nrel5mw-steady")
        .lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("{needle} not in the scenario; {text}"))
}

#[test]
fn unknown_key_suggests_the_nearest() {
    let t = refused(
        "unknown",
        |s| s.replace("duration_s = 12.0", "durration_s = 12.0"),
        &[],
    );
    let line = line_of(&t, "duration_s = 12.0");
    assert!(
        t.contains("unknown field `durration_s`") && t.contains("did you mean `duration_s`?"),
        "{t}"
    );
    assert!(
        t.contains(&format!("study.toml:{line}:1: key `study.durration_s`")),
        "{t}"
    );
}

#[test]
fn missing_key_is_named() {
    let t = refused("missing", |s| s.replace("seed = 20261213\n", ""), &[]);
    assert!(
        t.contains("missing field `seed`") && t.contains("key `study.seed`"),
        "{t}"
    );
    assert!(
        t.contains(&format!("study.toml:{}:", line_of(&t, "[study]"))),
        "{t}"
    );
}

#[test]
fn wrong_type_is_named() {
    let t = refused(
        "type",
        |s| s.replace("duration_s = 12.0", "duration_s = \"twelve\""),
        &[],
    );
    // serde's "invalid type: string, expected f64" in the study's words.
    assert!(
        t.contains("`duration_s` is string \"twelve\"; it takes a number")
            && t.contains("key `study.duration_s`"),
        "{t}"
    );
    assert!(
        t.contains(&format!("study.toml:{}:", line_of(&t, "duration_s = 12.0"))),
        "{t}"
    );
}

#[test]
fn not_toml_gives_the_line() {
    let t = refused(
        "syntax",
        |s| s.replace("seed = 20261213", "seed = = 1"),
        &[],
    );
    assert!(
        t.contains("not valid TOML")
            && t.contains(&format!("study.toml:{}", line_of(&t, "seed = 20261213"))),
        "{t}"
    );
}

#[test]
fn negative_inertia_and_stiffness_are_refused() {
    let t = refused(
        "inertia",
        |s| {
            s.replace(
                "rotor_inertia_kgm2 = 38759236.0",
                "rotor_inertia_kgm2 = -38759236.0",
            )
        },
        &[],
    );
    assert!(
        t.contains("key `turbine.rotor_inertia_kgm2`")
            && t.contains("must be a positive number")
            && t.contains("help: allowed: > 0 (kg m^2)"),
        "{t}"
    );
    let t = refused(
        "stiffness",
        |s| {
            s.replace(
                "sun_planet_stiffness_npm = 7.295e9",
                "sun_planet_stiffness_npm = -7.295e9",
            )
        },
        &[],
    );
    assert!(
        t.contains("key `drivetrain.stages[0].sun_planet_stiffness_npm`") && t.contains("positive"),
        "{t}"
    );
    assert!(
        t.contains(&format!(
            "study.toml:{}:",
            line_of(&t, "sun_planet_stiffness_npm = 7.295e9")
        )),
        "{t}"
    );
    // Also when the value comes from a variant.
    let t = refused(
        "variant-neg",
        |s| {
            s.replace("[variants.DT2.drivetrain.coupling]\nenabled = true", "[variants.DT2.drivetrain.coupling]\nenabled = true\nbody_inertia_kgm2 = [-20.0, 10.0]").replace("variants = [\"DT1\"]", "variants = [\"DT1\", \"DT2\"]")
        },
        &[],
    );
    assert!(
        t.contains("drivetrain.coupling.body_inertia_kgm2") && t.contains("in variant `DT2`"),
        "{t}"
    );
}

#[test]
fn time_step_must_divide_the_wind_sample_period() {
    let edit = |s: String| {
        s.replace("time_step_s = 5.0e-5", "time_step_s = 6.0e-5")
            .replace("transient_s = 4.0", "transient_s = 3.0")
    };
    let t = refused("wind-dt", edit, &[]);
    assert!(
        t.contains("does not divide the wind sample period")
            && t.contains("key `study.time_step_s`"),
        "{t}"
    );
    assert!(t.contains("e.g. 0.00005 s"), "{t}");
    assert!(
        t.contains(&format!(
            "study.toml:{}:",
            line_of(&t, "time_step_s = 5.0e-5")
        )),
        "{t}"
    );
    // The same from the command line names the override.
    let out = temp_path("wind-dt-set");
    let o = drivelanes(&[
        "run",
        "--set",
        "study.time_step_s=6e-5",
        "--set",
        "study.duration_s=12",
        "--set",
        "study.transient_s=3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success() && !out.exists(), "{}", text(&o));
    assert!(
        text(&o).contains("--set study.time_step_s=6e-5: key `study.time_step_s`"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_type_error_inside_an_array_of_tables_points_at_the_key() {
    // The HSS stage is the third `[[drivetrain.stages]]`; serde reads a stage whole before it
    // picks its kind, yet the message names the key and its own line, not the table header.
    let t = refused(
        "stage-type",
        |s| s.replace("face_width_m = 0.360 ", "face_width_m = \"wide\""),
        &[],
    );
    let line = line_of(&t, "face_width_m = 0.360");
    assert!(
        t.contains(&format!(
            "study.toml:{line}:1: key `drivetrain.stages[2].face_width_m`: `face_width_m` is string \"wide\"; it takes a number"
        )),
        "{t}"
    );
    assert!(t.contains("> 0 (m)"), "{t}");
}

#[test]
fn a_step_longer_than_the_controller_period_is_the_steps_fault() {
    // Stable (below 2.5e-4 s) but longer than a 1e-4 s controller period: the step is named.
    let edit = |s: String| {
        s.replace("time_step_s = 5.0e-5", "time_step_s = 2.0e-4")
            .replace("sample_period_s = 2.5e-4", "sample_period_s = 1.0e-4")
    };
    let t = refused("step-period", edit, &["--set", "series.sample_rate_hz=0"]);
    assert!(
        t.contains("key `study.time_step_s`")
            && t.contains("longer than the controller's sample period"),
        "{t}"
    );
}

#[test]
fn time_step_above_the_stability_limit_names_the_largest_allowed() {
    // The step alone: it is then also longer than the controller's 2.5e-4 s period, and the
    // stability limit is what the message names, at the step's key.
    let edit = |s: String| s.replace("time_step_s = 5.0e-5", "time_step_s = 5.0e-4");
    let t = refused("stability", edit, &[]);
    assert!(
        t.contains("above the RK4 stability limit") && t.contains("the largest stable step is 2.5"),
        "{t}"
    );
    assert!(t.contains("key `study.time_step_s`"), "{t}");
}

#[test]
fn unreadable_and_malformed_tables_are_refused() {
    let t = refused(
        "no-table",
        |s| s.replace("data/Cp_Ct_Cq.NREL5MW.txt", "data/missing.txt"),
        &[],
    );
    assert!(
        t.contains("cannot read")
            && t.contains("missing.txt")
            && t.contains("key `turbine.aero.file`"),
        "{t}"
    );
    let path = scenario_file("bad-table", &shipped("nrel5mw-steady"));
    let table = path.parent().unwrap().join("data/Cp_Ct_Cq.NREL5MW.txt");
    let good = std::fs::read_to_string(&table).unwrap();
    std::fs::write(&table, good.replacen("0.003340", "zero", 1)).unwrap();
    let out = temp_path("bad-table-out");
    let o = drivelanes(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert!(!o.status.success() && !out.exists(), "{t}");
    assert!(
        t.contains("`zero` is not a number") && t.contains("Cp_Ct_Cq.NREL5MW.txt:73"),
        "{t}"
    );
}

#[test]
fn unknown_designs_variants_and_scenarios_get_suggestions() {
    let t = refused(
        "design",
        |s| s.replace("designs = [\"LC0\"]", "designs = [\"LCO\"]"),
        &[],
    );
    assert!(
        t.contains("design `LCO` is not defined") && t.contains("did you mean `LC0`?"),
        "{t}"
    );
    let t = refused(
        "variant",
        |s| s.replace("variants = [\"DT1\"]", "variants = [\"DT3\"]"),
        &[],
    );
    assert!(
        t.contains("variant `DT3` is not defined") && t.contains("key `matrix.variants`"),
        "{t}"
    );
    let o = drivelanes(&[
        "run",
        "nrel5mw-rippel",
        "--out",
        temp_path("x").to_str().unwrap(),
    ]);
    assert!(
        !o.status.success()
            && text(&o).contains("did you mean the embedded scenario `nrel5mw-ripple`?"),
        "{}",
        text(&o)
    );
}

#[test]
fn bad_filters_and_overrides_are_refused() {
    let out = temp_path("filters");
    for (args, want) in [
        (vec!["--cases", "desing=LC1"], "did you mean `design`?"),
        (vec!["--cases", "design=LC7"], "no case has design = `LC7`"),
        (
            vec!["--series", "variant=DT9"],
            "no case has variant = `DT9`",
        ),
        (
            vec!["--set", "study.duration=10"],
            "unknown field `duration`",
        ),
        (
            vec!["--set", "study.duration_s=-1"],
            "must be a positive number",
        ),
        // Thousands of threads would be started, each with its stack: bounded by the cores.
        (vec!["--threads", "100000"], "cores; give 1 to"),
        (vec!["--threads", "0"], "--threads 0: this machine has"),
    ] {
        let mut a = vec!["run", "--out", out.to_str().unwrap()];
        a.extend(args.iter().copied());
        let o = drivelanes(&a);
        assert!(
            !o.status.success() && text(&o).contains(want),
            "{args:?}: {}",
            text(&o)
        );
        assert!(!out.exists(), "{args:?} wrote output");
    }
    let o = drivelanes(&["check", "nrel5mw-steady", "--threads", "100000"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let cores = std::thread::available_parallelism().unwrap().get();
    assert!(
        text(&o).contains(&format!(
            "this machine has {cores} cores; give 1 to {}",
            4 * cores
        )),
        "{}",
        text(&o)
    );
}

#[test]
fn a_non_empty_output_folder_is_not_overwritten_without_leave() {
    let out = temp_path("nonempty");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "mine").unwrap();
    let o = drivelanes(&[
        "run",
        "nrel5mw-steady",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "study.duration_s=5",
        "--set",
        "study.transient_s=4",
    ]);
    assert!(
        !o.status.success() && text(&o).contains("--overwrite"),
        "{}",
        text(&o)
    );
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1);
    let o = drivelanes(&[
        "run",
        "nrel5mw-steady",
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--overwrite",
        "--set",
        "study.duration_s=5",
        "--set",
        "study.transient_s=4",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(out.join("cases/data.parquet").exists() && out.join("keep.txt").exists());
}

#[test]
fn an_unknown_adapter_is_refused_with_the_adapters_found() {
    let out = temp_path("gpu");
    let o = drivelanes(&[
        "run",
        "--backend",
        "gpu",
        "--adapter",
        "no-such-gpu",
        "--out",
        out.to_str().unwrap(),
    ]);
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(
        msg.contains("--backend gpu: no adapter named like `no-such-gpu`; found: "),
        "{msg}"
    );
    assert!(!out.exists(), "nothing written");
}

#[test]
fn fatigue_inputs_are_checked_by_key() {
    // A bearing on a stage that is not parallel.
    let t = refused(
        "bearing-stage",
        |s| {
            s + "\n[fatigue]\nbearings = [{ name = \"x\", stage = \"stage1\", gear = \"pinion\", position_m = 0.3, type = \"roller\", dynamic_rating_n = 1e6 }]\n"
        },
        &[],
    );
    assert!(
        t.contains("key `fatigue.bearings[0].stage`")
            && t.contains("no parallel stage `stage1`")
            && t.contains("hss"),
        "{t}"
    );
    // Bearings on one side of the gear leave the shaft's reactions undefined.
    let t = refused(
        "bearing-side",
        |s| {
            s + "\n[fatigue]\nbearings = [{ name = \"x\", stage = \"hss\", gear = \"pinion\", position_m = 0.3, type = \"roller\", dynamic_rating_n = 1e6 }]\n"
        },
        &[],
    );
    assert!(
        t.contains("key `fatigue.bearings[0].position_m`") && t.contains("one side"),
        "{t}"
    );
    // A gear override for a gear the model does not rate, with the nearest name.
    let t = refused(
        "gear-name",
        |s| s + "\n[fatigue.gears.hss_pinon]\nsigma_flim_mpa = 450.0\n",
        &[],
    );
    assert!(
        t.contains("key `fatigue.gears.hss_pinon`") && t.contains("did you mean `hss_pinion`?"),
        "{t}"
    );
    // A shaft channel that does not exist.
    let t = refused(
        "shaft-channel",
        |s| s + "\n[fatigue]\nshafts = [{ channel = \"lss_torqe_nm\", wohler_exponent = 4.0 }]\n",
        &[],
    );
    assert!(
        t.contains("key `fatigue.shafts[0].channel`")
            && t.contains("did you mean `lss_torque_nm`?"),
        "{t}"
    );
    // A negative material limit.
    let t = refused(
        "sigma",
        |s| s + "\n[fatigue.gear]\nsigma_hlim_mpa = -1500.0\n",
        &[],
    );
    assert!(
        t.contains("key `fatigue.gear.sigma_hlim_mpa`") && t.contains("positive"),
        "{t}"
    );
}

#[test]
fn an_output_folder_that_cannot_be_made_is_a_clear_error_with_nothing_written() {
    // A folder below a file: no permission trick, so that it holds for root too (CI).
    let base = temp_path("not-a-folder");
    std::fs::write(&base, "a file").unwrap();
    let out = base.join("results");
    let o = drivelanes(&[
        "run",
        "nrel5mw-steady",
        "--set",
        "study.duration_s=5.0",
        "--out",
        out.to_str().unwrap(),
    ]);
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(
        msg.contains(out.to_str().unwrap()),
        "the folder is named: {msg}"
    );
    assert!(!msg.contains("panicked"), "{msg}");
    assert_eq!(
        std::fs::read_to_string(&base).unwrap(),
        "a file",
        "nothing written"
    );
}

#[test]
fn an_absurd_matrix_or_duration_is_refused_before_anything_is_expanded() {
    let t = refused(
        "huge-seeds",
        |s| s.replace("seeds = 1", "seeds = 400000000"),
        &[],
    );
    assert!(
        t.contains("key `matrix.seeds`") && t.contains("cases"),
        "{t}"
    );
    let t = refused(
        "huge-steps",
        |s| s.replace("duration_s = 12.0", "duration_s = 1.0e9"),
        &[],
    );
    assert!(
        t.contains("key `study.duration_s`") && t.contains("steps per case"),
        "{t}"
    );
}

#[test]
fn names_that_would_leave_the_output_folder_are_refused() {
    // Case ids are built from the axis values and name files (series/<case_id>.out); the study
    // name names the output folder.
    let t = refused(
        "escape-design",
        |s| {
            s.replace("[designs.LC0]", "[designs.\"../../escape\"]")
                .replace("designs = [\"LC0\"]", "designs = [\"../../escape\"]")
        },
        &[],
    );
    assert!(
        t.contains("`../../escape` is not a usable name") && t.contains("key `matrix.designs`"),
        "{t}"
    );
    let t = refused(
        "escape-study",
        |s| s.replace("name = \"nrel5mw-steady\"", "name = \"..\""),
        &[],
    );
    assert!(
        t.contains("`..` is not a usable study name") && t.contains("not starting with '.'"),
        "{t}"
    );
}

#[test]
fn a_torque_limiter_on_no_coupling_spring_exits_2_and_names_its_key() {
    // The model raises this one (it needs the coupling's springs): still bad input, exit 2.
    let path = scenario_file(
        "limiter-position",
        &(shipped("nrel5mw-steady").replace(
            "[drivetrain.coupling]\nenabled = false",
            "[drivetrain.coupling]\nenabled = true",
        ) + "\n[drivetrain.torque_limiter]\nslip_torque_nm = 1.0e5\nposition = \"coupling9\"\n"),
    );
    assert!(std::fs::read_to_string(&path)
        .unwrap()
        .contains("[drivetrain.coupling]\nenabled = true"));
    let out = temp_path("limiter-position-out");
    let o = drivelanes(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("drivetrain.torque_limiter.position") && t.contains("`coupling9`"),
        "{t}"
    );
    assert!(
        t.contains("coupling1"),
        "the coupling springs are listed: {t}"
    );
    assert!(!t.contains("panicked"), "{t}");
    assert!(!out.exists(), "wrote {}", out.display());
}

#[test]
fn a_bad_value_is_shown_at_its_own_line_with_a_caret_in_the_domain_s_words() {
    // A multi-line description that holds `seeds = 4` as text: the parser's spans, not a line
    // scanner, say where the real key is. serde's "did not match any variant of untagged enum"
    // becomes what the key takes.
    let edit = |s: String| {
        s.replace(
            "description = \"constant wind, LC0, DT1: equilibrium checks\"",
            "description = \"\"\"\nconstant wind, LC0, DT1\n  seeds = 4\n\"\"\"",
        )
        .replace("\nseeds = 1\n", "\nseeds = \"many\"\n")
    };
    let t = refused("seeds-span", edit, &[]);
    let file = edit(shipped("nrel5mw-steady"));
    let line = file
        .lines()
        .position(|l| l == "seeds = \"many\"")
        .map(|i| i + 1)
        .unwrap();
    assert!(
        t.contains(&format!("study.toml:{line}:1: key `matrix.seeds`")),
        "{t}"
    );
    assert!(
        t.contains("a whole number, at least 1) or a list of seed numbers")
            && !t.contains("untagged"),
        "{t}"
    );
    assert!(
        t.contains(&format!("{line} | seeds = \"many\"\n")) && t.contains("| ^^^^^\n"),
        "{t}"
    );
}

#[test]
fn an_exported_scenario_runs_as_a_file_and_is_never_overwritten() {
    let dir = temp_path("export");
    let o = drivelanes(&[
        "scenarios",
        "--export",
        "nrel5mw-steady",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let file = dir.join("nrel5mw-steady.toml");
    // The embedded text itself, and the data file it reads beside it.
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        shipped("nrel5mw-steady")
    );
    assert!(dir.join("data/Cp_Ct_Cq.NREL5MW.txt").exists());
    let o = drivelanes(&["check", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let o = drivelanes(&[
        "scenarios",
        "--export",
        "nrel5mw-steady",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("exists already"), "{}", text(&o));
}

#[test]
fn help_gives_exit_codes_examples_and_a_line_for_every_option() {
    let o = drivelanes(&["--help"]);
    let t = text(&o);
    // The codes this suite asserts elsewhere: 2 for bad input, 3 for cases not ok.
    for want in [
        "Examples:",
        "Exit status:",
        "  2  bad input",
        "  3  the run finished",
    ] {
        assert!(t.contains(want), "no `{want}` in:\n{t}");
    }
    for cmd in [
        &["run"][..],
        &["check"],
        &["report"],
        &["slurm"],
        &["aggregate"],
        &["modal"],
        &["inspect"],
        &["scenarios"],
        &["rate", "shaft"],
        &["rate", "bearing"],
        &["rate", "gear"],
    ] {
        let mut args = cmd.to_vec();
        args.push("--help");
        let help = text(&drivelanes(&args));
        let options = help.split("Options:").nth(1).unwrap_or("");
        for line in options.lines().filter(|l| l.trim_start().starts_with('-')) {
            // `  -q, --quiet  No progress ...`: the flag, two spaces, then its description.
            let described = line
                .trim()
                .split_once("  ")
                .is_some_and(|(_, d)| !d.trim().is_empty());
            assert!(described, "{cmd:?}: `{}` has no help text", line.trim());
        }
    }
}

/// Keys whose range the reference declares and validation once let through: each is refused
/// with the key and what is allowed.
#[test]
fn values_outside_the_declared_ranges_are_refused() {
    let study = shipped("nrel5mw-steady");
    let (from, to) = ("name = \"stage2\"", "name = \"stage1\"");
    assert!(study.contains(from), "the steady study has changed");
    let t = refused("dup-stage", |s| s.replacen(from, to, 1), &[]);
    assert!(t.contains("a second stage named `stage1`"), "{t}");
    for (set, want) in [
        ("series.end_s=3", "the series window ends at 3 s"),
        (
            "controller.region25_slip_percent=-1",
            "key `controller.region25_slip_percent`: must be a positive number",
        ),
        (
            "controller.cut_in_speed_radps=-1",
            "key `controller.cut_in_speed_radps`: must be a positive number",
        ),
        (
            "drivetrain.generator.inertia_kgm2=0",
            "key `drivetrain.generator.inertia_kgm2`",
        ),
    ] {
        let o = drivelanes(&["check", "nrel5mw-steady", "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", text(&o));
        assert!(text(&o).contains(want), "{set}: {}", text(&o));
    }
    let decoupled =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/openfast-decoupled.toml");
    let o = drivelanes(&[
        "check",
        decoupled.to_str().unwrap(),
        "--set",
        "wind.model.start_s=-1",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("key `wind.model.start_s`: must not be negative"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_mean_wind_no_turbine_meets_is_refused() {
    // 1e308 m/s passed `check` as a positive number; 70 m/s is the bound, with room above
    // IEC 61400-1 class I's 50 m/s reference wind.
    for (set, key) in [
        ("matrix.wind_speeds_mps=[1e308]", "matrix.wind_speeds_mps"),
        (
            "matrix.wind_speeds_mps=[8.0, 80.0]",
            "matrix.wind_speeds_mps",
        ),
    ] {
        let o = drivelanes(&["check", "nrel5mw-steady", "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", text(&o));
        assert!(
            text(&o).contains(&format!("key `{key}`")) && text(&o).contains("at most 70 m/s"),
            "{set}: {}",
            text(&o)
        );
    }
    let o = drivelanes(&[
        "check",
        "nrel5mw-steady",
        "--set",
        "matrix.wind_speeds_mps=[8.0, 70.0]",
    ]);
    assert!(o.status.success(), "70 m/s is allowed: {}", text(&o));
}

#[test]
fn damaged_tables_give_exit_2_never_a_panic() {
    // One byte changed at a time, 30 places per table (a seeded draw), in the tables `inspect`,
    // `rate`, `aggregate` and `report` read: the parquet crate's decoder panicked on some (an
    // index out of bounds in its RLE decoder), which must come out as exit 2 naming the file.
    let run = run_study(
        "damaged-tables",
        "nrel5mw-steady",
        &[
            "--series",
            "all",
            "--set",
            "study.duration_s=5",
            "--set",
            "study.transient_s=4",
        ],
    );
    let case = "LC0-DT1-ws8-s1";
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut draw = |n: usize| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) as usize % n
    };
    let mut damaged_seen = 0;
    for (table, what) in [
        ("series", "inspect"),
        ("series", "rate shaft"),
        ("ldd", "rate bearing"),
        ("damage", "aggregate"),
        ("lifetime", "report"),
    ] {
        let copy = temp_path(&format!("damaged-{table}"));
        copy_dir(&run, &copy);
        let file = copy.join(table).join("data.parquet");
        let clean = std::fs::read(&file).unwrap();
        for _ in 0..30 {
            let mut bytes = clean.clone();
            let at = draw(bytes.len());
            bytes[at] ^= 0xa5;
            std::fs::write(&file, &bytes).unwrap();
            let f = file.to_str().unwrap();
            let c = copy.to_str().unwrap();
            let args: Vec<&str> = match what {
                "inspect" => vec!["inspect", f, "--case", case],
                "rate shaft" => vec![
                    "rate",
                    "shaft",
                    "--series",
                    f,
                    "--case",
                    case,
                    "--channel",
                    "hss_torque_nm",
                    "-m",
                    "4",
                ],
                "rate bearing" => vec![
                    "rate",
                    "bearing",
                    "--ldd",
                    f,
                    "--case",
                    case,
                    "--component",
                    "hs_a",
                    "--c-n",
                    "1e5",
                    "--p",
                    "3",
                ],
                "aggregate" => vec!["aggregate", c],
                _ => vec!["report", c],
            };
            let o = drivelanes(&args);
            let t = text(&o);
            assert!(
                !t.contains("panicked") && matches!(o.status.code(), Some(0) | Some(2)),
                "{what} with byte {at} of {table} changed: exit {:?}\n{t}",
                o.status.code()
            );
            if o.status.code() == Some(2) {
                damaged_seen += 1;
                assert!(
                    t.contains("data.parquet"),
                    "{what}: the file is not named\n{t}"
                );
            }
        }
    }
    // Most changes land in compressed pages or the footer and are found.
    assert!(damaged_seen > 50, "{damaged_seen} of 150 refused");
}

#[test]
fn hub_loads_are_refused_without_a_shaft_without_an_azimuth_or_with_a_second_thrust() {
    let fixture = format!(
        "{}/tests/fixtures/openfast/5MW_Land_DLL_WTurb.out",
        env!("CARGO_MANIFEST_DIR")
    );
    let model = |hub: &str| {
        format!("model = {{ kind = \"file\", path = \"{fixture}\", rotor_torque_channel = \"RotTorq\", hub_loads = {{ {hub} }} }}")
    };
    let shaft = "\n[rotor_support]\nrotor_mass_kg = 1.1e5\nthrust = false\n\
                 [[rotor_support.bearings]]\nname = \"a\"\nposition_m = 1.0\n\
                 radial_stiffness_npm = 1e10\naxial_stiffness_npm = 1e9\n\
                 [[rotor_support.bearings]]\nname = \"b\"\nposition_m = 3.0\n\
                 radial_stiffness_npm = 1e10\n";
    for (tag, hub, with_shaft, key, says) in [
        (
            "hub-no-shaft",
            "moment_channels = [\"LSSGagMya\", \"LSSGagMza\"]",
            false,
            "wind.model.hub_loads",
            "main shaft",
        ),
        (
            "hub-no-azimuth",
            "frame = \"rotating\", moment_channels = [\"LSSGagMya\", \"LSSGagMza\"]",
            true,
            "wind.model.hub_loads.azimuth_channel",
            "azimuth",
        ),
        (
            "hub-empty",
            "point_m = 1.0",
            true,
            "wind.model.hub_loads",
            "names no load",
        ),
        (
            "hub-two-azimuths",
            "frame = \"rotating\", moment_channels = [\"LSSGagMya\", \"LSSGagMza\"], azimuth_channel = \"Azimuth\", rotor_speed_channel = \"RotSpeed\"",
            true,
            "wind.model.hub_loads.rotor_speed_channel",
            "given twice",
        ),
    ] {
        let t = refused(
            tag,
            |s| {
                let s = s.replace("model = { kind = \"constant\" }", &model(hub));
                if with_shaft {
                    s + shaft
                } else {
                    s
                }
            },
            &[],
        );
        assert!(t.contains(key) && t.contains(says), "{tag}: {t}");
    }
    // The file's thrust beside the aerodynamics' would count it twice.
    let t = refused(
        "hub-two-thrusts",
        |s| {
            s.replace(
                "model = { kind = \"constant\" }",
                &model("thrust_channel = \"RotTorq\""),
            ) + &shaft.replace("thrust = false", "thrust = true")
        },
        &[],
    );
    assert!(t.contains("rotor_support.thrust"), "{t}");
}

#[test]
fn the_blades_thrust_shares_are_refused_without_a_thrust_or_a_hub_height() {
    let shaft = |extra: &str| {
        format!(
            "\n[rotor_support]\nrotor_mass_kg = 1.1e5\n{extra}\n\
             [[rotor_support.bearings]]\nname = \"a\"\nposition_m = 1.0\n\
             radial_stiffness_npm = 1e10\naxial_stiffness_npm = 1e9\n\
             [[rotor_support.bearings]]\nname = \"b\"\nposition_m = 3.0\n\
             radial_stiffness_npm = 1e10\n"
        )
    };
    for (tag, extra, key, says) in [
        (
            "blades-no-thrust",
            "thrust = false\naero_imbalance = 0.02",
            "rotor_support.aero_imbalance",
            "has none",
        ),
        (
            "blades-no-height",
            "wind_shear_exponent = 0.2",
            "rotor_support.hub_height_m",
            "needs the hub's height",
        ),
        (
            // nrel5mw-steady's R = 63 m: the thrust centre at 42 m.
            "blades-low-hub",
            "wind_shear_exponent = 0.2\nhub_height_m = 40.0",
            "rotor_support.hub_height_m",
            "reach the ground",
        ),
        (
            "blades-shear-range",
            "wind_shear_exponent = 1.5\nhub_height_m = 90.0",
            "rotor_support.wind_shear_exponent",
            "",
        ),
    ] {
        let t = refused(tag, |s| s + &shaft(extra), &[]);
        assert!(t.contains(key) && t.contains(says), "{tag}: {t}");
    }
}

#[test]
fn an_oversized_study_is_refused_unparsed_and_a_vast_matrix_at_its_longest_axis() {
    // A 5.6 M-entry wind list was parsed to 1.7 GB, then refused as `matrix.seeds`.
    let mut study = shipped("nrel5mw-steady");
    let pad = format!("# {}\n", "-".repeat(98));
    while study.len() < 5 << 20 {
        study.push_str(&pad);
    }
    let file = scenario_file("oversized", &study);
    let o = drivelanes(&["check", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("the scenario is 5.0 MiB; a scenario is at most 4 MiB"),
        "{}",
        text(&o)
    );
    // 15,000 wind speeds (within one argument's 128 kB) at 10,000 seeds: the cut belongs to the
    // wind list, the longest axis.
    let speeds: Vec<String> = (0..15_000)
        .map(|i| format!("{:.3}", 3.0 + i as f64 * 1e-3))
        .collect();
    let o = drivelanes(&[
        "check",
        "nrel5mw-steady",
        "--set",
        &format!("matrix.wind_speeds_mps=[{}]", speeds.join(",")),
        "--set",
        "matrix.seeds=10000",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("key `matrix.wind_speeds_mps`") && t.contains("15000 matrix.wind_speeds_mps"),
        "{}",
        &t[..t.len().min(2000)]
    );
}

#[test]
fn a_mesh_stiffness_neither_given_nor_derivable_is_refused() {
    // No stiffness and no face width to derive one from.
    let t = refused(
        "no-stiffness",
        |s| {
            s.replace("mesh_stiffness_npm = 6.950e9\n", "").replace(
                "face_width_m = 0.360                  # Nejad Table V (V2)\n",
                "",
            )
        },
        &[],
    );
    assert!(
        t.contains("key `drivetrain.stages[2].mesh_stiffness_npm`") && t.contains("face_width_m"),
        "{t}"
    );
    // From the geometry, but tips so short that eps_alpha is 1.06, below ISO 6336-1's 1.2.
    let t = refused(
        "short-tips",
        |s| {
            s.replace(
                "mesh_stiffness_npm = 6.950e9\n",
                "addendum_coefficient = 0.6\n",
            )
        },
        &[],
    );
    assert!(
        t.contains("key `drivetrain.stages[2].mesh_stiffness_npm`")
            && t.contains("contact ratio")
            && t.contains("eps_alpha >= 1.2"),
        "{t}"
    );
}
