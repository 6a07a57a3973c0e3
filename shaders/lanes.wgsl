// drivelanes lane kernel: one invocation per lane, fixed-step RK4, the same arithmetic in the
// same order as the CPU kernel (src/solve/cpu.rs), so that the two backends can be compared lane
// for lane.
//
// This file is a template. src/solve/gpu/codegen.rs fills the `//@` markers from the LaneProgram:
// the precision alias, the program's constants, and straight-line code for the state, the
// right-hand side, the channels and the reductions. Straight-line code matters twice: the state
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

// The CPU kernel's sine (src/program/real.rs): degree-17 odd Taylor polynomial on [-pi/2, pi/2]
// after reduction to [-pi, pi] and folding. The same polynomial in both backends keeps them
// within rounding of each other, and in f64 it replaces sin/cos, which SHADER_F64 gets wrong.
fn sin_folded(y: R) -> R {
    let y2 = y * y;
    var p = SIN_C8;
    p = p * y2 + SIN_C7;
    p = p * y2 + SIN_C6;
    p = p * y2 + SIN_C5;
    p = p * y2 + SIN_C4;
    p = p * y2 + SIN_C3;
    p = p * y2 + SIN_C2;
    p = p * y2 + SIN_C1;
    p = p * y2 + SIN_C0;
    return p * y;
}
fn fold(y0: R) -> R {
    let y = select(y0, PI - y0, y0 > HALF_PI);
    return select(y, -PI - y, y < -HALF_PI);
}
fn reduce_angle(x: R) -> R {
    return x - TWO_PI * floor(x * INV_TWO_PI + ONE_HALF);
}
fn sin_cos(x: R) -> vec2<R> {
    let y = reduce_angle(x);
    let yc0 = y + HALF_PI;
    let yc = select(yc0, yc0 - TWO_PI, yc0 > PI);
    return vec2<R>(sin_folded(fold(y)), sin_folded(fold(yc)));
}

// Bilinear Cq on the uniform grid: extended linearly above its TSR range, held below it, pitch
// held within it and tapered to zero at feather beyond it (program/laws.rs cq_table).
fn cq_lookup(tsr: R, pitch: R) -> R {
    let ft = maxr((tsr - CQ_TSR0) / CQ_DTSR, ZERO);
    let fp = clampr((pitch - CQ_PITCH0) / CQ_DPITCH, ZERO, CQ_PITCH_TOP + ONE);
    let it = clampr(floor(ft), ZERO, CQ_TSR_TOP);
    let ip = clampr(floor(fp), ZERO, CQ_PITCH_TOP);
    let ti = u32(it);
    let pi = u32(ip);
    let u = ft - it;
    let v = fp - ip;
    let c00 = cq_table[ti * CQ_N_PITCH + pi];
    let c01 = cq_table[ti * CQ_N_PITCH + pi + 1u];
    let c10 = cq_table[(ti + 1u) * CQ_N_PITCH + pi];
    let c11 = cq_table[(ti + 1u) * CQ_N_PITCH + pi + 1u];
    let cq = (ONE - u) * ((ONE - v) * c00 + v * c01) + u * ((ONE - v) * c10 + v * c11);
    if (pitch > CQ_PITCH_LAST) {
        return cq * clampr((FEATHER - pitch) * CQ_INV_FEATHER_SPAN, ZERO, ONE);
    }
    return cq;
}

// Heier's Cp(lambda, beta) as Cq = Cp / lambda (program/laws.rs cq_heier). exp is evaluated in
// f32 whatever R is: SHADER_F64 has no exp.
fn cq_heier_at(tsr: R, pitch: R) -> R {
    let lam = maxr(tsr * HEIER_TSR_SCALE, R(1e-3));
    let beta = pitch * R(57.29577951308232);
    let inv_li = ONE / (lam + R(0.08) * beta) - R(0.035) / (beta * beta * beta + ONE);
    let cp = R(0.5176) * (R(116.0) * inv_li - R(0.4) * beta - R(5.0)) * R(exp(f32(-R(21.0) * inv_li)))
        + R(0.0068) * lam;
    return cp / maxr(tsr, R(1e-3));
}

