//! Lanes and where they run: each case's excitation, fault windows and initial state as a lane,
//! the backend a run starts on, and the solving of a batch's lanes on the CPU or a GPU.

use super::inject::{kill_after_steps, kill_at_steps};
use super::options::{Backend, RunOptions};
use super::prepare::{Prepared, VariantModel};
use crate::error::{Error, Result};
use crate::excitation::controller::operating_point_of;
use crate::excitation::{decoupled, ripple, wind};
use crate::model::{self, modal};
use crate::program::LaneInput;
use crate::reduce::LaneResult;
use crate::scenario::{self, Case, WindModel};
use crate::solve::gpu::{self, AdapterRecord, Gpu};
use crate::solve::{self, ChunkPartial, Lanes, Precision, Sink};
use indicatif::ProgressBar;
use rayon::prelude::*;
use std::borrow::Borrow;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// A lane of a batch, or why a case could not become one.
pub struct LaneSetup {
    pub input: LaneInput,
    pub psi: Vec<f64>,
    /// `wind_samples` x `LaneProgram::excitation_channels()` values: wind, rotor torque,
    /// generator torque, and any hub loads.
    pub excitation: Vec<f64>,
}

/// Excitation and initial state of one case: the operating point of its mean wind speed, the
/// static deflection under that load, its wind series and its design's ripple.
pub fn lane_setup(
    prep: &Prepared,
    v: &VariantModel,
    case: &Case,
) -> std::result::Result<LaneSetup, String> {
    let p = &v.model.program;
    let op = operating_point_of(p, v.model.gear_ratio, case.wind_speed_mps)?;
    let thrust = model::steady_thrust(p, op.rotor_speed_radps, case.wind_speed_mps, op.pitch_rad);
    let excitation = excitation_of(prep, v, case)?;
    // A decoupled file's hub loads at its first sample, and a rotor's imbalance, load the
    // shaft from the start.
    let first = &excitation[..p.excitation_channels()];
    let mut psi = modal::static_deflection_under(
        p,
        op.aero_torque_nm,
        op.generator_torque_nm,
        thrust,
        first,
        op.rotor_speed_radps,
    );
    let mut input = LaneInput::no_events();
    input.rotor_speed_radps = op.rotor_speed_radps;
    input.pitch_rad = op.pitch_rad;
    input.generator_torque_nm = op.generator_torque_nm;
    input.pitch_integral = op.pitch_integral;
    if &*case.fault != "none" {
        let fault = &v.study.faults[&*case.fault];
        apply_fault(prep, v, case, fault, &mut input, &mut psi);
    }
    if p.header.generator_demand == crate::program::GeneratorDemand::SpeedTracking
        && p.controller.track_ki > 0.0
    {
        // The PID starts at the operating point's torque with no error: its integrator holds it.
        input.pitch_integral = input.generator_torque_nm / p.controller.track_ki;
    }
    if p.electrical.model == crate::program::GeneratorKind::Dfig {
        input.electrical_state = model::dfig_steady_state(
            &p.electrical,
            p.header.pole_pairs,
            input.generator_torque_nm,
        );
    }
    ripple::fill_lane(
        &v.study.designs[&*case.design],
        &v.model.ripple.study,
        &mut input,
    );
    Ok(LaneSetup {
        input,
        psi,
        excitation,
    })
}

/// A case's excitation series: its file's channels, or its synthesised wind.
fn excitation_of(
    prep: &Prepared,
    v: &VariantModel,
    case: &Case,
) -> std::result::Result<Vec<f64>, String> {
    Ok(match &v.study.wind.model {
        model @ WindModel::File { .. } => {
            let ch = decoupled::FileChannels::of(model).expect("a file wind model");
            let file = &prep.series_files[case.seed as usize - 1];
            decoupled::excitation_from_file(
                file,
                &ch,
                case.wind_speed_mps,
                1.0 / v.study.wind.sample_rate_hz,
                prep.wind_samples,
                v.model.program.excitation_channels(),
            )
            .map_err(|e| e.to_string())?
        }
        _ => {
            let wind = wind::wind_series(
                &v.study,
                case.wind_speed_mps,
                case.turbulence_intensity,
                case.wind_stream,
                prep.wind_samples,
            );
            let per = v.model.program.excitation_channels();
            let mut excitation = vec![0.0; prep.wind_samples * per];
            for (e, w) in excitation.chunks_mut(per).zip(&wind) {
                e[0] = *w;
            }
            excitation
        }
    })
}

