//! Hand-made lane programs run through the CPU kernel, for tests that need a model the study
//! files do not make.

use bytemuck::Zeroable;
use drivelanes::program::*;
use drivelanes::reduce::LaneResult;
use drivelanes::solve::{cpu, ChunkPartial, Lanes, Plan, Precision, Sink};
use std::sync::Mutex;

/// Two inertias on one spring, nothing else: a linear oscillator the kernel integrates.
pub fn oscillator(j0: f64, j1: f64, k: f64, dt: f64) -> LaneProgram {
    let mut h = Header::zeroed();
    h.n_dof = 2;
    h.n_spring = 1;
    h.n_channel = 1;
    h.generator_dof = 1;
    h.cq_n_tsr = 2;
    h.cq_n_pitch = 2;
    h.cq_dtsr = 1.0;
    h.cq_dpitch_rad = 1.0;
    h.controller_every = 1;
    h.time_step_s = dt;
    h.rotor_radius_m = 1.0; // air density 0: no aerodynamic torque
    let mut c = Controller::zeroed();
    // A controller that never leaves region 1 (zero torque) and never pitches.
    c.cut_in_speed_radps = 1e9;
    c.region2_start_radps = 2e9;
    c.region2_end_radps = 3e9;
    c.rated_speed_radps = 4e9;
    c.region3_min_pitch_rad = 10.0;
    c.pitch_kk_rad = 1.0;
    c.pitch_ki = 1.0;
    c.pitch_max_rad = 0.0;
    c.sample_period_s = dt;
    LaneProgram {
        header: h,
        controller: c,
        dofs: vec![
            Dof {
                inertia: j0,
                ratio: 1.0,
            },
            Dof {
                inertia: j1,
                ratio: 1.0,
            },
        ],
        springs: vec![Spring::between(0, 1, 1.0, 1.0, k, 0.0)],
        meshes: vec![],
        phase_groups: vec![],
        channels: vec![Channel {
            kind: ChannelKind::SpringLoad,
            index: 0,
            scale: 1.0,
        }],
        ldds: vec![],
        cq_table: vec![0.0; 4],
        electrical: Zeroable::zeroed(),
        unbalances: vec![],
        bearing_loads: vec![],
        ball_bearings: vec![],
        torque_limiters: vec![],
        guards: vec![],
        body_forces: vec![],
        thrusts: vec![],
        gyroscopics: vec![],
        moorings: vec![],
        follows: vec![],
        input_loads: vec![],
        blade_thrusts: vec![],
        torque_reactions: vec![],
    }
}

struct Keep(Vec<Mutex<LaneResult>>);
impl Sink for Keep {
    fn absorb(&self, lane: usize, p: &ChunkPartial) {
        self.0[lane].lock().unwrap().absorb(p);
    }
}

/// Runs lanes of a hand-made program with every step written to the series.
pub fn run_program(
    p: &LaneProgram,
    inputs: &[LaneInput],
    psi: &[f64],
    steps: u64,
    precision: Precision,
) -> Vec<LaneResult> {
    let wind = vec![0.0; inputs.len() * (steps as usize + 2) * p.excitation_channels()];
    let series = vec![true; inputs.len()];
    let lanes = Lanes {
        inputs,
        initial_psi: psi,
        excitation: &wind,
        wind_samples: steps as usize + 2,
        excitation_channels: p.excitation_channels(),
        series: &series,
    };
    let plan = Plan {
        steps,
        chunk_steps: 1000,
        stats_from_step: 0,
        series_every: 1,
        series_from_step: 0,
        series_to_step: steps,
        steps_per_wind_sample: 1,
        rainflow_channels: vec![],
        rainflow_every: 1,
    };
    let keep = Keep(
        (0..inputs.len())
            .map(|_| Mutex::new(LaneResult::default()))
            .collect(),
    );
    cpu::run_batch(p, &lanes, &plan, precision, &keep);
    keep.0
        .into_iter()
        .map(|m| m.into_inner().unwrap())
        .collect()
}
