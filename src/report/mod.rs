//! `drivelanes report`: one self-contained HTML page (inline SVG and CSS; a few lines of script
//! only make the damage table sortable) drawn from a finished run folder, for people rather
//! than analytics tools. It leads with the answer, the design verdict, and then shows the
//! detail. Every figure is computed from the run's own Parquet tables, so the page says nothing
//! the tables do not.

pub mod chart;
mod classes;
pub mod data;
mod fleet_page;
mod page;
pub mod plots;
mod series;
mod uncertain;

use crate::error::{Error, Result};
use data::RunData;
pub use page::SECTIONS;
use page::{num_cell, Page};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// At most this many load-duration panels: those whose designs differ most.
const MAX_LDD_PANELS: usize = 9;
/// Damage below this share of a chart's largest is left out of it (and named below it): a log
/// axis over sixty decades shows nothing.
const DAMAGE_RANGE: f64 = 1e-9;

pub struct Report {
    pub path: PathBuf,
    pub bytes: usize,
    pub figures: usize,
}

impl std::fmt::Display for Report {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "report: {} ({} figures, {:.0} kB)",
            self.path.display(),
            self.figures,
            self.bytes as f64 / 1e3
        )
    }
}

/// Writes the report of run folder `run` to `out` (default `run/report.html`), through a
/// temporary file so that a report is whole or absent.
pub fn report(run: &Path, out: Option<&Path>) -> Result<Report> {
    let data = data::load(run)?;
    let mut page = Page::default();
    verdict(&data, &mut page);
    summary(&data, &mut page);
    damage(&data, &mut page)?;
    load_duration(&data, &mut page)?;
    series::series(&data, &mut page)?;
    uncertain::uncertain(&data, &mut page)?;
    campbell(&data, &mut page)?;
    wind(&data, &mut page)?;
    fleet_page::fleet(run, &mut page)?;
    let html = page.html(&data);
    let path = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| run.join("report.html"));
    let tmp = path.with_extension("html.partial");
    std::fs::write(&tmp, &html).map_err(|e| Error::output(&tmp, e))?;
    std::fs::rename(&tmp, &path).map_err(|e| Error::output(&path, e))?;
    Ok(Report {
        path,
        bytes: html.len(),
        figures: page.figures,
    })
}

pub use chart::esc;

