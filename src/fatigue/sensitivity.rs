//! How much of a verdict's spread over seeds one uncertain input explains: the first-order
//! Sobol index S_i = Var(E[Y | X_i]) / Var(Y) estimated from given data (each seed's drawn
//! value x and its result y, no designed sample), and Spearman's rank correlation for studies
//! with few seeds. The estimators for issue 43's sensitivity table.
//!
//! The index: the seeds sorted by x and split into B groups of (nearly) equal count, E[Y | X]
//! taken as each group's mean; the between-group sum of squares overstates Var(E[Y | X]) by the
//! noise of the group means, so the index is Hays' omega squared, (SS_between - (B - 1)
//! MS_within) / (SS_total + MS_within), which removes that bias to first order. Its error is
//! the spread of the same estimate over bootstrap resamples of the seeds (a fixed stream, so
//! that the table is reproducible).

use super::lifetime_tables::LifetimeTables;
pub use super::lifetime_tables::{SensitivityRow, Standing};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// An estimate with its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub standard_error: f64,
}

/// Hays' omega squared of `y` grouped by `x` into `groups` groups of equal count: the
/// first-order index of x. None for fewer than two seeds per group or a constant y.
pub fn first_order_index(x: &[f64], y: &[f64], groups: usize) -> Option<f64> {
    let n = x.len();
    assert_eq!(n, y.len(), "one result per drawn value");
    if groups < 2 || n < 2 * groups {
        return None;
    }
    let mut order: Vec<usize> = (0..n).collect();
    // Ties in x keep the seeds' order: the grouping is deterministic.
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]).then(a.cmp(&b)));
    let mean = y.iter().sum::<f64>() / n as f64;
    let total: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    if !(total > 0.0) {
        return None;
    }
    let (mut between, mut within) = (0.0, 0.0);
    for g in 0..groups {
        let members = &order[g * n / groups..(g + 1) * n / groups];
        let m = members.iter().map(|&i| y[i]).sum::<f64>() / members.len() as f64;
        between += members.len() as f64 * (m - mean).powi(2);
        within += members.iter().map(|&i| (y[i] - m).powi(2)).sum::<f64>();
    }
    let ms_within = within / (n - groups) as f64;
    Some((between - (groups - 1) as f64 * ms_within) / (total + ms_within))
}

/// The index with its bootstrap standard error over `resamples` resamples of the seeds, drawn
/// from the stream `seed`.
pub fn first_order_index_with_error(
    x: &[f64],
    y: &[f64],
    groups: usize,
    resamples: usize,
    seed: u64,
) -> Option<Estimate> {
    let value = first_order_index(x, y, groups)?;
    let n = x.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut bx, mut by) = (vec![0.0; n], vec![0.0; n]);
    let mut draws = vec![];
    for _ in 0..resamples {
        for k in 0..n {
            let i = rng.random_range(0..n);
            bx[k] = x[i];
            by[k] = y[i];
        }
        if let Some(s) = first_order_index(&bx, &by, groups) {
            draws.push(s);
        }
    }
    if draws.len() < 2 {
        return None;
    }
    let m = draws.iter().sum::<f64>() / draws.len() as f64;
    let var = draws.iter().map(|s| (s - m).powi(2)).sum::<f64>() / (draws.len() - 1) as f64;
    Some(Estimate {
        value,
        standard_error: var.sqrt(),
    })
}

/// Ranks 1..=n, ties sharing their mean rank.
fn ranks(v: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && v[order[j + 1]] == v[order[i]] {
            j += 1;
        }
        let mean_rank = (i + j) as f64 / 2.0 + 1.0;
        for &k in &order[i..=j] {
            r[k] = mean_rank;
        }
        i = j + 1;
    }
    r
}

/// Spearman's rank correlation of x and y: Pearson's correlation of their ranks. None where
/// either is constant.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    assert_eq!(x.len(), y.len(), "one result per drawn value");
    let (rx, ry) = (ranks(x), ranks(y));
    let n = rx.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx).powi(2);
        syy += (b - my).powi(2);
    }
    if !(sxx > 0.0 && syy > 0.0) {
        return None;
    }
    Some(sxy / (sxx * syy).sqrt())
}

