//! Lifetime damage per design, variant and component: each case's damage scaled from its record
//! to its share of the design life, summed over the wind bins, with the spread over seeds.
//!
//! Seed s is one realisation of the whole wind climate: its lifetime damage is
//! D_s = sum over wind bins b of w_b (T_life A / T_record) D(b, s), with w_b the bin's
//! probability (or equal weights when the study lists wind speeds without bins; with
//! turbulence intensities, times the intensity bin's probability given the wind speed, so that
//! a bin b is a pair of wind speed and intensity), T_life the
//! design life and A the availability. The estimate is the mean of D_s over the seeds and its
//! 95 % confidence interval is Student's t interval of that mean, mean +- t(0.975, n - 1) s / sqrt(n),
//! which needs two seeds at least (one seed reports none, not a zero-width interval).
//!
//! Shaft DELs are combined as MLife does, damage-consistently, not as a mean of DELs:
//! DEL_life,s = (sum_b w_b sum n S^m / sum_b w_b N_eq,b)^(1/m); the factor T_life A / T_record is
//! common to numerator and denominator and cancels.

use super::assess::DamageRow;
use super::classes::class_rows;
use super::events::{cell_shares, RawCell};
pub use super::interval::t975;
use super::interval::{paired_change, positive_mean_interval, MIN_SEEDS_FOR_INTERVAL};
pub use super::lifetime_tables::{
    ClassRow, ClassSeedRow, LifetimeRow, LifetimeSettings, LifetimeTables, PRECISION_MARGIN,
    PRODUCTION, VALIDATED_SHARE_FOR_DAMAGE,
};
use super::mode::FailureMode;
use super::seed_store::{Key, SeedStore, SeedValues};
pub use super::seed_store::{SeedBlock, SeedRow};
use super::weighting::describe_bins;
pub use super::weighting::{CaseWeight, ClassWeighting, WeightedBins, Weighting};
use std::collections::BTreeMap;

/// What lifetime weighting takes of a component's damage row: its equivalent load, its cycles
/// (N_eq for shaft DELs), its damage and the part of it beyond the S-N curve's end.
type Cell = [f64; 4];

/// One seed's climate sums while its bins come in, bin by bin in ascending wind speed, per
/// component: Miner damage sum_b w_b T D, the numerator and denominator of its equivalent load,
/// and the damage beyond the S-N curve's end.
#[derive(Default)]
struct Seed {
    /// Bins folded in so far; the next one expected.
    next_bin: usize,
    /// A case of the seed failed, diverged or gave other rows: the seed is incomplete.
    broken: bool,
    /// Per component, once the seed has a bin.
    sums: Vec<[f64; 4]>,
    /// Per class and component where the study has events: the same sums of that class alone.
    class_sums: Vec<[f64; 4]>,
    /// Cells that came before an earlier bin of their seed, until it comes.
    waiting: BTreeMap<usize, Option<Box<[Cell]>>>,
}

struct Group {
    /// The smallest case id of the group: groups are reported in that order.
    first_case: String,
    /// (wind speed, turbulence intensity, weight) per bin, ascending: the wind bins'
    /// probabilities (or equal weights) times the intensity bins' given the wind speed.
    bins: Vec<(f64, Option<f64>, f64)>,
    /// The event classes' cells, after the production bins in a seed's fold order.
    events: Vec<EventSlot>,
    /// The study's classes, production first; none without events.
    class_names: Vec<String>,
    keys: Option<Vec<Key>>,
    /// The seeds whose bins are still coming in (in case order, those of the batch in flight).
    seeds: BTreeMap<u64, Seed>,
    /// Every complete seed's values, from when the first damage rows say how many components
    /// there are.
    store: Option<SeedStore>,
    expected: usize,
    added: usize,
    /// The group's rows and seed values once its last case is in (its sums are then dropped).
    folded: Option<(Vec<LifetimeRow>, std::sync::Arc<SeedBlock>)>,
}

