//! The GPU backend: every lane one invocation of a WGSL RK4 kernel generated from the
//! LaneProgram, run through wgpu chunk after chunk. It hands the sink the same per-chunk partials
//! as the CPU backend, so that everything after `solve/` is backend-blind.
//!
//! Chunks are split into dispatches of bounded length: a dispatch never runs long enough to trip
//! a driver watchdog, and on lavapipe it stays under the 65,535 loop iterations after which every
//! loop of an invocation silently stops (reference/gpu_kernels.md 3). The state and the chunk's
//! accumulators stay on the device between dispatches, so where a chunk is split does not change
//! a single bit. A chunk's partials are copied to one of two staging buffers and read while the
//! next chunk runs.

mod adapter;
pub mod codegen;
pub mod trace;

use adapter::all_adapters;
pub use adapter::{list_adapters, AdapterRecord};

use super::{ChunkPartial, Lanes, Plan, Precision, Sink};
use crate::program::real::Real;
use crate::program::step::LaneStart;
use crate::program::LaneProgram;
use codegen::{Layout, Specialisation};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Steps one dispatch may run on a software adapter: lavapipe's loop limiter stops every loop of
/// an invocation after 65,535 iterations in total, and the step loop is the kernel's only loop;
/// the margin covers any loop a driver might add.
pub const SOFTWARE_MAX_DISPATCH_STEPS: u32 = 60_000;
/// Lane-steps per dispatch on a hardware adapter: about 0.1 s on a GPU that runs 2e9 lane-steps
/// per second, far inside the 2 s Windows watchdog even on a GPU twenty times slower.
const DISPATCH_LANE_STEPS: u64 = 1 << 28;
use codegen::WORKGROUP;
/// Host memory a batch may hold for its lanes' excitation series (f64, before upload).
const HOST_EXCITATION_BUDGET_BYTES: usize = 2 << 30;

/// An open device, ready to run batches.
pub struct Gpu {
    pub record: AdapterRecord,
    device: wgpu::Device,
    queue: wgpu::Queue,
    limits: wgpu::Limits,
    /// The first uncaptured error or device loss, which ends the run on this device.
    fault: Arc<Mutex<Option<String>>>,
    pipelines: Mutex<HashMap<String, Arc<wgpu::ComputePipeline>>>,
    /// At most this many lanes a part, below what the device holds: a batch above it runs in
    /// parts on any device, so that the split path is tested where the device holds it whole.
    lane_cap: Option<usize>,
}

fn found(adapters: &[wgpu::Adapter]) -> String {
    if adapters.is_empty() {
        "no adapter at all (is a Vulkan driver installed? Debian: apt install mesa-vulkan-drivers libvulkan1)".into()
    } else {
        adapters
            .iter()
            .map(|a| AdapterRecord::of(a).describe())
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// Opens an adapter: with a name, the first whose name contains it (any kind, software
/// included); without, the best hardware GPU (discrete before integrated before virtual).
pub fn open(name: Option<&str>) -> Result<Gpu, String> {
    let (_instance, adapters) = all_adapters();
    let chosen = match name {
        Some(n) => {
            let want = n.to_lowercase();
            adapters
                .iter()
                .find(|a| a.get_info().name.to_lowercase().contains(&want))
                .ok_or_else(|| {
                    format!("no adapter named like `{n}`; found: {}", found(&adapters))
                })?
        }
        None => {
            let rank = |a: &wgpu::Adapter| match a.get_info().device_type {
                wgpu::DeviceType::DiscreteGpu => Some(0),
                wgpu::DeviceType::IntegratedGpu => Some(1),
                wgpu::DeviceType::VirtualGpu => Some(2),
                wgpu::DeviceType::Other => Some(3),
                wgpu::DeviceType::Cpu => None,
            };
            adapters
                .iter()
                .filter_map(|a| rank(a).map(|r| (r, a)))
                .min_by_key(|(r, _)| *r)
                .map(|(_, a)| a)
                .ok_or_else(|| {
                    format!(
                        "no GPU adapter; found: {} (a software adapter runs only when named, e.g. --adapter llvmpipe)",
                        found(&adapters)
                    )
                })?
        }
    };
    let record = AdapterRecord::of(chosen);
    let mut features = wgpu::Features::empty();
    if record.shader_f64 {
        features |= wgpu::Features::SHADER_F64;
    }
    // The adapter's own limits, not the defaults: a batch of tens of thousands of lanes needs
    // storage bindings far beyond the default 128 MiB.
    let limits = chosen.limits();
    let (device, queue) = pollster::block_on(chosen.request_device(&wgpu::DeviceDescriptor {
        label: Some("drivelanes"),
        required_features: features,
        required_limits: limits.clone(),
        ..Default::default()
    }))
    .map_err(|e| format!("{}: cannot open the device: {e}", record.describe()))?;
    let fault = Arc::new(Mutex::new(None::<String>));
    let f = fault.clone();
    device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
        let mut slot = f.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert_with(|| format!("GPU error: {e}"));
    }));
    let f = fault.clone();
    device.set_device_lost_callback(move |reason, msg| {
        let mut slot = f.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert_with(|| format!("GPU device lost ({reason:?}): {msg}"));
    });
    Ok(Gpu {
        record,
        device,
        queue,
        limits,
        fault,
        pipelines: Mutex::new(HashMap::new()),
        lane_cap: None,
    })
}

