//! Output: Parquet tables written to a temporary name and renamed when complete, and the
//! run's manifest.

pub mod batch;
pub mod clock;
pub mod journal;
pub mod layout;
pub mod lock;
pub mod manifest;
pub mod openfast;
pub mod read;
pub mod run_damage;
pub mod tables;
pub mod units;
pub mod writer;

pub use clock::utc_now;
pub use writer::{Column, Labels, TableWriter};