/// A fault's event windows in steps, and for a start-up its initial conditions: the rotor idling
/// slowly with the generator disengaged and nothing loaded.
fn apply_fault(
    prep: &Prepared,
    v: &VariantModel,
    case: &Case,
    fault: &scenario::Fault,
    input: &mut LaneInput,
    psi: &mut [f64],
) {
    use rand::{Rng, SeedableRng};
    let dt = v.study.study.time_step_s;
    let step = |t: f64| (t / dt).round().clamp(0.0, u32::MAX as f64 - 1.0) as u32;
    match fault {
        scenario::Fault::VoltageDip {
            start_s,
            duration_s,
            duration_jitter_s,
            remaining_voltage,
        } => {
            // Drawn per wind realisation, not per case, so that designs and variants compare
            // under the same dip (common random numbers, as for the wind).
            let label = format!(
                "fault/{}/ws{}/s{}",
                case.fault, case.wind_speed_mps, case.seed
            );
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(scenario::stream_seed(
                prep.study.base.study.seed,
                &label,
            ));
            let jitter = duration_jitter_s * (2.0 * rng.random::<f64>() - 1.0);
            input.dip_start_step = step(*start_s);
            input.dip_end_step = step(start_s + duration_s + jitter);
            input.dip_voltage = *remaining_voltage;
        }
        scenario::Fault::Disconnection { at_s } => input.disconnect_step = step(*at_s),
        scenario::Fault::EmergencyStop {
            disconnect_s,
            brake_start_s,
            brake_full_s,
            pitch_rate_degps,
        } => {
            input.disconnect_step = step(*disconnect_s);
            input.estop_step = step(*brake_start_s);
            input.brake_ramp_steps = step(brake_full_s - brake_start_s).max(1);
            input.feather_rate_radps = pitch_rate_degps.to_radians();
        }
        scenario::Fault::StartUp {
            connect_s,
            connect_speed_rpm,
            connect_ramp_s,
            initial_rotor_speed_rpm,
        } => {
            match (connect_s, connect_speed_rpm) {
                (_, Some(rpm)) => {
                    input.connect_step = crate::program::CONNECT_ON_SPEED;
                    input.connect_speed_radps = rpm * std::f64::consts::PI / 30.0;
                }
                (t, None) => input.connect_step = step(t.unwrap_or(0.0)),
            }
            input.connect_ramp_steps = step(*connect_ramp_s);
            input.rotor_speed_radps = initial_rotor_speed_rpm * std::f64::consts::PI / 30.0;
            input.generator_torque_nm = 0.0;
            input.pitch_rad = v.model.program.controller.pitch_min_rad;
            input.pitch_integral = 0.0;
            // Nothing loaded but the rotor's weight on its bearings, where the model has it.
            let p = &v.model.program;
            if p.body_forces.is_empty() {
                psi.iter_mut().for_each(|x| *x = 0.0);
            } else {
                psi.copy_from_slice(&modal::static_deflection(p, 0.0, 0.0));
            }
        }
    }
}

/// Progress of a run, shared by the worker threads: lane-steps and cases done, shown on a bar on
/// a terminal, and off one (a pipe, a batch system's log) as a line every `line_every`.
pub struct Progress {
    lane_steps: AtomicU64,
    cases_done: AtomicU64,
    total_cases: u64,
    total_lane_steps: u64,
    time_step_s: f64,
    started: Instant,
    pub(super) bar: ProgressBar,
    /// Off a terminal: the least time between two progress lines (None: no lines).
    line_every: Option<std::time::Duration>,
    /// When the last line was printed, in µs since `started`: the thread that moves it prints.
    last_line_us: AtomicU64,
    /// Test hook (`fault-injection` only): SIGKILL once this many lane steps are solved.
    kill_at_steps: Option<u64>,
    /// Set when a signal cut the batch in flight short: its results are incomplete.
    cut: std::sync::atomic::AtomicBool,
}