fn summary(d: &RunData, page: &mut Page) {
    let m0 = &d.manifests[0];
    let s = |v: &serde_json::Value, k: &str| v[k].as_str().unwrap_or("").to_string();
    let mut statuses: BTreeMap<&str, usize> = BTreeMap::new();
    for c in &d.cases {
        *statuses.entry(c.status.as_str()).or_default() += 1;
    }
    let join = |f: &dyn Fn(&serde_json::Value) -> String| {
        let mut v: Vec<String> = d
            .manifests
            .iter()
            .map(f)
            .filter(|x| !x.is_empty())
            .collect();
        v.sort();
        v.dedup();
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    let wall: f64 = d
        .manifests
        .iter()
        .filter_map(|m| m["wall_s"].as_f64())
        .sum();
    let steps: f64 = d
        .manifests
        .iter()
        .filter_map(|m| m["lane_steps"].as_f64())
        .sum();
    let items: Vec<(&str, String)> = vec![
        ("study", s(m0, "study")),
        ("scenario", s(m0, "scenario")),
        ("scenario SHA-256", s(m0, "scenario_sha256")),
        (
            "overrides",
            join(&|m| {
                m["overrides"]
                    .as_array()
                    .map(|a| {
                        a.iter()
                            .filter_map(|x| x.as_str())
                            .collect::<Vec<_>>()
                            .join(" ")
                    })
                    .unwrap_or_default()
            }),
        ),
        ("cases", {
            let parts: Vec<String> = statuses.iter().map(|(k, n)| format!("{n} {k}")).collect();
            format!("{} in all: {}", d.cases.len(), parts.join(", "))
        }),
        ("parts", d.folders.len().to_string()),
        ("backend", join(&|m| s(m, "backend"))),
        (
            "adapter",
            join(&|m| m["adapter"]["name"].as_str().unwrap_or("").to_string()),
        ),
        ("precision", join(&|m| s(m, "precision"))),
        ("wall time", format!("{wall:.1} s")),
        (
            "lane steps per second",
            format!("{:.3e}", steps / wall.max(1e-9)),
        ),
        ("finished", join(&|m| s(m, "finished_utc"))),
        ("drivelanes", join(&|m| s(m, "version"))),
    ];
    let mut h = String::from("<dl>\n");
    for (k, v) in items {
        let _ = writeln!(h, "<dt>{}</dt><dd>{}</dd>", esc(k), esc(&v));
    }
    h.push_str("</dl>\n");
    page.push("summary", &h);
}

pub fn format_damage(x: f64) -> String {
    format!("{x:.4e}")
}

pub fn format_change(x: f64) -> String {
    format!("{x:+.2}")
}

fn designs_in_order(d: &RunData) -> Vec<String> {
    let mut designs: Vec<String> = d.lifetime.iter().map(|r| r.design.clone()).collect();
    designs.sort();
    designs.dedup();
    // The baseline first.
    designs.sort_by_key(|x| *x != d.baseline);
    designs
}

/// The answer first: per variant and design, the paired change of each component group's
/// lifetime equivalent load against the baseline (the lines the run's own summary prints), as a
/// table and as one chart per variant.
fn verdict(d: &RunData, page: &mut Page) {
    use crate::fatigue::verdict::{headline, percent, MIN_SEEDS_FOR_INTERVAL};
    let rows: Vec<crate::fatigue::lifetime::LifetimeRow> =
        d.lifetime.iter().map(|e| e.as_row()).collect();
    let lines = headline(&rows, &d.baseline);
    let ok = d.cases.iter().filter(|c| c.status == "ok").count();
    let m0 = &d.manifests[0];
    let seeds = lines.iter().map(|h| h.row.seeds).min().unwrap_or(0);
    page.push(
        "verdict",
        &format!(
            "<p class=\"lead\">Study <b>{}</b>: {} cases, {ok} ok, in {}. Each design against the baseline <b>{}</b> by the change of its lifetime equivalent loads (T_eq of gears, P_eq of bearings, DEL of shafts), paired over {seeds} seed(s) of common wind.</p>\n",
            esc(m0["study"].as_str().unwrap_or("")),
            d.cases.len(),
            esc(m0["precision"].as_str().unwrap_or("")),
            esc(&d.baseline)
        ),
    );
    if lines.is_empty() {
        page.note(
            "verdict",
            "The run has one design only (or no baseline case): there is no change to judge. The damage and the load-duration distributions below are the result.",
        );
        return;
    }
    if seeds < MIN_SEEDS_FOR_INTERVAL {
        page.note(
            "verdict",
            &format!("{seeds} seed(s): no intervals; {MIN_SEEDS_FOR_INTERVAL} seeds give the first 95 % interval of a change, and only an interval that excludes 0 says the change is real."),
        );
    }
    limiting_components(d, &rows, page);
    let mut h = String::from(
        "<div class=\"scroll\"><table id=\"verdict-table\">\n<thead><tr><th>variant</th><th>design</th><th>group</th><th>component</th><th>equivalent load</th><th>change</th><th>95 % interval</th><th>distinct from 0</th><th>resolved</th></tr></thead>\n<tbody>\n",
    );
    for l in &lines {
        let r = l.row;
        let c = r.load_change.expect("headline rows have a change");
        let interval = c.interval_pct.map_or("–".to_string(), |(lo, hi)| {
            format!("[{} %, {} %]", percent(lo), percent(hi))
        });
        let distinct = match c.distinguishable() {
            Some(true) => "yes",
            Some(false) => "no",
            None => "–",
        };
        let resolved = match (r.precision_noise_pct, r.load_change_resolved()) {
            (None, _) => "yes (f64)",
            (Some(_), Some(true)) => "yes",
            _ => "no: within f32 noise",
        };
        let _ = writeln!(
            h,
            "<tr class=\"distinct-{distinct}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"n\" data-value=\"{}\">{:.4e} {}</td><td class=\"n\" data-value=\"{}\">{} %</td><td class=\"n\">{interval}</td><td>{distinct}</td><td>{resolved}</td></tr>",
            esc(&r.variant),
            esc(&r.design),
            esc(&l.group),
            esc(&r.component),
            r.equivalent_load,
            r.equivalent_load,
            esc(&r.unit),
            c.change_pct,
            percent(c.change_pct),
        );
    }
    h.push_str("</tbody>\n</table></div>\n");
    let mut variants: Vec<&str> = lines.iter().map(|l| l.row.variant.as_str()).collect();
    variants.dedup();
    let designs = designs_in_order(d);
    for v in variants {
        let panels: Vec<plots::ChangePanel> = lines
            .iter()
            .filter(|l| l.row.variant == v)
            .map(|l| {
                let c = l.row.load_change.expect("headline rows have a change");
                let k = designs.iter().position(|x| *x == l.row.design).unwrap_or(0);
                let label = format!("{} {} {} ({})", v, l.row.design, l.group, l.row.component);
                let interval = c.interval_pct.map_or(String::new(), |(lo, hi)| {
                    format!(", 95 % interval [{} %, {} %]", percent(lo), percent(hi))
                });
                let distinct = c.distinguishable();
                plots::ChangePanel {
                    title: format!(
                        "{label}: {} %{interval}{}",
                        percent(c.change_pct),
                        if distinct == Some(false) {
                            " (not distinguishable from 0)"
                        } else {
                            ""
                        }
                    ),
                    label,
                    colour: chart::colour(k),
                    change_pct: c.change_pct,
                    interval_pct: c.interval_pct,
                    distinct,
                }
            })
            .collect();
        let svg: String = plots::verdict_panels(&panels)
            .into_iter()
            .zip(&panels)
            .map(|(svg, p)| {
                format!(
                    "<div class=\"verdict-panel\" data-line=\"{}\">{svg}</div>",
                    esc(&p.label)
                )
            })
            .collect();
        page.figure(
            "verdict",
            &svg,
            &format!("Paired change of the lifetime equivalent load of each component group of variant {v} against the baseline design {}, one panel per line of the table, each on its own scale (its axis says where 0 is when it is off the scale): a bar spans the 95 % interval over seeds where there are three or more; grey: the interval includes 0, so the change is not distinguishable from none. Compare sizes by the numbers, not by the panels' lengths. Hover a point for its numbers.", d.baseline),
        );
    }
    // The charts answer at a glance; the table gives the numbers (bold: distinct from none).
    page.push("verdict", &h);
}

/// What limits the life before what changes it: per variant and design the most damaged gear
/// root, flank and bearing, its damage and its life at the study's weighting, which is stated.
fn limiting_components(
    d: &RunData,
    rows: &[crate::fatigue::lifetime::LifetimeRow],
    page: &mut Page,
) {
    use crate::fatigue::verdict::{life_words, limiting};
    let life = d.weighting.as_ref().map(|w| w.design_life_years);
    let worst = limiting(rows);
    if worst.is_empty() {
        return;
    }
    let mut h = String::from(
        "<div class=\"scroll\"><table id=\"limiting-table\">\n<thead><tr><th>variant</th><th>design</th><th>kind</th><th>life-limiting component</th><th>lifetime damage</th><th>95 % interval</th><th>life (years)</th><th></th></tr></thead>\n<tbody>\n",
    );
    for l in &worst {
        let r = l.row;
        let dmg = r.damage.unwrap_or(0.0);
        let years = l.life_years(life);
        let ci = r.damage_ci.map_or("–".to_string(), |(lo, hi)| {
            format!("[{lo:.3e}, {hi:.3e}]")
        });
        let words = if dmg >= 1.0 {
            format!("<b>{}</b>", esc(&life_words(dmg, years, life)))
        } else {
            String::new()
        };
        let (years_value, years) = match years {
            Some(y) => (y.to_string(), format!("{y:.4e}")),
            None => (String::new(), "–".to_string()),
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"n\" data-value=\"{dmg}\">{dmg:.3e}</td><td class=\"n\">{ci}</td><td class=\"n\" data-value=\"{years_value}\">{years}</td><td>{words}</td></tr>",
            esc(&r.variant),
            esc(&r.design),
            l.kind,
            esc(&r.component),
        );
    }
    h.push_str("</tbody>\n</table></div>\n");
    page.push(
        "verdict",
        "<p>What limits the life: the most damaged component of each kind per design, its lifetime Miner damage and its life (design life / damage). Shafts have no S-N curve in the study and are compared by their DELs only.</p>\n",
    );
    page.push("verdict", &h);
    if let Some(w) = &d.weighting {
        page.note("verdict", &esc(&w.describe()));
    }
}

fn damage(d: &RunData, page: &mut Page) -> Result<()> {
    classes::classes(d, page);
    let designs = designs_in_order(d);
    let mut variants: Vec<String> = d.lifetime.iter().map(|r| r.variant.clone()).collect();
    variants.sort();
    variants.dedup();
    for v in &variants {
        let of: Vec<&data::LifetimeEntry> = d
            .lifetime
            .iter()
            .filter(|r| &r.variant == v && r.damage.is_some_and(|x| x > 0.0))
            .collect();
        let top = of.iter().filter_map(|r| r.damage).fold(0.0f64, f64::max);
        if top <= 0.0 {
            page.note(
                "damage",
                &format!("variant {v}: no positive damage to draw"),
            );
            continue;
        }
        let mut rows: Vec<String> = vec![];
        let mut bars = vec![];
        let mut left_out = BTreeSet::new();
        for r in &of {
            let damage = r.damage.expect("filtered");
            let label = format!("{} {}", r.component, r.mode);
            if damage < top * DAMAGE_RANGE {
                left_out.insert(label);
                continue;
            }
            let row = rows.iter().position(|x| *x == label).unwrap_or_else(|| {
                rows.push(label.clone());
                rows.len() - 1
            });
            let ci = r.damage_ci_low.zip(r.damage_ci_high);
            bars.push(plots::DamageBar {
                row,
                series: designs.iter().position(|x| *x == r.design).unwrap_or(0),
                damage,
                ci,
                title: format!(
                    "{} {label}: D = {damage:.3e}{}{}",
                    r.design,
                    ci.map_or(String::new(), |(lo, hi)| format!(
                        ", 95 % interval [{lo:.3e}, {hi:.3e}]"
                    )),
                    r.damage_change_pct
                        .filter(|_| r.design != d.baseline)
                        .map_or(String::new(), |c| format!(
                            ", {c:+.2} % against {}",
                            d.baseline
                        ))
                ),
            });
        }
        left_out.retain(|l| !rows.contains(l));
        let svg = plots::damage_bars(
            &format!("Lifetime damage, variant {v}"),
            &rows,
            &designs,
            &bars,
        );
        page.figure(
            "damage",
            &svg,
            &format!(
                "Lifetime Miner damage per component and failure mode of variant {v}, one bar per design, over the design life; the dashed line D = 1 is where that life is used up. Error bars span the seeds' 95 % interval (three seeds or more); hover a bar for its value and its change against the baseline {}.",
                d.baseline
            ),
        );
        if !left_out.is_empty() {
            let names: Vec<String> = left_out.into_iter().collect();
            page.note(
                "damage",
                &format!(
                    "Variant {v}: {} component modes with damage below {DAMAGE_RANGE:e} of the largest are not drawn: {}.",
                    names.len(),
                    names.join(", ")
                ),
            );
        }
    }
    let mut h = String::from(
        "<div class=\"scroll\"><table class=\"sortable\" id=\"damage-values\">\n<thead><tr><th>design</th><th>variant</th><th>component</th><th>mode</th><th data-num=\"1\">equivalent_load</th><th>unit</th><th data-num=\"1\">load_change_pct</th><th data-num=\"1\">load_change_ci_low_pct</th><th data-num=\"1\">load_change_ci_high_pct</th><th data-num=\"1\">damage</th><th data-num=\"1\">damage_ci_low</th><th data-num=\"1\">damage_ci_high</th><th data-num=\"1\">damage_change_pct</th><th data-num=\"1\">seeds</th><th>note</th></tr></thead>\n<tbody>\n",
    );
    for r in &d.lifetime {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td>{}<td>{}</td>{}{}{}{}{}{}{}{}<td class=\"note\">{}</td></tr>",
            esc(&r.design),
            esc(&r.variant),
            esc(&r.component),
            esc(r.mode.name()),
            num_cell(Some(r.equivalent_load), format_damage),
            esc(&r.unit),
            num_cell(r.load_change_pct, format_change),
            num_cell(r.load_change_ci_low_pct, format_change),
            num_cell(r.load_change_ci_high_pct, format_change),
            num_cell(r.damage, format_damage),
            num_cell(r.damage_ci_low, format_damage),
            num_cell(r.damage_ci_high, format_damage),
            num_cell(r.damage_change_pct, format_change),
            num_cell(Some(r.seeds as f64), |x| format!("{x}")),
            r.note.as_deref().map(esc).unwrap_or_else(|| "–".into()),
        );
    }
    h.push_str("</tbody>\n</table></div>\n");
    // The detail: folded until asked for, so that the figures after it stay in reach.
    page.push(
        "damage-table",
        &format!(
            "<details><summary>Every row of the lifetime table (RUN/lifetime), {} rows</summary>\n<p>Click a heading to sort. Numbers show four significant digits; each cell's <code>data-value</code> holds the exact value.</p>\n{h}</details>\n",
            d.lifetime.len()
        ),
    );
    Ok(())
}

