// drivelanes lane kernel: one invocation per lane, fixed-step RK4, the same arithmetic in the
// same order as the CPU kernel (src/solve/cpu/mod.rs), so that the two backends can be compared
// lane for lane.
//
// This file is a template: the frame of the kernel, with no physics in it. src/solve/gpu/codegen.rs
// fills the `//@` markers from the LaneProgram: the precision alias, the frame's constants, the
// controller's struct, the state's loads and stores, and the step, whose arithmetic is traced
// from the laws and the step the CPU kernel runs (src/program/laws/, src/program/step.rs). Straight-line code matters twice: the state
// stays in registers, and the only loop an invocation runs is the step loop, because lavapipe
// silently ends every loop of an invocation after 65,535 iterations in total (the host keeps
// each dispatch's step count under that).
//
// Buffers hold one value per lane per slot, slot-major (`buf[slot * n_lanes + lane]`), so that
// neighbouring invocations read neighbouring words.

//@real

//@constants

struct Params {
    // Global step of this dispatch's first step, and how many it runs.
    first_step: u32,
    n_steps: u32,
    n_lanes: u32,
    // 1: the dispatch starts a chunk, whose accumulators start empty.
    chunk_start: u32,
    // 1: the dispatch ends a chunk; the reference speed is re-based.
    chunk_end: u32,
    // Global index of the first wind sample in the excitation window of this dispatch.
    exc_first: u32,
    stats_from_step: u32,
    series_from_step: u32,
    series_to_step: u32,
    // Global index of the series block written to slot 0 of this chunk's series output.
    series_first_block: u32,
    n_series: u32,
    // 0x7f800000: the bits of +infinity, which WGSL cannot write as a literal.
    inf_bits: u32,
    // Index of the chunk's first rainflow block, and where the rainflow blocks start in
    // series_out (after the series slots).
    rf_first_block: u32,
    rf_offset: u32,
    _pad2: u32,
    _pad3: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Cq(TSR, pitch), row-major over TSR.
@group(0) @binding(1) var<storage, read> cq_table: array<R>;
// Excitation window: [(sample * EXC + channel) * n_lanes + lane].
@group(0) @binding(2) var<storage, read> excitation: array<R>;
// Continuous state, reference speed, controller, ripple coefficients, series sums.
@group(0) @binding(3) var<storage, read_write> lane_state: array<R>;
// Per lane: diverged step + 1 (0: finite so far), samples counted in this chunk, series slot.
@group(0) @binding(4) var<storage, read_write> lane_words: array<u32>;
// Per lane and chunk: mean, M2, min, max of every channel, then revolutions per LDD bin.
@group(0) @binding(5) var<storage, read_write> accumulators: array<R>;
@group(0) @binding(6) var<storage, read_write> ldd_steps: array<u32>;
// Series block means of this chunk, [(block * NC + channel) * n_series + slot], then from
// rf_offset the rainflow block means of every lane, [(block * NRF + channel) * n_lanes + lane].
@group(0) @binding(7) var<storage, read_write> series_out: array<R>;

const NO_SERIES: u32 = 0xffffffffu;
// An event step meaning "never" (program::NEVER).
const NEVER: u32 = 0xffffffffu;

// Selects rather than the max/min built-ins, whose NaN behaviour WGSL leaves open: these match
// the CPU kernel's `Real::max`/`Real::min` exactly.
fn maxr(a: R, b: R) -> R {
    return select(b, a, a > b);
}
fn minr(a: R, b: R) -> R {
    return select(b, a, a < b);
}
fn clampr(x: R, lo: R, hi: R) -> R {
    return minr(maxr(x, lo), hi);
}

// Non-finite test on the bits: WGSL has no isnan, and a compiler may fold `x != x` away.
fn is_finite(x: R) -> bool {
    return (bitcast<u32>(f32(x)) & 0x7f800000u) != 0x7f800000u;
}

// The controller's state between samples (program/laws/controller.rs ControllerState).
//@controller

fn st(slot: u32, lane: u32) -> u32 {
    return slot * params.n_lanes + lane;
}

@compute @workgroup_size(//@workgroup)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Every binding is used whatever the program, so that the pipeline's derived layout keeps
    // them all (a program without a Cq table would otherwise drop binding 1).
    _ = arrayLength(&cq_table);
    let lane = gid.x + gid.y * groups.x * //@workgroupu;
    if (lane >= params.n_lanes) {
        return;
    }
    var diverged = lane_words[st(0u, lane)];
    var count = lane_words[st(1u, lane)];
    let series_slot = lane_words[st(2u, lane)];
    if (params.chunk_start == 1u) {
        count = 0u;
    }
//@load
    for (var j = 0u; j < params.n_steps; j++) {
        let istep = params.first_step + j;
//@step
    }
//@store
    lane_words[st(0u, lane)] = diverged;
    lane_words[st(1u, lane)] = count;
}
