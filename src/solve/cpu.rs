//! The CPU backend: fixed-step RK4 over blocks of lanes laid out structure-of-arrays, so that
//! every operation is a loop over the lanes of a block that the compiler vectorises, the way a GPU
//! warp runs one instruction for many lanes. Blocks run in parallel with rayon; a lane's
//! arithmetic never depends on which block or thread it runs in, so results are bit-identical
//! whatever the thread count or batch size.

// Index loops over lanes and rows are the point here: they are the vector lanes of a block.
#![allow(clippy::needless_range_loop)]

use super::{ChunkPartial, Lanes, Plan, Precision, Sink};
use crate::program::laws::{
    aero_torque, ball_contacts, bearing_equivalent_load, controller_sample, tracking_sample,
    ControllerState,
};
use crate::program::real::{sin_cos, Real};
use crate::program::*;
use rayon::prelude::*;

/// Lanes per block: two AVX2 registers of f64, one of f32.
pub const BLOCK: usize = 8;
type V<R> = [R; BLOCK];

#[inline(always)]
fn splat<R: Real>(x: R) -> V<R> {
    [x; BLOCK]
}

/// The program cast to the lanes' precision once, with the per-element constants precomputed.
struct Kernel<R: Real> {
    h: Header,
    ctl: Controller,
    ratio: Vec<R>,
    inv_inertia: Vec<R>,
    springs: Vec<KSpring<R>>,
    meshes: Vec<KMesh<R>>,
    /// (rotation, x, y, phase group, m e) of each unbalanced gear.
    unbalances: Vec<(usize, usize, usize, usize, R)>,
    balls: Vec<KBall<R>>,
    bearing_loads: Vec<BearingLoad>,
    groups: Vec<([usize; 2], [R; 2])>,
    group_phase0: Vec<R>,
    h_ratio_gen: f64,
    channels: Vec<Channel>,
    ldds: Vec<Ldd>,
    ldd_offsets: Vec<usize>,
    cq: Vec<R>,
    /// Ripple orders as multiples of their greatest common divisor.
    ripple_base: u32,
    ripple_steps: Vec<u32>,
    n_harm: usize,
    el: Electrical,
    /// The electrical model's constants in the lanes' precision.
    el_r: ElectricalR<R>,
}

/// Electrical constants cast once: names as in program::Electrical.
#[derive(Clone, Copy)]
struct ElectricalR<R> {
    slope: R,
    sync: R,
    pull_out: R,
    connect_speed: R,
    rs: R,
    inv_ls: R,
    lm: R,
    w_grid: R,
    v_peak: R,
    bandwidth: R,
    /// i_rd per N m of torque demand, and i_rq: the rotor-current references.
    ird_per_nm: R,
    irq_ref: R,
    torque_factor: R,
    brake: R,
    brake_full: R,
    inv_brake_span: R,
}

/// A spring on two DOFs (a, b or ground, s_a, s_b, stiffness, damping), the common case kept
/// in its own loop body, or on more (a planet's pin on a translating carrier): its stretch's
/// (DOF, coefficient) terms, stiffness, damping.
enum KSpring<R> {
    Two(usize, Option<usize>, R, R, R, R),
    Many(Vec<(usize, R)>, R, R),
}

/// A ball bearing: its gear's x and y DOFs and support springs, the cage's phase group, each
/// ball's (cos, sin) of its place in the cage, contact stiffness and clearance.
struct KBall<R> {
    x: usize,
    y: usize,
    springs: [usize; 2],
    group: usize,
    places: Vec<(R, R)>,
    k: R,
    clearance: R,
}

