//! `drivelanes gpu-survey`: the GPU backend measured on this machine's adapter, as one JSON
//! record: lane-steps per second of batches of the default study's DT1 drivetrain in f32 and
//! f64 at the sizes asked (8k to 1M lanes by default), the f32/f64 ratio, the same batch on the
//! CPU, what the adapter says of itself, and a whole run of the default study. It builds
//! nothing, so that a machine lent for minutes spends them measuring (benches/gpu_device.sh).

use crate::error::{Error, Result};
use crate::pipeline::{self, lane_setup, prepare, Backend, LaneSetup, Prepared, RunOptions};
use crate::program::LaneInput;
use crate::solve::gpu::{self, Gpu};
use crate::solve::{cpu, ChunkPartial, Lanes, Plan, Precision, Sink};
use serde_json::{json, Value};
use std::time::Instant;

#[derive(clap::Args, Debug)]
pub struct GpuSurveyArgs {
    /// Batch sizes, lanes.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_LANES)]
    pub lanes: Vec<usize>,
    /// Steps a batch runs (default 4000 on hardware, 200 on a software adapter).
    #[arg(long)]
    pub steps: Option<u64>,
    /// The adapter, by a part of its name (default: the first hardware adapter).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Lanes of the CPU reference batch (0: none).
    #[arg(long, default_value_t = 8192)]
    pub cpu_lanes: usize,
    /// Override a key of the default study's run, e.g. --set study.duration_s=1 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = crate::scenario::parse_override)]
    pub set: Vec<(String, String)>,
    /// Write the JSON record to this file (default: standard output).
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
}

pub fn command(a: GpuSurveyArgs) -> Result<std::process::ExitCode> {
    let record = survey(&SurveyOptions {
        lanes: a.lanes,
        steps: a.steps,
        adapter: a.adapter,
        study_overrides: a.set,
        cpu_lanes: a.cpu_lanes,
    })?;
    let text = serde_json::to_string_pretty(&record).expect("a JSON value prints");
    match a.out {
        Some(path) => std::fs::write(&path, text + "\n").map_err(|e| Error::output(&path, e))?,
        None => println!("{text}"),
    }
    Ok(std::process::ExitCode::SUCCESS)
}

/// What `gpu-survey` measures.
#[derive(Debug, Clone)]
pub struct SurveyOptions {
    /// Batch sizes, lanes.
    pub lanes: Vec<usize>,
    /// Steps a batch runs (default 4000 on hardware, 200 on a software adapter).
    pub steps: Option<u64>,
    /// The adapter, by a part of its name (default: the first hardware adapter).
    pub adapter: Option<String>,
    /// `--set` edits of the default study's whole run (a cut-down run on a slow adapter).
    pub study_overrides: Vec<(String, String)>,
    /// Lanes of the CPU reference batch (0: none).
    pub cpu_lanes: usize,
}

pub const DEFAULT_LANES: [usize; 4] = [8192, 32768, 131072, 1 << 20];

/// Discards what the kernel reduces: the survey (and `cargo bench --bench gpu`) times the
/// batch, not what follows it.
pub struct Discard;
impl Sink for Discard {
    fn absorb(&self, _: usize, p: &ChunkPartial) {
        std::hint::black_box(p.mean.first());
    }
}

/// A batch of `n` lanes: the default study's DT1 cases repeated, so that neighbouring lanes
/// differ as they do in a study.
pub struct SurveyBatch {
    inputs: Vec<LaneInput>,
    psi: Vec<f64>,
    excitation: Vec<f64>,
    series: Vec<bool>,
    wind_samples: usize,
    excitation_channels: usize,
}

impl SurveyBatch {
    pub fn of(prep: &Prepared, n: usize) -> Self {
        let v = &prep.variants[0];
        let setups: Vec<LaneSetup> = prep
            .cases
            .iter()
            .filter_map(|c| lane_setup(prep, v, &c).ok())
            .collect();
        let (inputs, psi, excitation) =
            pipeline::gather_lanes((0..n).map(|i| &setups[i % setups.len()]));
        SurveyBatch {
            inputs,
            psi,
            excitation,
            series: vec![false; n],
            wind_samples: prep.wind_samples,
            excitation_channels: v.model.program.excitation_channels(),
        }
    }

    pub fn lanes(&self) -> Lanes<'_> {
        Lanes {
            inputs: &self.inputs,
            initial_psi: &self.psi,
            excitation: &self.excitation,
            wind_samples: self.wind_samples,
            excitation_channels: self.excitation_channels,
            series: &self.series,
        }
    }
}

/// The default study's DT1 variant, prepared for the survey's batches.
pub fn dt1() -> Result<Prepared> {
    prepare(None, &[], Some("variant=DT1"), None)
}

