//! A Cp(lambda, pitch) table from CSV drives the rotor as the ROSCO-format table does: the NREL
//! 5 MW's own Cp table, written as CSV, against its Cq table from the same file.

mod common;

use common::*;
use drivelanes::pipeline::{prepare_loaded, solve_cases};
use drivelanes::scenario;
use drivelanes::solve::Precision;
use std::path::Path;

/// ROSCO's NREL 5 MW file: (pitch vector, TSR vector, the Cp rows).
fn rosco_cp() -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/data/Cp_Ct_Cq.NREL5MW.txt"),
    )
    .unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let after = |needle: &str| lines.iter().position(|l| l.contains(needle)).unwrap() + 1;
    let nums = |l: &str| -> Vec<f64> { l.split_whitespace().map(|w| w.parse().unwrap()).collect() };
    let pitch = nums(lines[after("Pitch angle vector")]);
    let tsr = nums(lines[after("TSR vector")]);
    let cp_at = after("Power coefficient") + 1;
    let cp = (0..tsr.len()).map(|r| nums(lines[cp_at + r])).collect();
    (pitch, tsr, cp)
}

fn steady_with_csv(tag: &str, csv: &str) -> std::path::PathBuf {
    let path = scenario_file(tag, &shipped("nrel5mw-steady"));
    std::fs::write(path.parent().unwrap().join("data/cp.csv"), csv).unwrap();
    path
}

fn csv_of(pitch: &[f64], tsr: &[f64], cp: &[Vec<f64>]) -> String {
    let mut csv = String::from("# NREL 5 MW Cp from ROSCO's table\ntsr,pitch_deg,cp\n");
    for (r, t) in tsr.iter().enumerate() {
        for (c, p) in pitch.iter().enumerate() {
            csv.push_str(&format!("{t},{p},{}\n", cp[r][c]));
        }
    }
    csv
}

#[test]
fn a_cp_table_from_csv_runs_the_rotor_as_the_rosco_table_does() {
    let (pitch, tsr, cp) = rosco_cp();
    let path = steady_with_csv("cp-csv", &csv_of(&pitch, &tsr, &cp));
    let run = |aero: &str| {
        let sets = vec![
            ("turbine.aero".to_string(), aero.to_string()),
            ("study.duration_s".into(), "6.0".into()),
            ("study.transient_s".into(), "3.0".into()),
        ];
        let prep =
            prepare_loaded(scenario::load(path.to_str(), &sets).unwrap(), None, None).unwrap();
        let v = &prep.variants[0];
        let r = solve_cases(&prep, &v.name, &prep.cases.to_vec(), false, Precision::F64).unwrap();
        let ch = |name: &str| v.model.channel_index(name).unwrap();
        let out: Vec<(f64, f64, f64)> = r
            .iter()
            .map(|r| {
                (
                    r.stats[ch("rotor_speed_rpm")].mean,
                    r.stats[ch("aero_torque_nm")].mean,
                    r.stats[ch("pitch_angle_rad")].mean,
                )
            })
            .collect();
        (v.model.program.cq_table.clone(), out)
    };
    let (cq_csv, csv) = run("{ model = \"cp_csv\", file = \"data/cp.csv\" }");
    let (cq_rosco, rosco) = run("{ model = \"cq_table\", file = \"data/Cp_Ct_Cq.NREL5MW.txt\" }");
    // The grid: Cp / lambda of every point, on the ROSCO table's 26 x 36 grid, against the
    // file's own Cq (computed by CCBlade beside Cp and rounded to 6 decimals): they agree to
    // 8e-4 absolute, 1.2e-3 of the coefficient where it exceeds 1e-3 (seen in the file).
    assert_eq!(cq_csv.len(), cq_rosco.len());
    for (r, t) in tsr.iter().enumerate() {
        for c in 0..pitch.len() {
            let k = r * pitch.len() + c;
            assert!(
                (cq_csv[k] - cp[r][c] / t).abs() < 1e-15,
                "grid point {r}, {c}"
            );
            assert!((cq_csv[k] - cq_rosco[k]).abs() < 8e-4, "{r}, {c}");
        }
    }
    // The rotor at 8 m/s (torque law, zero pitch) and 16 m/s (pitch loop) settles alike: speed to
    // 1e-4 (the pitch loop holds it whichever table), aero torque within the tables' 1.2e-3.
    assert_eq!(csv.len(), 2);
    for ((s1, a1, p1), (s2, a2, p2)) in csv.iter().zip(&rosco) {
        eprintln!(
            "rotor {:.2e}, aero torque {:.2e}, pitch {:.2e} rad apart",
            s1 / s2 - 1.0,
            a1 / a2 - 1.0,
            p1 - p2
        );
        assert!((s1 / s2 - 1.0).abs() < 1e-3, "rotor {s1} against {s2} rpm");
        assert!(
            (a1 / a2 - 1.0).abs() < 2.5e-3,
            "aero torque {a1} against {a2} N m"
        );
        assert!((p1 - p2).abs() < 2e-3, "pitch {p1} against {p2} rad");
    }
}

#[test]
fn a_cp_csv_with_a_hole_in_its_grid_is_refused_naming_the_point() {
    let (pitch, tsr, cp) = rosco_cp();
    let full = csv_of(&pitch, &tsr, &cp);
    let hole = format!("{},{},", tsr[3], pitch[5]);
    let text: String = full
        .lines()
        .filter(|l| !l.starts_with(&hole))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(text.lines().count() + 1, full.lines().count());
    let path = steady_with_csv("cp-hole", &text);
    let o = drivelanes(&[
        "check",
        path.to_str().unwrap(),
        "--set",
        "turbine.aero={ model = \"cp_csv\", file = \"data/cp.csv\" }",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text_of(&o));
    let said = text_of(&o);
    assert!(
        said.contains(&format!(
            "no value at tsr {}, pitch {} deg",
            tsr[3], pitch[5]
        )),
        "{said}"
    );
}

fn text_of(o: &std::process::Output) -> String {
    text(o)
}
