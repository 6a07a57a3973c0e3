//! The one place that drives a study: load and validate, assemble each variant, expand and
//! filter the cases, then batch by batch excite, solve, reduce and write.

use crate::error::{Error, InputError, Result};
use crate::excitation::aero::AeroSurface;
use crate::excitation::controller::operating_point;
use crate::excitation::{decoupled, ripple, wind};
use crate::fatigue::assess::{self, DamageRow};
use crate::fatigue::lifetime::{
    CaseWeight, Lifetime, LifetimeSettings, LifetimeTables, PRECISION_MARGIN,
};
use crate::model::{self, modal, Assembled};
use crate::output::journal::{self, BatchRecord, Journal};
use crate::output::manifest::{self, CaseCounts, Manifest};
use crate::output::table::Kind;
use crate::output::tables;
use crate::output::{utc_now, Column, Labels, TableWriter};
use crate::program::{LaneInput, EXCITATION_CHANNELS};
use crate::reduce::LaneResult;
use crate::scenario::{self, Aero, Case, CaseFilter, LoadedStudy, Study, WindModel};
use crate::solve::gpu::{self, AdapterRecord, Gpu};
use crate::solve::{self, ChunkPartial, Lanes, Plan, Precision, Sink};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use rounds::Rounds;
use shadow::{mark_precision, shadow_cases};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

mod rounds;
mod shadow;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    Cpu,
    Gpu,
    Auto,
}

/// One variant's complete study and its assembled model.
pub struct VariantModel {
    pub name: String,
    pub study: Study,
    pub model: Assembled,
    /// Largest stable RK4 step and highest natural frequency of the linearised model.
    pub max_step_s: f64,
    pub max_frequency_hz: f64,
    /// The shaft channels rainflow-counted per case, with their Wöhler exponents.
    pub rainflow: Vec<(usize, f64)>,
}

/// A study ready to run: validated, assembled, its cases selected.
pub struct Prepared {
    pub study: LoadedStudy,
    /// The series files of a decoupled (`file`) wind model; seed s drives case s from the s-th.
    pub series_files: Vec<std::path::PathBuf>,
    pub variants: Vec<VariantModel>,
    pub cases: Vec<Case>,
    pub series: CaseFilter,
    pub plan: Plan,
    pub wind_samples: usize,
}

fn aero_surface(loaded: &LoadedStudy, s: &Study) -> Result<AeroSurface> {
    match &s.turbine.aero {
        Aero::CqTable { file } => {
            let text = loaded.read_data(file, "turbine.aero.file")?;
            AeroSurface::parse_rosco(&text, file)
        }
        Aero::Heier { tsr_scale } => Ok(AeroSurface::heier(*tsr_scale)),
    }
}

fn steps_of(span: f64, dt: f64) -> u64 {
    (span / dt).round() as u64
}

/// Everything that can be refused is refused here, before any output exists.
pub fn prepare(
    scenario: Option<&str>,
    overrides: &[(String, String)],
    cases: Option<&str>,
    series: Option<&str>,
) -> Result<Prepared> {
    let study = scenario::load(scenario, overrides)?;
    prepare_loaded(study, cases, series)
}

pub fn prepare_loaded(
    study: LoadedStudy,
    cases: Option<&str>,
    series: Option<&str>,
) -> Result<Prepared> {
    let mut variants = Vec::new();
    for (name, s) in &study.variants {
        let aero = aero_surface(&study, s)?;
        let model = model::assemble(s, &aero).map_err(|e| match e {
            Error::Model(m) => Error::Model(format!("{m} (variant `{name}`)")),
            other => other,
        })?;
        let (max_step_s, max_frequency_hz) = modal::max_stable_step(&model.program);
        let dt = s.study.time_step_s;
        if dt > max_step_s {
            return Err(study
                .error_at("study.time_step_s", format!("{dt} s is above the RK4 stability limit of variant `{name}`, whose highest natural frequency is {max_frequency_hz:.1} Hz"))
                .help(format!("the largest stable step is {max_step_s:.4e} s; choose one that also divides the wind sample period"))
                .into());
        }
        let mut rainflow = vec![];
        for (i, sh) in s.fatigue.shafts.iter().enumerate() {
            match model.channel_index(&sh.channel) {
                Some(c) => rainflow.push((c, sh.wohler_exponent)),
                None => {
                    let names: Vec<&str> = model.channels.iter().map(|c| c.name.as_str()).collect();
                    let mut e = study.error_at(
                        &format!("fatigue.shafts[{i}].channel"),
                        format!("variant `{name}` has no channel `{}`", sh.channel),
                    );
                    e = match crate::error::nearest(&sh.channel, names.iter().copied()) {
                        Some(n) => e.help(format!("did you mean `{n}`?")),
                        None => e.help(format!("channels: {}", names.join(", "))),
                    };
                    return Err(e.into());
                }
            }
        }
        let gear_names: Vec<&str> = model
            .gearings
            .iter()
            .flat_map(|g| g.gears.iter().map(|x| x.name.as_str()))
            .collect();
        if let Some(unknown) = s
            .fatigue
            .gears
            .keys()
            .find(|k| !gear_names.contains(&k.as_str()))
        {
            let mut e = study.error_at(
                &format!("fatigue.gears.{unknown}"),
                format!("variant `{name}` has no rated gear `{unknown}`"),
            );
            e = match crate::error::nearest(unknown, gear_names.iter().copied()) {
                Some(n) => e.help(format!(
                    "did you mean `{n}`? (gears of stages with a face_width_m are rated)"
                )),
                None => e.help(format!("rated gears: {}", gear_names.join(", "))),
            };
            return Err(e.into());
        }
        variants.push(VariantModel {
            name: name.clone(),
            study: s.clone(),
            model,
            max_step_s,
            max_frequency_hz,
            rainflow,
        });
    }
    if !(study.base.series.spectrum_segment_s.is_finite()
        && study.base.series.spectrum_segment_s > 0.0)
    {
        return Err(study
            .error_at(
                "series.spectrum_segment_s",
                format!(
                    "{} s is not a usable segment length",
                    study.base.series.spectrum_segment_s
                ),
            )
            .help("a positive number of seconds; the spectrum's bin width is its inverse")
            .into());
    }
    for (key, name) in study
        .base
        .series
        .channels
        .iter()
        .map(|n| ("series.channels", n))
        .chain(
            study
                .base
                .series
                .spectra
                .iter()
                .map(|n| ("series.spectra", n)),
        )
    {
        if let Some(v) = variants
            .iter()
            .find(|v| v.model.channel_index(name).is_none())
        {
            let names: Vec<&str> = v.model.channels.iter().map(|c| c.name.as_str()).collect();
            let mut e =
                study.error_at(key, format!("variant `{}` has no channel `{name}`", v.name));
            e = match crate::error::nearest(name, names.iter().copied()) {
                Some(n) => e.help(format!("did you mean `{n}`?")),
                None => e.help(format!("channels: {}", names.join(", "))),
            };
            return Err(e.into());
        }
    }
    let all = scenario::expand_cases(&study);
    let filter = match cases {
        Some(f) => CaseFilter::parse(f, "--cases")?,
        None => CaseFilter::all(),
    };
    filter.check_against(&all, "--cases")?;
    let mut selected: Vec<Case> = all.into_iter().filter(|c| filter.matches(c)).collect();
    // The filter reuses the matrix's allocation; a study holds its cases to the end.
    selected.shrink_to_fit();
    if selected.is_empty() {
        return Err(InputError::new("--cases", "the filter selects no case")
            .help("use `drivelanes check SCENARIO` to list the case ids")
            .into());
    }
    let series = match series {
        Some(f) => CaseFilter::parse(f, "--series")?,
        None => CaseFilter::none(),
    };
    series.check_against(&selected, "--series")?;
    let b = &study.base;
    let dt = b.study.time_step_s;
    let steps = steps_of(b.study.duration_s, dt);
    let series_every = if b.series.sample_rate_hz > 0.0 {
        steps_of(1.0 / b.series.sample_rate_hz, dt).max(1) as u32
    } else {
        1
    };
    let chunk_steps = b.run.chunk_steps.div_ceil(series_every) * series_every;
    let sps = steps_of(1.0 / b.wind.sample_rate_hz, dt) as u32;
    let plan = Plan {
        steps,
        chunk_steps,
        stats_from_step: steps_of(b.study.transient_s, dt),
        series_every,
        series_from_step: steps_of(b.series.start_s.unwrap_or(b.study.transient_s), dt),
        series_to_step: steps_of(b.series.end_s.unwrap_or(b.study.duration_s), dt),
        steps_per_wind_sample: sps,
        rainflow_channels: vec![],
        rainflow_every: b
            .fatigue
            .rainflow_sample_rate_hz
            .map_or(1, |rate| steps_of(1.0 / rate, dt).max(1)) as u32,
    };
    let wind_samples = (steps / sps as u64) as usize + 2;
    let series_files = decoupled_files(&study, wind_samples)?;
    if let WindModel::File {
        drive,
        generator_torque_channel,
        generator_speed_channel,
        speed_tracking,
        ..
    } = &study.base.wind.model
    {
        for v in variants.iter_mut() {
            if *drive == scenario::FileDrive::Torque {
                v.model.program.header.aero_model = crate::program::AERO_INPUT;
            }
            let h = &mut v.model.program.header;
            h.generator_from_input = u32::from(generator_torque_channel.is_some());
            if generator_speed_channel.is_some() {
                h.generator_from_input = 2;
                let c = &mut v.model.program.controller;
                c.track_kp = speed_tracking.kp_nms_per_rad;
                c.track_ki = speed_tracking.ki_nm_per_rad;
                c.track_kd = speed_tracking.kd_nms2_per_rad;
                c.track_filter_alpha =
                    (-c.sample_period_s * std::f64::consts::TAU * speed_tracking.filter_corner_hz)
                        .exp();
            }
        }
    }
    Ok(Prepared {
        series_files,
        study,
        variants,
        cases: selected,
        series,
        plan,
        wind_samples,
    })
}

