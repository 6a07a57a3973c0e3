//! Rainflow cycle counting (ASTM E1049-85 §5.4.4, the three-point method), streamed as a lane's
//! reduction, and the damage-equivalent load and the cycle table of the cycles.
//!
//! The counter streams because a case's load channel reaches the reducer chunk by chunk, and the
//! cycles do not depend on where the chunks were cut. Each cycle goes to a [`CycleSink`] as it
//! closes: a lane's counter reduces it at once into a [`DamageSum`], so the lane holds only its
//! open stack of reversals and a one-hour record costs no more memory than a ten-minute one; the
//! `rate` command, which writes the cycle table, keeps the cycles in a `Vec`.
//!
//! Conventions, as in the ASTM text and the `rainflow` 3.2 Python package: the first and the
//! last sample are reversals; a plateau (equal consecutive samples) is one point; a range is
//! counted as soon as the following range is at least as large (ties count, `X >= Y`).
//!
//! The residue, the reversals that no full cycle took, is where the published tools disagree
//! most (up to +17 % DEL on a start-up transient), so the caller names its treatment with
//! [`Residue`] instead of inheriting one.

use std::cmp::Ordering;

/// One counted cycle: range (peak to valley), mean, count (1.0 full, 0.5 half).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    pub range: f64,
    pub mean: f64,
    pub count: f64,
}

impl Cycle {
    /// Always the same arithmetic from the same two reversals, so that counts reached by
    /// different routes compare with `==`.
    fn between(a: f64, b: f64, count: f64) -> Self {
        Cycle {
            range: (a - b).abs(),
            mean: (a + b) * 0.5,
            count,
        }
    }
}

/// How the ranges left open at the end of the record are counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Residue {
    /// Each residue range is half a cycle: ASTM E1049-85, what IEC 61400-1 recommends, and
    /// MLife's default `UCMult = 0.5`.
    Half,
    /// Each residue range is a full cycle: a conservative bound. On an exactly periodic record
    /// it doubles the count, because the three-point method meets every equal peak as a tie at
    /// the start point and so leaves every half-period in the residue.
    Full,
    /// The residue is appended to itself and counted again, which closes every cycle, as for a
    /// periodic signal (the fatpack / pCrunch convention); the range that joins the record's
    /// end to its start becomes part of a cycle.
    Repeat,
}

/// Where a counter's cycles go as they close.
pub trait CycleSink {
    fn add(&mut self, cycle: Cycle);
}

/// Every cycle kept, in the order counted: the cycle table's source.
impl CycleSink for Vec<Cycle> {
    fn add(&mut self, cycle: Cycle) {
        self.push(cycle);
    }
}

/// One Wöhler exponent's Miner sum over the cycles, reduced as they close: the count and
/// sum n_i (S_i / s)^m, with s the least power of two at or above every range so far. Relative to
/// a scale so that S^m neither overflows (MN m loads, m = 10..12) nor underflows; a power of two,
/// so that S_i / s is exact and a rescale, by (s_old / s_new)^m when a larger range closes, is
/// exact for a whole m and happens at most once per binade the ranges grow through. It gives
/// [`damage_equivalent_load`]'s value of the kept cycles to rounding, whatever the record's
/// length: the same terms in the same order, each rounded differently (the tests bound the
/// difference at 1e-12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DamageSum {
    exponent: f64,
    scale: f64,
    relative_damage: f64,
    count: f64,
}

impl DamageSum {
    /// # Panics
    /// If `exponent` is not finite and positive, as [`damage_equivalent_load`].
    pub fn new(exponent: f64) -> Self {
        assert!(
            exponent.is_finite() && exponent > 0.0,
            "Wöhler exponent must be finite and positive, got {exponent}"
        );
        DamageSum {
            exponent,
            scale: 0.0,
            relative_damage: 0.0,
            count: 0.0,
        }
    }

    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// The cycles counted (half cycles as 0.5).
    pub fn cycles(&self) -> f64 {
        self.count
    }

