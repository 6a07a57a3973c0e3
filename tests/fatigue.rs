//! Fatigue end to end: per-case damage from solved lanes, lifetime tables of a run, `aggregate`
//! and `rate gear`, each against a closed form or an independent route.

mod common;

use common::*;
use drivelanes::fatigue::assess::{case_damage, DamageRow};
use drivelanes::pipeline::{prepare, solve_cases, Prepared};
use drivelanes::solve::Precision;
use std::collections::BTreeMap;

fn sets(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// Damage rows of the DT1 case at 16 m/s of the steady study, with the given duration and a 1 s
/// transient; and the mean rotor speed of its record.
fn steady_damage(duration: &str) -> (Prepared, Vec<DamageRow>, f64) {
    let prep = prepare(
        Some("nrel5mw-steady"),
        &sets(&[
            ("study.duration_s", duration),
            ("study.transient_s", "1.0"),
            ("matrix.wind_speeds_mps", "[16.0]"),
        ]),
        Some("variant=DT1"),
        None,
    )
    .unwrap();
    let r = solve_cases(&prep, "DT1", &prep.cases.to_vec(), false, Precision::F64).unwrap();
    let v = &prep.variants[0];
    let record = prep.study.base.study.duration_s - 1.0;
    let rows = case_damage(&v.model, &v.study.fatigue, &v.rainflow, &r[0], record);
    let rotor = v.model.channel_index("rotor_speed_rpm").unwrap();
    let omega = r[0].stats[rotor].mean * std::f64::consts::PI / 30.0;
    (prep, rows, omega)
}

fn find<'a>(rows: &'a [DamageRow], component: &str, mode: &str) -> &'a DamageRow {
    rows.iter()
        .find(|r| r.component == component && r.mode == mode)
        .unwrap_or_else(|| panic!("no {component} {mode}"))
}

#[test]
fn doubling_the_record_doubles_gear_and_bearing_damage() {
    let (_, one, _) = steady_damage("3.0");
    let (_, two, _) = steady_damage("5.0");
    assert_eq!(one.len(), two.len());
    for (a, b) in one.iter().zip(&two) {
        if let (Some(da), Some(db)) = (a.damage, b.damage) {
            // Steady wind, so the last two seconds repeat the first two: twice the cycles in the
            // same bins. The part-period at the record's ends is what differs: stage 1 meshes 11
            // times a second, so 2 s hold 22 periods and the highest bins, which carry a damage
            // going as the stress to the 50th power beyond the knee, may gain or lose a visit of
            // a period in 22: hence 5 %.
            assert!(da > 0.0, "{} {} has no damage", a.component, a.mode);
            let ratio = db / da;
            assert!(
                (ratio - 2.0).abs() < 0.1,
                "{} {}: damage ratio {ratio}",
                a.component,
                a.mode
            );
            // Cycles are revolutions: twice, to the speed's small drift (1e-3).
            assert!((b.cycles / a.cycles - 2.0).abs() < 2e-3);
        }
    }
}

#[test]
fn planetary_cycle_counts_follow_the_relative_speeds() {
    let (prep, rows, omega) = steady_damage("2.0");
    let t = 1.0;
    let turns = |rad_per_s: f64| t * rad_per_s / std::f64::consts::TAU;
    // Stage 1 (ring fixed, carrier at rotor speed): the planet turns at omega zr/zp relative to
    // the carrier and meshes with the sun and the ring once each per relative turn; the sun turns
    // at omega zr/zs relative to it and meets 3 planets per turn; the ring turns at omega relative
    // to the carrier and meets 3 planets per turn. The LDDs count the deviation speeds too, which
    // in steady wind add well under 1e-3.
    let (zs, zp, zr) = (19.0, 17.0, 56.0);
    for (component, want) in [
        ("stage1_planet1", 2.0 * turns(omega * zr / zp)),
        ("stage1_sun", 3.0 * turns(omega * zr / zs)),
        ("stage1_ring", 3.0 * turns(omega)),
    ] {
        let got = find(&rows, component, "gear_root").cycles;
        assert!(
            (got / want - 1.0).abs() < 1e-3,
            "{component}: {got} cycles, expected {want}"
        );
    }
    // The HSS pinion: one contact per revolution at the rotor speed times the gear ratio.
    let ratio = prep.variants[0].model.gear_ratio;
    let got = find(&rows, "hss_pinion", "gear_flank").cycles;
    assert!((got / turns(omega * ratio) - 1.0).abs() < 1e-3, "{got}");
    // HS-A turns with the pinion: its revolutions are the pinion's.
    assert!((find(&rows, "hs_a", "bearing").cycles / got - 1.0).abs() < 1e-9);
}