/// The decoupled model's files, each read once here so that a missing channel, a unit drivelanes
/// cannot convert or a file too short is refused before anything runs.
fn decoupled_files(study: &LoadedStudy, wind_samples: usize) -> Result<Vec<std::path::PathBuf>> {
    let WindModel::File {
        path,
        drive,
        generator_torque_channel,
        generator_speed_channel,
        ..
    } = &study.base.wind.model
    else {
        return Ok(vec![]);
    };
    if generator_speed_channel.is_some() {
        if generator_torque_channel.is_some() {
            return Err(study
                .error_at(
                    "wind.model.generator_speed_channel",
                    "the generator cannot follow both a torque and a speed from the file",
                )
                .help("give generator_torque_channel or generator_speed_channel")
                .into());
        }
        if *drive != scenario::FileDrive::Torque {
            return Err(study
                .error_at(
                    "wind.model.generator_speed_channel",
                    "speed tracking replaces the baseline controller, whose pitch loop a wind-driven rotor needs",
                )
                .help("use it with drive = \"torque\" (the file's rotor torque drives the rotor)")
                .into());
        }
    }
    let full = match &study.origin {
        scenario::Origin::File(p) => p.parent().unwrap_or(std::path::Path::new(".")).join(path),
        scenario::Origin::Embedded(_) => std::path::PathBuf::from(path),
    };
    let files = decoupled::series_files(&full).map_err(|e| match e {
        Error::Input(mut ie) => {
            ie.key = Some("wind.model.path".into());
            Error::Input(ie)
        }
        other => other,
    })?;
    let seeds = study.base.matrix.seed_axis();
    if let Some(bad) = seeds.iter().find(|&&s| s == 0 || s as usize > files.len()) {
        return Err(study
            .error_at(
                "matrix.seeds",
                format!(
                    "seed {bad} has no file: the decoupled model numbers its {} file(s) 1 to {}",
                    files.len(),
                    files.len()
                ),
            )
            .help("seeds select files in name order")
            .into());
    }
    let dt = 1.0 / study.base.wind.sample_rate_hz;
    let ch = decoupled::FileChannels::of(&study.base.wind.model).expect("a file wind model");
    for s in &seeds {
        decoupled::excitation_from_file(&files[*s as usize - 1], &ch, 0.0, dt, wind_samples)?;
    }
    Ok(files)
}

/// A lane of a batch, or why a case could not become one.
pub struct LaneSetup {
    pub input: LaneInput,
    pub psi: Vec<f64>,
    /// `wind_samples` x EXCITATION_CHANNELS values: wind, rotor torque, generator torque.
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
    let op = operating_point(&p.header, &p.cq_table, &p.controller, v.model.gear_ratio, case.wind_speed_mps)
        .ok_or_else(|| format!("no steady operating point at {} m/s (below what the rotor can turn at, or beyond what pitch can shed)", case.wind_speed_mps))?;
    let mut psi = modal::static_deflection(p, op.aero_torque_nm, op.generator_torque_nm);
    let mut input = LaneInput::no_events();
    input.rotor_speed_radps = op.rotor_speed_radps;
    input.pitch_rad = op.pitch_rad;
    input.generator_torque_nm = op.generator_torque_nm;
    input.pitch_integral = op.pitch_integral;
    if &*case.fault != "none" {
        let fault = &v.study.faults[&*case.fault];
        apply_fault(prep, v, case, fault, &mut input, &mut psi);
    }
    if p.header.generator_from_input == 2 && p.controller.track_ki > 0.0 {
        // The PID starts at the operating point's torque with no error: its integrator holds it.
        input.pitch_integral = input.generator_torque_nm / p.controller.track_ki;
    }
    if p.electrical.model == crate::program::GEN_DFIG {
        input.electrical_state = model::dfig_steady_state(
            &p.electrical,
            p.header.pole_pairs,
            input.generator_torque_nm,
        );
    }
    let orders = ripple::study_orders(&v.study.designs);
    ripple::fill_lane(&v.study.designs[&*case.design], &orders, &mut input);
    let excitation = match &v.study.wind.model {
        model @ WindModel::File { .. } => {
            let ch = decoupled::FileChannels::of(model).expect("a file wind model");
            let file = &prep.series_files[case.seed as usize - 1];
            decoupled::excitation_from_file(
                file,
                &ch,
                case.wind_speed_mps,
                1.0 / v.study.wind.sample_rate_hz,
                prep.wind_samples,
            )
            .map_err(|e| e.to_string())?
        }
        _ => {
            let wind = wind::wind_series(
                &v.study,
                case.wind_speed_mps,
                case.wind_stream,
                prep.wind_samples,
            );
            let mut excitation = vec![0.0; prep.wind_samples * EXCITATION_CHANNELS];
            for (e, w) in excitation.chunks_mut(EXCITATION_CHANNELS).zip(&wind) {
                e[0] = *w;
            }
            excitation
        }
    };
    Ok(LaneSetup {
        input,
        psi,
        excitation,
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
            connect_ramp_s,
            initial_rotor_speed_rpm,
        } => {
            input.connect_step = step(*connect_s);
            input.connect_ramp_steps = step(*connect_ramp_s);
            input.rotor_speed_radps = initial_rotor_speed_rpm * std::f64::consts::PI / 30.0;
            input.generator_torque_nm = 0.0;
            input.pitch_rad = v.model.program.controller.pitch_min_rad;
            input.pitch_integral = 0.0;
            psi.iter_mut().for_each(|x| *x = 0.0);
        }
    }
}

/// Progress of a run, shared by the worker threads: lane-steps and cases done, shown on a bar.
pub struct Progress {
    lane_steps: AtomicU64,
    cases_done: AtomicU64,
    total_cases: u64,
    time_step_s: f64,
    started: Instant,
    bar: ProgressBar,
    /// Test hook `DRIVELANES_FAULT_KILL=steps:N`: SIGKILL once N lane steps are solved.
    kill_at_steps: Option<u64>,
}

impl Progress {
    pub fn new(bar: ProgressBar, total_cases: u64, time_step_s: f64) -> Self {
        Progress {
            lane_steps: AtomicU64::new(0),
            cases_done: AtomicU64::new(0),
            total_cases,
            time_step_s,
            started: Instant::now(),
            bar,
            kill_at_steps: std::env::var("DRIVELANES_FAULT_KILL")
                .ok()
                .and_then(|v| v.strip_prefix("steps:").and_then(|n| n.parse().ok())),
        }
    }
    pub fn hidden() -> Self {
        Self::new(ProgressBar::hidden(), 0, 0.0)
    }
    pub fn lane_steps(&self) -> u64 {
        self.lane_steps.load(Ordering::Relaxed)
    }
    fn advance(&self, steps: u64, case_finished: bool) {
        let done = self.lane_steps.fetch_add(steps, Ordering::Relaxed) + steps;
        let cases = self
            .cases_done
            .fetch_add(u64::from(case_finished), Ordering::Relaxed)
            + u64::from(case_finished);
        if self.kill_at_steps.is_some_and(|n| done >= n) {
            sigkill_self();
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
}

struct Collect<'a> {
    results: Vec<Mutex<LaneResult>>,
    progress: &'a Progress,
    steps: u64,
}

impl Sink for Collect<'_> {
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
    let n_dof = v.model.program.dofs.len();
    let inputs: Vec<LaneInput> = setups.iter().map(|s| s.input).collect();
    let psi: Vec<f64> = setups.iter().flat_map(|s| s.psi.iter().copied()).collect();
    debug_assert_eq!(psi.len(), n_dof * setups.len());
    let excitation: Vec<f64> = setups
        .iter()
        .flat_map(|s| s.excitation.iter().copied())
        .collect();
    let lanes = Lanes {
        inputs: &inputs,
        initial_psi: &psi,
        excitation: &excitation,
        wind_samples: prep.wind_samples,
        series,
    };
    let sink = Collect {
        results: (0..setups.len())
            .map(|_| Mutex::new(LaneResult::with_rainflow(v.rainflow.len())))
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

pub struct RunOptions {
    pub scenario: Option<String>,
    pub out: Option<PathBuf>,
    pub overwrite: bool,
    pub backend: Backend,
    /// A software or specific adapter, by (part of) its name, e.g. `llvmpipe`.
    pub adapter: Option<String>,
    /// None: f64 on the CPU, f32 on a GPU.
    pub precision: Option<Precision>,
    pub threads: Option<usize>,
    pub cases: Option<String>,
    pub series: Option<String>,
    pub overrides: Vec<(String, String)>,
    pub quiet: bool,
    pub command: Vec<String>,
    pub results_root: PathBuf,
    /// Run the I-th (1-based) of N parts of the case matrix, into `part=I/` of the run folder.
    pub shard: Option<(u32, u32)>,
    /// `out` is a run to resume: its committed batches are kept and the rest computed.
    pub resume: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            scenario: None,
            out: None,
            overwrite: false,
            backend: Backend::Auto,
            adapter: None,
            precision: None,
            threads: None,
            cases: None,
            series: None,
            overrides: vec![],
            quiet: true,
            command: vec![],
            results_root: PathBuf::from("results"),
            shard: None,
            resume: false,
        }
    }
}

