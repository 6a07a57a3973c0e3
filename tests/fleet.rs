//! `drivelanes fleet`: turbines rated from their own wind histories against one run, checked
//! against the run's own tables: per-case damage times hours, and the lifetime table for a
//! turbine whose history is the site's distribution.

mod common;
use common::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const LIMIT: f64 = 1e-12;

/// One run shared by every test: two designs, two wind bins of 4 m/s with a Weibull site, two
/// turbulence intensities, three seeds (the fewest an interval takes), 3 s cases (1 s
/// transient, so a 2 s record).
fn run() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        run_study(
            "fleet-run",
            "nrel5mw-turbulent-short",
            &[
                "--set",
                "study.duration_s=3",
                "--set",
                "study.transient_s=1",
                "--set",
                "matrix.wind_bins={cut_in_mps=7.0,cut_out_mps=15.0,width_mps=4.0}",
                "--set",
                "matrix.designs=[\"LC0\",\"LC1\"]",
                "--set",
                "matrix.turbulence_intensities=[0.1,0.18]",
                "--set",
                "site.distribution={kind=\"weibull\",scale_mps=9.5,shape=2.1}",
                "--set",
                "fatigue.availability=0.97",
            ],
        )
    })
}

fn fleet(tag: &str, csv: &str, extra: &[&str]) -> (std::process::Output, PathBuf) {
    let dir = temp_path(tag);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("turbines.csv");
    std::fs::write(&file, csv).unwrap();
    let out = dir.join("out");
    let mut args = vec![
        "fleet",
        run().to_str().unwrap(),
        "--turbines",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    (drivelanes(&args), out)
}

type Row = BTreeMap<String, parquet::record::Field>;

fn fleet_rows(out: &Path) -> Vec<Row> {
    rows(&out.join("fleet/data.parquet"))
}

fn opt(r: &Row, k: &str) -> Option<f64> {
    match &r[k] {
        parquet::record::Field::Null => None,
        _ => Some(f(r, k)),
    }
}

fn find<'a>(rows: &'a [Row], turbine: &str, design: &str, component: &str, mode: &str) -> &'a Row {
    rows.iter()
        .find(|r| {
            s(r, "turbine") == turbine
                && s(r, "design") == design
                && s(r, "component") == component
                && s(r, "mode") == mode
        })
        .unwrap_or_else(|| panic!("no row {turbine} {design} {component} {mode}"))
}

/// The record length the run rated every case over, s.
fn record_s() -> f64 {
    let file = std::fs::File::open(run().join("damage/data.parquet")).unwrap();
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let r = SerializedFileReader::new(file).unwrap();
    let kv = r.metadata().file_metadata().key_value_metadata().unwrap();
    let life = kv
        .iter()
        .find(|k| k.key == "drivelanes.lifetime")
        .and_then(|k| k.value.clone())
        .unwrap();
    let v: serde_json::Value = serde_json::from_str(&life).unwrap();
    v["settings"]["record_s"].as_f64().unwrap()
}

