//! LaneProgram -> WGSL. The template in shaders/lanes.wgsl holds the fixed algorithm (controller,
//! aerodynamics, trigonometry); this module writes the model-specific parts as straight-line code
//! with the program's constants inlined, in the same operation order as the CPU kernel, so that
//! both read the same program and round alike.

use super::super::Precision;
use crate::program::*;
use std::fmt::Write;

const TEMPLATE: &str = include_str!("../../../shaders/lanes.wgsl");

/// Where each per-lane quantity lives in the kernel's buffers (slot-major, one value per lane).
#[derive(Clone, Debug)]
pub struct Layout {
    pub n_dof: usize,
    pub n_state: usize,
    pub n_channel: usize,
    pub n_ripple: usize,
    pub n_ldd_bins: usize,
    /// lane_state slots: x[0..n_state], then these.
    pub slot_base: usize,
    pub slot_ctl: usize,
    pub slot_ripple_cos: usize,
    pub slot_ripple_sin: usize,
    pub slot_ripple_ref_inv: usize,
    pub slot_series_sum: usize,
    pub slot_rainflow_sum: usize,
    pub n_rainflow: usize,
    /// Emergency-stop feathering rate and dip voltage.
    pub slot_feather_rate: usize,
    pub slot_dip_voltage: usize,
    pub n_lane_state: usize,
    pub n_mesh: usize,
    /// lane_words: diverged, count, series slot, then the 7 event steps (WORD_EVENTS), then one
    /// contact flag per mesh.
    pub n_words: usize,
    /// ldd_steps holds the LDD bins, then per mesh the contact steps, contacts begun and the
    /// first contact's step + 1 of the chunk.
    pub n_step_counters: usize,
    /// accumulator slots: 4 per channel (mean, M2, min, max), then one per LDD bin.
    pub n_accumulators: usize,
}

impl Layout {
    pub fn new(p: &LaneProgram, n_rainflow: usize) -> Self {
        let n_dof = p.dofs.len();
        let n_state = p.n_state();
        let nc = p.channels.len();
        let n_ripple = p.header.n_ripple as usize;
        let slot_base = n_state;
        let slot_ctl = slot_base + 1;
        let slot_ripple_cos = slot_ctl + 5;
        let slot_ripple_sin = slot_ripple_cos + n_ripple;
        let slot_ripple_ref_inv = slot_ripple_sin + n_ripple;
        let slot_series_sum = slot_ripple_ref_inv + 1;
        Layout {
            n_dof,
            n_state,
            n_channel: nc,
            n_ripple,
            n_ldd_bins: p.n_ldd_bins(),
            slot_base,
            slot_ctl,
            slot_ripple_cos,
            slot_ripple_sin,
            slot_ripple_ref_inv,
            slot_series_sum,
            slot_rainflow_sum: slot_series_sum + nc,
            n_rainflow,
            slot_feather_rate: slot_series_sum + nc + n_rainflow,
            slot_dip_voltage: slot_series_sum + nc + n_rainflow + 1,
            n_lane_state: slot_series_sum + nc + n_rainflow + 2,
            n_mesh: p.meshes.len(),
            n_words: WORD_EVENTS + 7 + p.meshes.len(),
            n_step_counters: p.n_ldd_bins() + 3 * p.meshes.len(),
            n_accumulators: 4 * nc + p.n_ldd_bins(),
        }
    }
}

/// First lane_words slot of the event steps: dip start, dip end, disconnect, emergency stop,
/// connect, connect ramp, brake ramp.
pub const WORD_EVENTS: usize = 3;

/// Literals of the lanes' precision: the f64 value rounded once to the lane type, printed so
/// that it reads back exactly (Rust's shortest round-trip form).
#[derive(Clone, Copy)]
struct Lit(Precision);

impl Lit {
    fn of(self, x: f64) -> String {
        assert!(x.is_finite(), "the assembly writes finite constants");
        let s = match self.0 {
            Precision::F32 => format!("{:?}f", x as f32),
            Precision::F64 => format!("{x:?}lf"),
        };
        if s.starts_with('-') {
            format!("({s})")
        } else {
            s
        }
    }
}

/// What the kernel is specialised for besides the program: all enter as exact constants.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Specialisation {
    pub steps_per_sample: u32,
    pub series_every: u32,
    pub rainflow_channels: Vec<u32>,
    pub rainflow_every: u32,
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The WGSL source of a program's kernel.
pub fn generate(p: &LaneProgram, precision: Precision, spec: &Specialisation) -> String {
    let l = Lit(precision);
    let lay = Layout::new(p, spec.rainflow_channels.len());
    let real = match precision {
        Precision::F32 => "alias R = f32;",
        Precision::F64 => "alias R = f64;",
    };
    let src = TEMPLATE
        .replace("//@real", real)
        .replace("//@constants", &constants(p, l, spec))
        .replace("//@cq", &cq_line(p))
        .replace("//@load", &load(&lay))
        .replace("//@step", &step(p, &lay, l, spec))
        .replace("//@store", &store(&lay));
    debug_assert!(!src.contains("//@"), "every marker is filled");
    src
}

fn cq_line(p: &LaneProgram) -> String {
    if p.header.aero_model == AERO_HEIER {
        "    let cq = cq_heier_at(tsr, pitch);".into()
    } else {
        "    let cq = cq_lookup(tsr, pitch);".into()
    }
}