/// The lifetime tables of a known set of cases, accumulated case by case in any order. Each
/// seed's bins are summed in ascending wind speed whatever order they come in, so that one run,
/// its shards and a resumed run give the same numbers to the last bit, and the seeds' values in
/// ascending seed order. A run in case order (a seed's bins one after another) holds running
/// sums only for the seeds of the batch in flight, and each complete seed's values in a
/// `SeedStore`, on disk beyond a megabyte: its memory does not grow with the seeds.
pub struct Lifetime {
    settings: LifetimeSettings,
    baseline: String,
    /// The cases carry their wind bins' probabilities.
    site_probabilities: bool,
    /// The run's faults that no class counts.
    per_case_only: Vec<String>,
    groups: BTreeMap<GroupKey, Group>,
}

/// One cell of an event class in a group: its case's damage counts `weight` D, and its cycles
/// `load_weight` = weight over production's time factor in the equivalent load's sums.
#[derive(Debug, Clone, PartialEq)]
struct EventSlot {
    class: usize,
    wind_speed_mps: f64,
    turbulence_intensity: Option<f64>,
    weight: f64,
    load_weight: f64,
}

/// (design, variant, scope): scope None is the design's own climate, every bin it has; scope
/// Some(d) holds only the bins that design d and the baseline both have, kept for d and for the
/// baseline where their bins differ, so that d's paired change compares like with like.
type GroupKey = (String, String, Option<String>);

/// A wind bin as the cases give it, before its weight is known.
struct RawBin {
    /// None: production; Some(i): event class i.
    class: Option<usize>,
    wind_speed_mps: f64,
    turbulence_intensity: Option<f64>,
    /// The wind bin's probability; None without bins (equal weights over the speeds present).
    probability: Option<f64>,
    /// P(the intensity bin | the wind speed); 1 without intensities.
    turbulence_probability: f64,
    cases: usize,
}

impl RawBin {
    fn cell(&self) -> (Option<usize>, u64, Option<u64>) {
        (
            self.class,
            self.wind_speed_mps.to_bits(),
            self.turbulence_intensity.map(f64::to_bits),
        )
    }
}

/// The event cells of the given bins with their weights (see `events`), ordered by class,
/// wind speed and intensity.
fn event_slots<'a>(
    raw: impl Iterator<Item = &'a RawBin>,
    settings: &LifetimeSettings,
) -> Vec<EventSlot> {
    let raw: Vec<&RawBin> = raw.collect();
    let factor = settings.time_factor();
    let mut out = vec![];
    for (i, class) in settings.events.iter().enumerate() {
        let mut of: Vec<&&RawBin> = raw.iter().filter(|b| b.class == Some(i)).collect();
        of.sort_by(|a, b| {
            a.wind_speed_mps.total_cmp(&b.wind_speed_mps).then(
                a.turbulence_intensity
                    .unwrap_or(0.0)
                    .total_cmp(&b.turbulence_intensity.unwrap_or(0.0)),
            )
        });
        let cells: Vec<RawCell> = of
            .iter()
            .map(|b| {
                (
                    b.wind_speed_mps,
                    b.turbulence_intensity,
                    b.probability,
                    b.turbulence_probability,
                )
            })
            .collect();
        let n = class.multiplier(settings.design_life_years, settings.record_s);
        for (b, q) in of.iter().zip(cell_shares(class.wind, &cells)) {
            // One case of the cell per seed: the seed's fold gives it the cell's whole share.
            let weight = n * q;
            out.push(EventSlot {
                class: i,
                wind_speed_mps: b.wind_speed_mps,
                turbulence_intensity: b.turbulence_intensity,
                weight,
                load_weight: weight / factor,
            });
        }
    }
    out
}

/// (wind speed, intensity, weight) of the given bins, ascending: each bin's probability (or an
/// equal share of the speeds among them) times its intensity's probability given the speed.
fn weighted_bins<'a>(raw: impl Iterator<Item = &'a RawBin>) -> Vec<(f64, Option<f64>, f64)> {
    let raw: Vec<&RawBin> = raw.collect();
    let speeds: std::collections::BTreeSet<u64> =
        raw.iter().map(|b| b.wind_speed_mps.to_bits()).collect();
    let n = speeds.len() as f64;
    let mut bins: Vec<(f64, Option<f64>, f64)> = raw
        .iter()
        .map(|b| {
            let p = b.probability.unwrap_or(1.0 / n);
            (
                b.wind_speed_mps,
                b.turbulence_intensity,
                p * b.turbulence_probability,
            )
        })
        .collect();
    bins.sort_by(|a, b| {
        a.0.total_cmp(&b.0)
            .then(a.1.unwrap_or(0.0).total_cmp(&b.1.unwrap_or(0.0)))
    });
    bins
}

