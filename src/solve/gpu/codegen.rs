//! LaneProgram -> WGSL: the kernel's memory (the state in registers, loaded and stored once per
//! dispatch, the buffers' indexing) and the branches that decide what a reduction counts, around
//! straight-line code traced on `trace::Tr` from the laws (program::laws) and the step
//! (program::step), so that the arithmetic is the CPU kernel's by construction: no arithmetic of
//! the step is written here. The template in shaders/lanes.wgsl holds the bindings and the fixed
//! parts of the frame; this module fills its markers.

use super::super::Precision;
use super::trace::{self, Tr, TrStep};
use crate::program::lane::Lane;
use crate::program::laws::{
    connect_step_at_speed, controller_step, cq_feather_taper, event_factors, stopped, Command,
    ControllerState, EventWindows, Held, Laws,
};
use crate::program::state::StateLayout;
use crate::program::step::{
    base_generator_speed, block_mean, diverging, generator_speed, in_contact, inverse_count,
    ldd_bin, ldd_revolutions, lerp, outside, rebase, sample_share, speed_deviation, stage_shares,
    Moments, Rk4,
};
use crate::program::*;
use std::fmt::Write;

/// Invocations per workgroup, in the kernel and in the host's dispatch.
pub const WORKGROUP: u32 = 64;

const TEMPLATE: &str = include_str!("../../../shaders/lanes.wgsl");

/// Where each per-lane quantity lives in the kernel's buffers (slot-major, one value per lane).
#[derive(Clone, Debug)]
pub struct Layout {
    pub state: StateLayout,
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
    /// A start-up's connection speed, rad/s at the generator.
    pub slot_connect_speed: usize,
    pub n_lane_state: usize,
    pub n_mesh: usize,
    pub n_guard: usize,
    /// lane_words: diverged, count, series slot, then the 7 event steps (WORD_EVENTS), then one
    /// contact flag per mesh.
    pub n_words: usize,
    /// ldd_steps holds the LDD bins, then per mesh the contact steps, contacts begun and the
    /// first contact's step + 1 of the chunk, then per guard its first step outside + 1.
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
            state: StateLayout::of(p),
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
            slot_connect_speed: slot_series_sum + nc + n_rainflow + 2,
            n_lane_state: slot_series_sum + nc + n_rainflow + 3,
            n_mesh: p.meshes.len(),
            n_guard: p.guards.len(),
            n_words: WORD_EVENTS + 7 + p.meshes.len(),
            n_step_counters: p.n_ldd_bins() + 3 * p.meshes.len() + p.guards.len(),
            n_accumulators: 4 * nc + p.n_ldd_bins(),
        }
    }
}

/// First lane_words slot of the event steps: dip start, dip end, disconnect, emergency stop,
/// connect, connect ramp, brake ramp.
pub const WORD_EVENTS: usize = 3;

/// Literals of the lanes' precision (trace::literal).
#[derive(Clone, Copy)]
struct Lit(Precision);

