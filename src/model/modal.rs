//! Linear analysis of an assembled program on the host, in f64: stiffness and damping matrices,
//! static deflection, natural frequencies, the two-inertia reduction and the largest stable
//! RK4 step.

use crate::program::{Dof, GeneratorKind, LaneProgram, Mesh, Spring, GROUND};
use nalgebra::Complex;
use nalgebra::{DMatrix, DVector};

/// Which stiffness a mesh contributes to the linearised model.
#[derive(Clone, Copy, PartialEq)]
pub enum MeshStiffness {
    Mean,
    /// The largest value over the mesh cycle, for stability bounds.
    Peak,
}

fn mesh_k(m: &Mesh, which: MeshStiffness) -> f64 {
    match which {
        MeshStiffness::Mean => m.stiffness_mean,
        MeshStiffness::Peak => {
            let amp: f64 = m
                .sin_coef
                .iter()
                .zip(&m.cos_coef)
                .map(|(s, c)| s.hypot(*c))
                .sum();
            m.stiffness_mean * (1.0 + amp)
        }
    }
}

/// Stiffness and damping matrices over the absolute coordinates, every mesh in contact (a
/// following DOF's absolute coordinate: LaneProgram::absolute).
pub fn matrices(p: &LaneProgram, which: MeshStiffness) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = p.dofs.len();
    let mut k = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    let mut add = |terms: &[(u32, f64)], kk: f64, cc: f64| {
        for &(i, gi) in terms {
            for &(j, gj) in terms {
                k[(i as usize, j as usize)] += kk * gi * gj;
                c[(i as usize, j as usize)] += cc * gi * gj;
            }
        }
    };
    // In absolute coordinates: a shaft that follows a platform is held by it (Follow).
    for (si, s) in p.springs.iter().enumerate() {
        let terms: Vec<(u32, f64)> = p
            .absolute_terms(si)
            .into_iter()
            .map(|(d, g)| (d as u32, g))
            .collect();
        add(&terms, s.stiffness, s.damping);
    }
    for m in &p.meshes {
        let terms: Vec<(u32, f64)> = m.terms().map(|(d, g)| (d as u32, g)).collect();
        add(&terms, mesh_k(m, which), m.damping);
    }
    for m in &p.moorings {
        // The mooring's tangent at the platform's rest position.
        add(&[(m.dof, 1.0)], m.stiffness_at(0.0), 0.0);
    }
    (k, c)
}

pub fn spring_load(s: &Spring, psi: &[f64]) -> f64 {
    s.stiffness * s.terms().iter().map(|(d, g)| g * psi[*d]).sum::<f64>()
}

/// The mesh's elastic force at rest, backlash included.
pub fn mesh_force_static(m: &Mesh, psi: &[f64]) -> f64 {
    let delta: f64 = m
        .dofs
        .iter()
        .zip(&m.g)
        .map(|(d, g)| g * psi[*d as usize])
        .sum();
    m.stiffness_mean * ((delta - m.half_backlash).max(0.0) + (delta + m.half_backlash).min(0.0))
}

/// Deviations at rest under rotor torque `t_rotor` and generator torque `t_gen` (which balance
/// through the gear ratio), every mesh pressed on its drive flank. psi_0 = 0 fixes the rigid mode.
/// The program's constant loads (the rotor's weight) act too; the thrust is zero.
pub fn static_deflection(p: &LaneProgram, t_rotor: f64, t_gen: f64) -> Vec<f64> {
    static_deflection_with_thrust(p, t_rotor, t_gen, 0.0)
}

/// `static_deflection` with the rotor's thrust `thrust` (N) as well; a mooring's table is
/// followed by Newton's method from its tangent at rest.
pub fn static_deflection_with_thrust(
    p: &LaneProgram,
    t_rotor: f64,
    t_gen: f64,
    thrust: f64,
) -> Vec<f64> {
    static_deflection_under(p, t_rotor, t_gen, thrust, &[], 0.0)
}

