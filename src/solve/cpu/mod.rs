//! The CPU backend: fixed-step RK4 over blocks of lanes laid out structure-of-arrays, so that
//! every operation is a loop over the lanes of a block that the compiler vectorises, the way a GPU
//! warp runs one instruction for many lanes. The laws (program::laws) run on `Blk`, a block of
//! lanes; the controller and the event windows run lane by lane. Blocks run in parallel with
//! rayon; a lane's arithmetic never depends on which block or thread it runs in, so results are
//! bit-identical whatever the thread count or batch size.

// Index loops over lanes and rows are the point here: they are the vector lanes of a block.
#![allow(clippy::needless_range_loop)]

mod blk;

use blk::AVX2_LANES;
pub use blk::{block_width, Blk, BlkMask, Isa};

use super::{ChunkPartial, Lanes, Plan, Precision, Sink};
use crate::program::lane::Lane;
use crate::program::laws::{
    connect_step_at_speed, controller_step, cq_feather_taper, event_factors,
    event_factors_fixed_until, stopped, Command, ControllerState, EventWindows, Held, Laws,
};
use crate::program::real::Real;
use crate::program::*;
use blk::splat;
use rayon::prelude::*;

/// The program's laws on blocks of lanes, with what the frame around them reads.
struct Kernel<R: Real, const N: usize> {
    laws: Laws<Blk<R, N>>,
    group_phase0: Vec<R>,
    h_ratio_gen: f64,
    channels: Vec<Channel>,
    ldd_bins: Vec<LddBins<R, N>>,
    /// Bins of all LDDs, each LDD's underflow and overflow bins included.
    n_ldd_bins: usize,
    /// Each guard's channel and bounds in the lanes' precision.
    guards: Vec<(usize, R, R)>,
}

/// An LDD's binning constants in the lanes' precision, rounded once from the program's f64.
struct LddBins<R, const N: usize> {
    channel: usize,
    lo: Blk<R, N>,
    inv_width: Blk<R, N>,
    /// The overflow bin's index, in the lanes' precision: underflow is bin 0, the LDD's own
    /// bins 1 to n_bins.
    top: Blk<R, N>,
    speed_dofs: [usize; 2],
    coef: [Blk<R, N>; 2],
    /// Where its bins start among all LDDs' bins, and how many there are.
    offset: usize,
    len: usize,
}

impl<R: Real, const N: usize> Kernel<R, N> {
    fn new(p: &LaneProgram) -> Self {
        let f = |x: f64| splat(R::from_f64(x));
        let mut n_ldd_bins = 0;
        let ldd_bins = p
            .ldds
            .iter()
            .map(|l| {
                let len = l.n_bins as usize + 2;
                n_ldd_bins += len;
                LddBins {
                    channel: l.channel as usize,
                    lo: f(l.lo),
                    inv_width: f(1.0 / l.width),
                    top: f(l.n_bins as f64 + 1.0),
                    speed_dofs: l.speed_dofs.map(|d| d as usize),
                    coef: l.speed_coef.map(f),
                    offset: n_ldd_bins - len,
                    len,
                }
            })
            .collect();
        Kernel {
            laws: Laws::new(p),
            h_ratio_gen: p.dofs[p.header.generator_dof as usize].ratio,
            group_phase0: p
                .phase_groups
                .iter()
                .map(|g| R::from_f64(g.initial_phase_rad))
                .collect(),
            channels: p.channels.clone(),
            ldd_bins,
            n_ldd_bins,
            guards: p
                .guards
                .iter()
                .map(|g| (g.channel as usize, R::from_f64(g.lo), R::from_f64(g.hi)))
                .collect(),
        }
    }
}

/// The lanes of a run of blocks as one flat slice, so that whole-state updates vectorise.
#[inline(always)]
fn flat<R, const N: usize>(v: &[Blk<R, N>]) -> &[R] {
    // SAFETY: Blk is a transparent wrapper of [R; N], so n blocks are n * N values.
    unsafe { std::slice::from_raw_parts(v.as_ptr() as *const R, v.len() * N) }
}

#[inline(always)]
fn flat_mut<R, const N: usize>(v: &mut [Blk<R, N>]) -> &mut [R] {
    // SAFETY: as in `flat`, and the borrow is unique.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr() as *mut R, v.len() * N) }
}

/// out = x + h k, over the whole state, written over flat slices so that it vectorises.
#[inline(always)]
fn axpy<R: Real, const N: usize>(out: &mut [Blk<R, N>], x: &[Blk<R, N>], h: R, k: &[Blk<R, N>]) {
    for ((o, x), k) in flat_mut(out).iter_mut().zip(flat(x)).zip(flat(k)) {
        *o = *x + h * *k;
    }
}

/// x += h/6 (k1 + 2 (k2 + k3) + k4).
#[inline(always)]
fn rk4_combine<R: Real, const N: usize>(x: &mut [Blk<R, N>], sixth_h: R, k: [&[Blk<R, N>]; 4]) {
    let two = R::from_f64(2.0);
    let [k1, k2, k3, k4] = k.map(|k| flat(k));
    for ((((x, a), b), c), d) in flat_mut(x).iter_mut().zip(k1).zip(k2).zip(k3).zip(k4) {
        *x += sixth_h * (*a + two * (*b + *c) + *d);
    }
}