fn constants(p: &LaneProgram, l: Lit, spec: &Specialisation) -> String {
    let h = &p.header;
    let c = &p.controller;
    let mut o = String::new();
    let mut k = |name: &str, v: f64| {
        let _ = writeln!(o, "const {name}: R = {};", l.of(v));
    };
    use std::f64::consts::{FRAC_PI_2, PI, TAU};
    k("ZERO", 0.0);
    k("ONE", 1.0);
    k("TWO", 2.0);
    k("ONE_HALF", 0.5);
    k("PI", PI);
    k("HALF_PI", FRAC_PI_2);
    k("TWO_PI", TAU);
    k("INV_TWO_PI", 1.0 / TAU);
    for (i, v) in crate::program::real::SIN_TAYLOR.iter().enumerate() {
        k(&format!("SIN_C{i}"), *v);
    }
    k("DT", h.time_step_s);
    k("HALF_DT", 0.5 * h.time_step_s);
    k("SIXTH_DT", h.time_step_s / 6.0);
    k("REV_PER_RAD_STEP", h.time_step_s / TAU);
    k("INV_SPS", 1.0 / spec.steps_per_sample as f64);
    k("INV_SERIES_EVERY", 1.0 / spec.series_every.max(1) as f64);
    k("INV_RF_EVERY", 1.0 / spec.rainflow_every.max(1) as f64);
    k("ROTOR_RADIUS", h.rotor_radius_m);
    k(
        "AERO_K",
        0.5 * h.air_density_kgpm3 * PI * h.rotor_radius_m.powi(3),
    );
    k("HEIER_TSR_SCALE", h.heier_tsr_scale);
    let table = h.aero_model == AERO_CQ_TABLE;
    k("CQ_TSR0", if table { h.cq_tsr0 } else { 0.0 });
    k("CQ_DTSR", if table { h.cq_dtsr } else { 1.0 });
    k("CQ_PITCH0", if table { h.cq_pitch0_rad } else { 0.0 });
    k("CQ_DPITCH", if table { h.cq_dpitch_rad } else { 1.0 });
    k("CQ_TSR_TOP", h.cq_n_tsr.saturating_sub(2) as f64);
    k("CQ_PITCH_TOP", h.cq_n_pitch.saturating_sub(2) as f64);
    let last = h.cq_pitch0_rad + h.cq_n_pitch.saturating_sub(1) as f64 * h.cq_dpitch_rad;
    k("CQ_PITCH_LAST", if table { last } else { 0.0 });
    k("FEATHER", FRAC_PI_2);
    k(
        "CQ_INV_FEATHER_SPAN",
        if table { 1.0 / (FRAC_PI_2 - last) } else { 0.0 },
    );
    k("CTL_FILTER_ALPHA", c.filter_alpha);
    k("CTL_DT", c.sample_period_s);
    k("CTL_CUT_IN_SPEED", c.cut_in_speed_radps);
    k("CTL_REGION2_START", c.region2_start_radps);
    k("CTL_REGION2_END", c.region2_end_radps);
    k("CTL_RATED_SPEED", c.rated_speed_radps);
    k("CTL_REGION2_GAIN", c.region2_gain);
    k("CTL_SLOPE15", c.slope15);
    k("CTL_SLOPE25", c.slope25);
    k("CTL_SYNC_SPEED", c.sync_speed_radps);
    k("CTL_RATED_POWER", c.rated_power_w);
    k("CTL_MAX_TORQUE", c.max_torque_nm);
    k("CTL_MAX_TORQUE_RATE", c.max_torque_rate_nmps);
    k("CTL_REGION3_MIN_PITCH", c.region3_min_pitch_rad);
    k("CTL_PITCH_REF_SPEED", c.pitch_ref_speed_radps);
    k("CTL_PITCH_KP", c.pitch_kp);
    k("CTL_PITCH_KI", c.pitch_ki);
    k("CTL_PITCH_KK", c.pitch_kk_rad);
    k("CTL_PITCH_MIN", c.pitch_min_rad);
    k("CTL_PITCH_MAX", c.pitch_max_rad);
    k("CTL_PITCH_MAX_RATE", c.pitch_max_rate_radps);
    k("RATIO_GEN", p.dofs[h.generator_dof as usize].ratio);
    let e = &p.electrical;
    let dfig = e.model == GEN_DFIG;
    let (ird, irq) = crate::model::dfig_rotor_current_reference(e, h.pole_pairs, 1.0);
    k("EL_SLOPE", e.induction_slope_nms);
    k("EL_SYNC", e.induction_sync_radps);
    k("EL_PULL_OUT", e.induction_pull_out_nm);
    k("EL_CONNECT", e.induction_connect_radps);
    k("EL_RS", e.dfig_stator_resistance_ohm);
    k(
        "EL_INV_LS",
        if dfig {
            1.0 / e.dfig_stator_inductance_h
        } else {
            0.0
        },
    );
    k("EL_LM", e.dfig_magnetizing_h);
    k("EL_W_GRID", e.dfig_grid_radps);
    k("EL_V_PEAK", e.dfig_voltage_peak_v);
    k("EL_BANDWIDTH", e.dfig_current_bandwidth_radps);
    k("EL_IRD_PER_NM", if dfig { ird } else { 0.0 });
    k("EL_IRQ_REF", if dfig { irq } else { 0.0 });
    k("EL_TORQUE_FACTOR", 1.5 * h.pole_pairs);
    k("BRAKE_TORQUE", e.brake_torque_nm);
    k("BRAKE_FULL", e.brake_full_speed_radps);
    k(
        "INV_BRAKE_SPAN",
        1.0 / (e.brake_full_speed_radps - e.brake_off_speed_radps).max(1e-9),
    );
    k("CTL_SAMPLE", c.sample_period_s);
    k("CTL_TRACK_KP", c.track_kp);
    k("CTL_TRACK_KI", c.track_ki);
    k("CTL_TRACK_KD", c.track_kd);
    k("CTL_TRACK_ALPHA", c.track_filter_alpha);
    let _ = writeln!(o, "const CQ_N_PITCH: u32 = {}u;", h.cq_n_pitch);
    let _ = writeln!(o, "const EXC: u32 = {}u;", EXCITATION_CHANNELS);
    let _ = writeln!(o, "const SPS: u32 = {}u;", spec.steps_per_sample);
    let _ = writeln!(
        o,
        "const SERIES_EVERY: u32 = {}u;",
        spec.series_every.max(1)
    );
    let _ = writeln!(o, "const NC: u32 = {}u;", p.channels.len());
    let _ = writeln!(o, "const NRF: u32 = {}u;", spec.rainflow_channels.len());
    let _ = writeln!(o, "const RF_EVERY: u32 = {}u;", spec.rainflow_every.max(1));
    let _ = writeln!(
        o,
        "const CONTROLLER_EVERY: u32 = {}u;",
        h.controller_every.max(1)
    );
    o
}