    /// The damage-equivalent load at `n_eq` equivalent cycles, (sum n_i S_i^m / n_eq)^(1/m);
    /// no cycles, or only ranges of zero, give 0.
    ///
    /// # Panics
    /// If `n_eq` is not finite and positive.
    pub fn equivalent_load(&self, n_eq: f64) -> f64 {
        assert!(
            n_eq.is_finite() && n_eq > 0.0,
            "equivalent cycle count must be finite and positive, got {n_eq}"
        );
        if self.scale == 0.0 {
            return 0.0;
        }
        self.scale * (self.relative_damage / n_eq).powf(1.0 / self.exponent)
    }
}

/// The least power of two at or above a positive `x`; an infinite `x` (a range between finite
/// loads beyond f64's range) is its own.
fn binade_above(x: f64) -> f64 {
    if x.is_infinite() {
        return x;
    }
    let mut s = 2f64.powi(x.log2().ceil() as i32);
    // log2 rounds: step to the right power where it did.
    while s < x {
        s *= 2.0;
    }
    while s * 0.5 >= x {
        s *= 0.5;
    }
    s
}

impl CycleSink for DamageSum {
    fn add(&mut self, cycle: Cycle) {
        self.count += cycle.count;
        if cycle.range > self.scale {
            let scale = binade_above(cycle.range);
            if self.scale > 0.0 {
                self.relative_damage *= (self.scale / scale).powf(self.exponent);
            }
            self.scale = scale;
        }
        if self.scale > 0.0 {
            self.relative_damage += cycle.count * (cycle.range / self.scale).powf(self.exponent);
        }
    }
}

/// A sample that is not a finite number, refused by [`Rainflow::try_push`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("sample {index} of the chunk is {value}: rainflow counts finite loads only")]
pub struct NonFiniteSample {
    /// Position in the refused chunk.
    pub index: usize,
    pub value: f64,
}

/// Streaming rainflow counter: push samples chunk by chunk (only the open stack of reversals is
/// kept, never the whole series; each closed cycle goes to the sink `S`); `finish(residue)`
/// returns the sink with every cycle in it. Counting is the ASTM E1049-85 three-point method with the residue
/// treated per [`Residue`] (Half: residue ranges counted as half cycles, ASTM's rule; Full: as
/// full cycles; Repeat: the residue is appended to itself and counted again, which closes
/// every cycle, as for a periodic signal).
///
/// Non-finite samples are refused, never skipped: skipping a NaN would join the samples on
/// either side of a gap into a range that was never measured, and a NaN in a load channel
/// usually means a diverged simulation, which a DEL should not hide. [`Rainflow::try_push`]
/// returns the error and leaves the counter as it was; [`Rainflow::push`] panics.
#[derive(Debug, Clone, Default)]
pub struct Rainflow<S = Vec<Cycle>> {
    /// Start points the three-point method has passed (ASTM: "discard the first point"),
    /// oldest first. Their half cycles are counted at `finish`, from the residue, because
    /// `Repeat` needs these points again. With `open` this is the residue: its ranges widen
    /// then narrow, so it stays a few dozen points on a bounded signal.
    passed_start: Vec<f64>,
    /// The three-point stack. Its first point is the current start point and its last point is
    /// the extreme of the run still in progress, not yet known to be a reversal.
    open: Vec<f64>,
    closed: S,
}

impl Rainflow<Vec<Cycle>> {
    /// A counter that keeps every cycle.
    pub fn new() -> Self {
        Self::default()
    }
}

impl<S: CycleSink> Rainflow<S> {
    /// A counter that hands its cycles to `sink`.
    pub fn with_sink(sink: S) -> Self {
        Rainflow {
            passed_start: Vec::new(),
            open: Vec::new(),
            closed: sink,
        }
    }

    /// Reversals the counter holds between pushes: what a lane's rainflow costs in memory.
    pub fn held_reversals(&self) -> usize {
        self.open.len() + self.passed_start.len()
    }