/// The excitation a share `u` of the way from one wind sample to the next, into `out`. A
/// function, not a closure: called three times a step, the closure was compiled apart from the
/// step loop, without its instruction set, and handed its results back through memory. `e0`
/// and `e1` hold the program's channels (three without hub loads); `out`'s slots beyond them
/// keep the zeros they were made with, and `out` lives across steps, so that a step neither
/// clears nor copies the eight-slot array.
#[inline(always)]
fn lerp_into<R: Real, const N: usize>(
    out: &mut [Blk<R, N>; EXCITATION_CHANNELS],
    e0: &[Blk<R, N>],
    e1: &[Blk<R, N>],
    u: R,
) {
    for ((o, a), b) in out.iter_mut().zip(e0).zip(e1) {
        for l in 0..N {
            o[l] = a[l] + u * (b[l] - a[l]);
        }
    }
}

/// Whether a flag is set in any lane of a block: one branch-free test of the whole block.
#[inline(always)]
fn any_lane<R: Real, const N: usize>(flags: &[R::Count; N]) -> bool {
    flags.iter().fold(R::count(false), |a, &f| a | f) != R::count(false)
}

/// One block's lanes and everything they accumulate.
struct Block<R: Real, const N: usize> {
    lanes: Vec<usize>,
    x: Vec<Blk<R, N>>,
    ctl: Vec<ControllerState<R>>,
    held: Held<Blk<R, N>>,
    /// `excitation_channels` values per wind sample.
    excitation: Vec<Blk<R, N>>,
    excitation_channels: usize,
    series: [bool; N],
    diverged: [Option<u64>; N],
    /// Lanes of the block that have not diverged.
    alive: usize,
    /// Reference (rotor) speed at the start of the current chunk, kept in f64: a single-precision
    /// speed near 1.3 rad/s has an ulp of 1.2e-7 rad/s, larger than the 1e-8 rad/s a step adds,
    /// so the kernel integrates only the change within a chunk and the block re-bases here.
    rotor_speed: [f64; N],
    /// Each lane's event windows and feathering rate (padding lanes repeat the last lane's).
    events: [EventWindows<R>; N],
    feather_rate: [R; N],
    /// The step from which the held event factors may change (`event_factors_fixed_until`).
    factors_until: u64,
    /// Per mesh and lane: 1 where in counter-flank contact at the last step.
    in_contact: Vec<[R::Count; N]>,
    /// Whether any lane of the block was in counter-flank contact at the last step.
    any_in_contact: bool,
}

/// A block's step loop compiled for one instruction set.
type BlockRunner<R, const N: usize> = unsafe fn(&Kernel<R, N>, &mut Block<R, N>, &Plan, &dyn Sink);

/// Runs a batch on the CPU with the widest instruction set the CPU has and blocks of
/// `block_width` lanes (fewer for a batch that would leave threads without a block), on the
/// current rayon pool.
pub fn run_batch(
    program: &LaneProgram,
    lanes: &Lanes,
    plan: &Plan,
    precision: Precision,
    sink: &dyn Sink,
) {
    // Each arm pairs a width with the instruction set it is sized for (`block_width`), so that
    // only these seven copies of the step loop are compiled.
    #[cfg(target_arch = "x86_64")]
    match (precision, Isa::detect()) {
        (Precision::F64, Isa::Avx512) => {
            return run_blocks::<f64, 16>(program, lanes, plan, sink, run_block_avx512)
        }
        (Precision::F32, Isa::Avx512) => {
            return run_blocks::<f32, 32>(program, lanes, plan, sink, run_block_avx512)
        }
        (Precision::F64, Isa::Avx2) => {
            // A batch too small to give every thread a block of the wide width runs in blocks
            // of two registers instead: the same bits (tests/cpu_blocks.rs), more blocks.
            return if lanes.len() >= AVX2_LANES * rayon::current_num_threads() {
                run_blocks::<f64, AVX2_LANES>(program, lanes, plan, sink, run_block_avx2)
            } else {
                run_blocks::<f64, 8>(program, lanes, plan, sink, run_block_avx2)
            };
        }
        (Precision::F32, Isa::Avx2) => {
            return run_blocks::<f32, AVX2_LANES>(program, lanes, plan, sink, run_block_avx2)
        }
        (_, Isa::Portable) => {}
    }
    match precision {
        Precision::F64 => run_blocks::<f64, 4>(program, lanes, plan, sink, run_block_portable),
        Precision::F32 => run_blocks::<f32, 8>(program, lanes, plan, sink, run_block_portable),
    }
}

/// The batch in blocks of `N` lanes of any `Real`, compiled for the target's baseline
/// instruction set: for tests that compare widths and benchmarks that count operations with an
/// instrumented `Real`.
pub fn run_width<R: Real, const N: usize>(
    program: &LaneProgram,
    lanes: &Lanes,
    plan: &Plan,
    sink: &dyn Sink,
) {
    run_blocks::<R, N>(program, lanes, plan, sink, run_block_portable);
}