/// Each case's weight in hours of operation per hour: its wind bin's probability (equal bins
/// where the study has none) shared by the cases of the bin in its design and variant.
fn case_weights(d: &RunData) -> BTreeMap<String, (String, f64)> {
    let mut per_bin: BTreeMap<(String, String, u64), usize> = BTreeMap::new();
    let mut bins: BTreeMap<(String, String), BTreeSet<u64>> = BTreeMap::new();
    let ok = d.cases.iter().filter(|c| c.status == "ok");
    for c in ok.clone() {
        let key = (c.design.clone(), c.variant.clone());
        *per_bin
            .entry((key.0.clone(), key.1.clone(), c.wind_speed_mps.to_bits()))
            .or_default() += 1;
        bins.entry(key)
            .or_default()
            .insert(c.wind_speed_mps.to_bits());
    }
    let variants: BTreeSet<&str> = d.cases.iter().map(|c| c.variant.as_str()).collect();
    ok.map(|c| {
        let key = (c.design.clone(), c.variant.clone());
        let p = c.probability.unwrap_or(1.0 / bins[&key].len() as f64);
        let n = per_bin[&(key.0.clone(), key.1.clone(), c.wind_speed_mps.to_bits())];
        let group = if variants.len() > 1 {
            format!("{} / {}", c.design, c.variant)
        } else {
            c.design.clone()
        };
        (c.case_id.clone(), (group, p / n as f64 / c.duration_s))
    })
    .collect()
}

