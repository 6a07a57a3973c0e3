//! The GPU backend against the CPU backend, lane for lane, and its behaviour in a run: adapter
//! choice, batches and chunks, lavapipe's loop limit, device loss.
//!
//! These tests need an adapter. Without one they skip with a printed reason, unless
//! DRIVELANES_REQUIRE_ADAPTER=1 (CI sets it), when they fail. They take a hardware GPU if there is
//! one and Mesa's lavapipe (llvmpipe) otherwise; DRIVELANES_TEST_ADAPTER names another.

mod common;

use common::*;
use drivelanes::pipeline::{prepare, solve_cases, solve_cases_on, Engine, Prepared};
use drivelanes::reduce::rainflow::{DamageSum, Rainflow, Residue};
use drivelanes::reduce::LaneResult;
use drivelanes::solve::gpu::{self, Gpu};
use drivelanes::solve::Precision;

fn adapter() -> Option<Gpu> {
    // lavapipe warns about XDG_RUNTIME_DIR when it is unset; the warning is harmless.
    let named = std::env::var("DRIVELANES_TEST_ADAPTER").ok();
    let attempt = match &named {
        Some(n) => gpu::open(Some(n)),
        None => gpu::open(None).or_else(|_| gpu::open(Some("llvmpipe"))),
    };
    match attempt {
        Ok(g) => Some(g),
        Err(e) => {
            if std::env::var("DRIVELANES_REQUIRE_ADAPTER").as_deref() == Ok("1") {
                panic!("DRIVELANES_REQUIRE_ADAPTER=1 and no adapter: {e}");
            }
            eprintln!("skipped: no adapter for the GPU tests ({e})");
            None
        }
    }
}

