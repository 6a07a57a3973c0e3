//! The lifetime tables' rows and settings: what `lifetime`, `aggregate` and the verdict share.

use super::events::EventClass;
use super::interval::PairedChange;
use super::mode::FailureMode;
use super::safety::GearSafety;
use super::seed_store::{SeedBlock, SeedRow};
use super::weighting::Weighting;

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LifetimeSettings {
    pub design_life_years: f64,
    pub availability: f64,
    /// The statistics window of every case, s.
    pub record_s: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub production_dlc: Option<String>,
    /// The event classes counted besides production, in name order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<EventClass>,
}

impl LifetimeSettings {
    /// Design-life seconds of production per second of record.
    pub fn time_factor(&self) -> f64 {
        self.design_life_years * 365.25 * 86_400.0 * self.availability / self.record_s
    }

    /// The class a case counts in: Some(None) production, Some(Some(i)) event class i, None not
    /// in the lifetime (a fault no class counts).
    pub fn class_of(&self, fault: &str, wind_speed_mps: f64) -> Option<Option<usize>> {
        if fault == "none" {
            return Some(None);
        }
        self.events
            .iter()
            .position(|e| e.represents(fault, wind_speed_mps))
            .map(Some)
    }

    /// The classes' names, production first; empty without events (the tables then have no
    /// class rows).
    pub fn class_names(&self) -> Vec<String> {
        if self.events.is_empty() {
            return vec![];
        }
        std::iter::once(PRODUCTION.to_string())
            .chain(self.events.iter().map(|e| e.name.clone()))
            .collect()
    }
}

/// The class name of normal production in the class tables.
pub const PRODUCTION: &str = crate::scenario::PRODUCTION_CLASS;

/// One row of lifetime.parquet: a design and variant's lifetime quantity of one component and
/// failure mode, over its seeds, and its paired change against the baseline design (see
/// [`super::verdict`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LifetimeRow {
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: FailureMode,
    pub exponent: f64,
    pub unit: String,
    /// Mean over seeds of the lifetime damage; none for shaft DELs.
    pub damage: Option<f64>,
    /// Log-scale 95 % interval of `damage`; none below three seeds.
    pub damage_ci: Option<(f64, f64)>,
    /// The share of `damage` from load bins within the S-N curve's validated range; gears only.
    pub damage_validated_share: Option<f64>,
    /// Lifetime equivalent load (mean over seeds): damage-consistent T_eq / P_eq over the
    /// lifetime cycles, or the lifetime DEL.
    pub equivalent_load: f64,
    /// Log-scale 95 % interval of `equivalent_load`; none below three seeds.
    pub equivalent_load_ci: Option<(f64, f64)>,
    /// Seeds with every wind bin of the design and variant present.
    pub seeds: usize,
    /// Paired change of the equivalent load against the baseline design of the same variant.
    pub load_change: Option<PairedChange>,
    /// Paired change of the damage; none where the damage of either side comes from beyond the
    /// S-N curve's end (`note` says so).
    pub damage_change: Option<PairedChange>,
    /// The largest change of the equivalent load between the run's precision and f64 on its
    /// shadow cases, percent; none when the run is in f64.
    pub precision_noise_pct: Option<f64>,
    /// Why a number is not given, or what limits it; none when nothing does.
    pub note: Option<String>,
    /// How the change against the baseline was paired where that needs saying (over the bins
    /// both have), or why there is none; also one of `note`'s parts. Not a column.
    pub pairing: Option<String>,
}

impl LifetimeRow {
    /// The load change is larger than what the run's precision resolves (always, in f64).
    pub fn load_change_resolved(&self) -> Option<bool> {
        let c = self.load_change?;
        Some(match self.precision_noise_pct {
            Some(noise) => c.change_pct.abs() > PRECISION_MARGIN * noise,
            None => true,
        })
    }
}