/// How a design's paired change against the baseline is formed.
enum Pairing {
    /// The same bins on both sides: the design's and the baseline's own seed values.
    Balanced,
    /// Bins differ but some are common: both sides' seed values over those bins only.
    Common {
        design: std::sync::Arc<SeedBlock>,
        baseline: std::sync::Arc<SeedBlock>,
        note: String,
    },
    /// No change can be formed; why.
    Unpaired(String),
}

impl Lifetime {
    /// For exactly these cases, each to be added once, with paired changes against design
    /// `baseline`.
    pub fn expecting<C: std::borrow::Borrow<CaseWeight>>(
        settings: LifetimeSettings,
        baseline: &str,
        cases: impl IntoIterator<Item = C>,
    ) -> Self {
        // (design, variant) -> (smallest case id, bins).
        let mut raw: BTreeMap<(String, String), (String, Vec<RawBin>)> = BTreeMap::new();
        let mut site_probabilities = false;
        let mut per_case_only: Vec<String> = vec![];
        // Production and the event classes; a fault that no class counts stays out of the
        // weighting (damage.parquet rates it per case).
        for c in cases {
            let c = c.borrow();
            let Some(class) = settings.class_of(&c.fault, c.wind_speed_mps) else {
                if !per_case_only.contains(&c.fault) {
                    per_case_only.push(c.fault.clone());
                }
                continue;
            };
            let (first, bins) = raw
                .entry((c.design.clone(), c.variant.clone()))
                .or_insert_with(|| (c.case_id.clone(), vec![]));
            if c.case_id < *first {
                *first = c.case_id.clone();
            }
            site_probabilities |= c.probability.is_some();
            let at = bins.iter_mut().find(|b| {
                (b.class, b.wind_speed_mps, b.turbulence_intensity)
                    == (class, c.wind_speed_mps, c.turbulence_intensity)
            });
            match at {
                Some(b) => b.cases += 1,
                None => bins.push(RawBin {
                    class,
                    wind_speed_mps: c.wind_speed_mps,
                    turbulence_intensity: c.turbulence_intensity,
                    probability: c.probability,
                    turbulence_probability: c.turbulence_probability.unwrap_or(1.0),
                    cases: 1,
                }),
            }
        }
        let class_names = settings.class_names();
        let mut groups: BTreeMap<GroupKey, Group> = BTreeMap::new();
        for ((design, variant), (first, bins)) in &raw {
            let production = |b: &&RawBin| b.class.is_none();
            let own = Group::new(
                first,
                weighted_bins(bins.iter().filter(production)),
                event_slots(bins.iter(), &settings),
                class_names.clone(),
                bins.iter().map(|b| b.cases).sum(),
            );
            groups.insert((design.clone(), variant.clone(), None), own);
            let Some((_, base)) = raw.get(&(baseline.to_string(), variant.clone())) else {
                continue;
            };
            type Cell = (Option<usize>, u64, Option<u64>);
            let cells = |b: &[RawBin]| -> std::collections::BTreeSet<Cell> {
                b.iter().map(RawBin::cell).collect()
            };
            let (mine, theirs) = (cells(bins), cells(base));
            if design == baseline || mine == theirs || mine.is_disjoint(&theirs) {
                continue;
            }
            for (side, of) in [(design.as_str(), bins), (baseline, base)] {
                let common: Vec<&RawBin> = of
                    .iter()
                    .filter(|b| mine.contains(&b.cell()) && theirs.contains(&b.cell()))
                    .collect();
                let g = Group::new(
                    first,
                    weighted_bins(common.iter().copied().filter(production)),
                    event_slots(common.iter().copied(), &settings),
                    class_names.clone(),
                    common.iter().map(|b| b.cases).sum(),
                );
                groups.insert((side.to_string(), variant.clone(), Some(design.clone())), g);
            }
        }
        Lifetime {
            settings,
            baseline: baseline.to_string(),
            site_probabilities,
            per_case_only,
            groups,
        }
    }