/// One line of the closing table.
#[derive(Debug, Clone)]
pub struct SummaryRow {
    pub variant: String,
    pub design: String,
    pub cases: usize,
    pub mean_n: f64,
    pub std_n: f64,
    pub mean_change_pct: f64,
    pub std_change_pct: f64,
}

pub struct RunSummary {
    pub out_dir: PathBuf,
    pub counts: CaseCounts,
    pub wall_s: f64,
    pub lane_steps: u64,
    pub rows: Vec<SummaryRow>,
    pub baseline: String,
    pub notices: Vec<String>,
    pub lifetime: LifetimeTables,
    /// `--resume` found the run complete and did nothing.
    pub already_complete: bool,
}

/// The lifetime weighting of a study: its design life, availability and record length.
pub fn lifetime_settings(prep: &Prepared) -> LifetimeSettings {
    let b = &prep.study.base;
    LifetimeSettings {
        design_life_years: b.fatigue.design_life_years,
        availability: b.fatigue.availability,
        record_s: b.study.duration_s - b.study.transient_s,
    }
}

const OUTPUT_FILES: &[&str] = &[
    "cases.parquet",
    "channel_stats.parquet",
    "ldd.parquet",
    "series.parquet",
    "damage.parquet",
    "lifetime.parquet",
    "lifetime_seeds.parquet",
    "contacts.parquet",
    "spectra.parquet",
    "vibration.parquet",
    "manifest.json",
];

/// The cases of shard `index` (1-based) of `count`: a longest-processing-time partition by each
/// case's cost (its variant's state count; every case has the same steps), cases taken in
/// (cost, id) order and each given to the least loaded part, the lower number on ties. It depends
/// on the study and the count only.
pub fn shard_cases(prep: &Prepared, index: u32, count: u32) -> Vec<Case> {
    let cost = |c: &Case| prep.variant(&c.variant).model.program.n_state() as u64;
    let mut order: Vec<&Case> = prep.cases.iter().collect();
    order.sort_by(|a, b| cost(b).cmp(&cost(a)).then(a.id.cmp(&b.id)));
    let mut load = vec![0u64; count as usize];
    let mut mine = std::collections::BTreeSet::new();
    for c in order {
        let k = (0..load.len())
            .min_by_key(|&k| (load[k], k))
            .expect("at least one part");
        load[k] += cost(c);
        if k + 1 == index as usize {
            mine.insert(c.id.clone());
        }
    }
    // In the study's own case order.
    prep.cases
        .iter()
        .filter(|c| mine.contains(&c.id))
        .cloned()
        .collect()
}

fn output_dir(opts: &RunOptions, study: &str, hash: &str) -> Result<PathBuf> {
    if let Some((i, n)) = opts.shard {
        // Every part of a run writes into the same run folder: its own `part=I` beside the
        // others', which hive-partitioned readers then see as one table.
        let run = match &opts.out {
            Some(dir) => dir.clone(),
            None => opts
                .results_root
                .join(study)
                .join(format!("sharded-{}-of-{n}", &hash[..hash.len().min(12)])),
        };
        let part = run.join(format!("part={i}"));
        if part.exists() && !opts.overwrite && !opts.resume {
            let non_empty = std::fs::read_dir(&part)
                .map_err(|e| Error::output(&part, e))?
                .next()
                .is_some();
            if non_empty {
                return Err(Error::Usage(format!(
                    "part {i} of {} already has results in {}; pass --overwrite to replace them",
                    n,
                    part.display()
                )));
            }
        }
        return Ok(part);
    }
    match &opts.out {
        Some(dir) => {
            if dir.exists() {
                let non_empty = std::fs::read_dir(dir)
                    .map_err(|e| Error::output(dir, e))?
                    .next()
                    .is_some();
                if non_empty && !opts.overwrite && !opts.resume {
                    return Err(Error::Usage(format!("the output folder {} exists and is not empty; pass --overwrite to replace its results, or choose another --out", dir.display())));
                }
            }
            Ok(dir.clone())
        }
        None => {
            let (stamp, _) = utc_now();
            let base = opts.results_root.join(study).join(&stamp);
            let mut dir = base.clone();
            let mut k = 2;
            while dir.exists() {
                dir = PathBuf::from(format!("{}-{k}", base.display()));
                k += 1;
            }
            Ok(dir)
        }
    }
}

