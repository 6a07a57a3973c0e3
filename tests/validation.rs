//! docs/validation.md against the models: each seed paper's table rows beside what drivelanes
//! computes for them, generated here so that the committed document cannot go stale. The test
//! fails when the committed file differs from the generated one; `DRIVELANES_BLESS=1 cargo
//! test --release --test validation` writes it.

mod common;
use common::*;
use drivelanes::model::campbell;
use drivelanes::pipeline::prepare;
use std::fmt::Write as _;
use std::path::Path;

/// One row: what, the paper's value, drivelanes', the difference, why a difference remains.
struct Row {
    quantity: String,
    paper: String,
    ours: String,
    difference: String,
    reason: String,
}

fn row(quantity: &str, paper: f64, ours: f64, digits: usize, reason: &str) -> Row {
    Row {
        quantity: quantity.into(),
        paper: format!("{paper:.digits$}"),
        ours: format!("{ours:.digits$}"),
        difference: percent(ours, paper),
        reason: reason.into(),
    }
}

/// The difference in percent to 2 decimals; a difference that rounds to zero prints without
/// the sign of the round-off below it.
fn percent(ours: f64, paper: f64) -> String {
    let d = format!("{:+.2}", 100.0 * (ours / paper - 1.0));
    let d = if d == "-0.00" { "+0.00".to_string() } else { d };
    format!("{d} %")
}

/// A row of values printed to 4 significant digits in scientific notation.
fn row_e(quantity: &str, paper: f64, ours: f64, reason: &str) -> Row {
    Row {
        paper: format!("{paper:.4e}"),
        ours: format!("{ours:.4e}"),
        ..row(quantity, paper, ours, 0, reason)
    }
}

fn table(o: &mut String, rows: &[Row]) {
    let _ = writeln!(
        o,
        "| quantity | paper | drivelanes | difference | why a difference remains |"
    );
    let _ = writeln!(o, "|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {} |",
            r.quantity, r.paper, r.ours, r.difference, r.reason
        );
    }
    let _ = writeln!(o);
}

