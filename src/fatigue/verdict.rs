//! Design verdicts from per-seed lifetime values: intervals of positive quantities that stay
//! positive, and paired changes against the baseline design.
//!
//! Every design and variant of one seed sees the same wind (common random numbers), so the
//! seed-to-seed spread of the wind is common to a design and its baseline and cancels in their
//! ratio. The change of a design against the baseline is therefore estimated pairwise: per seed
//! s the log-ratio r_s = ln(X_design,s / X_baseline,s) of the lifetime quantity X (an equivalent
//! load or a damage), over the n seeds the mean r and Student's t interval
//! r +- t(0.975, n - 1) sd(r) / sqrt(n), and the change exp(r) - 1 with its interval
//! back-transformed, so that it never crosses -100 %.
//!
//! A positive lifetime quantity's own interval is taken on the log scale likewise (the delta
//! method for the log of the mean): mean * exp(+- t(0.975, n - 1) cv / sqrt(n)) with cv the
//! seeds' coefficient of variation, positive whatever the spread.
//!
//! With fewer than [`MIN_SEEDS_FOR_INTERVAL`] seeds no interval is given: two seeds leave one
//! degree of freedom and t = 12.7, an interval too wide to decide on and too easily mistaken for
//! a measurement.

pub use super::interval::{
    paired_change, positive_mean_interval, PairedChange, MIN_SEEDS_FOR_INTERVAL,
};
use super::lifetime_tables::{LifetimeRow, LifetimeTables};
use super::mode::FailureMode;
use super::safety::GearSafety;

/// One line of the verdict: a component group's row for one variant and design.
pub struct Headline<'a> {
    pub group: String,
    pub row: &'a LifetimeRow,
}

/// The verdict's lines, per variant and design other than the baseline in (variant, design)
/// order: the HSS pinion's root and flank, the gear roots, gear flanks and bearings by their
/// largest equivalent-load change, and every shaft's DEL.
pub fn headline<'a>(rows: &'a [LifetimeRow], baseline: &str) -> Vec<Headline<'a>> {
    let compared: Vec<&LifetimeRow> = rows
        .iter()
        .filter(|r| r.design != baseline && r.load_change.is_some())
        .collect();
    let mut pairs: Vec<(&str, &str)> = compared
        .iter()
        .map(|r| (r.variant.as_str(), r.design.as_str()))
        .collect();
    pairs.sort();
    pairs.dedup();
    let size = |r: &LifetimeRow| r.load_change.map_or(0.0, |c| c.change_pct.abs());
    let worst = limiting(rows);
    let mut out = vec![];
    for (variant, design) in pairs {
        let of: Vec<&LifetimeRow> = compared
            .iter()
            .copied()
            .filter(|r| r.variant == variant && r.design == design)
            .collect();
        for (group, mode) in [
            ("HSS pinion root", FailureMode::GearRoot),
            ("HSS pinion flank", FailureMode::GearFlank),
        ] {
            if let Some(row) = of
                .iter()
                .find(|r| r.component == "hss_pinion" && r.mode == mode)
            {
                out.push(Headline {
                    group: group.into(),
                    row,
                });
            }
        }
        for (group, mode) in [
            ("gear roots (max change)", FailureMode::GearRoot),
            ("gear flanks (max change)", FailureMode::GearFlank),
            ("bearings (max change)", FailureMode::Bearing),
        ] {
            if let Some(row) = of
                .iter()
                .filter(|r| r.mode == mode)
                .max_by(|a, b| size(a).total_cmp(&size(b)))
            {
                out.push(Headline {
                    group: group.into(),
                    row,
                });
            }
        }
        // The change where the life is decided: the baseline's most damaged bearing, which a
        // largest change need not be.
        let limiting_bearing = worst
            .iter()
            .find(|l| l.kind == "bearing" && l.row.variant == variant && l.row.design == baseline);
        if let Some(l) = limiting_bearing {
            if let Some(row) = of
                .iter()
                .find(|r| r.mode == FailureMode::Bearing && r.component == l.row.component)
            {
                out.push(Headline {
                    group: "bearing (limiting)".into(),
                    row,
                });
            }
        }
        for row in of.iter().filter(|r| r.mode.is_shaft()) {
            out.push(Headline {
                group: "shaft DEL".into(),
                row,
            });
        }
    }
    out
}