struct KMesh<R> {
    terms: Vec<(usize, R)>,
    /// Friction: (DOF, h0, h1) of the sliding speed, coefficient, 1 / smoothing speed, base
    /// pitch, phase offset in turns; `friction` is empty without it.
    friction: Vec<(usize, R, R)>,
    mu: R,
    inv_slide: R,
    base_pitch: R,
    offset_turns: R,
    /// Static transmission error: (harmonic, sin coefficient, cos coefficient), non-zero ones.
    ste: Vec<(usize, R, R)>,
    group: usize,
    k: R,
    sin_coef: [R; MAX_STIFFNESS_HARMONICS],
    cos_coef: [R; MAX_STIFFNESS_HARMONICS],
    half_backlash: R,
    damping: R,
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

impl<R: Real> Kernel<R> {
    fn new(p: &LaneProgram) -> Self {
        let f = R::from_f64;
        let orders = &p.header.ripple_orders[..p.header.n_ripple as usize];
        let base = orders.iter().fold(0, |a, &o| gcd(a, o)).max(1);
        let n_harm = p.n_stiffness_harmonics();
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
            h: p.header,
            ctl: p.controller,
            ratio: p.dofs.iter().map(|d| f(d.ratio)).collect(),
            inv_inertia: p.dofs.iter().map(|d| f(1.0 / d.inertia)).collect(),
            springs: p
                .springs
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    // A ball bearing's contacts stand in for its springs' stiffness.
                    let balls = p.ball_bearing_of_spring(i).is_some();
                    let (k, c) = (f(if balls { 0.0 } else { s.stiffness }), f(s.damping));
                    if s.s_c == [0.0; 2] {
                        let b = (s.b != GROUND).then_some(s.b as usize);
                        KSpring::Two(s.a as usize, b, f(s.s_a), f(s.s_b), k, c)
                    } else {
                        KSpring::Many(
                            s.terms().into_iter().map(|(d, g)| (d, f(g))).collect(),
                            k,
                            c,
                        )
                    }
                })
                .collect(),
            balls: p
                .ball_bearings
                .iter()
                .map(|b| KBall {
                    x: p.springs[b.springs[0] as usize].a as usize,
                    y: p.springs[b.springs[1] as usize].a as usize,
                    springs: b.springs.map(|s| s as usize),
                    group: b.phase_group as usize,
                    places: (0..b.n_balls)
                        .map(|j| {
                            let a = std::f64::consts::TAU * j as f64 / b.n_balls as f64;
                            (f(a.cos()), f(a.sin()))
                        })
                        .collect(),
                    k: f(b.contact_stiffness),
                    clearance: f(b.radial_clearance_m),
                })
                .collect(),
            bearing_loads: p.bearing_loads.clone(),
            meshes: p
                .meshes
                .iter()
                .map(|m| KMesh {
                    terms: m.terms().map(|(d, g)| (d, f(g))).collect(),
                    friction: m
                        .friction_terms()
                        .into_iter()
                        .map(|(d, h0, h1)| (d, f(h0), f(h1)))
                        .collect(),
                    mu: f(m.friction_coefficient),
                    inv_slide: f(if m.friction_speed_mps > 0.0 {
                        1.0 / m.friction_speed_mps
                    } else {
                        0.0
                    }),
                    base_pitch: f(m.base_pitch_m),
                    ste: m
                        .ste_terms()
                        .into_iter()
                        .map(|(h, a, b)| (h, f(a), f(b)))
                        .collect(),
                    offset_turns: f(m.phase_offset_rad / std::f64::consts::TAU),
                    group: m.phase_group as usize,
                    k: f(m.stiffness_mean),
                    sin_coef: m.sin_coef.map(f),
                    cos_coef: m.cos_coef.map(f),
                    half_backlash: f(m.half_backlash),
                    damping: f(m.damping),
                })
                .collect(),
            unbalances: p
                .unbalances
                .iter()
                .map(|u| {
                    (
                        u.dofs[0] as usize,
                        u.dofs[1] as usize,
                        u.dofs[2] as usize,
                        u.phase_group as usize,
                        f(u.mass_eccentricity_kgm),
                    )
                })
                .collect(),
            groups: p
                .phase_groups
                .iter()
                .map(|g| ([g.dofs[0] as usize, g.dofs[1] as usize], g.rate.map(f)))
                .collect(),
            h_ratio_gen: p.dofs[p.header.generator_dof as usize].ratio,
            group_phase0: p
                .phase_groups
                .iter()
                .map(|g| f(g.initial_phase_rad))
                .collect(),
            channels: p.channels.clone(),
            ldds: p.ldds.clone(),
            ldd_offsets,
            cq: p.cq_table.iter().map(|&c| f(c)).collect(),
            ripple_base: base,
            ripple_steps: orders.iter().map(|o| o / base).collect(),
            n_harm,
            el: p.electrical,
            el_r: electrical_constants(&p.electrical, p.header.pole_pairs),
        }
    }

    fn n_dof(&self) -> usize {
        self.ratio.len()
    }
    fn n_state(&self) -> usize {
        2 * self.n_dof() + 2 + self.groups.len() + self.el.n_states as usize
    }
}

/// The electrical constants in the lanes' precision, each computed in f64 and rounded once
/// (the GPU kernel's code generator rounds the same values).
fn electrical_constants<R: Real>(e: &Electrical, pole_pairs: f64) -> ElectricalR<R> {
    let f = R::from_f64;
    let (ird, irq) = crate::model::dfig_rotor_current_reference(e, pole_pairs, 1.0);
    let dfig = e.model == GEN_DFIG;
    ElectricalR {
        slope: f(e.induction_slope_nms),
        sync: f(e.induction_sync_radps),
        pull_out: f(e.induction_pull_out_nm),
        connect_speed: f(e.induction_connect_radps),
        rs: f(e.dfig_stator_resistance_ohm),
        inv_ls: f(if dfig {
            1.0 / e.dfig_stator_inductance_h
        } else {
            0.0
        }),
        lm: f(e.dfig_magnetizing_h),
        w_grid: f(e.dfig_grid_radps),
        v_peak: f(e.dfig_voltage_peak_v),
        bandwidth: f(e.dfig_current_bandwidth_radps),
        ird_per_nm: f(if dfig { ird } else { 0.0 }),
        irq_ref: f(if dfig { irq } else { 0.0 }),
        torque_factor: f(1.5 * pole_pairs),
        brake: f(e.brake_torque_nm),
        brake_full: f(e.brake_full_speed_radps),
        inv_brake_span: f(1.0 / (e.brake_full_speed_radps - e.brake_off_speed_radps).max(1e-9)),
    }
}

