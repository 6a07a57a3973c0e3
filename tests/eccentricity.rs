//! Gear eccentricity: a gear whose mass centre sits off its axis, turning on isotropic linear
//! bearings, answers with the classical unbalance response, whose bearing force has a closed
//! form.

mod common;

use common::lanes::{oscillator, run_program};
use drivelanes::program::*;
use drivelanes::solve::Precision;

#[test]
fn an_eccentric_gear_on_its_bearings_has_the_closed_form_response() {
    // A 10 kg m^2 gear body of 100 kg turning at 200 rad/s on bearings of 1e7 N/m with 10 %
    // damping (natural frequency 316 rad/s), its mass centre 0.1 mm off the axis.
    let (m, k, omega): (f64, f64, f64) = (100.0, 1e7, 200.0);
    let c = 2.0 * 0.1 * (k * m).sqrt();
    let me = m * 1e-4;
    let dt = 1e-5;
    let mut p = oscillator(10.0, m, 0.0, dt);
    p.dofs = vec![
        Dof {
            inertia: 10.0,
            ratio: 1.0,
        },
        Dof {
            inertia: m,
            ratio: 0.0,
        },
        Dof {
            inertia: m,
            ratio: 0.0,
        },
    ];
    p.header.n_dof = 3;
    p.header.generator_dof = 0;
    p.springs = (1..3)
        .map(|d| Spring::between(d, GROUND, 1.0, 0.0, k, c))
        .collect();
    p.header.n_spring = 2;
    p.phase_groups = vec![PhaseGroup {
        dofs: [0, 0],
        rate: [1.0, 0.0],
        initial_phase_rad: 0.0,
    }];
    p.header.n_phase_group = 1;
    p.unbalances = vec![Unbalance {
        dofs: [0, 1, 2],
        phase_group: 0,
        mass_eccentricity_kgm: me,
    }];
    p.channels = (0..2)
        .map(|i| Channel {
            kind: CH_SPRING_LOAD,
            index: i,
            scale: 1.0,
        })
        .collect();
    p.header.n_channel = 2;
    let mut input = LaneInput::no_events();
    input.rotor_speed_radps = omega;
    let steps = 120_000u64; // 1.2 s
    let r = &run_program(&p, &[input], &[0.0; 3], steps, Precision::F64)[0];
    // M x'' + c x' + k x = m e W^2 cos(W t): X = m e W^2 / (k - M W^2 + i c W), and the bearing
    // carries (k + i c W) X. Fitted over the last 0.6 s (the start-up transient decays at
    // zeta w_n = 32 /s: e^-19 by then); sample i is the state at the start of step i.
    let (dr, di) = (k - m * omega * omega, c * omega);
    let d2 = dr * dr + di * di;
    let (xr, xi) = (me * omega * omega * dr / d2, -me * omega * omega * di / d2);
    let (fr, fi) = (k * xr - c * omega * xi, k * xi + c * omega * xr);
    let amp = fr.hypot(fi);
    for (ch, (want_c, want_s)) in [(0usize, (fr, -fi)), (1, (fi, fr))] {
        let (mut ss, mut sc, mut cc, mut fs, mut fc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (i, b) in r.series.chunks(2).enumerate().skip(60_000) {
            let t = i as f64 * dt;
            let (s, co) = (omega * t).sin_cos();
            ss += s * s;
            sc += s * co;
            cc += co * co;
            fs += b[ch] * s;
            fc += b[ch] * co;
        }
        let det = ss * cc - sc * sc;
        let (a_s, a_c) = ((fs * cc - fc * sc) / det, (fc * ss - fs * sc) / det);
        // RK4 at W dt = 2e-3 and the fit over 19 periods: to round-off; 1e-5 allowed.
        assert!(
            (a_c - want_c).abs() < 1e-5 * amp && (a_s - want_s).abs() < 1e-5 * amp,
            "bearing {ch}: {a_c} cos + {a_s} sin against {want_c} cos + {want_s} sin (N)"
        );
    }
}
