//! Tests of the lifetime weighting (`super`): weights, intervals, pairing, order independence.
use super::*;
use crate::fatigue::events::EventClass;
use crate::fatigue::lifetime_tables::ClassRow;

/// Lifetime rows from every case's damage rows; `damage[i]` belongs to `cases[i]`.
fn lifetime(
    cases: &[CaseWeight],
    damage: &[Option<Vec<DamageRow>>],
    settings: &LifetimeSettings,
    baseline: &str,
) -> Vec<LifetimeRow> {
    let mut l = Lifetime::expecting(settings.clone(), baseline, cases);
    for (c, d) in cases.iter().zip(damage) {
        l.add(c, d.as_deref());
    }
    l.tables().rows
}

/// A damage row of `mode`, named as the tables name it.
fn row(component: &str, mode: &str, damage: f64) -> DamageRow {
    DamageRow {
        component: component.into(),
        mode: FailureMode::parse(mode).unwrap(),
        exponent: 3.0,
        equivalent_load: 1.0,
        unit: "N".into(),
        cycles: 1.0,
        damage: Some(damage),
        equivalent_cycles: None,
        damage_beyond_curve: None,
    }
}

fn case(design: &str, ws: f64, seed: u64, p: Option<f64>) -> CaseWeight {
    CaseWeight {
        case_id: format!("{design}-ws{ws}-s{seed}-{}", p.unwrap_or(0.0)),
        design: design.into(),
        variant: "DT1".into(),
        wind_speed_mps: ws,
        turbulence_intensity: None,
        seed,
        probability: p,
        turbulence_probability: None,
        fault: "none".into(),
    }
}

#[test]
fn the_weights_are_the_bin_probabilities() {
    // Two bins with probabilities 0.3 and 0.7, one seed: D = T (0.3 d1 + 0.7 d2).
    let cases = vec![
        case("LC0", 8.0, 1, Some(0.3)),
        case("LC0", 12.0, 1, Some(0.7)),
    ];
    let damage = vec![
        Some(vec![row("hs_a", "bearing", 2e-9)]),
        Some(vec![row("hs_a", "bearing", 5e-9)]),
    ];
    let s = LifetimeSettings {
        design_life_years: 20.0,
        availability: 0.95,
        record_s: 600.0,
        production_dlc: None,
        events: vec![],
    };
    let out = lifetime(&cases, &damage, &s, "LC0");
    let t = 20.0 * 365.25 * 86400.0 * 0.95 / 600.0;
    let want = t * (0.3 * 2e-9 + 0.7 * 5e-9);
    assert!((out[0].damage.unwrap() / want - 1.0).abs() < 1e-12);
    // One seed: no interval, rather than one of zero width, and a note that says so.
    assert_eq!((out[0].damage_ci, out[0].seeds), (None, 1));
    assert!(out[0]
        .note
        .as_deref()
        .unwrap()
        .contains("no interval: 1 seed"));
    assert_eq!(out[0].load_change.unwrap().change_pct, 0.0);
}

/// Listed wind speeds weigh equally and their intensity bins by their conditional
/// probabilities: D = T sum_v (1/2) sum_j P(j | v) d(v, j), whatever order the cases come in.
#[test]
fn intensity_bins_weigh_by_their_probability_given_the_wind_speed() {
    let mut cases = vec![];
    let mut damage = vec![];
    let mut want = 0.0;
    let mut order = vec![];
    for (ws, p) in [(8.0, [0.25, 0.75]), (12.0, [0.6, 0.4])] {
        for (j, (ti, pj)) in [0.08, 0.16].into_iter().zip(p).enumerate() {
            let d = (1.0 + ws + 10.0 * j as f64) * 1e-9;
            want += 0.5 * pj * d;
            let mut c = case("LC0", ws, 1, None);
            c.case_id = format!("LC0-ws{ws}-ti{ti}-s1");
            c.turbulence_intensity = Some(ti);
            c.turbulence_probability = Some(pj);
            order.push((c, Some(vec![row("hs_a", "bearing", d)])));
        }
    }
    order.reverse();
    for (c, d) in order {
        cases.push(c);
        damage.push(d);
    }
    let s = LifetimeSettings {
        design_life_years: 1.0,
        availability: 1.0,
        record_s: 365.25 * 86400.0,
        production_dlc: None,
        events: vec![],
    };
    let out = lifetime(&cases, &damage, &s, "LC0");
    // 1e-12: four products summed in another order.
    assert!((out[0].damage.unwrap() / want - 1.0).abs() < 1e-12);
}

