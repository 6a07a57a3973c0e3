//! The CPU backend: fixed-step RK4 over blocks of lanes laid out structure-of-arrays, so that
//! every operation is a loop over the lanes of a block that the compiler vectorises, the way a GPU
//! warp runs one instruction for many lanes. The laws (program::laws) and the step around them
//! (program::step) run on `Blk`, a block of lanes; the controller and the event windows run lane
//! by lane. What is this backend's own is memory and the tests of a whole block that let a
//! step skip the work no lane needs (the held LDD bins, contacts and guards tested once per
//! block). Blocks run in parallel with
//! rayon; a lane's arithmetic never depends on which block or thread it runs in, so results are
//! bit-identical whatever the thread count or batch size.

// Index loops over lanes and rows are the point here: they are the vector lanes of a block.
#![allow(clippy::needless_range_loop)]

mod blk;

use blk::AVX2_LANES;
pub use blk::{block_width, Blk, BlkMask, Isa};

use super::{ChunkPartial, Lanes, Plan, Precision, Sink};
use crate::program::laws::{
    connect_step_at_speed, controller_step, cq_feather_taper, event_factors,
    event_factors_fixed_until, stopped, Command, ControllerState, EventWindows, Held, Laws,
};
use crate::program::real::Real;
use crate::program::step::{
    base_generator_speed, block_mean, diverging, generator_speed, guard_margin, in_contact,
    inverse_count, ldd_bin, ldd_revolutions, lerp, outside, rebase, sample_share, speed_deviation,
    stage_shares, LaneStart, Moments, Rk4,
};
use crate::program::*;
use blk::splat;
use rayon::prelude::*;

/// The program's laws on blocks of lanes, with what the frame around them reads.
struct Kernel<R: Real, const N: usize> {
    laws: Laws<Blk<R, N>>,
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
    let u = splat(u);
    for ((o, &a), &b) in out.iter_mut().zip(e0).zip(e1) {
        *o = lerp(a, b, u);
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
        let mut block = make_block(program, &k, lanes, members);
        // SAFETY: a runner compiled for an instruction set is only passed (run_batch) after
        // the CPU was checked for it.
        unsafe { runner(&k, &mut block, plan, sink) };
    });
}

