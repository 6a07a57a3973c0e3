//! `[uncertain]`: each seed's draws reproducible, shared by every design and variant of the
//! seed and apart from the wind; a key that does not enter the model leaves every table bit for
//! bit; the sensitivity table against pandas and scipy on draws/ and lifetime_seeds/; and what is
//! refused.

mod common;
use common::*;
use std::path::Path;

/// The default study cut down: both variants at 11.4 m/s, LC0 and LC1, 2 s of record after a
/// 1 s transient, with `seeds` seeds.
fn cut(seeds: usize) -> Vec<String> {
    [
        "--cases",
        "design=LC0,design=LC1,wind_speed_mps=11.4",
        "--set",
        "study.duration_s=3",
        "--set",
        "study.transient_s=1",
        "--set",
    ]
    .iter()
    .map(|a| a.to_string())
    .chain([format!("matrix.seeds={seeds}")])
    .collect()
}

/// The cut-down default study run with `extra` arguments.
fn short_run(tag: &str, seeds: usize, extra: &[&str]) -> std::path::PathBuf {
    let args = cut(seeds);
    let mut args: Vec<&str> = args.iter().map(String::as_str).collect();
    args.extend_from_slice(extra);
    run_study(tag, "nrel5mw-ripple", &args)
}

/// (case, channel) -> [mean, std, min, max] bits, for comparisons bit for bit.
fn stat_bits(dir: &Path) -> std::collections::BTreeMap<(String, String), [u64; 4]> {
    stats(dir)
        .into_iter()
        .map(|(k, v)| (k, v.map(f64::to_bits)))
        .collect()
}

fn draws(dir: &Path) -> Vec<(i64, String, u64)> {
    let mut d: Vec<(i64, String, u64)> = rows(&table_files(dir, "draws")[0])
        .iter()
        .map(|r| {
            let seed = match r.get("seed") {
                Some(parquet::record::Field::Long(v)) => *v,
                other => panic!("seed {other:?}"),
            };
            (seed, s(r, "key"), f(r, "value").to_bits())
        })
        .collect();
    d.sort();
    d
}

#[test]
fn draws_are_reproducible_paired_and_leave_the_wind_as_it_was() {
    let a = short_run("draws-a", 3, &[]);
    let b = short_run("draws-b", 3, &[]);
    let none = short_run("draws-none", 3, &["--set", "uncertain={}"]);
    // The same study twice: the same draws and the same results, bit for bit.
    assert_eq!(draws(&a), draws(&b));
    assert_eq!(stat_bits(&a), stat_bits(&b));
    // Five keys of the default study, three seeds.
    assert_eq!(draws(&a).len(), 15, "{:?}", draws(&a));
    // The wind each case sees is the same with and without the draws, bit for bit; the loads
    // are not (the draws change the drivetrain).
    let (with, without) = (stat_bits(&a), stat_bits(&none));
    assert_eq!(with.len(), without.len());
    let mut differ = 0;
    for (k, v) in &with {
        if k.1 == "wind_speed_mps" {
            assert_eq!(v, &without[k], "{k:?}");
        } else if k.1 == "hss_mesh_force_n" && v != &without[k] {
            differ += 1;
        }
    }
    assert_eq!(
        differ, 12,
        "every case's HSS mesh force moves with its seed's draws"
    );
    assert!(!none.join("draws").exists() && !none.join("sensitivity").exists());

    // Paired: every variant of a seed carries the same draws, which are the draws table's; and
    // a key added later leaves the others' draws as they were (each key its own stream).
    let sets = [("matrix.seeds".to_string(), "3".to_string())];
    let prep = drivelanes::pipeline::prepare(Some("nrel5mw-ripple"), &sets, None, None).unwrap();
    assert_eq!(prep.drawn.len(), 2 * 3);
    for seed in 1..=3u64 {
        let of: Vec<_> = prep.drawn.iter().filter(|v| v.seed == Some(seed)).collect();
        assert_eq!(of.len(), 2);
        let damping = |i: usize| of[i].study.drivetrain.mesh_damping_ratio;
        assert_eq!(damping(0).to_bits(), damping(1).to_bits());
        let drawn = prep
            .draws
            .iter()
            .find(|d| d.seed == seed && d.key == "drivetrain.mesh_damping_ratio")
            .unwrap();
        assert_eq!(drawn.value.to_bits(), damping(0).to_bits());
        assert!((0.03..0.10).contains(&drawn.value));
        let hss = |i: usize| {
            of[i]
                .study
                .drivetrain
                .stages
                .iter()
                .find(|s| s.name() == "hss")
                .map(|s| format!("{s:?}"))
                .unwrap()
        };
        assert_eq!(hss(0), hss(1));
    }
    let added = shipped("nrel5mw-ripple")
        + "\"drivetrain.generator.inertia_kgm2\" = { distribution = \"normal\", mean = 534.0, std = 10.0, low = 500.0 }\n";
    let path = scenario_file("draws-added", &added);
    let wider =
        drivelanes::pipeline::prepare(Some(path.to_str().unwrap()), &sets, None, None).unwrap();
    assert_eq!(wider.draws.len(), 18);
    for d in &prep.draws {
        assert!(
            wider.draws.contains(d),
            "{d:?} changed when another key was added"
        );
    }
}

