//! A lane's event factors at one step, from its event windows in whole steps
//! (program::LaneInput): generator connection (0 to 1), grid voltage (per unit) and brake
//! engagement (0 to 1). Integer comparisons only, so that every target switches at the same step.

use super::super::lane::Stepped;
use super::super::{CONNECT_ON_SPEED, NEVER};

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