/// A change counts as resolved by a precision when it is this many times the largest difference
/// that precision made to the change on the shadow cases: the shadow cases are a sample, so
/// their largest difference is not a bound.
pub const PRECISION_MARGIN: f64 = 3.0;

/// Damage is compared only where at least this share of it comes from the validated range of
/// the S-N curve, on both sides of the comparison.
pub const VALIDATED_SHARE_FOR_DAMAGE: f64 = 0.99;

/// How a change stands over one key's range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Standing {
    /// Both ends' intervals exclude zero on the same side.
    DistinctOverRange,
    /// Both ends' intervals exclude zero, on opposite sides.
    ChangesSign,
    /// An end's interval includes zero.
    NotDistinctAtAnEnd,
    /// The key's ends leave the variant's model as it is.
    DoesNotEnter,
}

impl Standing {
    /// Its name in sensitivity.parquet.
    pub fn name(&self) -> &'static str {
        match self {
            Standing::DistinctOverRange => "distinct_over_range",
            Standing::ChangesSign => "changes_sign",
            Standing::NotDistinctAtAnEnd => "not_distinct_at_an_end",
            Standing::DoesNotEnter => "does_not_enter",
        }
    }

    pub fn words(&self) -> &'static str {
        match self {
            Standing::DistinctOverRange => "distinct from zero over its range",
            Standing::ChangesSign => "changes sign within its range",
            Standing::NotDistinctAtAnEnd => "not distinct from zero at an end of its range",
            Standing::DoesNotEnter => "does not enter the variant's model",
        }
    }
}

/// One row of sensitivity.parquet: one headline change against one uncertain key.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityRow {
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: FailureMode,
    pub key: String,
    pub key_unit: String,
    /// Whether the key enters the variant's model (its ends change its program, wind, faults
    /// or fatigue settings); a key that does not is left out of the joint fit.
    pub enters_model: bool,
    /// Seeds with the change and a draw.
    pub seeds: usize,
    /// Hays' omega squared of the per-seed log-ratio grouped by the key
    /// (`sensitivity::first_order_index`), its bootstrap standard error and its groups.
    pub first_order_index: Option<f64>,
    pub first_order_index_se: Option<f64>,
    pub groups: usize,
    pub rank_correlation: Option<f64>,
    /// Its partial rank correlation given the other keys that enter the variant (PRCC).
    pub partial_rank_correlation: Option<f64>,
    pub low_value: f64,
    pub high_value: f64,
    /// The change, percent, read off the joint least-squares fit of the log-ratio on the keys
    /// that enter the variant at this key's ends, the others at their means, with its
    /// back-transformed 95 % interval.
    pub change_at_low_pct: Option<(f64, (f64, f64))>,
    pub change_at_high_pct: Option<(f64, (f64, f64))>,
    pub standing: Option<Standing>,
}

/// The two lifetime tables of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LifetimeTables {
    pub rows: Vec<LifetimeRow>,
    /// lifetime_seeds, one block per design and variant in the order of `rows`.
    pub seeds: Vec<std::sync::Arc<SeedBlock>>,
    /// What the rows are weighted by; none for tables that were not weighted (a shard's).
    pub weighting: Option<Weighting>,
    /// The gears' ISO 6336 safety factors at their most loaded wind bin, where the run knows
    /// the gears' geometry (a run; not `aggregate`, which reads only the damage tables).
    pub safety: Vec<GearSafety>,
    /// Each class's contribution (lifetime_classes), where the study has event classes.
    pub classes: Vec<ClassRow>,
    /// With `[uncertain]`: each change's sensitivity to the drawn keys (sensitivity.parquet);
    /// empty without.
    pub sensitivity: Vec<SensitivityRow>,
}

impl LifetimeTables {
    /// lifetime_seeds' rows, made as they are asked for.
    pub fn seed_rows(&self) -> impl Iterator<Item = SeedRow> + '_ {
        self.seeds.iter().flat_map(|b| b.rows())
    }

    pub fn seed_row_count(&self) -> usize {
        self.seeds.iter().map(|b| b.len()).sum()
    }

    /// lifetime_class_seeds' rows, made as they are asked for; none without event classes.
    pub fn class_seed_rows(&self) -> impl Iterator<Item = ClassSeedRow> + '_ {
        self.seeds.iter().flat_map(|b| class_seed_rows(b))
    }
}