/// The backend a run starts on, its precision, and what to tell the user about the choice.
fn backend_choice(opts: &RunOptions) -> Result<(Option<Gpu>, Precision, Vec<String>)> {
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

/// Test hook: `DRIVELANES_FAULT_GPU_LOST_AT_BATCH=N` destroys the device before the N-th GPU
/// batch (1-based), so that tests see a real device loss end the GPU part of a run.
fn injected_gpu_loss(batch: usize) -> bool {
    std::env::var("DRIVELANES_FAULT_GPU_LOST_AT_BATCH")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        == Some(batch)
}

/// Test hook: `DRIVELANES_FAULT_KILL=POINT` kills the process with SIGKILL at that point (no
/// destructor, no flush: what a scheduler's kill or a power cut leaves), so that tests can
/// resume from every kind of interruption. Points: `start` (after the first manifest),
/// `write:N` (batch N's first table written, the rest not), `finalize` (the run's first table
/// merged, the others not); `steps:N` in `Progress` (N lane steps solved, mid-batch).
fn kill_point(point: &str) {
    if std::env::var("DRIVELANES_FAULT_KILL").ok().as_deref() == Some(point) {
        sigkill_self();
    }
}

fn sigkill_self() -> ! {
    let _ = std::process::Command::new("kill")
        .args(["-KILL", &std::process::id().to_string()])
        .status();
    loop {
        std::thread::sleep(std::time::Duration::from_secs(1));
    }
}

/// SHA-256 of the run's case list and series selection: a resumed run must be the same run.
fn selection_sha256(prep: &Prepared) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for c in &prep.cases {
        h.update(c.id.as_bytes());
        h.update(if prep.series.matches(c) {
            b"\t1\n"
        } else {
            b"\t0\n"
        });
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// Peak resident memory of this process (Linux VmHWM), bytes.
fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// What `--resume` found in the run folder.
enum Previous {
    /// Nothing there yet: the run starts from the beginning.
    Nothing,
    /// A run of this study that stopped: its committed batches are kept.
    Stopped,
    /// A run of this study that completed; nothing to do.
    Complete,
}

/// Checks that `out` holds a run of the same study, cases and precision.
fn resumable(
    out: &Path,
    prep: &Prepared,
    selection: &str,
    precision: Precision,
) -> Result<Previous> {
    let m = out.join("manifest.json");
    let journal = out.join(crate::output::journal::JOURNAL_DIR);
    let Ok(text) = std::fs::read_to_string(&m) else {
        if journal.exists() {
            return Err(Error::Usage(format!("--resume: {} has batches but no manifest.json; it was not written by this drivelanes, or was damaged; run again with --overwrite", out.display())));
        }
        return Ok(Previous::Nothing);
    };
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Error::Usage(format!("--resume: {}: {e}", m.display())))?;
    let field = |k: &str| v[k].as_str().unwrap_or("").to_string();
    let short = |h: &str| h[..h.len().min(12)].to_string();
    if field("scenario_sha256") != prep.study.hash {
        return Err(Error::Usage(format!(
            "--resume: {} is a run of study `{}` (scenario sha256 {}), but this command gives `{}` (sha256 {}); resume with the same scenario file and --set options",
            out.display(),
            field("study"),
            short(&field("scenario_sha256")),
            prep.study.base.study.name,
            short(&prep.study.hash)
        )));
    }
    if field("selection_sha256") != selection {
        return Err(Error::Usage(format!(
            "--resume: {} ran another selection of cases or series (selection sha256 {} against {}); resume with the same --cases, --series and --shard",
            out.display(),
            short(&field("selection_sha256")),
            short(selection)
        )));
    }
    if field("precision") != precision.name() {
        return Err(Error::Usage(format!(
            "--resume: {} ran in {}, this command in {}; pass --precision {} (and a backend that has it)",
            out.display(),
            field("precision"),
            precision.name(),
            field("precision")
        )));
    }
    if field("status").starts_with("complete") && !journal.exists() {
        return Ok(Previous::Complete);
    }
    Ok(Previous::Stopped)
}

/// Runs a study end to end and writes its results.
pub fn run(opts: &RunOptions) -> Result<RunSummary> {
    let started = Instant::now();
    let (_, started_utc) = utc_now();
    let prep = prepare(
        opts.scenario.as_deref(),
        &opts.overrides,
        opts.cases.as_deref(),
        opts.series.as_deref(),
    )?;
    let threads = opts.threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Backend(format!("cannot start {threads} worker threads: {e}")))?;
    let mut prep = prep;
    if opts.shard.is_some() && prep.study.base.matrix.target_ci_pct.is_some() {
        return Err(Error::Usage(
            "matrix.target_ci_pct decides after every seed from the whole study's verdict, which a shard does not hold; run it without --shard".into(),
        ));
    }
    if let Some((i, n)) = opts.shard {
        prep.cases = shard_cases(&prep, i, n);
    }
    let selection = selection_sha256(&prep);
    let out = output_dir(opts, &prep.study.base.study.name, &prep.study.hash)?;
    let (mut device, precision, mut notices) = backend_choice(opts)?;
    let previous = if opts.resume {
        resumable(&out, &prep, &selection, precision)?
    } else {
        Previous::Nothing
    };
    if let Previous::Complete = previous {
        return Ok(RunSummary {
            out_dir: out,
            counts: CaseCounts {
                total: prep.cases.len(),
                ..Default::default()
            },
            wall_s: started.elapsed().as_secs_f64(),
            lane_steps: 0,
            rows: vec![],
            baseline: String::new(),
            notices: vec!["the run is already complete; nothing to resume".into()],
            lifetime: LifetimeTables::default(),
            already_complete: true,
        });
    }
    let adapter: Option<AdapterRecord> = device.as_ref().map(|g| g.record.clone());
    if !opts.quiet {
        for n in &notices {
            eprintln!("note: {n}");
        }
    }
    std::fs::create_dir_all(&out).map_err(|e| Error::output(&out, e))?;
    if opts.overwrite && !opts.resume {
        for f in OUTPUT_FILES {
            let _ = std::fs::remove_file(out.join(f));
        }
        let _ = std::fs::remove_dir_all(out.join("series"));
        let _ = std::fs::remove_dir_all(out.join(journal::JOURNAL_DIR));
    }
    // Tables a killed run was writing when it died.
    journal::remove_torn(&out)?;
    let journal = Journal::open(&out)?;
    let meta = vec![
        (
            "drivelanes.version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
        (
            "drivelanes.study".to_string(),
            prep.study.base.study.name.clone(),
        ),
        (
            "drivelanes.scenario_sha256".to_string(),
            prep.study.hash.clone(),
        ),
    ];
    let settings = lifetime_settings(&prep);
    let baseline = prep
        .study
        .base
        .matrix
        .baseline_design
        .clone()
        .unwrap_or_else(|| prep.study.base.matrix.designs[0].clone());
    // What `aggregate` needs to recompute the lifetime tables from damage.parquet alone.
    let mut fatigue_meta = meta.clone();
    fatigue_meta.push((
        "drivelanes.lifetime".into(),
        serde_json::json!({"settings": settings, "baseline": baseline}).to_string(),
    ));
    // What the bearing rows rest on, with the table, for whoever reads it without the README.
    fatigue_meta.push((
        "drivelanes.bearing_rating".into(),
        assess::bearing_rating_basis(&prep.study.base.fatigue.bearings),
    ));
    let any_series = prep.cases.iter().any(|c| prep.series.matches(c));
    let dt = prep.study.base.study.time_step_s;
    let mut m = Manifest {
        tool: "drivelanes".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        study: prep.study.base.study.name.clone(),
        scenario: prep.study.label.clone(),
        scenario_sha256: prep.study.hash.clone(),
        selection_sha256: selection.clone(),
        overrides: prep
            .study
            .overrides
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect(),
        command: opts.command.clone(),
        backend: engine_name_of(&adapter).into(),
        adapter: adapter.clone(),
        notices: notices.clone(),
        shard: opts
            .shard
            .map(|(index, count)| manifest::Shard { index, count }),
        precision: precision.name().into(),
        threads,
        cases: CaseCounts {
            total: prep.cases.len(),
            ..Default::default()
        },
        status: "running".into(),
        started_utc,
        finished_utc: String::new(),
        wall_s: 0.0,
        excitation_wall_s: 0.0,
        lane_steps: 0,
        lane_steps_per_s: 0.0,
        peak_memory_bytes: None,
        time_step_s: dt,
        steps_per_case: prep.plan.steps,
        target_ci: None,
        files: vec![],
    };
    if !matches!(previous, Previous::Stopped) {
        // The first manifest says which study this folder runs, for a later --resume.
        manifest::write(&out, &m)?;
    }
    kill_point("start");

    let mut counts = CaseCounts {
        total: prep.cases.len(),
        ..Default::default()
    };
    let mut life = Lifetime::expecting(settings, prep.cases.iter().map(weight_of));
    // An f32 run keeps the damage rows of its shadow cases, to solve them again in f64.
    let shadow = match precision {
        Precision::F32 if opts.shard.is_none() => shadow_cases(&prep),
        _ => vec![],
    };
    let mut shadow_rows: std::collections::HashMap<String, Vec<DamageRow>> =
        std::collections::HashMap::new();
    let mut keep_shadow = |w: &CaseWeight, d: Option<&Vec<DamageRow>>| {
        if let Some(d) = d.filter(|_| shadow.iter().any(|c| c.id == w.case_id)) {
            shadow_rows.insert(w.case_id.clone(), d.clone());
        }
    };
    let mut hss = HssForce::default();
    let mut excitation_s = 0.0;
    let mut backends_used: Vec<String> = Vec::new();
    let mut done: std::collections::HashSet<String> = std::collections::HashSet::new();
    // The batches of the run that stopped: counted as they are, their cases not run again.
    for (dir, rec) in journal.batches()? {
        if !rec.series_files_written {
            // Its tables are whole but an OpenFAST series file is not: compute it again.
            std::fs::remove_dir_all(&dir).map_err(|e| Error::output(&dir, e))?;
            continue;
        }
        for id in &rec.cases {
            if !done.insert(id.clone()) {
                return Err(Error::Usage(format!("--resume: case {id} is in two batches of {}; the journal is damaged; run again with --overwrite", out.display())));
            }
        }
        count_batch(&rec, &mut counts, &mut backends_used, &mut hss);
        excitation_s += rec.excitation_wall_s;
        for (w, d) in crate::aggregate::read_case_damage(&dir)?.cases {
            keep_shadow(&w, d.as_ref());
            life.add(&w, d.as_deref());
        }
    }
    if !done.is_empty() {
        let n = format!(
            "resuming: {} of {} cases are already written; computing the other {}",
            done.len(),
            prep.cases.len(),
            prep.cases.len() - done.len()
        );
        if !opts.quiet {
            eprintln!("note: {n}");
        }
        notices.push(n);
    }
    // The cases to compute, with their index in the run's case list (a batch folder's name).
    let mut todo: Vec<(usize, &Case)> = prep
        .cases
        .iter()
        .enumerate()
        .filter(|(_, c)| !done.contains(&c.id))
        .collect();
    // With a confidence target the seeds come in rounds, the first `seeds` of them, then one
    // more a round: the cases run seed by seed (in case order within a seed), and every round
    // ends with the verdict's check.
    let mut rounds = Rounds::of(&prep.study.base.matrix);
    if rounds.is_some() {
        todo.sort_by_key(|(i, c)| (c.seed, *i));
    }

    let total_lane_steps = prep.plan.steps * todo.len() as u64;
    let bar = if opts.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(total_lane_steps), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {percent:>3}% {msg} eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let progress = Progress::new(bar, todo.len() as u64, dt);
    let cpu_batch_lanes = prep.study.base.run.batch_lanes as usize;
    let mut failure: Option<Error> = None;
    let mut next = 0usize;
    let mut gpu_batches = 0usize;
    let mut batches_run = 0usize;
    'batches: while next < todo.len() {
        if let Some(r) = rounds.as_mut() {
            // Seeds are numbered from 1, so a round of n seeds is the cases of seed <= n.
            while todo[next].1.seed > r.seeds {
                if r.target_reached(&life, &baseline) {
                    break 'batches;
                }
                r.seeds += 1;
            }
        }
        let engine = match &device {
            Some(g) => Engine::Gpu(g),
            None => Engine::Cpu,
        };
        let size = match engine {
            Engine::Cpu => cpu_batch_lanes,
            Engine::Gpu(g) => gpu_batch_lanes(g, &prep, precision),
        };
        // A batch stays within its round.
        let round_end = match &rounds {
            Some(r) => todo.partition_point(|(_, c)| c.seed <= r.seeds),
            None => todo.len(),
        };
        let chosen = &todo[next..(next + size).min(round_end)];
        let first = chosen[0].0;
        let batch: Vec<Case> = chosen.iter().map(|(_, c)| (*c).clone()).collect();
        let t0 = Instant::now();
        if let Engine::Gpu(g) = engine {
            gpu_batches += 1;
            if injected_gpu_loss(gpu_batches) {
                g.lose_device();
            }
        }
        let mut batch_excitation_s = 0.0;
        let outcomes = match solve_batch(
            &mut batch_excitation_s,
            &prep,
            &batch,
            &pool,
            precision,
            &progress,
            engine,
        ) {
            Ok(o) => o,
            Err(why) => {
                // The device failed: nothing of this batch is written. Every batch before it
                // is; `auto` carries on with this batch on the CPU, `gpu` stops here.
                let done_now = counts.ok + counts.diverged + counts.failed;
                if opts.backend == Backend::Auto {
                    let n = format!("the GPU failed after {done_now} of {} cases ({why}); the remaining cases run on the CPU", prep.cases.len());
                    if !opts.quiet {
                        progress.bar.suspend(|| eprintln!("note: {n}"));
                    }
                    notices.push(n);
                    // The precision stays, so that the two parts of the run stay comparable.
                    device = None;
                    continue;
                }
                failure = Some(Error::Backend(format!(
                    "the GPU failed after {done_now} of {} cases were written: {why}",
                    prep.cases.len()
                )));
                break;
            }
        };
        excitation_s += batch_excitation_s;
        batches_run += 1;
        next += batch.len();
        let share = t0.elapsed().as_secs_f64() / batch.len() as f64;
        let mut rows = BatchRows::default();
        let mut rec = BatchRecord {
            first,
            cases: batch.iter().map(|c| c.id.clone()).collect(),
            ok: 0,
            diverged: 0,
            failed: 0,
            backend: engine.name().into(),
            excitation_wall_s: batch_excitation_s,
            tables: vec![],
            hss_force_n: vec![],
            series_files_written: true,
        };
        let mut batch_damage: Vec<(CaseWeight, Option<Vec<DamageRow>>)> = vec![];
        for (case, outcome) in batch.iter().zip(&outcomes) {
            let v = prep.variant(&case.variant);
            let mut dmg: Option<Vec<DamageRow>> = None;
            let (status, diverged_at_s) = match outcome {
                Outcome::Solved(r) => match r.diverged_at_step {
                    Some(s) => {
                        rec.diverged += 1;
                        (
                            format!(
                                "diverged at t = {:.6} s (a state became non-finite)",
                                s as f64 * dt
                            ),
                            Some(s as f64 * dt),
                        )
                    }
                    None => {
                        rec.ok += 1;
                        rows.add_results(&prep, v, case, r);
                        let d = if r.rainflow_broken {
                            None
                        } else {
                            Some(assess::case_damage(
                                &v.model,
                                &v.study.fatigue,
                                &v.rainflow,
                                r,
                                settings.record_s,
                            ))
                        };
                        if let Some(d) = &d {
                            rows.damage
                                .extend(d.iter().map(|x| (case.id.clone(), x.clone())));
                        }
                        dmg = d;
                        if prep.study.base.series.openfast && failure.is_none() {
                            failure = write_openfast_series(&out, &prep, v, case, r).err();
                        }
                        let ch = v
                            .model
                            .channel_index("hss_mesh_force_n")
                            .expect("every model has the HSS mesh");
                        rec.hss_force_n.push((
                            case.variant.to_string(),
                            case.design.to_string(),
                            r.stats[ch].mean,
                            r.stats[ch].std(),
                        ));
                        ("ok".to_string(), None)
                    }
                },
                Outcome::Failed(why) => {
                    rec.failed += 1;
                    (format!("failed: {why}"), None)
                }
            };
            rows.add_case(
                case,
                &prep,
                &status,
                diverged_at_s,
                share,
                (engine.name(), precision),
            );
            batch_damage.push((weight_of(case), dmg));
        }
        // A failed OpenFAST series file stops the run after this batch; the batch's tables are
        // kept, marked for a resumed run to compute again.
        rec.series_files_written = failure.is_none();
        let written = write_batch(
            &journal,
            &mut rec,
            &mut rows,
            &meta,
            &fatigue_meta,
            batches_run,
        );
        match written {
            Ok(()) => {
                // Counted only once the batch is committed: what the run reports is on disk.
                count_batch(&rec, &mut counts, &mut backends_used, &mut hss);
                for (w, d) in &batch_damage {
                    keep_shadow(w, d.as_ref());
                    life.add(w, d.as_deref());
                }
                if failure.is_some() {
                    break;
                }
            }
            Err(e) => {
                // Stop here, but keep every batch already committed: the run's tables are
                // merged from them and the manifest says where the run stopped.
                failure = Some(e);
                break;
            }
        }
    }
    progress.bar.finish_and_clear();
    if let Some(r) = rounds.as_mut().filter(|_| failure.is_none()) {
        // Cases of the seeds the run did not need are not part of it.
        counts.total = prep.cases.iter().filter(|c| c.seed <= r.seeds).count();
        let record = r.finish(&life, &baseline);
        let n = record.notice();
        if !opts.quiet {
            eprintln!("note: {n}");
        }
        notices.push(n);
        m.target_ci = Some(record);
    }
    let complete = failure.is_none() && counts.ok + counts.diverged + counts.failed == counts.total;
    // Lifetime tables only from a whole run: a stopped one would weight an incomplete climate,
    // and a shard holds part of it (`aggregate` weights the parts together).
    let mut lifetime = if complete && opts.shard.is_none() {
        life.tables(&baseline)
    } else {
        LifetimeTables::default()
    };
    if complete && !shadow.is_empty() {
        let n = mark_precision(&prep, &shadow, &shadow_rows, &baseline, &mut lifetime)?;
        let c = &shadow[0];
        notices.push(format!(
            "precision f32: {n} shadow cases (seed {}, {} m/s, every design and variant) solved again in f64 on the CPU; changes within {PRECISION_MARGIN} times what f32 made of them there are marked not resolved",
            c.seed, c.wind_speed_mps
        ));
    }
    drop(life);
    let files = merge_batches(
        &out,
        &journal,
        any_series,
        &meta,
        &fatigue_meta,
        complete
            .then_some(&lifetime)
            .filter(|_| opts.shard.is_none()),
    )?;
    if complete {
        journal.remove()?;
    }
    let wall_s = started.elapsed().as_secs_f64();
    let done_steps = prep.plan.steps * (counts.ok + counts.diverged) as u64;
    m.backend = if backends_used.is_empty() {
        engine_name_of(&adapter).into()
    } else {
        backends_used.join(", then ")
    };
    m.notices = notices.clone();
    m.cases = counts.clone();
    m.status = match &failure {
        Some(e) => format!(
            "stopped after {} of {} cases: {e}; `drivelanes run` with the same arguments and --resume {} computes the rest",
            counts.ok + counts.diverged + counts.failed,
            counts.total,
            opts.out.as_deref().unwrap_or(&out).display()
        ),
        None if counts.failed == 0 => "complete".into(),
        None => format!("complete with {} failed cases", counts.failed),
    };
    m.finished_utc = utc_now().1;
    m.wall_s = wall_s;
    m.excitation_wall_s = excitation_s;
    m.lane_steps = done_steps;
    // This process's rate: steps it solved over its own wall time.
    let solved_now = progress.lane_steps();
    m.lane_steps_per_s = solved_now as f64 / wall_s.max(1e-9);
    m.files = files;
    m.files.push("manifest.json".into());
    m.peak_memory_bytes = peak_memory_bytes();
    manifest::write(&out, &m)?;
    if let Some(e) = failure {
        return Err(e);
    }
    Ok(RunSummary {
        out_dir: out,
        counts,
        wall_s,
        lane_steps: done_steps,
        rows: summarise(&hss, &baseline, &prep),
        baseline,
        notices,
        lifetime,
        already_complete: false,
    })
}