/// wgpu's errors span lines ("Validation Error\n\nCaused by:\n  ..."); a log line and a manifest
/// field read better with one.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn real_bytes(p: Precision) -> u64 {
    match p {
        Precision::F32 => 4,
        Precision::F64 => 8,
    }
}

/// Values in the lanes' precision, as bytes.
fn to_bytes(p: Precision, values: impl Iterator<Item = f64>) -> Vec<u8> {
    match p {
        Precision::F32 => {
            let v: Vec<f32> = values.map(|x| x as f32).collect();
            bytemuck::cast_slice(&v).to_vec()
        }
        Precision::F64 => {
            let v: Vec<f64> = values.collect();
            bytemuck::cast_slice(&v).to_vec()
        }
    }
}

fn from_bytes(p: Precision, bytes: &[u8]) -> Vec<f64> {
    match p {
        Precision::F32 => bytemuck::pod_collect_to_vec::<u8, f32>(bytes)
            .into_iter()
            .map(f64::from)
            .collect(),
        Precision::F64 => bytemuck::pod_collect_to_vec::<u8, f64>(bytes),
    }
}

/// The kernel's uniform block, as shaders/lanes.wgsl declares it.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable, Default)]
struct Params {
    first_step: u32,
    n_steps: u32,
    n_lanes: u32,
    chunk_start: u32,
    chunk_end: u32,
    exc_first: u32,
    stats_from_step: u32,
    series_from_step: u32,
    series_to_step: u32,
    series_first_block: u32,
    n_series: u32,
    inf_bits: u32,
    rf_first_block: u32,
    rf_offset: u32,
    _pad2: u32,
    _pad3: u32,
}

/// Names and byte offsets of `Params`' fields, and its size: what the kernel's `Params` struct
/// must match (tests/kernel.rs checks it against the generated WGSL).
pub struct ParamsLayout {
    pub fields: Vec<(&'static str, usize)>,
    pub size: usize,
}

macro_rules! params_fields {
    ($($f:ident),*) => {
        vec![$((stringify!($f), std::mem::offset_of!(Params, $f))),*]
    };
}

pub fn params_layout() -> ParamsLayout {
    ParamsLayout {
        fields: params_fields!(
            first_step,
            n_steps,
            n_lanes,
            chunk_start,
            chunk_end,
            exc_first,
            stats_from_step,
            series_from_step,
            series_to_step,
            series_first_block,
            n_series,
            inf_bits,
            rf_first_block,
            rf_offset,
            _pad2,
            _pad3
        ),
        size: std::mem::size_of::<Params>(),
    }
}

fn align(x: u64) -> u64 {
    x.div_ceil(256) * 256
}

/// Series blocks one chunk can hold at most.
fn series_blocks_per_chunk(plan: &Plan) -> u64 {
    plan.chunk_steps as u64 / plan.series_every.max(1) as u64 + 1
}

/// Blocks pushed in [a, b): steps s with (s + 1) a multiple of `every`.
fn blocks_between(a: u64, b: u64, every: u64) -> u64 {
    if b <= a {
        0
    } else {
        b / every - a / every
    }
}

impl Gpu {
    pub fn has_f64(&self) -> bool {
        self.record.shader_f64
    }