/// `static_deflection_with_thrust` with the program's input loads (a decoupled file's hub
/// loads) at the excitation sample `sample` as well (an empty sample leaves them out), and the
/// unbalances that turn with the rotor at `rotor_speed_radps` in their initial direction: a
/// rotor's 1P imbalance is quasi-static against the shaft's modes, so a case starts in its
/// equilibrium instead of ringing the lightly damped tilt modes. A gear's unbalance turns too
/// fast for that and is left out.
pub fn static_deflection_under(
    p: &LaneProgram,
    t_rotor: f64,
    t_gen: f64,
    thrust: f64,
    sample: &[f64],
    rotor_speed_radps: f64,
) -> Vec<f64> {
    let n = p.dofs.len();
    let (k, _) = matrices(p, MeshStiffness::Mean);
    let mut f = DVector::zeros(n);
    f[0] += t_rotor;
    f[p.header.generator_dof as usize] -= t_gen;
    for b in &p.body_forces {
        f[b.dof as usize] += b.force;
    }
    for t in &p.thrusts {
        for (d, c) in t.dofs.iter().zip(&t.coef) {
            if *d != GROUND {
                f[*d as usize] += c * thrust;
            }
        }
    }
    if !sample.is_empty() {
        for l in &p.input_loads {
            f[l.dof as usize] += l.coef * sample[l.slot as usize];
        }
    }
    for u in p.unbalances.iter().filter(|u| u.dofs[0] == 0) {
        let group = &p.phase_groups[u.phase_group as usize];
        let force = u.mass_eccentricity_kgm * rotor_speed_radps * rotor_speed_radps;
        let (sin, cos) = group.initial_phase_rad.sin_cos();
        f[u.dofs[1] as usize] += force * cos;
        f[u.dofs[2] as usize] += force * sin;
    }
    // The shaft's torque on a floating platform: the rotor's, in equilibrium.
    for r in &p.torque_reactions {
        for (d, c) in r.dofs.iter().zip(&r.coef) {
            if *d != GROUND {
                f[*d as usize] += c * t_rotor;
            }
        }
    }
    // The blades' thrust shares at blade 1's first azimuth, by the law itself.
    for bt in &p.blade_thrusts {
        let law = crate::program::laws::hub::BladeThrust::<f64>::of(bt);
        let phase = p.phase_groups[bt.phase_group as usize].initial_phase_rad;
        let m = law.moments(thrust, (phase.cos(), phase.sin()));
        let [tilt, yaw] = law.on();
        f[tilt] -= m.y;
        f[yaw] += m.z;
    }
    // A mesh on its drive flank pushes as k (delta - b/2): the offset k b/2 g acts as a load.
    let loaded = t_gen > 0.0;
    for m in &p.meshes {
        let sign = if loaded { 1.0 } else { 0.0 };
        for (d, g) in m.dofs.iter().zip(&m.g) {
            f[*d as usize] += sign * m.stiffness_mean * m.half_backlash * g;
        }
    }
    let kr = k.view((1, 1), (n - 1, n - 1)).into_owned();
    let fr = f.rows(1, n - 1).into_owned();
    let mut x = kr
        .clone()
        .lu()
        .solve(&fr)
        .unwrap_or_else(|| DVector::zeros(n - 1));
    if !p.moorings.is_empty() {
        // Newton on K x + (F_m(x) - k_m(0) x) = f: the linear part holds the tangent at rest.
        for _ in 0..50 {
            let mut residual = &fr - &kr * &x;
            let mut jacobian = kr.clone();
            for m in &p.moorings {
                let i = m.dof as usize - 1;
                let k0 = m.stiffness_at(0.0);
                residual[i] -= m.force_at(x[i]) - k0 * x[i];
                jacobian[(i, i)] += m.stiffness_at(x[i]) - k0;
            }
            let Some(dx) = jacobian.lu().solve(&residual) else {
                break;
            };
            x += &dx;
            if dx.amax() <= 1e-12 * x.amax().max(1e-9) {
                break;
            }
        }
    }
    let mut psi = vec![0.0; n];
    psi[1..].copy_from_slice(x.as_slice());
    if p.follows.is_empty() {
        psi
    } else {
        p.stored(&psi)
    }
}

/// Undamped natural frequencies in Hz, ascending, rigid-body mode included (at ~0 Hz).
/// Generalised eigenproblem K phi = w^2 M phi through the Cholesky factor of the diagonal M.
pub fn natural_frequencies_hz(p: &LaneProgram, which: MeshStiffness) -> Vec<f64> {
    let (k, _) = matrices(p, which);
    let inv_sqrt_m: Vec<f64> = p.dofs.iter().map(|d| 1.0 / d.inertia.sqrt()).collect();
    let n = p.dofs.len();
    let a = DMatrix::from_fn(n, n, |i, j| k[(i, j)] * inv_sqrt_m[i] * inv_sqrt_m[j]);
    let a = (&a + a.transpose()) * 0.5;
    let mut w: Vec<f64> = a
        .symmetric_eigenvalues()
        .iter()
        .map(|l| l.max(0.0).sqrt() / std::f64::consts::TAU)
        .collect();
    w.sort_by(|x, y| x.partial_cmp(y).unwrap());
    w
}