impl Lit {
    fn of(self, x: f64) -> String {
        trace::literal(self.0, x)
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
        .replace("//@workgroup", &WORKGROUP.to_string())
        .replace("//@constants", &constants(p, l, spec))
        .replace("//@controller", &controller_struct())
        .replace("//@load", &load(&lay))
        .replace("//@step", &step(p, &lay, precision, spec))
        .replace("//@store", &store(p, &lay, precision));
    debug_assert!(!src.contains("//@"), "every marker is filled");
    src
}

/// The frame's constants; the arithmetic's are inlined where the trace uses them.
fn constants(p: &LaneProgram, l: Lit, spec: &Specialisation) -> String {
    let h = &p.header;
    let mut o = String::new();
    let mut k = |name: &str, v: f64| {
        let _ = writeln!(o, "const {name}: R = {};", l.of(v));
    };
    k("ZERO", 0.0);
    let _ = writeln!(o, "const EXC: u32 = {}u;", p.excitation_channels());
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

/// The controller's state as a WGSL struct, its fields those of `ControllerState`.
fn controller_struct() -> String {
    let mut o = String::from("struct Ctl {\n");
    for f in ControllerState::<()>::FIELDS {
        let _ = writeln!(o, "    {f}: R,");
    }
    o.push('}');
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
    let fields: Vec<String> = (0..ControllerState::<()>::FIELDS.len())
        .map(|j| format!("lane_state[st({}u, lane)]", lay.slot_ctl + j))
        .collect();
    let _ = writeln!(o, "    var ctl = Ctl({});", fields.join(", "));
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
        // The connect step changes when a start-up reaches its speed: a var, stored back.
        let binding = if *name == "ev_connect" { "var" } else { "let" };
        let _ = writeln!(
            o,
            "    {binding} {name} = lane_words[st({}u, lane)];",
            WORD_EVENTS + j
        );
    }
    let _ = writeln!(
        o,
        "    let connect_speed = lane_state[st({}u, lane)];",
        lay.slot_connect_speed
    );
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

fn store(p: &LaneProgram, lay: &Layout, precision: Precision) -> String {
    let mut o = String::new();
    let re = lay.state.reference_speed();
    trace::begin(precision);
    let ratio_gen = Tr::lit(p.dofs[p.header.generator_dof as usize].ratio);
    let (base, filter_dev) = rebase(
        ratio_gen,
        Tr::var("base"),
        Tr::var(&format!("x{re}")),
        Tr::var("ctl.speed_filtered_dev"),
    );
    let _ = writeln!(o, "    if (params.chunk_end == 1u) {{");
    o.push_str(&trace::take_lines("        "));
    let _ = writeln!(
        o,
        "        ctl.speed_filtered_dev = {};\n        base = {};\n        x{re} = ZERO;\n    }}",
        filter_dev.text(),
        base.text()
    );
    trace::end();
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
    // ev_connect is the fifth event word (dip start, dip end, disconnect, stop, connect).
    let _ = writeln!(
        o,
        "    lane_words[st({}u, lane)] = ev_connect;",
        WORD_EVENTS + 4
    );
    for (j, f) in ControllerState::<()>::FIELDS.iter().enumerate() {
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

/// One step of the loop: the controller's sample, the event factors, the excitation, RK4 over
/// four traced right-hand sides, the channels, then the reductions.
fn step(p: &LaneProgram, lay: &Layout, precision: Precision, spec: &Specialisation) -> String {
    let mut o = String::new();
    let ns = lay.n_state;
    let st = StateLayout::of(p);
    let gen = p.header.generator_dof as usize;
    let w = |o: &mut String, line: String| {
        let _ = writeln!(o, "        {line}");
    };
    let laws = Laws::<Tr>::new(p);
    trace::begin(precision);
    let mut x: Vec<Tr> = (0..ns).map(|i| Tr::var(&format!("x{i}"))).collect();
    let ratio_gen = Tr::lit(laws.ratio(gen));
    let base = Tr::var("base");
    let windows = EventWindows::<Tr> {
        dip_start: TrStep::var("ev_dip_start"),
        dip_end: TrStep::var("ev_dip_end"),
        disconnect: TrStep::var("ev_disconnect"),
        estop: TrStep::var("ev_estop"),
        connect: TrStep::var("ev_connect"),
        connect_ramp: TrStep::var("ev_connect_ramp"),
        brake_ramp: TrStep::var("ev_brake_ramp"),
        dip_voltage: Tr::var("dip_voltage"),
        connect_speed: Tr::var("connect_speed"),
    };
    let istep = TrStep::var("istep");
    let inv_sps = Tr::lit(1.0 / spec.steps_per_sample as f64);
    let (x_ref, x_gen_rate) = (x[st.reference_speed()], x[st.psi_rate(gen)]);

    // The controller's sample, measured against the rigid generator speed of the chunk's base.
    w(&mut o, "if (istep % CONTROLLER_EVERY == 0u) {".into());
    let command = if p.header.generator_demand == GeneratorDemand::SpeedTracking {
        // Speed tracking: the reference at this step from the lane's excitation window.
        for line in [
            "let ti = istep / SPS - params.exc_first;",
            "let tr = R(istep % SPS);",
            "let t0 = excitation[(ti * EXC + 2u) * params.n_lanes + lane];",
            "let t1 = excitation[((ti + 1u) * EXC + 2u) * params.n_lanes + lane];",
        ] {
            w(&mut o, format!("    {line}"));
        }
        let u = sample_share(Tr::var("tr"), inv_sps);
        Command::Track(lerp(Tr::var("t0"), Tr::var("t1"), u))
    } else {
        Command::Baseline
    };
    let fields = ControllerState::<()>::FIELDS;
    let state = ControllerState::from_array(fields.map(|f| Tr::var(&format!("ctl.{f}"))));
    let next = controller_step(
        &p.controller,
        state,
        command,
        stopped(&windows, istep),
        Tr::var("feather_rate"),
        speed_deviation(ratio_gen, x_ref, x_gen_rate),
        base_generator_speed(ratio_gen, base),
    );
    o.push_str(&trace::take_lines("            "));
    for (f, v) in fields.iter().zip(next.to_array()) {
        w(&mut o, format!("    ctl.{f} = {};", v.text()));
    }
    w(&mut o, "}".into());

    if p.header.connect_on_speed == 1 {
        let speed = generator_speed(ratio_gen, x_ref, x_gen_rate, base);
        let connect = connect_step_at_speed(&windows, istep, speed);
        o.push_str(&trace::take_lines("        "));
        w(&mut o, format!("ev_connect = {};", connect.text()));
    }
    let factors = event_factors(&windows, istep);
    // Excitation at the stage times from the integer step count.
    w(&mut o, "let si = istep / SPS - params.exc_first;".into());
    w(&mut o, "let rr = R(istep % SPS);".into());
    let ne = p.excitation_channels();
    for c in 0..ne {
        w(
            &mut o,
            format!("let e0_{c} = excitation[(si * EXC + {c}u) * params.n_lanes + lane];"),
        );
        w(
            &mut o,
            format!("let e1_{c} = excitation[((si + 1u) * EXC + {c}u) * params.n_lanes + lane];"),
        );
    }
    let shares = stage_shares(Tr::var("rr"), inv_sps);
    let ex: [[Tr; EXCITATION_CHANNELS]; 3] = shares.map(|u| {
        // Slots the program's series lack are 0: the laws read them only through hub loads.
        std::array::from_fn(|c| {
            if c < ne {
                lerp(Tr::var(&format!("e0_{c}")), Tr::var(&format!("e1_{c}")), u)
            } else {
                Tr::zero()
            }
        })
    });
    let n_ripple = laws.n_ripple();
    let held = Held {
        torque: Tr::var("ctl.torque_nm"),
        pitch: Tr::var("ctl.pitch_rad"),
        // Per step here (a few operations): the held pitch changes only at a controller sample.
        cq_taper: cq_feather_taper(&p.header, Tr::var("ctl.pitch_rad")),
        ripple_cos: (0..n_ripple).map(|j| Tr::var(&format!("rc{j}"))).collect(),
        ripple_sin: (0..n_ripple).map(|j| Tr::var(&format!("rs{j}"))).collect(),
        ripple_ref_inv: Tr::var("ref_inv"),
        rotor_speed_base: base,
        connection: factors.connection,
        voltage: factors.voltage,
        brake: factors.brake,
    };
    let mut scratch = laws.scratch();
    let (mut rec, mut dummy) = (laws.record(), laws.record());
    Rk4::new(&laws).advance(
        &laws,
        &mut x,
        [&ex[0], &ex[1], &ex[2]],
        &held,
        &mut scratch,
        &mut rec,
        &mut dummy,
    );
    let values: Vec<Tr> = p
        .channels
        .iter()
        .map(|c| laws.channel(c, &rec, &held))
        .collect();
    o.push_str(&trace::take_lines("        "));
    for (i, v) in x.iter().enumerate() {
        w(&mut o, format!("x{i} = {};", v.text()));
    }
    for (c, v) in values.iter().enumerate() {
        w(&mut o, format!("let v{c} = {};", v.text()));
    }
    let v = |c: usize| Tr::var(&format!("v{c}"));
    // Counter-flank contacts, every step.
    let nb = p.n_ldd_bins();
    for m in 0..p.meshes.len() {
        let contact = in_contact(rec.over[m]);
        o.push_str(&trace::take_lines("        "));
        w(&mut o, format!("if ({}) {{", contact.text()));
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
    // Physical bounds, every step.
    for (gi, g) in p.guards.iter().enumerate() {
        let out = outside(v(g.channel as usize), Tr::lit(g.lo), Tr::lit(g.hi));
        o.push_str(&trace::take_lines("        "));
        w(&mut o, format!("if ({}) {{", out.text()));
        w(
            &mut o,
            format!(
                "    let gf{gi} = st({}u, lane);",
                nb + 3 * p.meshes.len() + gi
            ),
        );
        w(
            &mut o,
            format!("    if (ldd_steps[gf{gi}] == 0u) {{ ldd_steps[gf{gi}] = istep + 1u; }}"),
        );
        w(&mut o, "}".into());
    }
    let nc = lay.n_channel;
    let vs: Vec<Tr> = (0..nc).map(v).collect();
    let diverging = diverging(&vs);
    o.push_str(&trace::take_lines("        "));
    w(
        &mut o,
        format!("if (diverged == 0u && {}) {{", diverging.text()),
    );
    w(&mut o, "    diverged = istep + 1u;".into());
    w(&mut o, "}".into());
    w(
        &mut o,
        "if (istep >= params.stats_from_step && diverged == 0u) {".into(),
    );
    w(&mut o, "    count = count + 1u;".into());
    let inv = inverse_count(Tr::var("R(count)"));
    let moments: Vec<Moments<Tr>> = (0..nc)
        .map(|c| {
            Moments {
                mean: Tr::var(&format!("mean{c}")),
                m2: Tr::var(&format!("m2{c}")),
                min: Tr::var(&format!("mn{c}")),
                max: Tr::var(&format!("mx{c}")),
            }
            .with(v(c), inv)
        })
        .collect();
    let rev_per_rad_step = Tr::lit(p.header.time_step_s / std::f64::consts::TAU);
    let bins: Vec<(Tr, Tr)> = p
        .ldds
        .iter()
        .map(|d| {
            let bin = ldd_bin(
                v(d.channel as usize),
                Tr::lit(d.lo),
                Tr::lit(1.0 / d.width),
                Tr::lit(d.n_bins as f64 + 1.0),
            );
            let omega = d.speed_dofs.map(|i| rec.omega[i as usize]);
            let revs = ldd_revolutions(d.speed_coef.map(Tr::lit), omega, rev_per_rad_step);
            (bin, revs)
        })
        .collect();
    o.push_str(&trace::take_lines("            "));
    for (c, m) in moments.iter().enumerate() {
        w(&mut o, format!("    mean{c} = {};", m.mean.text()));
        w(&mut o, format!("    m2{c} = {};", m.m2.text()));
        w(&mut o, format!("    mn{c} = {};", m.min.text()));
        w(&mut o, format!("    mx{c} = {};", m.max.text()));
    }
    let mut off = 0usize;
    for (li, (d, (bin, revs))) in p.ldds.iter().zip(&bins).enumerate() {
        w(
            &mut o,
            format!("    let at{li} = {off}u + u32({});", bin.text()),
        );
        w(
            &mut o,
            format!("    let ai{li} = st({}u + at{li}, lane);", 4 * nc),
        );
        let turned = Tr::var(&format!("accumulators[ai{li}]")) + *revs;
        o.push_str(&trace::take_lines("            "));
        w(
            &mut o,
            format!("    accumulators[ai{li}] = {};", turned.text()),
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
        let sums: Vec<Tr> = spec
            .rainflow_channels
            .iter()
            .enumerate()
            .map(|(j, &c)| Tr::var(&format!("rf{j}")) + v(c as usize))
            .collect();
        o.push_str(&trace::take_lines("            "));
        for (j, sum) in sums.iter().enumerate() {
            w(&mut o, format!("    rf{j} = {};", sum.text()));
        }
        w(
            &mut o,
            "    if ((istep + 1u - params.stats_from_step) % RF_EVERY == 0u) {".into(),
        );
        w(
            &mut o,
            "        let rb = (istep + 1u - params.stats_from_step) / RF_EVERY - 1u - params.rf_first_block;".into(),
        );
        let inv_every = Tr::lit(1.0 / spec.rainflow_every.max(1) as f64);
        let means: Vec<Tr> = (0..sums.len())
            .map(|j| block_mean(Tr::var(&format!("rf{j}")), inv_every))
            .collect();
        o.push_str(&trace::take_lines("                "));
        for (j, mean) in means.iter().enumerate() {
            w(
                &mut o,
                format!(
                    "        series_out[params.rf_offset + (rb * NRF + {j}u) * params.n_lanes + lane] = {};",
                    mean.text()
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
        let sums: Vec<Tr> = (0..nc).map(|c| Tr::var(&format!("ss{c}")) + v(c)).collect();
        o.push_str(&trace::take_lines("            "));
        for (c, sum) in sums.iter().enumerate() {
            w(&mut o, format!("    ss{c} = {};", sum.text()));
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
        let inv_every = Tr::lit(1.0 / spec.series_every.max(1) as f64);
        let means: Vec<Tr> = (0..nc)
            .map(|c| block_mean(Tr::var(&format!("ss{c}")), inv_every))
            .collect();
        o.push_str(&trace::take_lines("                "));
        for (c, mean) in means.iter().enumerate() {
            w(
                &mut o,
                format!(
                    "        series_out[(blk * NC + {c}u) * params.n_series + series_slot] = {};",
                    mean.text()
                ),
            );
            w(&mut o, format!("        ss{c} = ZERO;"));
        }
        w(&mut o, "    }".into());
        w(&mut o, "}".into());
    }
    trace::end();
    o
}
