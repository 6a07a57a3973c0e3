//! Rainflow counting against ASTM E1049-85's worked example, brute force and closed forms, and
//! the damage-equivalent load of its cycles.

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ALL_RESIDUES: [Residue; 3] = [Residue::Half, Residue::Full, Residue::Repeat];

/// ASTM E1049-85's worked example (reference, section 6.1).
const ASTM: [f64; 9] = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];

fn cycle(range: f64, mean: f64, count: f64) -> Cycle {
    Cycle { range, mean, count }
}

/// Cycles as a multiset: order is not part of the contract.
fn sorted(mut cycles: Vec<Cycle>) -> Vec<Cycle> {
    cycles.sort_by(|a, b| by_range_then_mean(a, b).then(a.count.total_cmp(&b.count)));
    cycles
}

/// (range, total count), range ascending: the shape of the published tables.
fn counts_by_range(cycles: &[Cycle]) -> Vec<(f64, f64)> {
    let mut table: Vec<(f64, f64)> = Vec::new();
    for c in sorted(cycles.to_vec()) {
        match table.last_mut() {
            Some((range, count)) if *range == c.range => *count += c.count,
            _ => table.push((c.range, c.count)),
        }
    }
    table
}

fn assert_rel(actual: f64, expected: f64, tolerance: f64, what: &str) {
    let error = ((actual - expected) / expected).abs();
    assert!(
        error <= tolerance,
        "{what}: {actual} vs {expected} (relative error {error:e} > {tolerance:e})"
    );
}

// ----- brute-force reference: a different algorithm, written for clarity, not speed -----

fn brute_cycle(a: f64, b: f64, count: f64) -> Cycle {
    Cycle {
        range: (a - b).abs(),
        mean: (a + b) / 2.0,
        count,
    }
}

/// Reversals by looking at both neighbours of every sample once the plateaus are merged.
fn brute_reversals(series: &[f64]) -> Vec<f64> {
    let mut distinct: Vec<f64> = Vec::new();
    for &x in series {
        if distinct.last() != Some(&x) {
            distinct.push(x);
        }
    }
    let n = distinct.len();
    (0..n)
        .filter(|&i| {
            i == 0
                || i == n - 1
                || (distinct[i] > distinct[i - 1]) != (distinct[i + 1] > distinct[i])
        })
        .map(|i| distinct[i])
        .collect()
}

/// Repeatedly scans the whole list for an innermost range, one no larger than either
/// neighbour, and takes it out as a full cycle, until none is left. On a ring every range
/// has two neighbours; on a line the end ranges have one and are never taken.
fn brute_take_innermost(points: &mut Vec<f64>, ring: bool) -> Vec<Cycle> {
    let mut cycles = Vec::new();
    'scan: loop {
        let n = points.len();
        if n < 4 {
            return cycles;
        }
        let candidates = if ring { 0..n } else { 1..n - 2 };
        for i in candidates {
            let at = |k: usize| points[k % n];
            let inner = (at(i) - at(i + 1)).abs();
            let before = (at(i + n - 1) - at(i)).abs();
            let after = (at(i + 1) - at(i + 2)).abs();
            if inner <= before && inner <= after {
                cycles.push(brute_cycle(at(i), at(i + 1), 1.0));
                let (low, high) = (i.min((i + 1) % n), i.max((i + 1) % n));
                points.remove(high);
                points.remove(low);
                continue 'scan;
            }
        }
        return cycles;
    }
}

/// The residue closed into a ring: drop points that are no longer reversals once the end
/// joins the start.
fn brute_ring(mut points: Vec<f64>) -> Vec<f64> {
    'clean: while points.len() >= 3 {
        let n = points.len();
        for i in 0..n {
            let (prev, here, next) = (points[(i + n - 1) % n], points[i], points[(i + 1) % n]);
            if here == next || (here > prev) == (next > here) {
                points.remove(i);
                continue 'clean;
            }
        }
        break;
    }
    points
}

