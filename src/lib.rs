//! drivelanes: Monte Carlo and fatigue batch runner for wind-turbine drivetrain load studies.
//!
//! A study file expands into cases; each case is a lane of a fixed-step RK4 kernel over a
//! LaneProgram assembled from the drivetrain model; lanes reduce their loads chunk by chunk into
//! statistics, load-duration distributions and series, written as Parquet. See DESIGN.md for the
//! architecture: each module below is one stage of the data flow.

pub mod commands;
pub mod error;
pub mod excitation;
pub mod fatigue;
pub mod model;
pub mod output;
pub mod pipeline;
pub mod program;
pub mod reduce;
pub mod report;
pub mod scenario;
pub mod solve;

pub use error::{Error, Result};
