//! Static transmission error: a gear pair driven through its mesh by a sinusoidal transmission
//! error responds as a damped oscillator forced through its spring, whose steady-state force
//! has a closed form.

mod common;

use common::lanes::{oscillator, run_program};
use drivelanes::program::*;
use drivelanes::solve::Precision;

#[test]
fn a_gear_pair_forced_by_its_transmission_error_has_the_closed_form_force() {
    // Wheel (DOF 0, the reference) 500 kg m^2 on a 0.4 m base circle, pinion 10 kg m^2 on
    // 0.1 m, 96/24 teeth, a 1e9 N/m mesh with 5 % damping and no backlash; 10 um of
    // transmission error on the first mesh harmonic. No torque acts: the pair turns freely at
    // 8.375 rad/s, so the mesh frequency 96 x 8.375 = 804 rad/s sits at 0.7 of the pair's
    // natural frequency.
    let (jw, jp, rbw, rbp, k): (f64, f64, f64, f64, f64) = (500.0, 10.0, 0.4, 0.1, 1e9);
    let m_eq = 1.0 / (rbw * rbw / jw + rbp * rbp / jp);
    let c = 2.0 * 0.05 * (k * m_eq).sqrt();
    let e = 1e-5;
    let dt = 2e-5;
    let mut p = oscillator(jw, jp, 0.0, dt);
    p.dofs[1].ratio = 4.0;
    p.springs.clear();
    p.header.n_spring = 0;
    let mut dofs = [0u32; MAX_MESH_DOFS];
    let mut g = [0.0; MAX_MESH_DOFS];
    (dofs[0], g[0], dofs[1], g[1]) = (0, rbw, 1, -rbp);
    let mut mesh: Mesh = bytemuck::Zeroable::zeroed();
    mesh.dofs = dofs;
    mesh.g = g;
    mesh.stiffness_mean = k;
    mesh.damping = c;
    mesh.ste_sin_m[0] = e;
    p.meshes = vec![mesh];
    p.header.n_mesh = 1;
    p.phase_groups = vec![PhaseGroup {
        dofs: [1, 1],
        rate: [24.0, 0.0],
        initial_phase_rad: 0.0,
    }];
    p.header.n_phase_group = 1;
    p.channels = vec![Channel {
        kind: ChannelKind::MeshForce,
        index: 0,
        scale: 1.0,
    }];
    let omega_ref = 8.375;
    let mut input = LaneInput::no_events();
    input.rotor_speed_radps = omega_ref;
    let steps = 50_000u64; // 1 s
    let r = &run_program(&p, &[input], &[0.0, 0.0], steps, Precision::F64)[0];
    let f: Vec<f64> = r.series.clone();
    // Least-squares fit of A sin(w t) + B cos(w t) over the last 0.5 s, after the start-up
    // transient has decayed (zeta w_n = 57 /s: e^-28 by then); sample i is the state at the
    // start of step i, t = i dt.
    let w = 96.0 * omega_ref;
    let (mut ss, mut sc, mut cc, mut fs, mut fc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, v) in f.iter().enumerate().skip(steps as usize / 2) {
        let t = i as f64 * dt;
        let (s, co) = (w * t).sin_cos();
        ss += s * s;
        sc += s * co;
        cc += co * co;
        fs += v * s;
        fc += v * co;
    }
    let det = ss * cc - sc * sc;
    let (a, b) = ((fs * cc - fc * sc) / det, (fc * ss - fs * sc) / det);
    // m x'' + c x' + k x = k e(t), force F = k (x - e) + c x': for e = E sin(w t) the steady
    // state is F = E Im(G e^{iwt}) with G = H (k + i c w) - k, H = k / (k - m w^2 + i c w).
    let (hr, hi) = {
        let (re, im) = (k - m_eq * w * w, c * w);
        let d = re * re + im * im;
        (k * re / d, -k * im / d)
    };
    let (gr, gi) = (hr * k - hi * c * w - k, hr * c * w + hi * k);
    let (want_a, want_b) = (e * gr, e * gi);
    let amp = (want_a * want_a + want_b * want_b).sqrt();
    // RK4 at w dt = 0.016 and the fit over 64 periods: both to a few 1e-6 of the amplitude;
    // 1e-4 allowed.
    assert!(
        (a - want_a).abs() < 1e-4 * amp && (b - want_b).abs() < 1e-4 * amp,
        "force {a} sin + {b} cos against {want_a} sin + {want_b} cos (N)"
    );
    // The closed form itself: about 2 x k e r^2 / (1 - r^2) at r = 0.7, some 9.6 kN.
    assert!(amp > 5e3 && amp < 2e4, "{amp}");
}