/// The widest paired interval among the headline changes, percentage points, with its line;
/// None while a headline change has no interval yet (infinitely wide).
pub fn widest_headline_interval(rows: &[LifetimeRow], baseline: &str) -> Option<(f64, String)> {
    let lines = headline(rows, baseline);
    let mut widest: Option<(f64, String)> = None;
    for h in &lines {
        let (lo, hi) = h.row.load_change?.interval_pct?;
        if widest.as_ref().is_none_or(|w| hi - lo > w.0) {
            widest = Some((
                hi - lo,
                format!(
                    "{} {} {} {}",
                    h.row.variant, h.row.design, h.row.component, h.row.mode
                ),
            ));
        }
    }
    widest
}

/// One shadow case's equivalent loads: (design, variant, component, mode) -> (run precision, f64).
pub type ShadowLoads =
    std::collections::BTreeMap<(String, String, String, FailureMode), (f64, f64)>;

/// What the run's precision does to each change: per (design, variant, component, mode) of a
/// design other than `baseline`, 100 |exp((ln X_d - ln X_b)_run - (ln X_d - ln X_b)_f64) - 1|,
/// percent, on the shadow cases (one wind bin of one seed, where the run's precision and f64
/// solve the same case).
pub fn precision_noise(
    shadow: &ShadowLoads,
    baseline: &str,
) -> std::collections::BTreeMap<(String, String, String, FailureMode), f64> {
    let mut out = std::collections::BTreeMap::new();
    for ((design, variant, component, mode), &(run, f64_)) in shadow {
        if design == baseline {
            continue;
        }
        let key_b = (
            baseline.to_string(),
            variant.clone(),
            component.clone(),
            *mode,
        );
        let Some(&(run_b, f64_b)) = shadow.get(&key_b) else {
            continue;
        };
        if [run, f64_, run_b, f64_b]
            .iter()
            .all(|x| *x > 0.0 && x.is_finite())
        {
            let diff = (run / run_b).ln() - (f64_ / f64_b).ln();
            out.insert(
                (design.clone(), variant.clone(), component.clone(), *mode),
                100.0 * diff.exp_m1().abs(),
            );
        }
    }
    out
}

/// A change in percent to two decimals, or to two significant digits below 0.01 %, where the
/// changes a precision cannot resolve live.
pub fn percent(x: f64) -> String {
    if x == 0.0 || x.abs() >= 0.01 {
        format!("{x:+.2}")
    } else {
        format!("{x:+.1e}")
    }
}

/// How far a headline change is resolved: "f64" (always), "yes", or "not in f32".
fn resolved_word(r: &LifetimeRow) -> &'static str {
    match (r.precision_noise_pct, r.load_change_resolved()) {
        (None, _) => "f64",
        (Some(_), Some(true)) => "yes",
        _ => "not in f32",
    }
}

/// One life-limiting component: the most damaged of a kind for one variant and design.
pub struct Limiting<'a> {
    /// "gear root", "gear flank" or "bearing".
    pub kind: &'static str,
    pub row: &'a LifetimeRow,
}

impl Limiting<'_> {
    /// Years until Miner's sum reaches 1 at the study's weighting: the design life over the
    /// lifetime damage (infinite without damage); none where the design life is not known
    /// (lifetime tables written before the weighting was recorded).
    pub fn life_years(&self, design_life_years: Option<f64>) -> Option<f64> {
        let life = design_life_years?;
        Some(match self.row.damage {
            Some(d) if d > 0.0 => life / d,
            _ => f64::INFINITY,
        })
    }
}