/// One uncertain key as the sensitivity table reads it: each seed's value and the ends of its
/// range.
#[derive(Debug, Clone)]
pub struct KeyDraws {
    pub key: String,
    pub unit: String,
    pub ends: (f64, f64),
    /// (seed, value), one per seed.
    pub values: Vec<(u64, f64)>,
    /// The variants whose model the key enters (its ends change their programs, wind, faults
    /// or fatigue settings).
    pub enters: Vec<String>,
}

/// What the sensitivity table is rated from besides the lifetime tables, as draws.parquet's
/// metadata carries it for `aggregate`: per key its unit, the ends of its range and the
/// variants it enters, and the bootstrap's stream.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UncertainMeta {
    pub keys: Vec<UncertainKeyMeta>,
    pub bootstrap_stream: u64,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UncertainKeyMeta {
    pub key: String,
    pub unit: String,
    pub low: f64,
    pub high: f64,
    pub enters: Vec<String>,
}

impl UncertainMeta {
    /// Every paired change of `t` against every key, from the draws of the seeds `t` holds.
    pub fn rate(
        &self,
        t: &LifetimeTables,
        baseline: &str,
        draws: &[crate::scenario::uncertain::Draw],
    ) -> Vec<SensitivityRow> {
        let seeds: std::collections::BTreeSet<u64> =
            t.seeds.iter().flat_map(|b| b.seeds()).collect();
        let keys: Vec<KeyDraws> = self
            .keys
            .iter()
            .map(|k| KeyDraws {
                key: k.key.clone(),
                unit: k.unit.clone(),
                ends: (k.low, k.high),
                values: draws
                    .iter()
                    .filter(|d| d.key == k.key && seeds.contains(&d.seed))
                    .map(|d| (d.seed, d.value))
                    .collect(),
                enters: k.enters.clone(),
            })
            .collect();
        sensitivity_rows(t, baseline, &keys, self.bootstrap_stream)
    }
}

/// Seeds from which the first-order index is the table's ranking; below them the rank
/// correlation ranks the keys (the index's groups hold too few seeds for its bias correction).
pub const SEEDS_FOR_INDEX: usize = 20;

/// Bootstrap resamples of the index's standard error.
const RESAMPLES: usize = 200;

/// The least-squares fit of y on the columns of `x` (one per key, each as long as y) with an
/// intercept, read at column j = v with the other keys at their means: the fitted value and its
/// 95 % half-width (Student's t on n - 1 - keys degrees of freedom). Fitting the keys jointly
/// keeps a key whose draws happen to correlate with an influential key's over few seeds from
/// borrowing its effect. None without a residual degree of freedom or for a singular design.
pub fn fitted_at(x: &[Vec<f64>], y: &[f64], j: usize, v: f64) -> Option<(f64, f64)> {
    let (n, k) = (y.len(), x.len());
    if n < k + 2 {
        return None;
    }
    let my = y.iter().sum::<f64>() / n as f64;
    let means: Vec<f64> = x.iter().map(|c| c.iter().sum::<f64>() / n as f64).collect();
    let xc = nalgebra::DMatrix::from_fn(n, k, |i, c| x[c][i] - means[c]);
    let yc = nalgebra::DVector::from_fn(n, |i, _| y[i] - my);
    let inverse = (xc.transpose() * &xc).try_inverse()?;
    let b = &inverse * xc.transpose() * &yc;
    let residual = &yc - &xc * &b;
    let s2 = residual.norm_squared() / (n - k - 1) as f64;
    let d = v - means[j];
    let var = s2 * (1.0 / n as f64 + d * d * inverse[(j, j)]);
    if !(var >= 0.0) {
        return None;
    }
    Some((my + b[j] * d, super::interval::t975(n - k - 1) * var.sqrt()))
}

