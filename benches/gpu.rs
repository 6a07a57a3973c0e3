//! Lane-steps per second of the GPU and CPU backends on the same machine, for batches of 1k, 8k
//! and 32k lanes of the default study's DT1 drivetrain (13 DOFs), in f32 (and on the GPU in f64
//! where the adapter has it). `drivelanes gpu-survey` measures the same batches up to 1M lanes
//! as one JSON record, for a lent machine (benches/gpu_device.sh).
//!
//! Run with `cargo bench --bench gpu`. The GPU is the first hardware adapter, else lavapipe;
//! `DRIVELANES_BENCH_ADAPTER=name` picks another. A batch runs `DRIVELANES_BENCH_STEPS` steps
//! (default 4000 on hardware, 200 on a software adapter, which is some hundred times slower) in
//! chunks of 2000, and the time includes everything a run pays per batch: buffers, excitation
//! upload, dispatches, read-back and the f64 merge of every chunk's partials.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use drivelanes::commands::gpu_survey::{batch_plan, dt1, Discard, SurveyBatch};
use drivelanes::solve::gpu::{self, Gpu};
use drivelanes::solve::{cpu, Precision};
use std::time::Duration;

fn adapter() -> Option<Gpu> {
    match std::env::var("DRIVELANES_BENCH_ADAPTER") {
        Ok(n) => gpu::open(Some(&n)).ok(),
        Err(_) => gpu::open(None)
            .or_else(|_| gpu::open(Some("llvmpipe")))
            .ok(),
    }
}

fn throughput(c: &mut Criterion) {
    let prep = dt1().expect("the default study is valid");
    let g = adapter();
    let software = g.as_ref().is_none_or(|g| g.record.is_software());
    let steps: u64 = std::env::var("DRIVELANES_BENCH_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if software { 200 } else { 4000 });
    let plan = batch_plan(&prep, steps);
    let program = &prep.variants[0].model.program;
    match &g {
        Some(g) => println!("GPU adapter: {}", g.record.describe()),
        None => println!("no GPU adapter: CPU figures only"),
    }
    for n in [1024usize, 8192, 32768] {
        let b = SurveyBatch::of(&prep, n);
        let l = b.lanes();
        let mut grp = c.benchmark_group(format!("lanes_{n}"));
        grp.throughput(Throughput::Elements(n as u64 * steps));
        grp.sample_size(10)
            .measurement_time(Duration::from_secs(10))
            .warm_up_time(Duration::from_secs(1));
        grp.bench_function("cpu_f32", |bn| {
            bn.iter(|| cpu::run_batch(program, &l, &plan, Precision::F32, &Discard))
        });
        if let Some(g) = &g {
            grp.bench_function("gpu_f32", |bn| {
                bn.iter(|| {
                    g.run_batch(program, &l, &plan, Precision::F32, &Discard)
                        .expect("the GPU runs the batch")
                })
            });
            if g.has_f64() {
                grp.bench_function("gpu_f64", |bn| {
                    bn.iter(|| {
                        g.run_batch(program, &l, &plan, Precision::F64, &Discard)
                            .expect("the GPU runs the batch")
                    })
                });
            }
        }
        grp.finish();
    }
}

criterion_group!(benches, throughput);
criterion_main!(benches);