fn load(lay: &Layout) -> String {
    let mut o = String::new();
    for i in 0..lay.n_state {
        let _ = writeln!(o, "    var x{i} = lane_state[st({i}u, lane)];");
    }
    let _ = writeln!(
        o,
        "    var base = lane_state[st({}u, lane)];",
        lay.slot_base
    );
    let c = lay.slot_ctl;
    let _ = writeln!(
        o,
        "    var ctl = Ctl(lane_state[st({}u, lane)], lane_state[st({}u, lane)], lane_state[st({}u, lane)], lane_state[st({}u, lane)], lane_state[st({}u, lane)]);",
        c,
        c + 1,
        c + 2,
        c + 3,
        c + 4
    );
    for j in 0..lay.n_ripple {
        let _ = writeln!(
            o,
            "    let rc{j} = lane_state[st({}u, lane)];\n    let rs{j} = lane_state[st({}u, lane)];",
            lay.slot_ripple_cos + j,
            lay.slot_ripple_sin + j
        );
    }
    let _ = writeln!(
        o,
        "    let ref_inv = lane_state[st({}u, lane)];",
        lay.slot_ripple_ref_inv
    );
    let _ = writeln!(o, "    let INF = R(bitcast<f32>(params.inf_bits));");
    for (j, name) in [
        "ev_dip_start",
        "ev_dip_end",
        "ev_disconnect",
        "ev_estop",
        "ev_connect",
        "ev_connect_ramp",
        "ev_brake_ramp",
    ]
    .iter()
    .enumerate()
    {
        let _ = writeln!(
            o,
            "    let {name} = lane_words[st({}u, lane)];",
            WORD_EVENTS + j
        );
    }
    let _ = writeln!(
        o,
        "    let feather_rate = lane_state[st({}u, lane)];",
        lay.slot_feather_rate
    );
    let _ = writeln!(
        o,
        "    let dip_voltage = lane_state[st({}u, lane)];",
        lay.slot_dip_voltage
    );
    for m in 0..lay.n_mesh {
        let _ = writeln!(
            o,
            "    var in_contact{m} = lane_words[st({}u, lane)];",
            WORD_EVENTS + 7 + m
        );
    }
    for ch in 0..lay.n_channel {
        let _ = writeln!(
            o,
            "    var ss{ch} = lane_state[st({}u, lane)];",
            lay.slot_series_sum + ch
        );
        let _ = writeln!(
            o,
            "    var mean{ch} = ZERO;\n    var m2{ch} = ZERO;\n    var mn{ch} = INF;\n    var mx{ch} = -INF;"
        );
    }
    for j in 0..lay.n_rainflow {
        let _ = writeln!(
            o,
            "    var rf{j} = lane_state[st({}u, lane)];",
            lay.slot_rainflow_sum + j
        );
    }
    let _ = writeln!(o, "    if (params.chunk_start == 0u) {{");
    for ch in 0..lay.n_channel {
        for (j, name) in ["mean", "m2", "mn", "mx"].iter().enumerate() {
            let _ = writeln!(
                o,
                "        {name}{ch} = accumulators[st({}u, lane)];",
                4 * ch + j
            );
        }
    }
    let _ = writeln!(o, "    }}");
    o
}

fn store(lay: &Layout) -> String {
    let mut o = String::new();
    let re = 2 * lay.n_dof;
    let _ = writeln!(
        o,
        "    if (params.chunk_end == 1u) {{\n        // Re-base the reference speed: the state keeps only the change within a chunk, and the\n        // controller's filter, a deviation from the base's generator speed, moves with it.\n        let new_base = base + x{re};\n        ctl.speed_filtered_dev = ctl.speed_filtered_dev - (RATIO_GEN * new_base - RATIO_GEN * base);\n        base = new_base;\n        x{re} = ZERO;\n    }}"
    );
    for i in 0..lay.n_state {
        let _ = writeln!(o, "    lane_state[st({i}u, lane)] = x{i};");
    }
    let _ = writeln!(o, "    lane_state[st({}u, lane)] = base;", lay.slot_base);
    for m in 0..lay.n_mesh {
        let _ = writeln!(
            o,
            "    lane_words[st({}u, lane)] = in_contact{m};",
            WORD_EVENTS + 7 + m
        );
    }
    for (j, f) in [
        "speed_filtered_dev",
        "torque",
        "pitch",
        "speed_error_integral",
        "error_prev",
    ]
    .iter()
    .enumerate()
    {
        let _ = writeln!(
            o,
            "    lane_state[st({}u, lane)] = ctl.{f};",
            lay.slot_ctl + j
        );
    }
    for j in 0..lay.n_rainflow {
        let _ = writeln!(
            o,
            "    lane_state[st({}u, lane)] = rf{j};",
            lay.slot_rainflow_sum + j
        );
    }
    for ch in 0..lay.n_channel {
        let _ = writeln!(
            o,
            "    lane_state[st({}u, lane)] = ss{ch};",
            lay.slot_series_sum + ch
        );
        for (j, name) in ["mean", "m2", "mn", "mx"].iter().enumerate() {
            let _ = writeln!(
                o,
                "    accumulators[st({}u, lane)] = {name}{ch};",
                4 * ch + j
            );
        }
    }
    o
}

