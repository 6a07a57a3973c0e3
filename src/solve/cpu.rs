//! The CPU backend: fixed-step RK4 over blocks of lanes laid out structure-of-arrays, so that
//! every operation is a loop over the lanes of a block that the compiler vectorises, the way a GPU
//! warp runs one instruction for many lanes. The laws (program::laws) run on `Blk`, a block of
//! lanes; the controller and the event windows run lane by lane. Blocks run in parallel with
//! rayon; a lane's arithmetic never depends on which block or thread it runs in, so results are
//! bit-identical whatever the thread count or batch size.

// Index loops over lanes and rows are the point here: they are the vector lanes of a block.
#![allow(clippy::needless_range_loop)]

use super::{ChunkPartial, Lanes, Plan, Precision, Sink};
use crate::program::lane::{Lane, Mask};
use crate::program::laws::{
    connect_step_at_speed, controller_step, cq_feather_taper, event_factors, stopped, Command,
    ControllerState, EventWindows, Held, Laws,
};
use crate::program::real::Real;
use crate::program::*;
use rayon::prelude::*;
use std::ops::{Add, BitAnd, BitOr, Div, Index, IndexMut, Mul, Neg, Not, Sub};

/// Lanes per block: two AVX2 registers of f64, one of f32.
pub const BLOCK: usize = 8;

/// One value per lane of a block. Working on whole blocks by value, rather than through
/// references, lets the compiler see that nothing aliases, so every operation vectorises.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct Blk<R>(pub [R; BLOCK]);

/// One condition per lane of a block.
#[derive(Clone, Copy, Debug)]
pub struct BlkMask(pub [bool; BLOCK]);

#[inline(always)]
fn splat<R: Real>(x: R) -> Blk<R> {
    Blk([x; BLOCK])
}

