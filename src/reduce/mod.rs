//! Partials -> per-case results, merged in f64: channel statistics (Chan's parallel merge of
//! count, mean and M2), LDD bins (steps and revolutions summed), decimated series (appended).

pub mod post;
pub mod rainflow;
pub mod spectrum;

use crate::solve::ChunkPartial;
use rainflow::{DamageSum, Rainflow};

/// Running statistics of one channel.
#[derive(Debug, Clone, Copy)]
pub struct ChannelStats {
    pub count: u64,
    pub mean: f64,
    pub m2: f64,
    pub min: f64,
    pub max: f64,
}

impl Default for ChannelStats {
    fn default() -> Self {
        ChannelStats {
            count: 0,
            mean: 0.0,
            m2: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
}

impl ChannelStats {
    /// Chan, Golub and LeVeque's pairwise combination of two sample sets.
    pub fn merge(&mut self, count: u64, mean: f64, m2: f64, min: f64, max: f64) {
        if count == 0 {
            return;
        }
        let n = self.count + count;
        let d = mean - self.mean;
        self.mean += d * count as f64 / n as f64;
        self.m2 += m2 + d * d * self.count as f64 * count as f64 / n as f64;
        self.count = n;
        self.min = self.min.min(min);
        self.max = self.max.max(max);
    }

    /// Population standard deviation of the samples.
    pub fn std(&self) -> f64 {
        if self.count == 0 {
            f64::NAN
        } else {
            (self.m2 / self.count as f64).max(0.0).sqrt()
        }
    }
}

/// Everything one lane produced, merged over its chunks.
#[derive(Debug, Clone, Default)]
pub struct LaneResult {
    pub stats: Vec<ChannelStats>,
    pub ldd_steps: Vec<u64>,
    pub ldd_revolutions: Vec<f64>,
    pub series_first_block: Option<u64>,
    pub series: Vec<f64>,
    pub diverged_at_step: Option<u64>,
    pub steps_done: u64,
    /// Streaming rainflow counters of the plan's rainflow channels: the block means are counted
    /// as they arrive and dropped, and each cycle is reduced into its channel's damage sum as it
    /// closes, so no lane holds its series or its cycles.
    pub rainflow: Vec<Rainflow<DamageSum>>,
    /// A rainflow block was not finite (the lane diverged); its counts are then meaningless.
    pub rainflow_broken: bool,
    /// Per mesh: steps in counter-flank contact, contacts begun, first step of one.
    pub contact_steps: Vec<u64>,
    pub contact_events: Vec<u64>,
    pub contact_first_step: Vec<Option<u64>>,
    /// Per guard of the program: the first step the lane left its bounds.
    pub guard_first_step: Vec<Option<u64>>,
}

impl LaneResult {
    /// The guard the lane left first and the step it did (the lowest guard index on a tie).
    pub fn nonphysical_at_step(&self) -> Option<(usize, u64)> {
        self.guard_first_step
            .iter()
            .enumerate()
            .filter_map(|(g, s)| s.map(|s| (g, s)))
            .min_by_key(|&(g, s)| (s, g))
    }

    /// A result that counts one rainflow channel per Wöhler exponent of `exponents`.
    pub fn with_rainflow(exponents: impl IntoIterator<Item = f64>) -> Self {
        LaneResult {
            rainflow: exponents
                .into_iter()
                .map(|m| Rainflow::with_sink(DamageSum::new(m)))
                .collect(),
            ..Default::default()
        }
    }

    pub fn absorb(&mut self, p: &ChunkPartial) {
        let n_rf = self.rainflow.len();
        if n_rf > 0 && !self.rainflow_broken && !p.rainflow.is_empty() {
            let mut column = Vec::with_capacity(p.rainflow.len() / n_rf);
            for (j, counter) in self.rainflow.iter_mut().enumerate() {
                column.clear();
                column.extend(p.rainflow.iter().skip(j).step_by(n_rf));
                if counter.try_push(&column).is_err() {
                    self.rainflow_broken = true;
                }
            }
        }
        if self.stats.is_empty() {
            self.stats = vec![ChannelStats::default(); p.mean.len()];
            self.ldd_steps = vec![0; p.ldd_steps.len()];
            self.ldd_revolutions = vec![0.0; p.ldd_revolutions.len()];
        }
        for c in 0..p.mean.len() {
            self.stats[c].merge(p.count, p.mean[c], p.m2[c], p.min[c], p.max[c]);
        }
        if self.contact_steps.len() < p.contact_steps.len() {
            self.contact_steps.resize(p.contact_steps.len(), 0);
            self.contact_events.resize(p.contact_steps.len(), 0);
            self.contact_first_step.resize(p.contact_steps.len(), None);
        }
        for m in 0..p.contact_steps.len() {
            self.contact_steps[m] += p.contact_steps[m];
            self.contact_events[m] += p.contact_events[m];
            if self.contact_first_step[m].is_none() {
                self.contact_first_step[m] = p.contact_first_step[m];
            }
        }
        if self.guard_first_step.len() < p.guard_first_step.len() {
            self.guard_first_step.resize(p.guard_first_step.len(), None);
        }
        for (a, b) in self.guard_first_step.iter_mut().zip(&p.guard_first_step) {
            if a.is_none() {
                *a = *b;
            }
        }
        for (a, b) in self.ldd_steps.iter_mut().zip(&p.ldd_steps) {
            *a += b;
        }
        for (a, b) in self.ldd_revolutions.iter_mut().zip(&p.ldd_revolutions) {
            *a += b;
        }
        if !p.series.is_empty() && self.series_first_block.is_none() {
            self.series_first_block = Some(p.series_first_block);
        }
        self.series.extend_from_slice(&p.series);
        if self.diverged_at_step.is_none() {
            self.diverged_at_step = p.diverged_at_step;
        }
        self.steps_done = p.first_step + p.steps as u64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chan_merge_equals_one_pass() {
        let xs: Vec<f64> = (0..1000)
            .map(|i| ((i * 37 % 101) as f64).sin() * 1e5 + 2.7e5)
            .collect();
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        let mut s = ChannelStats::default();
        for chunk in xs.chunks(73) {
            let m = chunk.iter().sum::<f64>() / chunk.len() as f64;
            let m2 = chunk.iter().map(|x| (x - m).powi(2)).sum::<f64>();
            let (lo, hi) = chunk
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            s.merge(chunk.len() as u64, m, m2, lo, hi);
        }
        // Relative 1e-12: two summation orders of 1000 values of magnitude 3e5.
        assert!((s.mean - mean).abs() < 1e-12 * mean);
        assert!((s.std() - var.sqrt()).abs() < 1e-9 * var.sqrt());
        assert_eq!(s.count, 1000);
    }
}