    /// Steps of one dispatch for a batch of `lanes` lanes.
    fn dispatch_steps(&self, lanes: usize) -> u32 {
        let by_time = (DISPATCH_LANE_STEPS / lanes.max(1) as u64).clamp(64, u32::MAX as u64) as u32;
        if self.record.is_software() {
            by_time.min(SOFTWARE_MAX_DISPATCH_STEPS)
        } else {
            by_time
        }
    }

    /// The most lanes one batch may have on this device for this program: every buffer within
    /// the adapter's binding and buffer limits, and the host's excitation within its budget.
    pub fn max_batch_lanes(
        &self,
        program: &LaneProgram,
        plan: &Plan,
        wind_samples: usize,
        precision: Precision,
    ) -> usize {
        let lay = Layout::new(program, plan.rainflow_channels.len());
        let rb = real_bytes(precision);
        let binding = self
            .limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size);
        // Staging holds words, accumulators, LDD steps and series together.
        let per_lane_staging = 4 * lay.n_words as u64
            + rb * lay.n_accumulators as u64
            + 4 * lay.n_step_counters as u64;
        let rf_per_lane = rb
            * (plan.chunk_steps as u64 / plan.rainflow_every.max(1) as u64 + 1)
            * plan.rainflow_channels.len() as u64;
        let per_lane_staging = per_lane_staging + rf_per_lane;
        let per_lane = [
            rf_per_lane,
            rb * lay.n_lane_state as u64,
            rb * lay.n_accumulators as u64,
            4 * lay.n_step_counters.max(1) as u64,
            per_lane_staging,
            // Excitation window of the longest dispatch.
            rb * program.excitation_channels() as u64
                * (plan.chunk_steps.min(SOFTWARE_MAX_DISPATCH_STEPS) as u64
                    / plan.steps_per_wind_sample.max(1) as u64
                    + 3),
        ];
        let worst = per_lane.iter().copied().max().unwrap_or(1).max(1);
        let device_lanes = (binding / worst) as usize;
        let host_lanes = HOST_EXCITATION_BUDGET_BYTES
            / (wind_samples * program.excitation_channels() * 8).max(1);
        let dispatch_lanes = (self.limits.max_compute_workgroups_per_dimension as usize)
            .saturating_mul(self.limits.max_compute_workgroups_per_dimension as usize)
            .saturating_mul(WORKGROUP as usize);
        device_lanes
            .min(host_lanes)
            .min(dispatch_lanes)
            .min(self.lane_cap.unwrap_or(usize::MAX))
            .max(1)
    }

    /// The device with at most `lanes` lanes a part (see `max_batch_lanes`).
    pub fn with_max_batch_lanes(mut self, lanes: usize) -> Gpu {
        self.lane_cap = Some(lanes.max(1));
        self
    }