/// Paper 002's table 1 (contact ratios, mean and variable stiffness per gear pair) against the
/// GRC 750 kW's stiffness derived from its geometry alone, and eq. 4's mesh frequencies.
fn paper_002(o: &mut String) {
    // The shipped grc750 takes table 1's stiffnesses as given; without them (and without the
    // harmonics the scenario derives from them) the stiffness follows from the gear data.
    let text: String = shipped("grc750")
        .lines()
        .filter(|l| {
            ![
                "sun_planet_stiffness_npm",
                "ring_planet_stiffness_npm",
                "mesh_stiffness_npm",
                "stiffness_harmonics",
                "ring_planet_stiffness_harmonics",
            ]
            .iter()
            .any(|k| l.starts_with(&format!("{k} =")))
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let path = scenario_file("validation-grc", &text);
    let prep = prepare(Some(path.to_str().unwrap()), &[], None, None).expect("the edited GRC");
    let laws = &prep.variants[0].model.mesh_laws;
    let _ = writeln!(o, "## Paper 002: the NREL GRC 750 kW gearbox\n");
    let _ = writeln!(
        o,
        "Table 1 (transmission gear data) against `grc750` with its mesh stiffnesses and harmonics removed, so that they follow from the gear geometry (ISO 6336-1 method B, `docs/model.md`). The shipped `grc750` takes table 1's values as given.\n"
    );
    let shifts = "the GRC gears' profile shifts and tip diameters are not in the sources found; tips at 1 m_n over the reference circle, no shift, give a longer path of contact than the paper's";
    let method = "the paper's stiffness follows the method of its ref. [3], not ISO 6336-1";
    let profile = "the rectangular single/double-contact profile averaged over the overlap (docs/model.md); the paper's ref. [3] profile is not given";
    let width = "the scenario derives each face width from this ratio (its comment), so the two agree by construction";
    let mut rows = vec![];
    for (pair, law, eps_a, eps_b, km, a) in [
        (
            "planet/ring",
            "planetary ring-planet",
            1.5847,
            1.2456,
            5.7605e9,
            6.287e8,
        ),
        (
            "planet/sun",
            "planetary sun-planet",
            1.5456,
            1.2456,
            6.0827e9,
            7.276e8,
        ),
        ("IMS gear pair", "ims", 1.5208, 1.8668, 2.9956e9, 3.468e8),
        ("HS gear pair", "hss", 1.4538, 2.1562, 1.7947e9, 1.809e8),
    ] {
        let l = laws
            .iter()
            .find(|m| m.name == law)
            .unwrap_or_else(|| panic!("{law}"));
        let s = l.from_geometry.as_ref().expect("from the geometry");
        let g = &s.geometry;
        rows.push(row(
            &format!("{pair}: transverse contact ratio"),
            eps_a,
            g.transverse_contact_ratio(),
            4,
            shifts,
        ));
        rows.push(row(
            &format!("{pair}: axial contact ratio"),
            eps_b,
            g.overlap_ratio,
            4,
            width,
        ));
        // ISO's mean at the paper's own contact ratio: what the tips alone account for.
        let at_paper_eps =
            s.single_stiffness * (0.75 * eps_a + 0.25) * (l.mean_npm / s.mean_stiffness_per_width);
        rows.push(row_e(
            &format!("{pair}: average stiffness, N/m"),
            km,
            l.mean_npm,
            &format!(
                "{method}; at the paper's contact ratio ISO 6336-1 gives {at_paper_eps:.4e} N/m ({:+.1} %), the rest is the method",
                100.0 * (at_paper_eps / km - 1.0)
            ),
        ));
        rows.push(row_e(
            &format!("{pair}: variable stiffness (first harmonic), N/m"),
            a,
            l.mean_npm * l.amplitudes()[0],
            profile,
        ));
    }
    table(o, &rows);
    // Eq. 4: the mesh frequency of a pair is its pinion's (or the carrier's, against the fixed
    // ring) rotational frequency times its teeth; at 1800 rpm of the generator.
    let m = &prep.variants[0].model;
    let rotor_rpm = 1800.0 / m.gear_ratio;
    let ex = campbell::excitations(m, &[], 1);
    let f = |name: &str| {
        ex.iter()
            .find(|e| e.name == name)
            .unwrap_or_else(|| {
                panic!(
                    "{name} in {:?}",
                    ex.iter().map(|e| &e.name).collect::<Vec<_>>()
                )
            })
            .frequency_hz(rotor_rpm)
    };
    let _ = writeln!(
        o,
        "Eq. 4, mesh frequencies f_s Z at 1800 rpm of the generator:\n"
    );
    let kinematic = "none: the tooth counts and the ratio are the paper's";
    table(
        o,
        &[
            row(
                "HS mesh frequency, Hz",
                660.0,
                f("hss_mesh_1x"),
                2,
                kinematic,
            ),
            row(
                "IMS mesh frequency, Hz",
                172.5,
                f("ims_mesh_1x"),
                2,
                kinematic,
            ),
            row(
                "planetary mesh frequency, Hz",
                36.45,
                f("planetary_mesh_1x"),
                2,
                "none beyond the paper's rounding to 4 digits",
            ),
        ],
    );
}

/// Paper 004's tables of mesh frequencies, gear data and eigenfrequencies against
/// `helical-redesign`.
fn paper_004(o: &mut String) {
    let path = scenario_file("validation-helical", &shipped("helical-redesign"));
    let out = temp_path("validation-helical-modal");
    let r = drivelanes(&[
        "modal",
        path.to_str().unwrap(),
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let _ = writeln!(o, "## Paper 004: the helical stage of a 1.71 MW gearbox\n");
    let _ = writeln!(
        o,
        "`helical-redesign`, whose helical stage takes the paper's teeth, modules, helix angles and profile shifts (tables 6 and 10) with an assumed face width of 0.20 m; the planetary stages and every mass, inertia and other stiffness are scaled from the NREL 5 MW (the paper gives none).\n"
    );
    let mut rows = vec![];
    let modes = |v: &str| -> Vec<f64> {
        j[v]["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["frequency_hz"].as_f64().unwrap())
            .filter(|f| *f > 1.0)
            .collect()
    };
    let hss = |v: &str| modal_entry(&j, v, "meshes", "mesh", "hss");
    let mesh_f = |v: &str| {
        modal_entry(&j, v, "excitations", "name", "hss_mesh_1x")["frequency_hz_at_rated"]
            .as_f64()
            .unwrap()
    };
    let a_w_original = hss("original")["iso6336_1"]["working_centre_distance_m"]
        .as_f64()
        .unwrap();
    for (v, tables, f_paper, eigen) in [
        ("original", "4, 5", 933.47, vec![937.3]),
        ("modified", "7, 8", 720.3, vec![670.7, 777.4]),
        ("optimal", "11, 12", 661.53, vec![652.4, 777.6]),
    ] {
        rows.push(row(
            &format!("{v}: rated mesh frequency, Hz (table {})", &tables[..tables.find(',').unwrap()]),
            f_paper,
            mesh_f(v),
            2,
            "the planetary ratio 5.25^2 is this scenario's choice (the paper gives only the total 112.92), 3e-5 off",
        ));
        let ms = modes(v);
        for e in eigen {
            let nearest = ms
                .iter()
                .cloned()
                .min_by(|a, b| (a - e).abs().total_cmp(&(b - e).abs()))
                .unwrap();
            rows.push(row(
                &format!("{v}: eigenfrequency near the mesh frequency, Hz (table {})", &tables[tables.find(' ').unwrap() + 1..]),
                e,
                nearest,
                1,
                "the paper's model has elastic shafts, a flexible rear housing and load-dependent HSS bearings whose data it does not give; this lumped torsional model's nearest mode is shown",
            ));
        }
        if v != "original" {
            let a_w = hss(v)["iso6336_1"]["working_centre_distance_m"]
                .as_f64()
                .unwrap();
            rows.push(row(
                &format!("{v}: working centre distance over the original's (tables 6, 10: kept)"),
                1.0,
                a_w / a_w_original,
                5,
                "none beyond the 4 digits of the paper's profile shifts",
            ));
        }
    }
    table(o, &rows);
    let _ = writeln!(
        o,
        "Tables 9 and 13 (peak HSS accelerations against VDI 3834's 7.5 m/s^2: 20.49, 14.99 and 6.87 m/s^2 vertical): not produced. The scenario has no housing; the missing data are the housing's mass and mounting, the shafts' bending stiffness and the HSS bearings' stiffness curves, none of which the paper gives.\n"
    );
}

fn document() -> String {
    let mut o = String::new();
    let _ = writeln!(o, "# Validation against the seed papers\n");
    let _ = writeln!(
        o,
        "Generated by `tests/validation.rs` from the models (`DRIVELANES_BLESS=1 cargo test --release --test validation` rewrites it; the test fails when this file and the models disagree). Each row: the paper's value, drivelanes', the difference, and why a difference remains.\n"
    );
    paper_002(&mut o);
    paper_004(&mut o);
    let _ = writeln!(
        o,
        "## Paper 003: generator torque ripple on the NREL 5 MW\n"
    );
    let _ = writeln!(
        o,
        "Tables 6 to 9 (mean, standard deviation and DEL changes of LC1 and LC2 against LC0, DT1 and DT2) are not in this document yet: they need the `paper003` scenario with the paper's own load case (12 m/s at TI 0.15, PID speed tracking with constant torque above rated), which is not built."
    );
    o
}

#[test]
fn the_committed_validation_is_the_generated_one() {
    let generated = document();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/validation.md");
    if std::env::var_os("DRIVELANES_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "docs/validation.md is stale: run `DRIVELANES_BLESS=1 cargo test --release --test validation`\n--- generated ---\n{generated}"
    );
}
