//! The lifetime's event classes (`[lifetime.events]`) against independent sums: the lifetime
//! and each class's contribution recomputed from damage/ and cases/ with the declared counts,
//! a doubled count, events of count zero against a study without them, pandas on the per-seed
//! rows, the verdict and report, and `fleet` with per-turbine event counts.

mod common;
use common::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// nrel5mw-lifetime cut to its events' second: records of 1.5 s from 19.5 s, every event
/// starting at 20 s (the dips' 0.2 s, the stops' brake ramp to 20.6 s and the start-ups'
/// connection inside the record). 84 cases.
const SHORT: &[&str] = &[
    "--set",
    "study.duration_s=21",
    "--set",
    "study.transient_s=19.5",
];

fn short_run(tag: &str, more: &[&str]) -> PathBuf {
    let mut args = SHORT.to_vec();
    args.extend_from_slice(more);
    run_study(tag, "nrel5mw-lifetime", &args)
}

fn lifetime_run() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| short_run("events", &[]))
}

/// (design, variant, component, mode, seed) -> damage, from the named rows' `damage` column.
type BySeed = BTreeMap<(String, String, String, String, u64), f64>;

/// The declared counts over a 20-year life and how each class spreads over the wind: (fault,
/// occurrences, site-weighted, wind speeds).
fn classes() -> Vec<(&'static str, &'static str, f64, bool)> {
    vec![
        ("start_ups", "startup", 500.0 * 20.0, true),
        ("emergency_stops", "estop", 10.0 * 20.0, true),
        ("voltage_dips", "dip90", 20.0 * 20.0, false),
    ]
}

/// The lifetime damage per seed and each class's, summed here from damage/ and cases/: the
/// weighting of docs/model.md written out again.
fn independent(run: &Path, dips_per_year: f64) -> (BySeed, BTreeMap<String, BySeed>) {
    let cases: BTreeMap<String, _> = rows(&run.join("cases/data.parquet"))
        .into_iter()
        .map(|r| (s(&r, "case_id"), r))
        .collect();
    // The site's bin probabilities, and each class's wind speeds, from the cases themselves.
    let mut p: BTreeMap<u64, f64> = BTreeMap::new();
    let mut speeds: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for c in cases.values() {
        let v = f(c, "wind_speed_mps");
        p.insert(v.to_bits(), f(c, "wind_bin_probability"));
        let of = speeds.entry(s(c, "fault")).or_default();
        if !of.contains(&v.to_bits()) {
            of.push(v.to_bits());
        }
    }
    let factor = 20.0 * 365.25 * 86400.0 * 0.97 / 1.5;
    let mut total = BySeed::new();
    let mut by_class: BTreeMap<String, BySeed> = BTreeMap::new();
    for d in rows(&run.join("damage/data.parquet")) {
        let c = &cases[&s(&d, "case_id")];
        let Some(damage) = (match d.get("damage") {
            Some(parquet::record::Field::Double(x)) => Some(*x),
            _ => None,
        }) else {
            continue;
        };
        let (fault, v) = (s(c, "fault"), f(c, "wind_speed_mps").to_bits());
        let (class, w) = if fault == "none" {
            ("production".to_string(), p[&v] * factor)
        } else {
            let (name, _, n, site) = classes().into_iter().find(|x| x.1 == fault).unwrap();
            let n = if name == "voltage_dips" {
                dips_per_year * 20.0
            } else {
                n
            };
            let of = &speeds[&fault];
            let q = if site {
                p[&v] / of.iter().map(|x| p[x]).sum::<f64>()
            } else {
                1.0 / of.len() as f64
            };
            (name.to_string(), n * q)
        };
        let key = (
            s(c, "design"),
            s(c, "variant"),
            s(&d, "component"),
            s(&d, "mode"),
            f(c, "seed") as u64,
        );
        *total.entry(key.clone()).or_default() += w * damage;
        *by_class.entry(class).or_default().entry(key).or_default() += w * damage;
    }
    (total, by_class)
}

/// Mean over seeds per (design, variant, component, mode).
fn means(per_seed: &BySeed) -> BTreeMap<(String, String, String, String), f64> {
    let mut sums: BTreeMap<_, (f64, f64)> = BTreeMap::new();
    for ((d, v, c, m, _), x) in per_seed {
        let e = sums
            .entry((d.clone(), v.clone(), c.clone(), m.clone()))
            .or_default();
        e.0 += x;
        e.1 += 1.0;
    }
    sums.into_iter().map(|(k, (s, n))| (k, s / n)).collect()
}