fn brute_force(series: &[f64], residue: Residue) -> Vec<Cycle> {
    let mut points = brute_reversals(series);
    let mut cycles = brute_take_innermost(&mut points, false);
    match residue {
        Residue::Half | Residue::Full => {
            let count = if residue == Residue::Half { 0.5 } else { 1.0 };
            for pair in points.windows(2) {
                cycles.push(brute_cycle(pair[0], pair[1], count));
            }
        }
        Residue::Repeat => {
            let mut ring = brute_ring(points);
            cycles.extend(brute_take_innermost(&mut ring, true));
            if let [a, b] = ring[..] {
                cycles.push(brute_cycle(a, b, 1.0));
            }
        }
    }
    cycles
}

// ----- signals -----

/// Seeded test signals of 0..300 samples: white noise (most samples are reversals), a
/// random walk (long residues, deeply nested cycles), and a walk with plateaus.
fn random_series(seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let len = (rng.random::<f64>() * 300.0) as usize;
    let mut level = 0.0;
    let mut series = Vec::with_capacity(2 * len);
    for _ in 0..len {
        match seed % 3 {
            0 => level = rng.random::<f64>(),
            _ => level += rng.random::<f64>() - 0.5,
        }
        series.push(level);
        if seed % 3 == 2 && rng.random::<f64>() < 0.25 {
            series.push(level);
        }
    }
    series
}

/// Five load levels: plateaus, repeated values and tied ranges everywhere.
fn quantised_series(seed: u64, len: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..len)
        .map(|_| (rng.random::<f64>() * 5.0).floor())
        .collect()
}

fn count_in_chunks(
    series: &[f64],
    mut chunk_len: impl FnMut() -> usize,
    residue: Residue,
) -> Vec<Cycle> {
    let mut counter = Rainflow::new();
    let mut rest = series;
    while !rest.is_empty() {
        let (chunk, after) = rest.split_at(chunk_len().min(rest.len()));
        counter.push(chunk);
        rest = after;
    }
    counter.finish(residue)
}

// ----- 1. ASTM E1049-85 example -----