/// Per variant and design in the rows' order, the most damaged component of each rated kind
/// (gear root, gear flank, bearing): what limits the life, before any change is looked at.
pub fn limiting(rows: &[LifetimeRow]) -> Vec<Limiting<'_>> {
    let mut groups: Vec<(&str, &str)> = vec![];
    for r in rows {
        if !groups.contains(&(r.variant.as_str(), r.design.as_str())) {
            groups.push((r.variant.as_str(), r.design.as_str()));
        }
    }
    let mut out = vec![];
    for (variant, design) in groups {
        for (kind, mode) in [
            ("gear root", FailureMode::GearRoot),
            ("gear flank", FailureMode::GearFlank),
            ("bearing", FailureMode::Bearing),
        ] {
            let worst = rows
                .iter()
                .filter(|r| r.variant == variant && r.design == design && r.mode == mode)
                .filter(|r| r.damage.is_some_and(f64::is_finite))
                .max_by(|a, b| a.damage.unwrap_or(0.0).total_cmp(&b.damage.unwrap_or(0.0)));
            if let Some(row) = worst {
                out.push(Limiting { kind, row });
            }
        }
    }
    out
}

/// A lifetime row's classes as the verdict and the report write them ("production 54.2 %,
/// emergency_stops 45.8 %"), from (design, variant, component, mode), class and share.
pub fn class_shares<'a>(
    row: &LifetimeRow,
    classes: impl IntoIterator<Item = ([&'a str; 4], &'a str, f64)>,
) -> String {
    let key = [
        row.design.as_str(),
        row.variant.as_str(),
        row.component.as_str(),
        row.mode.name(),
    ];
    let words: Vec<String> = classes
        .into_iter()
        .filter(|c| c.0 == key)
        .map(|c| format!("{} {}", c.1, share_words(c.2)))
        .collect();
    words.join(", ")
}

/// A class's share of a damage as a percentage with the digits that tell small shares apart.
pub fn share_words(share: f64) -> String {
    let pct = 100.0 * share;
    if pct == 0.0 || pct >= 0.1 {
        format!("{pct:.1} %")
    } else {
        format!("{pct:.1e} %")
    }
}

/// A damage and its life in words: used up within the design life where D >= 1.
pub fn life_words(d: f64, life_years: Option<f64>, design_life_years: Option<f64>) -> String {
    if d >= 1.0 {
        match (life_years, design_life_years) {
            (Some(years), Some(life)) => format!(
                "D >= 1: used up after {years:.3} years, before the {life} year design life"
            ),
            _ => "D >= 1: used up within the design life".to_string(),
        }
    } else {
        let pct = 100.0 * d;
        if pct >= 0.1 {
            format!("{pct:.1} % of its life used over the design life")
        } else {
            format!("{pct:.1e} % of its life used over the design life")
        }
    }
}

/// The safety factors the verdict prints: of the HSS pinion and of each design's life-limiting
/// gears (root and flank), in the order of the life-limiting table.
pub fn safety_lines(t: &LifetimeTables) -> Vec<&GearSafety> {
    let mut out: Vec<&GearSafety> = vec![];
    for l in limiting(&t.rows).iter().filter(|l| l.kind != "bearing") {
        for gear in ["hss_pinion", l.row.component.as_str()] {
            let found = t
                .safety
                .iter()
                .find(|s| s.variant == l.row.variant && s.design == l.row.design && s.gear == gear);
            if let Some(s) = found {
                if !out.contains(&s) {
                    out.push(s);
                }
            }
        }
    }
    out
}