fn key4(r: &BTreeMap<String, parquet::record::Field>) -> (String, String, String, String) {
    (
        s(r, "design"),
        s(r, "variant"),
        s(r, "component"),
        s(r, "mode"),
    )
}

fn damage_of(r: &BTreeMap<String, parquet::record::Field>) -> Option<f64> {
    match r.get("damage") {
        Some(parquet::record::Field::Double(x)) => Some(*x),
        _ => None,
    }
}

/// Asserts every damage row of the table at `path` equals `want` to 1e-12 relative (the same
/// products over the same cases, summed in another order); returns how many it checked.
fn assert_damage_matches(
    path: &Path,
    want: &BTreeMap<(String, String, String, String), f64>,
) -> usize {
    let mut checked = 0;
    for r in rows(path) {
        let Some(d) = damage_of(&r) else { continue };
        let w = want[&key4(&r)];
        assert!(
            (d - w).abs() <= 1e-12 * w.abs(),
            "{:?}: {d} against {w}",
            key4(&r)
        );
        checked += 1;
    }
    checked
}

#[test]
fn the_lifetime_is_production_plus_every_class_to_1e_12() {
    let run = lifetime_run();
    let (total, by_class) = independent(run, 20.0);
    let want = means(&total);
    let checked = assert_damage_matches(&run.join("lifetime/data.parquet"), &want);
    assert!(checked > 50, "{checked} damage rows");
    let mut seen = 0;
    for r in rows(&run.join("lifetime_classes/data.parquet")) {
        let Some(d) = damage_of(&r) else { continue };
        let w = means(&by_class[&s(&r, "class")])[&key4(&r)];
        assert!(
            (d - w).abs() <= 1e-12 * w.abs(),
            "{:?} {}",
            key4(&r),
            s(&r, "class")
        );
        seen += 1;
    }
    assert_eq!(seen, checked * 4, "four classes per damage row");
    // The start-ups happen at 5.75 and 11.25 m/s only: their fault runs there alone.
    let startups = rows(&run.join("cases/data.parquet"))
        .iter()
        .filter(|c| s(c, "fault") == "startup")
        .map(|c| f(c, "wind_speed_mps"))
        .collect::<Vec<_>>();
    assert_eq!(startups.len(), 2 * 2 * 3, "2 speeds x 2 designs x 3 seeds");
    assert!(startups.iter().all(|&v| v == 5.75 || v == 11.25));
}

#[test]
fn doubling_a_class_count_doubles_its_contribution_and_leaves_the_others() {
    let run = lifetime_run();
    let doubled = short_run(
        "events-doubled",
        &["--set", "lifetime.events.voltage_dips.count_per_year=40"],
    );
    let classes = |r: &Path| -> BTreeMap<(String, String, String, String, String), f64> {
        rows(&r.join("lifetime_classes/data.parquet"))
            .iter()
            .filter_map(|x| {
                let k = key4(x);
                Some(((k.0, k.1, k.2, k.3, s(x, "class")), damage_of(x)?))
            })
            .collect()
    };
    let (a, b) = (classes(run), classes(&doubled));
    assert_eq!(a.len(), b.len());
    for (k, x) in &a {
        let y = b[k];
        if k.4 == "voltage_dips" {
            // A count of 40 is two of 20: one multiplication, exact but for the seeds' mean.
            assert!(
                (y - 2.0 * x).abs() <= 1e-12 * x.abs(),
                "{k:?}: {y} against 2 x {x}"
            );
        } else {
            assert_eq!(x.to_bits(), y.to_bits(), "{k:?}");
        }
    }
    // And the total is the independent sum with the doubled count.
    let want = means(&independent(&doubled, 40.0).0);
    assert!(assert_damage_matches(&doubled.join("lifetime/data.parquet"), &want) > 50);
}