fn load_duration(d: &RunData, page: &mut Page) -> Result<()> {
    let weights = case_weights(d);
    // component -> group -> load bin (upper edge bits) -> revolutions per second of operation
    let mut acc: BTreeMap<(String, String), BTreeMap<String, BTreeMap<u64, f64>>> = BTreeMap::new();
    for r in d
        .ldd
        .iter()
        .filter(|r| r.unit == "N" && r.revolutions > 0.0)
    {
        let Some((group, w)) = weights.get(&r.case_id) else {
            continue;
        };
        *acc.entry((r.component.clone(), r.unit.clone()))
            .or_default()
            .entry(group.clone())
            .or_default()
            .entry(ordered(r.bin_hi))
            .or_default() += w * r.revolutions;
    }
    if acc.is_empty() {
        page.note(
            "ldd",
            "This run has no load-duration distributions of gear meshes or bearings.",
        );
        return Ok(());
    }
    let mut groups: Vec<String> = acc.values().flat_map(|g| g.keys().cloned()).collect();
    groups.sort();
    groups.dedup();
    // The panels that tell designs apart: by how far the groups' cubic-mean loads spread.
    let spread = |by_group: &BTreeMap<String, BTreeMap<u64, f64>>| {
        let eq: Vec<f64> = by_group
            .values()
            .map(|bins| {
                let (mut num, mut den) = (0.0, 0.0);
                for (bits, revs) in bins {
                    let load = from_ordered(*bits);
                    if load.is_finite() {
                        num += revs * load.abs().powi(3);
                        den += revs;
                    }
                }
                (num / den.max(1e-300)).cbrt()
            })
            .collect();
        let (lo, hi) = eq
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        if hi > 0.0 {
            (hi - lo) / hi
        } else {
            0.0
        }
    };
    let mut ranked: Vec<(&(String, String), f64)> =
        acc.iter().map(|(k, g)| (k, spread(g))).collect();
    ranked.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(b.0)));
    // What limits the life comes first whatever its designs do: the most damaged bearing and
    // the mesh of the most damaged gear, of the baseline of each variant.
    let rows: Vec<crate::fatigue::lifetime::LifetimeRow> = d
        .lifetime
        .iter()
        .filter(|e| e.design == d.baseline)
        .map(|e| e.as_row())
        .collect();
    let mut limiting: Vec<String> = vec![];
    for l in crate::fatigue::verdict::limiting(&rows) {
        let name = if l.kind == "bearing" {
            Some(l.row.component.clone())
        } else {
            // A gear's LDD is its mesh's: `hss_pinion` meshes in `hss_mesh`.
            let stage = l.row.component.split('_').next().unwrap_or("");
            acc.keys()
                .map(|k| &k.0)
                .find(|c| c.starts_with(&format!("{stage}_")) && c.ends_with("_mesh"))
                .cloned()
        };
        if let Some(n) = name.filter(|n| !limiting.contains(n)) {
            limiting.push(n);
        }
    }
    ranked.sort_by_key(|r| !limiting.contains(&r.0 .0));
    let pinned = ranked.iter().filter(|r| limiting.contains(&r.0 .0)).count();
    let shown = ranked.len().min(MAX_LDD_PANELS.max(pinned));
    let legend: Vec<(chart::Key, String)> = groups
        .iter()
        .enumerate()
        .map(|(k, g)| (chart::Key::Line(chart::colour(k).into()), g.clone()))
        .collect();
    page.push(
        "ldd",
        &format!(
            "<p>Load against the shaft revolutions at or above it, per hour of operation, cases weighted by their wind bin; one line per design. Drawn: the {shown} of {} components, first the baseline's most damaged ({}), then those whose designs differ most (by the spread of their cubic-mean load); empty load bins are not drawn.</p>\n<div class=\"legend-strip\">{}</div>\n<div class=\"grid\">\n",
            ranked.len(),
            esc(&limiting.join(", ")),
            chart::legend_strip(&legend)
        ),
    );
    for ((component, unit), spread) in ranked.iter().take(shown) {
        let mut lines = vec![];
        for (group, bins) in &acc[&(component.clone(), unit.clone())] {
            let k = groups.iter().position(|g| g == group).unwrap_or(0);
            let mut cum = 0.0;
            let mut pts = vec![];
            // From the highest load down: the revolutions at or above each bin.
            for (bits, revs) in bins.iter().rev() {
                cum += revs * 3600.0;
                let load = from_ordered(*bits);
                if load.is_finite() {
                    pts.push((cum, load));
                }
            }
            lines.push((k, group.clone(), pts));
        }
        let svg = plots::load_duration(component, unit, &lines);
        page.figure(
            "ldd",
            &svg,
            &format!(
                "{component}: designs' cubic-mean loads {:.1} % apart.",
                100.0 * spread
            ),
        );
    }
    page.push("ldd", "</div>\n");
    if ranked.len() > shown {
        let rest: Vec<&str> = ranked[shown..].iter().map(|(k, _)| k.0.as_str()).collect();
        page.note(
            "ldd",
            &format!(
                "Not drawn (designs closer together): {}. Every distribution is in RUN/ldd.",
                rest.join(", ")
            ),
        );
    }
    Ok(())
}