/// The residual of y after its least-squares fit on `on` (columns) with an intercept.
fn residual(y: &[f64], on: &[&Vec<f64>]) -> Option<Vec<f64>> {
    let n = y.len();
    let my = y.iter().sum::<f64>() / n as f64;
    let yc = nalgebra::DVector::from_fn(n, |i, _| y[i] - my);
    if on.is_empty() {
        return Some(yc.iter().copied().collect());
    }
    let means: Vec<f64> = on
        .iter()
        .map(|c| c.iter().sum::<f64>() / n as f64)
        .collect();
    let xc = nalgebra::DMatrix::from_fn(n, on.len(), |i, c| on[c][i] - means[c]);
    let b = (xc.transpose() * &xc).try_inverse()? * xc.transpose() * &yc;
    Some((&yc - &xc * b).iter().copied().collect())
}

/// Pearson's correlation; None where either is constant.
fn pearson(a: &[f64], b: &[f64]) -> Option<f64> {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    // Residuals of an exact fit are round-off: below 1e-24 of the data's scale there is no
    // spread to correlate.
    if !(saa > 1e-24 && sbb > 1e-24) {
        return None;
    }
    Some(sab / (saa * sbb).sqrt())
}

/// The partial rank correlation of y with column j given the other columns (PRCC): the
/// correlation of the ranks of y and of x_j, each with its least-squares fit on the other
/// columns' ranks removed. None without a degree of freedom left.
pub fn partial_rank_correlation(x: &[Vec<f64>], y: &[f64], j: usize) -> Option<f64> {
    if y.len() < x.len() + 2 {
        return None;
    }
    let rx: Vec<Vec<f64>> = x.iter().map(|c| ranks(c)).collect();
    let others: Vec<&Vec<f64>> = rx
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != j)
        .map(|(_, c)| c)
        .collect();
    pearson(&residual(&rx[j], &others)?, &residual(&ranks(y), &others)?)
}

/// The groups of the index for n seeds: about sqrt(n), 2 to 10, at least 2 seeds each.
pub fn groups_for(n: usize) -> usize {
    ((n as f64).sqrt().floor() as usize).clamp(2, 10)
}

/// One change's per-seed log-ratios (seed, ln(X_design / X_baseline)) against every key: its
/// sensitivity rows. The first-order index and the rank correlation are each key's own; the
/// partial rank correlation and the changes at a key's ends come from all the keys that enter
/// the variant together. `stream` seeds the bootstrap.
pub fn rows_of(
    head: (&str, &str, &str, super::mode::FailureMode),
    ratios: &[(u64, f64)],
    keys: &[KeyDraws],
    stream: u64,
) -> Vec<SensitivityRow> {
    let (design, variant, component, mode) = head;
    // The seeds every key has a draw for (every key is drawn for every seed of a run).
    let drawn = |k: &KeyDraws, seed: u64| {
        k.values
            .binary_search_by_key(&seed, |p| p.0)
            .ok()
            .map(|at| k.values[at].1)
    };
    let seeds: Vec<(u64, f64)> = ratios
        .iter()
        .copied()
        .filter(|&(seed, _)| keys.iter().all(|k| drawn(k, seed).is_some()))
        .collect();
    let y: Vec<f64> = seeds.iter().map(|p| p.1).collect();
    let columns: Vec<Vec<f64>> = keys
        .iter()
        .map(|k| seeds.iter().filter_map(|&(s, _)| drawn(k, s)).collect())
        .collect();
    let entering: Vec<usize> = (0..keys.len())
        .filter(|&j| keys[j].enters.iter().any(|v| v == variant))
        .collect();
    let joint: Vec<Vec<f64>> = entering.iter().map(|&j| columns[j].clone()).collect();
    let n = y.len();
    let groups = groups_for(n);
    let pct = |(v, h): (f64, f64)| {
        (
            100.0 * v.exp_m1(),
            (100.0 * (v - h).exp_m1(), 100.0 * (v + h).exp_m1()),
        )
    };
    let mut out = vec![];
    for (j, k) in keys.iter().enumerate() {
        let x = &columns[j];
        let index =
            first_order_index_with_error(x, &y, groups, RESAMPLES, stream.wrapping_add(j as u64));
        let (lo, hi) = k.ends;
        let at = entering.iter().position(|&e| e == j);
        let (at_low, at_high, partial) = match at {
            Some(a) => (
                fitted_at(&joint, &y, a, lo),
                fitted_at(&joint, &y, a, hi),
                partial_rank_correlation(&joint, &y, a),
            ),
            None => (None, None, None),
        };
        let standing = match (at, at_low, at_high) {
            (None, ..) => Some(Standing::DoesNotEnter),
            (_, Some((a, ha)), Some((b, hb))) => {
                // The sign an end's interval gives the change, if it excludes zero.
                let sign = |v: f64, h: f64| (v - h > 0.0) as i8 - (v + h < 0.0) as i8;
                Some(match (sign(a, ha), sign(b, hb)) {
                    (0, _) | (_, 0) => Standing::NotDistinctAtAnEnd,
                    (p, q) if p == q => Standing::DistinctOverRange,
                    _ => Standing::ChangesSign,
                })
            }
            _ => None,
        };
        out.push(SensitivityRow {
            design: design.into(),
            variant: variant.into(),
            component: component.into(),
            mode,
            key: k.key.clone(),
            key_unit: k.unit.clone(),
            enters_model: at.is_some(),
            seeds: n,
            first_order_index: index.map(|e| e.value),
            first_order_index_se: index.map(|e| e.standard_error),
            groups,
            rank_correlation: spearman(x, &y),
            partial_rank_correlation: partial,
            low_value: lo,
            high_value: hi,
            change_at_low_pct: at_low.map(pct),
            change_at_high_pct: at_high.map(pct),
            standing,
        });
    }
    out
}