#[test]
fn events_of_count_zero_give_the_lifetime_without_events_bit_for_bit() {
    // grid-dip cut down: with its dips counted zero times, and without the class at all.
    let cut = [
        "--set",
        "study.duration_s=6",
        "--set",
        "matrix.variants=[\"DT1\"]",
    ];
    let text = shipped("grid-dip");
    let zero = scenario_file(
        "zero-events",
        &text.replace(
            "count_per_year = 20                   # (U)",
            "count_per_year = 0",
        ),
    );
    let at = text.find("[lifetime.events.voltage_dips]").unwrap();
    let end = at + text[at..].find("[ldd]").unwrap();
    let none = scenario_file("no-events", &format!("{}{}", &text[..at], &text[end..]));
    let a = run_study("zero-events", zero.to_str().unwrap(), &cut);
    let b = run_study("no-events", none.to_str().unwrap(), &cut);
    for t in ["lifetime", "lifetime_seeds"] {
        let (x, y) = (
            rows(&a.join(format!("{t}/data.parquet"))),
            rows(&b.join(format!("{t}/data.parquet"))),
        );
        assert!(!x.is_empty());
        assert_eq!(x, y, "{t}");
    }
    assert!(a.join("lifetime_classes").exists() && !b.join("lifetime_classes").exists());
}

/// The documented one-liner on lifetime_seeds (whose damage includes every class), and its
/// extension to a class on lifetime_class_seeds, against the run's paired changes.
const PAIRED: &str = r#"
import sys, numpy as np, pandas as pd, scipy.stats as st
run = sys.argv[1]
def paired(table, extra, value):
    s = pd.read_parquet(f"{run}/{table}").query("variant == 'DT1' and component == 'hs_a' and mode == 'bearing'" + extra).pivot(index="seed", columns="design", values=value); r = np.log(s.LC1 / s.LC0)
    return 100 * np.expm1(r.mean() + np.array([0, -1, 1]) * st.t.ppf(0.975, len(r) - 1) * r.std() / np.sqrt(len(r)))
print(*paired("lifetime_seeds", "", "damage"))
life = pd.read_parquet(f"{run}/lifetime").query("variant == 'DT1' and component == 'hs_a' and mode == 'bearing' and design == 'LC1'").iloc[0]
print(life.damage_change_pct, life.damage_change_ci_low_pct, life.damage_change_ci_high_pct)
print(*paired("lifetime_class_seeds", " and `class` == 'emergency_stops'", "damage"))
c = pd.read_parquet(f"{run}/lifetime_classes").query("variant == 'DT1' and component == 'hs_a' and mode == 'bearing' and design == 'LC1' and `class` == 'emergency_stops'").iloc[0]
print(c.damage_change_pct, c.damage_change_ci_low_pct, c.damage_change_ci_high_pct)
"#;

#[test]
fn pandas_reproduces_the_paired_intervals_with_events() {
    if python_with("pyarrow, pandas, scipy").is_none() {
        return;
    }
    let lines = python(PAIRED, &[lifetime_run().to_str().unwrap()]);
    let v: Vec<Vec<f64>> = lines
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    for (pandas, run) in [(&v[0], &v[1]), (&v[2], &v[3])] {
        // The change: the same log-ratios, 1e-9 percent. The bounds: drivelanes' t(0.975, 2)
        // is 4.303 from tables, scipy's 4.302653, so 1e-4 of the interval's width.
        assert!((pandas[0] - run[0]).abs() < 1e-9, "{lines}");
        let width = pandas[2] - pandas[1];
        for k in 1..3 {
            assert!(
                (pandas[k] - run[k]).abs() <= 1e-4 * width + 1e-12,
                "{lines}"
            );
        }
    }
}

