//! What a run reports when it ends: its counts and lifetime tables, and the closing table of the
//! HSS mesh force per variant and design against the baseline design.

use super::prepare::Prepared;
use crate::fatigue::lifetime::LifetimeTables;
use crate::output::layout::RunFolder;
use crate::output::manifest::CaseCounts;

/// One line of the closing table.
#[derive(Debug, Clone)]
pub struct SummaryRow {
    pub variant: String,
    pub design: String,
    pub cases: usize,
    pub mean_n: f64,
    pub std_n: f64,
    pub mean_change_pct: f64,
    pub std_change_pct: f64,
}

pub struct RunSummary {
    pub out: RunFolder,
    pub counts: CaseCounts,
    pub wall_s: f64,
    pub lane_steps: u64,
    pub rows: Vec<SummaryRow>,
    pub baseline: String,
    pub notices: Vec<String>,
    pub lifetime: LifetimeTables,
    /// `--resume` found the run complete and did nothing.
    pub already_complete: bool,
}

impl RunSummary {
    /// What `--resume` of a complete run says: nothing done.
    pub(super) fn already_complete(out: RunFolder, total: usize, wall_s: f64) -> Self {
        RunSummary {
            out,
            counts: CaseCounts {
                total,
                ..Default::default()
            },
            wall_s,
            lane_steps: 0,
            rows: vec![],
            baseline: String::new(),
            notices: vec!["the run is already complete; nothing to resume".into()],
            lifetime: LifetimeTables::default(),
            already_complete: true,
        }
    }

    /// The closing summary of `drivelanes run`: where, how many, how fast, the HSS mesh force
    /// per variant and design, and the verdict.
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let s = self;
        let mut o = String::new();
        let _ = writeln!(o, "results in {}", s.out.describe());
        let _ = writeln!(
            o,
        "cases: {} ok, {} diverged, {} nonphysical, {} failed of {}; {:.1} s wall, {:.3e} lane-steps/s",
        s.counts.ok,
        s.counts.diverged,
        s.counts.nonphysical,
        s.counts.failed,
        s.counts.total,
        s.wall_s,
        s.lane_steps as f64 / s.wall_s.max(1e-9)
    );
        let _ = writeln!(o);
        let shard = s.out.part_index().is_some();
        if shard {
            // A shard's designs ran different subsets of the study: `aggregate` compares them.
            let _ = writeln!(
            o,
            "HSS mesh force (hss_mesh_force_n), mean over this shard's cases (no comparison: `drivelanes aggregate` of every part gives it):"
        );
        } else {
            let _ = writeln!(
            o,
            "HSS mesh force (hss_mesh_force_n), mean over cases, change against {} over the same cells:",
            s.baseline
        );
        }
        // Without the baseline's cases at the same cells there is no change to show; a shard shows
        // none at all.
        let pct = |x: f64, decimals: usize| {
            if x.is_finite() {
                format!("{x:.decimals$}%")
            } else {
                "-".into()
            }
        };
        if shard {
            let _ = writeln!(
                o,
                "{:<8} {:<8} {:>5} {:>14} {:>12}",
                "variant", "design", "cases", "mean [N]", "std [N]"
            );
        } else {
            let _ = writeln!(
                o,
                "{:<8} {:<8} {:>5} {:>14} {:>10} {:>12} {:>10}",
                "variant", "design", "cases", "mean [N]", "d mean", "std [N]", "d std"
            );
        }
        for r in &s.rows {
            if shard {
                let _ = writeln!(
                    o,
                    "{:<8} {:<8} {:>5} {:>14.1} {:>12.2}",
                    r.variant, r.design, r.cases, r.mean_n, r.std_n
                );
                continue;
            }
            let _ = writeln!(
                o,
                "{:<8} {:<8} {:>5} {:>14.1} {:>10} {:>12.2} {:>10}",
                r.variant,
                r.design,
                r.cases,
                r.mean_n,
                pct(r.mean_change_pct, 3),
                r.std_n,
                pct(r.std_change_pct, 2)
            );
        }
        if !shard && s.rows.iter().any(|r| !r.mean_change_pct.is_finite()) {
            let _ = writeln!(
            o,
            "(-: the run has no {} case of that variant at the same winds, seeds and faults, or one of them failed)",
            s.baseline
        );
        }
        o.push_str(&crate::fatigue::verdict::verdict_text(
            &s.lifetime,
            &s.baseline,
        ));
        o
    }

    /// What `drivelanes run --json` prints: the counts, the rate, the HSS table (a change is
    /// null where the run has no baseline case to compare with) and the verdict.
    pub fn to_json(&self) -> serde_json::Value {
        let finite = |x: f64| x.is_finite().then_some(x);
        let hss: Vec<serde_json::Value> = self
            .rows
            .iter()
            .map(|r| {
                serde_json::json!({
                    "variant": r.variant,
                    "design": r.design,
                    "cases": r.cases,
                    "mean_n": r.mean_n,
                    "std_n": r.std_n,
                    "mean_change_pct": finite(r.mean_change_pct),
                    "std_change_pct": finite(r.std_change_pct),
                })
            })
            .collect();
        serde_json::json!({
            "out": self.out.root(),
            "part": self.out.part_index(),
            "already_complete": self.already_complete,
            "cases": self.counts,
            "wall_s": self.wall_s,
            "lane_steps": self.lane_steps,
            "lane_steps_per_s": self.lane_steps as f64 / self.wall_s.max(1e-9),
            "hss_mesh_force_n": hss,
            "verdict": crate::fatigue::verdict::verdict_json(&self.lifetime, &self.baseline),
            "notices": self.notices,
        })
    }
}

