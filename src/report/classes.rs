//! The life-limiting components' lifetime damage stacked by class as shares of it (production and each event
//! class of `[lifetime.events]`), from lifetime_classes: what share of the life the start-ups,
//! stops and grid faults use.

use super::chart::{colour, Axis, Chart, Key, Mark};
use super::data::RunData;
use super::page::Page;
use crate::fatigue::verdict::{class_shares, limiting, share_words};

pub(super) fn classes(d: &RunData, page: &mut Page) {
    if d.classes.is_empty() {
        return;
    }
    let mut names: Vec<String> = vec![];
    for c in &d.classes {
        if !names.contains(&c.class) {
            names.push(c.class.clone());
        }
    }
    let rows: Vec<_> = d.lifetime.iter().map(|e| e.as_row()).collect();
    let worst = limiting(&rows);
    let mut variants: Vec<&str> = worst.iter().map(|l| l.row.variant.as_str()).collect();
    variants.dedup();
    for v in variants {
        let of: Vec<_> = worst.iter().filter(|l| l.row.variant == v).collect();
        let labels: Vec<String> = of
            .iter()
            .map(|l| {
                let d = l.row.damage.unwrap_or(0.0);
                format!(
                    "{} {} {} (D {d:.2e})",
                    l.row.design, l.row.component, l.row.mode
                )
            })
            .collect();
        let n = of.len();
        let top = of
            .iter()
            .filter_map(|l| l.row.damage)
            .fold(0.0f64, f64::max);
        if top <= 0.0 {
            continue;
        }
        // Shares, not damages, along the bars: the life-limiting gears and bearings differ by
        // many decades, and what the chart answers is which class uses each one's life.
        let x = Axis::linear(
            "share of the component's lifetime damage (%)",
            [0.0, 100.0].into_iter(),
        );
        let mut chart = Chart::new(
            &format!("Lifetime damage by class, variant {v}"),
            (900.0, 90.0 + n as f64 * 34.0),
            x,
            Axis {
                title: String::new(),
                lo: 0.0,
                hi: n.max(1) as f64,
                scale: super::chart::Scale::Linear,
            },
        );
        chart.rows = Some(labels.clone());
        for (i, l) in of.iter().enumerate() {
            let r = l.row;
            let y = n as f64 - i as f64 - 0.5;
            let mut at = 0.0;
            for (k, name) in names.iter().enumerate() {
                let key = [
                    r.design.as_str(),
                    r.variant.as_str(),
                    r.component.as_str(),
                    r.mode.name(),
                ];
                let Some(c) = d
                    .classes
                    .iter()
                    .find(|c| c.class == *name && c.key() == key)
                else {
                    continue;
                };
                let damage = c.damage.unwrap_or(0.0);
                let width = 100.0 * c.damage_share;
                chart.marks.push(Mark::Rect {
                    colour: colour(k).into(),
                    from: (at, y - 0.3),
                    to: (at + width, y + 0.3),
                    title: format!(
                        "{}, {}{}: D = {damage:.3e}, {} of its lifetime damage",
                        labels[i],
                        name,
                        c.dlc
                            .as_ref()
                            .map_or(String::new(), |d| format!(" (DLC {d})")),
                        share_words(c.damage_share)
                    ),
                });
                at += width;
            }
        }
        for (k, name) in names.iter().enumerate() {
            chart
                .legend
                .push((Key::Box(colour(k).into()), name.clone()));
        }
        let shares: Vec<String> = of
            .iter()
            .map(|l| {
                let r = l.row;
                let words = class_shares(
                    r,
                    d.classes
                        .iter()
                        .map(|c| (c.key(), c.class.as_str(), c.damage_share)),
                );
                format!("{} {}: {words}", r.design, r.component)
            })
            .collect();
        page.figure(
            "damage",
            &chart.svg(),
            &format!(
                "The life-limiting components of variant {v} (the most damaged gear root, gear flank and bearing of each design, each with its lifetime damage D), their damage stacked by class as shares of it: production by its wind bins' hours, each event class by its occurrences or hours ([lifetime.events]). Shares: {}. Hover a segment for its damage.",
                shares.join("; ")
            ),
        );
    }
}