#[test]
fn a_key_that_does_not_enter_the_model_leaves_every_table_bit_for_bit() {
    // DT1 has no coupling: drawing its bodies' inertia runs every seed on its own program, and
    // those programs are the study's own, so every table but draws/ and sensitivity/ is as
    // without the key.
    let only = "uncertain={\"drivetrain.coupling.body_inertia_kgm2[0]\" = { distribution = \"uniform\", low = 10.0, high = 30.0 }}";
    let cases = "design=LC0,design=LC1,variant=DT1,wind_speed_mps=11.4";
    let args = |set: &'static str| {
        vec![
            "--cases",
            cases,
            "--set",
            "study.duration_s=3",
            "--set",
            "study.transient_s=1",
            "--set",
            "matrix.seeds=3",
            "--set",
            set,
        ]
    };
    let drawn = run_study("inert-key", "nrel5mw-ripple", &args(only));
    let plain = run_study("inert-none", "nrel5mw-ripple", &args("uncertain={}"));
    for table in [
        "channel_stats",
        "ldd",
        "damage",
        "lifetime",
        "lifetime_seeds",
    ] {
        let read = |d: &Path| -> Vec<String> {
            table_files(d, table)
                .iter()
                .flat_map(|p| rows(p))
                .map(|r| format!("{r:?}"))
                .collect()
        };
        assert_eq!(read(&drawn), read(&plain), "{table}");
    }
    assert_eq!(draws(&drawn).len(), 3);
    // The key is known not to enter DT1 (its ends leave DT1's program as it is), and every
    // row says so: no fit, no end changes.
    let sens = rows(&table_files(&drawn, "sensitivity")[0]);
    for r in &sens {
        assert_eq!(s(r, "standing"), "does_not_enter", "{r:?}");
        assert!(matches!(
            r.get("enters_model"),
            Some(parquet::record::Field::Bool(false))
        ));
    }
    let lifetime = rows(&table_files(&drawn, "lifetime")[0]);
    let changes = lifetime
        .iter()
        .filter(|r| {
            s(r, "design") == "LC1"
                && !matches!(
                    r.get("load_change_pct"),
                    Some(parquet::record::Field::Null) | None
                )
        })
        .count();
    assert!(changes > 5);
    assert_eq!(sens.len(), changes);
}

/// The sensitivity table recomputed from draws/ and lifetime_seeds/: per change the per-seed
/// log-ratio of the equivalent load against the baseline's, against each seed's draws: Spearman
/// by scipy; the joint least-squares fit on the keys that enter the variant by numpy, read at a
/// key's ends with the others at their means, with scipy's t quantile; the partial rank
/// correlation from numpy's least squares on scipy's ranks; Hays' omega squared over groups of
/// equal count (sorted by the draw, ties in seed order) by hand.
const SENSITIVITY: &str = r#"
import sys, numpy as np, pandas as pd, scipy.stats as st
d = sys.argv[1]
seeds = pd.read_parquet(f"{d}/lifetime_seeds")
draws = pd.read_parquet(f"{d}/draws")
sens = pd.read_parquet(f"{d}/sensitivity")
for t in (seeds, draws, sens):
    for c in t.columns:
        if str(t[c].dtype) == "category":
            t[c] = t[c].astype(str)
worst = {"rho": 0.0, "prcc": 0.0, "fit": 0.0, "ci": 0.0, "s1": 0.0}
def resid(v, on):
    if on.shape[1] == 0:
        return v - v.mean()
    a = np.column_stack([np.ones(len(v)), on])
    return v - a @ np.linalg.lstsq(a, v, rcond=None)[0]