// T = 1/2 rho pi R^3 Cq V^2 (program/laws.rs aero_torque).
fn aero_torque(rotor_speed: R, wind: R, pitch: R) -> R {
    let v = maxr(wind, R(1e-3));
    let tsr = rotor_speed * ROTOR_RADIUS / v;
//@cq
    return AERO_K * cq * v * v;
}

struct Ctl {
    // Filtered generator speed minus ref_speed (see program/laws.rs ControllerState).
    speed_filtered_dev: R,
    torque: R,
    pitch: R,
    speed_error_integral: R,
    // Speed tracking only: the last sample's error.
    error_prev: R,
}

// The baseline torque schedule without the rate limit (program/laws.rs torque_schedule).
fn torque_schedule(speed: R, pitch: R) -> R {
    var t: R;
    if (speed >= CTL_RATED_SPEED || pitch >= CTL_REGION3_MIN_PITCH) {
        t = CTL_RATED_POWER / speed;
    } else if (speed <= CTL_CUT_IN_SPEED) {
        t = ZERO;
    } else if (speed < CTL_REGION2_START) {
        t = CTL_SLOPE15 * (speed - CTL_CUT_IN_SPEED);
    } else if (speed < CTL_REGION2_END) {
        t = CTL_REGION2_GAIN * speed * speed;
    } else {
        t = CTL_SLOPE25 * (speed - CTL_SYNC_SPEED);
    }
    return minr(t, CTL_MAX_TORQUE);
}

// One controller sample (program/laws.rs controller_sample), in DISCON's order.
fn controller_sample(s0: Ctl, speed_dev: R, ref_speed: R) -> Ctl {
    var s = s0;
    s.speed_filtered_dev = (ONE - CTL_FILTER_ALPHA) * speed_dev + CTL_FILTER_ALPHA * s.speed_filtered_dev;
    let w = ref_speed + s.speed_filtered_dev;
    let err = (ref_speed - CTL_PITCH_REF_SPEED) + s.speed_filtered_dev;
    let demand = torque_schedule(w, s.pitch);
    let max_step = CTL_MAX_TORQUE_RATE * CTL_DT;
    s.torque = s.torque + clampr(demand - s.torque, -max_step, max_step);
    let gk = ONE / (ONE + s.pitch / CTL_PITCH_KK);
    let ki = gk * CTL_PITCH_KI;
    s.speed_error_integral = clampr(s.speed_error_integral + err * CTL_DT, CTL_PITCH_MIN / ki, CTL_PITCH_MAX / ki);
    let command = clampr(gk * CTL_PITCH_KP * err + ki * s.speed_error_integral, CTL_PITCH_MIN, CTL_PITCH_MAX);
    let max_pitch_step = CTL_PITCH_MAX_RATE * CTL_DT;
    s.pitch = clampr(s.pitch + clampr(command - s.pitch, -max_pitch_step, max_pitch_step), CTL_PITCH_MIN, CTL_PITCH_MAX);
    return s;
}

// One sample of the speed-tracking PID (program/laws.rs tracking_sample).
fn tracking_sample(s0: Ctl, speed_dev: R, ref_speed: R, reference: R) -> Ctl {
    var s = s0;
    s.speed_filtered_dev = (ONE - CTL_TRACK_ALPHA) * speed_dev + CTL_TRACK_ALPHA * s.speed_filtered_dev;
    let e = (ref_speed - reference) + s.speed_filtered_dev;
    s.speed_error_integral = s.speed_error_integral + e * CTL_DT;
    let d = (e - s.error_prev) / CTL_DT;
    s.error_prev = e;
    let t = CTL_TRACK_KP * e + CTL_TRACK_KI * s.speed_error_integral + CTL_TRACK_KD * d;
    s.torque = clampr(t, -CTL_MAX_TORQUE, CTL_MAX_TORQUE);
    return s;
}

fn st(slot: u32, lane: u32) -> u32 {
    return slot * params.n_lanes + lane;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Every binding is used whatever the program, so that the pipeline's derived layout keeps
    // them all (a program without a Cq table would otherwise drop binding 1).
    _ = arrayLength(&cq_table);
    let lane = gid.x + gid.y * groups.x * 64u;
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
