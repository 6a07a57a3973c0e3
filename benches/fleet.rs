//! The fleet weighting at the scale the issue names: 10,000 turbines, each with hours in 100
//! (wind speed, intensity) bins, against a run of 40 rated components and 6 seeds. The turbines
//! are put on the bins and rated, the fleet rows made (what `drivelanes fleet` does between
//! reading its files and writing its table; `benches/fleet.sh` times the whole command).
//!
//! Run with `cargo bench --bench fleet`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use drivelanes::fatigue::assess::DamageRow;
use drivelanes::fatigue::lifetime::CaseWeight;
use drivelanes::fatigue::mode::FailureMode;
use drivelanes::fatigue::turbine_life::{coverage, rate, FleetRun, History};
use std::time::Duration;

const TURBINES: usize = 10_000;
const WINDS: usize = 25;
const INTENSITIES: usize = 4;
const COMPONENTS: usize = 40;
const SEEDS: u64 = 6;

fn run() -> FleetRun {
    let mut cases = vec![];
    for seed in 1..=SEEDS {
        for w in 0..WINDS {
            for t in 0..INTENSITIES {
                let ws = 3.0 + w as f64;
                let ti = 0.06 + 0.04 * t as f64;
                let weight = CaseWeight {
                    case_id: format!("LC0-DT1-ws{ws}-ti{ti}-s{seed}"),
                    design: "LC0".into(),
                    variant: "DT1".into(),
                    wind_speed_mps: ws,
                    turbulence_intensity: Some(ti),
                    seed,
                    probability: None,
                    turbulence_probability: Some(0.25),
                    fault: "none".into(),
                };
                let rows = (0..COMPONENTS)
                    .map(|c| DamageRow {
                        component: format!("component_{c}"),
                        mode: if c % 2 == 0 {
                            FailureMode::GearRoot
                        } else {
                            FailureMode::Bearing
                        },
                        exponent: if c % 2 == 0 { 10.0 } else { 3.0 },
                        equivalent_load: 1e4 * ws * (1.0 + ti),
                        unit: "N m".into(),
                        cycles: 1e5 * ws,
                        damage: Some(1e-9 * ws.powi(3) * (1.0 + seed as f64 * 0.01)),
                        equivalent_cycles: None,
                        damage_beyond_curve: Some(0.0),
                    })
                    .collect();
                cases.push((weight, Some(rows)));
            }
        }
    }
    FleetRun::new(&cases, 600.0, Some(1.0), &[])
}

fn fleet(c: &mut Criterion) {
    let fr = run();
    let g = &fr.groups[0];
    assert_eq!(g.bins.len(), WINDS * INTENSITIES);
    let histories: Vec<History> = (0..TURBINES)
        .map(|t| History::Hours {
            bins: g
                .bins
                .iter()
                .enumerate()
                .map(|(b, bin)| {
                    let h = 10.0 + ((t * 7919 + b * 104_729) % 500) as f64;
                    (bin.wind_speed_mps, bin.turbulence_intensity, h)
                })
                .collect(),
            years: Some(3.0),
        })
        .collect();
    let mut group = c.benchmark_group("fleet");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20))
        .throughput(Throughput::Elements(TURBINES as u64));
    group.bench_function("10k turbines x 100 bins x 40 components x 6 seeds", |b| {
        b.iter(|| {
            let mut rows = 0;
            for (t, h) in histories.iter().enumerate() {
                let cov = coverage(g, h, fr.wind_bin_width_mps).unwrap();
                rows += rate(&fr, g, &format!("T{t}"), &cov, &[], 1.0).len();
            }
            assert_eq!(rows, TURBINES * COMPONENTS);
            rows
        })
    });
    group.finish();
}

criterion_group!(benches, fleet);
criterion_main!(benches);