#[test]
fn the_verdict_and_the_report_name_the_classes_and_their_shares() {
    let run = lifetime_run();
    let o = drivelanes(&["report", run.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let html = std::fs::read_to_string(run.join("report.html")).unwrap();
    assert!(
        html.contains("Lifetime damage by class, variant DT1"),
        "no stacked chart"
    );
    // Every class is a legend entry and a hoverable segment of the chart.
    for class in ["production", "start_ups", "emergency_stops", "voltage_dips"] {
        assert!(html.contains(&format!("{class} (DLC")), "{class} segment");
    }
    // The segments' shares are the table's.
    let r = rows(&run.join("lifetime_classes/data.parquet"));
    let sun = r
        .iter()
        .find(|x| {
            s(x, "design") == "LC0"
                && s(x, "component") == "stage1_sun"
                && s(x, "mode") == "gear_flank"
                && s(x, "class") == "emergency_stops"
        })
        .unwrap();
    let share = format!("{:.1} %", 100.0 * f(sun, "damage_share"));
    assert!(
        html.contains(&format!("emergency_stops {share}")),
        "{share}"
    );
    // The verdict printed by the run lists what it counted.
    let again = drivelanes(&[
        "run",
        "nrel5mw-lifetime",
        "--out",
        temp_path("events-verdict").to_str().unwrap(),
        "--cases",
        "seed=1,seed=2,seed=3,wind_speed_mps=5.75",
        SHORT[0],
        SHORT[1],
        SHORT[2],
        SHORT[3],
    ]);
    let t = text(&again);
    assert!(again.status.success(), "{t}");
    assert!(t.contains("Events counted with production (DLC 1.2): emergency_stops (DLC 5.1) (fault estop): 10 a year, 200 over the life"), "{t}");
    assert!(t.contains("Their damage by class"), "{t}");
}

#[test]
fn fleet_adds_each_turbines_event_counts_and_refuses_an_unknown_class() {
    let run = lifetime_run();
    let dir = temp_path("events-fleet");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("turbines.csv");
    std::fs::write(
        &file,
        "turbine,design,variant,wind_speed_mps,hours,event,count\n\
         T1,LC0,DT1,5.75,4000,,\nT1,LC0,DT1,11.25,3000,,\nT1,LC0,DT1,16.75,1000,,\nT1,LC0,DT1,22.25,100,,\n\
         T1,LC0,DT1,,,start_ups,800\nT1,LC0,DT1,,,emergency_stops,7\nT1,LC0,DT1,,,start_ups,200\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = drivelanes(&[
        "fleet",
        run.to_str().unwrap(),
        "--turbines",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    // Independently: hours x 3600 / T_record x D per production case, and each occurrence the
    // class's damage per occurrence (its lifetime share per occurrence: N q D / N).
    let (_, by_class) = independent(run, 20.0);
    let cases: BTreeMap<String, _> = rows(&run.join("cases/data.parquet"))
        .into_iter()
        .map(|r| (s(&r, "case_id"), r))
        .collect();
    let hours = |v: f64| match v {
        5.75 => 4000.0,
        11.25 => 3000.0,
        16.75 => 1000.0,
        _ => 100.0,
    };
    let mut per_seed = BySeed::new();
    for d in rows(&run.join("damage/data.parquet")) {
        let c = &cases[&s(&d, "case_id")];
        if s(c, "design") != "LC0" || s(c, "fault") != "none" {
            continue;
        }
        let Some(x) = damage_of(&d) else { continue };
        let key = (
            s(c, "design"),
            s(c, "variant"),
            s(&d, "component"),
            s(&d, "mode"),
            f(c, "seed") as u64,
        );
        *per_seed.entry(key).or_default() += hours(f(c, "wind_speed_mps")) * 3600.0 / 1.5 * x;
    }
    for (class, n, life) in [
        ("start_ups", 1000.0, 10_000.0),
        ("emergency_stops", 7.0, 200.0),
    ] {
        for (k, x) in &by_class[class] {
            if k.0 == "LC0" {
                *per_seed.get_mut(k).unwrap() += n / life * x;
            }
        }
    }
    let want = means(&per_seed);
    let checked = assert_damage_matches(&out.join("fleet/data.parquet"), &want);
    assert!(checked > 20, "{checked}");
    // A class the run does not have: refused by name, nothing written.
    std::fs::write(
        &file,
        "turbine,wind_speed_mps,hours,event,count\nT1,5.75,10,,\nT1,,,normal_stops,3\n",
    )
    .unwrap();
    let refused = dir.join("refused");
    let o = drivelanes(&[
        "fleet",
        run.to_str().unwrap(),
        "--turbines",
        file.to_str().unwrap(),
        "--out",
        refused.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("event class `normal_stops`")
            && t.contains("emergency_stops, start_ups, voltage_dips"),
        "{t}"
    );
    assert!(!refused.join("fleet").exists());
}

#[test]
fn a_class_that_names_no_fault_of_the_matrix_is_refused_with_the_key() {
    let study = shipped("nrel5mw-lifetime").replace("fault = \"estop\"", "fault = \"e_stop\"");
    let path = scenario_file("events-bad", &study);
    let o = drivelanes(&["check", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("lifetime.events.emergency_stops.fault") && t.contains("startup, estop, dip90"),
        "{t}"
    );
    let study = shipped("nrel5mw-lifetime").replace(
        "count_per_year = 10                   # (U)",
        "count_per_year = 10\ncount_per_life = 3",
    );
    let o = drivelanes(&[
        "check",
        scenario_file("events-two", &study).to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("count_per_year and count_per_life"),
        "{}",
        text(&o)
    );
}