/// Values held over a step: the controller's outputs and the lanes' ripple coefficients.
struct Held<R> {
    torque: V<R>,
    pitch: V<R>,
    ripple_cos: Vec<V<R>>,
    ripple_sin: Vec<V<R>>,
    ripple_ref_inv: V<R>,
    /// The reference speed at the start of the chunk; the state holds only the change since.
    rotor_speed_base: V<R>,
    /// This step's event factors: generator connection (0 to 1), grid voltage (per unit),
    /// brake engagement (0 to 1).
    connection: V<R>,
    voltage: V<R>,
    brake: V<R>,
}

/// Quantities of the stage that channels are read from.
struct Record<R> {
    omega: Vec<V<R>>,
    spring: Vec<V<R>>,
    mesh: Vec<V<R>>,
    aero: V<R>,
    gen: V<R>,
    wind: V<R>,
    brake: V<R>,
    /// Each mesh's deflection beyond the backlash (negative: counter-flank contact).
    over: Vec<V<R>>,
}

impl<R: Real> Record<R> {
    fn new(k: &Kernel<R>) -> Self {
        Record {
            omega: vec![splat(R::zero()); k.n_dof()],
            spring: vec![splat(R::zero()); k.springs.len()],
            mesh: vec![splat(R::zero()); k.meshes.len()],
            aero: splat(R::zero()),
            gen: splat(R::zero()),
            wind: splat(R::zero()),
            brake: splat(R::zero()),
            over: vec![splat(R::zero()); k.meshes.len()],
        }
    }
}

/// Scratch space of one RHS evaluation.
struct Scratch<R> {
    omega: Vec<V<R>>,
    q: Vec<V<R>>,
    harm_sin: Vec<[V<R>; MAX_STIFFNESS_HARMONICS]>,
    harm_cos: Vec<[V<R>; MAX_STIFFNESS_HARMONICS]>,
}

/// Lane-wise arithmetic on whole blocks by value: working on local arrays rather than through
/// references lets the compiler see that nothing aliases, so every one of these vectorises.
#[inline(always)]
fn zip2<R: Real>(a: V<R>, b: V<R>, f: impl Fn(R, R) -> R) -> V<R> {
    let mut o = a;
    for l in 0..BLOCK {
        o[l] = f(a[l], b[l]);
    }
    o
}

#[inline(always)]
fn map1<R: Real>(a: V<R>, f: impl Fn(R) -> R) -> V<R> {
    let mut o = a;
    for l in 0..BLOCK {
        o[l] = f(a[l]);
    }
    o
}

/// sin and cos of (k + 1) x from those of k x and of x: one step of the angle-addition recurrence
/// that gives every harmonic from a single sine and cosine.
#[inline(always)]
fn next_harmonic<R: Real>((sk, ck): (V<R>, V<R>), (s1, c1): (V<R>, V<R>)) -> (V<R>, V<R>) {
    let s = zip2(
        zip2(sk, c1, |a, b| a * b),
        zip2(ck, s1, |a, b| a * b),
        |a, b| a + b,
    );
    let c = zip2(
        zip2(ck, c1, |a, b| a * b),
        zip2(sk, s1, |a, b| a * b),
        |a, b| a - b,
    );
    (s, c)
}

#[inline(always)]
fn sincos_lanes<R: Real>(a: V<R>) -> (V<R>, V<R>) {
    let (mut s, mut c) = (a, a);
    for l in 0..BLOCK {
        (s[l], c[l]) = sin_cos(a[l]);
    }
    (s, c)
}