/// Straight-line right-hand side at stage `s`, reading state `input(i)` and writing `k{s}_{i}`;
/// stage 0 also names the recorded quantities the channels read.
fn rhs(
    p: &LaneProgram,
    l: Lit,
    s: usize,
    input: &dyn Fn(usize) -> String,
    n_harm: usize,
) -> String {
    let mut o = String::new();
    let n = p.dofs.len();
    let g = p.phase_groups.len();
    let pf = format!("s{s}_");
    let w = |o: &mut String, line: String| {
        let _ = writeln!(o, "        {line}");
    };
    w(&mut o, format!("let {pf}wref = base + {};", input(2 * n)));
    for (i, d) in p.dofs.iter().enumerate() {
        w(
            &mut o,
            format!(
                "let {pf}om{i} = {} * {pf}wref + {};",
                l.of(d.ratio),
                input(n + i)
            ),
        );
        w(&mut o, format!("var {pf}q{i} = ZERO;"));
    }
    for (si, sp) in p.springs.iter().enumerate() {
        // A ball bearing's contacts stand in for its springs' stiffness; each spring in the
        // CPU kernel's order of operations (KSpring::Two, KSpring::Many).
        let balls = p.ball_bearing_of_spring(si).is_some();
        let (a, sa, k, c) = (
            sp.a as usize,
            l.of(sp.s_a),
            l.of(if balls { 0.0 } else { sp.stiffness }),
            l.of(sp.damping),
        );
        if sp.s_c != [0.0; 2] {
            let terms = sp.terms();
            let sum = |off: usize| {
                terms
                    .iter()
                    .map(|(d, g)| format!("{} * {}", l.of(*g), input(off + d)))
                    .collect::<Vec<_>>()
                    .join(" + ")
            };
            w(
                &mut o,
                format!("let {pf}ld{si} = {k} * ({}) + {c} * ({});", sum(0), sum(n)),
            );
            for (d, g) in &terms {
                w(
                    &mut o,
                    format!("{pf}q{d} = {pf}q{d} - {} * {pf}ld{si};", l.of(*g)),
                );
            }
        } else if sp.b == GROUND {
            w(
                &mut o,
                format!(
                    "let {pf}ld{si} = {k} * {sa} * {} + {c} * {sa} * {};",
                    input(a),
                    input(n + a)
                ),
            );
            w(&mut o, format!("{pf}q{a} = {pf}q{a} - {sa} * {pf}ld{si};"));
        } else {
            let (b, sb) = (sp.b as usize, l.of(sp.s_b));
            w(
                &mut o,
                format!(
                    "let {pf}ld{si} = {k} * ({sa} * {} - {sb} * {}) + {c} * ({sa} * {} - {sb} * {});",
                    input(a),
                    input(b),
                    input(n + a),
                    input(n + b)
                ),
            );
            w(&mut o, format!("{pf}q{b} = {pf}q{b} + {sb} * {pf}ld{si};"));
            w(&mut o, format!("{pf}q{a} = {pf}q{a} - {sa} * {pf}ld{si};"));
        }
    }
    if n_harm > 0 {
        for gi in 0..g {
            w(
                &mut o,
                format!("let {pf}h{gi} = sin_cos({});", input(2 * n + 1 + gi)),
            );
            w(&mut o, format!("let {pf}hs{gi}_0 = {pf}h{gi}.x;"));
            w(&mut o, format!("let {pf}hc{gi}_0 = {pf}h{gi}.y;"));
            for h in 1..n_harm {
                w(
                    &mut o,
                    format!(
                        "let {pf}hs{gi}_{h} = {pf}hs{gi}_{m} * {pf}hc{gi}_0 + {pf}hc{gi}_{m} * {pf}hs{gi}_0;",
                        m = h - 1
                    ),
                );
                w(
                    &mut o,
                    format!(
                        "let {pf}hc{gi}_{h} = {pf}hc{gi}_{m} * {pf}hc{gi}_0 - {pf}hs{gi}_{m} * {pf}hs{gi}_0;",
                        m = h - 1
                    ),
                );
            }
        }
    }
    for (bi, b) in p.ball_bearings.iter().enumerate() {
        // The balls' Hertzian contacts, in the CPU kernel's order (program::laws::ball_contacts).
        let (x, y, gi) = (
            p.springs[b.springs[0] as usize].a,
            p.springs[b.springs[1] as usize].a,
            b.phase_group,
        );
        w(&mut o, format!("var {pf}bx{bi} = ZERO;"));
        w(&mut o, format!("var {pf}by{bi} = ZERO;"));
        for j in 0..b.n_balls {
            let a = std::f64::consts::TAU * j as f64 / b.n_balls as f64;
            let (cj, sj) = (l.of(a.cos()), l.of(a.sin()));
            w(
                &mut o,
                format!("let {pf}bc{bi}_{j} = {pf}hc{gi}_0 * {cj} - {pf}hs{gi}_0 * {sj};"),
            );
            w(
                &mut o,
                format!("let {pf}bs{bi}_{j} = {pf}hs{gi}_0 * {cj} + {pf}hc{gi}_0 * {sj};"),
            );
            w(
                &mut o,
                format!(
                    "let {pf}bd{bi}_{j} = max({} * {pf}bc{bi}_{j} + {} * {pf}bs{bi}_{j} - {}, ZERO);",
                    input(x as usize),
                    input(y as usize),
                    l.of(b.radial_clearance_m)
                ),
            );
            w(
                &mut o,
                format!(
                    "let {pf}bf{bi}_{j} = {} * {pf}bd{bi}_{j} * sqrt({pf}bd{bi}_{j});",
                    l.of(b.contact_stiffness)
                ),
            );
            w(
                &mut o,
                format!("{pf}bx{bi} = {pf}bx{bi} + {pf}bf{bi}_{j} * {pf}bc{bi}_{j};"),
            );
            w(
                &mut o,
                format!("{pf}by{bi} = {pf}by{bi} + {pf}bf{bi}_{j} * {pf}bs{bi}_{j};"),
            );
        }
        w(&mut o, format!("{pf}q{x} = {pf}q{x} - {pf}bx{bi};"));
        w(&mut o, format!("{pf}q{y} = {pf}q{y} - {pf}by{bi};"));
    }
    for (mi, m) in p.meshes.iter().enumerate() {
        let terms: Vec<(usize, f64)> = m.terms().collect();
        let gi = m.phase_group as usize;
        let sum = |off: usize| {
            if terms.is_empty() {
                return "ZERO".to_string();
            }
            terms
                .iter()
                .map(|(d, gj)| format!("{} * {}", l.of(*gj), input(off + d)))
                .collect::<Vec<_>>()
                .join(" + ")
        };
        let ste: Vec<String> = m
            .ste_terms()
            .into_iter()
            .map(|(h, a, b)| {
                format!(
                    "({} * {pf}hs{gi}_{h} + {} * {pf}hc{gi}_{h})",
                    l.of(a),
                    l.of(b)
                )
            })
            .collect();
        if ste.is_empty() {
            w(&mut o, format!("let {pf}dl{mi} = {};", sum(0)));
        } else {
            // The transmission error, summed from zero in the CPU kernel's order.
            let e = ste
                .iter()
                .fold("ZERO".to_string(), |a, t| format!("({a} + {t})"));
            w(&mut o, format!("let {pf}dl{mi} = ({}) - {e};", sum(0)));
        }
        w(&mut o, format!("let {pf}rt{mi} = {};", sum(n)));
        // k(phi) factor: 1 + sum over harmonics of (a sin + b cos), in the CPU kernel's order.
        let mut kf = "ONE".to_string();
        for h in 0..n_harm {
            let (cs, cc) = (m.sin_coef[h], m.cos_coef[h]);
            let term = match (cs != 0.0, cc != 0.0) {
                (false, false) => continue,
                (true, false) => format!("{} * {pf}hs{gi}_{h}", l.of(cs)),
                (false, true) => format!("{} * {pf}hc{gi}_{h}", l.of(cc)),
                (true, true) => format!(
                    "({} * {pf}hs{gi}_{h} + {} * {pf}hc{gi}_{h})",
                    l.of(cs),
                    l.of(cc)
                ),
            };
            kf = format!("{kf} + {term}");
        }
        let hb = l.of(m.half_backlash);
        w(
            &mut o,
            format!(
                "let {pf}ov{mi} = maxr({pf}dl{mi} - {hb}, ZERO) + minr({pf}dl{mi} + {hb}, ZERO);"
            ),
        );
        w(
            &mut o,
            format!(
                "let {pf}f{mi} = {} * ({kf}) * {pf}ov{mi} + select(ZERO, {} * {pf}rt{mi}, {pf}ov{mi} != ZERO);",
                l.of(m.stiffness_mean),
                l.of(m.damping)
            ),
        );
        for (d, gj) in &terms {
            w(
                &mut o,
                format!("{pf}q{d} = {pf}q{d} - {} * {pf}f{mi};", l.of(*gj)),
            );
        }
        let fric = m.friction_terms();
        if !fric.is_empty() {
            // Tooth friction, in the CPU kernel's order: contact position, sliding speed,
            // smoothed Coulomb force, generalised forces.
            w(
                &mut o,
                format!(
                    "let {pf}fu{mi} = {} * {} + {};",
                    input(2 * n + 1 + gi),
                    l.of(1.0 / std::f64::consts::TAU),
                    l.of(m.phase_offset_rad / std::f64::consts::TAU)
                ),
            );
            w(
                &mut o,
                format!(
                    "let {pf}fs{mi} = {} * ({pf}fu{mi} - floor({pf}fu{mi}) - {});",
                    l.of(m.base_pitch_m),
                    l.of(0.5)
                ),
            );
            let vs = fric
                .iter()
                .map(|(d, h0, h1)| {
                    format!("{pf}om{d} * ({} + {pf}fs{mi} * {})", l.of(*h0), l.of(*h1))
                })
                .fold("ZERO".to_string(), |a, t| format!("({a} + {t})"));
            w(
                &mut o,
                format!(
                    "let {pf}fv{mi} = {vs} * {};",
                    l.of(1.0 / m.friction_speed_mps)
                ),
            );
            w(
                &mut o,
                format!(
                    "let {pf}ff{mi} = {} * abs({pf}f{mi}) * ({pf}fv{mi} / (ONE + abs({pf}fv{mi})));",
                    l.of(m.friction_coefficient)
                ),
            );
            for (d, h0, h1) in &fric {
                w(
                    &mut o,
                    format!(
                        "{pf}q{d} = {pf}q{d} - {pf}ff{mi} * ({} + {pf}fs{mi} * {});",
                        l.of(*h0),
                        l.of(*h1)
                    ),
                );
            }
        }
    }
    for (ui, u) in p.unbalances.iter().enumerate() {
        // The offset mass centre's centrifugal force, in the CPU kernel's order.
        let (rot, x, y, gi) = (u.dofs[0], u.dofs[1], u.dofs[2], u.phase_group);
        w(
            &mut o,
            format!(
                "let {pf}ub{ui} = {} * {pf}om{rot} * {pf}om{rot};",
                l.of(u.mass_eccentricity_kgm)
            ),
        );
        w(
            &mut o,
            format!("{pf}q{x} = {pf}q{x} + {pf}ub{ui} * {pf}hc{gi}_0;"),
        );
        w(
            &mut o,
            format!("{pf}q{y} = {pf}q{y} + {pf}ub{ui} * {pf}hs{gi}_0;"),
        );
    }
    let gen = p.header.generator_dof as usize;
    if p.header.aero_model == AERO_INPUT {
        w(&mut o, format!("let {pf}aero = ex{s}_1;"));
    } else {
        w(
            &mut o,
            format!("let {pf}aero = aero_torque({pf}wref, ex{s}_0, ctl.pitch);"),
        );
    }
    let demand = if p.header.generator_from_input == 1 {
        format!("ex{s}_2")
    } else {
        "ctl.torque".to_string()
    };
    let n_r = p.header.n_ripple as usize;
    if n_r > 0 {
        let orders = &p.header.ripple_orders[..n_r];
        let base = orders.iter().fold(0, |a, &o| gcd(a, o)).max(1);
        w(
            &mut o,
            format!(
                "let {pf}r1 = sin_cos({} * {});",
                l.of(base as f64),
                input(2 * n + 1 + g)
            ),
        );
        w(&mut o, format!("var {pf}rs = {pf}r1.x;"));
        w(&mut o, format!("var {pf}rc = {pf}r1.y;"));
        let mut kk = 1;
        let mut ripple = String::new();
        for (j, &ord) in orders.iter().enumerate() {
            let step = ord / base;
            while kk < step {
                w(
                    &mut o,
                    format!(
                        "let {pf}rn{kk} = vec2<R>({pf}rs * {pf}r1.y + {pf}rc * {pf}r1.x, {pf}rc * {pf}r1.y - {pf}rs * {pf}r1.x);"
                    ),
                );
                w(&mut o, format!("{pf}rs = {pf}rn{kk}.x;"));
                w(&mut o, format!("{pf}rc = {pf}rn{kk}.y;"));
                kk += 1;
            }
            w(
                &mut o,
                format!("let {pf}rt_{j} = rc{j} * {pf}rc + rs{j} * {pf}rs;"),
            );
            ripple = if j == 0 {
                format!("{pf}rt_{j}")
            } else {
                format!("({ripple} + {pf}rt_{j})")
            };
        }
        w(&mut o, format!("let {pf}demand0 = {demand};"));
        w(
            &mut o,
            format!(
                "let {pf}demand = {pf}demand0 + select(ONE, {pf}demand0 * ref_inv, ref_inv > ZERO) * {ripple};"
            ),
        );
    } else {
        w(&mut o, format!("let {pf}demand = {demand};"));
    }
    let el0 = 2 * n + 2 + g;
    match p.electrical.model {
        GEN_INDUCTION => {
            w(&mut o, format!("let {pf}wg = {pf}om{gen};"));
            w(&mut o, format!("let {pf}law = clampr(EL_SLOPE * ({pf}wg - EL_SYNC), -EL_PULL_OUT, EL_PULL_OUT);"));
            w(
                &mut o,
                format!("let {pf}gt0 = select(ZERO, {pf}law, {pf}wg >= EL_CONNECT);"),
            );
        }
        GEN_DFIG => {
            let (psd, psq) = (input(el0), input(el0 + 1));
            let ideal = p.electrical.dfig_current_bandwidth_radps <= 0.0;
            let (ird, irq) = if ideal {
                (
                    format!("({pf}demand * EL_IRD_PER_NM)"),
                    "EL_IRQ_REF".to_string(),
                )
            } else {
                (input(el0 + 2), input(el0 + 3))
            };
            w(
                &mut o,
                format!("let {pf}isd = ({psd} - EL_LM * {ird}) * EL_INV_LS;"),
            );
            w(
                &mut o,
                format!("let {pf}isq = ({psq} - EL_LM * {irq}) * EL_INV_LS;"),
            );
            w(&mut o, format!("let {pf}vd = vfac * EL_V_PEAK;"));
            w(
                &mut o,
                format!("let k{s}_{el0} = {pf}vd - EL_RS * {pf}isd + EL_W_GRID * {psq};"),
            );
            w(
                &mut o,
                format!(
                    "let k{s}_{} = -(EL_RS * {pf}isq) - EL_W_GRID * {psd};",
                    el0 + 1
                ),
            );
            if ideal {
                w(&mut o, format!("let k{s}_{} = ZERO;", el0 + 2));
                w(&mut o, format!("let k{s}_{} = ZERO;", el0 + 3));
            } else {
                w(
                    &mut o,
                    format!(
                        "let k{s}_{} = EL_BANDWIDTH * ({pf}demand * EL_IRD_PER_NM - {ird});",
                        el0 + 2
                    ),
                );
                w(
                    &mut o,
                    format!(
                        "let k{s}_{} = EL_BANDWIDTH * (EL_IRQ_REF - {irq});",
                        el0 + 3
                    ),
                );
            }
            w(
                &mut o,
                format!("let {pf}te = {psd} * {pf}isq - {psq} * {pf}isd;"),
            );
            w(
                &mut o,
                format!("let {pf}gt0 = -(EL_TORQUE_FACTOR * {pf}te);"),
            );
        }
        _ => w(&mut o, format!("let {pf}gt0 = {pf}demand;")),
    }
    w(&mut o, format!("let {pf}gt = {pf}gt0 * connection;"));
    w(
        &mut o,
        format!("let {pf}brake = BRAKE_TORQUE * brake_factor * clampr(({pf}om{gen} - BRAKE_FULL) * INV_BRAKE_SPAN + ONE, ZERO, ONE);"),
    );
    w(&mut o, format!("{pf}q0 = {pf}q0 + {pf}aero;"));
    w(&mut o, format!("{pf}q{gen} = {pf}q{gen} - {pf}gt;"));
    w(&mut o, format!("{pf}q{gen} = {pf}q{gen} - {pf}brake;"));
    w(
        &mut o,
        format!(
            "let {pf}alpha = {pf}q0 * {};",
            l.of(1.0 / p.dofs[0].inertia)
        ),
    );
    // Derivatives, in the state layout: psi[n], psi'[n], reference speed, phases, electrical angle.
    w(&mut o, format!("let k{s}_0 = ZERO;"));
    w(&mut o, format!("let k{s}_{n} = ZERO;"));
    for i in 1..n {
        w(&mut o, format!("let k{s}_{i} = {};", input(n + i)));
        w(
            &mut o,
            format!(
                "let k{s}_{} = {pf}q{i} * {} - {} * {pf}alpha;",
                n + i,
                l.of(1.0 / p.dofs[i].inertia),
                l.of(p.dofs[i].ratio)
            ),
        );
    }
    w(&mut o, format!("let k{s}_{} = {pf}alpha;", 2 * n));
    for (gi, grp) in p.phase_groups.iter().enumerate() {
        w(
            &mut o,
            format!(
                "let k{s}_{} = {} * {pf}om{} + {} * {pf}om{};",
                2 * n + 1 + gi,
                l.of(grp.rate[0]),
                grp.dofs[0],
                l.of(grp.rate[1]),
                grp.dofs[1]
            ),
        );
    }
    w(
        &mut o,
        format!(
            "let k{s}_{} = {} * {pf}om{gen};",
            2 * n + 1 + g,
            l.of(p.header.pole_pairs)
        ),
    );
    o
}