    /// Adds one of the expected cases; `damage` is absent for a case that failed or diverged,
    /// which leaves its seed incomplete.
    pub fn add(&mut self, case: &CaseWeight, damage: Option<&[DamageRow]>) {
        let Some(class) = self.settings.class_of(&case.fault, case.wind_speed_mps) else {
            return;
        };
        let factor = self.settings.time_factor();
        let own = (case.design.clone(), case.variant.clone(), None);
        assert!(
            self.groups.contains_key(&own),
            "case {} was not expected",
            case.case_id
        );
        let bin = (case.wind_speed_mps, case.turbulence_intensity);
        // Its own group first (None orders before any scope), then the scoped ones after it.
        let of_case = self
            .groups
            .range_mut(own..)
            .take_while(|(k, _)| k.0 == case.design && k.1 == case.variant);
        for (key, g) in of_case {
            if let Some(at) = g.slot(class, bin) {
                g.add(key, case, at, damage, factor);
            }
        }
    }

    /// The lifetime rows of every design and variant, with the paired changes against the
    /// baseline, and the per-seed rows they come from.
    pub fn tables(&self) -> LifetimeTables {
        let baseline = self.baseline.as_str();
        let folded = |key: &GroupKey, g: &Group| match &g.folded {
            Some(t) => t.clone(),
            None => group_rows(&key.0, &key.1, g),
        };
        let mut own: Vec<(&GroupKey, &Group)> =
            self.groups.iter().filter(|(k, _)| k.2.is_none()).collect();
        own.sort_by(|a, b| a.1.first_case.cmp(&b.1.first_case));
        let mut out = LifetimeTables {
            weighting: Some(Weighting {
                design_life_years: self.settings.design_life_years,
                availability: self.settings.availability,
                record_s: self.settings.record_s,
                site_probabilities: self.site_probabilities,
                groups: own
                    .iter()
                    .map(|(k, g)| WeightedBins {
                        design: k.0.clone(),
                        variant: k.1.clone(),
                        bins: g.bins.clone(),
                    })
                    .collect(),
                production_dlc: self.settings.production_dlc.clone(),
                classes: self
                    .settings
                    .events
                    .iter()
                    .enumerate()
                    .map(|(i, e)| ClassWeighting {
                        name: e.name.clone(),
                        fault: e.fault.clone(),
                        dlc: e.dlc.clone(),
                        count: e.count,
                        over_life: e
                            .occurrences(self.settings.design_life_years)
                            .or(e.hours(self.settings.design_life_years))
                            .unwrap_or(0.0),
                        cases_per_seed: own
                            .first()
                            .map_or(0, |(_, g)| g.events.iter().filter(|s| s.class == i).count()),
                    })
                    .collect(),
                per_case_only: self.per_case_only.clone(),
            }),
            ..Default::default()
        };
        let mut pairing: BTreeMap<(String, String), Pairing> = BTreeMap::new();
        for (key, g) in own {
            let (rows, seeds) = folded(key, g);
            out.rows.extend(rows);
            out.seeds.push(seeds);
            let (design, variant) = (key.0.clone(), key.1.clone());
            if design == baseline {
                continue;
            }
            let base_key = (baseline.to_string(), variant.clone(), None);
            let p = match self.groups.get(&base_key) {
                None => Pairing::Unpaired(format!(
                    "no paired change: the run has no {baseline} case of variant {variant}"
                )),
                Some(b) if b.bins == g.bins && b.events == g.events => Pairing::Balanced,
                Some(b) => {
                    let scoped = |d: &str| {
                        let k = (d.to_string(), variant.clone(), Some(design.clone()));
                        self.groups.get(&k).map(|g| (k.clone(), g))
                    };
                    match (scoped(&design), scoped(baseline)) {
                        (Some((kd, gd)), Some((kb, gb))) => Pairing::Common {
                            design: folded(&kd, gd).1,
                            baseline: folded(&kb, gb).1,
                            note: format!(
                                "paired over the wind bins {design} and {baseline} share ({}: {} of {design}'s {} and {baseline}'s {}); the lifetime values are each over its own bins",
                                describe_bins(&gd.bins),
                                gd.bins.len(),
                                g.bins.len(),
                                b.bins.len()
                            ),
                        },
                        _ => Pairing::Unpaired(format!(
                            "no paired change: no wind bin in common with {baseline} ({design} has {}, {baseline} {})",
                            describe_bins(&g.bins),
                            describe_bins(&b.bins)
                        )),
                    }
                }
            };
            pairing.insert((design, variant), p);
        }
        compare_with_baseline(&mut out, baseline, &pairing);
        if !self.settings.events.is_empty() {
            let balanced: Vec<(String, String)> = pairing
                .iter()
                .filter(|(_, p)| matches!(p, Pairing::Balanced))
                .map(|(k, _)| k.clone())
                .collect();
            let cases = |design: &str, variant: &str| -> Vec<usize> {
                let g = &self.groups[&(design.to_string(), variant.to_string(), None)];
                std::iter::once(g.bins.len())
                    .chain(
                        (0..self.settings.events.len())
                            .map(|i| g.events.iter().filter(|s| s.class == i).count()),
                    )
                    .collect()
            };
            out.classes = class_rows(&out, &self.settings, baseline, &balanced, cases);
        }
        out
    }
}