#[test]
fn astm_example_half_cycles_match_published_cycle_list() {
    // Reference 6.1, cycle list (range, mean, count). Tolerance: none; integer loads make
    // every range and mean an exact small binary fraction.
    let expected = vec![
        cycle(3.0, -0.5, 0.5),
        cycle(4.0, -1.0, 0.5),
        cycle(4.0, 1.0, 1.0),
        cycle(8.0, 1.0, 0.5),
        cycle(9.0, 0.5, 0.5),
        cycle(8.0, 0.0, 0.5),
        cycle(6.0, 1.0, 0.5),
    ];
    let cycles = rainflow(&ASTM, Residue::Half);
    assert_eq!(sorted(cycles.clone()), sorted(expected));
    // The published table by range, and its checks: total 4 = (9 reversals - 1) / 2 and
    // the largest range is the peak-to-valley span 5 - (-4).
    assert_eq!(
        counts_by_range(&cycles),
        vec![(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]
    );
}

#[test]
fn astm_example_full_and_repeat_match_published_counts() {
    // Reference 6.1, "other residue conventions" (rfcnt FULLCYCLES and REPEATED). Exact,
    // as above.
    assert_eq!(
        counts_by_range(&rainflow(&ASTM, Residue::Full)),
        vec![(3.0, 1.0), (4.0, 2.0), (6.0, 1.0), (8.0, 2.0), (9.0, 1.0)]
    );
    let repeated = rainflow(&ASTM, Residue::Repeat);
    assert_eq!(
        counts_by_range(&repeated),
        vec![(3.0, 1.0), (4.0, 1.0), (7.0, 1.0), (9.0, 1.0)]
    );
    // The reference gives no means for Repeat; these are the hand-traced pairs
    // (-2, 1), (-1, 3), (4, -3), (5, -4), all closed.
    assert_eq!(
        sorted(repeated),
        vec![
            cycle(3.0, -0.5, 1.0),
            cycle(4.0, 1.0, 1.0),
            cycle(7.0, 0.5, 1.0),
            cycle(9.0, 0.5, 1.0)
        ]
    );
}

#[test]
fn astm_example_dels_match_published_table() {
    // Reference 6.1 DEL table at N_eq = 1, printed to 6 decimals: tolerance 1e-6 absolute
    // covers the printed rounding (5e-7) with room for pow's last-bit error.
    let published = [
        (3.0, 10.303998, 12.854391, 10.516226),
        (4.0, 9.587411, 11.357987, 9.819945),
        (5.0, 9.253257, 10.613107, 9.493728),
        (6.0, 9.072638, 10.177449, 9.316516),
        (8.0, 8.896493, 9.700682, 9.144194),
        (10.0, 8.820004, 9.452872, 9.070649),
        (12.0, 8.784124, 9.306424, 9.035999),
    ];
    let half = rainflow(&ASTM, Residue::Half);
    let full = rainflow(&ASTM, Residue::Full);
    let repeat = rainflow(&ASTM, Residue::Repeat);
    for (m, del_half, del_full, del_repeat) in published {
        for (cycles, expected, name) in [
            (&half, del_half, "half"),
            (&full, del_full, "full"),
            (&repeat, del_repeat, "repeat"),
        ] {
            let del = damage_equivalent_load(cycles, m, 1.0);
            assert!(
                (del - expected).abs() <= 1e-6,
                "{name}, m = {m}: {del} vs {expected}"
            );
        }
    }
    // The published damage sums, exact: powers of small integers times halves.
    let sum = |m: i32| half.iter().map(|c| c.count * c.range.powi(m)).sum::<f64>();
    assert_eq!(sum(3), 1094.0);
    assert_eq!(sum(4), 8449.0);
    // N_eq = 17, ASTM half, m = 3 / 4 / 6; same printed precision.
    for (m, expected) in [(3.0, 4.007339), (4.0, 4.721599), (6.0, 5.657945)] {
        let del = damage_equivalent_load(&half, m, 17.0);
        assert!(
            (del - expected).abs() <= 1e-6,
            "N_eq 17, m = {m}: {del} vs {expected}"
        );
    }
}

#[test]
fn ties_are_counted_by_astm_x_ge_y_rule() {
    // Hand trace of ASTM's rule on 0, 2, 0, 2: each new range equals the one holding the
    // start point, so each is a half cycle there; nothing closes in the middle. Exact.
    let cycles = rainflow(&[0.0, 2.0, 0.0, 2.0], Residue::Half);
    assert_eq!(sorted(cycles), vec![cycle(2.0, 1.0, 0.5); 3]);
    // Read as a loop (0 2 0 2 0 ...) the record is two full cycles.
    let cycles = rainflow(&[0.0, 2.0, 0.0, 2.0], Residue::Repeat);
    assert_eq!(sorted(cycles), vec![cycle(2.0, 1.0, 1.0); 2]);
}

#[test]
fn short_records_give_no_cycles_or_one_range() {
    for residue in ALL_RESIDUES {
        assert!(rainflow(&[], residue).is_empty());
        assert!(rainflow(&[3.0], residue).is_empty());
        assert!(rainflow(&[3.0, 3.0, 3.0], residue).is_empty());
    }
    // One monotone run is one range: half, full, or a loop up and back (one full cycle).
    let ramp = [0.0, 1.0, 1.0, 2.5];
    assert_eq!(rainflow(&ramp, Residue::Half), vec![cycle(2.5, 1.25, 0.5)]);
    assert_eq!(rainflow(&ramp, Residue::Full), vec![cycle(2.5, 1.25, 1.0)]);
    assert_eq!(
        rainflow(&ramp, Residue::Repeat),
        vec![cycle(2.5, 1.25, 1.0)]
    );
}

// ----- 2. sine (reference 6.2) -----

#[test]
fn sampled_sine_half_del_matches_reference() {
    // x = sin(2 pi 0.5 t), t = 0 .. 599.95 s, dt = 0.05 s; 1-Hz DEL (N_eq = T * 1 Hz with
    // T = t_end - t_0), m = 4.
    let series: Vec<f64> = (0..12_000)
        .map(|i| (std::f64::consts::TAU * 0.5 * (i as f64 * 0.05)).sin())
        .collect();
    let del = damage_equivalent_load(&rainflow(&series, Residue::Half), 4.0, 599.95);
    // "Exact ASTM count 1.681193", printed to 7 significant digits: tolerance 1e-6.
    assert!((del - 1.681193).abs() <= 1e-6, "{del}");
    // Analytic 2 A f^(1/m) = 1.681793 for an endless sine; the record's end quarter-periods
    // and T = 599.95 s put the count 0.036 % below it, so 5e-4 relative.
    assert_rel(del, 1.681793, 5e-4, "sampled sine vs analytic");
}

#[test]
fn periodic_sine_gives_k_cycles_of_twice_the_amplitude() {
    let (amplitude, k, per_period) = (3.0, 25, 40);
    for phase in [0.0, std::f64::consts::FRAC_PI_2] {
        // One period computed once and repeated bit for bit, closed by its first sample:
        // exactly k periods, every peak and valley exactly equal.
        let period: Vec<f64> = (0..per_period)
            .map(|j| {
                amplitude * (std::f64::consts::TAU * j as f64 / per_period as f64 + phase).sin()
            })
            .collect();
        let mut series: Vec<f64> = period
            .iter()
            .copied()
            .cycle()
            .take(k * per_period)
            .collect();
        series.push(period[0]);
        let peak = period.iter().copied().fold(f64::MIN, f64::max);
        let valley = period.iter().copied().fold(f64::MAX, f64::min);
        // Independent expectation: k cycles of the period's span. The span is 2A to within
        // sin's rounding (a few ulp), hence 1e-15 relative.
        let span = peak - valley;
        assert_rel(span, 2.0 * amplitude, 1e-15, "span");

        // Repeat closes the record into a loop: exactly k full cycles, wherever the record
        // starts in the period. Exact: every cycle is (peak, valley).
        let repeated = rainflow(&series, Residue::Repeat);
        assert_eq!(
            cycle_table(&repeated),
            vec![(span, (peak + valley) * 0.5, k as f64)]
        );
        // DEL at n_eq = k is the span; 1e-12 relative allows for powf's rounding.
        for m in [3.0, 4.0, 10.0] {
            assert_rel(
                damage_equivalent_load(&repeated, m, k as f64),
                span,
                1e-12,
                "Repeat DEL",
            );
        }
    }

    // Started at a peak, the record is 2k half-periods. The three-point method meets each
    // equal peak as a tie at the start point, so each is a half cycle (Half: k cycles in
    // all) and Full counts each whole (2k: why Repeat exists). Exact counts; DEL 1e-12.
    let period: Vec<f64> = (0..per_period)
        .map(|j| amplitude * (std::f64::consts::TAU * j as f64 / per_period as f64).cos())
        .collect();
    let mut series: Vec<f64> = period
        .iter()
        .copied()
        .cycle()
        .take(k * per_period)
        .collect();
    series.push(period[0]);
    let span = amplitude - period[per_period / 2];
    let half = rainflow(&series, Residue::Half);
    assert_eq!(counts_by_range(&half), vec![(span, k as f64)]);
    assert_rel(
        damage_equivalent_load(&half, 4.0, k as f64),
        span,
        1e-12,
        "Half DEL",
    );
    let full = rainflow(&series, Residue::Full);
    assert_eq!(counts_by_range(&full), vec![(span, 2.0 * k as f64)]);
}

// ----- 3. brute-force reference on random signals -----

#[test]
fn random_series_match_brute_force_reference() {
    // Exact equality: both routes build each cycle from the same two samples with the same
    // arithmetic, and continuous random loads have no tied ranges, on which the
    // three-point method (ties at the start point become halves) and innermost-first
    // extraction would legitimately differ.
    for seed in 0..600 {
        let series = random_series(seed);
        for residue in ALL_RESIDUES {
            let cycles = rainflow(&series, residue);
            assert_eq!(
                sorted(cycles.clone()),
                sorted(brute_force(&series, residue)),
                "seed {seed}, {residue:?}, {} samples",
                series.len()
            );
            // Property: the largest counted range is the record's peak-to-valley span
            // (exact: the cycle is built from those two samples).
            let span = series.iter().copied().fold(f64::MIN, f64::max)
                - series.iter().copied().fold(f64::MAX, f64::min);
            let largest = cycles.iter().map(|c| c.range).fold(0.0, f64::max);
            if series.len() > 1 {
                assert_eq!(largest, span, "seed {seed}, {residue:?}");
            }
        }
    }
}

// ----- 4. chunk independence -----

#[test]
fn any_chunking_gives_identical_cycles() {
    // Exact: the counter's state carries every sample the same way whatever the chunking.
    let mut signals: Vec<Vec<f64>> = (0..30).map(random_series).collect();
    signals.extend((0..30).map(|seed| quantised_series(seed, 400)));
    for (i, series) in signals.iter().enumerate() {
        let mut sizes = ChaCha8Rng::seed_from_u64(1000 + i as u64);
        for residue in ALL_RESIDUES {
            let whole = sorted(rainflow(series, residue));
            for fixed in [1, 7, 64] {
                let chunked = count_in_chunks(series, || fixed, residue);
                assert_eq!(
                    sorted(chunked),
                    whole,
                    "signal {i}, chunks of {fixed}, {residue:?}"
                );
            }
            // Random sizes, empty chunks included.
            let chunked =
                count_in_chunks(series, || (sizes.random::<f64>() * 20.0) as usize, residue);
            assert_eq!(
                sorted(chunked),
                whole,
                "signal {i}, random chunks, {residue:?}"
            );
        }
    }
}

#[test]
fn chunk_boundaries_on_plateaus_turning_points_and_repeats() {
    // Plateaus at a peak, at a valley, mid-run and at both ends, and repeated levels: every
    // split into three chunks puts boundaries on each of them. Exact, as above.
    let series = [
        1.0, 1.0, 0.0, 0.0, 2.0, 2.0, 2.0, -1.0, 0.5, 0.5, 1.5, -1.0, -1.0, 3.0, 3.0, 0.0, 2.0,
        -2.0, -2.0, 1.0, 1.0,
    ];
    for residue in ALL_RESIDUES {
        let whole = sorted(rainflow(&series, residue));
        for first in 0..=series.len() {
            for second in first..=series.len() {
                let mut counter = Rainflow::new();
                counter.push(&series[..first]);
                counter.push(&series[first..second]);
                counter.push(&series[second..]);
                assert_eq!(
                    sorted(counter.finish(residue)),
                    whole,
                    "{first} {second} {residue:?}"
                );
            }
        }
    }
}

#[test]
fn open_stack_stays_small_on_a_long_bounded_signal() {
    // White noise in [0, 1): the residue holds only reversals whose ranges widen then
    // narrow, a few dozen for 2e5 samples (37..46 in a prototype over five seeds); 100 is
    // loose but fails at once if the series, or any fixed share of it, were kept.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut counter = Rainflow::new();
    let mut largest_state = 0;
    for _ in 0..200 {
        let chunk: Vec<f64> = (0..1000).map(|_| rng.random::<f64>()).collect();
        counter.push(&chunk);
        largest_state = largest_state.max(counter.held_reversals());
    }
    assert!(largest_state < 100, "{largest_state} points held");
}

// ----- non-finite input -----

#[test]
fn try_push_refuses_a_non_finite_chunk_and_keeps_the_count() {
    let series = random_series(4);
    let (before, after) = series.split_at(series.len() / 2);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut counter = Rainflow::new();
        counter.push(before);
        let refused = counter.try_push(&[0.25, bad, 0.75]).unwrap_err();
        assert_eq!(refused.index, 1);
        assert_eq!(refused.value.to_bits(), bad.to_bits());
        // The refused chunk left no trace: exact equality with a count that never saw it.
        counter.push(after);
        assert_eq!(
            sorted(counter.finish(Residue::Half)),
            sorted(rainflow(&series, Residue::Half))
        );
    }
}

