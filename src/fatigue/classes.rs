//! The lifetime_classes rows: each event class's share of a design and variant's lifetime
//! damage, with its paired change against the baseline.

use super::events::Count;
use super::interval::{paired_change, positive_mean_interval};
use super::lifetime_tables::{share, ClassRow, LifetimeSettings, LifetimeTables, PRODUCTION};
use super::weighting::HOURS_PER_YEAR;

/// The class rows of every design and variant of `t` (in its rows' order), with paired changes
/// for the `balanced` (design, variant)s; `cases` gives a design and variant's cases per seed
/// of each class, production first.
pub fn class_rows(
    t: &LifetimeTables,
    settings: &LifetimeSettings,
    baseline: &str,
    balanced: &[(String, String)],
    cases: impl Fn(&str, &str) -> Vec<usize>,
) -> Vec<ClassRow> {
    let life = settings.design_life_years;
    let mut out = vec![];
    for b in &t.seeds {
        let (design, variant) = (b.design(), b.variant());
        let production_hours = t.weighting.as_ref().and_then(|w| {
            let g = w
                .groups
                .iter()
                .find(|g| g.design == design && g.variant == variant)?;
            let share: f64 = g.bins.iter().map(|x| x.2).sum();
            Some(share * life * settings.availability * HOURS_PER_YEAR)
        });
        let counts = cases(design, variant);
        let base = t
            .seeds
            .iter()
            .find(|x| x.design() == baseline && x.variant() == variant)
            .filter(|_| {
                design != baseline && balanced.iter().any(|p| p.0 == design && p.1 == variant)
            });
        for (k, (component, mode, unit)) in b.keys().enumerate() {
            let shaft = mode.is_shaft();
            let compared = t.rows.iter().any(|r| {
                r.design == design
                    && r.variant == variant
                    && r.component == component
                    && r.mode == mode
                    && r.damage_change.is_some()
            });
            let columns = b.class_columns(k);
            let of_all = |i: usize| -> f64 { columns.iter().flatten().map(|v| v.1[i]).sum() };
            let (damage_total, num_total) = (of_all(0), of_all(1));
            for (c, name) in b.classes().iter().enumerate() {
                let column = &columns[c];
                let damages: Vec<f64> = column.iter().map(|v| v.1[0]).collect();
                let (mean, ci) = positive_mean_interval(&damages);
                let share = if shaft {
                    share(column.iter().map(|v| v.1[1]).sum::<f64>(), num_total)
                } else {
                    share(damages.iter().sum::<f64>(), damage_total)
                };
                let event = c.checked_sub(1).map(|i| &settings.events[i]);
                let damage_change = base.filter(|_| compared && !shaft).and_then(|base| {
                    let bk = base.keys().position(|x| x.0 == component && x.1 == mode)?;
                    let pick = |v: &[(u64, [f64; 3])]| -> Vec<(u64, f64)> {
                        v.iter().map(|x| (x.0, x.1[0])).collect()
                    };
                    paired_change(&pick(column), &pick(&base.class_column(bk, c)))
                });
                out.push(ClassRow {
                    design: design.to_string(),
                    variant: variant.to_string(),
                    component: component.to_string(),
                    mode,
                    unit: unit.to_string(),
                    class: name.clone(),
                    dlc: match event {
                        None => settings.production_dlc.clone(),
                        Some(e) => e.dlc.clone(),
                    },
                    counted_by: match event.map(|e| e.count) {
                        None => PRODUCTION,
                        Some(Count::HoursPerYear(_)) => "hours",
                        Some(_) => "occurrences",
                    },
                    occurrences: event.and_then(|e| e.occurrences(life)),
                    hours: match event {
                        None => production_hours,
                        Some(e) => e.hours(life),
                    },
                    cases_per_seed: counts.get(c).copied().unwrap_or(0),
                    damage: (!shaft && !damages.is_empty()).then_some(mean),
                    damage_ci: ci.filter(|_| !shaft),
                    damage_share: share,
                    seeds: damages.len(),
                    damage_change,
                });
            }
        }
    }
    out
}
