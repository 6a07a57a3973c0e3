//! The report's fleet page, where the run folder has a `fleet` table (`drivelanes fleet`):
//! turbines ranked by the component with the least remaining life, each with a sparkline of the
//! life every component has consumed.

use super::chart::esc;
use super::page::{num_cell, Page};
use crate::error::Result;
use crate::output::read::{number, read_table, text};
use std::collections::HashMap;
use std::fmt::Write;
use std::path::Path;

/// The table lists at most this many turbines (the least remaining life first); the rest are in
/// the fleet table.
const MAX_TURBINES: usize = 200;

struct Component {
    name: String,
    damage: f64,
    years_left: f64,
    years_ci: Option<(f64, f64)>,
}

struct Turbine {
    name: String,
    design: String,
    variant: String,
    hours: f64,
    uncovered_hours: f64,
    years: f64,
    components: Vec<Component>,
}

impl Turbine {
    fn least(&self) -> Option<&Component> {
        self.components
            .iter()
            .min_by(|a, b| a.years_left.total_cmp(&b.years_left))
    }
}

/// The fleet section, or nothing where the run has no fleet table.
pub(super) fn fleet(run: &Path, page: &mut Page) -> Result<()> {
    let dir = run.join("fleet");
    if !dir.exists() {
        return Ok(());
    }
    let t = read_table(&dir)?;
    let mut turbines: Vec<Turbine> = vec![];
    let mut at: HashMap<(String, String, String), usize> = HashMap::new();
    let mut limit = 1.0;
    for (i, r) in t.rows.iter().enumerate() {
        // Shaft DELs have no damage and no years left: they rank nothing.
        let (Some(damage), Some(years_left)) = (
            number(r, "damage", &dir, i)?,
            number(r, "years_to_limit", &dir, i)?,
        ) else {
            continue;
        };
        limit = number(r, "damage_limit", &dir, i)?.unwrap_or(1.0);
        let key = (
            text(r, "turbine", &dir, i)?,
            text(r, "design", &dir, i)?,
            text(r, "variant", &dir, i)?,
        );
        let k = *at.entry(key.clone()).or_insert_with(|| {
            turbines.push(Turbine {
                name: key.0.clone(),
                design: key.1.clone(),
                variant: key.2.clone(),
                hours: 0.0,
                uncovered_hours: 0.0,
                years: 0.0,
                components: vec![],
            });
            turbines.len() - 1
        });
        let tb = &mut turbines[k];
        tb.hours = number(r, "hours", &dir, i)?.unwrap_or(0.0);
        tb.uncovered_hours = number(r, "uncovered_hours", &dir, i)?.unwrap_or(0.0);
        tb.years = number(r, "history_years", &dir, i)?.unwrap_or(0.0);
        let ci = match (
            number(r, "years_to_failure_ci_low", &dir, i)?,
            number(r, "years_to_failure_ci_high", &dir, i)?,
        ) {
            (Some(lo), Some(hi)) if limit == 1.0 => Some((lo, hi)),
            _ => None,
        };
        tb.components.push(Component {
            name: format!(
                "{} {}",
                text(r, "component", &dir, i)?,
                text(r, "mode", &dir, i)?
            ),
            damage,
            years_left,
            years_ci: ci,
        });
    }
    turbines.sort_by(|a, b| {
        let y = |t: &Turbine| t.least().map_or(f64::INFINITY, |c| c.years_left);
        y(a).total_cmp(&y(b)).then(a.name.cmp(&b.name))
    });
    let shown = turbines.len().min(MAX_TURBINES);
    page.push(
        "fleet",
        &format!(
            "<p>{} turbine(s) and design(s) rated from their own wind histories against this run's per-case damage (<code>drivelanes fleet</code>), least remaining life first: the component that reaches D = {limit} soonest at the turbine's recent wind, with the 95 % interval over the run's seeds. Each sparkline is the damage every rated component has consumed to date, one bar per component in the fleet table's order, full height at D = {limit} (red: reached).{}</p>\n",
            turbines.len(),
            if shown < turbines.len() {
                format!(" The first {shown} are shown; every turbine is in RUN/fleet.")
            } else {
                String::new()
            }
        ),
    );
    let mut h = String::from(
        "<div class=\"scroll\"><table class=\"sortable\">\n<thead><tr><th data-num=\"1\">rank</th><th>turbine</th><th>design</th><th>variant</th><th data-num=\"1\">hours</th><th data-num=\"1\">years of history</th><th>limiting component</th><th data-num=\"1\">damage</th><th data-num=\"1\">years left</th><th>95 % interval</th><th>consumed life per component</th></tr></thead>\n<tbody>\n",
    );
    for (rank, t) in turbines.iter().take(shown).enumerate() {
        let Some(c) = t.least() else { continue };
        let years = |y: f64| {
            if y.is_finite() {
                format!("{y:.1}")
            } else {
                "∞".into()
            }
        };
        let hours = if t.uncovered_hours > 0.0 {
            format!("{:.0} (+{:.0} uncovered)", t.hours, t.uncovered_hours)
        } else {
            format!("{:.0}", t.hours)
        };
        let _ = writeln!(
            h,
            "<tr><td class=\"n\" data-value=\"{}\">{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"n\" data-value=\"{}\">{}</td>{}<td>{}</td>{}{}<td>{}</td><td>{}</td></tr>",
            rank + 1,
            rank + 1,
            esc(&t.name),
            esc(&t.design),
            esc(&t.variant),
            t.hours,
            esc(&hours),
            num_cell(Some(t.years), |y| format!("{y:.2}")),
            esc(&c.name),
            num_cell(Some(c.damage), |d| format!("{d:.3e}")),
            num_cell(Some(c.years_left), years),
            c.years_ci
                .map_or("–".into(), |(lo, hi)| format!("[{}, {}]", years(lo), years(hi))),
            sparkline(&t.components, limit)
        );
    }
    h.push_str("</tbody></table></div>\n");
    page.push("fleet", &h);
    Ok(())
}

/// One bar per component, its height the damage consumed over the limit (capped at one).
fn sparkline(components: &[Component], limit: f64) -> String {
    let (w, hgt) = (3.0, 18.0);
    let mut s = format!(
        "<svg width=\"{}\" height=\"{hgt}\" viewBox=\"0 0 {} {hgt}\" role=\"img\"><title>consumed life per component</title>",
        components.len() as f64 * w,
        components.len() as f64 * w
    );
    for (i, c) in components.iter().enumerate() {
        let f = (c.damage / limit).clamp(0.0, 1.0);
        let bar = (f * hgt).max(0.5);
        let colour = if f >= 1.0 { "#c0392b" } else { "#4a7ab0" };
        let _ = write!(
            s,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{bar}\" fill=\"{colour}\"><title>{}: {:.3e}</title></rect>",
            i as f64 * w,
            hgt - bar,
            w - 0.5,
            esc(&c.name),
            c.damage
        );
    }
    s.push_str("</svg>");
    s
}