/// The sensitivity rows of every paired change of `t` (each design other than the baseline,
/// every component and mode) against every key: the per-seed log-ratios of the equivalent load
/// that the change's interval comes from, ln(X_design,s / X_baseline,s) over the seeds both
/// have, against each seed's draw.
pub fn sensitivity_rows(
    t: &LifetimeTables,
    baseline: &str,
    keys: &[KeyDraws],
    stream: u64,
) -> Vec<SensitivityRow> {
    let block = |design: &str, variant: &str| {
        t.seeds
            .iter()
            .find(|b| b.design == design && b.variant == variant)
    };
    let mut out = vec![];
    for (i, r) in t.rows.iter().enumerate() {
        if r.design == baseline || r.load_change.is_none() {
            continue;
        }
        let mine = block(&r.design, &r.variant).and_then(|b| b.column(&r.component, r.mode));
        let base = block(baseline, &r.variant).and_then(|b| b.column(&r.component, r.mode));
        let (Some(mine), Some(base)) = (mine, base) else {
            continue;
        };
        let ratios: Vec<(u64, f64)> = mine
            .iter()
            .filter_map(|&(seed, _, v)| {
                let at = base.binary_search_by_key(&seed, |p| p.0).ok()?;
                let b = base[at].2;
                (v > 0.0 && b > 0.0 && v.is_finite() && b.is_finite()).then(|| (seed, (v / b).ln()))
            })
            .collect();
        out.extend(rows_of(
            (&r.design, &r.variant, &r.component, r.mode),
            &ratios,
            keys,
            stream.wrapping_add((i as u64) << 16),
        ));
    }
    out
}