fn sets(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// Every variant's cases on one engine.
fn solve_all(
    prep: &Prepared,
    precision: Precision,
    engine: Engine,
    series: bool,
) -> Vec<(String, LaneResult)> {
    let mut out = Vec::new();
    for v in &prep.variants {
        let cases: Vec<_> = prep
            .cases
            .iter()
            .filter(|c| *c.variant == *v.name)
            .collect();
        let r = match engine {
            Engine::Cpu => solve_cases(prep, &v.name, &cases, series, precision),
            e => solve_cases_on(prep, &v.name, &cases, series, precision, e),
        }
        .unwrap();
        out.extend(cases.iter().map(|c| c.id.clone()).zip(r));
    }
    out
}

fn e4(w: [f64; 4]) -> String {
    format!("[{:.2e}, {:.2e}, {:.2e}, {:.2e}]", w[0], w[1], w[2], w[3])
}

/// Tolerances of one comparison, each relative to the channel's scale (its mean, or its standard
/// deviation where the mean is near zero).
struct Tol {
    mean: f64,
    std: f64,
    extreme: f64,
    /// Largest gap between the two cumulative LDDs, as a share of the steps counted.
    ldd_cdf: f64,
}

/// Compares two solutions case by case and channel by channel; returns the worst relative
/// differences seen (mean, std, extremes, LDD) so that a test can report them.
fn compare(
    prep: &Prepared,
    a: &[(String, LaneResult)],
    b: &[(String, LaneResult)],
    tol: &Tol,
    what: &str,
) -> [f64; 4] {
    let mut worst = [0.0f64; 4];
    assert_eq!(a.len(), b.len());
    for ((id, x), (id_b, y)) in a.iter().zip(b) {
        assert_eq!(id, id_b);
        assert_eq!(x.diverged_at_step, None, "{what}: {id} diverged");
        assert_eq!(y.diverged_at_step, None, "{what}: {id} diverged");
        let v = prep
            .variants
            .iter()
            .find(|v| id.contains(&format!("-{}-", v.name)))
            .unwrap_or(&prep.variants[0]);
        for (c, ch) in v.model.channels.iter().enumerate() {
            let (s, t) = (&x.stats[c], &y.stats[c]);
            assert_eq!(s.count, t.count, "{what}: {id} {}: sample counts", ch.name);
            // A planetary sun's or carrier's bearing force is what is left of its planets'
            // pushes, which cancel (16 N of 2.6e5 N on stage 2's sun): its round-off is that
            // of the mesh forces it balances, so it is measured on their scale.
            let balanced = ["_sun_bearing_", "_carrier_bearing_"]
                .iter()
                .find_map(|body| ch.name.split_once(body))
                .and_then(|(stage, _)| {
                    let mesh = format!("{stage}_sun_planet1_mesh_force_n");
                    v.model.channels.iter().position(|o| o.name == mesh)
                });
            // A floating platform's crosswind motion (sway, roll, yaw, the bearings' lateral
            // loads) is driven only through the gyroscopic coupling of its downwind motion, and
            // its dampers' forces are masses times small velocities (6 N m of roll restoring
            // beside MN m of pitch in grc750-floating): each is measured on the scale of the
            // downwind quantity of its kind, whose round-off it inherits.
            let balanced = balanced.or_else(|| {
                let n = ch.name.as_str();
                let sibling = if n.starts_with("platform_") && n.ends_with("_torque_nm") {
                    "platform_pitch_restoring_torque_nm".to_string()
                } else if n.starts_with("platform_") && n.ends_with("_force_n") {
                    "platform_mooring_surge_force_n".to_string()
                } else if n == "platform_roll_rad" || n == "platform_yaw_rad" {
                    "platform_pitch_rad".to_string()
                } else if n == "platform_sway_m" || n == "platform_heave_m" {
                    "platform_surge_m".to_string()
                } else if n == "rotor_gyroscopic_moment_lateral_nm" {
                    "rotor_gyroscopic_moment_normal_nm".to_string()
                } else if let Some(bearing) = n.strip_suffix("_lateral_force_n") {
                    format!("{bearing}_normal_force_n")
                } else {
                    return None;
                };
                v.model.channels.iter().position(|o| o.name == sibling)
            });
            let floor = balanced.map_or(1e-9, |m| x.stats[m].mean.abs());
            let scale = s.mean.abs().max(s.std()).max(floor);
            let d = [
                (s.mean - t.mean).abs() / scale,
                (s.std() - t.std()).abs() / scale,
                (s.min - t.min).abs().max((s.max - t.max).abs()) / scale,
            ];
            for (k, (dk, tk)) in d.iter().zip([tol.mean, tol.std, tol.extreme]).enumerate() {
                worst[k] = worst[k].max(*dk);
                assert!(
                    *dk <= tk,
                    "{what}: {id} {}: {} differs by {dk:.3e} of {scale:.4e} (allowed {tk:.1e}): {:?} vs {:?}",
                    ch.name,
                    ["mean", "std", "min/max"][k],
                    (s.mean, s.std(), s.min, s.max),
                    (t.mean, t.std(), t.min, t.max)
                );
            }
        }
        // LDDs: the cumulative step counts over the bins, which a value crossing a bin edge in
        // one backend and not the other shifts by one step.
        let total: u64 = x.ldd_steps.iter().sum();
        assert_eq!(
            total,
            y.ldd_steps.iter().sum::<u64>(),
            "{what}: {id}: LDD steps"
        );
        let (mut ca, mut cb) = (0i64, 0i64);
        for (p, q) in x.ldd_steps.iter().zip(&y.ldd_steps) {
            ca += *p as i64;
            cb += *q as i64;
            let gap = (ca - cb).abs() as f64 / total.max(1) as f64;
            worst[3] = worst[3].max(gap);
            assert!(
                gap <= tol.ldd_cdf,
                "{what}: {id}: cumulative LDD differs by {gap:.2e} of the steps (allowed {:.1e})",
                tol.ldd_cdf
            );
        }
        // Shaft DELs from the streamed rainflow blocks (the shaft's Wöhler exponent, per unit of
        // N_eq). With m >= 4 the DEL is carried by the largest ranges, differences of extremes,
        // so it takes the extremes' tolerance, relative to the channel's mean (the size of its
        // f32 round-off).
        assert_eq!(x.rainflow.len(), v.rainflow.len());
        assert_eq!(y.rainflow.len(), v.rainflow.len());
        for ((p, q), (c, _)) in x.rainflow.iter().zip(&y.rainflow).zip(&v.rainflow) {
            let del =
                |c: &Rainflow<DamageSum>| c.clone().finish(Residue::Half).equivalent_load(1.0);
            let (dp, dq) = (del(p), del(q));
            let scale = dq.abs().max(y.stats[*c].mean.abs()).max(1e-9);
            let gap = (dp - dq).abs() / scale;
            worst[2] = worst[2].max(gap);
            assert!(
                gap <= tol.extreme,
                "{what}: {id}: DEL of {} {dp} vs {dq} ({gap:.2e} of {scale:.4e})",
                v.model.channels[*c].name
            );
        }
        let (ra, rb): (f64, f64) = (
            x.ldd_revolutions.iter().sum(),
            y.ldd_revolutions.iter().sum(),
        );
        assert!(
            (ra - rb).abs() <= tol.mean * ra.abs().max(1e-9),
            "{what}: {id}: LDD revolutions {ra} vs {rb}"
        );
    }
    worst
}

// GPU f32 against CPU f32: the same operations in the same order, except where the GPU may fuse a
// multiply and an add or round a division and an exponential differently (within 2.5 ulp in
// Vulkan). Those ulp-level differences are then carried by the dynamics as f32 round-off is, so
// the bound is the one for any two f32 solutions of the same lanes, which is also the bound for
// f32 against f64:
// - means and standard deviations: f32 carries 7 digits, the kernels integrate deviations and
//   re-base the rotor speed every chunk, and they agree to a few 1e-5 (seen: 5e-5), hence 2e-4;
// - extremes are single samples of the 466 Hz mesh oscillation, whose f32 phases (mesh phase and
//   electrical angle, integrated over 60,000 to 80,000 steps) drift by up to ~1e-2 rad; that moves
//   a sampled peak by ~1e-2 of the oscillation's amplitude, which at 4 m/s is a third of the mean
//   force: 3e-3 of the mean (seen: 3.1e-3), hence 5e-3;
// - cumulative LDDs may differ where samples sit within round-off of a bin edge: 64 bins over the
//   load range and values moved by ~1e-5 of the load leave about 1e-4 of the samples that close
//   to an edge (seen: 1.1e-4), hence 1e-3.
const F32_VS_F32: Tol = Tol {
    mean: 2e-4,
    std: 2e-4,
    extreme: 5e-3,
    ldd_cdf: 1e-3,
};
// GPU f32 against CPU f64: the f32 solution's own error, the same bound.
const F32_VS_F64: Tol = F32_VS_F32;

/// The study's cases on the GPU in f32 against the CPU in f32 and in f64, within `tol` (against
/// each); prints and returns the worst differences seen.
fn f32_parity(g: &Gpu, prep: &Prepared, tol: [&Tol; 2], what: &str) -> ([f64; 4], [f64; 4]) {
    let (gpu, cpu32, cpu64) = f32_solutions(g, prep);
    f32_parity_of(g, prep, (&gpu, &cpu32, &cpu64), tol, what)
}

type Solutions = Vec<(String, LaneResult)>;

/// The study's cases on the GPU in f32 and on the CPU in f32 and f64.
fn f32_solutions(g: &Gpu, prep: &Prepared) -> (Solutions, Solutions, Solutions) {
    (
        solve_all(prep, Precision::F32, Engine::Gpu(g), false),
        solve_all(prep, Precision::F32, Engine::Cpu, false),
        solve_all(prep, Precision::F64, Engine::Cpu, false),
    )
}

/// `f32_parity` on solutions already computed.
fn f32_parity_of(
    g: &Gpu,
    prep: &Prepared,
    (gpu, cpu32, cpu64): (&Solutions, &Solutions, &Solutions),
    [tol32, tol64]: [&Tol; 2],
    what: &str,
) -> ([f64; 4], [f64; 4]) {
    let w32 = compare(
        prep,
        gpu,
        cpu32,
        tol32,
        &format!("{what}: GPU f32 vs CPU f32"),
    );
    let w64 = compare(
        prep,
        gpu,
        cpu64,
        tol64,
        &format!("{what}: GPU f32 vs CPU f64"),
    );
    eprintln!(
        "{}: {what}, worst relative differences (mean, std, extremes, LDD cdf): vs CPU f32 {}, vs CPU f64 {}",
        g.record.name,
        e4(w32),
        e4(w64)
    );
    (w32, w64)
}

#[test]
fn gpu_f32_matches_the_cpu_on_the_default_study() {
    let Some(g) = adapter() else { return };
    // The default study cut to 2 seeds and 3 s (1 s transient): 36 cases, both variants.
    let prep = prepare(
        Some("nrel5mw-ripple"),
        &sets(&[
            ("matrix.seeds", "2"),
            ("study.duration_s", "3.0"),
            ("study.transient_s", "1.0"),
        ]),
        None,
        None,
    )
    .unwrap();
    f32_parity(&g, &prep, [&F32_VS_F32, &F32_VS_F64], "default study");
}

#[test]
fn gpu_f32_matches_the_cpu_under_turbulent_wind() {
    let Some(g) = adapter() else { return };
    // Stochastic wind: IEC turbulence synthesised per seed, two seeds at two wind speeds.
    let prep = prepare(
        Some("nrel5mw-turbulent-short"),
        &sets(&[
            ("study.duration_s", "4.0"),
            ("study.transient_s", "1.0"),
            ("matrix.seeds", "2"),
        ]),
        None,
        None,
    )
    .unwrap();
    let what = format!("turbulent ({} cases)", prep.cases.len());
    f32_parity(&g, &prep, [&F32_VS_F32, &F32_VS_F64], &what);
}

#[test]
fn gpu_f64_matches_cpu_f64_where_the_adapter_has_it() {
    let Some(g) = adapter() else { return };
    if !g.has_f64() {
        eprintln!("skipped: {} has no SHADER_F64", g.record.describe());
        return;
    }
    let prep = prepare(
        Some("nrel5mw-ripple"),
        &sets(&[("study.duration_s", "2.0"), ("study.transient_s", "0.5")]),
        Some("variant=DT1"),
        None,
    )
    .unwrap();
    let gpu = solve_all(&prep, Precision::F64, Engine::Gpu(&g), false);
    let cpu = solve_all(&prep, Precision::F64, Engine::Cpu, false);
    // Both in f64 with the same polynomial trigonometry: only fused multiply-adds and divisions
    // rounded within an ulp or two of 1e-16 differ, carried by the dynamics to about 1e-12 of a
    // channel; 1e-9 leaves room and still fails on any f32 leak (1e-7 and worse). Extremes and
    // LDD edges the same: no f64 sample moves 1e-9 of the load.
    let tol = Tol {
        mean: 1e-9,
        std: 1e-9,
        extreme: 1e-9,
        ldd_cdf: 1e-4,
    };
    let w = compare(&prep, &gpu, &cpu, &tol, "GPU f64 vs CPU f64");
    eprintln!("{} f64: worst vs CPU f64 {}", g.record.name, e4(w));
}

fn assert_identical(a: &[LaneResult], b: &[LaneResult], what: &str) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        for (s, t) in x.stats.iter().zip(&y.stats) {
            assert_eq!(
                (
                    s.count,
                    s.mean.to_bits(),
                    s.m2.to_bits(),
                    s.min.to_bits(),
                    s.max.to_bits()
                ),
                (
                    t.count,
                    t.mean.to_bits(),
                    t.m2.to_bits(),
                    t.min.to_bits(),
                    t.max.to_bits()
                ),
                "{what}: lane {i}"
            );
        }
        assert_eq!(x.ldd_steps, y.ldd_steps, "{what}: lane {i}");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&x.ldd_revolutions),
            bits(&y.ldd_revolutions),
            "{what}: lane {i}"
        );
        assert_eq!(
            x.series_first_block, y.series_first_block,
            "{what}: lane {i}"
        );
        assert_eq!(bits(&x.series), bits(&y.series), "{what}: lane {i}");
        for (p, q) in x.rainflow.iter().zip(&y.rainflow) {
            let (cp, cq) = (
                p.clone().finish(Residue::Half),
                q.clone().finish(Residue::Half),
            );
            assert_eq!(cp, cq, "{what}: lane {i}: rainflow damage sums");
        }
    }
}