/// f64 keys that sort as the numbers do (for finite values and +inf).
fn ordered(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

fn from_ordered(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

fn campbell(d: &RunData, page: &mut Page) -> Result<()> {
    let Some(m) = &d.modal else {
        page.note("campbell", "No modal analysis in this run folder: `drivelanes run --report` writes one to RUN/modal/, or run `drivelanes modal SCENARIO --out RUN/modal` and then `drivelanes report RUN`.");
        return Ok(());
    };
    for (variant, modes) in &m.modes {
        let lines: Vec<&data::CampbellLine> = m
            .campbell
            .iter()
            .filter(|c| &c.variant == variant)
            .collect();
        let Some(first) = lines.first() else { continue };
        let mut excitations: Vec<plots::CampbellExcitation> = vec![];
        let mut seen = BTreeSet::new();
        for l in &lines {
            if seen.insert(l.excitation.clone()) {
                excitations.push(plots::CampbellExcitation {
                    kind: l.kind.clone(),
                    name: l.excitation.clone(),
                    hz_per_rotor_rpm: l.hz_per_rotor_rpm,
                });
            }
        }
        let crossings: Vec<(f64, f64, bool)> = lines.iter().filter_map(|l| l.crossing).collect();
        let freqs: Vec<f64> = modes.iter().map(|m| m.0).collect();
        let svg = plots::campbell(
            &format!("Campbell diagram, variant {variant}"),
            &excitations,
            &freqs,
            (first.min_rotor_speed_rpm, first.rated_rotor_speed_rpm),
            &crossings,
        );
        let flagged: Vec<String> = lines
            .iter()
            .filter(|l| l.crossing.is_some_and(|c| c.2))
            .map(|l| l.excitation.clone())
            .collect();
        page.figure(
            "campbell",
            &svg,
            &format!(
                "Excitation frequencies of variant {variant} against rotor speed with its natural frequencies; the operating range ({:.1} to {:.1} rpm) is shaded and crossings are circled, filled where within the margin of rated speed ({}).",
                first.min_rotor_speed_rpm,
                first.rated_rotor_speed_rpm,
                if flagged.is_empty() { "none".to_string() } else { flagged.join(", ") }
            ),
        );
    }
    page.note(
        "campbell",
        &format!("From the modal tables in {}.", m.folder.display()),
    );
    Ok(())
}

/// The IEC normal turbulence intensity of the run's scenario, if it can still be loaded and is
/// the scenario the run used.
fn iec_reference_intensity(d: &RunData) -> std::result::Result<f64, String> {
    let m = &d.manifests[0];
    let label = m["scenario"].as_str().unwrap_or("");
    let name = label
        .strip_prefix("<embedded ")
        .and_then(|s| s.strip_suffix('>'))
        .unwrap_or(label);
    let overrides: Vec<(String, String)> = m["overrides"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|x| x.as_str())
                .filter_map(|x| crate::scenario::parse_override(x).ok())
                .collect()
        })
        .unwrap_or_default();
    let loaded = crate::scenario::load(Some(name), &overrides)
        .map_err(|e| format!("the scenario `{name}` cannot be loaded here ({e})"))?;
    if Some(loaded.hash.as_str()) != m["scenario_sha256"].as_str() {
        return Err(format!("the scenario `{name}` has changed since the run"));
    }
    let iec = loaded
        .base
        .wind
        .model
        .iec()
        .ok_or_else(|| "the study's wind model has no IEC turbulence".to_string())?;
    crate::excitation::turbulence::reference_intensity(&iec.turbulence_category)
        .ok_or_else(|| format!("unknown turbulence category {}", iec.turbulence_category))
}