    fn pipeline(&self, source: String) -> Result<Arc<wgpu::ComputePipeline>, String> {
        let mut cache = self.pipelines.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(p) = cache.get(&source) {
            return Ok(p.clone());
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = self
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("drivelanes lanes"),
                source: wgpu::ShaderSource::Wgsl(source.as_str().into()),
            });
        let pipeline = self
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("drivelanes lanes"),
                layout: None,
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(format!(
                "{}: the generated kernel does not compile: {e}",
                self.record.describe()
            ));
        }
        let p = Arc::new(pipeline);
        cache.insert(source, p.clone());
        Ok(p)
    }

    fn check_fault(&self) -> Result<(), String> {
        match self.fault.lock().unwrap_or_else(|p| p.into_inner()).clone() {
            Some(f) => Err(format!("{}: {}", self.record.describe(), one_line(&f))),
            None => Ok(()),
        }
    }

    /// Makes the device unusable, as a driver reset would: the fault-injection hook that tests
    /// use to see a lost device end the GPU part of a run cleanly.
    pub fn lose_device(&self) {
        self.device.destroy();
    }

    /// Runs a batch and hands every lane's partials of every chunk to the sink. A batch larger
    /// than the device holds runs in parts, one after another. An error ends the batch; what the
    /// sink received before it belongs to an incomplete batch.
    pub fn run_batch(
        &self,
        program: &LaneProgram,
        lanes: &Lanes,
        plan: &Plan,
        precision: Precision,
        sink: &dyn Sink,
    ) -> Result<(), String> {
        let cap = self.max_batch_lanes(program, plan, lanes.wind_samples, precision);
        let n = lanes.len();
        if n <= cap {
            return self.run_part(program, lanes, plan, precision, sink);
        }
        let n_dof = program.dofs.len();
        for start in (0..n).step_by(cap) {
            let end = (start + cap).min(n);
            let part = lanes.slice(start..end, n_dof);
            let shifted = Offset {
                inner: sink,
                offset: start,
            };
            self.run_part(program, &part, plan, precision, &shifted)?;
        }
        Ok(())
    }

    fn run_part(
        &self,
        program: &LaneProgram,
        lanes: &Lanes,
        plan: &Plan,
        precision: Precision,
        sink: &dyn Sink,
    ) -> Result<(), String> {
        if precision == Precision::F64 && !self.has_f64() {
            return Err(format!(
                "{} has no SHADER_F64; run in f32 or on the CPU",
                self.record.describe()
            ));
        }
        let n_lanes = lanes.len();
        if n_lanes == 0 || plan.steps == 0 {
            return Ok(());
        }
        if plan.steps >= u32::MAX as u64 {
            return Err(format!(
                "{} steps per case is more than the GPU kernel counts (2^32 - 1)",
                plan.steps
            ));
        }
        self.check_fault()?;
        let spec = Specialisation {
            steps_per_sample: plan.steps_per_wind_sample,
            series_every: plan.series_every.max(1),
            rainflow_channels: plan.rainflow_channels.clone(),
            rainflow_every: plan.rainflow_every.max(1),
        };
        let pipeline = self.pipeline(codegen::generate(program, precision, &spec))?;
        let lay = Layout::new(program, plan.rainflow_channels.len());
        let rb = real_bytes(precision);
        let l64 = n_lanes as u64;
        let sps = plan.steps_per_wind_sample.max(1) as u64;
        let dispatch_steps = self.dispatch_steps(n_lanes) as u64;
        let window = (dispatch_steps.min(plan.chunk_steps as u64) / sps + 3) as usize;
        let ne = program.excitation_channels();
        debug_assert_eq!(lanes.excitation_channels, ne);
        let series_lanes: Vec<usize> = (0..n_lanes).filter(|&l| lanes.series[l]).collect();
        let n_series = series_lanes.len();
        let max_blocks = series_blocks_per_chunk(plan);

        let scope = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let empty = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: align(size.max(4)),
                usage,
                mapped_at_creation: false,
            })
        };
        let params_buf = empty(
            "params",
            std::mem::size_of::<Params>() as u64,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let cq = if program.cq_table.is_empty() {
            vec![0.0]
        } else {
            program.cq_table.clone()
        };
        // Written through the queue rather than mapped at creation: on a lost device a write
        // is an error the scope reports, where a mapping would panic.
        let init = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
            let b = empty(
                label,
                bytes.len() as u64,
                usage | wgpu::BufferUsages::COPY_DST,
            );
            self.queue.write_buffer(&b, 0, bytes);
            b
        };
        let cq_buf = init(
            "cq table",
            &to_bytes(precision, cq.into_iter()),
            wgpu::BufferUsages::STORAGE,
        );
        let exc_buf = empty(
            "excitation window",
            rb * (window * ne) as u64 * l64,
            storage,
        );
        let state_buf = init(
            "lane state",
            &to_bytes(
                precision,
                initial_state(program, &lay, lanes, precision).into_iter(),
            ),
            storage,
        );
        let nw = lay.n_words;
        let mut words = vec![0u32; nw * n_lanes];
        for (l, inp) in lanes.inputs.iter().enumerate() {
            let ev = [
                inp.dip_start_step,
                inp.dip_end_step,
                inp.disconnect_step,
                inp.estop_step,
                inp.connect_step,
                inp.connect_ramp_steps,
                inp.brake_ramp_steps,
            ];
            for (j, v) in ev.iter().enumerate() {
                words[(codegen::WORD_EVENTS + j) * n_lanes + l] = *v;
            }
        }
        for (slot, &l) in series_lanes.iter().enumerate() {
            words[2 * n_lanes + l] = slot as u32;
        }
        for l in 0..n_lanes {
            if !lanes.series[l] {
                words[2 * n_lanes + l] = u32::MAX;
            }
        }
        let words_bytes = 4 * words.len() as u64;
        let words_buf = init(
            "lane words",
            bytemuck::cast_slice(&words),
            storage | wgpu::BufferUsages::COPY_SRC,
        );
        let acc_bytes = rb * lay.n_accumulators as u64 * l64;
        let acc_buf = empty(
            "accumulators",
            acc_bytes,
            storage | wgpu::BufferUsages::COPY_SRC,
        );
        let ldd_bytes = 4 * lay.n_step_counters as u64 * l64;
        let ldd_buf = empty(
            "ldd steps",
            ldd_bytes,
            storage | wgpu::BufferUsages::COPY_SRC,
        );
        // Series slots of the flagged lanes, then every lane's rainflow blocks.
        let rf_offset = max_blocks * lay.n_channel as u64 * n_series as u64;
        let rf_blocks = plan.chunk_steps as u64 / plan.rainflow_every.max(1) as u64 + 1;
        let series_bytes = rb * (rf_offset + rf_blocks * plan.rainflow_channels.len() as u64 * l64);
        let series_buf = empty(
            "series",
            series_bytes,
            storage | wgpu::BufferUsages::COPY_SRC,
        );
        let off_acc = align(words_bytes);
        let off_ldd = off_acc + align(acc_bytes);
        let off_series = off_ldd + align(ldd_bytes);
        let staging_size = off_series + align(series_bytes);
        let staging: Vec<wgpu::Buffer> = (0..2)
            .map(|_| {
                empty(
                    "partials staging",
                    staging_size,
                    wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                )
            })
            .collect();
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(format!(
                "{}: cannot allocate the buffers of {n_lanes} lanes: {e}",
                self.record.describe()
            ));
        }
        let layout = pipeline.get_bind_group_layout(0);
        let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("lanes"),
            layout: &layout,
            entries: &[
                (0, &params_buf),
                (1, &cq_buf),
                (2, &exc_buf),
                (3, &state_buf),
                (4, &words_buf),
                (5, &acc_buf),
                (6, &ldd_buf),
                (7, &series_buf),
            ]
            .map(|(binding, b)| wgpu::BindGroupEntry {
                binding,
                resource: b.as_entire_binding(),
            }),
        });
        let groups = (n_lanes as u32).div_ceil(WORKGROUP);
        let max_x = self.limits.max_compute_workgroups_per_dimension.max(1);
        let (gx, gy) = (groups.min(max_x), groups.div_ceil(max_x));

        let regions = Regions {
            rf_offset,
            off_acc,
            off_ldd,
            off_series,
            acc_bytes,
            ldd_bytes,
            series_bytes,
        };
        let read = |p: &PendingChunk| {
            self.read_chunk(
                p,
                &staging,
                &regions,
                lanes,
                &lay,
                plan,
                precision,
                &series_lanes,
                sink,
            )
        };
        let mut pending: Option<PendingChunk> = None;
        let mut chunk_index = 0usize;
        let mut chunk_first = 0u64;
        let mut exc_window = vec![0.0f64; window * ne * n_lanes];
        while chunk_first < plan.steps {
            if sink.stopped() {
                // Abandoned at a chunk: the caller discards the batch and computes it again.
                return Ok(());
            }
            let chunk_end = (chunk_first + plan.chunk_steps as u64).min(plan.steps);
            let stage = &staging[chunk_index % 2];
            let mut first = chunk_first;
            let mut last_submission = None;
            while first < chunk_end {
                let end = (first + dispatch_steps).min(chunk_end);
                let exc_first = first / sps;
                let exc_last = (end - 1) / sps + 1;
                let samples = (exc_last - exc_first + 1) as usize;
                debug_assert!(samples <= window);
                // The window of excitation samples this dispatch reads, slot-major.
                for s in 0..samples {
                    for c in 0..ne {
                        let row = (s * ne + c) * n_lanes;
                        for l in 0..n_lanes {
                            let i = (l * lanes.wind_samples + exc_first as usize + s) * ne + c;
                            exc_window[row + l] = lanes.excitation[i];
                        }
                    }
                }
                let used = samples * ne * n_lanes;
                self.queue.write_buffer(
                    &exc_buf,
                    0,
                    &to_bytes(precision, exc_window[..used].iter().copied()),
                );
                let a = chunk_first.max(plan.series_from_step);
                let every = plan.series_every.max(1) as u64;
                let params = Params {
                    first_step: first as u32,
                    n_steps: (end - first) as u32,
                    n_lanes: n_lanes as u32,
                    chunk_start: u32::from(first == chunk_first),
                    chunk_end: u32::from(end == chunk_end),
                    exc_first: exc_first as u32,
                    stats_from_step: plan.stats_from_step.min(u32::MAX as u64) as u32,
                    series_from_step: plan.series_from_step.min(u32::MAX as u64) as u32,
                    series_to_step: plan.series_to_step.min(u32::MAX as u64) as u32,
                    series_first_block: (a / every) as u32,
                    n_series: n_series as u32,
                    inf_bits: f32::INFINITY.to_bits(),
                    rf_first_block: (chunk_first.max(plan.stats_from_step) - plan.stats_from_step)
                        .div_euclid(plan.rainflow_every.max(1) as u64)
                        as u32,
                    rf_offset: rf_offset as u32,
                    _pad2: 0,
                    _pad3: 0,
                };
                self.queue
                    .write_buffer(&params_buf, 0, bytemuck::bytes_of(&params));
                let mut enc = self
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
                if first == chunk_first {
                    enc.clear_buffer(&acc_buf, 0, None);
                    enc.clear_buffer(&ldd_buf, 0, None);
                }
                {
                    let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some("lanes"),
                        timestamp_writes: None,
                    });
                    pass.set_pipeline(&pipeline);
                    pass.set_bind_group(0, &bind, &[]);
                    pass.dispatch_workgroups(gx, gy, 1);
                }
                if end == chunk_end {
                    enc.copy_buffer_to_buffer(&words_buf, 0, stage, 0, words_bytes);
                    if acc_bytes > 0 {
                        enc.copy_buffer_to_buffer(&acc_buf, 0, stage, off_acc, acc_bytes);
                    }
                    if ldd_bytes > 0 {
                        enc.copy_buffer_to_buffer(&ldd_buf, 0, stage, off_ldd, ldd_bytes);
                    }
                    if series_bytes > 0 {
                        enc.copy_buffer_to_buffer(&series_buf, 0, stage, off_series, series_bytes);
                    }
                }
                last_submission = Some(self.queue.submit([enc.finish()]));
                first = end;
            }
            // Read the previous chunk while this one runs.
            if let Some(p) = pending.take() {
                read(&p)?;
            }
            self.check_fault()?;
            pending = Some(PendingChunk {
                index: chunk_index,
                first: chunk_first,
                end: chunk_end,
                submission: last_submission.expect("a chunk has at least one dispatch"),
            });
            chunk_first = chunk_end;
            chunk_index += 1;
        }
        if let Some(p) = pending.take() {
            read(&p)?;
        }
        self.check_fault()
    }

    #[allow(clippy::too_many_arguments)]
    fn read_chunk(
        &self,
        p: &PendingChunk,
        staging: &[wgpu::Buffer],
        r: &Regions,
        lanes: &Lanes,
        lay: &Layout,
        plan: &Plan,
        precision: Precision,
        series_lanes: &[usize],
        sink: &dyn Sink,
    ) -> Result<(), String> {
        let buf = &staging[p.index % 2];
        let slice = buf.slice(..);
        let mapped = Arc::new(Mutex::new(None));
        let m = mapped.clone();
        slice.map_async(wgpu::MapMode::Read, move |res| {
            *m.lock().unwrap_or_else(|p| p.into_inner()) = Some(res);
        });
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(p.submission.clone()),
                timeout: None,
            })
            .map_err(|e| format!("{}: waiting for chunk results: {e}", self.record.describe()))?;
        self.check_fault()?;
        match mapped.lock().unwrap_or_else(|p| p.into_inner()).take() {
            Some(Ok(())) => {}
            Some(Err(e)) => {
                return Err(format!(
                    "{}: cannot read chunk results: {e}",
                    self.record.describe()
                ))
            }
            None => {
                return Err(format!(
                    "{}: chunk results never became readable",
                    self.record.describe()
                ))
            }
        }
        let n = lanes.len();
        let nc = lay.n_channel;
        let nb = lay.n_ldd_bins;
        let (words, acc, ldd, series) = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| format!("{}: {e}", self.record.describe()))?;
            let words: Vec<u32> = bytemuck::pod_collect_to_vec(&view[..12 * n]);
            let acc = from_bytes(
                precision,
                &view[r.off_acc as usize..(r.off_acc + r.acc_bytes) as usize],
            );
            let ldd: Vec<u32> = bytemuck::pod_collect_to_vec(
                &view[r.off_ldd as usize..(r.off_ldd + r.ldd_bytes) as usize],
            );
            let series = from_bytes(
                precision,
                &view[r.off_series as usize..(r.off_series + r.series_bytes) as usize],
            );
            (words, acc, ldd, series)
        };
        buf.unmap();
        let every = plan.series_every.max(1) as u64;
        let a = p.first.max(plan.series_from_step);
        let b = p.end.min(plan.series_to_step);
        let blocks = blocks_between(a, b, every) as usize;
        let s0 = plan.stats_from_step;
        let rf_every = plan.rainflow_every.max(1) as u64;
        let n_rf = plan.rainflow_channels.len();
        let rf_blocks = if p.end > s0 {
            ((p.end - s0) / rf_every - (p.first.max(s0) - s0) / rf_every) as usize
        } else {
            0
        };
        let rf_at = r.rf_offset as usize;
        let n_series = series_lanes.len();
        let mut slot_of = vec![usize::MAX; n];
        for (s, &l) in series_lanes.iter().enumerate() {
            slot_of[l] = s;
        }
        (0..n)
            .into_par_iter()
            .for_each_init(ChunkPartial::default, |part, l| {
                part.first_step = p.first;
                part.steps = (p.end - p.first) as u32;
                part.count = words[n + l] as u64;
                part.mean.clear();
                part.m2.clear();
                part.min.clear();
                part.max.clear();
                for c in 0..nc {
                    part.mean.push(acc[(4 * c) * n + l]);
                    part.m2.push(acc[(4 * c + 1) * n + l]);
                    part.min.push(acc[(4 * c + 2) * n + l]);
                    part.max.push(acc[(4 * c + 3) * n + l]);
                }
                part.ldd_steps.clear();
                part.ldd_revolutions.clear();
                for bin in 0..nb {
                    part.ldd_steps.push(ldd[bin * n + l] as u64);
                    part.ldd_revolutions.push(acc[(4 * nc + bin) * n + l]);
                }
                part.series_first_block = a.div_ceil(every);
                part.series.clear();
                if slot_of[l] != usize::MAX {
                    let s = slot_of[l];
                    for blk in 0..blocks {
                        for c in 0..nc {
                            part.series.push(series[(blk * nc + c) * n_series + s]);
                        }
                    }
                }
                part.contact_steps.clear();
                part.contact_events.clear();
                part.contact_first_step.clear();
                for m in 0..lay.n_mesh {
                    let at = |j: usize| ldd[(nb + 3 * m + j) * n + l];
                    part.contact_steps.push(at(0) as u64);
                    part.contact_events.push(at(1) as u64);
                    part.contact_first_step.push(match at(2) {
                        0 => None,
                        s => Some(s as u64 - 1),
                    });
                }
                part.guard_first_step.clear();
                for gi in 0..lay.n_guard {
                    part.guard_first_step
                        .push(match ldd[(nb + 3 * lay.n_mesh + gi) * n + l] {
                            0 => None,
                            s => Some(s as u64 - 1),
                        });
                }
                part.rainflow.clear();
                for blk in 0..rf_blocks {
                    for j in 0..n_rf {
                        part.rainflow.push(series[rf_at + (blk * n_rf + j) * n + l]);
                    }
                }
                part.diverged_at_step = match words[l] {
                    0 => None,
                    s => Some(s as u64 - 1),
                };
                sink.absorb(l, part);
            });
        Ok(())
    }
}