    /// Reads the next chunk of the series.
    ///
    /// # Panics
    /// On a NaN or infinite sample (see the type's documentation for why); nothing of that
    /// chunk is counted. Use [`Rainflow::try_push`] to recover instead.
    pub fn push(&mut self, samples: &[f64]) {
        if let Err(refused) = self.try_push(samples) {
            panic!("{refused}");
        }
    }

    /// Reads the next chunk of the series, or refuses the whole chunk, leaving the counter
    /// untouched, if any sample is NaN or infinite: the caller can then drop or repair the
    /// chunk and go on with a count that is not half-way through it.
    pub fn try_push(&mut self, samples: &[f64]) -> Result<(), NonFiniteSample> {
        if let Some((index, &value)) = samples.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(NonFiniteSample { index, value });
        }
        for &sample in samples {
            self.read(sample);
        }
        Ok(())
    }

    /// The sink with all cycles of the series: the closed ones first, in the order they closed,
    /// then those from the residue. The order is not part of the contract.
    pub fn finish(self, residue: Residue) -> S {
        match residue {
            Residue::Half => self.with_residue_counted(0.5),
            Residue::Full => self.with_residue_counted(1.0),
            Residue::Repeat => self.with_residue_repeated(),
        }
    }

    fn read(&mut self, sample: f64) {
        let Some(&latest) = self.open.last() else {
            self.open.push(sample);
            return;
        };
        if sample == latest {
            return;
        }
        if self.run_continues(sample) {
            // The latest point was only the run's extreme so far. Counting with it early is
            // safe: moving it further out only makes the latest range larger, so it closes
            // the same ranges the final reversal would, and then more.
            *self.open.last_mut().expect("open stack is not empty") = sample;
        } else {
            self.open.push(sample);
        }
        self.count_closed_ranges();
    }

    fn run_continues(&self, sample: f64) -> bool {
        match self.open[..] {
            [.., before, latest] => (sample > latest) == (latest > before),
            _ => false,
        }
    }

    /// ASTM's loop: X is the latest range, Y the one before it; Y is counted once X >= Y.
    fn count_closed_ranges(&mut self) {
        while let [.., a, b, c] = self.open[..] {
            let latest = (c - b).abs();
            let previous = (a - b).abs();
            if latest < previous {
                return;
            }
            if self.open.len() == 3 {
                // Y holds the start point: a half cycle, and the start moves on.
                let start = self.open.remove(0);
                self.passed_start.push(start);
            } else {
                self.closed.add(Cycle::between(a, b, 1.0));
                let n = self.open.len();
                self.open.drain(n - 3..n - 1);
            }
        }
    }

    /// The reversals no full cycle took, in series order.
    fn residue(&self) -> Vec<f64> {
        self.passed_start
            .iter()
            .chain(&self.open)
            .copied()
            .collect()
    }

    fn with_residue_counted(self, count: f64) -> S {
        let residue = self.residue();
        let mut cycles = self.closed;
        ranges_of(&residue, count).for_each(|c| cycles.add(c));
        cycles
    }

    fn with_residue_repeated(mut self) -> S {
        let residue = self.residue();
        let passed_before = self.passed_start.len();
        // Reading on from the record's state: the record's full cycles are already out, so
        // what closes now is what the residue appended to itself closes (the tests check this
        // against an explicit count of the residue as a loop).
        for &point in &residue {
            self.read(point);
        }
        // What stays open after the second reading is the residue once more (the stack ends as
        // it began), already accounted for by the loops, so it is not counted.
        let Some(&start) = self.open.first() else {
            return self.closed;
        };
        // Start points passed during the second reading are loops that open there and close at
        // their return one period later: they arrive as two equal halves.
        let mut passed_again = self.passed_start.split_off(passed_before);
        passed_again.push(start);
        let mut cycles = self.closed;
        joined_halves(ranges_of(&passed_again, 0.5))
            .into_iter()
            .for_each(|c| cycles.add(c));
        cycles
    }
}

