//! The seed rounds of a run with `matrix.target_ci_pct`: the study's first seeds, then one
//! more a round, until every headline interval of the verdict is narrower than the target.

use crate::fatigue::lifetime::Lifetime;
use crate::fatigue::verdict::widest_headline_interval;
use crate::output::manifest::TargetCi;
use crate::scenario::Matrix;

pub(super) struct Rounds {
    target: f64,
    max_seeds: u64,
    /// Seeds of the round in progress (or, once stopped, of the last one).
    pub seeds: u64,
    stopped: Option<&'static str>,
    /// The widest headline interval at the last check, percentage points, and its line.
    widest: Option<(f64, String)>,
}

impl Rounds {
    /// The rounds of a study with a target; none without one.
    pub fn of(matrix: &Matrix) -> Option<Self> {
        matrix.target_ci_pct.map(|target| Rounds {
            target,
            max_seeds: matrix.max_seeds_or_default() as u64,
            seeds: matrix.starting_seeds(),
            stopped: None,
            widest: None,
        })
    }

    /// Checks the verdict of the seeds folded in so far; true (and stopped) when every
    /// headline interval is narrower than the target.
    pub fn target_reached(&mut self, life: &Lifetime, baseline: &str) -> bool {
        self.widest = widest_headline_interval(&life.tables().rows, baseline);
        let reached = self.widest.as_ref().is_some_and(|w| w.0 < self.target);
        if reached {
            self.stopped = Some("target reached");
        }
        reached
    }

    /// How the run ended, for the manifest: the last round is checked if the run ran out of
    /// seeds before a check stopped it.
    pub fn finish(&mut self, life: &Lifetime, baseline: &str) -> TargetCi {
        if self.stopped.is_none() && !self.target_reached(life, baseline) {
            self.stopped = Some("maximum seeds reached");
        }
        TargetCi {
            target_pct: self.target,
            max_seeds: self.max_seeds,
            seeds: self.seeds,
            stopped: self.stopped.unwrap_or_default().into(),
            widest_pct: self.widest.as_ref().map(|w| w.0),
            widest: self.widest.as_ref().map(|w| w.1.clone()),
        }
    }
}