impl Progress {
    pub fn new(
        bar: ProgressBar,
        line_every: Option<std::time::Duration>,
        total_cases: u64,
        steps_per_case: u64,
        time_step_s: f64,
    ) -> Self {
        Progress {
            lane_steps: AtomicU64::new(0),
            cases_done: AtomicU64::new(0),
            total_cases,
            total_lane_steps: total_cases * steps_per_case,
            time_step_s,
            started: Instant::now(),
            bar,
            line_every,
            last_line_us: AtomicU64::new(0),
            kill_at_steps: kill_at_steps(),
            cut: std::sync::atomic::AtomicBool::new(false),
        }
    }
    pub fn hidden() -> Self {
        Self::new(ProgressBar::hidden(), None, 0, 0, 0.0)
    }
    pub fn lane_steps(&self) -> u64 {
        self.lane_steps.load(Ordering::Relaxed)
    }

    /// Whether a signal asks the batch in flight to stop; once it has, the batch is marked cut.
    fn stopping(&self) -> bool {
        let stop = super::signals::caught().is_some();
        if stop {
            self.cut.store(true, Ordering::Relaxed);
        }
        stop
    }

    /// Whether the last batch was cut short by a signal (and so must not be written); clears it.
    pub(super) fn take_cut(&self) -> bool {
        self.cut.swap(false, Ordering::Relaxed)
    }
    pub(super) fn advance(&self, steps: u64, case_finished: bool) {
        let done = self.lane_steps.fetch_add(steps, Ordering::Relaxed) + steps;
        let cases = self
            .cases_done
            .fetch_add(u64::from(case_finished), Ordering::Relaxed)
            + u64::from(case_finished);
        kill_after_steps(self.kill_at_steps, done);
        if let Some(every) = self.line_every {
            self.maybe_line(every, done, cases);
        }
        if self.bar.is_hidden() {
            return;
        }
        self.bar.set_position(done);
        let el = self.started.elapsed().as_secs_f64().max(1e-9);
        self.bar.set_message(format!(
            "{cases}/{} cases, {:.2} simulated s per wall s",
            self.total_cases,
            done as f64 * self.time_step_s / el
        ));
    }

    /// The line's interval, where lines are printed at all.
    pub(super) fn line_every(&self) -> Option<std::time::Duration> {
        self.line_every.filter(|e| !e.is_zero())
    }

    /// A line if one is due, whether or not a chunk has finished: a timer calls it, so that a
    /// long chunk, batch or set-up never leaves a log silent for longer than the interval.
    pub(super) fn tick(&self) {
        if let Some(every) = self.line_every() {
            self.maybe_line(
                every,
                self.lane_steps(),
                self.cases_done.load(Ordering::Relaxed),
            );
        }
    }

    /// One line to stderr when `every` has passed since the last: cases, lane-steps done, their
    /// rate and the time left at that rate.
    fn maybe_line(&self, every: std::time::Duration, done: u64, cases: u64) {
        let now_us = self.started.elapsed().as_micros() as u64;
        let last = self.last_line_us.load(Ordering::Relaxed);
        let due = now_us.saturating_sub(last) >= every.as_micros() as u64;
        // Of the threads that find a line due, the one that moves the mark prints it; at 0 s
        // every update prints, so the last one always shows the whole run.
        if !every.is_zero()
            && (!due
                || self
                    .last_line_us
                    .compare_exchange(last, now_us, Ordering::Relaxed, Ordering::Relaxed)
                    .is_err())
        {
            return;
        }
        let el = (now_us as f64 * 1e-6).max(1e-9);
        let rate = done as f64 / el;
        // Nothing solved yet: no rate to tell the time left from.
        let left = if done == 0 {
            f64::NAN
        } else {
            self.total_lane_steps.saturating_sub(done) as f64 / rate
        };
        eprintln!(
            "progress: {cases}/{} cases, {:.1} % of lane-steps, {rate:.3e} lane-steps/s, \
             elapsed {}, eta {}",
            self.total_cases,
            100.0 * done as f64 / self.total_lane_steps.max(1) as f64,
            clock(el),
            clock(left)
        );
    }
}

/// h:mm:ss, as the bar writes its times.
fn clock(seconds: f64) -> String {
    if !seconds.is_finite() {
        return "-".into();
    }
    let s = seconds.round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

struct Collect<'a> {
    results: Vec<Mutex<LaneResult>>,
    progress: &'a Progress,
    steps: u64,
}

impl Sink for Collect<'_> {
    fn stopped(&self) -> bool {
        self.progress.stopping()
    }
    fn absorb(&self, lane: usize, p: &ChunkPartial) {
        self.results[lane]
            .lock()
            .expect("no panics while merging")
            .absorb(p);
        self.progress
            .advance(p.steps as u64, p.first_step + p.steps as u64 == self.steps);
    }
}