#[test]
#[should_panic(expected = "finite loads only")]
fn push_panics_on_nan() {
    Rainflow::new().push(&[0.0, 1.0, f64::NAN, 2.0]);
}

#[test]
#[should_panic(expected = "finite loads only")]
fn rainflow_panics_on_infinity() {
    rainflow(&[0.0, f64::INFINITY], Residue::Half);
}

// ----- 5. DEL -----

#[test]
fn del_hand_examples() {
    // Tolerance 1e-12 relative: powf is not correctly rounded, and the ranges are scaled
    // by the largest before the power; both err by a few ulp.
    // Ranges 1 and 3, one cycle each, m = 2, n_eq = 5: ((1 + 9) / 5)^(1/2) = sqrt 2.
    let cycles = [cycle(1.0, 0.0, 1.0), cycle(3.0, 7.0, 1.0)];
    assert_rel(
        damage_equivalent_load(&cycles, 2.0, 5.0),
        std::f64::consts::SQRT_2,
        1e-12,
        "sqrt 2",
    );
    // Range 2 full and range 4 half, m = 3, n_eq = 2: ((8 + 0.5 * 64) / 2)^(1/3) = 20^(1/3).
    let cycles = [cycle(2.0, -1.0, 1.0), cycle(4.0, 0.0, 0.5)];
    assert_rel(
        damage_equivalent_load(&cycles, 3.0, 2.0),
        2.7144176165949063,
        1e-12,
        "cbrt 20",
    );
    // One cycle of range S counted n_eq times is S, whatever m.
    let cycles = [cycle(5.5, 0.0, 1.0); 8];
    for m in [1.0, 3.0, 4.0, 10.0, 12.0] {
        assert_rel(
            damage_equivalent_load(&cycles, m, 8.0),
            5.5,
            1e-12,
            "constant range",
        );
    }
    assert_eq!(damage_equivalent_load(&[], 4.0, 1.0), 0.0);
    // The second example scaled by 1e40: (4e40)^3 alone would fit, but the point is
    // that S^m is never formed, so the answer is 20^(1/3) * 1e40 for any m.
    let cycles = [cycle(2e40, 0.0, 1.0), cycle(4e40, 0.0, 0.5)];
    assert_rel(
        damage_equivalent_load(&cycles, 3.0, 2.0),
        2.7144176165949063e40,
        1e-12,
        "large loads",
    );
}