/// The channel values recorded at stage 0, as the CPU kernel's `channel_values` computes them.
/// A support spring's load at stage 0: with a ball bearing's contacts where it has them.
fn support_load(p: &LaneProgram, si: usize) -> String {
    match p.ball_bearing_of_spring(si) {
        Some((bi, axis)) => format!("(s0_ld{si} + s0_b{}{bi})", ["x", "y"][axis]),
        None => format!("s0_ld{si}"),
    }
}

fn channel_expr(p: &LaneProgram, l: Lit, c: &Channel) -> String {
    let sc = l.of(c.scale);
    let i = c.index;
    let q = match c.kind {
        CH_DOF_SPEED => format!("s0_om{i}"),
        CH_SPRING_LOAD => support_load(p, i as usize),
        CH_BEARING_LOAD => {
            // program::laws::bearing_equivalent_load, as one expression.
            let b = &p.bearing_loads[i as usize];
            let f = |k: usize| {
                if b.springs[k] == GROUND {
                    "ZERO".to_string()
                } else {
                    support_load(p, b.springs[k] as usize)
                }
            };
            let fr = format!(
                "({} * sqrt({x} * {x} + {y} * {y}))",
                l.of(b.radial_share),
                x = f(0),
                y = f(1)
            );
            let fa = format!("({} * abs({}))", l.of(b.axial_share), f(2));
            format!(
                "select({} * {fr} + {} * {fa}, {fr}, {fa} == ZERO || ({fr} > ZERO && {fa} <= {} * {fr}))",
                l.of(b.x),
                l.of(b.y),
                l.of(b.e)
            )
        }
        CH_MESH_FORCE => format!("s0_f{i}"),
        CH_AERO_TORQUE => "s0_aero".into(),
        CH_GENERATOR_TORQUE => "s0_gt".into(),
        CH_WIND_SPEED => "ex0_0".into(),
        CH_PITCH => "ctl.pitch".into(),
        CH_BRAKE_TORQUE => "s0_brake".into(),
        CH_GRID_VOLTAGE => "vfac".into(),
        CH_GENERATOR_POWER => {
            return format!("{sc} * s0_gt * s0_om{}", p.header.generator_dof);
        }
        other => unreachable!("channel kind {other} is written by the assembly"),
    };
    format!("{sc} * {q}")
}