/// The rotor against everything downstream referred to the rotor through the kinematic ratios,
/// joined by the main shaft: (J_rotor, J_downstream, k_main_shaft).
pub fn two_inertia_reduction(p: &LaneProgram) -> (f64, f64, f64) {
    let j_down: f64 = p.dofs[1..]
        .iter()
        .map(|d| d.inertia * d.ratio * d.ratio)
        .sum();
    (p.dofs[0].inertia, j_down, p.springs[0].stiffness)
}

/// The two-inertia reduction as a program of its own (2 DOFs, one spring), so that the same
/// eigen-analysis that serves the full model can be checked against the closed form.
pub fn two_inertia_program(full: &LaneProgram) -> LaneProgram {
    let (j1, j2, k) = two_inertia_reduction(full);
    let mut p = full.clone();
    p.dofs = vec![
        Dof {
            inertia: j1,
            ratio: 1.0,
        },
        Dof {
            inertia: j2,
            ratio: 1.0,
        },
    ];
    p.springs = vec![Spring::between(0, 1, 1.0, 1.0, k, full.springs[0].damping)];
    p.meshes.clear();
    p.phase_groups.clear();
    p.header.n_dof = 2;
    p.header.n_spring = 1;
    p.header.n_mesh = 0;
    p.header.n_phase_group = 0;
    p.header.generator_dof = 1;
    p
}

/// Free-free frequency of two inertias on a spring: sqrt(k (1/J1 + 1/J2)) / 2 pi.
pub fn two_mass_frequency_hz(j1: f64, j2: f64, k: f64) -> f64 {
    (k * (1.0 / j1 + 1.0 / j2)).sqrt() / std::f64::consts::TAU
}

/// |R(z)| of classical RK4, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24.
fn rk4_gain(re: f64, im: f64) -> f64 {
    let z = nalgebra::Complex::new(re, im);
    (1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0).norm()
}

/// The largest step for which every eigenvalue of the linearised first-order system (peak mesh
/// stiffness, all meshes in contact) stays inside RK4's stability region, and the highest natural
/// frequency in Hz.
pub fn max_stable_step(p: &LaneProgram) -> (f64, f64) {
    let n = p.dofs.len();
    let (k, c) = matrices(p, MeshStiffness::Peak);
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        let inv_m = 1.0 / p.dofs[i].inertia;
        for j in 0..n {
            a[(n + i, j)] = -k[(i, j)] * inv_m;
            a[(n + i, n + j)] = -c[(i, j)] * inv_m;
        }
    }
    // A bounded Schur iteration: a model whose matrix has no converging eigen-decomposition
    // (non-finite or absurdly scaled entries, from a slip in the study) is reported as allowing
    // no step, so that the study is refused instead of the analysis never ending.
    if a.iter().any(|x| !x.is_finite()) {
        return (0.0, f64::INFINITY);
    }
    let Some(schur) = a.try_schur(1e-14, 100_000) else {
        return (0.0, f64::INFINITY);
    };
    let eig = schur.complex_eigenvalues();
    let mut h_max = f64::INFINITY;
    let w_max = eig.iter().fold(0.0f64, |m, l| m.max(l.norm()));
    for l in eig.iter() {
        let r = l.norm();
        // The rigid-body mode sits at 0 (to round-off, possibly with a tiny positive real part):
        // it limits no step. A real part that round-off made positive is taken as 0.
        if r < 1e-9 * w_max {
            continue;
        }
        let l = nalgebra::Complex::new(l.re.min(0.0), l.im);
        // Walk out along the ray h * lambda until the gain exceeds 1, then bisect the crossing.
        let (mut lo, mut hi) = (0.0, 0.0);
        let step = 0.01 / r;
        let mut h = step;
        while h * r < 10.0 {
            if rk4_gain(h * l.re, h * l.im) > 1.0 + 1e-12 {
                hi = h;
                break;
            }
            lo = h;
            h += step;
        }
        if hi == 0.0 {
            continue;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if rk4_gain(mid * l.re, mid * l.im) > 1.0 + 1e-12 {
                hi = mid
            } else {
                lo = mid
            }
        }
        h_max = h_max.min(lo);
    }
    (h_max, w_max / std::f64::consts::TAU)
}

