//! The torque limiter (slip coupling, program/laws/torque_limiter.rs) in a run: it holds below
//! its slip torque and slips above it, the energy it reports is the work of its torque over its
//! slip, and in grid-dip it keeps the dip's torque peak out of the gearbox.

mod common;

use drivelanes::pipeline::{prepare_loaded, solve_cases, Prepared};
use drivelanes::reduce::LaneResult;
use drivelanes::scenario;
use drivelanes::solve::Precision;

fn sets(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// grid-dip cut down to the dip at 11.4 m/s, one seed, DT2 with and without the limiter.
fn dip_study(extra: &[(&str, &str)], cases: &str, series: Option<&str>) -> Prepared {
    let mut s = sets(&[
        ("study.duration_s", "6.0"),
        ("matrix.wind_speeds_mps", "[11.4]"),
        ("matrix.seeds", "1"),
        ("matrix.variants", "[\"DT2\", \"DT2-TL\"]"),
    ]);
    s.extend(sets(extra));
    let loaded = scenario::load(Some("grid-dip"), &s).unwrap();
    prepare_loaded(loaded, Some(cases), series).unwrap()
}

fn solve(prep: &Prepared, variant: &str, series: bool) -> (Vec<String>, LaneResult) {
    let cases: Vec<_> = prep
        .cases
        .iter()
        .filter(|c| &*c.variant == variant)
        .collect();
    assert_eq!(cases.len(), 1, "{variant}");
    let mut r = solve_cases(prep, variant, &cases, series, Precision::F64).unwrap();
    let names = prep
        .variant(variant)
        .model
        .channels
        .iter()
        .map(|c| c.name.clone())
        .collect();
    (names, r.remove(0))
}

fn column(names: &[String], r: &LaneResult, name: &str) -> Vec<f64> {
    let c = names.iter().position(|n| n == name).unwrap();
    r.series.chunks(names.len()).map(|row| row[c]).collect()
}

#[test]
fn the_limiter_slips_at_its_slip_torque_and_reports_the_work_of_slipping() {
    // Every step in the series (20 kHz), so that the clutch's law can be read sample by sample.
    let prep = dip_study(
        &[
            ("series.sample_rate_hz", "20000.0"),
            (
                "variants.DT2-TL.drivetrain.torque_limiter.slip_torque_nm",
                "50.0e3",
            ),
        ],
        "fault=dip90,variant=DT2-TL",
        Some("all"),
    );
    let slip_torque = 50.0e3;
    let (names, r) = solve(&prep, "DT2-TL", true);
    let torque = column(&names, &r, "coupling1_torque_nm");
    let angle = column(&names, &r, "torque_limiter_slip_angle_rad");
    let energy = column(&names, &r, "torque_limiter_slip_energy_j");
    let first = angle
        .iter()
        .position(|&a| a != 0.0)
        .expect("the dip makes the clutch slip");
    // Held until then: every torque it carried was within the slip torque.
    let held = torque[..first].iter().fold(0.0f64, |m, t| m.max(t.abs()));
    assert!(held <= slip_torque, "held {held} N m");
    // It began to slip at the slip torque: the torque of the step it began in is within the
    // torque's change over one step (seen: below 0.2 %) of T_s; 1 % allowed.
    let at = torque[first - 1].abs();
    assert!(
        (at / slip_torque - 1.0).abs() < 0.01,
        "slip began at {at} N m"
    );
    // The dissipated energy is the integral of torque times slip speed: the trapezoid of the
    // series' T d(phi) against the kernel's own RK4 integral of T phi'. Slips last milliseconds
    // (tens of steps), over which the trapezoid's O(dt^2) error is below 1e-3; 1 % allowed.
    let work: f64 = (1..angle.len())
        .map(|i| 0.5 * (torque[i] + torque[i - 1]) * (angle[i] - angle[i - 1]))
        .sum();
    let e = *energy.last().unwrap();
    assert!(e > 0.0 && work > 0.0, "{e} {work}");
    assert!((work / e - 1.0).abs() < 0.01, "work {work} J, energy {e} J");
    // Energy only grows.
    assert!(energy.windows(2).all(|w| w[1] >= w[0]));
    eprintln!("slip began at {at:.1} N m, dissipated {e:.1} J (trapezoid {work:.1} J)");
}

#[test]
fn grid_dips_limiter_variant_cuts_the_hss_torque_peak_and_holds_in_normal_operation() {
    let prep = dip_study(&[], "wind_speed_mps=11.4", None);
    let peak = |variant: &str, fault: &str| {
        let cases: Vec<_> = prep
            .cases
            .iter()
            .filter(|c| &*c.variant == variant && &*c.fault == fault)
            .collect();
        let r = solve_cases(&prep, variant, &cases, false, Precision::F64).unwrap();
        let m = &prep.variant(variant).model;
        let hss = m.channel_index("hss_torque_nm").unwrap();
        let slip = m.channel_index("torque_limiter_slip_energy_j");
        let s = &r[0].stats[hss];
        (
            s.max.abs().max(s.min.abs()),
            slip.map(|c| r[0].stats[c].max),
        )
    };
    let (dip_plain, _) = peak("DT2", "dip90");
    let (dip_limited, dip_energy) = peak("DT2-TL", "dip90");
    let (_, normal_energy) = peak("DT2-TL", "none");
    eprintln!("HSS torque peak in the dip: {dip_plain:.0} N m without, {dip_limited:.0} N m with the limiter; slip energy {dip_energy:?} J");
    assert!(dip_energy.unwrap() > 0.0, "the dip makes it slip");
    assert_eq!(normal_energy, Some(0.0), "no slip in normal operation");
    assert!(
        dip_limited < dip_plain,
        "{dip_limited} against {dip_plain} N m"
    );
}