#[test]
fn the_hss_bearing_loads_are_the_static_reactions_of_the_mesh_force() {
    let (prep, rows, _) = steady_damage("2.0");
    let v = &prep.variants[0];
    let r = solve_cases(&prep, "DT1", &prep.cases.to_vec(), false, Precision::F64).unwrap();
    let mesh = v.model.channel_index("hss_mesh_force_n").unwrap();
    let f = r[0].stats[mesh].mean;
    // Default positions: HS-A at -0.35 m, HS-B and HS-C at +0.30 and +0.45 m (their support at
    // +0.375 m). HS-A carries 0.375 / 0.725 of the in-plane force; HS-B and HS-C half of
    // 0.35 / 0.725 each plus half the axial force F_t tan(10 deg), F_t = F cos(alpha_t); their
    // P = F_r while F_a / F_r <= e = 0.43, else 0.4 F_r + 1.4 F_a.
    let at = (20f64.to_radians().tan() / 10f64.to_radians().cos()).atan();
    let fr_b = 0.5 * 0.35 / 0.725;
    let fa_b = 0.5 * at.cos() * 10f64.to_radians().tan();
    let p_b = if fa_b / fr_b <= 0.43 {
        fr_b
    } else {
        0.4 * fr_b + 1.4 * fa_b
    };
    for (name, share) in [("hs_a", 0.375 / 0.725), ("hs_b", p_b), ("hs_c", p_b)] {
        let c = v.model.channel_index(&format!("{name}_load_n")).unwrap();
        let p = r[0].stats[c].mean;
        assert!(
            (p / (share * f) - 1.0).abs() < 1e-9,
            "{name}: {p} vs {}",
            share * f
        );
        // The bearing's equivalent load over revolutions is within the LDD's bin quantisation
        // (half a bin of 3/64 of the rated load) of the mean load, the load being nearly steady.
        let eq = find(&rows, name, "bearing").equivalent_load;
        assert!((eq / p - 1.0).abs() < 0.03, "{name}: P_eq {eq} vs mean {p}");
    }
}

fn lifetime_rows(dir: &std::path::Path) -> Vec<BTreeMap<String, parquet::record::Field>> {
    rows(&dir.join("lifetime/data.parquet"))
}

fn opt(r: &BTreeMap<String, parquet::record::Field>, k: &str) -> Option<f64> {
    match &r[k] {
        parquet::record::Field::Null => None,
        _ => Some(f(r, k)),
    }
}