/// One mode of the linearised model: mean mesh stiffness, no backlash, every mesh in contact.
#[derive(Debug, Clone)]
pub struct Mode {
    pub frequency_hz: f64,
    /// phi^T C phi / (2 omega phi^T M phi): exact for proportional damping, the usual modal
    /// estimate otherwise; 0 for the rigid-body mode.
    pub damping_ratio: f64,
    /// Mass-normalised shape (phi^T M phi = 1), its largest entry positive.
    pub shape: Vec<f64>,
    /// Each DOF's share of the mode's kinetic energy, m_i phi_i^2 (sums to 1).
    pub energy: Vec<f64>,
}

/// Natural frequencies, damping ratios and shapes, ascending in frequency: the generalised
/// symmetric problem K phi = w^2 M phi solved as M^-1/2 K M^-1/2 (M is diagonal).
pub fn modes(p: &LaneProgram) -> Vec<Mode> {
    let (k, c) = matrices(p, MeshStiffness::Mean);
    let n = p.dofs.len();
    let m: Vec<f64> = p.dofs.iter().map(|d| d.inertia).collect();
    let s: Vec<f64> = m.iter().map(|x| 1.0 / x.sqrt()).collect();
    let a = DMatrix::from_fn(n, n, |i, j| k[(i, j)] * s[i] * s[j]);
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let w_max = eig.eigenvalues.iter().fold(0.0f64, |x, l| x.max(l.abs()));
    let mut out: Vec<Mode> = (0..n)
        .map(|j| {
            let lambda = eig.eigenvalues[j].max(0.0);
            let mut shape: Vec<f64> = (0..n).map(|i| eig.eigenvectors[(i, j)] * s[i]).collect();
            let big = shape
                .iter()
                .copied()
                .fold(0.0f64, |b, x| if x.abs() > b.abs() { x } else { b });
            if big < 0.0 {
                shape.iter_mut().for_each(|x| *x = -*x);
            }
            let energy: Vec<f64> = (0..n).map(|i| m[i] * shape[i] * shape[i]).collect();
            let omega = lambda.sqrt();
            // The rigid-body mode sits at 0 up to round-off.
            let rigid = lambda <= 1e-12 * w_max;
            let damping_ratio = if rigid {
                0.0
            } else {
                let v = DVector::from_column_slice(&shape);
                (v.transpose() * &c * &v)[(0, 0)] / (2.0 * omega)
            };
            Mode {
                frequency_hz: if rigid {
                    0.0
                } else {
                    omega / std::f64::consts::TAU
                },
                damping_ratio,
                shape,
                energy,
            }
        })
        .collect();
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    out
}

/// A damper to ground in the linearisation: a torque -c omega on one DOF's absolute speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundDamper {
    pub dof: usize,
    pub damping_nms_per_rad: f64,
}

/// What the generator model adds to the linearisation at the operating point, and a sentence
/// that says so (the `modal` output prints and records it).
pub fn generator_damping(p: &LaneProgram) -> (Option<GroundDamper>, String) {
    let gen = p.header.generator_dof as usize;
    let e = &p.electrical;
    match e.model {
        GeneratorKind::Induction => (
            Some(GroundDamper {
                dof: gen,
                damping_nms_per_rad: e.induction_slope_nms,
            }),
            format!(
                "included: the induction machine's slip law, dT/domega = {:.4e} N m s/rad on the generator shaft, as damping to ground (connected, below pull-out)",
                e.induction_slope_nms
            ),
        ),
        model => {
            // The torque demand follows the controller's filtered speed; DISCON's filter corner
            // (0.25 Hz on the 5 MW) lies below the drivetrain's modes, so at their frequencies the
            // demand hardly moves and adds neither damping nor stiffness.
            let c = &p.controller;
            let corner_hz = if c.filter_alpha > 0.0 && c.sample_period_s > 0.0 {
                -c.filter_alpha.ln() / c.sample_period_s / std::f64::consts::TAU
            } else {
                f64::INFINITY
            };
            let machine = if model == GeneratorKind::Dfig {
                "the DFIG's rotor currents follow the converter's torque demand"
            } else {
                "the converter's torque follows its demand"
            };
            (
                None,
                format!(
                    "not included: {machine}, which follows the controller's filtered speed (corner {corner_hz:.3} Hz), not the shaft's oscillation"
                ),
            )
        }
    }
}