#[test]
fn seeds_give_a_student_t_interval_and_the_baseline_a_change() {
    // Three seeds of LC0 and LC1 at one bin; LC1 damages twice as much.
    let mut cases = vec![];
    let mut damage = vec![];
    for (d, k) in [("LC0", 1.0), ("LC1", 2.0)] {
        for (seed, v) in [(1, 1.0), (2, 2.0), (3, 3.0)] {
            cases.push(case(d, 10.0, seed, None));
            damage.push(Some(vec![row("hss_pinion", "gear_root", k * v * 1e-9)]));
        }
    }
    let s = LifetimeSettings {
        design_life_years: 1.0,
        availability: 1.0,
        record_s: 365.25 * 86400.0,
        production_dlc: None,
        events: vec![],
    };
    let out = lifetime(&cases, &damage, &s, "LC0");
    let lc0 = &out[0];
    // mean 2e-9, sample sd 1e-9, t(0.975, 2) = 4.303: on the log scale the half width is
    // 4.303 cv / sqrt(3) with cv = 1/2, and the interval 2e-9 exp(+-h) stays positive.
    assert!((lc0.damage.unwrap() - 2e-9).abs() < 1e-21);
    let h = 4.303 * 0.5 / 3f64.sqrt();
    let (lo, hi) = lc0.damage_ci.unwrap();
    assert!((hi / (2e-9 * h.exp()) - 1.0).abs() < 1e-12);
    assert!((lo / (2e-9 * (-h).exp()) - 1.0).abs() < 1e-12);
    // Every seed of LC1 is twice LC0's: the paired change is +100 % with no width, though
    // the seeds spread by a factor of three.
    let c = out[1].damage_change.unwrap();
    assert!((c.change_pct - 100.0).abs() < 1e-9);
    let (lo, hi) = c.interval_pct.unwrap();
    assert!((lo - 100.0).abs() < 1e-9 && (hi - 100.0).abs() < 1e-9);
}