#[test]
fn the_default_study_rates_every_gear_bearing_and_shaft_against_the_baseline() {
    let out = temp_path("lifetime");
    let o = drivelanes(&[
        "run",
        "--set",
        "study.duration_s=3.0",
        "--set",
        "study.transient_s=1.0",
        "--set",
        "matrix.seeds=3",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("Verdict: lifetime equivalent load"),
        "{}",
        text(&o)
    );
    let life = lifetime_rows(&out);
    let mut gears = vec![];
    for stage in ["stage1", "stage2"] {
        gears.push(format!("{stage}_sun"));
        gears.push(format!("{stage}_ring"));
        for p in 1..=3 {
            gears.push(format!("{stage}_planet{p}"));
        }
    }
    gears.push("hss_pinion".into());
    gears.push("hss_wheel".into());
    for variant in ["DT1", "DT2"] {
        for design in ["LC0", "LC1", "LC2"] {
            let mine: Vec<_> = life
                .iter()
                .filter(|r| s(r, "variant") == variant && s(r, "design") == design)
                .collect();
            let has = |c: &str, m: &str| {
                mine.iter()
                    .any(|r| s(r, "component") == c && s(r, "mode") == m)
            };
            for g in &gears {
                assert!(
                    has(g, "gear_root") && has(g, "gear_flank"),
                    "{variant} {design} {g}"
                );
            }
            for b in ["hs_a", "hs_b", "hs_c"] {
                assert!(has(b, "bearing"), "{variant} {design} {b}");
            }
            for sh in ["lss", "hss"] {
                assert!(has(sh, "shaft_del"), "{variant} {design} {sh}");
            }
            for r in &mine {
                let change = opt(r, "load_change_pct");
                assert!(change.is_some(), "{r:?}");
                if design == "LC0" {
                    assert_eq!(change, Some(0.0));
                }
                // Three seeds: an interval around the mean, positive for positive quantities,
                // and one around the paired change, never below -100 %.
                assert_eq!(f(r, "seeds"), 3.0);
                let load = f(r, "equivalent_load");
                let (lo, hi) = (
                    opt(r, "equivalent_load_ci_low").unwrap(),
                    opt(r, "equivalent_load_ci_high").unwrap(),
                );
                assert!(0.0 < lo && lo <= load && load <= hi, "{r:?}");
                if let Some(d) = opt(r, "damage").filter(|d| *d > 0.0) {
                    let (lo, hi) = (
                        opt(r, "damage_ci_low").unwrap(),
                        opt(r, "damage_ci_high").unwrap(),
                    );
                    assert!(0.0 < lo && lo <= d && d <= hi, "{r:?}");
                }
                let (lo, hi) = (
                    opt(r, "load_change_ci_low_pct").unwrap(),
                    opt(r, "load_change_ci_high_pct").unwrap(),
                );
                assert!(
                    -100.0 < lo && lo <= change.unwrap() && change.unwrap() <= hi,
                    "{r:?}"
                );
                // A damage change only where the damage is within the S-N curve's range.
                if let Some(share) = opt(r, "damage_validated_share") {
                    if share < 0.99 {
                        assert_eq!(opt(r, "damage_change_pct"), None, "{r:?}");
                        assert!(s(r, "note").contains("beyond the S-N curve's end"), "{r:?}");
                    }
                }
            }
        }
    }
    let root = |design: &str| {
        life.iter()
            .find(|r| {
                s(r, "variant") == "DT1"
                    && s(r, "design") == design
                    && s(r, "component") == "hss_pinion"
                    && s(r, "mode") == "gear_root"
            })
            .map(|r| f(r, "damage"))
            .unwrap()
    };
    assert!(
        root("LC1") > root("LC0"),
        "LC1 {} vs LC0 {}",
        root("LC1"),
        root("LC0")
    );

    // aggregate recomputes the same table from cases.parquet and damage.parquet alone.
    let again = temp_path("aggregate");
    let o = drivelanes(&[
        "aggregate",
        out.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(lifetime_rows(&again), life);
    // The same folder twice holds every case twice, which aggregate refuses.
    let o = drivelanes(&["aggregate", out.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("is in both"), "{}", text(&o));
    // A folder of another study is refused by its scenario hash.
    let other = temp_path("aggregate-other");
    let o = drivelanes(&[
        "run",
        "nrel5mw-steady",
        "--set",
        "study.duration_s=1.5",
        "--set",
        "study.transient_s=1.0",
        "--out",
        other.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = drivelanes(&["aggregate", out.to_str().unwrap(), other.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("come from different studies"),
        "{}",
        text(&o)
    );
    // One seed: the interval is reported as not available, not as zero width.
    for r in lifetime_rows(&other) {
        assert_eq!(f(&r, "seeds"), 1.0);
        assert_eq!(
            (opt(&r, "equivalent_load_ci_low"), opt(&r, "damage_ci_high")),
            (None, None)
        );
        assert!(s(&r, "note").contains("no interval: 1 seed"), "{r:?}");
    }
}

const PINION: &str = "teeth = 24\nmating_teeth = 95\nnormal_module_m = 0.014\npressure_angle_deg = 20.0\nhelix_angle_deg = 10.0\nface_width_m = 0.360\n";

fn rate_gear(ldd: &str, gear: &str) -> serde_json::Value {
    let dir = temp_path("rate-gear");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("ldd.csv"), ldd).unwrap();
    std::fs::write(dir.join("gear.toml"), gear).unwrap();
    let o = drivelanes(&[
        "rate",
        "gear",
        "--ldd",
        dir.join("ldd.csv").to_str().unwrap(),
        "--gear",
        dir.join("gear.toml").to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn rate_gear_gives_a_constant_load_as_its_equivalent_and_damage_in_proportion() {
    // 45 kN m on the HSS pinion in three rows: T_eq is that load in both modes (each has its own
    // exponent, 8.738 and 6.611), exactly up to round-off.
    let once = rate_gear(
        "load,revolutions\n45000,1e7\n45000,2e7\n45000,5e6\n",
        PINION,
    );
    let twice = rate_gear(
        "load,revolutions\n45000,2e7\n45000,4e7\n45000,1e7\n",
        PINION,
    );
    for mode in ["gear_root", "gear_flank"] {
        let t = once[mode]["equivalent_load"].as_f64().unwrap();
        assert!((t / 45000.0 - 1.0).abs() < 1e-12, "{mode}: {t}");
        let (d1, d2) = (
            once[mode]["damage"].as_f64().unwrap(),
            twice[mode]["damage"].as_f64().unwrap(),
        );
        assert!(
            d1 > 0.0 && (d2 / d1 - 2.0).abs() < 1e-12,
            "{mode}: {d1} {d2}"
        );
    }
    // The flank by hand: sigma_H of 45 kN m through the ISO 6336-2 formula with the default
    // factors; N from Z_NT's finite-life line, (5e7 / N)^0.0756 = sigma_H / sigma_Hlim, if it is
    // above the limit, else from the reference line beyond the knee.
    let (m, z1, z2, b) = (0.014f64, 24.0f64, 95.0f64, 0.360f64);
    let beta = 10f64.to_radians();
    let at = (20f64.to_radians().tan() / beta.cos()).atan();
    let d1 = z1 * m / beta.cos();
    let ft = 45000.0 / (d1 / 2.0); // tangential force at the reference circle
    let beta_b = (beta.tan() * at.cos()).atan();
    let z_h = (2.0 * beta_b.cos() / (at.cos() * at.sin())).sqrt();
    let u = z2 / z1;
    let sigma_h = z_h * 189.8 * 0.9 / beta.cos().sqrt()
        * (ft * (u + 1.0) / (d1 * 1e3 * b * 1e3 * u)).sqrt()
        * 1.15f64.sqrt();
    let ratio = sigma_h / 1500.0;
    let n = if ratio > 1.0 {
        5e7 * ratio.powf(-1.0 / 0.0756)
    } else {
        5e7 * ratio.powf(-1.0 / 0.0306)
    };
    let want = 3.5e7 / n;
    let got = once["gear_flank"]["damage"].as_f64().unwrap();
    assert!(
        (got / want - 1.0).abs() < 1e-9,
        "{got} vs {want} (sigma_H {sigma_h})"
    );
}

#[test]
fn rate_gear_reads_the_hss_torque_ldd_of_a_run_and_rates_it_as_the_run_did() {
    let out = run_study(
        "torque-ldd",
        "nrel5mw-ripple",
        &[
            "--cases",
            "LC1-DT1-ws16-s1",
            "--set",
            "study.duration_s=4",
            "--set",
            "study.transient_s=2",
        ],
    );
    let ldd = rows(&out.join("ldd/data.parquet"));
    let revolutions = |component: &str| -> f64 {
        ldd.iter()
            .filter(|r| s(r, "component") == component && s(r, "quantity") == "torque")
            .map(|r| f(r, "revolutions"))
            .sum()
    };
    // Torque against revolutions for the HSS and each stage's output shaft: the HSS turns
    // at its mean speed over the 2 s record (the channel's mean, to the speed's ripple).
    let st = stats(&out);
    let hss_rpm = st[&("LC1-DT1-ws16-s1".to_string(), "hss_speed_rpm".to_string())][0];
    assert!((revolutions("hss") / (hss_rpm * 2.0 / 60.0) - 1.0).abs() < 1e-3);
    for shaft in ["stage1_shaft", "stage2_shaft"] {
        assert!(revolutions(shaft) > 0.0, "{shaft}");
    }
    let dir = temp_path("torque-ldd-gear");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("gear.toml"), PINION).unwrap();
    let (ldd_path, gear_path) = (out.join("ldd/data.parquet"), dir.join("gear.toml"));
    let rate = |extra: &[&str]| {
        let mut args = vec![
            "rate",
            "gear",
            "--ldd",
            ldd_path.to_str().unwrap(),
            "--gear",
            gear_path.to_str().unwrap(),
            "--json",
        ];
        args.extend_from_slice(extra);
        drivelanes(&args)
    };
    // The file holds many components: which one is asked for, with the list.
    let o = rate(&[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("say which with --component") && text(&o).contains("hss"));
    let o = rate(&["--component", "hss"]);
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The run rated the pinion from its mesh-force LDD, whose bins are the torque LDD's over the
    // base radius: the same T_eq and damage up to round-off (1e-9).
    let damage = rows(&out.join("damage/data.parquet"));
    for mode in ["gear_root", "gear_flank"] {
        let run = damage
            .iter()
            .find(|r| s(r, "component") == "hss_pinion" && s(r, "mode") == mode)
            .unwrap();
        let t = j[mode]["equivalent_load"].as_f64().unwrap();
        assert!(
            (t / f(run, "equivalent_load") - 1.0).abs() < 1e-9,
            "{mode}: {t}"
        );
        let d = j[mode]["damage"].as_f64().unwrap();
        assert!((d / f(run, "damage") - 1.0).abs() < 1e-9, "{mode}: {d}");
    }
}

/// ISO 6336 by hand, from the standard's formulas (reference/fatigue_methods.md 2.1 to 2.4) and
/// the study's inputs, not from the library's stress functions: the HSS pinion's (S_F, S_H) at
/// root and flank equivalent torques over `n_l` tooth cycles.
fn hss_pinion_safety(prep: &Prepared, t_root: f64, t_flank: f64, n_l: f64) -> (f64, f64) {
    use drivelanes::scenario::Stage;
    let Some(Stage::Parallel {
        teeth_wheel,
        teeth_pinion,
        normal_module_m,
        pressure_angle_deg,
        helix_angle_deg,
        face_width_m: Some(b),
        ..
    }) = prep.study.base.drivetrain.stages.last()
    else {
        panic!("the default study's last stage is the rated parallel HSS stage")
    };
    let k = &prep.study.base.fatigue.gear;
    let (z1, z2, mn) = (*teeth_pinion as f64, *teeth_wheel as f64, *normal_module_m);
    let beta = helix_angle_deg.to_radians();
    let alpha_t = (pressure_angle_deg.to_radians().tan() / beta.cos()).atan();
    let r_b = z1 * mn / (2.0 * beta.cos()) * alpha_t.cos();
    // ISO 6336-3 method B; F_t at the reference circle from the force on the line of action.
    let f_t = |torque: f64| torque / r_b * alpha_t.cos();
    let eps_beta = (b * beta.sin() / (std::f64::consts::PI * mn)).min(1.0);
    let y_beta = 1.0 - eps_beta * helix_angle_deg.min(30.0) / 120.0;
    let sigma_f = f_t(t_root) / (b * 1e3 * mn * 1e3)
        * k.form_factor_y_f
        * k.stress_correction_y_s
        * y_beta
        * k.rim_y_b
        * k.deep_tooth_y_dt
        * k.k_f_beta
        * k.k_f_alpha;
    // ISO 6336-2: Z_H without profile shift, Z_beta = cos(beta)^-1/2.
    let beta_b = (beta.tan() * alpha_t.cos()).atan();
    let z_h = k
        .zone_factor_z_h
        .unwrap_or_else(|| (2.0 * beta_b.cos() / (alpha_t.cos() * alpha_t.sin())).sqrt());
    let (u, d1) = (z2 / z1, z1 * mn / beta.cos() * 1e3);
    let sigma_h = k.single_contact_z_b * z_h * k.elasticity_z_e * k.contact_ratio_z_epsilon
        / beta.cos().sqrt()
        * (f_t(t_flank) * (u + 1.0) / (d1 * b * 1e3 * u)).sqrt()
        * (k.k_h_beta * k.k_h_alpha).sqrt();
    // Life factors of case-hardened steel as ISO 6336-3 and -2 tabulate them
    // (reference/fatigue_methods.md 2.3): Y_NT 2.5 to 1e3 cycles, (3e6/N)^0.115 to the knee at
    // 3e6, (3e6/N)^0.02 beyond; Z_NT 1.6 to 1e5, (5e7/N)^0.0756, (5e7/N)^0.0306 beyond.
    let curve = |n: f64, s: f64, n_s: f64, n_k: f64, finite: f64, beyond: f64| {
        if n <= n_s {
            s
        } else if n <= n_k {
            (n_k / n).powf(finite).min(s)
        } else {
            (n_k / n).powf(beyond)
        }
    };
    let y_nt = curve(n_l, 2.5, 1e3, 3e6, 0.115, 0.02);
    let z_nt = curve(n_l, 1.6, 1e5, 5e7, 0.0756, 0.0306);
    (
        k.sigma_flim_mpa * k.y_st * y_nt * k.root_life_factors / sigma_f,
        k.sigma_hlim_mpa * z_nt * k.flank_life_factors / sigma_h,
    )
}

#[test]
fn the_verdict_gives_the_hss_pinions_iso6336_safety_factors() {
    // One seed of LC0 on DT1 at the three wind speeds, 4 s of record: the safety factors at the
    // most loaded bin, against the hand computation from that bin's damage row.
    let out = temp_path("safety-factors");
    let o = drivelanes(&[
        "run",
        "nrel5mw-ripple",
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--json",
        "--cases",
        "design=LC0,variant=DT1,seed=1",
        "--set",
        "study.duration_s=14",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let safety = j["verdict"]["safety"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["gear"] == "hss_pinion")
        .cloned()
        .unwrap_or_else(|| panic!("no HSS pinion safety factors: {}", j["verdict"]));
    let ws = safety["wind_speed_mps"].as_f64().unwrap();
    let prep = prepare(Some("nrel5mw-ripple"), &[], None, None).unwrap();
    let damage = rows(&out.join("damage/data.parquet"));
    let case = format!("LC0-DT1-ws{ws}-s1");
    let of = |mode: &str| {
        damage
            .iter()
            .find(|r| {
                s(r, "case_id") == case && s(r, "component") == "hss_pinion" && s(r, "mode") == mode
            })
            .map(|r| (f(r, "equivalent_load"), f(r, "cycles")))
            .unwrap_or_else(|| panic!("no {mode} row of {case}"))
    };
    let ((t_root, n), (t_flank, _)) = (of("gear_root"), of("gear_flank"));
    // 20 years at availability 1 over the 4 s record.
    let n_l = n * 20.0 * 365.25 * 86_400.0 / 4.0;
    let (s_f, s_h) = hss_pinion_safety(&prep, t_root, t_flank, n_l);
    // 1e-9: the same formulas in another order of multiplication.
    for (got, want, name) in [
        (safety["s_f"].as_f64().unwrap(), s_f, "S_F"),
        (safety["s_h"].as_f64().unwrap(), s_h, "S_H"),
    ] {
        assert!(
            (got / want - 1.0).abs() < 1e-9,
            "{name}: {got} against {want}"
        );
    }
    // The most loaded bin: no other bin gives a smaller S_F.
    for other in [8.0, 11.4, 16.0] {
        let case = format!("LC0-DT1-ws{other}-s1");
        let r = damage
            .iter()
            .find(|r| {
                s(r, "case_id") == case
                    && s(r, "component") == "hss_pinion"
                    && s(r, "mode") == "gear_root"
            })
            .unwrap();
        let (t, n) = (f(r, "equivalent_load"), f(r, "cycles"));
        let (sf, _) = hss_pinion_safety(&prep, t, t, n * 20.0 * 365.25 * 86_400.0 / 4.0);
        assert!(
            sf >= s_f * (1.0 - 1e-12),
            "{other} m/s: S_F {sf} below {s_f} at {ws} m/s"
        );
    }
    // And the run's text prints them under the life-limiting components.
    let again = temp_path("safety-factors-text");
    let o = drivelanes(&[
        "run",
        "nrel5mw-ripple",
        "--out",
        again.to_str().unwrap(),
        "-q",
        "--cases",
        "design=LC0,variant=DT1,seed=1",
        "--set",
        "study.duration_s=14",
    ]);
    let t = text(&o);
    let line = format!(
        "DT1     LC0     hss_pinion     {ws:>10} {:>8.3} {:>8.3}",
        s_f, s_h
    );
    assert!(
        t.contains("ISO 6336 safety factors") && t.contains(&line),
        "{line}\n{t}"
    );
}