impl<R: Real> Kernel<R> {
    /// dx/dt at state x. State layout: psi[n], psi'[n], reference speed, phases[g], electrical angle.
    #[inline(always)]
    fn rhs<const RECORD: bool>(
        &self,
        x: &[V<R>],
        dx: &mut [V<R>],
        ex: &[V<R>; EXCITATION_CHANNELS],
        held: &Held<R>,
        s: &mut Scratch<R>,
        rec: &mut Record<R>,
    ) {
        let n = self.n_dof();
        let g = self.groups.len();
        let zero = splat(R::zero());
        let (psi, rest) = x.split_at(n);
        let (psid, rest) = rest.split_at(n);
        let wref: V<R> = zip2(held.rotor_speed_base, rest[0], |b, d| b + d);
        let theta_e: V<R> = rest[1 + g];
        for i in 0..n {
            let r = self.ratio[i];
            s.omega[i] = zip2(wref, psid[i], |w, v| r * w + v);
            s.q[i] = zero;
        }
        for (si, spring) in self.springs.iter().enumerate() {
            let load = match *spring {
                KSpring::Two(a, b, sa, sb, k, c) => {
                    let (pa, va) = (psi[a], psid[a]);
                    let load = match b {
                        Some(b) => {
                            let (pb, vb) = (psi[b], psid[b]);
                            let stretch = zip2(pa, pb, |x, y| sa * x - sb * y);
                            let rate = zip2(va, vb, |x, y| sa * x - sb * y);
                            let load = zip2(stretch, rate, |x, v| k * x + c * v);
                            s.q[b] = zip2(s.q[b], load, |q, f| q + sb * f);
                            load
                        }
                        None => zip2(pa, va, |x, v| k * sa * x + c * sa * v),
                    };
                    s.q[a] = zip2(s.q[a], load, |q, f| q - sa * f);
                    load
                }
                KSpring::Many(ref terms, k, c) => {
                    let (mut stretch, mut rate) = (zero, zero);
                    for &(d, g) in terms {
                        stretch = zip2(stretch, psi[d], |a, p| a + g * p);
                        rate = zip2(rate, psid[d], |a, v| a + g * v);
                    }
                    let load = zip2(stretch, rate, |x, v| k * x + c * v);
                    for &(d, g) in terms {
                        s.q[d] = zip2(s.q[d], load, |q, f| q - g * f);
                    }
                    load
                }
            };
            if RECORD {
                rec.spring[si] = load;
            }
        }
        // One sine and cosine per phase group; higher orders by the angle-addition recurrence.
        for gi in 0..g {
            let ph: V<R> = rest[1 + gi];
            let (s1, c1) = sincos_lanes(ph);
            let (mut ps, mut pc) = (s1, c1);
            for h in 0..self.n_harm {
                s.harm_sin[gi][h] = ps;
                s.harm_cos[gi][h] = pc;
                (ps, pc) = next_harmonic((ps, pc), (s1, c1));
            }
        }
        for b in &self.balls {
            let (mut lx, mut ly) = (zero, zero);
            for l in 0..BLOCK {
                let cage = (s.harm_cos[b.group][0][l], s.harm_sin[b.group][0][l]);
                (lx[l], ly[l]) =
                    ball_contacts(psi[b.x][l], psi[b.y][l], cage, &b.places, b.k, b.clearance);
            }
            s.q[b.x] = zip2(s.q[b.x], lx, |q, f| q - f);
            s.q[b.y] = zip2(s.q[b.y], ly, |q, f| q - f);
            if RECORD {
                // The support's load is the contacts' and the springs' damping together.
                rec.spring[b.springs[0]] = zip2(rec.spring[b.springs[0]], lx, |a, b| a + b);
                rec.spring[b.springs[1]] = zip2(rec.spring[b.springs[1]], ly, |a, b| a + b);
            }
        }
        for (mi, m) in self.meshes.iter().enumerate() {
            let (mut delta, mut rate) = (zero, zero);
            for &(d, gj) in &m.terms {
                delta = zip2(delta, psi[d], |a, p| a + gj * p);
                rate = zip2(rate, psid[d], |a, v| a + gj * v);
            }
            if !m.ste.is_empty() {
                // The teeth deflect by delta less the transmission error on the mesh phase.
                let mut e = zero;
                for &(h, a, b) in &m.ste {
                    let t = zip2(s.harm_sin[m.group][h], s.harm_cos[m.group][h], |x, y| {
                        a * x + b * y
                    });
                    e = zip2(e, t, |u, v| u + v);
                }
                delta = zip2(delta, e, |d, x| d - x);
            }
            let mut kf = splat(R::from_f64(1.0));
            for h in 0..self.n_harm {
                let (cs, cc) = (m.sin_coef[h], m.cos_coef[h]);
                let term = zip2(s.harm_sin[m.group][h], s.harm_cos[m.group][h], |a, b| {
                    cs * a + cc * b
                });
                kf = zip2(kf, term, |a, b| a + b);
            }
            let (b, k, c) = (m.half_backlash, m.k, m.damping);
            let over = map1(delta, |d| (d - b).max(R::zero()) + (d + b).min(R::zero()));
            let damp = zip2(
                over,
                rate,
                |o, r| if o != R::zero() { c * r } else { R::zero() },
            );
            let force = zip2(zip2(kf, over, |a, o| k * a * o), damp, |a, b| a + b);
            for &(d, gj) in &m.terms {
                s.q[d] = zip2(s.q[d], force, |q, f| q - gj * f);
            }
            if !m.friction.is_empty() {
                // The contact point's distance from the pitch point, a sawtooth over one base
                // pitch per mesh cycle; then the sliding speed and the smoothed Coulomb force.
                let (pb, off, half) = (m.base_pitch, m.offset_turns, R::from_f64(0.5));
                let turns = R::from_f64(1.0 / std::f64::consts::TAU);
                let sc = map1(rest[1 + m.group], |ph| {
                    let u = ph * turns + off;
                    pb * (u - u.floor() - half)
                });
                let mut vs = zero;
                for &(d, h0, h1) in &m.friction {
                    let arm = map1(sc, |x| h0 + x * h1);
                    vs = zip2(vs, zip2(s.omega[d], arm, |w, a| w * a), |a, b| a + b);
                }
                let (mu, inv) = (m.mu, m.inv_slide);
                let one = R::from_f64(1.0);
                let ff = zip2(force, vs, |f, v| {
                    let x = v * inv;
                    mu * f.abs() * (x / (one + x.abs()))
                });
                for &(d, h0, h1) in &m.friction {
                    let arm = map1(sc, |x| h0 + x * h1);
                    s.q[d] = zip2(s.q[d], zip2(ff, arm, |f, a| f * a), |q, t| q - t);
                }
            }
            if RECORD {
                rec.mesh[mi] = force;
                rec.over[mi] = over;
            }
        }
        for &(rot, x, y, gi, me) in &self.unbalances {
            // The centrifugal force of the offset mass centre, turning with the gear.
            let f = map1(s.omega[rot], |w| me * w * w);
            s.q[x] = zip2(s.q[x], zip2(f, s.harm_cos[gi][0], |a, c| a * c), |q, t| {
                q + t
            });
            s.q[y] = zip2(s.q[y], zip2(f, s.harm_sin[gi][0], |a, b| a * b), |q, t| {
                q + t
            });
        }
        let gen = self.h.generator_dof as usize;
        let wind = &ex[0];
        let mut aero = zero;
        if self.h.aero_model == AERO_INPUT {
            aero = ex[1];
        } else {
            // The Cq lookup gathers from the table, lane by lane.
            for l in 0..BLOCK {
                aero[l] = aero_torque(&self.h, &self.cq, wref[l], wind[l], held.pitch[l]);
            }
        }
        let mut ripple = zero;
        if !self.ripple_steps.is_empty() {
            let base = R::from_f64(self.ripple_base as f64);
            let a = map1(theta_e, |t| base * t);
            let (s1, c1) = sincos_lanes(a);
            let (mut sk, mut ck) = (s1, c1);
            let mut k = 1;
            for (j, &step) in self.ripple_steps.iter().enumerate() {
                while k < step {
                    (sk, ck) = next_harmonic((sk, ck), (s1, c1));
                    k += 1;
                }
                let term = zip2(
                    zip2(held.ripple_cos[j], ck, |a, b| a * b),
                    zip2(held.ripple_sin[j], sk, |a, b| a * b),
                    |a, b| a + b,
                );
                ripple = zip2(ripple, term, |a, b| a + b);
            }
        }
        let demand = if self.h.generator_from_input == 1 {
            ex[2]
        } else {
            held.torque
        };
        let scale = zip2(demand, held.ripple_ref_inv, |t, inv| {
            if inv > R::zero() {
                t * inv
            } else {
                R::from_f64(1.0)
            }
        });
        let demand = zip2(demand, zip2(scale, ripple, |a, b| a * b), |a, b| a + b);
        let e = &self.el_r;
        let w_gen = s.omega[gen];
        let el0 = 2 * n + 2 + g;
        let mut gen_torque = match self.el.model {
            GEN_INDUCTION => {
                // Paper 002's slip law on the generator shaft, saturated at pull-out, connected
                // only above the connection speed.
                map1(w_gen, |w| {
                    let t = (e.slope * (w - e.sync)).clamp_to(-e.pull_out, e.pull_out);
                    if w >= e.connect_speed {
                        t
                    } else {
                        R::zero()
                    }
                })
            }
            GEN_DFIG => {
                // Stator flux in the synchronous frame aligned with the nominal voltage (d);
                // the rotor-side converter sets the rotor currents (ideal, or a first-order lag).
                let (psd, psq) = (rest[1 + g + 1], rest[1 + g + 2]);
                let (ird, irq) = if self.el.dfig_current_bandwidth_radps > 0.0 {
                    (rest[1 + g + 3], rest[1 + g + 4])
                } else {
                    (map1(demand, |t| t * e.ird_per_nm), splat(e.irq_ref))
                };
                let isd = zip2(psd, ird, |p, i| (p - e.lm * i) * e.inv_ls);
                let isq = zip2(psq, irq, |p, i| (p - e.lm * i) * e.inv_ls);
                let vd = map1(held.voltage, |u| u * e.v_peak);
                dx[el0] = zip2(zip2(vd, isd, |v, i| v - e.rs * i), psq, |a, p| {
                    a + e.w_grid * p
                });
                dx[el0 + 1] = zip2(isq, psd, |i, p| -(e.rs * i) - e.w_grid * p);
                if self.el.dfig_current_bandwidth_radps > 0.0 {
                    dx[el0 + 2] = zip2(demand, ird, |t, i| e.bandwidth * (t * e.ird_per_nm - i));
                    dx[el0 + 3] = map1(irq, |i| e.bandwidth * (e.irq_ref - i));
                } else {
                    dx[el0 + 2] = zero;
                    dx[el0 + 3] = zero;
                }
                // T_e = 1.5 p (psi_d i_q - psi_q i_d), motor convention: the generator's load
                // on the shaft is -T_e.
                let te = zip2(
                    zip2(psd, isq, |a, b| a * b),
                    zip2(psq, isd, |a, b| a * b),
                    |a, b| a - b,
                );
                map1(te, |t| -(e.torque_factor * t))
            }
            _ => demand,
        };
        gen_torque = zip2(gen_torque, held.connection, |t, c| t * c);
        // The brake holds against the rotation and lets go between its two speeds.
        let brake = zip2(w_gen, held.brake, |w, b| {
            let engage = ((w - e.brake_full) * e.inv_brake_span + R::from_f64(1.0))
                .clamp_to(R::zero(), R::from_f64(1.0));
            e.brake * b * engage
        });
        s.q[0] = zip2(s.q[0], aero, |a, b| a + b);
        s.q[gen] = zip2(s.q[gen], gen_torque, |a, b| a - b);
        s.q[gen] = zip2(s.q[gen], brake, |a, b| a - b);

        let (dpsi, drest) = dx.split_at_mut(n);
        let (dpsid, drest) = drest.split_at_mut(n);
        let inv_j0 = self.inv_inertia[0];
        let alpha = map1(s.q[0], |q| q * inv_j0);
        drest[0] = alpha;
        dpsi[0] = zero;
        dpsid[0] = zero;
        dpsi[1..].copy_from_slice(&psid[1..]);
        for i in 1..n {
            let (inv_j, r) = (self.inv_inertia[i], self.ratio[i]);
            dpsid[i] = zip2(s.q[i], alpha, |q, a| q * inv_j - r * a);
        }
        for (gi, (dofs, rate)) in self.groups.iter().enumerate() {
            let (r0, r1) = (rate[0], rate[1]);
            drest[1 + gi] = zip2(s.omega[dofs[0]], s.omega[dofs[1]], |a, b| r0 * a + r1 * b);
        }
        let pp = R::from_f64(self.h.pole_pairs);
        drest[1 + g] = map1(s.omega[gen], |w| pp * w);
        if RECORD {
            rec.omega.clone_from(&s.omega);
            rec.aero = aero;
            rec.gen = gen_torque;
            rec.brake = brake;
            rec.wind = *wind;
        }
    }