fn wind(d: &RunData, page: &mut Page) -> Result<()> {
    let mut means = vec![];
    let mut tis = vec![];
    for c in d.cases.iter().filter(|c| c.status == "ok") {
        if let Some((mean, std)) = d.stats.get(&(c.case_id.clone(), "wind_speed_mps".into())) {
            means.push((c.wind_speed_mps, *mean));
            if *mean > 0.0 {
                tis.push((c.wind_speed_mps, std / mean));
            }
        }
    }
    if means.is_empty() {
        page.note("wind", "No wind statistics in this run.");
        return Ok(());
    }
    let mut bins: Vec<f64> = means.iter().map(|p| p.0).collect();
    bins.sort_by(f64::total_cmp);
    bins.dedup();
    let svg = plots::wind(
        "Realised mean wind speed",
        "mean wind speed (m/s)",
        &means,
        Some(("bin wind speed", bins.iter().map(|b| (*b, *b)).collect())),
    );
    page.push("wind", "<div class=\"grid grid2\">\n");
    page.figure(
        "wind",
        &svg,
        "Each case's realised mean hub-height wind speed against its bin's speed.",
    );
    let target = iec_reference_intensity(d);
    let line = target.as_ref().ok().map(|i_ref| {
        let (lo, hi) = (bins[0], bins[bins.len() - 1]);
        let pts: Vec<(f64, f64)> = (0..=40)
            .map(|k| lo + (hi - lo) * k as f64 / 40.0)
            .filter(|v| *v > 0.0)
            .map(|v| (v, i_ref * (0.75 * v + 5.6) / v))
            .collect();
        ("IEC 61400-1 NTM target", pts)
    });
    let svg = plots::wind(
        "Realised turbulence intensity",
        "turbulence intensity (1)",
        &tis,
        line,
    );
    page.figure(
        "wind",
        &svg,
        &match &target {
            Ok(i) => format!("Each case's realised turbulence intensity (std / mean of the wind the rotor sees) against the IEC normal turbulence model, I_ref = {i}; rotor-effective wind is smoother than the point target."),
            Err(why) => format!("Each case's realised turbulence intensity; no IEC target drawn: {why}."),
        },
    );
    page.push("wind", "</div>\n");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordered_keys_sort_as_numbers() {
        let xs = [-3.5, -0.0, 0.0, 1e-300, 2.0, 1e300, f64::INFINITY];
        let keys: Vec<u64> = xs.iter().map(|x| ordered(*x)).collect();
        assert!(keys.windows(2).all(|w| w[0] <= w[1]));
        for x in xs {
            assert_eq!(from_ordered(ordered(x)).to_bits(), x.to_bits());
        }
    }
}