/// Where a batch's lanes run.
#[derive(Clone, Copy)]
pub enum Engine<'a> {
    Cpu,
    Gpu(&'a Gpu),
}

impl Engine<'_> {
    pub fn name(&self) -> &'static str {
        match self {
            Engine::Cpu => "cpu",
            Engine::Gpu(_) => "gpu",
        }
    }
}

/// The lanes' inputs, initial angles and excitation, each in one buffer as the backends take
/// them. Copied slice by slice: the excitation is every lane's wind series, megabytes for a
/// batch, and cloned and copied element by element (as the lanes bench did) it took 2 % of a
/// DT1 batch's time on one thread, on the thread that waits for the batch. Given the setups
/// themselves, each lane's series is freed once copied, so that a batch's excitation is held
/// once, not twice: it grows with the record (a 600 s lane's is 288 kB).
pub fn gather_lanes<S: Borrow<LaneSetup>>(
    setups: impl IntoIterator<Item = S>,
) -> (Vec<LaneInput>, Vec<f64>, Vec<f64>) {
    let mut setups = setups.into_iter().peekable();
    let (mut inputs, mut psi, mut excitation) = (Vec::new(), Vec::new(), Vec::new());
    let n = setups.size_hint().0;
    if let Some(first) = setups.peek() {
        // Every lane's series has the first one's length: reserved at once, the buffer is not
        // reallocated (which would hold it twice) while it fills.
        let first = first.borrow();
        inputs.reserve_exact(n);
        psi.reserve_exact(n * first.psi.len());
        excitation.reserve_exact(n * first.excitation.len());
    }
    for s in setups {
        let s = s.borrow();
        inputs.push(s.input);
        psi.extend_from_slice(&s.psi);
        excitation.extend_from_slice(&s.excitation);
    }
    (inputs, psi, excitation)
}

/// Solves lanes of one variant on the CPU and returns their merged results.
pub fn solve_lanes(
    prep: &Prepared,
    v: &VariantModel,
    setups: &[LaneSetup],
    series: &[bool],
    precision: Precision,
    progress: &Progress,
) -> Vec<LaneResult> {
    solve_lanes_on(prep, v, setups, series, precision, progress, Engine::Cpu)
        .expect("the CPU backend reports no device errors")
}

/// Solves lanes of one variant on either backend; an error is the device's, and the lanes'
/// results are then incomplete.
pub fn solve_lanes_on(
    prep: &Prepared,
    v: &VariantModel,
    setups: &[LaneSetup],
    series: &[bool],
    precision: Precision,
    progress: &Progress,
    engine: Engine,
) -> std::result::Result<Vec<LaneResult>, String> {
    solve_gathered(
        prep,
        v,
        gather_lanes(setups),
        series,
        precision,
        progress,
        engine,
    )
}

/// `solve_lanes_on` of lanes already gathered into the backends' buffers.
fn solve_gathered(
    prep: &Prepared,
    v: &VariantModel,
    (inputs, psi, excitation): (Vec<LaneInput>, Vec<f64>, Vec<f64>),
    series: &[bool],
    precision: Precision,
    progress: &Progress,
    engine: Engine,
) -> std::result::Result<Vec<LaneResult>, String> {
    let n_dof = v.model.program.dofs.len();
    debug_assert_eq!(psi.len(), n_dof * inputs.len());
    let lanes = Lanes {
        inputs: &inputs,
        initial_psi: &psi,
        excitation: &excitation,
        wind_samples: prep.wind_samples,
        excitation_channels: v.model.program.excitation_channels(),
        series,
    };
    let sink = Collect {
        results: (0..inputs.len())
            .map(|_| {
                Mutex::new(LaneResult::with_rainflow(
                    v.rainflow.iter().map(|&(_, m)| m),
                ))
            })
            .collect(),
        progress,
        steps: prep.plan.steps,
    };
    let plan = prep.plan_for(v);
    match engine {
        Engine::Cpu => solve::cpu::run_batch(&v.model.program, &lanes, &plan, precision, &sink),
        Engine::Gpu(gpu) => gpu.run_batch(&v.model.program, &lanes, &plan, precision, &sink)?,
    }
    Ok(sink
        .results
        .into_iter()
        .map(|m| m.into_inner().expect("no panics while merging"))
        .collect())
}