/// The plan of a survey batch: `steps` steps, statistics from the first.
pub fn batch_plan(prep: &Prepared, steps: u64) -> Plan {
    Plan {
        steps,
        chunk_steps: 2000,
        stats_from_step: 0,
        ..prep.plan.clone()
    }
}

fn precision_name(p: Precision) -> &'static str {
    match p {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    }
}

/// Seconds of one batch, the faster of two runs where one is short (a first run pays for the
/// pipeline's compilation).
fn time_batch(
    mut run: impl FnMut() -> std::result::Result<(), String>,
) -> std::result::Result<f64, String> {
    let t0 = Instant::now();
    run()?;
    let first = t0.elapsed().as_secs_f64();
    if first > 5.0 {
        return Ok(first);
    }
    let t1 = Instant::now();
    run()?;
    Ok(first.min(t1.elapsed().as_secs_f64()))
}

pub fn survey(opts: &SurveyOptions) -> Result<Value> {
    let g: Gpu = match &opts.adapter {
        Some(n) => gpu::open(Some(n)),
        None => gpu::open(None),
    }
    .map_err(Error::Backend)?;
    let software = g.record.is_software();
    let steps = opts.steps.unwrap_or(if software { 200 } else { 4000 });
    let prep = dt1()?;
    let plan = batch_plan(&prep, steps);
    let program = &prep.variants[0].model.program;
    let precisions: Vec<Precision> = if g.has_f64() {
        vec![Precision::F32, Precision::F64]
    } else {
        vec![Precision::F32]
    };
    let mut batches = vec![];
    let mut ratios = vec![];
    for &n in &opts.lanes {
        let b = SurveyBatch::of(&prep, n);
        let l = b.lanes();
        let mut rate = [None, None];
        for &p in &precisions {
            let cap = g.max_batch_lanes(program, &plan, prep.wind_samples, p);
            let s = time_batch(|| g.run_batch(program, &l, &plan, p, &Discard))
                .map_err(Error::Backend)?;
            let r = (n as u64 * steps) as f64 / s;
            rate[usize::from(p == Precision::F64)] = Some(r);
            batches.push(json!({
                "lanes": n,
                "precision": precision_name(p),
                "steps": steps,
                "seconds": s,
                "lane_steps_per_s": r,
                "max_batch_lanes": cap,
                "parts": n.div_ceil(cap.max(1)),
            }));
        }
        if let [Some(r32), Some(r64)] = rate {
            ratios.push(json!({"lanes": n, "f32_over_f64": r32 / r64}));
        }
    }
    let mut cpu_rows = vec![];
    if opts.cpu_lanes > 0 {
        let b = SurveyBatch::of(&prep, opts.cpu_lanes);
        let l = b.lanes();
        for p in [Precision::F32, Precision::F64] {
            let s = time_batch(|| {
                cpu::run_batch(program, &l, &plan, p, &Discard);
                Ok(())
            })
            .map_err(Error::Backend)?;
            cpu_rows.push(json!({
                "lanes": opts.cpu_lanes,
                "precision": precision_name(p),
                "threads": rayon::current_num_threads(),
                "lane_steps_per_s": (opts.cpu_lanes as u64 * steps) as f64 / s,
            }));
        }
    }
    // The device goes before the study's run opens its own.
    let adapter = g.record.clone();
    drop(g);
    let out = std::env::temp_dir().join(format!("drivelanes-gpu-survey-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = pipeline::run(&RunOptions {
        out: Some(out.clone()),
        backend: Backend::Gpu,
        adapter: opts.adapter.clone(),
        overrides: opts.study_overrides.clone(),
        quiet: true,
        ..RunOptions::default()
    });
    let _ = std::fs::remove_dir_all(&out);
    let run = run?;
    Ok(json!({
        "drivelanes_version": env!("CARGO_PKG_VERSION"),
        "utc": crate::output::utc_now().1,
        "adapter": adapter,
        "workgroup_size": gpu::codegen::WORKGROUP,
        // wgpu exposes no register or occupancy query; a profiler (Nsight Compute) reads them.
        "registers_per_thread": Value::Null,
        "program": {
            "variant": prep.variants[0].name,
            "dofs": program.dofs.len(),
            "states": program.n_state(),
            "channels": program.channels.len(),
        },
        "batches": batches,
        "ratios": ratios,
        "cpu": cpu_rows,
        "default_study": {
            "cases": run.counts.total,
            "ok": run.counts.ok,
            "lane_steps": run.lane_steps,
            "wall_s": run.wall_s,
            "lane_steps_per_s": run.lane_steps as f64 / run.wall_s.max(1e-9),
        },
    }))
}
