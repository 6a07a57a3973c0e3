//! Uncertain inputs: study keys whose values no source gives (the values the shipped studies
//! mark (U)), each with a distribution in `[uncertain]`. Every seed draws one value per key from
//! a stream of its own, labelled by the key and the seed alone, so that adding a key changes
//! neither the wind nor another key's draws; every design and variant of the seed runs with
//! that draw, so that its verdict stays paired. A seed's study is the study with its draws set
//! as `--set` sets a key, and is validated as any study is.

use super::loaded::LoadedStudy;
use super::matrix::stream_seed;
use super::{keys, locate, patch};
use crate::error::{Error, InputError, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub use super::loaded::UncertainKey;
pub use super::schema::Distribution;

/// A truncated distribution narrower than this many standard deviations is refused: its draws
/// would be rejected too often to be worth it, and it is a uniform one in all but name.
const NARROWEST_TRUNCATION_SD: f64 = 0.1;

impl Distribution {
    pub fn name(&self) -> &'static str {
        match self {
            Distribution::Uniform { .. } => "uniform",
            Distribution::Normal { .. } => "normal",
            Distribution::LogNormal { .. } => "log_normal",
            Distribution::Values { .. } => "values",
        }
    }

    /// The ends of the range the verdict reads a change at: the bounds where the distribution
    /// has them, else 2 standard deviations either side of the centre (of ln X for a
    /// log-normal), or the smallest and largest listed value.
    pub fn ends(&self) -> (f64, f64) {
        match *self {
            Distribution::Uniform { low, high } => (low, high),
            Distribution::Normal {
                mean,
                std,
                low,
                high,
            } => (
                low.unwrap_or(mean - 2.0 * std),
                high.unwrap_or(mean + 2.0 * std),
            ),
            Distribution::LogNormal {
                median,
                sigma_ln,
                low,
                high,
            } => (
                low.unwrap_or(median * (-2.0 * sigma_ln).exp()),
                high.unwrap_or(median * (2.0 * sigma_ln).exp()),
            ),
            Distribution::Values { ref values } => (
                values.iter().copied().fold(f64::INFINITY, f64::min),
                values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ),
        }
    }

    /// What is wrong with its parameters, if anything.
    fn fault(&self) -> Option<String> {
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        match *self {
            Distribution::Uniform { low, high } => (!(finite(&[low, high]) && low < high))
                .then(|| format!("a uniform distribution needs finite low < high (low = {low}, high = {high})")),
            Distribution::Normal {
                mean,
                std,
                low,
                high,
            } => {
                if !(finite(&[mean, std]) && std > 0.0) {
                    return Some(format!(
                        "a normal distribution needs a finite mean and std > 0 (mean = {mean}, std = {std})"
                    ));
                }
                truncation_fault(mean, std, low, high, "mean", 1.0)
            }
            Distribution::LogNormal {
                median,
                sigma_ln,
                low,
                high,
            } => {
                if !(finite(&[median, sigma_ln]) && median > 0.0 && sigma_ln > 0.0) {
                    return Some(format!("a log-normal distribution needs median > 0 and sigma_ln > 0 (median = {median}, sigma_ln = {sigma_ln})"));
                }
                if low.is_some_and(|l| !(l > 0.0)) {
                    return Some("a log-normal distribution's `low` must be > 0".into());
                }
                truncation_fault(median.ln(), sigma_ln, low.map(f64::ln), high.map(f64::ln), "median", median)
            }
            Distribution::Values { ref values } => {
                if values.is_empty() || !finite(values) {
                    Some("`values` needs at least one value, every one finite".into())
                } else if values.iter().all(|v| *v == values[0]) {
                    Some("`values` lists one value only: a key with one value is not uncertain".into())
                } else {
                    None
                }
            }
        }
    }

    /// One draw from `rng`.
    fn draw(&self, rng: &mut ChaCha8Rng) -> f64 {
        match *self {
            Distribution::Uniform { low, high } => low + (high - low) * rng.random::<f64>(),
            Distribution::Normal {
                mean,
                std,
                low,
                high,
            } => truncated_normal(rng, mean, std, low, high),
            Distribution::LogNormal {
                median,
                sigma_ln,
                low,
                high,
            } => truncated_normal(
                rng,
                median.ln(),
                sigma_ln,
                low.map(f64::ln),
                high.map(f64::ln),
            )
            .exp(),
            Distribution::Values { ref values } => values[rng.random_range(0..values.len())],
        }
    }

    /// The distribution in words, for `check` and the verdict.
    pub fn describe(&self) -> String {
        let bounds = |low: Option<f64>, high: Option<f64>| match (low, high) {
            (None, None) => String::new(),
            (l, h) => format!(
                " in [{}, {}]",
                l.map_or("-inf".into(), |v| v.to_string()),
                h.map_or("inf".into(), |v| v.to_string())
            ),
        };
        match self {
            Distribution::Uniform { low, high } => format!("uniform {low} to {high}"),
            Distribution::Normal {
                mean,
                std,
                low,
                high,
            } => format!("normal {mean} +- {std}{}", bounds(*low, *high)),
            Distribution::LogNormal {
                median,
                sigma_ln,
                low,
                high,
            } => format!(
                "log-normal median {median}, sigma_ln {sigma_ln}{}",
                bounds(*low, *high)
            ),
            Distribution::Values { values } => format!(
                "one of {}",
                values
                    .iter()
                    .map(|v| v.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }
}

/// A truncation's fault: bounds out of order, a centre outside them, or a window narrower than
/// [`NARROWEST_TRUNCATION_SD`] (all on the scale the normal is drawn on).
fn truncation_fault(
    centre: f64,
    sd: f64,
    low: Option<f64>,
    high: Option<f64>,
    centre_name: &str,
    shown_centre: f64,
) -> Option<String> {
    let (lo, hi) = (
        low.unwrap_or(f64::NEG_INFINITY),
        high.unwrap_or(f64::INFINITY),
    );
    if low.is_some_and(f64::is_nan) || high.is_some_and(f64::is_nan) || !(lo < hi) {
        return Some("its bounds need low < high".into());
    }
    if !(lo <= centre && centre <= hi) {
        return Some(format!(
            "its {centre_name} ({shown_centre}) lies outside its bounds"
        ));
    }
    if hi - lo < NARROWEST_TRUNCATION_SD * sd {
        return Some(format!("its bounds are closer than {NARROWEST_TRUNCATION_SD} standard deviations: give a uniform distribution over them instead"));
    }
    None
}

/// A normal draw kept within [low, high] by rejection: with the centre inside and the window at
/// least 0.1 sd wide, a draw is accepted with a probability of at least 0.04, so the bound on
/// tries is never reached in practice; were it, the centre is returned.
fn truncated_normal(
    rng: &mut ChaCha8Rng,
    mean: f64,
    sd: f64,
    low: Option<f64>,
    high: Option<f64>,
) -> f64 {
    let (lo, hi) = (
        low.unwrap_or(f64::NEG_INFINITY),
        high.unwrap_or(f64::INFINITY),
    );
    for _ in 0..100_000 {
        let z: f64 = rng.sample(rand_distr::StandardNormal);
        let x = mean + sd * z;
        if lo <= x && x <= hi {
            return x;
        }
    }
    mean
}

impl UncertainKey {
    /// The `--set` that gives this key the value `v`.
    fn setting(&self, v: f64) -> (String, String) {
        let value = match &self.element {
            None => toml_float(v),
            Some((i, list)) => {
                let items: Vec<String> = list
                    .iter()
                    .enumerate()
                    .map(|(j, x)| toml_float(if j == *i { v } else { *x }))
                    .collect();
                format!("[{}]", items.join(", "))
            }
        };
        (self.path.clone(), value)
    }

    /// Its value for seed `seed` of a study seeded `study_seed`.
    pub fn draw(&self, study_seed: u64, seed: u64) -> f64 {
        let label = format!("uncertain/{}/seed{seed}", self.key);
        let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(study_seed, &label));
        self.distribution.draw(&mut rng)
    }
}

/// A number as TOML reads it back to the same f64 (Rust's shortest round-trip form, which TOML
/// accepts: `0.05`, `20.0`, `1e-5`).
fn toml_float(v: f64) -> String {
    format!("{v:?}")
}

/// One seed's value of one key: a row of the `draws` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    pub seed: u64,
    pub key: String,
    pub value: f64,
    pub unit: String,
}

/// The study's overrides with seed `seed`'s draws set after them.
pub fn seed_overrides(study: &LoadedStudy, seed: u64) -> (Vec<(String, String)>, Vec<Draw>) {
    let mut overrides = study.overrides.clone();
    let mut draws = vec![];
    for k in &study.uncertain {
        let value = k.draw(study.base.study.seed, seed);
        overrides.push(k.setting(value));
        draws.push(Draw {
            seed,
            key: k.key.clone(),
            value,
            unit: k.unit.clone(),
        });
    }
    (overrides, draws)
}

/// The study's overrides with key `k` set to `v`, the other keys as the study gives them.
pub fn with_value(study: &LoadedStudy, k: &UncertainKey, v: f64) -> Vec<(String, String)> {
    let mut overrides = study.overrides.clone();
    overrides.push(k.setting(v));
    overrides
}

/// The sections an uncertain key may be in: the machine, its control, its loads and how it is
/// rated; not the matrix, the run or its outputs, which shape the cases rather than a model.
const MODEL_SECTIONS: &[&str] = &[
    "turbine",
    "drivetrain",
    "controller",
    "wind",
    "faults",
    "fatigue",
    "guards",
    "rotor_support",
    "platform",
];

/// `[uncertain]` checked against a study validated without it: every key a number of the model
/// that no variant sets, every distribution's parameters sound, and the study valid at both
/// ends of every key's range. `load` loads a study with extra overrides, unchecked for
/// `[uncertain]`.
pub fn checked(
    study: &LoadedStudy,
    load: impl Fn(&[(String, String)]) -> Result<LoadedStudy>,
) -> Result<Vec<UncertainKey>> {
    let mut out = vec![];
    if study.base.uncertain.is_empty() {
        return Ok(out);
    }
    for (name, s) in &study.variants {
        if s.uncertain != study.base.uncertain {
            return Err(study
                .error_at(
                    &format!("variants.{name}.uncertain"),
                    format!("variant `{name}` has its own `[uncertain]` keys"),
                )
                .help("uncertain keys belong to the study: every variant of a seed runs with its draws, so that the variants compare")
                .into());
        }
    }
    let mut table: toml::Table = toml::from_str(&study.text)
        .map_err(|e| InputError::new(&study.label, format!("not valid TOML: {}", e.message())))?;
    for (k, v) in &study.overrides {
        patch::apply_override(&mut table, k, v)?;
    }
    for (key, distribution) in &study.base.uncertain {
        let at = format!("uncertain.\"{key}\"");
        let fail = |message: String, help: String| -> Error {
            locate::at_key(
                InputError::new(&study.label, message).key(&at),
                &study.text,
                &at,
            )
            .help(help)
            .into()
        };
        if let Some(why) = distribution.fault() {
            return Err(fail(
                format!("uncertain key `{key}`: {why}"),
                "see docs/reference.md, [uncertain]".into(),
            ));
        }
        let (path, index) = match key.strip_suffix(']').and_then(|k| k.rsplit_once('[')) {
            Some((p, i)) => match i.parse::<usize>() {
                Ok(i) => (p.to_string(), Some(i)),
                Err(_) => {
                    return Err(fail(
                        format!("uncertain key `{key}`: `[{i}]` is not an element's index"),
                        "an element of a list of numbers is `KEY[i]`, from 0".into(),
                    ))
                }
            },
            None => (key.clone(), None),
        };
        if path.contains(['[', ']']) || path.split('.').any(str::is_empty) {
            return Err(fail(
                format!("uncertain key `{key}` is not a dotted key path"),
                "name list elements by their `name` (drivetrain.stages.hss.pinion_inertia_kgm2) and a list of numbers' element by `[i]` at the end".into(),
            ));
        }
        let section = path.split('.').next().unwrap_or("");
        if !MODEL_SECTIONS.contains(&section) {
            return Err(fail(
                format!("uncertain key `{key}`: `[{section}]` shapes the cases, the run or its outputs, not a model"),
                format!("an uncertain key is a number in one of {}", MODEL_SECTIONS.join(", ")),
            ));
        }
        let (low, high) = distribution.ends();
        let mut probe = table.clone();
        let indexed = patch::apply_override(&mut probe, &path, &toml_float(low)).map_err(|e| {
            fail(
                format!("uncertain key `{key}`: {}", e.message),
                e.help.unwrap_or_default(),
            )
        })?;
        let declared = keys::find(&indexed);
        let wanted = if index.is_some() {
            "list of numbers"
        } else {
            "number"
        };
        let Some(declared) = declared.filter(|d| d.kind == wanted) else {
            let what = declared.map_or("not a key of the study".to_string(), |d| {
                format!("a key of {}", d.kind)
            });
            return Err(fail(
                format!("uncertain key `{key}` is {what}; an uncertain key is a number, or `[i]` of a list of numbers"),
                "see docs/reference.md for the study's keys and their types".into(),
            ));
        };
        let element = match index {
            None => None,
            Some(i) => {
                let list: Option<Vec<f64>> = patch::value_at(&table, &path)
                    .and_then(|v| v.as_array())
                    .and_then(|items| {
                        items
                            .iter()
                            .map(|x| x.as_float().or_else(|| x.as_integer().map(|n| n as f64)))
                            .collect()
                    });
                match list {
                    Some(l) if i < l.len() => Some((i, l)),
                    Some(l) => {
                        return Err(fail(
                            format!("uncertain key `{key}`: `{path}` has {} element(s) in the study", l.len()),
                            format!("an index from 0 to {}", l.len().saturating_sub(1)),
                        ))
                    }
                    None => {
                        return Err(fail(
                            format!("uncertain key `{key}`: the study does not write `{path}` as a list of numbers"),
                            "write the list in the study; its element is then drawn".into(),
                        ))
                    }
                }
            }
        };
        for name in &study.base.matrix.variants {
            if let Some(partial) = study.base.variants.get(name) {
                if patch::sets(partial, &path) {
                    return Err(fail(
                        format!("uncertain key `{key}`: variant `{name}` sets `{path}`, which `[uncertain]` draws alike for every variant"),
                        "keep the key in one of the two: a variant's value is a design choice, an uncertain one an assumption".into(),
                    ));
                }
            }
        }
        let k = UncertainKey {
            key: key.clone(),
            path,
            element,
            unit: declared.unit.to_string(),
            distribution: distribution.clone(),
        };
        for (end, v) in [("low", low), ("high", high)] {
            if let Err(e) = load(&with_value(study, &k, v)) {
                let why = match e {
                    Error::Input(i) => i.message,
                    other => other.to_string(),
                };
                return Err(fail(
                    format!("uncertain key `{key}` at its {end} end ({v}): {why}"),
                    format!(
                        "a range of values the study takes; `{}` allows {}",
                        k.path,
                        declared.allowed_text()
                    ),
                ));
            }
        }
        out.push(k);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draws(d: &Distribution, n: usize) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        (0..n).map(|_| d.draw(&mut rng)).collect()
    }

    fn mean_sd(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
        (m, v.sqrt())
    }

    #[test]
    fn draws_follow_their_distributions() {
        // 200,000 draws: the sample mean's standard error is sd / 447, so 5 of them bound it.
        let n = 200_000;
        let u = draws(
            &Distribution::Uniform {
                low: 2.0,
                high: 5.0,
            },
            n,
        );
        let (m, s) = mean_sd(&u);
        assert!(u.iter().all(|x| (2.0..5.0).contains(x)));
        assert!((m - 3.5).abs() < 5.0 * 3.0 / 12f64.sqrt() / 447.0, "{m}");
        assert!((s - 3.0 / 12f64.sqrt()).abs() < 0.01, "{s}");
        let g = draws(
            &Distribution::Normal {
                mean: 1.0,
                std: 0.2,
                low: None,
                high: None,
            },
            n,
        );
        let (m, s) = mean_sd(&g);
        assert!((m - 1.0).abs() < 5.0 * 0.2 / 447.0 && (s - 0.2).abs() < 0.002);
        // Truncated at the mean: the half-normal's mean is mean + sd sqrt(2 / pi).
        let h = draws(
            &Distribution::Normal {
                mean: 1.0,
                std: 0.2,
                low: Some(1.0),
                high: None,
            },
            n,
        );
        let (m, _) = mean_sd(&h);
        assert!(h.iter().all(|x| *x >= 1.0));
        let expected = 1.0 + 0.2 * (2.0 / std::f64::consts::PI).sqrt();
        assert!((m - expected).abs() < 5.0 * 0.2 / 447.0, "{m} {expected}");
        // Log-normal: ln X normal about ln(median).
        let l = draws(
            &Distribution::LogNormal {
                median: 0.1,
                sigma_ln: 0.3,
                low: None,
                high: None,
            },
            n,
        );
        let ln: Vec<f64> = l.iter().map(|x| x.ln()).collect();
        let (m, s) = mean_sd(&ln);
        assert!((m - 0.1f64.ln()).abs() < 5.0 * 0.3 / 447.0 && (s - 0.3).abs() < 0.003);
        let v = draws(
            &Distribution::Values {
                values: vec![1.0, 2.0, 4.0],
            },
            n,
        );
        for x in [1.0, 2.0, 4.0] {
            // Each a third: binomial standard error sqrt(2/9 / n) = 0.00105.
            let share = v.iter().filter(|y| **y == x).count() as f64 / n as f64;
            assert!((share - 1.0 / 3.0).abs() < 0.006, "{x}: {share}");
        }
    }

    #[test]
    fn ends_and_faults() {
        let n = Distribution::Normal {
            mean: 1.0,
            std: 0.2,
            low: Some(0.7),
            high: None,
        };
        assert_eq!(n.ends(), (0.7, 1.0 + 0.4));
        let l = Distribution::LogNormal {
            median: 2.0,
            sigma_ln: 0.5,
            low: None,
            high: None,
        };
        let (a, b) = l.ends();
        assert!(
            (a - 2.0 / std::f64::consts::E).abs() < 1e-12
                && (b - 2.0 * std::f64::consts::E).abs() < 1e-12
        );
        assert!(Distribution::Uniform {
            low: 1.0,
            high: 1.0
        }
        .fault()
        .is_some());
        assert!(Distribution::Normal {
            mean: 1.0,
            std: 1.0,
            low: Some(1.01),
            high: None
        }
        .fault()
        .unwrap()
        .contains("outside"));
        assert!(Distribution::Normal {
            mean: 1.0,
            std: 1.0,
            low: Some(0.99),
            high: Some(1.01)
        }
        .fault()
        .unwrap()
        .contains("uniform"));
        assert!(Distribution::Values { values: vec![3.0] }.fault().is_some());
    }

    #[test]
    fn a_listed_element_is_set_with_the_rest_of_its_list() {
        let k = UncertainKey {
            key: "drivetrain.stiffness_harmonics[1]".into(),
            path: "drivetrain.stiffness_harmonics".into(),
            element: Some((1, vec![0.1, 0.02, 0.005])),
            unit: "1".into(),
            distribution: Distribution::Uniform {
                low: 0.0,
                high: 0.1,
            },
        };
        assert_eq!(
            k.setting(0.03),
            (
                "drivetrain.stiffness_harmonics".to_string(),
                "[0.1, 0.03, 0.005]".to_string()
            )
        );
        for v in [1e-5, 20.0, -0.5, 1e21, 0.1 + 0.2] {
            let t: toml::Table = toml::from_str(&format!("v = {}", toml_float(v))).unwrap();
            assert_eq!(t["v"].as_float(), Some(v), "{v}");
        }
    }
}