#[test]
fn one_batch_and_several_smaller_batches_give_identical_results() {
    let Some(g) = adapter() else { return };
    // 12 DT1 cases over 0.6 s in chunks of 700 steps (12000 steps: 18 chunks, the last one short),
    // with series so that the series slots of every batch layout are exercised too.
    let prep = prepare(
        Some("nrel5mw-ripple"),
        &sets(&[
            ("matrix.seeds", "2"),
            ("study.duration_s", "0.6"),
            ("study.transient_s", "0.1"),
            ("run.chunk_steps", "700"),
            ("series.sample_rate_hz", "2000"),
        ]),
        Some("variant=DT1"),
        None,
    )
    .unwrap();
    let cases = prep.cases.to_vec();
    assert_eq!(cases.len(), 18);
    let whole =
        solve_cases_on(&prep, "DT1", &cases, true, Precision::F32, Engine::Gpu(&g)).unwrap();
    let mut parts = Vec::new();
    for part in cases.chunks(5) {
        parts.extend(
            solve_cases_on(&prep, "DT1", part, true, Precision::F32, Engine::Gpu(&g)).unwrap(),
        );
    }
    assert!(!whole[0].series.is_empty());
    assert_identical(&whole, &parts, "one batch of 18 vs batches of 5");
    // A lane's result does not depend on the other lanes of its batch either: the 18 cases in
    // reverse order give the same results, reversed.
    let reversed: Vec<_> = cases.iter().rev().cloned().collect();
    let mut back = solve_cases_on(
        &prep,
        "DT1",
        &reversed,
        true,
        Precision::F32,
        Engine::Gpu(&g),
    )
    .unwrap();
    back.reverse();
    assert_identical(&whole, &back, "reversed batch");
}