/// A sink for a part of a batch: lane i of the part is lane offset + i of the batch.
struct Offset<'a> {
    inner: &'a dyn Sink,
    offset: usize,
}

impl Sink for Offset<'_> {
    fn stopped(&self) -> bool {
        self.inner.stopped()
    }
    fn absorb(&self, lane: usize, partial: &ChunkPartial) {
        self.inner.absorb(self.offset + lane, partial);
    }
}

struct Regions {
    /// Where the rainflow blocks start in the series region, in values.
    rf_offset: u64,
    off_acc: u64,
    off_ldd: u64,
    off_series: u64,
    acc_bytes: u64,
    ldd_bytes: u64,
    series_bytes: u64,
}

struct PendingChunk {
    index: usize,
    first: u64,
    end: u64,
    submission: wgpu::SubmissionIndex,
}

/// The lane_state buffer at step 0, slot-major: each lane's start (program::step::LaneStart) in
/// the lanes' precision, as the CPU kernel's blocks start, held in f64 for the upload, whose
/// rounding then changes nothing.
fn initial_state(p: &LaneProgram, lay: &Layout, lanes: &Lanes, precision: Precision) -> Vec<f64> {
    match precision {
        Precision::F32 => initial_state_in::<f32>(p, lay, lanes),
        Precision::F64 => initial_state_in::<f64>(p, lay, lanes),
    }
}