#[test]
fn del_scales_linearly_with_the_series() {
    // Scaling a sample rounds once, so each range moves by a few ulp and the DEL by as
    // much plus powf's error: 1e-12 relative. Negative scales swap peaks and valleys; the
    // counting is symmetric, and the DEL scales by |c|.
    for seed in [1, 2, 5, 8] {
        let series = random_series(seed);
        for residue in ALL_RESIDUES {
            let cycles = rainflow(&series, residue);
            for c in [2.5, -0.75, 1e6] {
                let scaled: Vec<f64> = series.iter().map(|x| c * x).collect();
                let scaled_cycles = rainflow(&scaled, residue);
                for m in [3.0, 4.0, 10.0] {
                    let n_eq = 600.0;
                    assert_rel(
                        damage_equivalent_load(&scaled_cycles, m, n_eq),
                        c.abs() * damage_equivalent_load(&cycles, m, n_eq),
                        1e-12,
                        &format!("seed {seed}, {residue:?}, c = {c}, m = {m}"),
                    );
                }
            }
        }
    }
}

#[test]
fn cycle_table_merges_equal_cycles_sorted_by_range_descending() {
    // Hand-built: two equal (range, mean) pairs merge, equal ranges order by mean. Exact.
    let cycles = [
        cycle(4.0, 1.0, 0.5),
        cycle(9.0, 0.5, 0.5),
        cycle(4.0, -1.0, 0.5),
        cycle(4.0, 1.0, 1.0),
        cycle(3.0, -0.5, 0.5),
    ];
    assert_eq!(
        cycle_table(&cycles),
        vec![
            (9.0, 0.5, 0.5),
            (4.0, -1.0, 0.5),
            (4.0, 1.0, 1.5),
            (3.0, -0.5, 0.5)
        ]
    );
    // The table keeps the damage: the DEL from its rows equals the DEL from the cycles.
    let rows: Vec<Cycle> = cycle_table(&cycles)
        .into_iter()
        .map(|(r, m, n)| cycle(r, m, n))
        .collect();
    assert_rel(
        damage_equivalent_load(&rows, 4.0, 1.0),
        damage_equivalent_load(&cycles, 4.0, 1.0),
        1e-15,
        "table DEL",
    );
}