    fn channel_values(&self, c: &Channel, rec: &Record<R>, held: &Held<R>, out: &mut V<R>) {
        let scale = R::from_f64(c.scale);
        let src: &V<R> = match c.kind {
            CH_DOF_SPEED => &rec.omega[c.index as usize],
            CH_SPRING_LOAD => &rec.spring[c.index as usize],
            CH_MESH_FORCE => &rec.mesh[c.index as usize],
            CH_AERO_TORQUE => &rec.aero,
            CH_GENERATOR_TORQUE => &rec.gen,
            CH_WIND_SPEED => &rec.wind,
            CH_PITCH => &held.pitch,
            CH_BRAKE_TORQUE => &rec.brake,
            CH_GRID_VOLTAGE => &held.voltage,
            CH_GENERATOR_POWER => {
                let w = &rec.omega[self.h.generator_dof as usize];
                for l in 0..BLOCK {
                    out[l] = scale * rec.gen[l] * w[l];
                }
                return;
            }
            CH_BEARING_LOAD => {
                let b = &self.bearing_loads[c.index as usize];
                let force = |k: usize, l: usize| {
                    let sp = b.springs[k];
                    if sp == GROUND {
                        R::zero()
                    } else {
                        rec.spring[sp as usize][l]
                    }
                };
                for l in 0..BLOCK {
                    out[l] =
                        scale * bearing_equivalent_load(b, force(0, l), force(1, l), force(2, l));
                }
                return;
            }
            _ => unreachable!("channel kinds are written by the assembly"),
        };
        for l in 0..BLOCK {
            out[l] = scale * src[l];
        }
    }
}

