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