#[test]
fn fault_cases_stay_out_of_the_lifetime() {
    let mut stop = case("LC0", 8.0, 1, None);
    stop.fault = "estop".into();
    let cases = vec![case("LC0", 8.0, 1, None), stop];
    let damage = vec![
        Some(vec![row("x", "bearing", 1.0)]),
        Some(vec![row("x", "bearing", 100.0)]),
    ];
    let s = LifetimeSettings {
        design_life_years: 1.0,
        availability: 1.0,
        record_s: 365.25 * 86400.0,
        production_dlc: None,
        events: vec![],
    };
    let out = lifetime(&cases, &damage, &s, "LC0");
    assert_eq!(out.len(), 1);
    assert!((out[0].damage.unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn a_missing_case_drops_its_seed_only() {
    let cases = vec![
        case("LC0", 8.0, 1, None),
        case("LC0", 12.0, 1, None),
        case("LC0", 8.0, 2, None),
        case("LC0", 12.0, 2, None),
    ];
    let damage = vec![
        Some(vec![row("x", "bearing", 1.0)]),
        Some(vec![row("x", "bearing", 1.0)]),
        Some(vec![row("x", "bearing", 1.0)]),
        None,
    ];
    let s = LifetimeSettings {
        design_life_years: 1.0,
        availability: 1.0,
        record_s: 365.25 * 86400.0,
        production_dlc: None,
        events: vec![],
    };
    let out = lifetime(&cases, &damage, &s, "LC0");
    assert_eq!(out[0].seeds, 1);
    assert!((out[0].damage.unwrap() - 1.0).abs() < 1e-12);
}

#[test]
fn any_order_of_the_cases_gives_the_same_bits() {
    // Three seeds over three bins with damages that do not sum exactly in floating point:
    // study order, reversed, and bins of one seed before another's.
    let mut cases = vec![];
    let mut damage = vec![];
    for (b, ws) in [8.0, 11.4, 16.0].into_iter().enumerate() {
        for seed in 1..=3u64 {
            cases.push(case("LC0", ws, seed, Some([0.1, 0.7, 0.2][b])));
            let d = 1e-9 * (1.0 + 0.1 * seed as f64).powi(b as i32 + 3) / 3.0;
            damage.push(Some(vec![row("hs_a", "bearing", d)]));
        }
    }
    let s = LifetimeSettings {
        design_life_years: 20.0,
        availability: 0.97,
        record_s: 600.0,
        production_dlc: None,
        events: vec![],
    };
    let forward = lifetime(&cases, &damage, &s, "LC0");
    let rev_cases: Vec<CaseWeight> = cases.iter().rev().cloned().collect();
    let rev_damage: Vec<_> = damage.iter().rev().cloned().collect();
    let reversed = lifetime(&rev_cases, &rev_damage, &s, "LC0");
    let order = [4, 0, 8, 1, 5, 2, 7, 3, 6];
    let mixed = lifetime(
        &order.map(|i| cases[i].clone()),
        &order.map(|i| damage[i].clone()),
        &s,
        "LC0",
    );
    for other in [&reversed, &mixed] {
        assert_eq!(
            forward[0].damage.unwrap().to_bits(),
            other[0].damage.unwrap().to_bits()
        );
        assert_eq!(
            forward[0].damage_ci.unwrap().0.to_bits(),
            other[0].damage_ci.unwrap().0.to_bits()
        );
    }
    // And the value is the climate sum: mean over seeds of sum_b w_b T d(b, s).
    let t = s.time_factor();
    let want: f64 = (1..=3)
        .map(|seed| {
            (0..3)
                .map(|b| {
                    [0.1, 0.7, 0.2][b] * t * 1e-9 * (1.0 + 0.1 * seed as f64).powi(b as i32 + 3)
                        / 3.0
                })
                .sum::<f64>()
        })
        .sum::<f64>()
        / 3.0;
    assert!((forward[0].damage.unwrap() / want - 1.0).abs() < 1e-14);
}

#[test]
fn the_lifetime_del_is_damage_consistent() {
    // Two bins, p = 1/2 each, DELs 1 and 2 at m = 4 over equal N_eq: the lifetime DEL is
    // ((1 + 16) / 2)^(1/4) = 1.7075, not the mean 1.5 (reference 6.2's weighting point).
    let cases = vec![
        case("LC0", 8.0, 1, Some(0.5)),
        case("LC0", 12.0, 1, Some(0.5)),
    ];
    let del = |v: f64| DamageRow {
        component: "lss".into(),
        mode: FailureMode::ShaftDel,
        exponent: 4.0,
        equivalent_load: v,
        unit: "N m".into(),
        cycles: 10.0,
        damage: None,
        equivalent_cycles: Some(600.0),
        damage_beyond_curve: None,
    };
    let damage = vec![Some(vec![del(1.0)]), Some(vec![del(2.0)])];
    let s = LifetimeSettings {
        design_life_years: 20.0,
        availability: 1.0,
        record_s: 600.0,
        production_dlc: None,
        events: vec![],
    };
    let out = lifetime(&cases, &damage, &s, "LC0");
    assert!((out[0].equivalent_load - 8.5f64.powf(0.25)).abs() < 1e-12);
    assert_eq!(out[0].damage, None);
}

#[test]
fn paired_equivalent_load_changes_are_the_closed_form_of_the_per_seed_factors() {
    // Three seeds over two bins. The baseline's loads differ per seed and bin; LC1's are
    // the baseline's times exp(e_s) at every bin, so every seed's lifetime T_eq is the
    // baseline's times exp(e_s) (the damage-consistent sum is homogeneous of degree one), and
    // the paired change is exp(mean e) - 1 with the t interval of e, however the seeds spread.
    let e = [0.030, 0.036, 0.024];
    let mut cases = vec![];
    let mut damage = vec![];
    for (d, factor) in [("LC0", [1.0; 3]), ("LC1", e.map(f64::exp))] {
        for (b, ws) in [8.0, 16.0].into_iter().enumerate() {
            for seed in 1..=3u64 {
                cases.push(case(d, ws, seed, Some([0.4, 0.6][b])));
                let load = 1e4 * (1.0 + 0.3 * seed as f64) * (1.0 + b as f64);
                damage.push(Some(vec![DamageRow {
                    component: "hss_pinion".into(),
                    mode: FailureMode::GearRoot,
                    exponent: 8.738,
                    equivalent_load: load * factor[seed as usize - 1],
                    unit: "N m".into(),
                    cycles: 1e6 * (1.0 + b as f64),
                    // All of it beyond the curve's end: the damage is not compared.
                    damage: Some(1e-20),
                    equivalent_cycles: None,
                    damage_beyond_curve: Some(1e-20),
                }]));
            }
        }
    }
    let s = LifetimeSettings {
        design_life_years: 20.0,
        availability: 1.0,
        record_s: 600.0,
        production_dlc: None,
        events: vec![],
    };
    let mut l = Lifetime::expecting(s, "LC0", &cases);
    for (c, d) in cases.iter().zip(&damage) {
        l.add(c, d.as_deref());
    }
    let t = l.tables();
    let lc1 = &t.rows[1];
    let mean = e.iter().sum::<f64>() / 3.0;
    let sd = (e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    let half = 4.303 * sd / 3f64.sqrt();
    let c = lc1.load_change.unwrap();
    // 1e-9 percent: the powers and roots of the lifetime sum in f64, far below a digit shown.
    assert!((c.change_pct - 100.0 * mean.exp_m1()).abs() < 1e-9, "{c:?}");
    let (lo, hi) = c.interval_pct.unwrap();
    assert!((lo - 100.0 * (mean - half).exp_m1()).abs() < 1e-9);
    assert!((hi - 100.0 * (mean + half).exp_m1()).abs() < 1e-9);
    assert_eq!(c.distinguishable(), Some(true));
    // Damage from beyond the curve's end is stored but not compared, and the note says why.
    assert_eq!(lc1.damage_change, None);
    assert_eq!(lc1.damage_validated_share, Some(0.0));
    assert!(lc1
        .note
        .as_deref()
        .unwrap()
        .contains("beyond the S-N curve's end"));
    // The seed rows hold what the intervals come from: 2 designs x 3 seeds.
    let seeds: Vec<SeedRow> = t.seed_rows().collect();
    assert_eq!(seeds.len(), 6);
    let seed_ratio = seeds[4].equivalent_load / seeds[1].equivalent_load;
    assert_eq!((seeds[1].seed, seeds[4].seed), (2, 2));
    assert!((seed_ratio - e[1].exp()).abs() < 1e-12);
}

/// Production at 8 and 12 m/s (p = 0.3, 0.7) with start-ups at both (500 a year, uniform) and
/// dips at 12 m/s only (40 over the life), two designs of three seeds; each case's damage and
/// equivalent load differ by design, seed, wind and fault.
fn event_study(
    start_ups_per_year: f64,
) -> (
    Vec<CaseWeight>,
    Vec<Option<Vec<DamageRow>>>,
    LifetimeSettings,
) {
    let mut cases = vec![];
    let mut damage = vec![];
    for design in ["LC0", "LC1"] {
        for seed in 1..=3u64 {
            for (ws, p) in [(8.0, 0.3), (12.0, 0.7)] {
                for fault in ["none", "startup", "dip"] {
                    let mut c = case(design, ws, seed, Some(p));
                    c.fault = fault.into();
                    c.case_id = format!("{design}-ws{ws}-s{seed}-{fault}");
                    let f = match fault {
                        "none" => 1.0,
                        "startup" => 40.0,
                        _ => 300.0,
                    };
                    let d = f
                        * 1e-12
                        * (1.0 + 0.1 * seed as f64)
                        * ws
                        * if design == "LC1" { 1.02 } else { 1.0 };
                    let mut r = row("hs_a", "bearing", d);
                    r.equivalent_load = 1e5 * (1.0 + 0.01 * f.ln()) * (1.0 + 0.03 * seed as f64);
                    r.cycles = 100.0 * ws;
                    cases.push(c);
                    damage.push(Some(vec![r]));
                }
            }
        }
    }
    let class = |name: &str, count, wind, speeds: Option<Vec<f64>>| EventClass {
        name: name.into(),
        fault: name.into(),
        dlc: None,
        count,
        wind,
        wind_speeds_mps: speeds,
    };
    let s = LifetimeSettings {
        design_life_years: 20.0,
        availability: 0.95,
        record_s: 600.0,
        production_dlc: Some("1.2".into()),
        events: vec![
            class(
                "dip",
                super::super::events::Count::PerLife(40.0),
                crate::scenario::EventWind::Site,
                Some(vec![12.0]),
            ),
            class(
                "startup",
                super::super::events::Count::PerYear(start_ups_per_year),
                crate::scenario::EventWind::Uniform,
                None,
            ),
        ],
    };
    (cases, damage, s)
}

fn tables_of(
    cases: &[CaseWeight],
    damage: &[Option<Vec<DamageRow>>],
    s: &LifetimeSettings,
) -> LifetimeTables {
    let mut l = Lifetime::expecting(s.clone(), "LC0", cases);
    for (c, d) in cases.iter().zip(damage) {
        l.add(c, d.as_deref());
    }
    l.tables()
}

#[test]
fn events_add_their_occurrences_times_their_share_of_the_cases() {
    let (cases, damage, s) = event_study(500.0);
    let t = tables_of(&cases, &damage, &s);
    let factor = s.time_factor();
    // The independent sum, seed by seed, written out from the declared counts: production
    // w_b T_life A / T_record D, start-ups 500 x 20 x 1/2 at each speed, dips 40 at 12 m/s.
    for (g, design) in ["LC0", "LC1"].iter().enumerate() {
        let mut per_seed = vec![];
        let (mut num, mut den) = (vec![], vec![]);
        for seed in 1..=3u64 {
            let (mut d, mut n, mut m) = (0.0, 0.0, 0.0);
            for (c, r) in cases.iter().zip(&damage) {
                if c.design != *design || c.seed != seed {
                    continue;
                }
                let r = &r.as_ref().unwrap()[0];
                let w = match c.fault.as_str() {
                    "none" => c.probability.unwrap() * factor,
                    "startup" => 500.0 * 20.0 * 0.5,
                    _ if c.wind_speed_mps == 12.0 => 40.0,
                    _ => 0.0,
                };
                d += w * r.damage.unwrap();
                n += w * r.equivalent_load.powi(3) * r.cycles;
                m += w * r.cycles;
            }
            per_seed.push(d);
            num.push(n);
            den.push(m);
        }
        let row = &t.rows[g];
        assert_eq!(row.design, *design);
        let mean = per_seed.iter().sum::<f64>() / 3.0;
        // 1e-12 relative: sums of a dozen products in another order.
        assert!(
            (row.damage.unwrap() / mean - 1.0).abs() < 1e-12,
            "{} against {mean}",
            row.damage.unwrap()
        );
        let load = (0..3).map(|i| (num[i] / den[i]).cbrt()).sum::<f64>() / 3.0;
        assert!((row.equivalent_load / load - 1.0).abs() < 1e-12);
        // The classes' damages add up to the total, and their shares to one.
        let of: Vec<&ClassRow> = t.classes.iter().filter(|c| c.design == *design).collect();
        assert_eq!(
            of.iter().map(|c| c.class.as_str()).collect::<Vec<_>>(),
            ["production", "dip", "startup"]
        );
        let sum: f64 = of.iter().map(|c| c.damage.unwrap()).sum();
        assert!((sum / row.damage.unwrap() - 1.0).abs() < 1e-12);
        let shares: f64 = of.iter().map(|c| c.damage_share).sum();
        assert!((shares - 1.0).abs() < 1e-12);
        assert_eq!((of[1].cases_per_seed, of[2].cases_per_seed), (1, 2));
        assert_eq!(
            (of[1].occurrences, of[2].occurrences),
            (Some(40.0), Some(10_000.0))
        );
    }
}

#[test]
fn doubling_a_class_count_doubles_its_contribution_and_no_other() {
    let (cases, damage, s) = event_study(500.0);
    let (_, _, s2) = event_study(1000.0);
    let (a, b) = (
        tables_of(&cases, &damage, &s),
        tables_of(&cases, &damage, &s2),
    );
    for (x, y) in a.classes.iter().zip(&b.classes) {
        let ratio = y.damage.unwrap() / x.damage.unwrap();
        let want = if x.class == "startup" { 2.0 } else { 1.0 };
        // One multiplication by a power of two: exact but for the seeds' mean.
        assert!((ratio - want).abs() < 1e-12, "{} {ratio}", x.class);
    }
}

#[test]
fn events_of_zero_count_leave_the_lifetime_bit_for_bit() {
    let (cases, damage, mut s) = event_study(0.0);
    s.events.retain(|e| e.name == "startup");
    let with = tables_of(&cases, &damage, &s);
    s.events.clear();
    let without = tables_of(&cases, &damage, &s);
    assert_eq!(with.rows, without.rows);
    assert!(without.classes.is_empty() && !with.classes.is_empty());
    let (a, b): (Vec<SeedRow>, Vec<SeedRow>) =
        (with.seed_rows().collect(), without.seed_rows().collect());
    assert_eq!(a, b);
}