/// out = x + h k, over the whole state, written over flat slices so that it vectorises.
#[inline(always)]
fn axpy<R: Real>(out: &mut [V<R>], x: &[V<R>], h: R, k: &[V<R>]) {
    for ((o, x), k) in out
        .as_flattened_mut()
        .iter_mut()
        .zip(x.as_flattened())
        .zip(k.as_flattened())
    {
        *o = *x + h * *k;
    }
}

/// x += h/6 (k1 + 2 (k2 + k3) + k4).
#[inline(always)]
fn rk4_combine<R: Real>(x: &mut [V<R>], sixth_h: R, k: [&[V<R>]; 4]) {
    let two = R::from_f64(2.0);
    let [k1, k2, k3, k4] = k.map(|k| k.as_flattened());
    for ((((x, a), b), c), d) in x
        .as_flattened_mut()
        .iter_mut()
        .zip(k1)
        .zip(k2)
        .zip(k3)
        .zip(k4)
    {
        *x += sixth_h * (*a + two * (*b + *c) + *d);
    }
}

/// One block's lanes and everything they accumulate.
struct Block<R: Real> {
    lanes: Vec<usize>,
    x: Vec<V<R>>,
    ctl: Vec<ControllerState<R>>,
    held: Held<R>,
    excitation: Vec<[V<R>; EXCITATION_CHANNELS]>,
    series: [bool; BLOCK],
    diverged: [Option<u64>; BLOCK],
    /// Lanes of the block that have not diverged.
    alive: usize,
    /// Reference (rotor) speed at the start of the current chunk, kept in f64: a single-precision
    /// speed near 1.3 rad/s has an ulp of 1.2e-7 rad/s, larger than the 1e-8 rad/s a step adds,
    /// so the kernel integrates only the change within a chunk and the block re-bases here.
    rotor_speed: [f64; BLOCK],
    /// Each lane's event windows (padding lanes repeat the last lane's).
    events: [LaneInput; BLOCK],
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
    let n = k.n_dof();
    let g = k.groups.len();
    // Padding lanes repeat the last real lane so that they compute valid numbers; they report nothing.
    let src = |l: usize| members[l.min(members.len() - 1)];
    let mut x = vec![splat(R::zero()); k.n_state()];
    let mut ctl = vec![ControllerState::default(); BLOCK];
    let n_h = k.ripple_steps.len();
    let mut rotor_speed = [0.0; BLOCK];
    let mut held = Held {
        torque: splat(R::zero()),
        pitch: splat(R::zero()),
        ripple_cos: vec![splat(R::zero()); n_h],
        ripple_sin: vec![splat(R::zero()); n_h],
        ripple_ref_inv: splat(R::zero()),
        rotor_speed_base: splat(R::zero()),
        connection: splat(R::from_f64(1.0)),
        voltage: splat(R::from_f64(1.0)),
        brake: splat(R::zero()),
    };
    let mut events = [LaneInput::no_events(); BLOCK];
    let mut excitation = vec![[splat(R::zero()); EXCITATION_CHANNELS]; lanes.wind_samples];
    let mut series = [false; BLOCK];
    for l in 0..BLOCK {
        let lane = src(l);
        let inp = &lanes.inputs[lane];
        for i in 0..n {
            x[i][l] = f(lanes.initial_psi[lane * n + i]);
        }
        x[2 * n][l] = R::zero();
        rotor_speed[l] = inp.rotor_speed_radps;
        for gi in 0..g {
            x[2 * n + 1 + gi][l] = k.group_phase0[gi];
        }
        x[2 * n + 1 + g][l] = f(inp.electrical_angle_rad);
        for j in 0..k.el.n_states as usize {
            x[2 * n + 2 + g + j][l] = f(inp.electrical_state[j]);
        }
        events[l] = *inp;
        let gen_speed = k.h_ratio_gen * inp.rotor_speed_radps;
        let gen_ref = k.ratio[k.h.generator_dof as usize] * f(inp.rotor_speed_radps);
        ctl[l] = ControllerState {
            error_prev: R::zero(),
            speed_filtered_dev: f(gen_speed - gen_ref.to_f64()),
            torque_nm: f(inp.generator_torque_nm),
            pitch_rad: f(inp.pitch_rad),
            speed_error_integral: f(inp.pitch_integral),
        };
        held.torque[l] = ctl[l].torque_nm;
        held.pitch[l] = ctl[l].pitch_rad;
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
        in_contact: vec![[false; BLOCK]; k.meshes.len()],
    }
}