/// Cycles between consecutive reversals.
fn ranges_of(reversals: &[f64], count: f64) -> impl Iterator<Item = Cycle> + '_ {
    reversals
        .windows(2)
        .map(move |pair| Cycle::between(pair[0], pair[1], count))
}

/// Two halves of the same range and mean make one full cycle. A half without a partner is kept
/// as a half, so the total count stays what was counted.
fn joined_halves(halves: impl Iterator<Item = Cycle>) -> Vec<Cycle> {
    let mut halves: Vec<Cycle> = halves.collect();
    halves.sort_by(by_range_then_mean);
    let mut joined = Vec::with_capacity(halves.len() / 2 + 1);
    let mut rest = halves.as_slice();
    while let [first, tail @ ..] = rest {
        match tail {
            [second, after @ ..] if by_range_then_mean(first, second) == Ordering::Equal => {
                joined.push(Cycle {
                    count: 1.0,
                    ..*first
                });
                rest = after;
            }
            _ => {
                joined.push(*first);
                rest = tail;
            }
        }
    }
    joined
}

/// Cycles ordered by range, then mean: the order half cycles are paired in, and tests sort by.
pub fn by_range_then_mean(a: &Cycle, b: &Cycle) -> Ordering {
    a.range.total_cmp(&b.range).then(a.mean.total_cmp(&b.mean))
}

/// Convenience: whole series at once.
///
/// # Panics
/// On a NaN or infinite sample, as [`Rainflow::push`].
pub fn rainflow(series: &[f64], residue: Residue) -> Vec<Cycle> {
    let mut counter = Rainflow::new();
    counter.push(series);
    counter.finish(residue)
}

/// Damage-equivalent load of cycles for Wöhler exponent m at n_eq equivalent cycles:
/// (sum n_i S_i^m / n_eq)^(1/m) with S the range. For the "1-Hz DEL" of MLife and pCrunch,
/// n_eq is the record length in seconds times 1 Hz. No cycles give 0.
///
/// # Panics
/// If `m` or `n_eq` is not finite and positive: both come from the study's configuration,
/// and any other value has no meaning for a Wöhler curve.
pub fn damage_equivalent_load(cycles: &[Cycle], m: f64, n_eq: f64) -> f64 {
    assert!(
        m.is_finite() && m > 0.0,
        "Wöhler exponent must be finite and positive, got {m}"
    );
    assert!(
        n_eq.is_finite() && n_eq > 0.0,
        "equivalent cycle count must be finite and positive, got {n_eq}"
    );
    let largest = cycles.iter().map(|c| c.range).fold(0.0, f64::max);
    if largest == 0.0 {
        return 0.0;
    }
    // Ranges relative to the largest, so that S^m neither overflows (MN m loads, m = 10..12)
    // nor underflows (small stresses) before the root brings it back.
    let damage: f64 = cycles
        .iter()
        .map(|c| c.count * (c.range / largest).powf(m))
        .sum();
    largest * (damage / n_eq).powf(1.0 / m)
}

/// Binned cycle table: (range, mean, count) aggregated for output, sorted by range descending.
///
/// A bin is one exact (range, mean) pair, its count the sum of the counts that fell in it, so
/// the table adds no binning error to a DEL computed from it; equal ranges are ordered by mean
/// ascending, so the table is the same whatever order the cycles came in.
pub fn cycle_table(cycles: &[Cycle]) -> Vec<(f64, f64, f64)> {
    let mut sorted = cycles.to_vec();
    sorted.sort_by(|a, b| b.range.total_cmp(&a.range).then(a.mean.total_cmp(&b.mean)));
    let mut table: Vec<(f64, f64, f64)> = Vec::new();
    for cycle in sorted {
        match table.last_mut() {
            Some((range, mean, count)) if *range == cycle.range && *mean == cycle.mean => {
                *count += cycle.count;
            }
            _ => table.push((cycle.range, cycle.mean, cycle.count)),
        }
    }
    table
}

#[cfg(test)]
#[path = "rainflow_tests.rs"]
mod tests;