impl Group {
    fn new(
        first_case: &str,
        bins: Vec<(f64, Option<f64>, f64)>,
        events: Vec<EventSlot>,
        class_names: Vec<String>,
        expected: usize,
    ) -> Self {
        Group {
            first_case: first_case.to_string(),
            bins,
            events,
            class_names,
            keys: None,
            seeds: BTreeMap::new(),
            store: None,
            expected,
            added: 0,
            folded: None,
        }
    }

    /// A case's place in its seed's fold: production's bins, then the event cells.
    fn slot(&self, class: Option<usize>, bin: (f64, Option<f64>)) -> Option<usize> {
        match class {
            None => self.bins.iter().position(|b| (b.0, b.1) == bin),
            Some(i) => self
                .events
                .iter()
                .position(|e| e.class == i && (e.wind_speed_mps, e.turbulence_intensity) == bin)
                .map(|at| self.bins.len() + at),
        }
    }

    /// Adds a case of slot `bin` of this group (see `slot`).
    fn add(
        &mut self,
        key: &GroupKey,
        case: &CaseWeight,
        bin: usize,
        damage: Option<&[DamageRow]>,
        factor: f64,
    ) {
        assert!(
            self.folded.is_none(),
            "case {} came after its group was complete",
            case.case_id
        );
        let g = self;
        g.added += 1;
        let cells: Option<Box<[Cell]>> = damage.and_then(|rows| {
            let keys = g.keys.get_or_insert_with(|| {
                rows.iter()
                    .map(|r| Key {
                        component: r.component.clone(),
                        mode: r.mode,
                        exponent: r.exponent,
                        unit: r.unit.clone(),
                    })
                    .collect()
            });
            // A case whose rows differ from the group's is not comparable: it counts as missing.
            let same = keys.len() == rows.len()
                && keys
                    .iter()
                    .zip(rows)
                    .all(|(k, r)| k.component == r.component && k.mode == r.mode);
            same.then(|| {
                rows.iter()
                    .map(|r| {
                        if r.mode.is_shaft() {
                            [
                                r.equivalent_load,
                                r.equivalent_cycles.unwrap_or(0.0),
                                0.0,
                                0.0,
                            ]
                        } else {
                            [
                                r.equivalent_load,
                                r.cycles,
                                r.damage.unwrap_or(0.0),
                                r.damage_beyond_curve.unwrap_or(0.0),
                            ]
                        }
                    })
                    .collect()
            })
        });
        let seed = g.seeds.entry(case.seed).or_default();
        seed.waiting.insert(bin, cells);
        // Fold in every bin that is now next in line.
        while let Some(cells) = seed.waiting.remove(&seed.next_bin) {
            let at = seed.next_bin;
            seed.next_bin += 1;
            // Damage and cycle weights and the class: production's bins scale by the time
            // factor (the equivalent load's sums stay unscaled), an event cell by its count.
            let (dw, lw, class) = match at.checked_sub(g.bins.len()) {
                None => (g.bins[at].2 * factor, g.bins[at].2, 0),
                Some(e) => (
                    g.events[e].weight,
                    g.events[e].load_weight,
                    1 + g.events[e].class,
                ),
            };
            let (Some(cells), Some(keys)) = (cells, &g.keys) else {
                seed.broken = true;
                continue;
            };
            if seed.sums.is_empty() {
                seed.sums = vec![[0.0; 4]; keys.len()];
                seed.class_sums = vec![[0.0; 4]; keys.len() * g.class_names.len()];
            }
            for ((sum, c), k) in seed.sums.iter_mut().zip(cells.iter()).zip(keys) {
                let p = k.exponent;
                sum[0] += dw * c[2];
                sum[1] += lw * c[0].powf(p) * c[1];
                sum[2] += lw * c[1];
                sum[3] += dw * c[3];
            }
            if !g.class_names.is_empty() {
                let of = &mut seed.class_sums[class * keys.len()..(class + 1) * keys.len()];
                for ((sum, c), k) in of.iter_mut().zip(cells.iter()).zip(keys) {
                    sum[0] += dw * c[2];
                    sum[1] += lw * c[0].powf(k.exponent) * c[1];
                    sum[2] += lw * c[1];
                    sum[3] += dw * c[3];
                }
            }
        }
        if seed.next_bin == g.bins.len() + g.events.len() {
            // The seed is complete: its values go to the store, its sums go.
            let seed = g.seeds.remove(&case.seed).expect("the seed just folded");
            if let (false, false, Some(keys)) = (seed.broken, seed.sums.is_empty(), &g.keys) {
                let mut values: Vec<SeedValues> = seed
                    .sums
                    .iter()
                    .zip(keys)
                    .map(|(&[d, num, den, b], k)| {
                        let load = if den > 0.0 {
                            (num / den).powf(1.0 / k.exponent)
                        } else {
                            0.0
                        };
                        [d, load, b]
                    })
                    .collect();
                values.extend(seed.class_sums.iter().map(|&[d, num, _, b]| [d, num, b]));
                g.store
                    .get_or_insert_with(|| SeedStore::new(keys.len() * (1 + g.class_names.len())))
                    .push(case.seed, &values);
            }
        }
        if g.added == g.expected {
            let tables = group_rows(&key.0, &key.1, g);
            g.seeds = BTreeMap::new();
            g.store = None;
            g.folded = Some(tables);
        }
    }
}

