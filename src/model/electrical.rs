//! The generator model and the brake as the kernels read them, and the DFIG's steady state for
//! a lane's initial electrical state.

use crate::program::laws::dfig_rotor_current_reference;
use crate::program::*;
use crate::scenario::Study;
use std::f64::consts::PI;

/// The generator model and the brake as the kernels read them. The DFIG's impedances are scaled
/// from the rating they were given for to the turbine's rated power at equal per-unit values:
/// Z_base = V^2 / S, so at the same voltage every resistance and inductance goes as 1 / S.
pub(super) fn electrical(study: &Study, ctl: &Controller) -> Electrical {
    use crate::scenario::GeneratorModel;
    let g = &study.drivetrain.generator;
    let brake = &study.drivetrain.brake;
    let mut e = Electrical {
        model: GeneratorKind::Pmsg,
        n_states: 0,
        brake_torque_nm: brake.torque_nm,
        brake_full_speed_radps: brake.full_speed_radps,
        brake_off_speed_radps: brake.off_speed_radps,
        ..bytemuck::Zeroable::zeroed()
    };
    let rpm = PI / 30.0;
    match g.model {
        GeneratorModel::Pmsg => {}
        GeneratorModel::Induction => {
            let i = g
                .induction
                .as_ref()
                .expect("validated: model = induction has its section");
            e.model = GeneratorKind::Induction;
            e.induction_slope_nms = i.slip_slope_nms_per_rad;
            e.induction_sync_radps = i.sync_speed_rpm * rpm;
            e.induction_pull_out_nm = i.pull_out_torque_nm;
            e.induction_connect_radps = i.connect_speed_rpm * rpm;
        }
        GeneratorModel::Dfig => {
            let d = &g.dfig;
            let k = d.parameter_power_w / ctl.rated_power_w;
            e.model = GeneratorKind::Dfig;
            e.n_states = DFIG_STATES as u32;
            e.dfig_stator_resistance_ohm = d.stator_resistance_ohm * k;
            e.dfig_stator_inductance_h = (d.stator_leakage_h + d.magnetizing_h) * k;
            e.dfig_magnetizing_h = d.magnetizing_h * k;
            e.dfig_grid_radps = 2.0 * PI * d.grid_frequency_hz;
            e.dfig_voltage_peak_v = (2.0f64 / 3.0).sqrt() * d.line_voltage_v;
            e.dfig_current_bandwidth_radps = d.current_bandwidth_radps;
        }
    }
    e
}

/// Steady stator fluxes and rotor currents of a DFIG delivering `torque_nm` (generator
/// convention) at nominal voltage with no stator reactive power: the rotor-current references the
/// kernels use (stator-flux orientation, R_s neglected in the references), and the fluxes that
/// hold them in equilibrium with R_s: [psi_d, psi_q, i_rd, i_rq].
pub fn dfig_steady_state(e: &Electrical, pole_pairs: f64, torque_nm: f64) -> [f64; DFIG_STATES] {
    let (rs, ls, lm, w, v) = (
        e.dfig_stator_resistance_ohm,
        e.dfig_stator_inductance_h,
        e.dfig_magnetizing_h,
        e.dfig_grid_radps,
        e.dfig_voltage_peak_v,
    );
    let (ird, irq) = dfig_rotor_current_reference(e, pole_pairs, torque_nm);
    // 0 = v - a (psi_d - lm i_rd) + w psi_q ; 0 = -a (psi_q - lm i_rq) - w psi_d, a = rs / ls.
    let a = rs / ls;
    let (b1, b2) = (-v - a * lm * ird, -a * lm * irq);
    // [-a, w; -w, -a] [psi_d; psi_q] = [b1; b2]
    let det = a * a + w * w;
    let psi_d = (-a * b1 - w * b2) / det;
    let psi_q = (w * b1 - a * b2) / det;
    [psi_d, psi_q, ird, irq]
}