/// Per variant and design other than the baseline, once: how its changes were paired where
/// its bins differ from the baseline's, or why it has none.
fn pairing_notes<'a>(rows: &'a [LifetimeRow], baseline: &str) -> Vec<(&'a str, &'a str, &'a str)> {
    let mut v: Vec<(&str, &str, &str)> = vec![];
    for r in rows.iter().filter(|r| r.design != baseline) {
        if let Some(n) = r.pairing.as_deref() {
            let key = (r.variant.as_str(), r.design.as_str(), n);
            if !v.contains(&key) {
                v.push(key);
            }
        }
    }
    v
}

/// The verdict as the run and `aggregate` print it: first what limits the life (per variant
/// and design the most damaged gear root, gear flank and bearing, with its lifetime damage and
/// life), then per variant and design against the baseline the paired change of the lifetime
/// equivalent load of each component group (see [`headline`]) with its 95 % interval and
/// whether the run's precision resolves it, then the weighting; designs without a pair are
/// named with the reason.
pub fn verdict_text(t: &LifetimeTables, baseline: &str) -> String {
    use std::fmt::Write as _;
    let (rows, weighting) = (&t.rows[..], t.weighting.as_ref());
    let mut o = String::new();
    let life_years = weighting.map(|w| w.design_life_years);
    let worst = limiting(rows);
    if !worst.is_empty() {
        let _ = writeln!(
            o,
            "\nLife-limiting components: the most damaged of each kind, lifetime Miner damage D at the weighting below, life = design life / D:"
        );
        let _ = writeln!(
            o,
            "{:<7} {:<7} {:<10} {:<12} {:>10} {:>24} {:>12}  ",
            "variant", "design", "kind", "component", "damage", "95 % interval", "life [yr]"
        );
        for l in &worst {
            let r = l.row;
            let d = r.damage.unwrap_or(0.0);
            let years = l.life_years(life_years);
            let ci = r
                .damage_ci
                .map(|(lo, hi)| format!("[{lo:.3e}, {hi:.3e}]"))
                .unwrap_or_else(|| "-".into());
            let shown = years.map_or("-".to_string(), |y| format!("{y:.4e}"));
            let _ = writeln!(
                o,
                "{:<7} {:<7} {:<10} {:<12} {:>10.3e} {:>24} {:>12}  {}",
                r.variant,
                r.design,
                l.kind,
                r.component,
                d,
                ci,
                shown,
                life_words(d, years, life_years)
            );
        }
        if !t.classes.is_empty() {
            o.push_str("Their damage by class (RUN/lifetime_classes):\n");
            for l in &worst {
                let r = l.row;
                let shares = class_shares(
                    r,
                    t.classes
                        .iter()
                        .map(|c| (c.key(), c.class.as_str(), c.damage_share)),
                );
                let _ = writeln!(
                    o,
                    "  {} {} {}: {}",
                    r.variant, r.design, r.component, shares
                );
            }
        }
        o.push_str(
            "Shafts: no S-N curve in the study, so their DELs are compared below but not rated.\n",
        );
    }
    let safety = safety_lines(t);
    if !safety.is_empty() {
        let _ = writeln!(
            o,
            "ISO 6336 safety factors at the most loaded wind bin (T_eq of its record, life factors at the tooth cycles of a design life there):"
        );
        let _ = writeln!(
            o,
            "{:<7} {:<7} {:<14} {:>10} {:>8} {:>8}",
            "variant", "design", "gear", "bin [m/s]", "S_F", "S_H"
        );
        for s in safety {
            let _ = writeln!(
                o,
                "{:<7} {:<7} {:<14} {:>10} {:>8.3} {:>8.3}",
                s.variant, s.design, s.gear, s.wind_speed_mps, s.s_f, s.s_h
            );
        }
    }
    let lines = headline(rows, baseline);
    let unpaired = pairing_notes(rows, baseline);
    if lines.is_empty() && unpaired.is_empty() {
        if let Some(w) = weighting {
            let _ = writeln!(o, "{}", w.describe());
        }
        return o;
    }
    let seeds = lines
        .iter()
        .filter_map(|h| h.row.load_change.map(|c| c.pairs))
        .min()
        .unwrap_or(0);
    if lines.is_empty() {
        let _ = writeln!(o, "\nVerdict: no design has a pair with {baseline}:");
    } else {
        let _ = writeln!(
            o,
            "\nVerdict: lifetime equivalent load against {baseline}, paired over {seeds} seed(s) at the same wind bins, 95 % interval{}:",
            if seeds < MIN_SEEDS_FOR_INTERVAL {
                " (none: 3 seeds needed)"
            } else {
                ""
            }
        );
    }
    for (variant, design, note) in &unpaired {
        let _ = writeln!(o, "  {variant} {design}: {note}");
    }
    if !lines.is_empty() {
        let _ = writeln!(
            o,
            "{:<7} {:<7} {:<24} {:<12} {:>10} {:>8} {:>18} {:>8} {:>10}",
            "variant",
            "design",
            "group",
            "component",
            "eq. load",
            "change",
            "95 % interval",
            "distinct",
            "resolved"
        );
    }
    for h in &lines {
        let r = h.row;
        let c = r.load_change.expect("headline rows have a change");
        let interval = c
            .interval_pct
            .map(|(lo, hi)| format!("[{}, {}]", percent(lo), percent(hi)))
            .unwrap_or_else(|| "-".into());
        let distinct = match c.distinguishable() {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        let _ = writeln!(
            o,
            "{:<7} {:<7} {:<24} {:<12} {:>10.4e} {:>8} {:>18} {:>8} {:>10}",
            r.variant,
            r.design,
            h.group,
            r.component,
            r.equivalent_load,
            format!("{}%", percent(c.change_pct)),
            interval,
            distinct,
            resolved_word(r)
        );
    }
    o.push_str(&sensitivity_text(t, &lines));
    let withheld = rows
        .iter()
        .filter(|r| r.damage.is_some() && r.design != baseline && r.damage_change.is_none())
        .count();
    o.push_str("Groups: HSS pinion root and flank: that gear; (max change): the component of that kind whose equivalent load changes most; (limiting): the baseline's most damaged of that kind; shaft DEL: every shaft.\n");
    o.push_str("eq. load: T_eq over tooth cycles (gears, N m), P_eq over revolutions (bearings, N; ISO 281 basic L10, load shares estimated), DEL over N_eq = record x f_eq (shafts, N m).\n");
    let _ = writeln!(
        o,
        "Damage changes: in the lifetime table where 99 % of the damage is within the S-N curve's validated range; {withheld} withheld there with the reason in `note`."
    );
    if let Some(w) = weighting {
        let _ = writeln!(o, "{}", w.describe());
    }
    o.push_str("Per-seed values: RUN/lifetime_seeds; every component: RUN/lifetime.\n");
    o
}

/// Keys shown per change in the verdict; sensitivity.parquet has every one.
const KEYS_SHOWN: usize = 2;

/// The verdict's section on `[uncertain]`: for the HSS pinion's root and flank and every
/// shaft's DEL, whether the change stays distinct from zero over every key's range, and the
/// keys that tie it most.
fn sensitivity_text(t: &LifetimeTables, lines: &[Headline]) -> String {
    use super::sensitivity::{influence, Standing, SEEDS_FOR_INDEX};
    use std::fmt::Write as _;
    let mut o = String::new();
    if t.sensitivity.is_empty() {
        return o;
    }
    let keys: std::collections::BTreeSet<&str> =
        t.sensitivity.iter().map(|r| r.key.as_str()).collect();
    let seeds = t.sensitivity.iter().map(|r| r.seeds).min().unwrap_or(0);
    let _ = writeln!(
        o,
        "\nUncertain inputs: {} key(s) drawn per seed (RUN/draws), so the intervals above cover the wind and the assumptions together. Over {seeds} seeds the keys rank by {}; every change against every key: RUN/sensitivity.",
        keys.len(),
        if seeds >= SEEDS_FOR_INDEX {
            "first-order index S1 (Hays' omega squared over equal-count groups, bootstrap standard error)".to_string()
        } else {
            format!("|partial rank correlation PRCC| given the other keys (fewer than {SEEDS_FOR_INDEX} seeds for the first-order index S1, shown for reference)")
        }
    );
    o.push_str("  A change at a key's end is read off the joint least-squares fit of the per-seed log-ratio on every key that enters the variant, the others at their means, with its 95 % interval.\n");
    let signed = |c: Option<(f64, (f64, f64))>, v: f64| match c {
        Some((c, (lo, hi))) => format!("{}% [{}, {}] at {v}", percent(c), percent(lo), percent(hi)),
        None => format!("- at {v}"),
    };
    for h in lines.iter().filter(|h| {
        matches!(
            h.group.as_str(),
            "HSS pinion root" | "HSS pinion flank" | "shaft DEL"
        )
    }) {
        let r = h.row;
        let rows: Vec<&super::lifetime_tables::SensitivityRow> = t
            .sensitivity
            .iter()
            .filter(|s| {
                s.design == r.design
                    && s.variant == r.variant
                    && s.component == r.component
                    && s.mode == r.mode
            })
            .collect();
        let (mut of, inert): (Vec<_>, Vec<_>) = rows.into_iter().partition(|s| s.enters_model);
        if of.is_empty() {
            continue;
        }
        of.sort_by(|a, b| influence(b).total_cmp(&influence(a)));
        let named = |want: Standing| -> Vec<String> {
            of.iter()
                .filter(|s| s.standing == Some(want))
                .map(|s| match want {
                    // Which end: where its interval holds zero.
                    Standing::NotDistinctAtAnEnd => {
                        let holds = |c: Option<(f64, (f64, f64))>| {
                            c.is_some_and(|(_, (lo, hi))| lo <= 0.0 && hi >= 0.0)
                        };
                        let ends: Vec<String> = [
                            (s.change_at_low_pct, s.low_value),
                            (s.change_at_high_pct, s.high_value),
                        ]
                        .into_iter()
                        .filter(|(c, _)| holds(*c))
                        .map(|(_, v)| v.to_string())
                        .collect();
                        format!("{} (at {})", s.key, ends.join(" and "))
                    }
                    _ => s.key.clone(),
                })
                .collect()
        };
        let (flips, open) = (
            named(Standing::ChangesSign),
            named(Standing::NotDistinctAtAnEnd),
        );
        let mut standing = if of
            .iter()
            .all(|s| s.standing == Some(Standing::DistinctOverRange))
        {
            "distinct from zero over the range of every key".to_string()
        } else {
            let mut parts = vec![];
            if !flips.is_empty() {
                parts.push(format!(
                    "changes sign within the range of {}",
                    flips.join(", ")
                ));
            }
            if !open.is_empty() {
                parts.push(format!(
                    "not distinct from zero at an end of the range of {}",
                    open.join(", ")
                ));
            }
            if parts.is_empty() {
                parts.push("too few seeds to say over the keys' ranges".into());
            }
            parts.join("; ")
        };
        if !inert.is_empty() {
            let names: Vec<&str> = inert.iter().map(|s| s.key.as_str()).collect();
            standing.push_str(&format!(
                " ({} not in {}'s model)",
                names.join(", "),
                r.variant
            ));
        }
        let c = r.load_change.expect("headline rows have a change");
        let interval = c
            .interval_pct
            .map(|(lo, hi)| format!(" [{}, {}]", percent(lo), percent(hi)))
            .unwrap_or_default();
        let _ = writeln!(
            o,
            "  {} {} {} ({}) {}%{interval}: {standing}",
            r.variant,
            r.design,
            h.group,
            r.component,
            percent(c.change_pct)
        );
        for (i, s) in of.iter().take(KEYS_SHOWN).enumerate() {
            let rho = s
                .partial_rank_correlation
                .map_or("-".into(), |v| format!("{v:+.2}"));
            let s1 = match (s.first_order_index, s.first_order_index_se) {
                (Some(v), Some(e)) => format!("{v:.2} +- {e:.2}"),
                _ => "-".into(),
            };
            let _ = writeln!(
                o,
                "    {}. {} (PRCC {rho}, S1 {s1}): {}, {}",
                i + 1,
                s.key,
                signed(s.change_at_low_pct, s.low_value),
                signed(s.change_at_high_pct, s.high_value)
            );
        }
    }
    o
}

/// The verdict's lines as JSON, the numbers unrounded: one object per headline line with
/// `variant`, `design`, `group`, `component`, `mode`, `unit`, `equivalent_load`, `seeds`,
/// `change_pct`, `interval_pct` ([low, high] or null below three seeds), `distinguishable`
/// (the interval excludes 0; null without one), `precision_noise_pct` (null in f64) and
/// `resolved` ("f64", "yes" or "not in f32").
pub fn verdict_json(t: &LifetimeTables, baseline: &str) -> serde_json::Value {
    let (rows, weighting) = (&t.rows[..], t.weighting.as_ref());
    let lines: Vec<serde_json::Value> = headline(rows, baseline)
        .iter()
        .map(|h| {
            let r = h.row;
            let c = r.load_change.expect("headline rows have a change");
            serde_json::json!({
                "variant": r.variant,
                "design": r.design,
                "group": h.group,
                "component": r.component,
                "mode": r.mode,
                "unit": r.unit,
                "equivalent_load": r.equivalent_load,
                "seeds": r.seeds,
                "change_pct": c.change_pct,
                "interval_pct": c.interval_pct.map(|(lo, hi)| [lo, hi]),
                "distinguishable": c.distinguishable(),
                "precision_noise_pct": r.precision_noise_pct,
                "resolved": resolved_word(r),
            })
        })
        .collect();
    let life = weighting.map(|w| w.design_life_years);
    let limiting: Vec<serde_json::Value> = limiting(rows)
        .iter()
        .map(|l| {
            serde_json::json!({
                "variant": l.row.variant,
                "design": l.row.design,
                "kind": l.kind,
                "component": l.row.component,
                "mode": l.row.mode,
                "damage": l.row.damage,
                "damage_interval": l.row.damage_ci.map(|(lo, hi)| [lo, hi]),
                "life_years": l.life_years(life).filter(|y| y.is_finite()),
            })
        })
        .collect();
    let unpaired: Vec<serde_json::Value> = pairing_notes(rows, baseline)
        .into_iter()
        .map(|(v, d, n)| serde_json::json!({"variant": v, "design": d, "pairing": n}))
        .collect();
    serde_json::json!({
        "baseline": baseline,
        "limiting": limiting,
        "lines": lines,
        "pairing": unpaired,
        "weighting": weighting,
        "safety": safety_lines(t),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precision_noise_is_the_error_of_the_change_not_of_the_loads() {
        // f32 inflates both designs' loads by the same 1e-4: the change is untouched (no noise);
        // a second component where only the design moves by 2e-5 has a noise of 2e-3 %.
        let key = |d: &str, c: &str| {
            (
                d.to_string(),
                "DT2".to_string(),
                c.to_string(),
                FailureMode::GearRoot,
            )
        };
        let mut s = ShadowLoads::new();
        s.insert(key("LC0", "a"), (1.0001 * 5e4, 5e4));
        s.insert(key("LC1", "a"), (1.0001 * 5.1e4, 5.1e4));
        s.insert(key("LC0", "b"), (3e4, 3e4));
        s.insert(key("LC1", "b"), (1.00002 * 3e4, 3e4));
        let n = precision_noise(&s, "LC0");
        assert_eq!(n.len(), 2);
        assert!(n[&key("LC1", "a")] < 1e-10);
        assert!((n[&key("LC1", "b")] - 2e-3).abs() < 1e-9);
    }

    #[test]
    fn a_constant_factor_is_its_change_with_no_width() {
        // Every seed of the design is 1.07 times its baseline, whatever the seed's own level.
        let base = [(1, 3.0e4), (2, 5.5e4), (3, 4.1e4), (4, 9.0e4)];
        let design: Vec<(u64, f64)> = base.iter().map(|&(s, v)| (s, 1.07 * v)).collect();
        let c = paired_change(&design, &base).unwrap();
        // 1e-9: the log and exp round trip of a ratio, far inside any printed digit.
        assert!((c.change_pct - 7.0).abs() < 1e-9, "{c:?}");
        let (lo, hi) = c.interval_pct.unwrap();
        assert!((lo - 7.0).abs() < 1e-9 && (hi - 7.0).abs() < 1e-9);
        assert_eq!((c.pairs, c.distinguishable()), (4, Some(true)));
    }

    #[test]
    fn per_seed_factors_give_the_t_interval_of_their_logs() {
        // Factors exp(e_s) with e = (0.01, 0.03, -0.01): mean 0.01, sd 0.02, t(0.975, 2) = 4.303,
        // so the change is exp(0.01) - 1 and the interval exp(0.01 +- 4.303 0.02 / sqrt 3) - 1.
        let e = [0.01, 0.03, -0.01];
        let base = [(7, 2.0), (8, 200.0), (9, 0.5)];
        let design: Vec<(u64, f64)> = base
            .iter()
            .zip(e)
            .map(|(&(s, v), e)| (s, v * f64::exp(e)))
            .collect();
        let c = paired_change(&design, &base).unwrap();
        let half = 4.303 * 0.02 / 3f64.sqrt();
        assert!((c.change_pct - 100.0 * 0.01f64.exp_m1()).abs() < 1e-9);
        let (lo, hi) = c.interval_pct.unwrap();
        assert!((lo - 100.0 * (0.01 - half).exp_m1()).abs() < 1e-9);
        assert!((hi - 100.0 * (0.01 + half).exp_m1()).abs() < 1e-9);
        // The interval straddles zero: not distinguishable from no change.
        assert_eq!(c.distinguishable(), Some(false));
    }

    #[test]
    fn a_large_spread_never_gives_a_change_below_minus_100_percent() {
        let base = [(1, 1.0), (2, 1.0), (3, 1.0)];
        let design = [(1, 1e-3), (2, 10.0), (3, 1.0)];
        let (lo, hi) = paired_change(&design, &base).unwrap().interval_pct.unwrap();
        assert!(lo > -100.0 && hi > lo, "{lo} {hi}");
    }

    #[test]
    fn two_seeds_give_no_interval_and_unpaired_seeds_are_left_out() {
        let base = [(1, 1.0), (2, 2.0)];
        let design = [(1, 1.5), (2, 3.0), (3, 9.0)];
        let c = paired_change(&design, &base).unwrap();
        assert_eq!((c.pairs, c.interval_pct), (2, None));
        assert!((c.change_pct - 50.0).abs() < 1e-9);
        assert_eq!(positive_mean_interval(&[1.0, 2.0]).1, None);
    }

    #[test]
    fn the_interval_of_a_positive_mean_is_positive_and_the_delta_method() {
        // mean 2, sd 1, n 3: half width on the log scale t cv / sqrt n = 4.303 0.5 / sqrt 3,
        // wider than the mean, so a linear interval would go negative; this one does not.
        let (mean, ci) = positive_mean_interval(&[1.0, 2.0, 3.0]);
        let h = 4.303 * 0.5 / 3f64.sqrt();
        let (lo, hi) = ci.unwrap();
        assert_eq!(mean, 2.0);
        assert!((lo - 2.0 * (-h).exp()).abs() < 1e-12 && (hi - 2.0 * h.exp()).abs() < 1e-12);
        assert!(lo > 0.0);
    }
}