/// How strongly a row ties the change to its key, for ranking: the first-order index from
/// [`SEEDS_FOR_INDEX`] seeds, else |partial rank correlation|; nothing for a key that does not
/// enter the variant.
pub fn influence(r: &SensitivityRow) -> f64 {
    if !r.enters_model {
        f64::NEG_INFINITY
    } else if r.seeds >= SEEDS_FOR_INDEX {
        r.first_order_index.unwrap_or(0.0)
    } else {
        r.partial_rank_correlation.map_or(0.0, f64::abs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| rng.random::<f64>()).collect()
    }

    #[test]
    fn a_result_of_one_key_alone_gives_that_key_an_index_of_one_and_the_other_zero() {
        // y = sin(2 pi x1) + x1: Var(E[y | x1]) = Var(y) = 0.265, and x2 does not enter.
        // Grouping leaves the spread of E[y | x1] inside a group (slope at most 2 pi + 1 over
        // a width of 1/200: a variance of 1.1e-4, 4e-4 of Var(y)), so the estimate sits that
        // much under 1: within 3e-3 (or 3 standard errors if larger); x2's within 3 standard
        // errors of 0, and those under 0.01.
        let n = 4000;
        let (x1, x2) = (uniform(n, 1), uniform(n, 2));
        let y: Vec<f64> = x1
            .iter()
            .map(|x| (2.0 * std::f64::consts::PI * x).sin() + x)
            .collect();
        let s1 = first_order_index_with_error(&x1, &y, 200, 200, 7).unwrap();
        let s2 = first_order_index_with_error(&x2, &y, 200, 200, 8).unwrap();
        assert!(
            s1.standard_error < 0.01 && s2.standard_error < 0.01,
            "{s1:?} {s2:?}"
        );
        assert!(
            (s1.value - 1.0).abs() < 3.0 * s1.standard_error.max(1e-3),
            "{s1:?}"
        );
        assert!(s2.value.abs() < 3.0 * s2.standard_error, "{s2:?}");
    }

    #[test]
    fn a_linear_model_of_two_keys_gets_the_analytic_variance_shares() {
        // y = 2 x1 + x2 with x uniform on [0, 1]: S1 = 4 / 5, S2 = 1 / 5. Grouping x1 into 20
        // groups loses its within-group variance, a share 1 / 20^2 of its own: 0.002 of S1,
        // below the standard errors of about 0.01 that 3 of them are asked to cover.
        let n = 4000;
        let (x1, x2) = (uniform(n, 3), uniform(n, 4));
        let y: Vec<f64> = x1.iter().zip(&x2).map(|(a, b)| 2.0 * a + b).collect();
        let s1 = first_order_index_with_error(&x1, &y, 20, 200, 9).unwrap();
        let s2 = first_order_index_with_error(&x2, &y, 20, 200, 10).unwrap();
        assert!((s1.value - 0.8).abs() < 3.0 * s1.standard_error, "{s1:?}");
        assert!((s2.value - 0.2).abs() < 3.0 * s2.standard_error, "{s2:?}");
        assert!(s1.standard_error < 0.02 && s2.standard_error < 0.02);
    }

    fn key(name: &str, ends: (f64, f64), x: &[f64]) -> KeyDraws {
        KeyDraws {
            key: name.into(),
            unit: "1".into(),
            ends,
            values: x
                .iter()
                .enumerate()
                .map(|(i, v)| (i as u64 + 1, *v))
                .collect(),
            enters: vec!["DT1".into()],
        }
    }

    fn by_seed(y: &[f64]) -> Vec<(u64, f64)> {
        y.iter()
            .enumerate()
            .map(|(i, v)| (i as u64 + 1, *v))
            .collect()
    }

    const HEAD: (&str, &str, &str, crate::fatigue::mode::FailureMode) = (
        "LC1",
        "DT1",
        "hss_pinion",
        crate::fatigue::mode::FailureMode::GearRoot,
    );

    #[test]
    fn the_change_at_a_key_s_ends_is_the_least_squares_fit_there() {
        // y = 0.01 + 0.2 (x - 0.05) exactly: zero residual, so a zero-width interval; read at
        // 0.03 and 0.07: 0.006 and 0.014.
        let x = [0.03, 0.04, 0.05, 0.06, 0.07];
        let y: Vec<f64> = x.iter().map(|v| 0.01 + 0.2 * (v - 0.05)).collect();
        let (a, h) = fitted_at(&[x.to_vec()], &y, 0, 0.03).unwrap();
        assert!((a - 0.006).abs() < 1e-15 && h < 1e-12, "{a} {h}");
        let r = &rows_of(HEAD, &by_seed(&y), &[key("k", (0.03, 0.07), &x)], 1)[0];
        let (lo, (l1, l2)) = r.change_at_low_pct.unwrap();
        assert!((lo - 100.0 * 0.006f64.exp_m1()).abs() < 1e-12 && (l2 - l1).abs() < 1e-9);
        assert_eq!(r.standing, Some(Standing::DistinctOverRange));
        assert_eq!(r.rank_correlation, Some(1.0));
        // A line through zero inside the range changes sign.
        let y2: Vec<f64> = x.iter().map(|v| 0.2 * (v - 0.05)).collect();
        let r = &rows_of(HEAD, &by_seed(&y2), &[key("k", (0.03, 0.07), &x)], 1)[0];
        assert_eq!(r.standing, Some(Standing::ChangesSign));
        // With noise the interval is Student's. By hand for y = [0.1, 0.9, 2.1, 2.9] at
        // x = 0..3: mean x = mean y = 1.5, Sxx = 5, Sxy = 4.8, slope 0.96, fitted at 0:
        // 1.5 - 0.96 x 1.5 = 0.06; residuals [0.04, -0.12, 0.12, -0.04], s^2 = 0.032 / 2,
        // se = sqrt(0.016 (1/4 + 2.25/5)), t(0.975, 2) = 4.303.
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [0.1, 0.9, 2.1, 2.9];
        let (a, h) = fitted_at(&[x.to_vec()], &y, 0, 0.0).unwrap();
        assert!((a - 0.06).abs() < 1e-12, "{a}");
        let se = (0.016f64 * (0.25 + 2.25 / 5.0)).sqrt();
        assert!((h - 4.303 * se).abs() < 1e-12, "{h}");
    }

    #[test]
    fn a_key_whose_draws_follow_an_influential_one_borrows_none_of_its_effect() {
        // y = x1 exactly, and x2's draws are x1's with neighbours swapped: its own rank
        // correlation with y is 0.905 (1 - 6 x 8 / (8 x 63)), but fitted jointly it has no
        // effect (the change at its ends is the mean, with a zero-width interval) and x1's
        // partial rank correlation is 1.
        let x1: Vec<f64> = (1..=8).map(f64::from).collect();
        let x2 = [2.0, 1.0, 4.0, 3.0, 6.0, 5.0, 8.0, 7.0];
        let y = x1.clone();
        let rows = rows_of(
            HEAD,
            &by_seed(&y),
            &[key("x1", (1.0, 8.0), &x1), key("x2", (1.0, 8.0), &x2)],
            1,
        );
        let rho2 = rows[1].rank_correlation.unwrap();
        assert!(
            (rho2 - (1.0 - 6.0 * 8.0 / (8.0 * 63.0))).abs() < 1e-12,
            "{rho2}"
        );
        let mean = 100.0 * 4.5f64.exp_m1();
        for end in [rows[1].change_at_low_pct, rows[1].change_at_high_pct] {
            let (c, (lo, hi)) = end.unwrap();
            assert!(
                (c / mean - 1.0).abs() < 1e-9 && (hi - lo) / mean < 1e-6,
                "{end:?}"
            );
        }
        assert!((rows[0].partial_rank_correlation.unwrap() - 1.0).abs() < 1e-9);
        // A key that does not enter the variant is named so and left out of the fit.
        let mut inert = key("x2", (1.0, 8.0), &x2);
        inert.enters.clear();
        let rows = rows_of(HEAD, &by_seed(&y), &[key("x1", (1.0, 8.0), &x1), inert], 1);
        assert_eq!(rows[1].standing, Some(Standing::DoesNotEnter));
        assert!(rows[1].change_at_low_pct.is_none() && !rows[1].enters_model);
        assert_eq!(influence(&rows[1]), f64::NEG_INFINITY);
    }

    #[test]
    fn spearman_is_one_for_a_monotone_relation_and_takes_ties_by_mean_rank() {
        let x: Vec<f64> = (0..50).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| v.powi(3) - 7.0).collect();
        assert!((spearman(&x, &y).unwrap() - 1.0).abs() < 1e-12);
        let down: Vec<f64> = x.iter().map(|v| (-v).exp()).collect();
        assert!((spearman(&x, &down).unwrap() + 1.0).abs() < 1e-12);
        // By hand: x = [1, 2, 2, 3] ranks [1, 2.5, 2.5, 4]; y = [1, 3, 2, 4] ranks [1, 3, 2, 4];
        // Pearson of the ranks = 4.5 / sqrt(4.5 x 5).
        let r = spearman(&[1.0, 2.0, 2.0, 3.0], &[1.0, 3.0, 2.0, 4.0]).unwrap();
        assert!((r - 4.5 / (4.5f64 * 5.0).sqrt()).abs() < 1e-12, "{r}");
        assert_eq!(spearman(&[1.0, 1.0], &[1.0, 2.0]), None);
    }
}