/// One row of lifetime_classes: one class's share of a design and variant's lifetime quantity of
/// one component and failure mode, over its seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassRow {
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: FailureMode,
    pub unit: String,
    /// `production` or the event class's name.
    pub class: String,
    pub dlc: Option<String>,
    /// `production`, `occurrences` or `hours`: how the class is counted.
    pub counted_by: &'static str,
    /// Occurrences over the design life (occurrence classes).
    pub occurrences: Option<f64>,
    /// Hours over the design life: production's T_life A sum_b w_b, an hours class's hours.
    pub hours: Option<f64>,
    /// Cases per seed that represent the class in this design and variant.
    pub cases_per_seed: usize,
    /// Mean over seeds of the class's lifetime damage; none for shaft DELs.
    pub damage: Option<f64>,
    pub damage_ci: Option<(f64, f64)>,
    /// The class's share of the lifetime damage over the seeds (shafts: of sum n S^m, what a
    /// DEL's damage is proportional to).
    pub damage_share: f64,
    pub seeds: usize,
    /// Paired change of the class's damage against the baseline design, where the lifetime
    /// row's damage is compared and both have the same cases.
    pub damage_change: Option<PairedChange>,
}

impl ClassRow {
    /// (design, variant, component, mode).
    pub fn key(&self) -> [&str; 4] {
        [
            &self.design,
            &self.variant,
            &self.component,
            self.mode.name(),
        ]
    }
}

/// One row of lifetime_class_seeds: one seed's share of one class.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassSeedRow {
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: FailureMode,
    pub unit: String,
    pub class: String,
    pub seed: u64,
    pub damage: Option<f64>,
    pub damage_beyond_curve: Option<f64>,
    pub damage_share: f64,
}

/// One design and variant's class rows per seed: class by class within each component, seeds
/// ascending.
pub fn class_seed_rows(b: &SeedBlock) -> impl Iterator<Item = ClassSeedRow> + '_ {
    let keys: Vec<(String, FailureMode, String)> = b
        .keys()
        .map(|(c, m, u)| (c.to_string(), m, u.to_string()))
        .collect();
    keys.into_iter()
        .enumerate()
        .flat_map(move |(k, (component, mode, unit))| {
            let columns = b.class_columns(k);
            let shaft = mode.is_shaft();
            let gear = mode.is_gear();
            // Per seed, the sums over the classes that the shares divide by.
            let seeds = columns.first().map_or(0, Vec::len);
            let totals: Vec<[f64; 2]> = (0..seeds)
                .map(|s| {
                    columns
                        .iter()
                        .fold([0.0, 0.0], |a, c| [a[0] + c[s].1[0], a[1] + c[s].1[1]])
                })
                .collect();
            let mut rows = vec![];
            for (c, column) in columns.iter().enumerate() {
                for (s, &(seed, v)) in column.iter().enumerate() {
                    rows.push(ClassSeedRow {
                        design: b.design().to_string(),
                        variant: b.variant().to_string(),
                        component: component.clone(),
                        mode,
                        unit: unit.clone(),
                        class: b.classes()[c].clone(),
                        seed,
                        damage: (!shaft).then_some(v[0]),
                        damage_beyond_curve: gear.then_some(v[2]),
                        damage_share: if shaft {
                            share(v[1], totals[s][1])
                        } else {
                            share(v[0], totals[s][0])
                        },
                    });
                }
            }
            rows
        })
}

/// A share of a total; 0 of nothing (a component without damage has no class to share it).
pub fn share(part: f64, total: f64) -> f64 {
    if total > 0.0 {
        part / total
    } else {
        0.0
    }
}
