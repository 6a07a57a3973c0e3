//! Excitation, computed on the host in f64: aerodynamics, the controller's settings and operating
//! points, generator torque ripple and wind series.

pub mod aero;
pub mod controller;
pub mod decoupled;
pub mod files;
pub mod inspect;
pub mod ripple;
pub mod turbulence;
pub mod wind;