/// The frequency band of VDI 3834-1's gearbox acceleration, Hz, and the zone boundary paper 004
/// holds its high-speed shaft to, m/s^2 (paper 004: "7.5 m/s^2 in VDI 3834").
const VDI_BAND_HZ: (f64, f64) = (10.0, 2000.0);
const VDI_LIMIT_MPS2: f64 = 7.5;

/// The series' sample rate, Hz, and the Welch segment in samples.
fn welch_sampling(prep: &Prepared) -> (f64, usize) {
    let fs = 1.0 / (prep.plan.series_every as f64 * prep.study.base.study.time_step_s);
    let segment = (prep.study.base.series.spectrum_segment_s * fs)
        .round()
        .max(4.0) as usize;
    (fs, segment)
}

/// What lifetime weighting needs of a case.
fn weight_of(case: &Case) -> CaseWeight {
    CaseWeight {
        case_id: case.id.clone(),
        design: case.design.to_string(),
        variant: case.variant.to_string(),
        wind_speed_mps: case.wind_speed_mps,
        seed: case.seed,
        probability: case.wind_bin_probability,
        fault: case.fault.to_string(),
    }
}

/// Adds a committed batch, of this run or of the one it resumes, to the run's counts, backends
/// and HSS summary.
fn count_batch(
    rec: &BatchRecord,
    counts: &mut CaseCounts,
    backends_used: &mut Vec<String>,
    hss: &mut HssForce,
) {
    counts.ok += rec.ok;
    counts.diverged += rec.diverged;
    counts.failed += rec.failed;
    if !backends_used.contains(&rec.backend) {
        backends_used.push(rec.backend.clone());
    }
    hss.add(&rec.hss_force_n);
}

/// Writes one batch's tables into a fresh journal folder and commits it.
fn write_batch(
    journal: &Journal,
    rec: &mut BatchRecord,
    rows: &mut BatchRows,
    meta: &[(String, String)],
    fatigue_meta: &[(String, String)],
    batch_number: usize,
) -> Result<()> {
    let dir = journal.begin(rec.first)?;
    let has_series = !rows.ts_s[0].is_empty();
    type Table<'a> = (
        &'a str,
        &'a [(&'a str, Kind)],
        Vec<Column>,
        &'a [(String, String)],
    );
    let tables: Vec<Table> = vec![
        ("cases", tables::CASES, rows.cases(), meta),
        ("channel_stats", tables::CHANNEL_STATS, rows.stats(), meta),
        ("ldd", tables::LDD, rows.ldd(), meta),
        (
            "damage",
            tables::DAMAGE,
            tables::damage_columns(&rows.damage),
            fatigue_meta,
        ),
        ("contacts", tables::CONTACTS, rows.contacts(), meta),
    ];
    let has_spectra = !rows.sp_v[0].is_empty();
    let has_vibration = !rows.vb_v[0].is_empty();
    let series = has_series.then(|| rows.series());
    let spectra = has_spectra.then(|| rows.spectra());
    let vibration = has_vibration.then(|| rows.vibration());
    let kill_after = format!("write:{batch_number}");
    let written = (|| {
        for (name, schema, cols, md) in tables
            .into_iter()
            .chain(series.map(|c| ("series", tables::SERIES, c, meta)))
            .chain(spectra.map(|c| ("spectra", tables::SPECTRA, c, meta)))
            .chain(vibration.map(|c| ("vibration", tables::VIBRATION, c, meta)))
        {
            let mut t = TableWriter::create(&dir, name, schema, md)?;
            t.write(&cols)?;
            t.finish()?;
            rec.tables.push(name.into());
            kill_point(&kill_after);
        }
        journal.commit(&dir, rec)
    })();
    if written.is_err() {
        // A batch that could not be written whole (a full disk, say) leaves nothing behind.
        let _ = std::fs::remove_dir_all(&dir);
    }
    written.map(|_| ())
}