#[test]
fn lanes_longer_than_lavapipes_loop_limit_run_every_step() {
    let Some(g) = adapter() else { return };
    // 70,000 steps in one chunk: more than the 65,535 loop iterations after which lavapipe ends
    // every loop of an invocation without an error. The backend must split the chunk into
    // dispatches; if it did not, the lanes would stop counting at 65,535 and the sample counts and
    // statistics would differ from the CPU's.
    let prep = prepare(
        Some("nrel5mw-steady"),
        &sets(&[
            ("study.duration_s", "3.5"),
            ("study.transient_s", "0.0"),
            ("run.chunk_steps", "70000"),
            ("matrix.wind_speeds_mps", "[9.0, 16.0]"),
        ]),
        None,
        None,
    )
    .unwrap();
    assert_eq!(prep.plan.steps, 70_000);
    assert!(prep.plan.steps > 65_535);
    let gpu = solve_all(&prep, Precision::F32, Engine::Gpu(&g), false);
    let cpu = solve_all(&prep, Precision::F32, Engine::Cpu, false);
    for (_, r) in &gpu {
        assert_eq!(r.stats[0].count, 70_000, "every step counted");
        assert_eq!(r.steps_done, 70_000);
    }
    let w = compare(
        &prep,
        &gpu,
        &cpu,
        &F32_VS_F32,
        "70,000 steps, GPU f32 vs CPU f32",
    );
    eprintln!(
        "{}: 70,000-step lanes, worst vs CPU f32 {}",
        g.record.name,
        e4(w)
    );
}

#[test]
fn the_manifest_names_the_adapter_and_the_cases_their_backend() {
    let Some(g) = adapter() else { return };
    let out = temp_path("gpu-run");
    let name = g.record.name.clone();
    drop(g);
    let o = drivelanes(&[
        "run",
        "--backend",
        "gpu",
        "--adapter",
        &name,
        "--set",
        "matrix.seeds=2",
        "--set",
        "study.duration_s=0.5",
        "--set",
        "study.transient_s=0.1",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["backend"], "gpu");
    assert_eq!(m["precision"], "f32");
    assert_eq!(m["adapter"]["name"], name.as_str());
    for key in ["driver", "backend_api", "device_type"] {
        assert!(m["adapter"][key].is_string(), "adapter.{key} in {m}");
    }
    let rows = rows(&out.join("cases/data.parquet"));
    assert_eq!(rows.len(), 36);
    assert!(rows.iter().all(|r| s(r, "backend") == "gpu"));
}

#[test]
fn a_lost_device_keeps_the_written_batches_and_auto_finishes_on_the_cpu() {
    let Some(g) = adapter() else { return };
    let name = g.record.name.clone();
    drop(g);
    let run = |backend: &str, out: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_drivelanes"))
            .args([
                "run",
                "--backend",
                backend,
                "--adapter",
                &name,
                "--set",
                "matrix.seeds=2",
                "--set",
                "study.duration_s=0.3",
                "--set",
                "study.transient_s=0.1",
                "--set",
                "run.gpu_batch_lanes=12",
                "--out",
                out.to_str().unwrap(),
                "-q",
            ])
            .env("DRIVELANES_FAULT_GPU_LOST_AT_BATCH", "2")
            .output()
            .unwrap()
    };
    // --backend gpu: the second batch loses the device; the run stops with a message, and the
    // first batch's 12 cases are in the tables.
    let out = temp_path("gpu-lost");
    let o = run("gpu", &out);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let msg = text(&o);
    assert!(msg.contains("the GPU failed after 12 of 36 cases"), "{msg}");
    assert_eq!(rows(&out.join("cases/data.parquet")).len(), 12);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_manifest.json")).unwrap())
            .unwrap();
    assert!(
        m["status"]
            .as_str()
            .unwrap()
            .starts_with("stopped after 12 of 36"),
        "{m}"
    );
    // --backend auto: the same loss, then the remaining 24 cases on the CPU, with a notice.
    let out = temp_path("gpu-lost-auto");
    let o = run("auto", &out);
    assert!(o.status.success(), "{}", text(&o));
    let rows = rows(&out.join("cases/data.parquet"));
    assert_eq!(rows.len(), 36);
    let on = |b: &str| rows.iter().filter(|r| s(r, "backend") == b).count();
    assert_eq!((on("gpu"), on("cpu")), (12, 24));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["backend"], "gpu, then cpu");
    assert_eq!(m["status"], "complete");
    assert!(
        m["notices"].as_array().unwrap().iter().any(|n| n
            .as_str()
            .unwrap()
            .contains("remaining cases run on the CPU")),
        "{m}"
    );
}