fn make_block<R: Real, const N: usize>(
    program: &LaneProgram,
    k: &Kernel<R, N>,
    lanes: &Lanes,
    members: Vec<usize>,
) -> Block<R, N> {
    let f = R::from_f64;
    let n = k.laws.layout.n_dof;
    // Padding lanes repeat the last real lane so that they compute valid numbers; they report nothing.
    let src = |l: usize| members[l.min(members.len() - 1)];
    let mut x = vec![splat(R::zero()); k.laws.n_state()];
    let mut ctl = vec![ControllerState::default(); N];
    let n_h = k.laws.n_ripple();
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
        let start = LaneStart::<R>::of(program, inp, &lanes.initial_psi[lane * n..(lane + 1) * n]);
        for (x, v) in x.iter_mut().zip(start.x) {
            x[l] = v;
        }
        held.rotor_speed_base[l] = start.base;
        events[l] = window_of(inp);
        feather_rate[l] = f(inp.feather_rate_radps);
        ctl[l] = start.controller;
        held.torque[l] = ctl[l].torque_nm;
        held.pitch[l] = ctl[l].pitch_rad;
        held.cq_taper[l] = cq_feather_taper(&k.laws.h, held.pitch[l]);
        for j in 0..n_h {
            held.ripple_cos[j][l] = start.ripple_cos[j];
            held.ripple_sin[j][l] = start.ripple_sin[j];
        }
        held.ripple_ref_inv[l] = start.ripple_ref_inv;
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
    let nc = k.channels.len();
    let rev_per_rad_step: Blk<R, N> = splat(f(k.laws.h.time_step_s / std::f64::consts::TAU));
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
    let mut rk4 = Rk4::new(&k.laws);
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
        while step < chunk_end {
            if step.is_multiple_of(k.laws.h.controller_every as u64) {
                for l in 0..N {
                    // Measured against the rigid generator speed of the chunk's base: both
                    // parts of the deviation are small, so f32 keeps its digits.
                    let command = if k.laws.h.generator_from_input == 2 {
                        // Speed tracking: the reference at this step from the lane's series.
                        let i = (step / sps) as usize;
                        let u = sample_share(f((step % sps) as f64), inv_sps);
                        let ne = block.excitation_channels;
                        let (e0, e1) = (
                            block.excitation[i * ne + 2][l],
                            block.excitation[(i + 1) * ne + 2][l],
                        );
                        Command::Track(lerp(e0, e1, u))
                    } else {
                        Command::Baseline
                    };
                    let gen_ref = base_generator_speed(ratio_gen, block.held.rotor_speed_base[l]);
                    let dev = speed_deviation(
                        ratio_gen,
                        block.x[lay.reference_speed()][l],
                        block.x[lay.psi_rate(gen)][l],
                    );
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
                    let speed = generator_speed(
                        ratio_gen,
                        block.x[lay.reference_speed()][l],
                        block.x[lay.psi_rate(gen)][l],
                        block.held.rotor_speed_base[l],
                    );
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
            let [ua, ub, uc] = stage_shares(r, inv_sps);
            lerp_into(&mut wa, e0, e1, ua);
            lerp_into(&mut wb, e0, e1, ub);
            lerp_into(&mut wc, e0, e1, uc);
            rk4.advance(
                &k.laws,
                &mut block.x,
                [&wa, &wb, &wc],
                &block.held,
                &mut scratch,
                &mut rec,
                &mut dummy,
            );

            // Reductions of the values at t_n (recorded in the first stage).
            for (c, ch) in k.channels.iter().enumerate() {
                values[c] = k.laws.channel(ch, &rec, &block.held);
            }
            // One test of the block per step, branch-free, and lane by lane only where it fails.
            let diverging = diverging(&values);
            let mut non_finite = false;
            for l in 0..N {
                non_finite |= diverging.0[l];
            }
            if non_finite {
                for l in 0..N {
                    if block.diverged[l].is_none() && diverging.0[l] {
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
                    let inv: Blk<R, N> = splat(inverse_count(f(acc.count[0] as f64)));
                    // Whole blocks by value, as the laws are written: the same operations in
                    // the same order as lane by lane, and the compiler sees no aliasing.
                    for c in 0..nc {
                        let m = Moments {
                            mean: acc.mean[c],
                            m2: acc.m2[c],
                            min: acc.min[c],
                            max: acc.max[c],
                        }
                        .with(values[c], inv);
                        acc.mean[c] = m.mean;
                        acc.m2[c] = m.m2;
                        // Into the other buffer: written in place, the select that keeps the old
                        // value becomes a masked store, which is slow.
                        acc.min_next[c] = m.min;
                        acc.max_next[c] = m.max;
                    }
                    std::mem::swap(&mut acc.min, &mut acc.min_next);
                    std::mem::swap(&mut acc.max, &mut acc.max_next);
                } else {
                    let mut inv = [R::zero(); N];
                    for l in 0..N {
                        if block.diverged[l].is_none() {
                            acc.count[l] += 1;
                        }
                        inv[l] = inverse_count(f(acc.count[l].max(1) as f64));
                    }
                    for c in 0..nc {
                        for l in 0..N {
                            if block.diverged[l].is_some() {
                                continue;
                            }
                            let m = Moments {
                                mean: acc.mean[c][l],
                                m2: acc.m2[c][l],
                                min: acc.min[c][l],
                                max: acc.max[c][l],
                            }
                            .with(values[c][l], inv[l]);
                            acc.mean[c][l] = m.mean;
                            acc.m2[c][l] = m.m2;
                            acc.min[c][l] = m.min;
                            acc.max[c][l] = m.max;
                        }
                    }
                }
                for (j, b) in k.ldd_bins.iter().enumerate() {
                    let revs = ldd_revolutions(
                        b.coef,
                        b.speed_dofs.map(|d| rec.omega[d]),
                        rev_per_rad_step,
                    );
                    let bin = ldd_bin(values[b.channel], b.lo, b.inv_width, b.top);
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
            // the window does. One branch-free test of every guard on the block first, by the
            // least margin to a bound over the guards (comparisons to a `bool` per lane compile
            // to packs down to bytes), with the divergence test for NaN and infinities; the rare
            // lane outside is recorded after, guard by guard.
            let mut margin: Blk<R, N> = splat(f(f64::INFINITY));
            for &(c, lo, hi) in k.guards.iter() {
                margin = guard_margin(margin, values[c], splat(lo), splat(hi));
            }
            let mut any_outside = non_finite;
            for l in 0..N {
                any_outside |= margin[l] < R::zero();
            }
            if any_outside {
                for (gi, &(c, lo, hi)) in k.guards.iter().enumerate() {
                    let v = &values[c];
                    for l in 0..N {
                        if outside(v[l], lo, hi) {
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
                        contact[l] |= R::count(in_contact(over[l]));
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
                        let contact = R::count(in_contact(over[l]));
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
                            acc.rainflow[l].push(block_mean(acc.rainflow_sum[j][l], inv_rf_every));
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
                                acc.series[l].push(block_mean(acc.series_sum[c][l], inv));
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
            let (base, filter_dev) = rebase(
                ratio_gen,
                block.held.rotor_speed_base[l],
                block.x[lay.reference_speed()][l],
                block.ctl[l].speed_filtered_dev,
            );
            block.held.rotor_speed_base[l] = base;
            block.ctl[l].speed_filtered_dev = filter_dev;
            block.x[lay.reference_speed()][l] = R::zero();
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