fn run_blocks<R: Real, const N: usize>(
    program: &LaneProgram,
    lanes: &Lanes,
    plan: &Plan,
    sink: &dyn Sink,
    runner: BlockRunner<R, N>,
) {
    let k = Kernel::<R, N>::new(program);
    let n_blocks = lanes.len().div_ceil(N);
    (0..n_blocks).into_par_iter().for_each(|b| {
        let members: Vec<usize> = (b * N..((b + 1) * N).min(lanes.len())).collect();
        let mut block = make_block(&k, lanes, members);
        // SAFETY: a runner compiled for an instruction set is only passed (run_batch) after
        // the CPU was checked for it.
        unsafe { runner(&k, &mut block, plan, sink) };
    });
}

fn make_block<R: Real, const N: usize>(
    k: &Kernel<R, N>,
    lanes: &Lanes,
    members: Vec<usize>,
) -> Block<R, N> {
    let f = R::from_f64;
    let lay = k.laws.layout;
    let n = lay.n_dof;
    // Padding lanes repeat the last real lane so that they compute valid numbers; they report nothing.
    let src = |l: usize| members[l.min(members.len() - 1)];
    let mut x = vec![splat(R::zero()); k.laws.n_state()];
    let mut ctl = vec![ControllerState::default(); N];
    let n_h = k.laws.n_ripple();
    let mut rotor_speed = [0.0; N];
    let mut held = Held {
        torque: splat(R::zero()),
        pitch: splat(R::zero()),
        cq_taper: splat(R::from_f64(1.0)),
        ripple_cos: vec![splat(R::zero()); n_h],
        ripple_sin: vec![splat(R::zero()); n_h],
        ripple_ref_inv: splat(R::zero()),
        rotor_speed_base: splat(R::zero()),
        connection: splat(R::from_f64(1.0)),
        voltage: splat(R::from_f64(1.0)),
        brake: splat(R::zero()),
    };
    let mut events = [window_of::<R>(&LaneInput::no_events()); N];
    let mut feather_rate = [R::zero(); N];
    let ne = lanes.excitation_channels;
    let mut excitation = vec![splat(R::zero()); lanes.wind_samples * ne];
    let mut series = [false; N];
    for l in 0..N {
        let lane = src(l);
        let inp = &lanes.inputs[lane];
        for i in 0..n {
            x[lay.psi(i)][l] = f(lanes.initial_psi[lane * n + i]);
        }
        x[lay.reference_speed()][l] = R::zero();
        rotor_speed[l] = inp.rotor_speed_radps;
        for (gi, &phase0) in k.group_phase0.iter().enumerate() {
            x[lay.phase(gi)][l] = phase0;
        }
        x[lay.electrical_angle()][l] = f(inp.electrical_angle_rad);
        for j in 0..k.laws.layout.n_electrical {
            x[lay.electrical(j)][l] = f(inp.electrical_state[j]);
        }
        events[l] = window_of(inp);
        feather_rate[l] = f(inp.feather_rate_radps);
        let gen_speed = k.h_ratio_gen * inp.rotor_speed_radps;
        let gen_ref = k.laws.ratio(k.laws.h.generator_dof as usize) * f(inp.rotor_speed_radps);
        ctl[l] = ControllerState {
            error_prev: R::zero(),
            speed_filtered_dev: f(gen_speed - gen_ref.to_f64()),
            torque_nm: f(inp.generator_torque_nm),
            pitch_rad: f(inp.pitch_rad),
            speed_error_integral: f(inp.pitch_integral),
        };
        held.torque[l] = ctl[l].torque_nm;
        held.pitch[l] = ctl[l].pitch_rad;
        held.cq_taper[l] = cq_feather_taper(&k.laws.h, held.pitch[l]);
        for j in 0..n_h {
            held.ripple_cos[j][l] = f(inp.ripple_cos_nm[j]);
            held.ripple_sin[j][l] = f(inp.ripple_sin_nm[j]);
        }
        held.ripple_ref_inv[l] = if inp.ripple_reference_torque_nm > 0.0 {
            f(1.0 / inp.ripple_reference_torque_nm)
        } else {
            R::zero()
        };
        let from = lane * lanes.wind_samples * ne;
        for (e, &v) in excitation.iter_mut().zip(&lanes.excitation[from..]) {
            e[l] = f(v);
        }
        series[l] = l < members.len() && lanes.series[lane];
    }
    Block {
        lanes: members,
        x,
        ctl,
        held,
        excitation,
        excitation_channels: ne,
        series,
        diverged: [None; N],
        alive: N,
        rotor_speed,
        events,
        feather_rate,
        factors_until: 0,
        in_contact: vec![[R::count(false); N]; k.laws.n_mesh()],
        any_in_contact: false,
    }
}

