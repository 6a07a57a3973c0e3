//! Preparing a study: load and validate it, assemble each variant, refuse what the assembled
//! models reveal (a step above their stability limit, channels or gears they do not have),
//! select the cases and derive the run's plan in steps.

use crate::error::{Error, InputError, Result};
use crate::excitation::aero::AeroSurface;
use crate::excitation::decoupled;
use crate::fatigue::lifetime::LifetimeSettings;
use crate::model::{self, modal, Assembled};
use crate::scenario::{
    self, Aero, Case, CaseFilter, CaseMatrix, CaseSet, LoadedStudy, Selector, Study, WindModel,
};
use crate::solve::Plan;
use std::sync::Arc;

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
    /// The seed whose draws of `[uncertain]` this model carries; none for the study's own.
    pub seed: Option<u64>,
}

/// A study ready to run: validated, assembled, its cases selected.
pub struct Prepared {
    pub study: LoadedStudy,
    /// The series files of a decoupled (`file`) wind model; seed s drives case s from the s-th.
    pub series_files: Vec<std::path::PathBuf>,
    pub variants: Vec<VariantModel>,
    /// The run's cases, computed from their index when needed.
    pub cases: CaseSet,
    /// The cases whose series the run writes.
    pub series: Selector,
    pub plan: Plan,
    pub wind_samples: usize,
    /// With `[uncertain]`: every variant of every seed of the run, each assembled with that
    /// seed's draws, seed by seed in the order of `variants`; empty without it.
    pub drawn: Vec<VariantModel>,
    /// The draws of every seed of the run, seed by seed in the order of the keys.
    pub draws: Vec<scenario::uncertain::Draw>,
    /// Per uncertain key (in the order of `study.uncertain`), the variants whose model it enters.
    pub uncertain_enters: Vec<Vec<String>>,
}