/// The run's tables from its committed batches, spliced in case order, and lifetime.parquet
/// when given; returns the file names.
fn merge_batches(
    out: &Path,
    journal: &Journal,
    any_series: bool,
    meta: &[(String, String)],
    fatigue_meta: &[(String, String)],
    lifetime: Option<&LifetimeTables>,
) -> Result<Vec<String>> {
    let batches = journal.batch_tables()?;
    let mut files = vec![];
    type Spec<'a> = (&'a str, &'a [(&'a str, Kind)], &'a [(String, String)]);
    let mut schemas: Vec<Spec> = vec![
        ("cases", tables::CASES, meta),
        ("channel_stats", tables::CHANNEL_STATS, meta),
        ("ldd", tables::LDD, meta),
        ("damage", tables::DAMAGE, fatigue_meta),
        ("contacts", tables::CONTACTS, meta),
    ];
    if any_series {
        schemas.push(("series", tables::SERIES, meta));
        if batches
            .iter()
            .any(|(_, t)| t.iter().any(|n| n == "spectra"))
        {
            schemas.push(("spectra", tables::SPECTRA, meta));
        }
        if batches
            .iter()
            .any(|(_, t)| t.iter().any(|n| n == "vibration"))
        {
            schemas.push(("vibration", tables::VIBRATION, meta));
        }
    }
    if let Some(l) = lifetime {
        files.extend(tables::write_lifetime(out, l, fatigue_meta)?);
    }
    for (name, schema, md) in schemas {
        let mut t = TableWriter::create(out, name, schema, md)?;
        for (dir, tables) in &batches {
            if tables.iter().any(|n| n == name) {
                t.append_file(&dir.join(format!("{name}.parquet")))?;
            }
        }
        t.finish()?;
        files.push(format!("{name}.parquet"));
        kill_point("finalize");
    }
    Ok(files)
}

/// Per variant and design: the mean over cases of the HSS mesh force's mean and standard
/// deviation, and their change against the baseline design over the same cases.
/// What became of one case of a batch.
enum Outcome {
    Solved(Box<LaneResult>),
    Failed(String),
}

impl Prepared {
    /// The plan of one variant's lanes: the study's, with that variant's rainflow channels.
    pub fn plan_for(&self, v: &VariantModel) -> Plan {
        Plan {
            rainflow_channels: v.rainflow.iter().map(|(c, _)| *c as u32).collect(),
            ..self.plan.clone()
        }
    }

    pub fn variant(&self, name: &str) -> &VariantModel {
        self.variants
            .iter()
            .find(|v| v.name == name)
            .expect("cases name the study's variants")
    }
}