/// Per (variant, design): solved cases and the sums of their HSS mesh force's mean and standard
/// deviation, N, added in case order.
#[derive(Default)]
pub(super) struct HssForce(std::collections::BTreeMap<(String, String), (usize, f64, f64)>);

impl HssForce {
    pub(super) fn add(&mut self, records: &[(String, String, f64, f64)]) {
        for (v, d, mean, std) in records {
            let e = self.0.entry((v.clone(), d.clone())).or_default();
            e.0 += 1;
            e.1 += mean;
            e.2 += std;
        }
    }
    /// Mean over cases of the mean and of the standard deviation.
    fn average(&self, variant: &str, design: &str) -> Option<(usize, f64, f64)> {
        self.0
            .get(&(variant.to_string(), design.to_string()))
            .map(|&(n, m, s)| (n, m / n as f64, s / n as f64))
    }
}

/// Per (variant, design): the planned cases and an order-free fingerprint of their cells (wind
/// realisation, turbulence intensity, fault), so that the closing table compares a design with
/// the baseline only where both ran the same cells: a mean over other winds is no change.
#[derive(Default)]
pub(super) struct Cells(std::collections::BTreeMap<(String, String), (usize, u64)>);

impl Cells {
    pub(super) fn add(&mut self, c: &crate::scenario::Case) {
        // splitmix64's finaliser: a sum of well-mixed words is a fingerprint of the multiset,
        // whatever the order the cases come in.
        let mix = |mut z: u64| {
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        let fault = c.fault.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        });
        let ti = c.turbulence_intensity.map_or(0, f64::to_bits);
        let word = mix(c.wind_stream ^ mix(ti ^ mix(fault)));
        let e = self
            .0
            .entry((c.variant.to_string(), c.design.to_string()))
            .or_default();
        e.0 += 1;
        e.1 = e.1.wrapping_add(word);
    }

    fn same(&self, variant: &str, a: &str, b: &str) -> bool {
        let of = |d: &str| self.0.get(&(variant.to_string(), d.to_string()));
        of(a).is_some() && of(a) == of(b)
    }
}

/// Per variant and design: the mean over cases of the HSS mesh force's mean and standard
/// deviation, and their change against the baseline design where both have the same cells and
/// solved all of them (NaN otherwise, and always in a shard, which holds part of the study).
pub(super) fn summarise(
    hss: &HssForce,
    cells: &Cells,
    baseline: &str,
    prep: &Prepared,
    whole: bool,
) -> Vec<SummaryRow> {
    let mut rows = Vec::new();
    for v in &prep.variants {
        for d in &prep.study.base.matrix.designs {
            let Some((cases, mean, std)) = hss.average(&v.name, d) else {
                continue;
            };
            let (bm, bs) = hss
                .average(&v.name, baseline)
                .filter(|b| whole && cells.same(&v.name, d, baseline) && b.0 == cases)
                .map_or((f64::NAN, f64::NAN), |(_, m, s)| (m, s));
            rows.push(SummaryRow {
                variant: v.name.clone(),
                design: d.clone(),
                cases,
                mean_n: mean,
                std_n: std,
                mean_change_pct: 100.0 * (mean / bm - 1.0),
                std_change_pct: 100.0 * (std / bs - 1.0),
            });
        }
    }
    rows
}