/// Sets every row's paired changes against the baseline design of its variant, and its notes.
fn compare_with_baseline(
    t: &mut LifetimeTables,
    baseline: &str,
    pairing: &BTreeMap<(String, String), Pairing>,
) {
    let block = |design: &str, variant: &str| {
        t.seeds
            .iter()
            .find(|b| b.design == design && b.variant == variant)
            .cloned()
    };
    let validated = |share: Option<f64>| share.is_some_and(|s| s >= VALIDATED_SHARE_FOR_DAMAGE);
    // The baseline's validated share per (variant, component, mode), read before the rows change.
    let baseline_validated: BTreeMap<(String, String, FailureMode), bool> = t
        .rows
        .iter()
        .filter(|r| r.design == baseline)
        .map(|r| {
            let key = (r.variant.clone(), r.component.clone(), r.mode);
            (key, validated(r.damage_validated_share))
        })
        .collect();
    for r in t.rows.iter_mut() {
        let (mine, base) = match pairing.get(&(r.design.clone(), r.variant.clone())) {
            Some(Pairing::Unpaired(why)) => {
                r.pairing = Some(why.clone());
                (None, None)
            }
            Some(Pairing::Common {
                design,
                baseline,
                note,
            }) => {
                r.pairing = Some(note.clone());
                (
                    design.column(&r.component, r.mode),
                    baseline.column(&r.component, r.mode),
                )
            }
            Some(Pairing::Balanced) | None => (
                block(&r.design, &r.variant).and_then(|b| b.column(&r.component, r.mode)),
                block(baseline, &r.variant).and_then(|b| b.column(&r.component, r.mode)),
            ),
        };
        let mut notes: Vec<String> = r.pairing.iter().cloned().collect();
        if r.seeds > 0 && r.seeds < MIN_SEEDS_FOR_INTERVAL {
            notes.push(format!(
                "no interval: {} seed{} ({MIN_SEEDS_FOR_INTERVAL} needed)",
                r.seeds,
                if r.seeds == 1 { "" } else { "s" }
            ));
        }
        let gear = r.mode.is_gear();
        let mine_validated = validated(r.damage_validated_share);
        if gear && r.damage_validated_share.is_some() && !mine_validated {
            notes.push(format!(
                "damage not compared: {:.0} % of it comes from cycles to failure beyond the S-N curve's end ({:.0e}), below the fatigue limit over the design life; compare the equivalent load",
                100.0 * (1.0 - r.damage_validated_share.unwrap_or(0.0)),
                super::ldd::LifeFactorCurve::VALIDATED_TO_CYCLES
            ));
        }
        let (Some(mine), Some(base)) = (mine, base) else {
            r.note = (!notes.is_empty()).then(|| notes.join("; "));
            continue;
        };
        let pick = |v: &[(u64, f64, f64)], load: bool| -> Vec<(u64, f64)> {
            v.iter()
                .map(|s| (s.0, if load { s.2 } else { s.1 }))
                .collect()
        };
        let (mine, base) = (&mine[..], &base[..]);
        r.load_change = paired_change(&pick(mine, true), &pick(base, true));
        if r.load_change.is_none() && r.design != baseline {
            let why =
                format!("no paired change: no seed complete in both this design and {baseline}");
            notes.push(why.clone());
            r.pairing = Some(why);
        }
        let key = (r.variant.clone(), r.component.clone(), r.mode);
        let base_validated = baseline_validated.get(&key).copied().unwrap_or(false);
        if r.damage.is_some() && (!gear || (mine_validated && base_validated)) {
            r.damage_change = paired_change(&pick(mine, false), &pick(base, false));
        } else if gear && r.design != baseline && mine_validated {
            notes.push(
                "damage not compared: the baseline's comes from beyond the S-N curve's end".into(),
            );
        }
        r.note = (!notes.is_empty()).then(|| notes.join("; "));
    }
}