/// Modes of the linearised model with `dampers` to ground added to its damping: the complex
/// eigenvalues lambda of the first-order system [0 I; -M^-1 K -M^-1 C] give each oscillating mode
/// its natural frequency |lambda| / 2 pi and damping ratio -Re lambda / |lambda|, exact for any
/// damping (the projection of `modes` is not, once a damper to ground dominates a mode). The
/// rigid-body mode of `modes` comes first, as there; modes that the dampers make overdamped
/// (real eigenvalues) are left out. Without dampers this is `modes`.
pub fn damped_modes(p: &LaneProgram, dampers: &[GroundDamper]) -> Vec<Mode> {
    let undamped = modes(p);
    if dampers.is_empty() {
        return undamped;
    }
    let (k, mut c) = matrices(p, MeshStiffness::Mean);
    for d in dampers {
        c[(d.dof, d.dof)] += d.damping_nms_per_rad;
    }
    let n = p.dofs.len();
    let m: Vec<f64> = p.dofs.iter().map(|d| d.inertia).collect();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -k[(i, j)] / m[i];
            a[(n + i, n + j)] = -c[(i, j)] / m[i];
        }
    }
    let Some(schur) = a.clone().try_schur(1e-14, 100_000) else {
        return undamped;
    };
    let eig = schur.complex_eigenvalues();
    let w_max = eig.iter().fold(0.0f64, |x, l| x.max(l.norm()));
    let ac = a.map(|x| Complex::new(x, 0.0));
    let mut out: Vec<Mode> = undamped.into_iter().take(1).collect();
    for l in eig.iter().filter(|l| l.im > 1e-9 * w_max) {
        let omega = l.norm();
        let v = eigenvector(&ac, *l);
        // Displacements, turned so that the largest is real and positive, as a real shape.
        let big = (0..n)
            .max_by(|&i, &j| v[i].norm().total_cmp(&v[j].norm()))
            .unwrap_or(0);
        let turn = v[big].conj() / v[big].norm();
        let mut shape: Vec<f64> = (0..n).map(|i| (v[i] * turn).re).collect();
        let norm = shape
            .iter()
            .zip(&m)
            .map(|(x, mi)| mi * x * x)
            .sum::<f64>()
            .sqrt();
        shape.iter_mut().for_each(|x| *x /= norm);
        let e: Vec<f64> = (0..n).map(|i| m[i] * v[i].norm_sqr()).collect();
        let total: f64 = e.iter().sum();
        out.push(Mode {
            frequency_hz: omega / std::f64::consts::TAU,
            damping_ratio: -l.re / omega,
            shape,
            energy: e.iter().map(|x| x / total).collect(),
        });
    }
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    out
}

/// The eigenvector of `a` for its eigenvalue `lambda`, by inverse iteration with a shift just off
/// the eigenvalue (the solve is then nearly singular in the eigenvector's direction only).
fn eigenvector(a: &DMatrix<Complex<f64>>, lambda: Complex<f64>) -> DVector<Complex<f64>> {
    let n = a.nrows();
    let shift = lambda * Complex::new(1.0 + 1e-10, 1e-10);
    let b = a - DMatrix::from_diagonal_element(n, n, shift);
    let lu = b.lu();
    let mut v = DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.0));
    for _ in 0..4 {
        let Some(next) = lu.solve(&v) else {
            break;
        };
        let norm = next.norm();
        v = next / Complex::new(norm, 0.0);
    }
    v
}

/// The DOFs holding at least 15 % of a mode's kinetic energy, largest first, e.g.
/// `hss_pinion 61 %, generator 30 %` (the largest alone when none reaches 15 %).
pub fn mode_label(mode: &Mode, dof_names: &[String]) -> String {
    let mut order: Vec<usize> = (0..mode.energy.len()).collect();
    order.sort_by(|&a, &b| mode.energy[b].total_cmp(&mode.energy[a]));
    let mut parts: Vec<String> = order
        .iter()
        .take_while(|&&i| mode.energy[i] >= 0.15)
        .map(|&i| format!("{} {:.0} %", dof_names[i], 100.0 * mode.energy[i]))
        .collect();
    if parts.is_empty() {
        let i = order[0];
        parts.push(format!("{} {:.0} %", dof_names[i], 100.0 * mode.energy[i]));
    }
    parts.join(", ")
}