#[test]
fn without_a_hardware_gpu_auto_runs_on_the_cpu_and_gpu_says_what_it_found() {
    if gpu::open(None).is_ok() {
        eprintln!("skipped: this machine has a hardware GPU");
        return;
    }
    let out = temp_path("auto-cpu");
    let o = drivelanes(&[
        "run",
        "--set",
        "study.duration_s=0.2",
        "--set",
        "study.transient_s=0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("running on the CPU"), "{}", text(&o));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["backend"], "cpu");
    assert_eq!(m["precision"], "f64");
    assert!(m["adapter"].is_null());

    let out = temp_path("gpu-none");
    let o = drivelanes(&["run", "--backend", "gpu", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let msg = text(&o);
    assert!(
        msg.contains("--backend gpu: no GPU adapter; found: "),
        "{msg}"
    );
    if gpu::list_adapters()
        .iter()
        .any(|a| a.name.contains("llvmpipe"))
    {
        assert!(
            msg.contains("llvmpipe") && msg.contains("--adapter llvmpipe"),
            "{msg}"
        );
    }
    assert!(!out.exists(), "nothing written");
}

#[test]
fn faults_and_manoeuvres_run_beside_normal_cases_on_both_backends() {
    let Some(g) = adapter() else { return };
    // One batch mixing normal production, a DFIG voltage dip, an emergency stop and a start-up,
    // 6 s each at two wind speeds.
    let text = shipped("nrel5mw-steady").replace(
        "pole_pairs = 3                        # paper 003: surface-mounted PM machine with 6 poles, 54 slots",
        "pole_pairs = 3\nmodel = \"dfig\"\n\n[drivetrain.brake]\ntorque_nm = 90.0e3",
    ) + "\n[faults.dip]\nkind = \"voltage_dip\"\nstart_s = 2.0\nduration_s = 0.15\nremaining_voltage = 0.9\n\
         [faults.stop]\nkind = \"emergency_stop\"\ndisconnect_s = 2.0\nbrake_start_s = 2.1\nbrake_full_s = 2.6\n\
         [faults.start]\nkind = \"start_up\"\nconnect_s = 1.0\nconnect_ramp_s = 1.0\n";
    let path = scenario_file("gpu-faults", &text);
    let sets = sets(&[
        ("study.duration_s", "6.0"),
        ("study.transient_s", "1.0"),
        ("matrix.faults", "[\"none\", \"dip\", \"stop\", \"start\"]"),
    ]);
    let loaded = drivelanes::scenario::load(path.to_str(), &sets).unwrap();
    let prep = drivelanes::pipeline::prepare_loaded(loaded, None, None).unwrap();
    assert_eq!(prep.cases.len(), 8);
    let gpu = solve_all(&prep, Precision::F32, Engine::Gpu(&g), false);
    let cpu = solve_all(&prep, Precision::F32, Engine::Cpu, false);
    // Backlash impacts (the stop's counter-flank contacts) are not smooth: a contact that begins
    // a step earlier in one backend moves the impact's peak, so the extremes and the DELs they
    // carry get a wider bound than in smooth operation, 3e-2 of the mean (seen: 1.6e-2); means
    // and standard deviations keep theirs.
    let tol = Tol {
        extreme: 3e-2,
        ..F32_VS_F32
    };
    let w = compare(&prep, &gpu, &cpu, &tol, "faults, GPU f32 vs CPU f32");
    // Counter-flank contacts: the same contacts, up to the chatter of the HSS mesh after the
    // stop, where round-off opens or closes a short impact a step earlier or later (seen: 16
    // against 17 impacts, 14.5 against 16 ms). Allowed: one event plus a tenth, and 2.5 ms plus
    // 5 % of the contact time.
    let dt = prep.study.base.study.time_step_s;
    let mut any = 0;
    for ((id, x), (_, y)) in gpu.iter().zip(&cpu) {
        for m in 0..x.contact_events.len() {
            let (ex, ey) = (x.contact_events[m] as f64, y.contact_events[m] as f64);
            assert!(
                (ex - ey).abs() <= 1.0 + 0.1 * ey,
                "{id} mesh {m}: {ex} vs {ey} contacts"
            );
            let (tx, ty) = (
                x.contact_steps[m] as f64 * dt,
                y.contact_steps[m] as f64 * dt,
            );
            assert!(
                (tx - ty).abs() <= 2.5e-3 + 0.05 * ty,
                "{id} mesh {m}: {tx} vs {ty} s"
            );
            any += y.contact_events[m];
        }
    }
    assert!(any > 0, "the stop makes counter-flank contacts");
    eprintln!("{}: faults, worst vs CPU f32 {}", g.record.name, e4(w));
}

#[test]
fn speed_tracking_runs_alike_on_both_backends() {
    let Some(g) = adapter() else { return };
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/openfast-decoupled.toml");
    let loaded = drivelanes::scenario::load(
        path.to_str(),
        &sets(&[
            ("wind.model.generator_speed_channel", "\"GenSpeed\""),
            ("study.duration_s", "8.0"),
            ("study.transient_s", "2.0"),
        ]),
    )
    .unwrap();
    let prep =
        drivelanes::pipeline::prepare_loaded(loaded, Some("design=LC0,design=LC1"), None).unwrap();
    let gpu = solve_all(&prep, Precision::F32, Engine::Gpu(&g), false);
    let cpu = solve_all(&prep, Precision::F32, Engine::Cpu, false);
    let w = compare(
        &prep,
        &gpu,
        &cpu,
        &F32_VS_F32,
        "speed tracking, GPU f32 vs CPU f32",
    );
    eprintln!(
        "{}: speed tracking, worst vs CPU f32 {}",
        g.record.name,
        e4(w)
    );
}

#[test]
fn a_batch_larger_than_the_device_holds_runs_in_parts() {
    let Some(g) = adapter() else { return };
    // 36 DT1 cases with a cap of 16 lanes a part: three parts, the last short, whatever the
    // device holds (a large GPU would take the batch whole). The parts must give the bits of
    // the same cases run as smaller batches of their own.
    let prep = prepare(
        Some("nrel5mw-ripple"),
        &sets(&[
            ("study.duration_s", "0.02"),
            ("study.transient_s", "0.0"),
            ("matrix.seeds", "4"),
        ]),
        Some("variant=DT1"),
        None,
    )
    .unwrap();
    let cases = prep.cases.to_vec();
    let cap = 16;
    assert!(cases.len() > 2 * cap, "{} cases", cases.len());
    let g = g.with_max_batch_lanes(cap);
    assert_eq!(
        g.max_batch_lanes(
            &prep.variants[0].model.program,
            &prep.plan_for(&prep.variants[0]),
            prep.wind_samples,
            Precision::F32,
        ),
        cap
    );
    let whole =
        solve_cases_on(&prep, "DT1", &cases, false, Precision::F32, Engine::Gpu(&g)).unwrap();
    let mut parts = Vec::new();
    for part in cases.chunks(cap) {
        parts.extend(
            solve_cases_on(&prep, "DT1", part, false, Precision::F32, Engine::Gpu(&g)).unwrap(),
        );
    }
    assert_identical(&whole, &parts, "one batch in parts vs smaller batches");
}

#[test]
fn a_bending_torsional_stage_runs_alike_on_both_backends() {
    let Some(g) = adapter() else { return };
    // nrel5mw-bending's DT1 (39 DOFs: the HSS pinion and wheel, both suns and carriers and all
    // six planets translate on their bearings), stage 1's sun and planets eccentric by 100 and
    // 50 um,
    // with mass-centre offsets of 20 and 50 um on the pinion and the wheel, the wheel on a
    // 16-ball bearing (Hertzian contacts in a turning cage) and the six bearings rated from the
    // support forces, cut to 3 s, 18 cases; the tolerances of the torsional model, for the
    // same reasons.
    let text = shipped("nrel5mw-bending")
        .replace(
            "pinion_mass_kg = 183.0",
            "pinion_eccentricity_m = 2e-5\nwheel_eccentricity_m = 5e-5\npinion_mass_kg = 183.0",
        )
        .replacen(
            "sun_mass_kg = 1900.0",
            "sun_mass_kg = 1900.0\nsun_eccentricity_m = 1e-4\nplanet_eccentricity_m = 5e-5",
            1,
        )
        .replace(
            "damping_nspm = [1.08e5, 1.08e5, 1.36e3] }   # IMS-A+B+C",
            "damping_nspm = [1.08e5, 1.08e5, 1.36e3], ball = { balls = 16, contact_stiffness_npm15 = 2.0e12, radial_clearance_m = 2e-6, ball_diameter_m = 0.06, pitch_diameter_m = 0.45 } }",
        );
    let path = scenario_file("bending-gpu", &text);
    let path = path.to_str().unwrap();
    let prep = prepare(
        Some(path),
        &sets(&[("study.duration_s", "3.0"), ("study.transient_s", "1.0")]),
        Some("variant=DT1"),
        None,
    )
    .unwrap();
    assert_eq!(prep.variants[0].model.program.dofs.len(), 39);
    // The HSS pinion and wheel, stage 1's sun and its three planets.
    assert_eq!(prep.variants[0].model.program.unbalances.len(), 6);
    assert_eq!(prep.variants[0].model.program.ball_bearings.len(), 1);
    assert_eq!(prep.variants[0].model.program.bearing_loads.len(), 6);
    f32_parity(
        &g,
        &prep,
        [&F32_VS_F32, &F32_VS_F64],
        "bending-torsional stages",
    );
}

#[test]
fn tooth_friction_runs_alike_on_both_backends() {
    let Some(g) = adapter() else { return };
    // hss-stage-friction's three friction coefficients (0, 0.1, 0.6) in production, cut to 3 s,
    // with friction of 0.05 on stage 1's sun and ring meshes too: the friction's sawtooth
    // contact position, sliding speed and smoothed sign in both kernels.
    let stage1 = "output_shaft = { stiffness_nm_per_rad = 1.268e9, damping_ratio = 0.02 }  # ISS 533 x 500 mm, G = 80 GPa (D)\n";
    let text = shipped("hss-stage-friction");
    assert!(text.contains(stage1));
    let text = text.replace(
        stage1,
        &format!("{stage1}friction = {{ coefficient = 0.05 }}\n"),
    );
    let path = scenario_file("friction-gpu", &text);
    let prep = prepare(
        Some(path.to_str().unwrap()),
        &sets(&[
            ("study.duration_s", "3.0"),
            ("study.transient_s", "1.0"),
            ("faults.dip90.start_s", "2.0"),
        ]),
        Some("fault=none"),
        None,
    )
    .unwrap();
    let (gpu, cpu32, cpu64) = f32_solutions(&g, &prep);
    // With friction the right-hand side is discontinuous: the friction arm jumps by a base
    // pitch where the contact hands over to the next tooth (the sawtooth in the mesh phase),
    // so a round-off in the phase moves that jump by a step. The f32 solution's own error, CPU
    // f32 against CPU f64, is then larger than for the torsional model: seen 5.5e-5 (mean),
    // 2.7e-3 (std), 8.6e-3 (extremes), 1.2e-4 (LDD) on these lanes. The GPU's f32 is bounded by
    // the same: 2e-4, 5e-3, 2e-2 and 1e-3.
    const FRICTION_F32: Tol = Tol {
        mean: 2e-4,
        std: 5e-3,
        extreme: 2e-2,
        ldd_cdf: 1e-3,
    };
    let own = compare(
        &prep,
        &cpu32,
        &cpu64,
        &FRICTION_F32,
        "friction: CPU f32 vs CPU f64",
    );
    eprintln!("tooth friction: CPU f32 against CPU f64 {}", e4(own));
    f32_parity_of(
        &g,
        &prep,
        (&gpu, &cpu32, &cpu64),
        [&FRICTION_F32, &FRICTION_F32],
        "tooth friction",
    );
}

#[test]
fn a_transmission_error_runs_alike_on_both_backends() {
    let Some(g) = adapter() else { return };
    // The default study's DT1 with 5 um of first-harmonic and 1 um of second-harmonic
    // transmission error on every mesh of the three stages, cut to 3 s: the error enters the
    // deflection in both kernels alike (the torsional tolerances apply).
    let text = shipped("nrel5mw-ripple").replace(
        "face_width_m = ",
        "transmission_error_m = [5e-6, 1e-6]\nface_width_m = ",
    );
    let path = scenario_file("ste-gpu", &text);
    let prep = prepare(
        Some(path.to_str().unwrap()),
        &sets(&[("study.duration_s", "3.0"), ("study.transient_s", "1.0")]),
        Some("variant=DT1"),
        None,
    )
    .unwrap();
    assert!(prep.variants[0]
        .model
        .program
        .meshes
        .iter()
        .all(|m| m.ste_sin_m[0] != 0.0 || m.ste_cos_m[0] != 0.0));
    f32_parity(&g, &prep, [&F32_VS_F32, &F32_VS_F64], "transmission error");
}

#[test]
fn a_torque_limiter_slips_alike_on_both_backends() {
    let Some(g) = adapter() else { return };
    // grid-dip's DT2-TL with the slip torque lowered to 50 kN m, so that the dip makes the
    // clutch slip, beside normal production, at 11.4 m/s, cut to 6 s: the clutch's law,
    // its slip angle and slip energy in both kernels, with the torsional tolerances. The slip
    // angle and energy start at exactly zero and stay there until the torque first passes the
    // slip torque; a step's difference in where that happens is within the extremes' bound.
    let prep = prepare(
        Some("grid-dip"),
        &sets(&[
            ("study.duration_s", "6.0"),
            ("matrix.wind_speeds_mps", "[11.4]"),
            ("matrix.seeds", "1"),
            ("matrix.variants", "[\"DT2-TL\"]"),
            (
                "variants.DT2-TL.drivetrain.torque_limiter.slip_torque_nm",
                "50.0e3",
            ),
        ]),
        None,
        None,
    )
    .unwrap();
    assert_eq!(prep.variants[0].model.program.torque_limiters.len(), 1);
    let gpu = solve_all(&prep, Precision::F32, Engine::Gpu(&g), false);
    let cpu = solve_all(&prep, Precision::F32, Engine::Cpu, false);
    let energy = prep.variants[0]
        .model
        .channel_index("torque_limiter_slip_energy_j")
        .unwrap();
    assert!(
        cpu.iter().any(|(_, r)| r.stats[energy].max > 0.0),
        "the dip makes the clutch slip"
    );
    let w = compare(
        &prep,
        &gpu,
        &cpu,
        &F32_VS_F32,
        "torque limiter, GPU f32 vs CPU f32",
    );
    eprintln!(
        "{}: torque limiter, worst vs CPU f32 {}",
        g.record.name,
        e4(w)
    );
}

#[test]
fn guards_and_a_start_up_at_a_speed_run_alike_on_both_backends() {
    let Some(g) = adapter() else { return };
    // One batch: normal production, a runaway after a grid loss with the pitch all but frozen
    // (it passes the 1.5 x rated overspeed bound near 9 s), and a start-up from 7 rpm (679 rpm
    // at the generator) that connects when the generator reaches 800 rpm.
    let text = shipped("nrel5mw-steady")
        + "\n[faults.loss]\nkind = \"disconnection\"\nat_s = 1.0\n\
           [faults.start]\nkind = \"start_up\"\nconnect_speed_rpm = 800.0\nconnect_ramp_s = 1.0\n\
           initial_rotor_speed_rpm = 7.0\n";
    let path = scenario_file("gpu-guards", &text);
    let sets = sets(&[
        ("study.duration_s", "12.0"),
        ("study.transient_s", "0.5"),
        ("matrix.wind_speeds_mps", "[11.4]"),
        ("matrix.faults", "[\"none\", \"loss\", \"start\"]"),
        ("controller.pitch_max_rate_radps", "1e-6"),
    ]);
    let loaded = drivelanes::scenario::load(path.to_str(), &sets).unwrap();
    let prep = drivelanes::pipeline::prepare_loaded(loaded, None, None).unwrap();
    assert_eq!(prep.variants[0].model.program.header.connect_on_speed, 1);
    let gpu = solve_all(&prep, Precision::F32, Engine::Gpu(&g), true);
    let cpu = solve_all(&prep, Precision::F32, Engine::Cpu, true);
    let dt = prep.study.base.study.time_step_s;
    let mut tripped = 0;
    for ((id, x), (_, y)) in gpu.iter().zip(&cpu) {
        let (a, b) = (x.nonphysical_at_step(), y.nonphysical_at_step());
        assert_eq!(a.map(|p| p.0), b.map(|p| p.0), "{id}: the same guard");
        if let (Some((_, sa)), Some((_, sb))) = (a, b) {
            // The runaway's generator accelerates at about 60 rpm/s as it passes 1761 rpm, and
            // the two f32 solutions' speeds differ by round-off of about 1e-5 of it (0.02 rpm):
            // the crossing moves by under a millisecond. Allowed: 2 ms.
            let d = (sa as f64 - sb as f64).abs() * dt;
            assert!(d <= 2e-3, "{id}: guard steps {sa} vs {sb}");
            tripped += 1;
        }
        eprintln!("{id}: nonphysical GPU {a:?} CPU {b:?}");
    }
    assert_eq!(tripped, 1, "the runaway trips a guard on both backends");
    // The start-up connects in the same series block (1 ms) on both: the first block whose
    // mean generator torque is not zero.
    let m = &prep.variants[0].model;
    let (nc, tq) = (
        m.channels.len(),
        m.channel_index("generator_torque_nm").unwrap(),
    );
    let connected = |r: &LaneResult| r.series.chunks(nc).position(|row| row[tq] != 0.0);
    let (start_gpu, start_cpu) = (&gpu[2].1, &cpu[2].1);
    assert!(gpu[2].0.ends_with("-start"));
    let (bg, bc) = (connected(start_gpu), connected(start_cpu));
    assert!(
        bc.is_some() && bg == bc,
        "connected in block {bg:?} vs {bc:?}"
    );
    // Otherwise they agree as any f32 pair does (seen: extremes 2.6e-4 of the mean).
    let keep = |s: &[(String, LaneResult)]| -> Vec<(String, LaneResult)> {
        s.iter()
            .filter(|(id, _)| !id.ends_with("-loss"))
            .cloned()
            .collect()
    };
    let w = compare(
        &prep,
        &keep(&gpu),
        &keep(&cpu),
        &F32_VS_F32,
        "start-up at a speed",
    );
    eprintln!(
        "{}: guards and start-up at a speed, worst {}",
        g.record.name,
        e4(w)
    );
}

#[test]
fn a_floating_platform_and_the_main_shaft_run_alike_on_both_backends() {
    let Some(g) = adapter() else { return };
    // grc750-floating's spar, cut to 2 s, with its emergency stop moved to 1 s: the rotor body
    // on its bearings with its coordinates following the platform, the platform's six DOFs and
    // mooring table, the thrust from momentum theory and the gyroscopic moment in both kernels:
    // in f32 with the torsional tolerances, and in f64 (where the adapter has it) with f64's.
    // The stop alone: the start-up's counter-flank contacts on the planets carry f32
    // trigonometry's rounding into their meshes' extremes (5.3e-3 of the sun-planet force's
    // minimum), which is the gear model's, not the platform's.
    let prep = prepare(
        Some("grc750-floating"),
        &sets(&[
            ("study.duration_s", "2.0"),
            ("study.transient_s", "0.5"),
            ("matrix.variants", "[\"floating\"]"),
            ("matrix.faults", "[\"estop\"]"),
            ("faults.estop.disconnect_s", "1.0"),
            ("faults.estop.brake_start_s", "1.1"),
            ("faults.estop.brake_full_s", "1.6"),
            // The blades' thrust shares too (the law's exp and ln run in f32 in f64 mode).
            ("rotor_support.aero_imbalance", "0.05"),
            ("rotor_support.wind_shear_exponent", "0.2"),
            ("rotor_support.hub_height_m", "60.0"),
        ]),
        None,
        None,
    )
    .unwrap();
    let p = &prep.variants[0].model.program;
    assert_eq!(
        (
            p.moorings.len(),
            p.follows.len(),
            p.gyroscopics.len(),
            p.blade_thrusts.len()
        ),
        (2, 5, 1, 1)
    );
    let gpu = solve_all(&prep, Precision::F32, Engine::Gpu(&g), false);
    let cpu = solve_all(&prep, Precision::F32, Engine::Cpu, false);
    let w = compare(
        &prep,
        &gpu,
        &cpu,
        &F32_VS_F32,
        "floating platform, GPU f32 vs CPU f32",
    );
    eprintln!(
        "{}: floating platform, worst vs CPU f32 {}",
        g.record.name,
        e4(w)
    );
    if !g.has_f64() {
        eprintln!("skipped f64: {} has no SHADER_F64", g.record.describe());
        return;
    }
    // f64 on the stop alone: the start-up's counter-flank contacts carry f32 trigonometry's
    // rounding into its meshes' extremes (2e-2 of the IMS mesh force's minimum) in f64 too.
    let stop: Vec<_> = prep.cases.iter().filter(|c| &*c.fault == "estop").collect();
    let named = |r: Vec<LaneResult>| -> Vec<(String, LaneResult)> {
        stop.iter().map(|c| c.id.clone()).zip(r).collect()
    };
    let gpu = named(
        solve_cases_on(
            &prep,
            "floating",
            &stop,
            false,
            Precision::F64,
            Engine::Gpu(&g),
        )
        .unwrap(),
    );
    let cpu = named(solve_cases(&prep, "floating", &stop, false, Precision::F64).unwrap());
    // Heier's exp() runs in f32 on the GPU in f64 mode, as its sin does (DESIGN.md), 2e-7 of the
    // aerodynamic torque, which the stop's counter-flank contacts carry to 1e-6 of a channel;
    // 1e-5 allowed, below the 6e-4 by which an f32 leak moves the extremes (the f32 run above).
    let tol = Tol {
        mean: 1e-5,
        std: 1e-5,
        extreme: 1e-5,
        ldd_cdf: 1e-4,
    };
    let w = compare(
        &prep,
        &gpu,
        &cpu,
        &tol,
        "floating platform, GPU f64 vs CPU f64",
    );
    eprintln!(
        "{}: floating platform f64, worst vs CPU f64 {}",
        g.record.name,
        e4(w)
    );
}

#[test]
fn hub_loads_read_from_a_file_run_alike_on_both_backends() {
    let Some(g) = adapter() else { return };
    // The decoupled method's hub loads: OpenFAST certification test #18's rotor torque and
    // rotating strain-gauge moments (turned to the fixed frame on the host) on nrel5mw-steady's
    // drivetrain carried by two main bearings, 0.2 s of it: the eight-value excitation and the
    // input loads in both kernels, f32 against f32 with the torsional tolerances.
    let fixture = format!(
        "{}/tests/fixtures/openfast/5MW_Land_DLL_WTurb.out",
        env!("CARGO_MANIFEST_DIR")
    );
    let study = shipped("nrel5mw-steady")
        .replace(
            "model = { kind = \"constant\" }",
            &format!("model = {{ kind = \"file\", path = \"{fixture}\", rotor_torque_channel = \"RotTorq\", hub_loads = {{ frame = \"rotating\", moment_channels = [\"LSSGagMya\", \"LSSGagMza\"], azimuth_channel = \"Azimuth\", point_m = 1.912 }} }}"),
        )
        .replace("[wind]\nsample_rate_hz = 20.0", "[wind]\nsample_rate_hz = 160.0")
        + TWO_MAIN_BEARINGS;
    let path = scenario_file("gpu-hub-loads", &study);
    let prep = prepare(
        Some(path.to_str().unwrap()),
        &sets(&[
            ("study.duration_s", "0.2"),
            ("study.transient_s", "0.05"),
            ("matrix.wind_speeds_mps", "[11.4]"),
        ]),
        None,
        None,
    )
    .unwrap();
    let p = &prep.variants[0].model.program;
    assert_eq!((p.input_loads.len(), p.excitation_channels()), (2, 8));
    let gpu = solve_all(&prep, Precision::F32, Engine::Gpu(&g), false);
    let cpu = solve_all(&prep, Precision::F32, Engine::Cpu, false);
    let w = compare(
        &prep,
        &gpu,
        &cpu,
        &F32_VS_F32,
        "hub loads, GPU f32 vs CPU f32",
    );
    eprintln!("{}: hub loads, worst vs CPU f32 {}", g.record.name, e4(w));
}