/// The rows of one design and variant from the seeds with every bin, and their seed rows.
fn group_rows(
    design: &str,
    variant: &str,
    g: &Group,
) -> (Vec<LifetimeRow>, std::sync::Arc<SeedBlock>) {
    let keys = g.keys.clone().unwrap_or_default();
    let block = SeedBlock {
        design: design.to_string(),
        variant: variant.to_string(),
        // A snapshot: a group still running goes on adding seeds to its own store.
        store: g
            .store
            .clone()
            .unwrap_or_else(|| SeedStore::new(keys.len() * (1 + g.class_names.len()))),
        keys,
        classes: g.class_names.clone(),
    };
    let mut rows = vec![];
    for (k, t) in block.keys.iter().enumerate() {
        let shaft = t.mode.is_shaft();
        let gear = t.mode.is_gear();
        let column = if block.store.is_empty() {
            vec![]
        } else {
            block.store.column(k)
        };
        let damages: Vec<f64> = column.iter().map(|v| v[0]).collect();
        let loads: Vec<f64> = column.iter().map(|v| v[1]).collect();
        let beyond: f64 = column.iter().map(|v| v[2]).sum();
        let (damage, damage_ci) = positive_mean_interval(&damages);
        let (load, load_ci) = positive_mean_interval(&loads);
        let total: f64 = damages.iter().sum();
        rows.push(LifetimeRow {
            design: design.to_string(),
            variant: variant.to_string(),
            component: t.component.clone(),
            mode: t.mode,
            exponent: t.exponent,
            unit: t.unit.clone(),
            damage: (!shaft && !damages.is_empty()).then_some(damage),
            damage_ci: damage_ci.filter(|_| !shaft),
            damage_validated_share: (gear && total > 0.0).then(|| 1.0 - beyond / total),
            equivalent_load: load,
            equivalent_load_ci: load_ci,
            seeds: loads.len(),
            load_change: None,
            damage_change: None,
            precision_noise_pct: None,
            note: None,
            pairing: None,
        });
    }
    (rows, std::sync::Arc::new(block))
}

#[cfg(test)]
#[path = "lifetime_tests.rs"]
mod tests;
