//! Fatigue from the reduced loads: rainflow counting and damage-equivalent loads (DEL), equivalent
//! loads of load-revolution distributions, ISO 6336 tooth stresses and life factors, ISO 281
//! bearing life, Miner's damage per case (`assess`), lifetime weighting over wind bins with the
//! spread over seeds (`lifetime`), a fleet's turbines weighted by their own wind histories
//! (`fleet`), and `rate` for data from elsewhere.

pub mod assess;
pub mod events;
pub mod fleet;
pub mod iso281;
pub mod iso6336;
pub mod ldd;
pub mod lifetime;
pub mod rainflow;
pub mod safety;
pub mod seed_store;
pub mod verdict;
pub mod weighting;