#[test]
fn a_weibull_turbine_over_the_design_life_is_the_lifetime_table() {
    // The site's Weibull, the study's availability and its 20-year design life.
    let (o, out) = fleet(
        "weibull",
        "turbine,weibull_a_mps,weibull_k,availability,years\nW1,9.5,2.1,0.97,20\n",
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let fleet = fleet_rows(&out);
    let life = rows(&run().join("lifetime/data.parquet"));
    assert_eq!(fleet.len(), life.len(), "one fleet row per lifetime row");
    let mut damages = 0;
    for l in &life {
        let r = find(
            &fleet,
            "W1",
            &s(l, "design"),
            &s(l, "component"),
            &s(l, "mode"),
        );
        // LIMIT: the same (wind, intensity) weights and per-case values summed in another
        // order and scaled by 8766 h x 3600 s/h instead of 365.25 d x 86400 s/d.
        if let Some(want) = opt(l, "damage") {
            let got = opt(r, "damage").unwrap();
            assert!(
                want == 0.0 && got == 0.0 || (got / want - 1.0).abs() < LIMIT,
                "{} {}: {got} against {want}",
                s(l, "component"),
                s(l, "mode")
            );
            damages += 1;
        }
        let (got, want) = (f(r, "equivalent_load"), f(l, "equivalent_load"));
        assert!((got / want - 1.0).abs() < LIMIT, "{got} against {want}");
    }
    assert!(damages > 10, "gears and bearings have damage");
}

#[test]
fn a_single_bin_is_its_cases_damage_times_the_hours_and_doubled_hours_double_it() {
    let h = 777.0;
    let csv = format!(
        "turbine,wind_speed_mps,turbulence_intensity,hours,years\n\
         ONE,13,0.18,{h},1.5\n\
         A,9,0.1,1000,3\nA,9,0.18,2500,3\nA,13,0.1,400,3\nA,13,0.18,1900,3\n\
         B,9,0.1,2000,3\nB,9,0.18,5000,3\nB,13,0.1,800,3\nB,13,0.18,3800,3\n"
    );
    let (o, out) = fleet("single", &csv, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let fleet = fleet_rows(&out);
    // The cases of the bin, from the run's own tables.
    let cases = rows(&run().join("cases/data.parquet"));
    let ids: BTreeMap<String, (String, f64, f64, i64)> = cases
        .iter()
        .map(|c| {
            (
                s(c, "case_id"),
                (
                    s(c, "design"),
                    f(c, "wind_speed_mps"),
                    f(c, "turbulence_intensity"),
                    match &c["seed"] {
                        parquet::record::Field::Long(v) => *v,
                        other => panic!("{other:?}"),
                    },
                ),
            )
        })
        .collect();
    let damage = rows(&run().join("damage/data.parquet"));
    let per_hour = 3600.0 / record_s();
    let mut checked = 0;
    for d in damage.iter().filter(|d| s(d, "mode") != "shaft_del") {
        let (design, ws, ti, _) = &ids[&s(d, "case_id")];
        if !(*ws == 13.0 && *ti == 0.18 && design == "LC1") {
            continue;
        }
        // The mean over the three seeds of the bin's damage times the hours.
        let want: f64 = damage
            .iter()
            .filter(|e| {
                let (de, we, te, _) = &ids[&s(e, "case_id")];
                de == design
                    && *we == 13.0
                    && *te == 0.18
                    && s(e, "component") == s(d, "component")
                    && s(e, "mode") == s(d, "mode")
            })
            .map(|e| f(e, "damage") * h * per_hour)
            .sum::<f64>()
            / 3.0;
        let r = find(&fleet, "ONE", design, &s(d, "component"), &s(d, "mode"));
        let got = opt(r, "damage").unwrap();
        // LIMIT: three products summed in one order or another.
        assert!(
            want == 0.0 && got == 0.0 || (got / want - 1.0).abs() < LIMIT,
            "{got} against {want}"
        );
        assert!((f(r, "hours") - h).abs() < 1e-12);
        checked += 1;
    }
    assert!(checked > 10);
    // B is A with every bin's hours doubled over the same years.
    for a in fleet.iter().filter(|r| s(r, "turbine") == "A") {
        let b = find(
            &fleet,
            "B",
            &s(a, "design"),
            &s(a, "component"),
            &s(a, "mode"),
        );
        let (Some(da), Some(db)) = (opt(a, "damage"), opt(b, "damage")) else {
            continue;
        };
        if da == 0.0 {
            continue;
        }
        assert!((db / da - 2.0).abs() < LIMIT, "{db} against 2 x {da}");
        let (la, lb) = (opt(a, "life_years").unwrap(), opt(b, "life_years").unwrap());
        assert!((lb / la - 0.5).abs() < LIMIT, "{lb} against {la} / 2");
        // What is left from now: (1 - D) y / D, or none left once D reaches 1.
        let left = |d: f64| if d >= 1.0 { 0.0 } else { (1.0 - d) * 3.0 / d };
        let got = opt(b, "years_to_failure").unwrap();
        assert!((got - left(db)).abs() <= LIMIT * left(db).max(1.0));
    }
}

#[test]
fn history_outside_the_runs_bins_is_refused_with_the_bins_or_reported() {
    let csv = "turbine,wind_speed_mps,hours\nT1,9,100\nT1,21,40\nT2,13,10\nT2,5,7\n";
    let (o, out) = fleet("uncovered", csv, &[]);
    assert!(!o.status.success());
    let msg = text(&o);
    for want in [
        "`T1` 21 m/s: 40 h",
        "`T2` 5 m/s: 7 h",
        "--uncovered report",
        "9/0.1",
    ] {
        assert!(msg.contains(want), "`{want}` not in: {msg}");
    }
    assert!(
        !out.join("fleet").exists(),
        "a refused fleet writes nothing"
    );
    let (o, out) = fleet("uncovered-report", csv, &["--uncovered", "report"]);
    assert!(o.status.success(), "{}", text(&o));
    let fleet = fleet_rows(&out);
    let t1 = find(&fleet, "T1", "LC0", "hss_pinion", "gear_root");
    assert_eq!((f(t1, "hours"), f(t1, "uncovered_hours")), (100.0, 40.0));
    // Without an intensity column, each record spreads over the run's intensity bins by
    // P(TI | V): the hours on the run's bins still sum to the history's.
    let t2 = find(&fleet, "T2", "LC1", "hs_a", "bearing");
    assert!((f(t2, "hours") - 10.0).abs() < 1e-12);
    assert_eq!(f(t2, "uncovered_hours"), 7.0);
}

#[test]
fn a_fleet_file_that_names_what_the_run_lacks_gets_a_clear_message() {
    let cases: &[(&str, &[&str])] = &[
        (
            "turbine,design,wind_speed_mps,hours\nT1,LC7,9,10\n",
            &["turbine `T1` is design LC7", "LC0, LC1"],
        ),
        (
            "turbine,wind_speed_mps,hour\nT1,9,10\n",
            &["unknown column `hour`", "did you mean `hours`"],
        ),
        (
            "turbine,wind_speed_mps,hours\nT1,9,-3\n",
            &["row 2", "`hours` = -3"],
        ),
        (
            "turbine,wind_speed_mps,hours,years\nT1,9,3,1\nT1,13,3,2\n",
            &["row 3", "one value per turbine"],
        ),
        (
            "turbine,weibull_a_mps,weibull_k,availability\nW,9,2,1\n",
            &["no column `years`"],
        ),
    ];
    for (i, (csv, wants)) in cases.iter().enumerate() {
        let (o, out) = fleet(&format!("bad{i}"), csv, &[]);
        assert!(!o.status.success(), "{csv}");
        let msg = text(&o);
        for w in *wants {
            assert!(msg.contains(w), "`{w}` not in: {msg}");
        }
        assert!(!out.join("fleet").exists());
    }
}

#[test]
fn a_parquet_history_gives_the_numbers_of_its_csv() {
    if python_with("pandas, pyarrow").is_none() {
        return;
    }
    let csv = "turbine,wind_speed_mps,turbulence_intensity,hours\nP,9,0.1,100\nP,13,0.18,50\n";
    let (o, from_csv) = fleet("csv", csv, &[]);
    assert!(o.status.success(), "{}", text(&o));
    let dir = temp_path("parquet-history");
    std::fs::create_dir_all(&dir).unwrap();
    let (c, p) = (dir.join("t.csv"), dir.join("t.parquet"));
    std::fs::write(&c, csv).unwrap();
    python(
        "import sys, pandas as pd; pd.read_csv(sys.argv[1]).to_parquet(sys.argv[2])",
        &[c.to_str().unwrap(), p.to_str().unwrap()],
    );
    let out = dir.join("out");
    let o = drivelanes(&[
        "fleet",
        run().to_str().unwrap(),
        "--turbines",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let (a, b) = (fleet_rows(&from_csv), fleet_rows(&out));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(opt(x, "damage"), opt(y, "damage"));
    }
}

#[test]
fn the_fleet_table_goes_into_the_run_and_the_report_ranks_its_turbines() {
    let copy = temp_path("fleet-report");
    copy_dir(run(), &copy);
    let dir = temp_path("fleet-report-file");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("t.csv");
    // Three turbines of one design with growing hours: the most hours, the least life left.
    std::fs::write(
        &file,
        "turbine,design,variant,wind_speed_mps,hours,years\n\
         few,LC0,DT1,9,100,1\nsome,LC0,DT1,9,1000,1\nmany,LC0,DT1,13,9000,1\n",
    )
    .unwrap();
    let o = drivelanes(&[
        "fleet",
        copy.to_str().unwrap(),
        "--turbines",
        file.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let fleet = fleet_rows(&copy);
    // The least years to D = 1 per turbine, from the table.
    let least = |t: &str| {
        fleet
            .iter()
            .filter(|r| s(r, "turbine") == t)
            .filter_map(|r| opt(r, "years_to_limit"))
            .fold(f64::INFINITY, f64::min)
    };
    let mut order = ["few", "some", "many"];
    order.sort_by(|a, b| least(a).total_cmp(&least(b)));
    assert_eq!(order[0], "many", "{:?}", order.map(least));
    let o = drivelanes(&["report", copy.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let html = std::fs::read_to_string(copy.join("report.html")).unwrap();
    let page = &html[html.find("<section id=\"fleet\">").expect("a fleet page")..];
    let at = |t: &str| page.find(&format!("<td>{t}</td>")).unwrap();
    assert!(at(order[0]) < at(order[1]) && at(order[1]) < at(order[2]));
    // A run without a fleet table has no fleet page.
    let o = drivelanes(&[
        "report",
        run().to_str().unwrap(),
        "--out",
        dir.join("r.html").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(!std::fs::read_to_string(dir.join("r.html"))
        .unwrap()
        .contains("id=\"fleet\""));
}
