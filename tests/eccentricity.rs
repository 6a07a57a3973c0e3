//! Gear eccentricity: a gear whose mass centre sits off its axis, turning on isotropic linear
//! bearings, answers with the classical unbalance response, whose bearing force has a closed
//! form.

mod common;

use common::lanes::{oscillator, run_program};
use drivelanes::program::*;
use drivelanes::solve::Precision;

/// A gear body (DOF `rot` of `dofs`) of mass `m` translating in x, y (DOFs 2, 3) on isotropic
/// bearings of stiffness `k` and damping `c`, its mass centre `e` off the axis, turning at
/// `omega` against the frame of the phase group `group`, in which its offset turns at `rel`.
/// Runs 1.2 s and fits the bearing forces' cos and sin at `rel` over the last 0.6 s against the
/// closed form X = m e omega^2 / (k - m rel^2 + i c rel) (the centrifugal force of the absolute
/// speed, turning at the relative one); the bearing carries (k + i c rel) X.
fn unbalance_response(
    p: LaneProgram,
    input: LaneInput,
    (m, k, c): (f64, f64, f64),
    me: f64,
    omega: f64,
    rel: f64,
    dt: f64,
) {
    let n = p.dofs.len();
    let steps = 120_000u64;
    let r = &run_program(&p, &[input], &vec![0.0; n], steps, Precision::F64)[0];
    // The start-up transient decays at zeta w_n = 32 /s: e^-19 by the fit's start; sample i is
    // the state at the start of step i.
    let (dr, di) = (k - m * rel * rel, c * rel);
    let d2 = dr * dr + di * di;
    let f = me * omega * omega;
    let (xr, xi) = (f * dr / d2, -f * di / d2);
    let (fr, fi) = (k * xr - c * rel * xi, k * xi + c * rel * xr);
    let amp = fr.hypot(fi);
    for (ch, (want_c, want_s)) in [(0usize, (fr, -fi)), (1, (fi, fr))] {
        let (mut ss, mut sc, mut cc, mut fs, mut fc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (i, b) in r.series.chunks(2).enumerate().skip(60_000) {
            let t = i as f64 * dt;
            let (s, co) = (rel * t).sin_cos();
            ss += s * s;
            sc += s * co;
            cc += co * co;
            fs += b[ch] * s;
            fc += b[ch] * co;
        }
        let det = ss * cc - sc * sc;
        let (a_s, a_c) = ((fs * cc - fc * sc) / det, (fc * ss - fs * sc) / det);
        // RK4 at rel dt = 2e-3 and the fit over 14 or more periods: to round-off; 1e-5
        // allowed.
        assert!(
            (a_c - want_c).abs() < 1e-5 * amp && (a_s - want_s).abs() < 1e-5 * amp,
            "bearing {ch}: {a_c} cos + {a_s} sin against {want_c} cos + {want_s} sin (N)"
        );
    }
}

/// The program: DOF 0 the reference turning at the lane's rotor speed, then the other
/// `rotations` (inertia, ratio), then x and y of a body of mass `m` on its bearings, recorded as
/// channels 0 and 1; the body's mass centre (`me`) turns with rotation `rot`, in the frame of
/// rotation `frame` where one is given.
fn unbalanced_body(
    rotations: &[(f64, f64)],
    (m, k, c): (f64, f64, f64),
    me: f64,
    (rot, frame): (u32, Option<u32>),
    dt: f64,
) -> LaneProgram {
    let mut p = oscillator(10.0, m, 0.0, dt);
    p.dofs = rotations
        .iter()
        .map(|&(inertia, ratio)| Dof { inertia, ratio })
        .chain((0..2).map(|_| Dof {
            inertia: m,
            ratio: 0.0,
        }))
        .collect();
    let x = rotations.len() as u32;
    p.header.n_dof = p.dofs.len() as u32;
    p.header.generator_dof = 0;
    p.springs = (x..x + 2)
        .map(|d| Spring::between(d, GROUND, 1.0, 0.0, k, c))
        .collect();
    p.header.n_spring = 2;
    p.channels = (0..2)
        .map(|i| Channel {
            kind: ChannelKind::SpringLoad,
            index: i,
            scale: 1.0,
        })
        .collect();
    p.header.n_channel = 2;
    p.phase_groups = vec![match frame {
        None => PhaseGroup {
            dofs: [rot, rot],
            rate: [1.0, 0.0],
            initial_phase_rad: 0.0,
        },
        Some(f) => PhaseGroup {
            dofs: [rot, f],
            rate: [1.0, -1.0],
            initial_phase_rad: 0.0,
        },
    }];
    p.header.n_phase_group = 1;
    p.unbalances = vec![Unbalance {
        dofs: [rot, x, x + 1],
        phase_group: 0,
        mass_eccentricity_kgm: me,
    }];
    p
}

#[test]
fn an_eccentric_gear_on_its_bearings_has_the_closed_form_response() {
    // A 10 kg m^2 gear body of 100 kg turning at 200 rad/s on bearings of 1e7 N/m with 10 %
    // damping (natural frequency 316 rad/s), its mass centre 0.1 mm off the axis.
    let (m, k, omega): (f64, f64, f64) = (100.0, 1e7, 200.0);
    let c = 2.0 * 0.1 * (k * m).sqrt();
    let me = m * 1e-4;
    let dt = 1e-5;
    let p = unbalanced_body(&[(10.0, 1.0)], (m, k, c), me, (0, None), dt);
    let mut input = LaneInput::no_events();
    input.rotor_speed_radps = omega;
    unbalance_response(p, input, (m, k, c), me, omega, omega, dt);
}

/// In a planetary stage's carrier frame (a sun on its bearing, tests/planetary_bending.rs) the
/// offset mass centre turns at the sun's speed less the carrier's, while the force keeps the
/// magnitude of the sun's own speed: the carrier turning at 50 rad/s, the sun at 4 times that.
#[test]
fn an_eccentric_sun_turns_its_force_in_the_carriers_frame() {
    let (m, k): (f64, f64) = (100.0, 1e7);
    let c = 2.0 * 0.1 * (k * m).sqrt();
    let me = m * 1e-4;
    let dt = 1e-5;
    let omega_c = 50.0;
    let p = unbalanced_body(&[(10.0, 1.0), (1.0, 4.0)], (m, k, c), me, (1, Some(0)), dt);
    let mut input = LaneInput::no_events();
    input.rotor_speed_radps = omega_c;
    unbalance_response(p, input, (m, k, c), me, 4.0 * omega_c, 3.0 * omega_c, dt);
}
