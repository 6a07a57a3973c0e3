//! LaneProgram + lanes -> per-chunk partials. One entry point for every backend: run a batch of
//! lanes for a number of steps, chunk after chunk, handing each lane's partial reductions of each
//! chunk to a sink that merges them in f64.

pub mod cpu;
pub mod gpu;

use crate::program::LaneInput;

/// Floating-point precision of the lanes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    F64,
    F32,
}

impl Precision {
    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
        }
    }
}

/// How a batch is stepped and what is reduced, all in integer steps.
#[derive(Clone, Debug)]
pub struct Plan {
    pub steps: u64,
    pub chunk_steps: u32,
    /// Statistics and LDDs count the steps from here on (the transient before is discarded).
    pub stats_from_step: u64,
    /// Series lanes write the mean of every `series_every` steps in [series_from, series_to).
    pub series_every: u32,
    pub series_from_step: u64,
    pub series_to_step: u64,
    pub steps_per_wind_sample: u32,
    /// Channels whose block means every lane hands the reducer for rainflow counting (shaft
    /// torques), in blocks of `rainflow_every` steps counted from `stats_from_step`.
    pub rainflow_channels: Vec<u32>,
    pub rainflow_every: u32,
}

/// The lanes of one batch: their inputs, initial deviations, wind samples and series flags.
pub struct Lanes<'a> {
    pub inputs: &'a [LaneInput],
    /// n_dof values per lane.
    pub initial_psi: &'a [f64],
    /// Excitation series: `wind_samples` samples per lane, `excitation_channels` values each
    /// (wind speed, rotor torque, generator torque, and any hub loads), at the study's wind
    /// sample rate.
    pub excitation: &'a [f64],
    pub wind_samples: usize,
    /// The program's `LaneProgram::excitation_channels()`.
    pub excitation_channels: usize,
    pub series: &'a [bool],
}

impl Lanes<'_> {
    pub fn len(&self) -> usize {
        self.inputs.len()
    }
    /// Lanes `range` of this batch, for a backend that runs a batch in parts.
    pub fn slice(&self, range: std::ops::Range<usize>, n_dof: usize) -> Lanes<'_> {
        let per_lane = self.wind_samples * self.excitation_channels;
        Lanes {
            inputs: &self.inputs[range.clone()],
            initial_psi: &self.initial_psi[range.start * n_dof..range.end * n_dof],
            excitation: &self.excitation[range.start * per_lane..range.end * per_lane],
            wind_samples: self.wind_samples,
            excitation_channels: self.excitation_channels,
            series: &self.series[range],
        }
    }
    pub fn is_empty(&self) -> bool {
        self.inputs.is_empty()
    }
}

/// One lane's reductions over one chunk, in f64.
#[derive(Debug, Default, Clone)]
pub struct ChunkPartial {
    pub first_step: u64,
    pub steps: u32,
    /// Samples of this chunk inside the statistics window.
    pub count: u64,
    pub mean: Vec<f64>,
    pub m2: Vec<f64>,
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// Steps per LDD bin, all LDDs one after another (underflow and overflow bins included).
    pub ldd_steps: Vec<u64>,
    pub ldd_revolutions: Vec<f64>,
    /// Block means, block-major, channels within a block; the first block's index.
    pub series_first_block: u64,
    pub series: Vec<f64>,
    /// Rainflow block means of this chunk, block-major, the plan's rainflow channels within a
    /// block.
    pub rainflow: Vec<f64>,
    /// Per mesh: steps in counter-flank contact (deflection beyond the backlash on the other
    /// flank), contacts begun, and the step of the first, in this chunk.
    pub contact_steps: Vec<u64>,
    pub contact_events: Vec<u64>,
    pub contact_first_step: Vec<Option<u64>>,
    /// Per guard of the program: the first step of this chunk outside its bounds.
    pub guard_first_step: Vec<Option<u64>>,
    /// The step at which the lane first produced a non-finite value.
    pub diverged_at_step: Option<u64>,
}

/// Receives every lane's partials, chunk by chunk; called from worker threads.
pub trait Sink: Sync {
    fn absorb(&self, lane: usize, partial: &ChunkPartial);
    /// Whether the batch is to be abandoned: the kernels ask before every chunk and return
    /// early when it is, leaving the lanes' results incomplete for the caller to discard.
    fn stopped(&self) -> bool {
        false
    }
}