/// A lane's event factors at one step, from integers only (program::LaneInput's windows):
/// generator connection, grid voltage and brake engagement.
#[inline(always)]
fn event_factors<R: Real>(e: &LaneInput, step: u64) -> (R, R, R) {
    let f = R::from_f64;
    let at = |s: u32| s != NEVER && step >= s as u64;
    let connection = if at(e.disconnect_step) || step < e.connect_step as u64 {
        R::zero()
    } else if step < e.connect_step as u64 + e.connect_ramp_steps as u64 {
        f((step - e.connect_step as u64) as f64) / f(e.connect_ramp_steps as f64)
    } else {
        f(1.0)
    };
    let voltage = if at(e.dip_start_step) && !at(e.dip_end_step) {
        f(e.dip_voltage)
    } else {
        f(1.0)
    };
    let brake = if at(e.estop_step) {
        (f((step - e.estop_step as u64) as f64) / f(e.brake_ramp_steps.max(1) as f64)).min(f(1.0))
    } else {
        R::zero()
    };
    (connection, voltage, brake)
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
    mean: Vec<V<R>>,
    m2: Vec<V<R>>,
    min: Vec<V<R>>,
    max: Vec<V<R>>,
    ldd_steps: Vec<[u32; BLOCK]>,
    ldd_revs: Vec<V<R>>,
    series_sum: Vec<V<R>>,
    series: Vec<Vec<R>>,
    rainflow_sum: Vec<V<R>>,
    rainflow: Vec<Vec<R>>,
    contact_steps: Vec<[u64; BLOCK]>,
    contact_events: Vec<[u64; BLOCK]>,
    contact_first: Vec<[Option<u64>; BLOCK]>,
}