fn initial_state_in<R: Real>(p: &LaneProgram, lay: &Layout, lanes: &Lanes) -> Vec<f64> {
    let n = lanes.len();
    let nd = lay.n_dof;
    let mut s = vec![0.0; lay.n_lane_state * n];
    for l in 0..n {
        let inp = &lanes.inputs[l];
        let start = LaneStart::<R>::of(p, inp, &lanes.initial_psi[l * nd..(l + 1) * nd]);
        let mut set = |slot: usize, v: f64| s[slot * n + l] = v;
        for (i, v) in start.x.iter().enumerate() {
            set(i, v.to_f64());
        }
        set(lay.slot_base, start.base.to_f64());
        for (j, v) in start.controller.to_array().into_iter().enumerate() {
            set(lay.slot_ctl + j, v.to_f64());
        }
        for j in 0..lay.n_ripple {
            set(lay.slot_ripple_cos + j, start.ripple_cos[j].to_f64());
            set(lay.slot_ripple_sin + j, start.ripple_sin[j].to_f64());
        }
        set(lay.slot_ripple_ref_inv, start.ripple_ref_inv.to_f64());
        set(lay.slot_feather_rate, inp.feather_rate_radps);
        set(lay.slot_dip_voltage, inp.dip_voltage);
        set(lay.slot_connect_speed, inp.connect_speed_radps);
    }
    s
}

#[cfg(test)]
mod precision_tests;
