//! The lifetime's weighting as the verdict states it and the lifetime table's metadata records
//! it: design life, availability, each design and variant's wind bins with their weights, and
//! the event classes with their counts.

use super::events::Count;

/// Hours in the year of the lifetime table (365.25 days).
pub const HOURS_PER_YEAR: f64 = 8766.0;

/// What lifetime weighting needs of a case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseWeight {
    /// Orders the lifetime table's groups (by their smallest id), whatever order the cases come in.
    pub case_id: String,
    pub design: String,
    pub variant: String,
    pub wind_speed_mps: f64,
    /// The case's turbulence intensity, where the matrix has that axis.
    pub turbulence_intensity: Option<f64>,
    pub seed: u64,
    /// The wind bin's probability; None when the study gives wind speeds without bins.
    pub probability: Option<f64>,
    /// P(the intensity bin | the wind speed), where the matrix has turbulence intensities.
    pub turbulence_probability: Option<f64>,
    /// `none` for normal production; a fault or manoeuvre counts where an event class of the
    /// settings represents it, else it is rated per case only.
    pub fault: String,
}

/// The weighting of the lifetime: design life, availability and each design and variant's
/// bins with their weights, written under the verdict and in the lifetime table's metadata.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Weighting {
    pub design_life_years: f64,
    pub availability: f64,
    /// The statistics window of every case, s.
    pub record_s: f64,
    /// Whether the bins' weights are the site's probabilities (false: equal weights over the
    /// wind speeds, the study giving speeds without bins).
    pub site_probabilities: bool,
    pub groups: Vec<WeightedBins>,
    /// The design load case label of production, where the study gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub production_dlc: Option<String>,
    /// The event classes counted besides production (`[lifetime.events]`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub classes: Vec<ClassWeighting>,
    /// Faults of the run that no event class counts: rated per case in damage/ only.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub per_case_only: Vec<String>,
}

/// An event class as the lifetime counted it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClassWeighting {
    pub name: String,
    pub fault: String,
    pub dlc: Option<String>,
    pub count: Count,
    /// Occurrences or hours over the design life.
    pub over_life: f64,
    /// Its cases per seed in the first design and variant.
    pub cases_per_seed: usize,
}

/// One design and variant's bins: (wind speed m/s, turbulence intensity, weight).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WeightedBins {
    pub design: String,
    pub variant: String,
    pub bins: Vec<(f64, Option<f64>, f64)>,
}

impl Weighting {
    /// The weighting in one or two lines: life, availability and the bins once where every
    /// design and variant has the same, else per design and variant.
    pub fn describe(&self) -> String {
        let bins = |b: &[(f64, Option<f64>, f64)]| {
            let w: Vec<String> = b.iter().map(|x| format!("{:.4}", x.2)).collect();
            format!("{} weighted {}", describe_bins(b), w.join(", "))
        };
        let source = if self.site_probabilities {
            "the site's bin probabilities"
        } else {
            "equal weights: the study lists wind speeds without bins"
        };
        let mut o = format!(
            "Weighting: design life {} years, availability {}, each case's {} s record scaled to its share of the life; ",
            self.design_life_years, self.availability, self.record_s
        );
        let first = self.groups.first().map(|g| &g.bins);
        if self.groups.iter().all(|g| Some(&g.bins) == first) {
            o.push_str(&format!(
                "wind bins {} ({source}).",
                first.map_or("none".into(), |b| bins(b))
            ));
        } else {
            o.push_str(&format!("per design ({source}):"));
            for g in &self.groups {
                o.push_str(&format!(
                    "\n  {} {}: {}",
                    g.variant,
                    g.design,
                    bins(&g.bins)
                ));
            }
        }
        if !self.classes.is_empty() {
            let words: Vec<String> = self
                .classes
                .iter()
                .map(|c| {
                    let n = match c.count {
                        Count::PerYear(n) => format!("{n} a year, {} over the life", c.over_life),
                        Count::PerLife(n) => format!("{n} over the life"),
                        Count::HoursPerYear(h) => {
                            format!("{h} h a year, {} h over the life", c.over_life)
                        }
                    };
                    format!(
                        "{}{} (fault {}): {n}, on {} case{} a seed",
                        c.name,
                        c.dlc
                            .as_ref()
                            .map_or(String::new(), |d| format!(" (DLC {d})")),
                        c.fault,
                        c.cases_per_seed,
                        if c.cases_per_seed == 1 { "" } else { "s" }
                    )
                })
                .collect();
            o.push_str(&format!(
                "\nEvents counted with production{}: {}; each case stands for its share of the occurrences (RUN/lifetime_classes gives each class's damage).",
                self.production_dlc
                    .as_ref()
                    .map_or(String::new(), |d| format!(" (DLC {d})")),
                words.join("; ")
            ));
        }
        if !self.per_case_only.is_empty() {
            o.push_str(&format!(
                "\nNot in the lifetime (no event class counts them; rated per case in damage/): fault {}.",
                self.per_case_only.join(", ")
            ));
        }
        o
    }
}

/// Wind bins as a reader writes them: "8, 11.4 m/s", with intensities where there are some.
pub(super) fn describe_bins(bins: &[(f64, Option<f64>, f64)]) -> String {
    if bins.is_empty() {
        return "none".into();
    }
    let words: Vec<String> = bins
        .iter()
        .map(|b| match b.1 {
            Some(ti) => format!("{} m/s at TI {ti}", b.0),
            None => format!("{}", b.0),
        })
        .collect();
    if bins.iter().any(|b| b.1.is_some()) {
        words.join(", ")
    } else {
        format!("{} m/s", words.join(", "))
    }
}