// ----- damage sums reduced as the cycles close -----

#[test]
fn damage_sums_give_the_kept_cycles_del() {
    // The streamed sum against damage_equivalent_load of every cycle kept: the same terms in the
    // same order, each rounded differently (relative to a power of two instead of the largest
    // range), so the two agree to rounding: 1e-12 relative, the powf of each of up to 600 terms
    // and the root. The counts are the same sums in the same order: exact. Loads at 1e7 with
    // m = 12 (S^m near 1e84) and at 1e-9 check that the scale keeps S^m in range.
    for seed in 0..45 {
        let series = random_series(seed);
        for load in [1.0, 1e7, 1e-9] {
            let scaled: Vec<f64> = series.iter().map(|x| load * x).collect();
            for residue in ALL_RESIDUES {
                let cycles = rainflow(&scaled, residue);
                for m in [3.0, 4.0, 10.0, 12.0] {
                    let mut counter = Rainflow::with_sink(DamageSum::new(m));
                    let mut sizes = ChaCha8Rng::seed_from_u64(seed + 1000);
                    let mut rest = &scaled[..];
                    while !rest.is_empty() {
                        let n = ((sizes.random::<f64>() * 20.0) as usize).min(rest.len());
                        counter.push(&rest[..n]);
                        rest = &rest[n..];
                    }
                    let sum = counter.finish(residue);
                    let what = format!("seed {seed}, load {load:e}, {residue:?}, m = {m}");
                    assert_eq!(
                        sum.cycles(),
                        cycles.iter().map(|c| c.count).sum::<f64>(),
                        "{what}"
                    );
                    let kept = damage_equivalent_load(&cycles, m, 600.0);
                    if kept == 0.0 {
                        assert_eq!(sum.equivalent_load(600.0), 0.0, "{what}");
                    } else {
                        assert_rel(sum.equivalent_load(600.0), kept, 1e-12, &what);
                    }
                }
            }
        }
    }
}

#[test]
fn damage_sum_of_a_long_growing_record_keeps_its_digits() {
    // 2e5 samples of noise whose amplitude grows from 1 to 2e5: the largest range rises all the
    // way, the case in which rescaling at every new largest range would round 1e5 times. With a
    // power-of-two scale it rescales once per binade (18 here) and exactly for whole m, so the
    // bound of 1e-12 holds as for a short record; m = 3.5 rescales inexactly, 18 times.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let series: Vec<f64> = (1..=200_000)
        .map(|k| k as f64 * (rng.random::<f64>() - 0.5))
        .collect();
    let cycles = rainflow(&series, Residue::Half);
    for m in [3.0, 3.5, 12.0] {
        let mut counter = Rainflow::with_sink(DamageSum::new(m));
        for chunk in series.chunks(4096) {
            counter.push(chunk);
        }
        assert_rel(
            counter.finish(Residue::Half).equivalent_load(200.0),
            damage_equivalent_load(&cycles, m, 200.0),
            1e-12,
            &format!("m = {m}"),
        );
    }
    assert_eq!(binade_above(3.0), 4.0);
    assert_eq!(binade_above(4.0), 4.0);
    assert_eq!(binade_above(0.3), 0.5);
}
