//! Fatigue from the reduced loads: equivalent loads of load-revolution distributions, ISO 6336
//! tooth stresses and life factors, ISO 281 bearing life, Miner's damage per case (`assess`),
//! lifetime weighting over wind bins with the spread over seeds (`lifetime`, its rows in
//! `lifetime_tables`, its event classes in `events` and `classes`, its intervals in `interval`),
//! the verdict (`verdict`), the first-order sensitivity of a result to an uncertain input
//! (`sensitivity`), and a fleet's turbines weighted by their own wind histories
//! (`turbine_life`). Rainflow counting and the DEL of its cycles are `reduce::rainflow`.

pub mod assess;
pub mod classes;
pub mod events;
pub mod interval;
pub mod iso281;
pub mod iso6336;
pub mod ldd;
pub mod lifetime;
pub mod lifetime_tables;
pub mod mode;
pub mod safety;
pub mod seed_store;
pub mod sensitivity;
pub mod turbine_life;
pub mod verdict;
pub mod weighting;