fn aero_surface(loaded: &LoadedStudy, s: &Study) -> Result<AeroSurface> {
    match &s.turbine.aero {
        Aero::CqTable { file } => {
            let text = loaded.read_data(file, "turbine.aero.file")?;
            AeroSurface::parse_rosco(&text, file)
        }
        Aero::CpCsv { file } => {
            let text = loaded.read_data(file, "turbine.aero.file")?;
            AeroSurface::parse_cp_csv(&text, file)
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
        variants.push(assemble_variant(&study, name, s)?);
    }
    check_series_channels(&study, &variants)?;
    let (selected, series) = select_cases(&study, cases, series)?;
    let plan = plan_of(&study.base);
    let wind_samples = (plan.steps / plan.steps_per_wind_sample as u64) as usize + 2;
    let series_files = decoupled_files(&study, wind_samples)?;
    let (mut drawn, draws) = drawn_models(&study, &selected)?;
    let uncertain_enters = entered_variants(&study, &variants)?;
    apply_file_drive(&study.base.wind.model, &mut variants);
    apply_file_drive(&study.base.wind.model, &mut drawn);
    Ok(Prepared {
        series_files,
        study,
        variants,
        cases: selected,
        series,
        plan,
        wind_samples,
        drawn,
        draws,
        uncertain_enters,
    })
}

/// What of a variant a key can change: its program, its wind, its faults and how it is rated.
fn fingerprint(v: &VariantModel) -> String {
    format!(
        "{:?}|{:?}|{:?}|{:?}",
        v.model.program, v.study.wind, v.study.faults, v.study.fatigue
    )
}

/// Per uncertain key, the variants whose model it enters: those that either end of its range,
/// the other keys as the study gives them, changes (`fingerprint`).
fn entered_variants(study: &LoadedStudy, variants: &[VariantModel]) -> Result<Vec<Vec<String>>> {
    let mut out = vec![];
    for k in &study.uncertain {
        let (lo, hi) = k.distribution.ends();
        let mut enters: Vec<String> = vec![];
        for v in [lo, hi] {
            let at_end =
                scenario::load_drawn(study, &scenario::uncertain::with_value(study, k, v))?;
            for (name, s) in &at_end.variants {
                let nominal = variants.iter().find(|x| x.name == *name);
                let changed = nominal.is_none_or(|n| {
                    assemble_variant(&at_end, name, s)
                        .map_or(true, |m| fingerprint(&m) != fingerprint(n))
                });
                if changed && !enters.contains(name) {
                    enters.push(name.clone());
                }
            }
        }
        out.push(enters);
    }
    Ok(out)
}

/// The most seeds a study with `[uncertain]` runs: every seed's models are assembled before the
/// run (2.6 ms and 53 kB a seed of the default study's two variants, measured), so 5,000 take
/// some 13 s and 0.5 GB.
pub const MAX_DRAWN_SEEDS: usize = 5_000;

/// Every variant of every seed of the selected cases assembled with that seed's draws of
/// `[uncertain]`, and the draws; nothing without uncertain keys. A draw the model refuses (a
/// step above a drawn stiffness's stability limit, say) is refused here, with the seed and the
/// draws named, before anything runs.
fn drawn_models(
    study: &LoadedStudy,
    cases: &CaseSet,
) -> Result<(Vec<VariantModel>, Vec<scenario::uncertain::Draw>)> {
    if study.uncertain.is_empty() {
        return Ok((vec![], vec![]));
    }
    let matrix = cases.matrix();
    let seeds: std::collections::BTreeSet<u64> =
        cases.indices().map(|i| matrix.seed_of(i)).collect();
    if seeds.len() > MAX_DRAWN_SEEDS {
        return Err(study
            .error_at(
                "matrix.seeds",
                format!(
                    "{} seeds with `[uncertain]` keys: each seed's draws are assembled as that seed's own model per variant before the run, at most {MAX_DRAWN_SEEDS} seeds",
                    seeds.len()
                ),
            )
            .help(format!("at most {MAX_DRAWN_SEEDS} seeds, or the study without `[uncertain]` (`--set uncertain={{}}`)"))
            .into());
    }
    let mut models = vec![];
    let mut all = vec![];
    for seed in seeds {
        // Thousands of seeds take seconds to assemble: a signal stops the preparation.
        super::signals::check()?;
        let (overrides, draws) = scenario::uncertain::seed_overrides(study, seed);
        let named = || {
            draws
                .iter()
                .map(|d| format!("{} = {}", d.key, d.value))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let within = |e: Error| match e {
            Error::Input(mut i) => {
                i.message = format!("{} (seed {seed}'s draws: {})", i.message, named());
                Error::Input(i)
            }
            Error::Model(m) => Error::Model(format!("{m} (seed {seed}'s draws: {})", named())),
            other => other,
        };
        let drawn = scenario::load_drawn(study, &overrides).map_err(within)?;
        for (name, s) in &drawn.variants {
            let mut v = assemble_variant(&drawn, name, s).map_err(within)?;
            v.seed = Some(seed);
            models.push(v);
        }
        all.extend(draws);
    }
    Ok((models, all))
}

/// One variant assembled, and refused where its model says the study cannot run it: a time
/// step above its stability limit, a rainflow channel or a rated gear it does not have.
fn assemble_variant(study: &LoadedStudy, name: &str, s: &Study) -> Result<VariantModel> {
    let aero = aero_surface(study, s)?;
    let model = model::assemble(s, &aero).map_err(|e| match e {
        Error::Model(m) => Error::Model(format!("{m} (variant `{name}`)")),
        other => other,
    })?;
    let (max_step_s, max_frequency_hz) = modal::max_stable_step(&model.program);
    let dt = s.study.time_step_s;
    if dt > max_step_s {
        return Err(study
            .error_at("study.time_step_s", format!("{dt} s is above the RK4 stability limit of variant `{name}`, whose highest natural frequency is {max_frequency_hz:.1} Hz"))
            .help(format!("the largest stable step is {max_step_s:.4e} s; choose one that also divides the wind sample period and controller.sample_period_s"))
            .into());
    }
    let period = s.controller.sample_period_s;
    if dt > period {
        return Err(study
            .error_at(
                "study.time_step_s",
                format!("{dt} s is longer than the controller's sample period, controller.sample_period_s = {period} s"),
            )
            .help(format!("a step that divides {period} s and stays below the stability limit {max_step_s:.4e} s"))
            .into());
    }
    for t in &model.program.torque_limiters {
        // A slipping clutch relaxes its spring as a first-order system with the time constant
        // T_s / (k w_s); RK4 is stable on it for steps up to 2.78 of them (2.5 kept).
        let k = model.program.springs[t.spring as usize].stiffness;
        let tau = t.slip_torque_nm / (k * t.smoothing_speed_radps);
        if dt > 2.5 * tau {
            let most = 2.5 * t.slip_torque_nm / (k * dt);
            return Err(study
                .error_at(
                    "drivetrain.torque_limiter.smoothing_speed_radps",
                    format!("{} rad/s makes the slipping torque limiter of variant `{name}` relax in {tau:.3e} s, too fast for the time step of {dt} s", t.smoothing_speed_radps),
                )
                .help(format!("a smoothing speed of at most {most:.3} rad/s, or a time step of at most {:.3e} s", 2.5 * tau))
                .into());
        }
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
    Ok(VariantModel {
        name: name.to_string(),
        study: s.clone(),
        model,
        max_step_s,
        max_frequency_hz,
        rainflow,
        seed: None,
    })
}

/// The series and spectra channels the study names must exist in every variant; and the
/// spectrum segment must be a usable length.
fn check_series_channels(study: &LoadedStudy, variants: &[VariantModel]) -> Result<()> {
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
    Ok(())
}

/// The cases `--cases` selects (all by default) and the selector of those `--series` writes.
/// Neither lists the matrix: a study at the case limit is selected in microseconds.
fn select_cases(
    study: &LoadedStudy,
    cases: Option<&str>,
    series: Option<&str>,
) -> Result<(CaseSet, Selector)> {
    let matrix = Arc::new(CaseMatrix::of(study));
    let filter = match cases {
        Some(f) => CaseFilter::parse(f, "--cases")?,
        None => CaseFilter::all(),
    };
    let mut sel = filter.resolve(&matrix, "--cases")?;
    // An event class that happens at some wind speeds only runs its fault there.
    for class in crate::fatigue::events::EventClass::of(&study.base) {
        if class.wind_speeds_mps.is_some() {
            sel = sel.restricted(&matrix, &class.fault, |v| class.represents(&class.fault, v));
        }
    }
    let selected = CaseSet::select(matrix.clone(), &sel);
    if selected.is_empty() {
        return Err(InputError::new("--cases", "the filter selects no case")
            .help("use `drivelanes check SCENARIO` to list the case ids")
            .into());
    }
    let series_filter = match series {
        Some(f) => CaseFilter::parse(f, "--series")?,
        None => CaseFilter::none(),
    };
    let series = series_filter.resolve(&matrix, "--series")?;
    series_filter.check_within(&selected, "--series", &matrix)?;
    Ok((selected, series))
}

/// The run's plan in steps: duration, transient, series window and decimation, chunking (a
/// whole number of series blocks), wind samples and rainflow decimation.
fn plan_of(b: &Study) -> Plan {
    let dt = b.study.time_step_s;
    let steps = steps_of(b.study.duration_s, dt);
    let series_every = if b.series.sample_rate_hz > 0.0 {
        steps_of(1.0 / b.series.sample_rate_hz, dt).max(1) as u32
    } else {
        1
    };
    let chunk_steps = b.run.chunk_steps.div_ceil(series_every) * series_every;
    let sps = steps_of(1.0 / b.wind.sample_rate_hz, dt) as u32;
    Plan {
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
    }
}

/// A decoupled (`file`) wind model drives the rotor, the generator or both from the file's
/// channels instead of the aerodynamics and the controller.
fn apply_file_drive(model: &WindModel, variants: &mut [VariantModel]) {
    if let WindModel::File {
        drive,
        generator_torque_channel,
        generator_speed_channel,
        speed_tracking,
        ..
    } = model
    {
        for v in variants.iter_mut() {
            if *drive == scenario::FileDrive::Torque {
                v.model.program.header.aero_model = crate::program::RotorAero::Input;
            }
            let h = &mut v.model.program.header;
            if generator_torque_channel.is_some() {
                h.generator_demand = crate::program::GeneratorDemand::Series;
            }
            if generator_speed_channel.is_some() {
                h.generator_demand = crate::program::GeneratorDemand::SpeedTracking;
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
    // Seeds in order: the first without a file is the one to name, found without listing them.
    let m = &study.base.matrix;
    let seeds: Vec<u64> = match &m.seeds {
        scenario::Seeds::List(v) => v.clone(),
        scenario::Seeds::Count(_) => (1..=m.seed_count().min(files.len() as u64 + 1)).collect(),
    };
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
        // Every slot, so that each channel the study names is read and checked.
        decoupled::excitation_from_file(
            &files[*s as usize - 1],
            &ch,
            0.0,
            dt,
            wind_samples,
            crate::program::EXCITATION_CHANNELS,
        )?;
    }
    Ok(files)
}

impl Prepared {
    /// How the written series sample the kernel, in the words `rate shaft` reads back from a
    /// series file's description or metadata: block means of N steps, or every step; and how
    /// the run's own shaft DELs count (every step unless fatigue.rainflow_sample_rate_hz).
    pub fn series_sampling(&self) -> String {
        let dt = self.study.base.study.time_step_s;
        let written = match self.plan.series_every {
            1 => format!("every kernel step of {dt} s"),
            n => format!("block means of {n} steps of {dt} s"),
        };
        let rainflow = match self.plan.rainflow_every {
            1 => "every step".to_string(),
            n => format!("block means of {n} steps"),
        };
        format!("series: {written}; shaft DELs of the run: rainflow of {rainflow}")
    }

    /// One note per variant whose mesh or ripple lines at the rated rotor speed lie above the
    /// series' Nyquist frequency (`written_only`: only where this run writes series): each
    /// line folds onto a lower frequency in the series and its spectra, which mark it
    /// `alias:NAME`.
    pub fn aliasing_notices(&self, written_only: bool) -> Vec<String> {
        if written_only && !self.writes_series() {
            return vec![];
        }
        let fs = 1.0 / (self.plan.series_every as f64 * self.study.base.study.time_step_s);
        let mut out = vec![];
        for v in &self.variants {
            let c = &v.model.program.controller;
            let rpm = c.pitch_ref_speed_radps / v.model.gear_ratio * 30.0 / std::f64::consts::PI;
            let orders = &v.model.ripple.study;
            let lines = crate::reduce::post::aliased_excitations(&v.model, orders, fs, rpm);
            let Some(top) = lines.iter().map(|l| l.1).reduce(f64::max) else {
                continue;
            };
            let list: Vec<String> = lines
                .iter()
                .map(|(name, f, a)| format!("{name} {f:.1} Hz -> {a:.1} Hz"))
                .collect();
            out.push(format!(
                "variant {}: series at {fs:.0} Hz (Nyquist {:.0} Hz) alias the lines above it at the rated rotor speed ({rpm:.2} rpm): {}; the spectra table marks where they fold as alias:NAME; series.sample_rate_hz = {:.0} or more resolves them",
                v.name,
                0.5 * fs,
                list.join(", "),
                (2.0 * top).ceil()
            ));
        }
        out
    }

    /// The plan of one variant's lanes: the study's, with that variant's rainflow channels.
    pub fn plan_for(&self, v: &VariantModel) -> Plan {
        Plan {
            rainflow_channels: v.rainflow.iter().map(|(c, _)| *c as u32).collect(),
            ..self.plan.clone()
        }
    }

    /// Whether the run writes the series of this case.
    pub fn is_series(&self, case: &Case) -> bool {
        self.series.matches(self.cases.matrix(), case)
    }

    /// Whether the run writes any case's series.
    pub fn writes_series(&self) -> bool {
        self.cases.meets(&self.series)
    }

    pub fn variant(&self, name: &str) -> &VariantModel {
        self.variants
            .iter()
            .find(|v| v.name == name)
            .expect("cases name the study's variants")
    }

    /// The model a case runs on: its variant's, with its seed's draws where the study has
    /// uncertain keys.
    pub fn model_of(&self, case: &Case) -> &VariantModel {
        if self.drawn.is_empty() {
            return self.variant(&case.variant);
        }
        let per_seed = self.variants.len();
        // Seed by seed, each seed's variants in the order of `variants`.
        let at = self
            .drawn
            .binary_search_by_key(&case.seed, |v| v.seed.unwrap_or(0))
            .expect("a drawn model for every seed of the run");
        let first = at - at % per_seed;
        self.drawn[first..first + per_seed]
            .iter()
            .find(|v| *v.name == *case.variant)
            .expect("cases name the study's variants")
    }

    /// The models the run's cases run on: the variants', or every seed's with `[uncertain]`.
    pub fn run_models(&self) -> &[VariantModel] {
        if self.drawn.is_empty() {
            &self.variants
        } else {
            &self.drawn
        }
    }

    /// Whether `case` runs on model `v`.
    pub fn runs_on(&self, v: &VariantModel, case: &Case) -> bool {
        *case.variant == *v.name && v.seed.is_none_or(|s| s == case.seed)
    }
}

/// The lifetime weighting of a study: its design life, availability, record length and event
/// classes.
pub fn lifetime_settings(prep: &Prepared) -> LifetimeSettings {
    let b = &prep.study.base;
    LifetimeSettings {
        design_life_years: b.fatigue.design_life_years,
        availability: b.fatigue.availability,
        record_s: b.study.duration_s - b.study.transient_s,
        production_dlc: b.lifetime.production_dlc.clone(),
        events: crate::fatigue::events::EventClass::of(b),
    }
}

/// The cases of shard `index` (1-based) of `count`: the cases dealt in turn in order of falling
/// cost (each case's variant's state count; every case has the same steps), so that no part
/// carries more than one case's cost above another. It depends on the study and the count only.
pub fn shard_cases(prep: &Prepared, index: u32, count: u32) -> CaseSet {
    prep.cases.shard(index, count, |variant| {
        prep.variant(variant).model.program.n_state() as u64
    })
}