n_rows = 0
for (des, var, comp, mode), g in sens.groupby(["design", "variant", "component", "mode"]):
    pick = lambda de: seeds[(seeds.design == de) & (seeds.variant == var) & (seeds.component == comp) & (seeds["mode"] == mode)].set_index("seed").equivalent_load
    ratio = np.log(pick(des) / pick("LC0")).dropna().sort_index()
    y = ratio.to_numpy(); n = len(y)
    col = {k: draws[draws.key == k].set_index("seed").value.reindex(ratio.index).to_numpy() for k in g.key}
    active = [k for k, e in zip(g.key, g.enters_model) if e]
    X = np.column_stack([col[k] for k in active]); Xc = X - X.mean(axis=0); yc = y - y.mean()
    C = np.linalg.inv(Xc.T @ Xc); b = C @ Xc.T @ yc
    dof = n - len(active) - 1; s2 = ((yc - Xc @ b) ** 2).sum() / dof
    R = np.column_stack([st.rankdata(col[k]) for k in active]); ry = st.rankdata(y)
    for _, r in g.iterrows():
        x = col[r.key]
        assert n == r.seeds, (n, r.seeds)
        rho = st.spearmanr(x, y).statistic
        worst["rho"] = max(worst["rho"], abs(rho - r.rank_correlation))
        if r.enters_model:
            j = active.index(r.key)
            others = np.delete(R, j, axis=1)
            prcc = np.corrcoef(resid(R[:, j], others), resid(ry, others))[0, 1]
            worst["prcc"] = max(worst["prcc"], abs(prcc - r.partial_rank_correlation))
            for end, c in [(r.low_value, "change_at_low"), (r.high_value, "change_at_high")]:
                dd = end - X[:, j].mean()
                fit = y.mean() + b[j] * dd
                half = st.t.ppf(0.975, dof) * np.sqrt(s2 * (1 / n + dd * dd * C[j, j]))
                worst["fit"] = max(worst["fit"], abs(100 * np.expm1(fit) - r[c + "_pct"]))
                # scipy's t quantile against the run's 4-digit table: within 1e-3 of the half-width.
                width = 100 * np.expm1(fit + half) - 100 * np.expm1(fit)
                worst["ci"] = max(worst["ci"], abs(100 * np.expm1(fit + half) - r[c + "_ci_high_pct"]) / width)
        else:
            assert r.standing == "does_not_enter" and np.isnan(r.change_at_low_pct), r
        k = int(r.groups)
        order = sorted(range(n), key=lambda i: (x[i], i))
        mean = y.mean(); total = ((y - mean) ** 2).sum(); between = within = 0.0
        for q in range(k):
            m = np.array([y[i] for i in order[q * n // k:(q + 1) * n // k]])
            between += len(m) * (m.mean() - mean) ** 2; within += ((m - m.mean()) ** 2).sum()
        msw = within / (n - k)
        worst["s1"] = max(worst["s1"], abs((between - (k - 1) * msw) / (total + msw) - r.first_order_index))
        n_rows += 1
print(n_rows, worst["rho"], worst["prcc"], worst["fit"], worst["ci"], worst["s1"])
"#;

#[test]
fn pandas_and_scipy_reproduce_the_sensitivity_table_from_draws_and_lifetime_seeds() {
    if python_with("pyarrow, pandas, scipy").is_none() {
        return;
    }
    let out = short_run("sensitivity", 8, &[]);
    let line = python(SENSITIVITY, &[out.to_str().unwrap()]);
    let v: Vec<f64> = line
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let (n, rho, prcc, fit, ci, s1) = (v[0], v[1], v[2], v[3], v[4], v[5]);
    // Both variants' LC1 changes, 5 keys each.
    assert!(n >= 50.0, "{line}");
    // The same arithmetic in another order: round-off, 1e-9 (of a correlation, a percent, an
    // index); the interval's t quantile is the run's 4-digit table against scipy's, so 1e-3 of
    // the half-width.
    assert!(
        rho < 1e-9 && prcc < 1e-9 && fit < 1e-9 && s1 < 1e-9,
        "{line}"
    );
    assert!(ci < 1e-3, "{line}");
}

#[test]
fn the_default_study_s_verdict_names_the_keys_that_decide_it() {
    let out = temp_path("default-verdict");
    let o = drivelanes(&[
        "run",
        "--out",
        out.to_str().unwrap(),
        "--cases",
        "variant=DT1,wind_speed_mps=11.4",
        "--set",
        "study.duration_s=4",
        "--set",
        "study.transient_s=2",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("Uncertain inputs: 5 key(s) drawn per seed"),
        "{t}"
    );
    // The HSS pinion root and the HSS DEL of DT1 LC1, each with its standing over the keys'
    // ranges and its two most influential keys.
    for group in ["HSS pinion root (hss_pinion)", "shaft DEL (hss)"] {
        let at = t
            .find(&format!("  DT1 LC1 {group}"))
            .unwrap_or_else(|| panic!("{group}: {t}"));
        let block: Vec<&str> = t[at..].lines().take(3).collect();
        assert!(
            block[0].contains("distinct from zero over the range of every key")
                || block[0].contains("changes sign within the range of")
                || block[0].contains("not distinct from zero at an end of the range of"),
            "{block:?}"
        );
        assert!(
            block[1].starts_with("    1. ") && block[2].starts_with("    2. "),
            "{block:?}"
        );
    }
}

/// The first line of `check`'s refusal of the default study with these settings.
fn refusal(sets: &[&str]) -> String {
    let mut args = vec!["check", "nrel5mw-ripple"];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    let o = drivelanes(&args);
    assert!(!o.status.success(), "accepted: {sets:?}");
    text(&o)
}

#[test]
fn keys_that_are_no_model_number_or_leave_the_valid_range_are_refused() {
    let one = |key: &str, dist: &str| format!("uncertain={{\"{key}\" = {dist}}}");
    let u = "{ distribution = \"uniform\", low = 0.03, high = 0.07 }";
    let t = refusal(&[&one("matrix.wind_speeds_mps[0]", u)]);
    assert!(t.contains("`[matrix]` shapes the cases"), "{t}");
    let t = refusal(&[&one("drivetrain.mesh_damping", u)]);
    assert!(t.contains("not a key of the study"), "{t}");
    let t = refusal(&[&one("drivetrain.stages.hss.teeth_pinion", u)]);
    assert!(t.contains("is a key of integer"), "{t}");
    let t = refusal(&[&one("drivetrain.stiffness_harmonics[3]", u)]);
    assert!(t.contains("has 1 element(s)"), "{t}");
    let wide = "{ distribution = \"uniform\", low = 0.03, high = 2.0 }";
    let t = refusal(&[&one("drivetrain.mesh_damping_ratio", wide)]);
    assert!(t.contains("at its high end (2)"), "{t}");
    let t = refusal(&[
        &one("drivetrain.mesh_damping_ratio", u),
        "variants.DT2.drivetrain.mesh_damping_ratio=0.06",
    ]);
    assert!(
        t.contains("variant `DT2` sets `drivetrain.mesh_damping_ratio`"),
        "{t}"
    );
    let t = refusal(&[&one(
        "drivetrain.mesh_damping_ratio",
        "{ distribution = \"normal\", mean = 0.05, std = 0.01, low = 0.06 }",
    )]);
    assert!(t.contains("outside its bounds"), "{t}");
    // Every seed's models are assembled before the run: a bounded number of seeds.
    let t = refusal(&["matrix.seeds=5001"]);
    assert!(t.contains("at most 5000 seeds"), "{t}");
}

#[test]
fn a_sharded_study_s_aggregate_rates_the_sensitivity_as_the_whole_run() {
    let whole = short_run("sens-whole", 4, &[]);
    let sharded = temp_path("sens-sharded");
    for part in ["1/2", "2/2"] {
        let cut = cut(4);
        let mut args = vec!["run", "nrel5mw-ripple", "--out", sharded.to_str().unwrap()];
        args.extend(["-q", "--shard", part]);
        args.extend(cut.iter().map(String::as_str));
        let o = drivelanes(&args);
        assert!(o.status.success(), "{}", text(&o));
    }
    // Each part wrote its own seeds' draws; together they are the whole run's.
    assert_eq!(table_files(&sharded, "draws").len(), 2);
    let mut parts: Vec<_> = table_files(&sharded, "draws")
        .iter()
        .flat_map(|p| rows(p))
        .map(|r| format!("{r:?}"))
        .collect();
    parts.sort();
    parts.dedup();
    let mut all: Vec<_> = rows(&table_files(&whole, "draws")[0])
        .iter()
        .map(|r| format!("{r:?}"))
        .collect();
    all.sort();
    assert_eq!(parts, all);
    let o = drivelanes(&["aggregate", sharded.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("Uncertain inputs: 5 key(s)"),
        "{}",
        text(&o)
    );
    let read = |d: &Path| -> Vec<String> {
        rows(&table_files(d, "sensitivity")[0])
            .iter()
            .map(|r| format!("{r:?}"))
            .collect()
    };
    // The lifetime tables of the parts are the whole run's to the last bit, and so is the
    // sensitivity rated from them.
    assert_eq!(read(&sharded), read(&whole));
}