/// A lane's event windows in whole steps, as the event law reads them.
fn window_of<R: Real>(e: &LaneInput) -> EventWindows<R> {
    EventWindows {
        dip_start: e.dip_start_step as u64,
        dip_end: e.dip_end_step as u64,
        disconnect: e.disconnect_step as u64,
        estop: e.estop_step as u64,
        connect: e.connect_step as u64,
        connect_ramp: e.connect_ramp_steps as u64,
        brake_ramp: e.brake_ramp_steps as u64,
        dip_voltage: R::from_f64(e.dip_voltage),
        connect_speed: R::from_f64(e.connect_speed_radps),
    }
}

/// The step loop as the target's baseline compiles it. `unsafe` only to share the runners' type.
unsafe fn run_block_portable<R: Real, const N: usize>(
    k: &Kernel<R, N>,
    block: &mut Block<R, N>,
    plan: &Plan,
    sink: &dyn Sink,
) {
    run_block(k, block, plan, sink);
}

// The same portable step loop compiled with wider vectors; Rust never contracts a * b + c to
// an FMA, so the results are those of the portable loop.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn run_block_avx512<R: Real, const N: usize>(
    k: &Kernel<R, N>,
    block: &mut Block<R, N>,
    plan: &Plan,
    sink: &dyn Sink,
) {
    run_block(k, block, plan, sink);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_block_avx2<R: Real, const N: usize>(
    k: &Kernel<R, N>,
    block: &mut Block<R, N>,
    plan: &Plan,
    sink: &dyn Sink,
) {
    run_block(k, block, plan, sink);
}

/// Per-block accumulators of one chunk, in the lanes' precision (chunk-local, merged in f64 by the sink).
struct ChunkAcc<R: Real, const N: usize> {
    count: [u64; N],
    mean: Vec<Blk<R, N>>,
    m2: Vec<Blk<R, N>>,
    min: Vec<Blk<R, N>>,
    max: Vec<Blk<R, N>>,
    /// The next step's extremes while every lane is alive.
    min_next: Vec<Blk<R, N>>,
    max_next: Vec<Blk<R, N>>,
    ldd_steps: Vec<[u32; N]>,
    ldd_revs: Vec<Blk<R, N>>,
    /// Per LDD, each lane's current bin (bin 0 at a chunk's start) with that bin's count and
    /// revolutions held here instead of in `ldd_steps` and `ldd_revs` until the lane leaves it.
    ldd_bin: Vec<Blk<R, N>>,
    /// The held count less the chunk's steps so far (wrapping): the count after the chunk's
    /// first t steps is this plus t, so a step where every lane lives and stays in its bin
    /// costs nothing to count. A diverged lane's falls by one at each step it does not count.
    ldd_bin_steps: Vec<[u32; N]>,
    ldd_bin_revs: Vec<Blk<R, N>>,
    series_sum: Vec<Blk<R, N>>,
    series: Vec<Vec<R>>,
    rainflow_sum: Vec<Blk<R, N>>,
    rainflow: Vec<Vec<R>>,
    contact_steps: Vec<[R::Count; N]>,
    contact_events: Vec<[R::Count; N]>,
    contact_first: Vec<[Option<u64>; N]>,
    guard_first: Vec<[Option<u64>; N]>,
}

#[inline(always)]
fn run_block<R: Real, const N: usize>(
    k: &Kernel<R, N>,
    block: &mut Block<R, N>,
    plan: &Plan,
    sink: &dyn Sink,
) {
    let f = R::from_f64;
    let ns = k.laws.n_state();
    let nc = k.channels.len();
    let dt = f(k.laws.h.time_step_s);
    let half_dt = f(0.5 * k.laws.h.time_step_s);
    let sixth_dt = f(k.laws.h.time_step_s / 6.0);
    let rev_per_rad_step: Blk<R, N> = splat(f(k.laws.h.time_step_s / std::f64::consts::TAU));
    let two_pi = f(std::f64::consts::TAU);
    let inv_two_pi = f(1.0 / std::f64::consts::TAU);
    let lay = k.laws.layout;
    let gen = k.laws.h.generator_dof as usize;
    let ratio_gen = k.laws.ratio(gen);
    let sps = plan.steps_per_wind_sample as u64;
    let inv_sps = f(1.0 / sps as f64);
    let n_ldd_bins = k.n_ldd_bins;
    let n_mesh = k.laws.n_mesh();
    let mut scratch = k.laws.scratch();
    let mut rec = k.laws.record();
    let mut dummy = k.laws.record();
    let zero = splat(R::zero());
    let one = splat(R::one());
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![zero; ns],
        vec![zero; ns],
        vec![zero; ns],
        vec![zero; ns],
        vec![zero; ns],
    );
    let mut values = vec![zero; nc];
    let (mut wa, mut wb, mut wc) = (
        [zero; EXCITATION_CHANNELS],
        [zero; EXCITATION_CHANNELS],
        [zero; EXCITATION_CHANNELS],
    );
    let mut contact_starts = vec![[R::count(false); N]; n_mesh];
    let mut acc = ChunkAcc {
        count: [0; N],
        mean: vec![zero; nc],
        m2: vec![zero; nc],
        min: vec![zero; nc],
        max: vec![zero; nc],
        min_next: vec![zero; nc],
        max_next: vec![zero; nc],
        ldd_steps: vec![[0; N]; n_ldd_bins],
        ldd_revs: vec![zero; n_ldd_bins],
        ldd_bin: vec![zero; k.ldd_bins.len()],
        ldd_bin_steps: vec![[0; N]; k.ldd_bins.len()],
        ldd_bin_revs: vec![zero; k.ldd_bins.len()],
        series_sum: vec![zero; nc],
        series: vec![Vec::new(); N],
        rainflow_sum: vec![zero; plan.rainflow_channels.len()],
        rainflow: vec![Vec::new(); N],
        contact_steps: vec![[R::count(false); N]; n_mesh],
        contact_events: vec![[R::count(false); N]; n_mesh],
        contact_first: vec![[None; N]; n_mesh],
        guard_first: vec![[None; N]; k.guards.len()],
    };
    let rf_every = plan.rainflow_every.max(1) as u64;
    let inv_rf_every = f(1.0 / rf_every as f64);
    let every = plan.series_every.max(1) as u64;
    let mut partial = ChunkPartial::default();
    let mut step = 0u64;
    while step < plan.steps {
        if sink.stopped() {
            // Abandoned at a chunk: the caller discards the batch and computes it again.
            return;
        }
        let chunk_end = (step + plan.chunk_steps as u64).min(plan.steps);
        let chunk_first = step;
        for c in 0..nc {
            acc.mean[c] = zero;
            acc.m2[c] = zero;
            acc.min[c] = splat(f(f64::INFINITY));
            acc.max[c] = splat(f(f64::NEG_INFINITY));
        }
        acc.count = [0; N];
        for b in acc.ldd_steps.iter_mut() {
            *b = [0; N];
        }
        for r in acc.ldd_revs.iter_mut() {
            *r = zero;
        }
        // The chunk's steps before the first that counts (all of them where none does).
        let uncounted = (plan.stats_from_step.clamp(chunk_first, chunk_end) - chunk_first) as u32;
        for j in 0..k.ldd_bins.len() {
            acc.ldd_bin[j] = zero;
            acc.ldd_bin_steps[j] = [0u32.wrapping_sub(uncounted); N];
            acc.ldd_bin_revs[j] = zero;
        }
        for s in acc.series.iter_mut() {
            s.clear();
        }
        for s in acc.rainflow.iter_mut() {
            s.clear();
        }
        for m in 0..n_mesh {
            acc.contact_steps[m] = [R::count(false); N];
            acc.contact_events[m] = [R::count(false); N];
            acc.contact_first[m] = [None; N];
        }
        for g in acc.guard_first.iter_mut() {
            *g = [None; N];
        }
        let series_first_block = step.max(plan.series_from_step).div_ceil(every);
        for l in 0..N {
            block.held.rotor_speed_base[l] = f(block.rotor_speed[l]);
        }
        while step < chunk_end {
            if step.is_multiple_of(k.laws.h.controller_every as u64) {
                for l in 0..N {
                    // Measured against the rigid generator speed of the chunk's base: both
                    // parts of the deviation are small, so f32 keeps its digits.
                    let command = if k.laws.h.generator_demand == GeneratorDemand::SpeedTracking {
                        // Speed tracking: the reference at this step from the lane's series.
                        let i = (step / sps) as usize;
                        let u = f((step % sps) as f64) * inv_sps;
                        let ne = block.excitation_channels;
                        let (e0, e1) = (
                            block.excitation[i * ne + 2][l],
                            block.excitation[(i + 1) * ne + 2][l],
                        );
                        Command::Track(e0 + u * (e1 - e0))
                    } else {
                        Command::Baseline
                    };
                    let gen_ref = ratio_gen * block.held.rotor_speed_base[l];
                    let dev = ratio_gen * block.x[lay.reference_speed()][l]
                        + block.x[lay.psi_rate(gen)][l];
                    let stop = stopped(&block.events[l], step);
                    block.ctl[l] = controller_step(
                        &k.laws.ctl,
                        block.ctl[l],
                        command,
                        stop,
                        block.feather_rate[l],
                        dev,
                        gen_ref,
                    );
                    block.held.torque[l] = block.ctl[l].torque_nm;
                    block.held.pitch[l] = block.ctl[l].pitch_rad;
                    block.held.cq_taper[l] = cq_feather_taper(&k.laws.h, block.held.pitch[l]);
                }
            }
            if k.laws.h.connect_on_speed == 1 {
                for l in 0..N {
                    // The generator's speed as the controller measures it.
                    let speed = ratio_gen * block.x[lay.reference_speed()][l]
                        + block.x[lay.psi_rate(gen)][l]
                        + ratio_gen * block.held.rotor_speed_base[l];
                    block.events[l].connect = connect_step_at_speed(&block.events[l], step, speed);
                }
            }
            if step >= block.factors_until {
                let mut until = u64::MAX;
                for l in 0..N {
                    let e = event_factors(&block.events[l], step);
                    block.held.connection[l] = e.connection;
                    block.held.voltage[l] = e.voltage;
                    block.held.brake[l] = e.brake;
                    until = until.min(event_factors_fixed_until(&block.events[l], step));
                }
                block.factors_until = if k.laws.h.connect_on_speed == 1 {
                    step + 1
                } else {
                    until
                };
            }
            // Excitation at the stage times t_n, t_n + dt/2 and t_n + dt, from the integer step count.
            let i = (step / sps) as usize;
            let r = f((step % sps) as f64);
            let ne = block.excitation_channels;
            let (e0, e1) = (
                &block.excitation[i * ne..(i + 1) * ne],
                &block.excitation[(i + 1) * ne..(i + 2) * ne],
            );
            lerp_into(&mut wa, e0, e1, r * inv_sps);
            lerp_into(&mut wb, e0, e1, (r + f(0.5)) * inv_sps);
            lerp_into(&mut wc, e0, e1, (r + f(1.0)) * inv_sps);
            let laws = &k.laws;
            laws.rhs::<true>(&block.x, &mut k1, &wa, &block.held, &mut scratch, &mut rec);
            axpy(&mut tmp, &block.x, half_dt, &k1);
            laws.rhs::<false>(&tmp, &mut k2, &wb, &block.held, &mut scratch, &mut dummy);
            axpy(&mut tmp, &block.x, half_dt, &k2);
            laws.rhs::<false>(&tmp, &mut k3, &wb, &block.held, &mut scratch, &mut dummy);
            axpy(&mut tmp, &block.x, dt, &k3);
            laws.rhs::<false>(&tmp, &mut k4, &wc, &block.held, &mut scratch, &mut dummy);
            rk4_combine(&mut block.x, sixth_dt, [&k1, &k2, &k3, &k4]);
            // Phases stay wrapped in [0, 2 pi) so that f32 keeps their digits.
            for s in lay.wrapped_angles() {
                for l in 0..N {
                    let p = block.x[s][l];
                    block.x[s][l] = p - two_pi * (p * inv_two_pi).floor();
                }
            }

            // Reductions of the values at t_n (recorded in the first stage).
            let mut sum: Blk<R, N> = splat(R::zero());
            for (c, ch) in k.channels.iter().enumerate() {
                values[c] = k.laws.channel(ch, &rec, &block.held);
                for l in 0..N {
                    sum[l] += values[c][l];
                }
            }
            // A non-finite value anywhere makes the sum non-finite: one test of the block per
            // step, branch-free, and lane by lane only where it fails.
            let mut non_finite = false;
            for l in 0..N {
                non_finite |= !sum[l].is_finite();
            }
            if non_finite {
                for l in 0..N {
                    if block.diverged[l].is_none() && !sum[l].is_finite() {
                        block.diverged[l] = Some(step);
                        block.alive -= 1;
                    }
                }
            }
            if step >= plan.stats_from_step {
                if block.alive == N {
                    // Every lane has counted every step of the chunk: one count, one division,
                    // in the lanes' precision as the GPU kernel computes it.
                    for l in 0..N {
                        acc.count[l] += 1;
                    }
                    let inv: Blk<R, N> = splat(f(1.0) / f(acc.count[0] as f64));
                    // Whole blocks by value, as the laws are written: the same operations in
                    // the same order as lane by lane, and the compiler sees no aliasing.
                    for c in 0..nc {
                        let v = values[c];
                        let d = v - acc.mean[c];
                        let mean = acc.mean[c] + d * inv;
                        acc.m2[c] = acc.m2[c] + d * (v - mean);
                        acc.mean[c] = mean;
                        // Into the other buffer: written in place, the select that keeps the old
                        // value becomes a masked store, which is slow.
                        acc.min_next[c] = acc.min[c].min(v);
                        acc.max_next[c] = acc.max[c].max(v);
                    }
                    std::mem::swap(&mut acc.min, &mut acc.min_next);
                    std::mem::swap(&mut acc.max, &mut acc.max_next);
                } else {
                    let mut inv = [R::zero(); N];
                    for l in 0..N {
                        if block.diverged[l].is_none() {
                            acc.count[l] += 1;
                        }
                        inv[l] = f(1.0) / f(acc.count[l].max(1) as f64);
                    }
                    for c in 0..nc {
                        for l in 0..N {
                            if block.diverged[l].is_some() {
                                continue;
                            }
                            let v = values[c][l];
                            let d = v - acc.mean[c][l];
                            acc.mean[c][l] += d * inv[l];
                            acc.m2[c][l] += d * (v - acc.mean[c][l]);
                            acc.min[c][l] = acc.min[c][l].min(v);
                            acc.max[c][l] = acc.max[c][l].max(v);
                        }
                    }
                }
                for (j, b) in k.ldd_bins.iter().enumerate() {
                    // Bin 0 holds what lies below the range, the last bin what lies above.
                    let pos = ((values[b.channel] - b.lo) * b.inv_width + one).floor();
                    let revs = (b.coef[0] * rec.omega[b.speed_dofs[0]]
                        + b.coef[1] * rec.omega[b.speed_dofs[1]])
                        .abs()
                        * rev_per_rad_step;
                    // Clamped to those bins as the GPU does, `pos.max(0).min(top)` with the
                    // select's NaN to 0, on the whole block.
                    let bin = pos.max(zero).min(b.top);
                    let (held_bin, held_steps, held_revs) = (
                        &mut acc.ldd_bin[j],
                        &mut acc.ldd_bin_steps[j],
                        &mut acc.ldd_bin_revs[j],
                    );
                    // A channel moves little in one step: every lane is usually in the bin it
                    // was in, and the step's revolutions are added on the whole block while its
                    // count is implied by the chunk's step. The held count and revolutions are
                    // the bin's own, so the additions are those of counting into the bins
                    // directly; a lane that enters another bin hands the held values back and
                    // takes up the new bin's first.
                    let mut moved = false;
                    for l in 0..N {
                        moved |= bin[l] != held_bin[l];
                    }
                    // In registers, not through the references: the compiler cannot rule out
                    // that those overlap each other or the bins, and would add lane by lane in
                    // memory.
                    let mut turned = *held_revs;
                    if moved {
                        // Every lane hands its held values back and takes up its bin's, moved
                        // or not (a lane that stayed reads back what it wrote): no branch per
                        // lane. A diverged lane's bin may move, but it counts nothing more.
                        let (steps, revolutions) = (
                            &mut acc.ldd_steps[b.offset..][..b.len],
                            &mut acc.ldd_revs[b.offset..][..b.len],
                        );
                        let (mut from, mut to) = ([0i32; N], [0i32; N]);
                        for l in 0..N {
                            // SAFETY: both are whole numbers within [0, top], inside i32.
                            from[l] = unsafe { held_bin[l].to_f64().to_int_unchecked::<i32>() };
                            to[l] = unsafe { bin[l].to_f64().to_int_unchecked::<i32>() };
                        }
                        let t = (step - chunk_first) as u32;
                        let mut counted = *held_steps;
                        for l in 0..N {
                            let (from, to) = (from[l] as usize, to[l] as usize);
                            // SAFETY: both bins are clamped to [0, top], and top = len - 1.
                            unsafe {
                                steps.get_unchecked_mut(from)[l] = counted[l].wrapping_add(t);
                                revolutions.get_unchecked_mut(from)[l] = turned[l];
                                counted[l] = steps.get_unchecked(to)[l].wrapping_sub(t);
                                turned[l] = revolutions.get_unchecked(to)[l];
                            }
                        }
                        *held_steps = counted;
                        *held_bin = bin;
                    }
                    // The step counted in the bin each lane now holds.
                    if block.alive == N {
                        turned = turned + revs;
                    } else {
                        for l in 0..N {
                            if block.diverged[l].is_none() {
                                turned[l] += revs[l];
                            } else {
                                held_steps[l] = held_steps[l].wrapping_sub(1);
                            }
                        }
                    }
                    *held_revs = turned;
                }
            }
            // Physical bounds, over every step: a stop or a start-up leaves them as readily as
            // the window does. `!(inside)` also catches NaN.
            // One branch-free test of every guard on the block first: the least margin to a
            // bound over the guards, in the lanes' precision (a rounded difference of two floats
            // has the sign of the exact one, so it is negative exactly where a bound is passed;
            // comparisons to a `bool` per lane compile to packs down to bytes), and the values'
            // finite test for NaN and infinities. The rare lane outside is recorded after,
            // guard by guard.
            let mut margin: Blk<R, N> = splat(f(f64::INFINITY));
            for &(c, lo, hi) in k.guards.iter() {
                let v = values[c];
                margin = margin.min(v - splat(lo)).min(splat(hi) - v);
            }
            let mut outside = non_finite;
            for l in 0..N {
                outside |= margin[l] < R::zero();
            }
            if outside {
                for (gi, &(c, lo, hi)) in k.guards.iter().enumerate() {
                    let v = &values[c];
                    for l in 0..N {
                        if !(v[l] >= lo && v[l] <= hi) {
                            acc.guard_first[gi][l].get_or_insert(step);
                        }
                    }
                }
            }
            // Counter-flank contact, over every step: start-ups and stops matter from t = 0.
            // Where no lane was in contact at the last step and none is now, which is nearly
            // every step, nothing is counted: one test of the block over every mesh. Otherwise
            // counted branch-free in lane-width integers, with one test of the block for a
            // start over every mesh; the first contact's step lane by lane where one starts.
            let mut touching = block.any_in_contact;
            if !touching {
                let mut contact = [R::count(false); N];
                for over in rec.over.iter() {
                    for l in 0..N {
                        contact[l] |= R::count(over[l] < R::zero());
                    }
                }
                touching = any_lane::<R, N>(&contact);
            }
            if touching {
                let mut any_start = [R::count(false); N];
                let mut any_inside = [R::count(false); N];
                for (mi, over) in rec.over.iter().enumerate() {
                    let (steps, events, inside, starts) = (
                        &mut acc.contact_steps[mi],
                        &mut acc.contact_events[mi],
                        &mut block.in_contact[mi],
                        &mut contact_starts[mi],
                    );
                    for l in 0..N {
                        let contact = R::count(over[l] < R::zero());
                        starts[l] = contact & !inside[l];
                        any_start[l] |= starts[l];
                        any_inside[l] |= contact;
                        steps[l] += contact;
                        events[l] += starts[l];
                        inside[l] = contact;
                    }
                }
                block.any_in_contact = any_lane::<R, N>(&any_inside);
                if any_lane::<R, N>(&any_start) {
                    for (mi, starts) in contact_starts.iter().enumerate() {
                        for l in 0..N {
                            if starts[l] != R::count(false) {
                                acc.contact_first[mi][l].get_or_insert(step);
                            }
                        }
                    }
                }
            }
            if step >= plan.stats_from_step && !plan.rainflow_channels.is_empty() {
                // Every lane, diverged ones included: the reducer drops a lane's count at its
                // first non-finite block.
                for (j, &c) in plan.rainflow_channels.iter().enumerate() {
                    for l in 0..N {
                        acc.rainflow_sum[j][l] += values[c as usize][l];
                    }
                }
                if (step + 1 - plan.stats_from_step).is_multiple_of(rf_every) {
                    for l in 0..N {
                        for j in 0..plan.rainflow_channels.len() {
                            acc.rainflow[l].push(acc.rainflow_sum[j][l] * inv_rf_every);
                        }
                    }
                    for j in 0..plan.rainflow_channels.len() {
                        acc.rainflow_sum[j] = zero;
                    }
                }
            }
            if step >= plan.series_from_step && step < plan.series_to_step {
                for l in 0..N {
                    if !block.series[l] {
                        continue;
                    }
                    for c in 0..nc {
                        acc.series_sum[c][l] += values[c][l];
                    }
                }
                if (step + 1).is_multiple_of(every) {
                    let inv = f(1.0 / every as f64);
                    for l in 0..N {
                        if block.series[l] {
                            for c in 0..nc {
                                acc.series[l].push(acc.series_sum[c][l] * inv);
                            }
                        }
                    }
                    for c in 0..nc {
                        acc.series_sum[c] = zero;
                    }
                }
            }
            step += 1;
        }
        for l in 0..N {
            block.rotor_speed[l] = block.held.rotor_speed_base[l].to_f64()
                + block.x[lay.reference_speed()][l].to_f64();
            block.x[lay.reference_speed()][l] = R::zero();
            // The controller's filter is a deviation from the base's generator speed: it moves
            // with the base.
            let old_ref = ratio_gen * block.held.rotor_speed_base[l];
            let new_ref = ratio_gen * f(block.rotor_speed[l]);
            block.ctl[l].speed_filtered_dev -= new_ref - old_ref;
        }
        // The held bins back into the bins.
        let chunk_steps = (chunk_end - chunk_first) as u32;
        for (j, b) in k.ldd_bins.iter().enumerate() {
            for l in 0..N {
                let at = b.offset + acc.ldd_bin[j][l].to_f64() as usize;
                acc.ldd_steps[at][l] = acc.ldd_bin_steps[j][l].wrapping_add(chunk_steps);
                acc.ldd_revs[at][l] = acc.ldd_bin_revs[j][l];
            }
        }
        for (l, &lane) in block.lanes.iter().enumerate() {
            partial.first_step = chunk_first;
            partial.steps = chunk_steps;
            partial.count = acc.count[l];
            partial.mean.clear();
            partial.m2.clear();
            partial.min.clear();
            partial.max.clear();
            for c in 0..nc {
                partial.mean.push(acc.mean[c][l].to_f64());
                partial.m2.push(acc.m2[c][l].to_f64());
                partial.min.push(acc.min[c][l].to_f64());
                partial.max.push(acc.max[c][l].to_f64());
            }
            partial.ldd_steps.clear();
            partial
                .ldd_steps
                .extend(acc.ldd_steps.iter().map(|b| b[l] as u64));
            partial.ldd_revolutions.clear();
            partial
                .ldd_revolutions
                .extend(acc.ldd_revs.iter().map(|r| r[l].to_f64()));
            partial.series_first_block = series_first_block;
            partial.series.clear();
            partial
                .series
                .extend(acc.series[l].iter().map(|v| v.to_f64()));
            partial.rainflow.clear();
            partial
                .rainflow
                .extend(acc.rainflow[l].iter().map(|v| v.to_f64()));
            partial.contact_steps.clear();
            partial.contact_events.clear();
            partial.contact_first_step.clear();
            for m in 0..n_mesh {
                partial.contact_steps.push(acc.contact_steps[m][l].into());
                partial.contact_events.push(acc.contact_events[m][l].into());
                partial.contact_first_step.push(acc.contact_first[m][l]);
            }
            partial.guard_first_step.clear();
            partial
                .guard_first_step
                .extend(acc.guard_first.iter().map(|g| g[l]));
            partial.diverged_at_step = block.diverged[l];
            sink.absorb(lane, &partial);
        }
    }
}
