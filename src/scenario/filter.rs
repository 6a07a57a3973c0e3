//! `--cases` and `--series`: a filter of the case matrix by axis values and case ids.

use super::cases::{CaseMatrix, CaseSet, Pick, Selector, AXIS_COUNT, CASE_AXES};
use crate::error::{nearest, InputError, Result};

const AXES: &[&str] = &[
    "design",
    "variant",
    "wind_speed_mps",
    "turbulence_intensity",
    "seed",
    "fault",
    "case_id",
];

/// `--cases`/`--series`: comma-separated terms, each `axis=value` or a case id. Terms on the same
/// axis are alternatives; terms on different axes must all hold. `all` selects every case,
/// `none` no case.
#[derive(Debug, Clone, Default)]
pub struct CaseFilter {
    pub all: bool,
    terms: Vec<(String, String)>,
}

impl CaseFilter {
    pub fn all() -> Self {
        CaseFilter {
            all: true,
            terms: vec![],
        }
    }
    pub fn none() -> Self {
        CaseFilter {
            all: false,
            terms: vec![],
        }
    }

    pub fn parse(text: &str, option: &str) -> Result<Self> {
        let text = text.trim();
        if text == "all" {
            return Ok(Self::all());
        }
        if text == "none" || text.is_empty() {
            return Ok(Self::none());
        }
        let mut terms = Vec::new();
        for term in text.split(',').map(str::trim).filter(|t| !t.is_empty()) {
            let (axis, value) = match term.split_once('=') {
                Some((a, v)) => (a.trim().to_string(), v.trim().to_string()),
                None => ("case_id".to_string(), term.to_string()),
            };
            let axis = match axis.as_str() {
                "wind" | "wind_speed" => "wind_speed_mps".to_string(),
                "ti" | "turbulence" => "turbulence_intensity".to_string(),
                _ => axis,
            };
            if !AXES.contains(&axis.as_str()) {
                let mut e = InputError::new(option, format!("`{axis}` is not a case axis"));
                e = match nearest(&axis, AXES.iter().copied()) {
                    Some(n) => e.help(format!("did you mean `{n}`? axes: {}", AXES.join(", "))),
                    None => e.help(format!("axes: {}", AXES.join(", "))),
                };
                return Err(e.into());
            }
            terms.push((axis, value));
        }
        Ok(CaseFilter { all: false, terms })
    }

    /// The filter as a selector of the matrix's cases. Every term must name something in the
    /// matrix, so a typo is not a silent no-op.
    pub fn resolve(&self, matrix: &CaseMatrix, option: &str) -> Result<Selector> {
        if self.all {
            return Ok(Selector::everything(matrix));
        }
        let mut ids = vec![];
        let mut picks: [Option<Vec<u64>>; AXIS_COUNT] = Default::default();
        for (axis, value) in &self.terms {
            if axis == "case_id" {
                match matrix.locate(value) {
                    Some(i) => ids.push(i),
                    None => {
                        let mut e =
                            InputError::new(option, format!("no case has case_id = `{value}`"));
                        e = e.help(format!(
                            "case ids are DESIGN-VARIANT-wsSPEED[-tiINTENSITY]-sSEED[-FAULT], for example `{}`; `drivelanes check SCENARIO` lists the axes",
                            matrix.case_id(0)
                        ));
                        return Err(e.into());
                    }
                }
                continue;
            }
            let found = matrix.positions(axis, value);
            if found.is_empty() {
                let known = matrix.values(axis, 200);
                let mut e = InputError::new(option, format!("no case has {axis} = `{value}`"));
                e = match nearest(value, known.iter().map(String::as_str)) {
                    Some(n) => e.help(format!("did you mean `{n}`?")),
                    None => e.help(format!(
                        "values in this study: {}",
                        truncate_list(&known, matrix.axis_count(axis))
                    )),
                };
                return Err(e.into());
            }
            let a = CASE_AXES
                .iter()
                .position(|x| x == axis)
                .expect("a case axis");
            picks[a].get_or_insert_with(Vec::new).extend(found);
        }
        let product = picks.iter().any(Option::is_some).then(|| {
            std::array::from_fn(|a| match picks[a].take() {
                Some(mut v) => {
                    v.sort_unstable();
                    v.dedup();
                    Pick::Some(v)
                }
                None => Pick::All(matrix.axis_count(CASE_AXES[a])),
            })
        });
        Ok(Selector::new(product, ids))
    }

    /// Checks that every term names a case of `set` (a `--series` term names a case the run
    /// computes).
    pub fn check_within(&self, set: &CaseSet, option: &str, matrix: &CaseMatrix) -> Result<()> {
        for (axis, value) in &self.terms {
            let term = CaseFilter {
                all: false,
                terms: vec![(axis.clone(), value.clone())],
            };
            let sel = term.resolve(matrix, option)?;
            if !set.meets(&sel) {
                return Err(InputError::new(
                    option,
                    format!("no case of the run has {axis} = `{value}`"),
                )
                .help("--series picks among the cases --cases selects")
                .into());
            }
        }
        Ok(())
    }
}

fn truncate_list(v: &[String], all: u64) -> String {
    if all > 12 {
        format!("{}, ... ({all} in all)", v[..12.min(v.len())].join(", "))
    } else {
        v.join(", ")
    }
}