impl<R> Index<usize> for Blk<R> {
    type Output = R;
    #[inline(always)]
    fn index(&self, l: usize) -> &R {
        &self.0[l]
    }
}
impl<R> IndexMut<usize> for Blk<R> {
    #[inline(always)]
    fn index_mut(&mut self, l: usize) -> &mut R {
        &mut self.0[l]
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $o:tt) => {
        impl<R: Real> $tr for Blk<R> {
            type Output = Blk<R>;
            #[inline(always)]
            fn $f(self, r: Blk<R>) -> Blk<R> {
                let mut o = self;
                for l in 0..BLOCK {
                    o.0[l] = self.0[l] $o r.0[l];
                }
                o
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<R: Real> Neg for Blk<R> {
    type Output = Blk<R>;
    #[inline(always)]
    fn neg(self) -> Blk<R> {
        Blk(self.0.map(|x| -x))
    }
}

macro_rules! mask_op {
    ($tr:ident, $f:ident, $o:tt) => {
        impl $tr for BlkMask {
            type Output = BlkMask;
            #[inline(always)]
            fn $f(self, r: BlkMask) -> BlkMask {
                let mut o = self;
                for l in 0..BLOCK {
                    o.0[l] = self.0[l] $o r.0[l];
                }
                o
            }
        }
    };
}
mask_op!(BitAnd, bitand, &);
mask_op!(BitOr, bitor, |);
impl Not for BlkMask {
    type Output = BlkMask;
    #[inline(always)]
    fn not(self) -> BlkMask {
        BlkMask(self.0.map(|m| !m))
    }
}
impl Mask for BlkMask {}

#[inline(always)]
fn map1<R: Real>(a: Blk<R>, f: impl Fn(R) -> R) -> Blk<R> {
    let mut o = a;
    for l in 0..BLOCK {
        o.0[l] = f(a.0[l]);
    }
    o
}

#[inline(always)]
fn compare<R: Real>(a: Blk<R>, b: Blk<R>, f: impl Fn(R, R) -> bool) -> BlkMask {
    let mut o = [false; BLOCK];
    for l in 0..BLOCK {
        o[l] = f(a.0[l], b.0[l]);
    }
    BlkMask(o)
}

impl<R: Real> Lane for Blk<R> {
    type Mask = BlkMask;
    type Scalar = R;
    type Table = [R];
    #[inline(always)]
    fn constant(x: f64) -> R {
        R::from_f64(x)
    }
    #[inline(always)]
    fn splat(s: R) -> Self {
        splat(s)
    }
    fn table(values: &[f64]) -> Box<[R]> {
        values.iter().map(|&v| R::from_f64(v)).collect()
    }
    #[inline(always)]
    fn floor(self) -> Self {
        map1(self, Real::floor)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        map1(self, Real::abs)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        map1(self, Real::sqrt)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        map1(self, Real::exp)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let mut r = self;
        for l in 0..BLOCK {
            r.0[l] = Real::max(self.0[l], o.0[l]);
        }
        r
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        let mut r = self;
        for l in 0..BLOCK {
            r.0[l] = Real::min(self.0[l], o.0[l]);
        }
        r
    }
    #[inline(always)]
    fn gt(self, o: Self) -> BlkMask {
        compare(self, o, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> BlkMask {
        compare(self, o, |a, b| a >= b)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> BlkMask {
        compare(self, o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> BlkMask {
        compare(self, o, |a, b| a <= b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> BlkMask {
        compare(self, o, |a, b| a == b)
    }
    #[inline(always)]
    fn ne(self, o: Self) -> BlkMask {
        compare(self, o, |a, b| a != b)
    }
    #[inline(always)]
    fn select(m: BlkMask, if_true: Self, if_false: Self) -> Self {
        let mut r = if_false;
        for l in 0..BLOCK {
            r.0[l] = if m.0[l] { if_true.0[l] } else { if_false.0[l] };
        }
        r
    }
    #[inline(always)]
    fn gather(table: &[R], row: Self, col: Self, cols: usize, at: (usize, usize)) -> Self {
        // The Cq lookup gathers from the table, lane by lane.
        let mut r = row;
        for l in 0..BLOCK {
            r.0[l] = <R as Lane>::gather(table, row.0[l], col.0[l], cols, at);
        }
        r
    }
}

/// The program's laws on blocks of lanes, with what the frame around them reads.
struct Kernel<R: Real> {
    laws: Laws<Blk<R>>,
    group_phase0: Vec<R>,
    h_ratio_gen: f64,
    channels: Vec<Channel>,
    ldds: Vec<Ldd>,
    ldd_offsets: Vec<usize>,
    /// Each guard's channel and bounds in the lanes' precision.
    guards: Vec<(usize, R, R)>,
}

impl<R: Real> Kernel<R> {
    fn new(p: &LaneProgram) -> Self {
        let mut off = 0;
        let ldd_offsets = p
            .ldds
            .iter()
            .map(|l| {
                let o = off;
                off += l.n_bins as usize + 2;
                o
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
            ldds: p.ldds.clone(),
            ldd_offsets,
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
fn flat<R>(v: &[Blk<R>]) -> &[R] {
    // SAFETY: Blk is a transparent wrapper of [R; BLOCK], so n blocks are n * BLOCK values.
    unsafe { std::slice::from_raw_parts(v.as_ptr() as *const R, v.len() * BLOCK) }
}

#[inline(always)]
fn flat_mut<R>(v: &mut [Blk<R>]) -> &mut [R] {
    // SAFETY: as in `flat`, and the borrow is unique.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr() as *mut R, v.len() * BLOCK) }
}

/// out = x + h k, over the whole state, written over flat slices so that it vectorises.
#[inline(always)]
fn axpy<R: Real>(out: &mut [Blk<R>], x: &[Blk<R>], h: R, k: &[Blk<R>]) {
    for ((o, x), k) in flat_mut(out).iter_mut().zip(flat(x)).zip(flat(k)) {
        *o = *x + h * *k;
    }
}

/// x += h/6 (k1 + 2 (k2 + k3) + k4).
#[inline(always)]
fn rk4_combine<R: Real>(x: &mut [Blk<R>], sixth_h: R, k: [&[Blk<R>]; 4]) {
    let two = R::from_f64(2.0);
    let [k1, k2, k3, k4] = k.map(|k| flat(k));
    for ((((x, a), b), c), d) in flat_mut(x).iter_mut().zip(k1).zip(k2).zip(k3).zip(k4) {
        *x += sixth_h * (*a + two * (*b + *c) + *d);
    }
}

/// One block's lanes and everything they accumulate.
struct Block<R: Real> {
    lanes: Vec<usize>,
    x: Vec<Blk<R>>,
    ctl: Vec<ControllerState<R>>,
    held: Held<Blk<R>>,
    excitation: Vec<[Blk<R>; EXCITATION_CHANNELS]>,
    series: [bool; BLOCK],
    diverged: [Option<u64>; BLOCK],
    /// Lanes of the block that have not diverged.
    alive: usize,
    /// Reference (rotor) speed at the start of the current chunk, kept in f64: a single-precision
    /// speed near 1.3 rad/s has an ulp of 1.2e-7 rad/s, larger than the 1e-8 rad/s a step adds,
    /// so the kernel integrates only the change within a chunk and the block re-bases here.
    rotor_speed: [f64; BLOCK],
    /// Each lane's event windows and feathering rate (padding lanes repeat the last lane's).
    events: [EventWindows<R>; BLOCK],
    feather_rate: [R; BLOCK],
    /// Per mesh and lane: in counter-flank contact at the last step.
    in_contact: Vec<[bool; BLOCK]>,
}

/// Runs a batch on the CPU with `threads` worker threads (0: rayon's default pool).
pub fn run_batch(
    program: &LaneProgram,
    lanes: &Lanes,
    plan: &Plan,
    precision: Precision,
    sink: &dyn Sink,
) {
    match precision {
        Precision::F64 => run_typed::<f64>(program, lanes, plan, sink),
        Precision::F32 => run_typed::<f32>(program, lanes, plan, sink),
    }
}

/// The batch in a given precision type; public so that benchmarks can count operations with an
/// instrumented `Real`.
pub fn run_typed<R: Real>(program: &LaneProgram, lanes: &Lanes, plan: &Plan, sink: &dyn Sink) {
    let k = Kernel::<R>::new(program);
    let n_blocks = lanes.len().div_ceil(BLOCK);
    (0..n_blocks).into_par_iter().for_each(|b| {
        let members: Vec<usize> = (b * BLOCK..((b + 1) * BLOCK).min(lanes.len())).collect();
        let mut block = make_block(&k, lanes, members);
        run_block_dispatch(&k, &mut block, plan, sink);
    });
}

fn make_block<R: Real>(k: &Kernel<R>, lanes: &Lanes, members: Vec<usize>) -> Block<R> {
    let f = R::from_f64;
    let lay = k.laws.layout;
    let n = lay.n_dof;
    // Padding lanes repeat the last real lane so that they compute valid numbers; they report nothing.
    let src = |l: usize| members[l.min(members.len() - 1)];
    let mut x = vec![splat(R::zero()); k.laws.n_state()];
    let mut ctl = vec![ControllerState::default(); BLOCK];
    let n_h = k.laws.n_ripple();
    let mut rotor_speed = [0.0; BLOCK];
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
    let mut events = [window_of::<R>(&LaneInput::no_events()); BLOCK];
    let mut feather_rate = [R::zero(); BLOCK];
    let mut excitation = vec![[splat(R::zero()); EXCITATION_CHANNELS]; lanes.wind_samples];
    let mut series = [false; BLOCK];
    for l in 0..BLOCK {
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
        for (s, w) in excitation.iter_mut().enumerate() {
            for (c, wc) in w.iter_mut().enumerate() {
                wc[l] =
                    f(lanes.excitation[(lane * lanes.wind_samples + s) * EXCITATION_CHANNELS + c]);
            }
        }
        series[l] = l < members.len() && lanes.series[lane];
    }
    Block {
        lanes: members,
        x,
        ctl,
        held,
        excitation,
        series,
        diverged: [None; BLOCK],
        alive: BLOCK,
        rotor_speed,
        events,
        feather_rate,
        in_contact: vec![[false; BLOCK]; k.laws.n_mesh()],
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

fn run_block_dispatch<R: Real>(k: &Kernel<R>, block: &mut Block<R>, plan: &Plan, sink: &dyn Sink) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU was just checked for AVX2; the body is the same portable code,
            // compiled with wider vectors (no FMA contraction, so results are identical).
            unsafe { run_block_avx2(k, block, plan, sink) };
            return;
        }
    }
    run_block(k, block, plan, sink);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_block_avx2<R: Real>(
    k: &Kernel<R>,
    block: &mut Block<R>,
    plan: &Plan,
    sink: &dyn Sink,
) {
    run_block(k, block, plan, sink);
}

/// Per-block accumulators of one chunk, in the lanes' precision (chunk-local, merged in f64 by the sink).
struct ChunkAcc<R> {
    count: [u64; BLOCK],
    mean: Vec<Blk<R>>,
    m2: Vec<Blk<R>>,
    min: Vec<Blk<R>>,
    max: Vec<Blk<R>>,
    ldd_steps: Vec<[u32; BLOCK]>,
    ldd_revs: Vec<Blk<R>>,
    series_sum: Vec<Blk<R>>,
    series: Vec<Vec<R>>,
    rainflow_sum: Vec<Blk<R>>,
    rainflow: Vec<Vec<R>>,
    contact_steps: Vec<[u64; BLOCK]>,
    contact_events: Vec<[u64; BLOCK]>,
    contact_first: Vec<[Option<u64>; BLOCK]>,
    guard_first: Vec<[Option<u64>; BLOCK]>,
}

#[inline(always)]
fn run_block<R: Real>(k: &Kernel<R>, block: &mut Block<R>, plan: &Plan, sink: &dyn Sink) {
    let f = R::from_f64;
    let ns = k.laws.n_state();
    let nc = k.channels.len();
    let dt = f(k.laws.h.time_step_s);
    let half_dt = f(0.5 * k.laws.h.time_step_s);
    let sixth_dt = f(k.laws.h.time_step_s / 6.0);
    let rev_per_rad_step = f(k.laws.h.time_step_s / std::f64::consts::TAU);
    let two_pi = f(std::f64::consts::TAU);
    let inv_two_pi = f(1.0 / std::f64::consts::TAU);
    let lay = k.laws.layout;
    let gen = k.laws.h.generator_dof as usize;
    let ratio_gen = k.laws.ratio(gen);
    let sps = plan.steps_per_wind_sample as u64;
    let inv_sps = f(1.0 / sps as f64);
    let n_ldd_bins: usize = k.ldds.iter().map(|l| l.n_bins as usize + 2).sum();
    let n_mesh = k.laws.n_mesh();
    let mut scratch = k.laws.scratch();
    let mut rec = k.laws.record();
    let mut dummy = k.laws.record();
    let zero = splat(R::zero());
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![zero; ns],
        vec![zero; ns],
        vec![zero; ns],
        vec![zero; ns],
        vec![zero; ns],
    );
    let mut values = vec![zero; nc];
    let mut acc = ChunkAcc {
        count: [0; BLOCK],
        mean: vec![zero; nc],
        m2: vec![zero; nc],
        min: vec![zero; nc],
        max: vec![zero; nc],
        ldd_steps: vec![[0; BLOCK]; n_ldd_bins],
        ldd_revs: vec![zero; n_ldd_bins],
        series_sum: vec![zero; nc],
        series: vec![Vec::new(); BLOCK],
        rainflow_sum: vec![zero; plan.rainflow_channels.len()],
        rainflow: vec![Vec::new(); BLOCK],
        contact_steps: vec![[0; BLOCK]; n_mesh],
        contact_events: vec![[0; BLOCK]; n_mesh],
        contact_first: vec![[None; BLOCK]; n_mesh],
        guard_first: vec![[None; BLOCK]; k.guards.len()],
    };
    let rf_every = plan.rainflow_every.max(1) as u64;
    let inv_rf_every = f(1.0 / rf_every as f64);
    let every = plan.series_every.max(1) as u64;
    let mut partial = ChunkPartial::default();
    let mut step = 0u64;
    while step < plan.steps {
        let chunk_end = (step + plan.chunk_steps as u64).min(plan.steps);
        let chunk_first = step;
        for c in 0..nc {
            acc.mean[c] = zero;
            acc.m2[c] = zero;
            acc.min[c] = splat(f(f64::INFINITY));
            acc.max[c] = splat(f(f64::NEG_INFINITY));
        }
        acc.count = [0; BLOCK];
        for b in acc.ldd_steps.iter_mut() {
            *b = [0; BLOCK];
        }
        for r in acc.ldd_revs.iter_mut() {
            *r = zero;
        }
        for s in acc.series.iter_mut() {
            s.clear();
        }
        for s in acc.rainflow.iter_mut() {
            s.clear();
        }
        for m in 0..n_mesh {
            acc.contact_steps[m] = [0; BLOCK];
            acc.contact_events[m] = [0; BLOCK];
            acc.contact_first[m] = [None; BLOCK];
        }
        for g in acc.guard_first.iter_mut() {
            *g = [None; BLOCK];
        }
        let series_first_block = step.max(plan.series_from_step).div_ceil(every);
        for l in 0..BLOCK {
            block.held.rotor_speed_base[l] = f(block.rotor_speed[l]);
        }
        while step < chunk_end {
            if step.is_multiple_of(k.laws.h.controller_every as u64) {
                for l in 0..BLOCK {
                    // Measured against the rigid generator speed of the chunk's base: both
                    // parts of the deviation are small, so f32 keeps its digits.
                    let command = if k.laws.h.generator_from_input == 2 {
                        // Speed tracking: the reference at this step from the lane's series.
                        let i = (step / sps) as usize;
                        let u = f((step % sps) as f64) * inv_sps;
                        let (e0, e1) = (block.excitation[i][2][l], block.excitation[i + 1][2][l]);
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
                for l in 0..BLOCK {
                    // The generator's speed as the controller measures it.
                    let speed = ratio_gen * block.x[lay.reference_speed()][l]
                        + block.x[lay.psi_rate(gen)][l]
                        + ratio_gen * block.held.rotor_speed_base[l];
                    block.events[l].connect = connect_step_at_speed(&block.events[l], step, speed);
                }
            }
            for l in 0..BLOCK {
                let e = event_factors(&block.events[l], step);
                block.held.connection[l] = e.connection;
                block.held.voltage[l] = e.voltage;
                block.held.brake[l] = e.brake;
            }
            // Excitation at the stage times t_n, t_n + dt/2 and t_n + dt, from the integer step count.
            let i = (step / sps) as usize;
            let r = f((step % sps) as f64);
            let lerp = |c: R| -> [Blk<R>; EXCITATION_CHANNELS] {
                let u = (r + c) * inv_sps;
                let (e0, e1) = (&block.excitation[i], &block.excitation[i + 1]);
                let mut out = [splat(R::zero()); EXCITATION_CHANNELS];
                for ch in 0..EXCITATION_CHANNELS {
                    for l in 0..BLOCK {
                        out[ch][l] = e0[ch][l] + u * (e1[ch][l] - e0[ch][l]);
                    }
                }
                out
            };
            let (wa, wb, wc) = (lerp(R::zero()), lerp(f(0.5)), lerp(f(1.0)));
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
                for l in 0..BLOCK {
                    let p = block.x[s][l];
                    block.x[s][l] = p - two_pi * (p * inv_two_pi).floor();
                }
            }

            // Reductions of the values at t_n (recorded in the first stage).
            let mut sum = splat(R::zero());
            for (c, ch) in k.channels.iter().enumerate() {
                values[c] = k.laws.channel(ch, &rec, &block.held);
                for l in 0..BLOCK {
                    sum[l] += values[c][l];
                }
            }
            // A non-finite value anywhere makes the sum non-finite: one test per lane and step.
            for l in 0..BLOCK {
                if block.diverged[l].is_none() && !sum[l].is_finite() {
                    block.diverged[l] = Some(step);
                    block.alive -= 1;
                }
            }
            if step >= plan.stats_from_step {
                let mut inv = splat(R::zero());
                for l in 0..BLOCK {
                    if block.diverged[l].is_none() {
                        acc.count[l] += 1;
                    }
                    // In the lanes' precision, as the GPU kernel computes it.
                    inv[l] = f(1.0) / f(acc.count[l].max(1) as f64);
                }
                if block.alive == BLOCK {
                    for c in 0..nc {
                        let (mean, m2, lo, hi, v) = (
                            &mut acc.mean[c],
                            &mut acc.m2[c],
                            &mut acc.min[c],
                            &mut acc.max[c],
                            &values[c],
                        );
                        for l in 0..BLOCK {
                            let d = v[l] - mean[l];
                            mean[l] += d * inv[l];
                            m2[l] += d * (v[l] - mean[l]);
                            lo[l] = lo[l].min(v[l]);
                            hi[l] = hi[l].max(v[l]);
                        }
                    }
                } else {
                    for c in 0..nc {
                        for l in 0..BLOCK {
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
                for (li, ldd) in k.ldds.iter().enumerate() {
                    let v = &values[ldd.channel as usize];
                    let (lo, inv_w, top) =
                        (f(ldd.lo), f(1.0 / ldd.width), f(ldd.n_bins as f64 + 1.0));
                    let (w0, w1) = (
                        &rec.omega[ldd.speed_dofs[0] as usize],
                        &rec.omega[ldd.speed_dofs[1] as usize],
                    );
                    let (c0, c1) = (f(ldd.speed_coef[0]), f(ldd.speed_coef[1]));
                    let mut pos = splat(R::zero());
                    let mut revs = splat(R::zero());
                    for l in 0..BLOCK {
                        pos[l] = ((v[l] - lo) * inv_w + f(1.0))
                            .floor()
                            .clamp_to(R::zero(), top);
                        revs[l] = (c0 * w0[l] + c1 * w1[l]).abs() * rev_per_rad_step;
                    }
                    for l in 0..BLOCK {
                        if block.diverged[l].is_none() {
                            let at = k.ldd_offsets[li] + pos[l].to_f64() as usize;
                            acc.ldd_steps[at][l] += 1;
                            acc.ldd_revs[at][l] += revs[l];
                        }
                    }
                }
            }
            // Physical bounds, over every step: a stop or a start-up leaves them as readily as
            // the window does. `!(inside)` also catches NaN.
            // A branch-free test of the block first (it vectorises); the rare lane outside
            // is recorded after.
            for (gi, &(c, lo, hi)) in k.guards.iter().enumerate() {
                let v = &values[c];
                let mut outside = false;
                for l in 0..BLOCK {
                    outside |= !(v[l] >= lo) | !(v[l] <= hi);
                }
                if outside {
                    for l in 0..BLOCK {
                        if !(v[l] >= lo && v[l] <= hi) {
                            acc.guard_first[gi][l].get_or_insert(step);
                        }
                    }
                }
            }
            // Counter-flank contact, over every step: start-ups and stops matter from t = 0.
            for (mi, over) in rec.over.iter().enumerate() {
                for l in 0..BLOCK {
                    let contact = over[l] < R::zero();
                    if contact {
                        acc.contact_steps[mi][l] += 1;
                        if !block.in_contact[mi][l] {
                            acc.contact_events[mi][l] += 1;
                            acc.contact_first[mi][l].get_or_insert(step);
                        }
                    }
                    block.in_contact[mi][l] = contact;
                }
            }
            if step >= plan.stats_from_step && !plan.rainflow_channels.is_empty() {
                // Every lane, diverged ones included: the reducer drops a lane's count at its
                // first non-finite block.
                for (j, &c) in plan.rainflow_channels.iter().enumerate() {
                    for l in 0..BLOCK {
                        acc.rainflow_sum[j][l] += values[c as usize][l];
                    }
                }
                if (step + 1 - plan.stats_from_step).is_multiple_of(rf_every) {
                    for l in 0..BLOCK {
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
                for l in 0..BLOCK {
                    if !block.series[l] {
                        continue;
                    }
                    for c in 0..nc {
                        acc.series_sum[c][l] += values[c][l];
                    }
                }
                if (step + 1).is_multiple_of(every) {
                    let inv = f(1.0 / every as f64);
                    for l in 0..BLOCK {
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
        for l in 0..BLOCK {
            block.rotor_speed[l] = block.held.rotor_speed_base[l].to_f64()
                + block.x[lay.reference_speed()][l].to_f64();
            block.x[lay.reference_speed()][l] = R::zero();
            // The controller's filter is a deviation from the base's generator speed: it moves
            // with the base.
            let old_ref = ratio_gen * block.held.rotor_speed_base[l];
            let new_ref = ratio_gen * f(block.rotor_speed[l]);
            block.ctl[l].speed_filtered_dev -= new_ref - old_ref;
        }
        for (l, &lane) in block.lanes.iter().enumerate() {
            partial.first_step = chunk_first;
            partial.steps = (chunk_end - chunk_first) as u32;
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
                partial.contact_steps.push(acc.contact_steps[m][l]);
                partial.contact_events.push(acc.contact_events[m][l]);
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