fn step(p: &LaneProgram, lay: &Layout, l: Lit, spec: &Specialisation) -> String {
    let mut o = String::new();
    let n = lay.n_dof;
    let ns = lay.n_state;
    let gen = p.header.generator_dof as usize;
    let n_harm = p.n_stiffness_harmonics();
    let w = |o: &mut String, line: String| {
        let _ = writeln!(o, "        {line}");
    };
    w(&mut o, "if (istep % CONTROLLER_EVERY == 0u) {".into());
    w(
        &mut o,
        "    if (ev_estop != NEVER && istep >= ev_estop) {".into(),
    );
    w(
        &mut o,
        "        ctl.pitch = minr(ctl.pitch + feather_rate * CTL_SAMPLE, CTL_PITCH_MAX);".into(),
    );
    if p.header.generator_from_input == 2 {
        // Speed tracking: the reference at this step from the lane's excitation window.
        w(&mut o, "    } else {".into());
        w(
            &mut o,
            "        let ti = istep / SPS - params.exc_first;".into(),
        );
        w(&mut o, "        let tu = R(istep % SPS) * INV_SPS;".into());
        w(
            &mut o,
            "        let t0 = excitation[(ti * EXC + 2u) * params.n_lanes + lane];".into(),
        );
        w(
            &mut o,
            "        let t1 = excitation[((ti + 1u) * EXC + 2u) * params.n_lanes + lane];".into(),
        );
        w(
            &mut o,
            format!(
                "        ctl = tracking_sample(ctl, RATIO_GEN * x{} + x{}, RATIO_GEN * base, t0 + tu * (t1 - t0));",
                2 * n,
                n + gen
            ),
        );
        w(&mut o, "    }".into());
    } else {
        w(&mut o, "    } else {".into());
        w(
            &mut o,
            format!(
                "        ctl = controller_sample(ctl, RATIO_GEN * x{} + x{}, RATIO_GEN * base);",
                2 * n,
                n + gen
            ),
        );
        w(&mut o, "    }".into());
    }
    w(&mut o, "}".into());
    // The lane's event factors at this step (solve/cpu.rs event_factors).
    w(&mut o, "var connection = ONE;".into());
    w(
        &mut o,
        "if ((ev_disconnect != NEVER && istep >= ev_disconnect) || istep < ev_connect) {".into(),
    );
    w(&mut o, "    connection = ZERO;".into());
    w(
        &mut o,
        "} else if (istep < ev_connect + ev_connect_ramp) {".into(),
    );
    w(
        &mut o,
        "    connection = R(istep - ev_connect) / R(ev_connect_ramp);".into(),
    );
    w(&mut o, "}".into());
    w(&mut o, "let in_dip = (ev_dip_start != NEVER && istep >= ev_dip_start) && !(ev_dip_end != NEVER && istep >= ev_dip_end);".into());
    w(
        &mut o,
        "let vfac = select(ONE, dip_voltage, in_dip);".into(),
    );
    w(&mut o, "var brake_factor = ZERO;".into());
    w(
        &mut o,
        "if (ev_estop != NEVER && istep >= ev_estop) {".into(),
    );
    w(
        &mut o,
        "    brake_factor = minr(R(istep - ev_estop) / R(max(ev_brake_ramp, 1u)), ONE);".into(),
    );
    w(&mut o, "}".into());
    // Excitation at t_n, t_n + dt/2 and t_n + dt from the integer step count.
    w(&mut o, "let si = istep / SPS - params.exc_first;".into());
    w(&mut o, "let rr = R(istep % SPS);".into());
    for c in 0..EXCITATION_CHANNELS {
        w(
            &mut o,
            format!("let e0_{c} = excitation[(si * EXC + {c}u) * params.n_lanes + lane];"),
        );
        w(
            &mut o,
            format!("let e1_{c} = excitation[((si + 1u) * EXC + {c}u) * params.n_lanes + lane];"),
        );
    }
    for (s, frac) in [(0, "ZERO"), (1, "ONE_HALF"), (3, "ONE")] {
        w(&mut o, format!("let u{s} = (rr + {frac}) * INV_SPS;"));
        for c in 0..EXCITATION_CHANNELS {
            w(
                &mut o,
                format!("let ex{s}_{c} = e0_{c} + u{s} * (e1_{c} - e0_{c});"),
            );
        }
    }
    for c in 0..EXCITATION_CHANNELS {
        w(&mut o, format!("let ex2_{c} = ex1_{c};"));
    }
    o.push_str(&rhs(p, l, 0, &|i| format!("x{i}"), n_harm));
    for i in 0..ns {
        w(&mut o, format!("let t1_{i} = x{i} + HALF_DT * k0_{i};"));
    }
    o.push_str(&rhs(p, l, 1, &|i| format!("t1_{i}"), n_harm));
    for i in 0..ns {
        w(&mut o, format!("let t2_{i} = x{i} + HALF_DT * k1_{i};"));
    }
    o.push_str(&rhs(p, l, 2, &|i| format!("t2_{i}"), n_harm));
    for i in 0..ns {
        w(&mut o, format!("let t3_{i} = x{i} + DT * k2_{i};"));
    }
    o.push_str(&rhs(p, l, 3, &|i| format!("t3_{i}"), n_harm));
    for i in 0..ns {
        w(
            &mut o,
            format!("x{i} = x{i} + SIXTH_DT * (k0_{i} + TWO * (k1_{i} + k2_{i}) + k3_{i});"),
        );
    }
    // Phases stay wrapped in [0, 2 pi) so that f32 keeps their digits.
    for i in 2 * n + 1..2 * n + 2 + p.phase_groups.len() {
        w(
            &mut o,
            format!("x{i} = x{i} - TWO_PI * floor(x{i} * INV_TWO_PI);"),
        );
    }
    // Counter-flank contacts, every step (solve/cpu.rs).
    let nb = p.n_ldd_bins();
    for m in 0..p.meshes.len() {
        w(&mut o, format!("if (s0_ov{m} < ZERO) {{"));
        w(
            &mut o,
            format!("    let cs{m} = st({}u, lane);", nb + 3 * m),
        );
        w(
            &mut o,
            format!("    ldd_steps[cs{m}] = ldd_steps[cs{m}] + 1u;"),
        );
        w(&mut o, format!("    if (in_contact{m} == 0u) {{"));
        w(
            &mut o,
            format!("        let ce{m} = st({}u, lane);", nb + 3 * m + 1),
        );
        w(
            &mut o,
            format!("        ldd_steps[ce{m}] = ldd_steps[ce{m}] + 1u;"),
        );
        w(
            &mut o,
            format!("        let cf{m} = st({}u, lane);", nb + 3 * m + 2),
        );
        w(
            &mut o,
            format!("        if (ldd_steps[cf{m}] == 0u) {{ ldd_steps[cf{m}] = istep + 1u; }}"),
        );
        w(&mut o, "    }".into());
        w(&mut o, format!("    in_contact{m} = 1u;"));
        w(&mut o, "} else {".into());
        w(&mut o, format!("    in_contact{m} = 0u;"));
        w(&mut o, "}".into());
    }
    let nc = lay.n_channel;
    for (c, ch) in p.channels.iter().enumerate() {
        w(&mut o, format!("let v{c} = {};", channel_expr(p, l, ch)));
    }
    let sum = (0..nc)
        .map(|c| format!("v{c}"))
        .collect::<Vec<_>>()
        .join(" + ");
    w(
        &mut o,
        format!(
            "if (diverged == 0u && !is_finite({})) {{",
            if nc == 0 { "ZERO".into() } else { sum }
        ),
    );
    w(&mut o, "    diverged = istep + 1u;".into());
    w(&mut o, "}".into());
    w(
        &mut o,
        "if (istep >= params.stats_from_step && diverged == 0u) {".into(),
    );
    w(&mut o, "    count = count + 1u;".into());
    w(&mut o, "    let inv = ONE / R(count);".into());
    for c in 0..nc {
        w(&mut o, format!("    let d{c} = v{c} - mean{c};"));
        w(&mut o, format!("    mean{c} = mean{c} + d{c} * inv;"));
        w(
            &mut o,
            format!("    m2{c} = m2{c} + d{c} * (v{c} - mean{c});"),
        );
        w(&mut o, format!("    mn{c} = minr(mn{c}, v{c});"));
        w(&mut o, format!("    mx{c} = maxr(mx{c}, v{c});"));
    }
    let mut off = 0usize;
    for (li, d) in p.ldds.iter().enumerate() {
        w(
            &mut o,
            format!(
                "    let at{li} = {off}u + u32(clampr(floor((v{} - {}) * {} + ONE), ZERO, {}));",
                d.channel,
                l.of(d.lo),
                l.of(1.0 / d.width),
                l.of(d.n_bins as f64 + 1.0)
            ),
        );
        w(
            &mut o,
            format!(
                "    let rv{li} = abs({} * s0_om{} + {} * s0_om{}) * REV_PER_RAD_STEP;",
                l.of(d.speed_coef[0]),
                d.speed_dofs[0],
                l.of(d.speed_coef[1]),
                d.speed_dofs[1]
            ),
        );
        w(
            &mut o,
            format!("    let ai{li} = st({}u + at{li}, lane);", 4 * nc),
        );
        w(
            &mut o,
            format!("    accumulators[ai{li}] = accumulators[ai{li}] + rv{li};"),
        );
        w(&mut o, format!("    let bi{li} = st(at{li}, lane);"));
        w(
            &mut o,
            format!("    ldd_steps[bi{li}] = ldd_steps[bi{li}] + 1u;"),
        );
        off += d.n_bins as usize + 2;
    }
    w(&mut o, "}".into());
    if !spec.rainflow_channels.is_empty() {
        w(&mut o, "if (istep >= params.stats_from_step) {".into());
        for (j, c) in spec.rainflow_channels.iter().enumerate() {
            w(&mut o, format!("    rf{j} = rf{j} + v{c};"));
        }
        w(
            &mut o,
            "    if ((istep + 1u - params.stats_from_step) % RF_EVERY == 0u) {".into(),
        );
        w(
            &mut o,
            "        let rb = (istep + 1u - params.stats_from_step) / RF_EVERY - 1u - params.rf_first_block;".into(),
        );
        for j in 0..spec.rainflow_channels.len() {
            w(
                &mut o,
                format!(
                    "        series_out[params.rf_offset + (rb * NRF + {j}u) * params.n_lanes + lane] = rf{j} * INV_RF_EVERY;"
                ),
            );
            w(&mut o, format!("        rf{j} = ZERO;"));
        }
        w(&mut o, "    }".into());
        w(&mut o, "}".into());
    }
    if spec.series_every > 0 {
        w(
            &mut o,
            "if (series_slot != NO_SERIES && istep >= params.series_from_step && istep < params.series_to_step) {".into(),
        );
        for c in 0..nc {
            w(&mut o, format!("    ss{c} = ss{c} + v{c};"));
        }
        w(
            &mut o,
            "    if ((istep + 1u) % SERIES_EVERY == 0u) {".into(),
        );
        w(
            &mut o,
            "        let blk = (istep + 1u) / SERIES_EVERY - 1u - params.series_first_block;"
                .into(),
        );
        for c in 0..nc {
            w(
                &mut o,
                format!(
                    "        series_out[(blk * NC + {c}u) * params.n_series + series_slot] = ss{c} * INV_SERIES_EVERY;"
                ),
            );
            w(&mut o, format!("        ss{c} = ZERO;"));
        }
        w(&mut o, "    }".into());
        w(&mut o, "}".into());
    }
    o
}