/// The backend a run starts on, its precision, and what to tell the user about the choice.
pub(super) fn backend_choice(opts: &RunOptions) -> Result<(Option<Gpu>, Precision, Vec<String>)> {
    let cpu = |notices| Ok((None, opts.precision.unwrap_or(Precision::F64), notices));
    match opts.backend {
        Backend::Cpu => cpu(vec![]),
        Backend::Gpu => {
            let g = gpu::open(opts.adapter.as_deref()).map_err(|e| {
                Error::Backend(format!("--backend gpu: {e}; or run with --backend cpu"))
            })?;
            let precision = opts.precision.unwrap_or(g.record.default_precision());
            if precision == Precision::F64 && !g.has_f64() {
                return Err(Error::Backend(format!("--backend gpu --precision f64: {} has no SHADER_F64; use --precision f32, or --backend cpu for f64", g.record.describe())));
            }
            let n = format!(
                "running on the GPU {} in {}",
                g.record.describe(),
                precision.name()
            );
            Ok((Some(g), precision, vec![n]))
        }
        Backend::Auto => match gpu::open(opts.adapter.as_deref()) {
            Err(e) => cpu(vec![format!("backend auto: {e}; running on the CPU")]),
            Ok(g) => {
                let precision = opts.precision.unwrap_or(g.record.default_precision());
                if precision == Precision::F64 && !g.has_f64() {
                    return cpu(vec![format!("backend auto: {} has no SHADER_F64 for --precision f64; running on the CPU", g.record.describe())]);
                }
                let n = format!(
                    "backend auto: running on the GPU {} in {}",
                    g.record.describe(),
                    precision.name()
                );
                Ok((Some(g), precision, vec![n]))
            }
        },
    }
}

/// What became of one case of a batch.
pub(super) enum Outcome {
    Solved(Box<LaneResult>),
    Failed(String),
}

/// Solves one batch: its cases grouped by variant (one program each), the groups solved side by
/// side so that small groups still fill every thread, a panic in one group failing only its cases.
pub(super) fn solve_batch(
    excitation_s: &mut f64,
    prep: &Prepared,
    batch: &[Case],
    pool: &rayon::ThreadPool,
    precision: Precision,
    progress: &Progress,
    engine: Engine,
) -> std::result::Result<Vec<Outcome>, String> {
    let mut outcomes: Vec<Option<Outcome>> = (0..batch.len()).map(|_| None).collect();
    let mut groups: Vec<(&VariantModel, Vec<usize>, Vec<LaneSetup>)> = Vec::new();
    let t0 = Instant::now();
    for v in prep.run_models() {
        let mut idx = Vec::new();
        let mut setups = Vec::new();
        let members: Vec<(usize, &Case)> = batch
            .iter()
            .enumerate()
            .filter(|(_, c)| prep.runs_on(v, c))
            .collect();
        // Each case's excitation depends only on the case, so the cases are set up in parallel.
        let prepared: Vec<std::result::Result<LaneSetup, String>> = pool.install(|| {
            members
                .par_iter()
                .map(|(_, case)| {
                    // A turbulent case's wind takes a while to synthesise: none is begun once
                    // a signal asks the batch to stop.
                    if progress.stopping() {
                        return Err("interrupted".to_string());
                    }
                    lane_setup(prep, v, case)
                })
                .collect()
        });
        for ((i, _), setup) in members.into_iter().zip(prepared) {
            match setup {
                Ok(s) => {
                    idx.push(i);
                    setups.push(s);
                }
                Err(why) => {
                    progress.advance(prep.plan.steps, true);
                    outcomes[i] = Some(Outcome::Failed(why));
                }
            }
        }
        if !setups.is_empty() {
            groups.push((v, idx, setups));
        }
    }
    *excitation_s += t0.elapsed().as_secs_f64();
    // Each group's setups are moved into its buffers, and so freed as they are gathered.
    let solve_group = |(v, idx, setups): (&VariantModel, Vec<usize>, Vec<LaneSetup>)| {
        let flags: Vec<bool> = idx.iter().map(|&i| prep.is_series(&batch[i])).collect();
        let solved = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let lanes = gather_lanes(setups);
            solve_gathered(prep, v, lanes, &flags, precision, progress, engine)
        }))
        .map_err(|e| {
            let why = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            format!("backend error: {why}")
        });
        (idx, solved)
    };
    let solved: Vec<(Vec<usize>, std::result::Result<Vec<LaneResult>, String>)> = match engine {
        // Variant groups side by side so that small groups still fill every thread.
        Engine::Cpu => pool.install(|| {
            groups
                .into_par_iter()
                .map(|g| {
                    let (idx, r) = solve_group(g);
                    (
                        idx,
                        r.map(|r| r.expect("the CPU backend reports no device errors")),
                    )
                })
                .collect()
        }),
        // One device: groups one after another, each as wide as it is.
        Engine::Gpu(_) => {
            let mut solved = Vec::new();
            for g in groups {
                // A panic inside the device's host code counts as the device failing: the
                // batch is not written, and `auto` reruns it on the CPU.
                match pool.install(|| solve_group(g)) {
                    (idx, Ok(Ok(r))) => solved.push((idx, Ok(r))),
                    (_, Ok(Err(why)) | Err(why)) => return Err(why),
                }
            }
            solved
        }
    };
    for (idx, result) in solved {
        match result {
            Ok(results) => {
                for (&i, r) in idx.iter().zip(results) {
                    outcomes[i] = Some(Outcome::Solved(Box::new(r)));
                }
            }
            Err(why) => {
                for &i in &idx {
                    outcomes[i] = Some(Outcome::Failed(why.clone()));
                }
            }
        }
    }
    Ok(outcomes
        .into_iter()
        .map(|o| o.expect("every case has an outcome"))
        .collect())
}