#[inline(always)]
fn run_block<R: Real>(k: &Kernel<R>, block: &mut Block<R>, plan: &Plan, sink: &dyn Sink) {
    let f = R::from_f64;
    let ns = k.n_state();
    let nc = k.channels.len();
    let dt = f(k.h.time_step_s);
    let half_dt = f(0.5 * k.h.time_step_s);
    let sixth_dt = f(k.h.time_step_s / 6.0);
    let rev_per_rad_step = f(k.h.time_step_s / std::f64::consts::TAU);
    let two_pi = f(std::f64::consts::TAU);
    let inv_two_pi = f(1.0 / std::f64::consts::TAU);
    let n = k.n_dof();
    let g = k.groups.len();
    let gen = k.h.generator_dof as usize;
    let sps = plan.steps_per_wind_sample as u64;
    let inv_sps = f(1.0 / sps as f64);
    let n_ldd_bins: usize = k.ldds.iter().map(|l| l.n_bins as usize + 2).sum();
    let mut scratch = Scratch {
        omega: vec![splat(R::zero()); n],
        q: vec![splat(R::zero()); n],
        harm_sin: vec![[splat(R::zero()); MAX_STIFFNESS_HARMONICS]; g],
        harm_cos: vec![[splat(R::zero()); MAX_STIFFNESS_HARMONICS]; g],
    };
    let mut rec = Record::new(k);
    let mut dummy = Record::new(k);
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
        contact_steps: vec![[0; BLOCK]; k.meshes.len()],
        contact_events: vec![[0; BLOCK]; k.meshes.len()],
        contact_first: vec![[None; BLOCK]; k.meshes.len()],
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
        for m in 0..k.meshes.len() {
            acc.contact_steps[m] = [0; BLOCK];
            acc.contact_events[m] = [0; BLOCK];
            acc.contact_first[m] = [None; BLOCK];
        }
        let series_first_block = step.max(plan.series_from_step).div_ceil(every);
        for l in 0..BLOCK {
            block.held.rotor_speed_base[l] = f(block.rotor_speed[l]);
        }
        while step < chunk_end {
            if step.is_multiple_of(k.h.controller_every as u64) {
                for l in 0..BLOCK {
                    // Measured against the rigid generator speed of the chunk's base: both
                    // parts of the deviation are small, so f32 keeps its digits.
                    let e = &block.events[l];
                    if e.estop_step != NEVER && step >= e.estop_step as u64 {
                        // Emergency stop: the blades go to feather at their rate, the
                        // controller's loops no longer act.
                        let c = &mut block.ctl[l];
                        c.pitch_rad = (c.pitch_rad
                            + f(e.feather_rate_radps) * f(k.ctl.sample_period_s))
                        .min(f(k.ctl.pitch_max_rad));
                    } else if k.h.generator_from_input == 2 {
                        // Speed tracking: the reference at this step from the lane's series.
                        let i = (step / sps) as usize;
                        let u = f((step % sps) as f64) * inv_sps;
                        let (e0, e1) = (block.excitation[i][2][l], block.excitation[i + 1][2][l]);
                        let reference = e0 + u * (e1 - e0);
                        let gen_ref = k.ratio[gen] * block.held.rotor_speed_base[l];
                        let dev = k.ratio[gen] * block.x[2 * n][l] + block.x[n + gen][l];
                        tracking_sample(&k.ctl, &mut block.ctl[l], dev, gen_ref, reference);
                    } else {
                        let gen_ref = k.ratio[gen] * block.held.rotor_speed_base[l];
                        let dev = k.ratio[gen] * block.x[2 * n][l] + block.x[n + gen][l];
                        controller_sample(&k.ctl, &mut block.ctl[l], dev, gen_ref);
                    }
                    block.held.torque[l] = block.ctl[l].torque_nm;
                    block.held.pitch[l] = block.ctl[l].pitch_rad;
                }
            }
            for l in 0..BLOCK {
                let (c, v, b) = event_factors::<R>(&block.events[l], step);
                block.held.connection[l] = c;
                block.held.voltage[l] = v;
                block.held.brake[l] = b;
            }
            // Excitation at the stage times t_n, t_n + dt/2 and t_n + dt, from the integer step count.
            let i = (step / sps) as usize;
            let r = f((step % sps) as f64);
            let lerp = |c: R| -> [V<R>; EXCITATION_CHANNELS] {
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
            k.rhs::<true>(&block.x, &mut k1, &wa, &block.held, &mut scratch, &mut rec);
            axpy(&mut tmp, &block.x, half_dt, &k1);
            k.rhs::<false>(&tmp, &mut k2, &wb, &block.held, &mut scratch, &mut dummy);
            axpy(&mut tmp, &block.x, half_dt, &k2);
            k.rhs::<false>(&tmp, &mut k3, &wb, &block.held, &mut scratch, &mut dummy);
            axpy(&mut tmp, &block.x, dt, &k3);
            k.rhs::<false>(&tmp, &mut k4, &wc, &block.held, &mut scratch, &mut dummy);
            rk4_combine(&mut block.x, sixth_dt, [&k1, &k2, &k3, &k4]);
            // Phases stay wrapped in [0, 2 pi) so that f32 keeps their digits.
            for s in 2 * n + 1..2 * n + 2 + g {
                for l in 0..BLOCK {
                    let p = block.x[s][l];
                    block.x[s][l] = p - two_pi * (p * inv_two_pi).floor();
                }
            }

            // Reductions of the values at t_n (recorded in the first stage).
            let mut sum = splat(R::zero());
            for (c, ch) in k.channels.iter().enumerate() {
                k.channel_values(ch, &rec, &block.held, &mut values[c]);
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
            block.rotor_speed[l] =
                block.held.rotor_speed_base[l].to_f64() + block.x[2 * n][l].to_f64();
            block.x[2 * n][l] = R::zero();
            // The controller's filter is a deviation from the base's generator speed: it moves
            // with the base.
            let old_ref = k.ratio[gen] * block.held.rotor_speed_base[l];
            let new_ref = k.ratio[gen] * f(block.rotor_speed[l]);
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
            for m in 0..k.meshes.len() {
                partial.contact_steps.push(acc.contact_steps[m][l]);
                partial.contact_events.push(acc.contact_events[m][l]);
                partial.contact_first_step.push(acc.contact_first[m][l]);
            }
            partial.diverged_at_step = block.diverged[l];
            sink.absorb(lane, &partial);
        }
    }
}
