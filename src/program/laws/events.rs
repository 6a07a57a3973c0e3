//! A lane's event factors at one step, from its event windows in whole steps
//! (program::LaneInput): generator connection (0 to 1), grid voltage (per unit) and brake
//! engagement (0 to 1). Integer comparisons only, so that every target switches at the same step.

use super::super::elements::{CONNECT_ON_SPEED, NEVER};
use super::super::lane::Stepped;
use super::super::real::Real;

/// A lane's event windows as the target holds them.
#[derive(Clone, Copy)]
pub struct EventWindows<L: Stepped> {
    pub dip_start: L::Step,
    pub dip_end: L::Step,
    pub disconnect: L::Step,
    pub estop: L::Step,
    pub connect: L::Step,
    pub connect_ramp: L::Step,
    pub brake_ramp: L::Step,
    pub dip_voltage: L,
    /// Generator speed at which a start-up waiting with `connect` = CONNECT_ON_SPEED connects.
    pub connect_speed: L,
}

/// The factors in force during one step.
#[derive(Clone, Copy)]
pub struct EventFactors<L> {
    pub connection: L,
    pub voltage: L,
    pub brake: L,
}

/// Whether an emergency stop has begun by `step`.
#[inline(always)]
pub fn stopped<L: Stepped>(e: &EventWindows<L>, step: L::Step) -> L::Mask {
    L::step_ne(e.estop, L::step_lit(NEVER)) & L::step_ge(step, e.estop)
}

/// The connect step after step `step`: a start-up waiting for its speed connects at the first
/// step that begins with the generator at or above it (paper 002: "connected when the generator
/// rotational speed reaches a certain value"); any other window keeps its step.
#[inline(always)]
pub fn connect_step_at_speed<L: Stepped>(
    e: &EventWindows<L>,
    step: L::Step,
    generator_speed: L,
) -> L::Step {
    let waiting = !L::step_ne(e.connect, L::step_lit(CONNECT_ON_SPEED));
    L::step_select(
        waiting & generator_speed.ge(e.connect_speed),
        step,
        e.connect,
    )
}

#[inline(always)]
pub fn event_factors<L: Stepped>(e: &EventWindows<L>, step: L::Step) -> EventFactors<L> {
    let never = L::step_lit(NEVER);
    let at = |s: L::Step| L::step_ne(s, never) & L::step_ge(step, s);
    let before_connect = L::step_lt(step, e.connect);
    let ramp = L::step_value(L::step_since(!before_connect, step, e.connect))
        / L::step_value(e.connect_ramp);
    let connection = L::select(
        at(e.disconnect) | before_connect,
        L::zero(),
        L::select(L::step_lt(step, e.connect + e.connect_ramp), ramp, L::one()),
    );
    let voltage = L::select(at(e.dip_start) & !at(e.dip_end), e.dip_voltage, L::one());
    let stop = at(e.estop);
    let braking = (L::step_value(L::step_since(stop, step, e.estop))
        / L::step_value(L::step_max(e.brake_ramp, L::step_lit(1))))
    .min(L::one());
    EventFactors {
        connection,
        voltage,
        brake: L::select(stop, braking, L::zero()),
    }
}

/// The first step after `step` at which `event_factors` may differ from its value at `step`, for
/// windows in whole steps: the next step where one of its comparisons turns, or the next step
/// within a connection or brake ramp. Between the two the factors are the same values, so a
/// kernel may keep them. A start-up that connects on speed moves its connect step as it runs, so
/// its factors are evaluated at every step instead (this assumes a fixed `connect`).
pub fn event_factors_fixed_until<R: Real>(e: &EventWindows<R>, step: u64) -> u64 {
    let ramp = |start: u64, len: u64| start != NEVER as u64 && step >= start && step < start + len;
    // The brake's ramp lasts at least one step (`event_factors` divides by it, at least 1).
    let brake_ramp = e.brake_ramp.max(1);
    if ramp(e.connect, e.connect_ramp) || ramp(e.estop, brake_ramp) {
        return step + 1;
    }
    [
        e.dip_start,
        e.dip_end,
        e.disconnect,
        e.estop,
        e.estop + brake_ramp,
        e.connect,
        e.connect + e.connect_ramp,
    ]
    .into_iter()
    .filter(|&s| s > step)
    .min()
    .unwrap_or(u64::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::elements::NEVER;

    fn windows(w: [u32; 7]) -> EventWindows<f64> {
        let [dip_start, dip_end, disconnect, estop, connect, connect_ramp, brake_ramp] = w;
        let s = |x: u32| x as u64;
        EventWindows {
            dip_start: s(dip_start),
            dip_end: s(dip_end),
            disconnect: s(disconnect),
            estop: s(estop),
            connect: s(connect),
            connect_ramp: s(connect_ramp),
            brake_ramp: s(brake_ramp),
            dip_voltage: 0.3,
            connect_speed: 0.0,
        }
    }

    #[test]
    fn event_factors_are_the_same_bits_until_the_step_they_may_change() {
        let mut cases = vec![[NEVER, NEVER, NEVER, NEVER, 0, 0, 0]];
        // Every combination of windows inside and around 0..40, ramps of 0, 1 and 7 steps.
        let at = [0, 3, 11, 25, NEVER];
        for &dip_start in &at[..4] {
            for &disconnect in &at {
                for &estop in &at {
                    for &connect in &at {
                        for ramp in [0, 1, 7] {
                            let dip_end = dip_start + 5;
                            cases
                                .push([dip_start, dip_end, disconnect, estop, connect, ramp, ramp]);
                        }
                    }
                }
            }
        }
        // Brute force: the factors at every step up to the returned one are those at `step`.
        for w in cases {
            let e = windows(w);
            let bits = |s: u64| {
                let f = event_factors(&e, s);
                [f.connection, f.voltage, f.brake].map(f64::to_bits)
            };
            let mut step = 0;
            while step < 60 {
                let until = event_factors_fixed_until(&e, step);
                assert!(until > step, "{w:?} at {step}");
                for s in step..until.min(80) {
                    assert_eq!(bits(s), bits(step), "{w:?}: step {s} differs from {step}");
                }
                step = until;
            }
        }
    }
}