/// Lanes per GPU batch: as many as the device holds for every variant, but no more than the study
/// has cases.
pub(super) fn gpu_batch_lanes(g: &Gpu, prep: &Prepared, precision: Precision) -> usize {
    let fits = prep
        .variants
        .iter()
        .map(|v| g.max_batch_lanes(&v.model.program, &prep.plan, prep.wind_samples, precision))
        .min()
        .unwrap_or(1);
    let asked = match prep.study.base.run.gpu_batch_lanes {
        0 => usize::MAX,
        n => n as usize,
    };
    fits.min(asked).min(prep.cases.len()).max(1)
}

pub(super) fn engine_name_of(adapter: &Option<AdapterRecord>) -> &'static str {
    if adapter.is_some() {
        "gpu"
    } else {
        "cpu"
    }
}

/// Solves the given cases of one variant without writing anything: the library entry point for
/// tools and tests that want results in memory.
pub fn solve_cases(
    prep: &Prepared,
    variant: &str,
    cases: &[Case],
    series: bool,
    precision: Precision,
) -> Result<Vec<LaneResult>> {
    solve_cases_on(prep, variant, cases, series, precision, Engine::Cpu)
}

/// `solve_cases` on a chosen backend.
pub fn solve_cases_on(
    prep: &Prepared,
    variant: &str,
    cases: &[Case],
    series: bool,
    precision: Precision,
    engine: Engine,
) -> Result<Vec<LaneResult>> {
    if !prep.variants.iter().any(|v| v.name == variant) {
        return Err(Error::Usage(format!("no variant `{variant}` in the study")));
    }
    if let Some(c) = cases.iter().find(|c| *c.variant != *variant) {
        return Err(Error::Usage(format!(
            "case {} is of variant `{}`, not `{variant}`",
            c.id, c.variant
        )));
    }
    let progress = Progress::hidden();
    let mut results: Vec<Option<LaneResult>> = (0..cases.len()).map(|_| None).collect();
    // With `[uncertain]` each seed's cases run on that seed's model.
    for v in prep.run_models().iter().filter(|v| v.name == variant) {
        let members: Vec<usize> = (0..cases.len())
            .filter(|&i| prep.runs_on(v, &cases[i]))
            .collect();
        if members.is_empty() {
            continue;
        }
        let setups = members
            .iter()
            .map(|&i| {
                let c = &cases[i];
                lane_setup(prep, v, c).map_err(|why| Error::Usage(format!("case {}: {why}", c.id)))
            })
            .collect::<Result<Vec<_>>>()?;
        let flags = vec![series; setups.len()];
        let solved = solve_lanes_on(prep, v, &setups, &flags, precision, &progress, engine)
            .map_err(Error::Backend)?;
        for (i, r) in members.into_iter().zip(solved) {
            results[i] = Some(r);
        }
    }
    results
        .into_iter()
        .zip(cases)
        .map(|(r, c)| {
            r.ok_or_else(|| {
                Error::Usage(format!(
                    "case {} has no model: its seed is not of the run",
                    c.id
                ))
            })
        })
        .collect()
}