/// Solves one batch: its cases grouped by variant (one program each), the groups solved side by
/// side so that small groups still fill every thread, a panic in one group failing only its cases.
fn solve_batch(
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
    for v in &prep.variants {
        let mut idx = Vec::new();
        let mut setups = Vec::new();
        let members: Vec<(usize, &Case)> = batch
            .iter()
            .enumerate()
            .filter(|(_, c)| *c.variant == *v.name)
            .collect();
        // Each case's excitation depends only on the case, so the cases are set up in parallel.
        let prepared: Vec<std::result::Result<LaneSetup, String>> = pool.install(|| {
            members
                .par_iter()
                .map(|(_, case)| lane_setup(prep, v, case))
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
    let solve_group = |(v, idx, setups): &(&VariantModel, Vec<usize>, Vec<LaneSetup>)| {
        let flags: Vec<bool> = idx
            .iter()
            .map(|&i| prep.series.matches(&batch[i]))
            .collect();
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            solve_lanes_on(prep, v, setups, &flags, precision, progress, engine)
        }))
        .map_err(|e| {
            let why = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            format!("backend error: {why}")
        })
    };
    let solved: Vec<std::result::Result<Vec<LaneResult>, String>> = match engine {
        // Variant groups side by side so that small groups still fill every thread.
        Engine::Cpu => pool.install(|| {
            groups
                .par_iter()
                .map(|g| {
                    solve_group(g).map(|r| r.expect("the CPU backend reports no device errors"))
                })
                .collect()
        }),
        // One device: groups one after another, each as wide as it is.
        Engine::Gpu(_) => {
            let mut solved = Vec::new();
            for g in &groups {
                // A panic inside the device's host code counts as the device failing: the
                // batch is not written, and `auto` reruns it on the CPU.
                match pool.install(|| solve_group(g)) {
                    Ok(Ok(r)) => solved.push(Ok(r)),
                    Ok(Err(why)) | Err(why) => return Err(why),
                }
            }
            solved
        }
    };
    for ((_, idx, _), result) in groups.iter().zip(solved) {
        match result {
            Ok(results) => {
                for (&i, r) in idx.iter().zip(results) {
                    outcomes[i] = Some(Outcome::Solved(Box::new(r)));
                }
            }
            Err(why) => {
                for &i in idx {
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
fn gpu_batch_lanes(g: &Gpu, prep: &Prepared, precision: Precision) -> usize {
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

fn engine_name_of(adapter: &Option<AdapterRecord>) -> &'static str {
    if adapter.is_some() {
        "gpu"
    } else {
        "cpu"
    }
}

/// Per (variant, design): solved cases and the sums of their HSS mesh force's mean and standard
/// deviation, N, added in case order.
#[derive(Default)]
struct HssForce(std::collections::BTreeMap<(String, String), (usize, f64, f64)>);

impl HssForce {
    fn add(&mut self, records: &[(String, String, f64, f64)]) {
        for (v, d, mean, std) in records {
            let e = self.0.entry((v.clone(), d.clone())).or_default();
            e.0 += 1;
            e.1 += mean;
            e.2 += std;
        }
    }
    /// Mean over cases of the mean and of the standard deviation.
    fn average(&self, variant: &str, design: &str) -> Option<(usize, f64, f64)> {
        self.0
            .get(&(variant.to_string(), design.to_string()))
            .map(|&(n, m, s)| (n, m / n as f64, s / n as f64))
    }
}

fn summarise(hss: &HssForce, baseline: &str, prep: &Prepared) -> Vec<SummaryRow> {
    let mut rows = Vec::new();
    for v in &prep.variants {
        for d in &prep.study.base.matrix.designs {
            let Some((cases, mean, std)) = hss.average(&v.name, d) else {
                continue;
            };
            let (bm, bs) = hss
                .average(&v.name, baseline)
                .map_or((f64::NAN, f64::NAN), |(_, m, s)| (m, s));
            rows.push(SummaryRow {
                variant: v.name.clone(),
                design: d.clone(),
                cases,
                mean_n: mean,
                std_n: std,
                mean_change_pct: 100.0 * (mean / bm - 1.0),
                std_change_pct: 100.0 * (std / bs - 1.0),
            });
        }
    }
    rows
}

/// OpenFAST's names and units for the drivelanes channels it has (reference 4.4), with the
/// factor from SI; every other channel keeps its own name, in SI.
const OPENFAST_NAMES: &[(&str, &str, &str, f64)] = &[
    ("aero_torque_nm", "RtAeroMxh", "N-m", 1.0),
    ("generator_torque_nm", "GenTq", "kN-m", 1e-3),
    ("rotor_speed_rpm", "RotSpeed", "rpm", 1.0),
    ("generator_speed_rpm", "GenSpeed", "rpm", 1.0),
    (
        "pitch_angle_rad",
        "BldPitch1",
        "deg",
        180.0 / std::f64::consts::PI,
    ),
    ("wind_speed_mps", "Wind1VelX", "m/s", 1.0),
    ("lss_torque_nm", "LSShftTq", "kN-m", 1e-3),
    ("generator_power_w", "GenPwr", "kW", 1e-3),
];

/// Writes one series case as OpenFAST text, series/<case_id>.out, time from 0 at the first block.
fn write_openfast_series(
    out: &Path,
    prep: &Prepared,
    v: &VariantModel,
    case: &Case,
    r: &LaneResult,
) -> Result<()> {
    let Some(first) = r.series_first_block else {
        return Ok(());
    };
    let dir = out.join("series");
    std::fs::create_dir_all(&dir).map_err(|e| Error::output(&dir, e))?;
    let nc = v.model.channels.len();
    let every = prep.plan.series_every as f64;
    let dt = prep.study.base.study.time_step_s;
    let keep = &prep.study.base.series.channels;
    let t0 = (first as f64 * every + 0.5 * (every - 1.0)) * dt;
    let time: Vec<f64> = (0..r.series.len() / nc)
        .map(|b| t0 + b as f64 * every * dt)
        .collect();
    let mut cols: Vec<(String, String, Vec<f64>)> = Vec::new();
    for (c, ch) in v.model.channels.iter().enumerate() {
        if !keep.is_empty() && !keep.contains(&ch.name) {
            continue;
        }
        let (name, unit, k) = match OPENFAST_NAMES.iter().find(|m| m.0 == ch.name) {
            Some(&(_, n, u, k)) => (n.to_string(), u.to_string(), k),
            None => (ch.name.clone(), ch.unit.replace(' ', "-"), 1.0),
        };
        cols.push((name, unit, r.series.chunks(nc).map(|b| b[c] * k).collect()));
    }
    let refs: Vec<(&str, &str, &[f64])> = cols
        .iter()
        .map(|(n, u, v)| (n.as_str(), u.as_str(), v.as_slice()))
        .collect();
    let desc = format!(
        "drivelanes study {} case {} (scenario sha256 {})",
        prep.study.base.study.name, case.id, prep.study.hash
    );
    crate::excitation::files::write_openfast_out(
        &dir.join(format!("{}.out", case.id)),
        &desc,
        &time,
        &refs,
    )
}

/// The rows one batch adds to each table.
#[derive(Default)]
struct BatchRows {
    c_id: Vec<String>,
    c_design: Vec<String>,
    c_variant: Vec<String>,
    c_ws: Vec<f64>,
    c_seed: Vec<i64>,
    c_fault: Vec<String>,
    c_bin_p: Vec<Option<f64>>,
    c_bin_w: Vec<Option<f64>>,
    c_duration: Vec<f64>,
    c_status: Vec<String>,
    c_div: Vec<Option<f64>>,
    c_backend: Vec<String>,
    c_precision: Vec<String>,
    c_wall: Vec<f64>,
    s: [Labels; 3],
    s_v: [Vec<f64>; 4],
    l_s: [Labels; 5],
    l_v: [Vec<f64>; 4],
    ts_s: [Labels; 2],
    ts_v: [Vec<f64>; 2],
    /// Spectra: case id, channel, unit, PSD unit, excitations marked; frequency, amplitude, PSD.
    sp_s: [Labels; 5],
    sp_v: [Vec<f64>; 3],
    /// Housing vibration: case id, stage, axis; RMS, limit.
    vb_s: [Labels; 3],
    vb_v: [Vec<f64>; 2],
    damage: Vec<(String, DamageRow)>,
    k_id: Vec<String>,
    k_mesh: Vec<String>,
    k_events: Vec<i64>,
    k_time: Vec<f64>,
    k_first: Vec<Option<f64>>,
}

impl BatchRows {
    fn add_case(
        &mut self,
        case: &Case,
        prep: &Prepared,
        status: &str,
        diverged_at_s: Option<f64>,
        wall: f64,
        (backend, precision): (&str, Precision),
    ) {
        self.c_id.push(case.id.clone());
        self.c_design.push(case.design.to_string());
        self.c_variant.push(case.variant.to_string());
        self.c_ws.push(case.wind_speed_mps);
        self.c_seed.push(case.seed as i64);
        self.c_fault.push(case.fault.to_string());
        self.c_bin_p.push(case.wind_bin_probability);
        self.c_bin_w.push(case.wind_bin_width_mps);
        self.c_duration.push(prep.study.base.study.duration_s);
        self.c_status.push(status.to_string());
        self.c_div.push(diverged_at_s);
        self.c_backend.push(backend.into());
        self.c_precision.push(precision.name().into());
        self.c_wall.push(wall);
    }

    fn contacts(&mut self) -> Vec<Column> {
        vec![
            Column::Str(std::mem::take(&mut self.k_id)),
            Column::Str(std::mem::take(&mut self.k_mesh)),
            Column::I64(std::mem::take(&mut self.k_events)),
            Column::F64(std::mem::take(&mut self.k_time)),
            Column::OptF64(std::mem::take(&mut self.k_first)),
        ]
    }

    fn add_results(&mut self, prep: &Prepared, v: &VariantModel, case: &Case, r: &LaneResult) {
        let dt = prep.study.base.study.time_step_s;
        for (m, name) in v.model.mesh_names.iter().enumerate() {
            self.k_id.push(case.id.clone());
            self.k_mesh.push(name.clone());
            self.k_events
                .push(r.contact_events.get(m).copied().unwrap_or(0) as i64);
            self.k_time
                .push(r.contact_steps.get(m).copied().unwrap_or(0) as f64 * dt);
            self.k_first.push(
                r.contact_first_step
                    .get(m)
                    .copied()
                    .flatten()
                    .map(|s| s as f64 * dt),
            );
        }
        for (ch, st) in v.model.channels.iter().zip(&r.stats) {
            self.s[0].push(&case.id);
            self.s[1].push(&ch.name);
            self.s[2].push(&ch.unit);
            self.s_v[0].push(st.mean);
            self.s_v[1].push(st.std());
            self.s_v[2].push(st.min);
            self.s_v[3].push(st.max);
        }
        let dt = prep.study.base.study.time_step_s;
        let mut at = 0;
        let id = self.l_s[0].key(&case.id);
        for (info, ldd) in v.model.ldds.iter().zip(&v.model.program.ldds) {
            let n = ldd.n_bins as usize + 2;
            let [l_id, comp, q, u, shaft] = &mut self.l_s;
            l_id.push_key(id, n);
            for (col, text) in [
                (comp, &info.component),
                (q, &info.quantity),
                (u, &info.unit),
                (shaft, &info.shaft),
            ] {
                let k = col.key(text);
                col.push_key(k, n);
            }
            for bin in 0..n {
                let lo = if bin == 0 {
                    f64::NEG_INFINITY
                } else {
                    ldd.lo + (bin - 1) as f64 * ldd.width
                };
                let hi = if bin == ldd.n_bins as usize + 1 {
                    f64::INFINITY
                } else {
                    ldd.lo + bin as f64 * ldd.width
                };
                self.l_v[0].push(lo);
                self.l_v[1].push(hi);
                self.l_v[2].push(r.ldd_steps[at + bin] as f64 * dt);
                self.l_v[3].push(r.ldd_revolutions[at + bin]);
            }
            at += ldd.n_bins as usize + 2;
        }
        if let Some(first) = r.series_first_block {
            let nc = v.model.channels.len();
            let every = prep.plan.series_every as f64;
            let keep = &prep.study.base.series.channels;
            for (b, values) in r.series.chunks(nc).enumerate() {
                let t = ((first + b as u64) as f64 * every + 0.5 * (every - 1.0)) * dt;
                for (ch, val) in v.model.channels.iter().zip(values) {
                    if !keep.is_empty() && !keep.contains(&ch.name) {
                        continue;
                    }
                    self.ts_s[0].push(&case.id);
                    self.ts_s[1].push(&ch.name);
                    self.ts_v[0].push(t);
                    self.ts_v[1].push(*val);
                }
            }
            self.add_spectra(prep, v, case, r);
            self.add_vibration(prep, v, case, r);
        }
    }

    fn cases(&mut self) -> Vec<Column> {
        vec![
            Column::Str(std::mem::take(&mut self.c_id)),
            Column::Str(std::mem::take(&mut self.c_design)),
            Column::Str(std::mem::take(&mut self.c_variant)),
            Column::F64(std::mem::take(&mut self.c_ws)),
            Column::I64(std::mem::take(&mut self.c_seed)),
            Column::Str(std::mem::take(&mut self.c_fault)),
            Column::OptF64(std::mem::take(&mut self.c_bin_p)),
            Column::OptF64(std::mem::take(&mut self.c_bin_w)),
            Column::F64(std::mem::take(&mut self.c_duration)),
            Column::Str(std::mem::take(&mut self.c_status)),
            Column::OptF64(std::mem::take(&mut self.c_div)),
            Column::Str(std::mem::take(&mut self.c_backend)),
            Column::Str(std::mem::take(&mut self.c_precision)),
            Column::F64(std::mem::take(&mut self.c_wall)),
        ]
    }
    fn stats(&mut self) -> Vec<Column> {
        let [a, b, c] = std::mem::take(&mut self.s);
        let [m, s, lo, hi] = std::mem::take(&mut self.s_v);
        vec![
            Column::Labels(a),
            Column::Labels(b),
            Column::Labels(c),
            Column::F64(m),
            Column::F64(s),
            Column::F64(lo),
            Column::F64(hi),
        ]
    }
    fn ldd(&mut self) -> Vec<Column> {
        let [id, comp, q, u, shaft] = std::mem::take(&mut self.l_s);
        let [lo, hi, t, r] = std::mem::take(&mut self.l_v);
        vec![
            Column::Labels(id),
            Column::Labels(comp),
            Column::Labels(q),
            Column::Labels(u),
            Column::F64(lo),
            Column::F64(hi),
            Column::F64(t),
            Column::F64(r),
            Column::Labels(shaft),
        ]
    }
    fn vibration(&mut self) -> Vec<Column> {
        let [id, stage, axis] = std::mem::take(&mut self.vb_s);
        let [rms, limit] = std::mem::take(&mut self.vb_v);
        vec![
            Column::Labels(id),
            Column::Labels(stage),
            Column::Labels(axis),
            Column::F64(rms),
            Column::F64(limit),
        ]
    }

    /// Each housing's acceleration, the sum of its bearings' support forces over its mass, as an
    /// RMS in the VDI 3834 gearbox band from its Welch PSD (the series' sample rate permitting).
    fn add_vibration(&mut self, prep: &Prepared, v: &VariantModel, case: &Case, r: &LaneResult) {
        let nc = v.model.channels.len();
        let (fs, segment) = welch_sampling(prep);
        for h in &v.model.housings {
            for (axis, chans) in &h.axes {
                // The bearings push the housing back as hard as they push the gears.
                let a: Vec<f64> = r
                    .series
                    .chunks(nc)
                    .map(|b| -chans.iter().map(|&c| b[c]).sum::<f64>() / h.mass_kg)
                    .collect();
                let Some(sp) = crate::reduce::spectrum::welch(&a, fs, segment) else {
                    continue;
                };
                let df = sp.frequency_hz.get(1).copied().unwrap_or(fs);
                let power: f64 = sp
                    .frequency_hz
                    .iter()
                    .zip(&sp.psd)
                    .filter(|(f, _)| (VDI_BAND_HZ.0..=VDI_BAND_HZ.1).contains(*f))
                    .map(|(_, p)| p * df)
                    .sum();
                self.vb_s[0].push(&case.id);
                self.vb_s[1].push(&h.stage);
                self.vb_s[2].push(axis);
                self.vb_v[0].push(power.sqrt());
                self.vb_v[1].push(VDI_LIMIT_MPS2);
            }
        }
    }

    fn spectra(&mut self) -> Vec<Column> {
        let [id, ch, unit, psd_unit, marks] = std::mem::take(&mut self.sp_s);
        let [f, a, p] = std::mem::take(&mut self.sp_v);
        vec![
            Column::Labels(id),
            Column::Labels(ch),
            Column::Labels(unit),
            Column::F64(f),
            Column::F64(a),
            Column::F64(p),
            Column::Labels(psd_unit),
            Column::Labels(marks),
        ]
    }

    /// Welch spectra of the study's `series.spectra` channels of a series case, each bin nearest
    /// an excitation at the case's mean rotor speed marked with its names.
    fn add_spectra(&mut self, prep: &Prepared, v: &VariantModel, case: &Case, r: &LaneResult) {
        let nc = v.model.channels.len();
        let sr = &prep.study.base.series;
        if r.series.is_empty() || sr.spectra.is_empty() {
            return;
        }
        let (fs, segment) = welch_sampling(prep);
        let rpm = v
            .model
            .channel_index("rotor_speed_rpm")
            .map_or(0.0, |i| r.stats[i].mean);
        let orders: Vec<u32> = v
            .study
            .designs
            .get(&*case.design)
            .map(|d| d.ripple.iter().map(|h| h.order).collect())
            .unwrap_or_default();
        let excitations =
            crate::model::campbell::excitations(&v.model, &orders, crate::modal::MESH_HARMONICS);
        for name in &sr.spectra {
            let Some(c) = v.model.channel_index(name) else {
                continue;
            };
            let x: Vec<f64> = r.series.chunks(nc).map(|b| b[c]).collect();
            let Some(sp) = crate::reduce::spectrum::welch(&x, fs, segment) else {
                continue;
            };
            let df = sp.frequency_hz.get(1).copied().unwrap_or(fs);
            let mut marks = vec![String::new(); sp.frequency_hz.len()];
            for e in &excitations {
                let k = (e.frequency_hz(rpm) / df).round() as usize;
                if k > 0 && k < marks.len() {
                    if !marks[k].is_empty() {
                        marks[k].push(' ');
                    }
                    marks[k].push_str(&e.name);
                }
            }
            let unit = &v.model.channels[c].unit;
            let psd_unit = format!("({unit})^2/Hz");
            let [id_l, ch_l, unit_l, psd_l, mark_l] = &mut self.sp_s;
            let n = sp.frequency_hz.len();
            let k = id_l.key(&case.id);
            id_l.push_key(k, n);
            let k = ch_l.key(name);
            ch_l.push_key(k, n);
            let k = unit_l.key(unit);
            unit_l.push_key(k, n);
            let k = psd_l.key(&psd_unit);
            psd_l.push_key(k, n);
            for m in &marks {
                mark_l.push(m);
            }
            self.sp_v[0].extend(&sp.frequency_hz);
            self.sp_v[1].extend(&sp.amplitude);
            self.sp_v[2].extend(&sp.psd);
        }
    }

    fn series(&mut self) -> Vec<Column> {
        let [id, ch] = std::mem::take(&mut self.ts_s);
        let [t, v] = std::mem::take(&mut self.ts_v);
        vec![
            Column::Labels(id),
            Column::Labels(ch),
            Column::F64(t),
            Column::F64(v),
        ]
    }
}

/// What `drivelanes check` reports.
pub struct CheckReport {
    pub cases: usize,
    pub steps_per_case: u64,
    pub variants: Vec<(String, usize, f64, f64)>, // name, DOFs, max step, highest frequency
    pub time_step_s: f64,
    pub lane_steps: u64,
    pub batch_memory_bytes: u64,
    pub calibration_lane_steps_per_s: f64,
    pub expected_wall_s: f64,
}

/// Validates, then times a short run of a few lanes to estimate the whole study's wall time.
pub fn check(
    scenario: Option<&str>,
    overrides: &[(String, String)],
    threads: Option<usize>,
) -> Result<CheckReport> {
    let prep = prepare(scenario, overrides, None, None)?;
    let threads = threads.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Backend(e.to_string()))?;
    let v = prep
        .variants
        .iter()
        .max_by_key(|v| v.model.program.dofs.len())
        .expect("a study has a variant");
    let probe: Vec<&Case> = prep
        .cases
        .iter()
        .filter(|c| *c.variant == *v.name)
        .take(solve::cpu::BLOCK * threads)
        .collect();
    let setups: Vec<LaneSetup> = probe
        .iter()
        .filter_map(|c| lane_setup(&prep, v, c).ok())
        .collect();
    let steps = 4000.min(prep.plan.steps);
    let mut short = Prepared {
        series_files: vec![],
        study: prep.study.clone(),
        variants: vec![],
        cases: vec![],
        series: CaseFilter::none(),
        plan: prep.plan.clone(),
        wind_samples: prep.wind_samples,
    };
    short.plan.steps = steps;
    short.plan.chunk_steps = steps as u32;
    let flags = vec![false; setups.len()];
    let t0 = Instant::now();
    let progress = Progress::hidden();
    if !setups.is_empty() {
        pool.install(|| solve_lanes(&short, v, &setups, &flags, Precision::F64, &progress));
    }
    let rate = (steps * setups.len() as u64) as f64 / t0.elapsed().as_secs_f64().max(1e-9);
    let lane_steps = prep.plan.steps * prep.cases.len() as u64;
    // Lanes run in blocks of BLOCK and a batch's blocks share the threads, so a batch costs
    // ceil(blocks / threads) rounds of one block per thread; partial blocks cost a whole one.
    let block_rate = rate / (solve::cpu::BLOCK * threads) as f64; // block-steps per second per thread
    let mut rounds = 0u64;
    for batch in prep.cases.chunks(prep.study.base.run.batch_lanes as usize) {
        let blocks: usize = prep
            .variants
            .iter()
            .map(|v| {
                batch
                    .iter()
                    .filter(|c| *c.variant == *v.name)
                    .count()
                    .div_ceil(solve::cpu::BLOCK)
            })
            .sum();
        rounds += blocks.div_ceil(threads) as u64;
    }
    let expected_wall_s = rounds as f64 * prep.plan.steps as f64 / block_rate.max(1e-9);
    let batch = (prep.study.base.run.batch_lanes as usize).min(prep.cases.len()) as u64;
    let p = &v.model.program;
    let per_lane = 8
        * (6 * p.n_state()
            + 4 * p.channels.len()
            + 2 * p.n_ldd_bins()
            + prep.wind_samples
            + p.dofs.len()) as u64;
    Ok(CheckReport {
        cases: prep.cases.len(),
        steps_per_case: prep.plan.steps,
        variants: prep
            .variants
            .iter()
            .map(|v| {
                (
                    v.name.clone(),
                    v.model.program.dofs.len(),
                    v.max_step_s,
                    v.max_frequency_hz,
                )
            })
            .collect(),
        time_step_s: prep.study.base.study.time_step_s,
        lane_steps,
        batch_memory_bytes: batch * per_lane,
        calibration_lane_steps_per_s: rate,
        expected_wall_s,
    })
}

/// The output files a run writes, for callers that want to list them.
pub fn output_files(dir: &Path) -> Vec<PathBuf> {
    OUTPUT_FILES
        .iter()
        .map(|f| dir.join(f))
        .filter(|p| p.exists())
        .collect()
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
    let v = prep
        .variants
        .iter()
        .find(|v| v.name == variant)
        .ok_or_else(|| Error::Usage(format!("no variant `{variant}` in the study")))?;
    let setups = cases
        .iter()
        .map(|c| {
            lane_setup(prep, v, c).map_err(|why| Error::Usage(format!("case {}: {why}", c.id)))
        })
        .collect::<Result<Vec<_>>>()?;
    let flags = vec![series; setups.len()];
    let progress = Progress::hidden();
    solve_lanes_on(prep, v, &setups, &flags, precision, &progress, engine).map_err(Error::Backend)
}
