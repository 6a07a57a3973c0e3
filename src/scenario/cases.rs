//! The case matrix enumerated lazily: a case is computed from its index when it is needed, so a
//! study of 10^8 cases costs memory by the batch in flight, not by its size. A selection of it
//! (`--cases`), and a shard of that, are described by their axes and index arithmetic, never by
//! a list of cases.

use super::axes::{SeedAxis, TurbulenceAxis, WindAxis};
use super::loaded::LoadedStudy;
use super::matrix::{bin_probability, site_distribution, stream_seed, Case};
use super::schema::{Seeds, WindDistribution};
use std::ops::Range;
use std::sync::Arc;

/// The six axes in case order, outermost first. A variant is a program, so its cases are one
/// contiguous block of indices and a batch shares as few programs as can be. The seed is outside
/// the wind speed and the turbulence intensity, so that a seed's bins come one after another:
/// the lifetime folds a seed as soon as its last bin is in, and holds sums only for the seeds of
/// the batch in flight. Without `matrix.turbulence_intensities` that axis has one position.
pub const CASE_AXES: [&str; AXIS_COUNT] = [
    "variant",
    "design",
    "seed",
    "wind_speed_mps",
    "turbulence_intensity",
    "fault",
];
pub const AXIS_COUNT: usize = 6;
const VARIANT: usize = 0;
const DESIGN: usize = 1;
const SEED: usize = 2;
const WIND: usize = 3;
const TURBULENCE: usize = 4;
const FAULT: usize = 5;

/// A case's position on each axis.
pub type Coordinates = [u64; AXIS_COUNT];

/// Every case of a study, as index arithmetic over its axes.
#[derive(Debug)]
pub struct CaseMatrix {
    study_seed: u64,
    variants: Vec<Arc<str>>,
    designs: Vec<Arc<str>>,
    winds: WindAxis,
    seeds: SeedAxis,
    turbulence: TurbulenceAxis,
    faults: Vec<Arc<str>>,
    /// The bin width and the lifetime distribution, when the matrix has `wind_bins`.
    bins: Option<(f64, WindDistribution)>,
}

impl CaseMatrix {
    pub fn of(study: &LoadedStudy) -> Self {
        let m = &study.base.matrix;
        let shared = |names: &[String]| names.iter().map(|n| Arc::from(n.as_str())).collect();
        let winds = match &m.wind_bins {
            Some(b) => WindAxis::Bins {
                cut_in_mps: b.cut_in_mps,
                width_mps: b.width_mps,
                count: ((b.cut_out_mps - b.cut_in_mps) / b.width_mps).round() as u64,
            },
            None => WindAxis::Listed(m.wind_speeds_mps.clone()),
        };
        let seeds = match (&m.seeds, m.target_ci_pct) {
            (Seeds::Count(_), Some(_)) => SeedAxis::Count(m.max_seeds_or_default() as u64),
            (Seeds::Count(n), None) => SeedAxis::Count(*n as u64),
            (Seeds::List(v), _) => SeedAxis::Listed(v.clone()),
        };
        CaseMatrix {
            study_seed: study.base.study.seed,
            variants: shared(&m.variants),
            designs: shared(&m.designs),
            winds,
            seeds,
            turbulence: TurbulenceAxis {
                intensities: m.turbulence_intensities.clone(),
                reference_intensity: study
                    .base
                    .wind
                    .model
                    .iec()
                    .and_then(|i| super::iec::reference_intensity(&i.turbulence_category))
                    .unwrap_or(f64::NAN),
            },
            faults: shared(&m.faults),
            bins: m.wind_bins.map(|b| {
                (
                    b.width_mps,
                    site_distribution(&study.base)
                        .expect("validation requires a distribution with wind_bins"),
                )
            }),
        }
    }

    fn axis_len(&self, axis: usize) -> u64 {
        match axis {
            VARIANT => self.variants.len() as u64,
            DESIGN => self.designs.len() as u64,
            WIND => self.winds.len(),
            SEED => self.seeds.len(),
            TURBULENCE => self.turbulence.len(),
            _ => self.faults.len() as u64,
        }
    }

    pub fn len(&self) -> u64 {
        (0..AXIS_COUNT).map(|a| self.axis_len(a)).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn coordinates(&self, mut index: u64) -> Coordinates {
        let mut c = [0; AXIS_COUNT];
        for axis in (0..AXIS_COUNT).rev() {
            let n = self.axis_len(axis);
            c[axis] = index % n;
            index /= n;
        }
        c
    }

    pub fn index(&self, c: &Coordinates) -> u64 {
        (0..AXIS_COUNT).fold(0, |acc, axis| acc * self.axis_len(axis) + c[axis])
    }

    /// The seed a case index runs.
    pub fn seed_of(&self, index: u64) -> u64 {
        self.seeds.at(self.coordinates(index)[SEED])
    }

    /// Whether the case is normal production (no fault or manoeuvre).
    pub fn is_production(&self, index: u64) -> bool {
        &*self.faults[self.coordinates(index)[FAULT] as usize] == "none"
    }

    pub fn wind_at(&self, index: u64) -> f64 {
        self.winds.at(self.coordinates(index)[WIND])
    }

    /// The case of an index: its id, axis values and random streams.
    pub fn case(&self, index: u64) -> Case {
        let c = self.coordinates(index);
        let ws = self.winds.at(c[WIND]);
        let seed = self.seeds.at(c[SEED]);
        let id = self.id_at(&c);
        Case {
            // Without the intensity in it: the cases of one seed and wind speed at different
            // intensities are one realisation scaled, so that a change of turbulence is paired
            // too.
            wind_stream: stream_seed(self.study_seed, &format!("wind/ws{ws}/s{seed}")),
            case_stream: stream_seed(self.study_seed, &format!("case/{id}")),
            id,
            index,
            design: self.designs[c[DESIGN] as usize].clone(),
            variant: self.variants[c[VARIANT] as usize].clone(),
            wind_speed_mps: ws,
            turbulence_intensity: self.turbulence.at(c[TURBULENCE]),
            seed,
            fault: self.faults[c[FAULT] as usize].clone(),
            wind_bin_probability: self.bins.as_ref().map(|(w, d)| bin_probability(d, ws, *w)),
            wind_bin_width_mps: self.bins.as_ref().map(|(w, _)| *w),
            turbulence_probability: self.turbulence.probability(c[TURBULENCE], ws),
        }
    }

    /// `DESIGN-VARIANT-wsSPEED[-tiINTENSITY]-sSEED[-FAULT]`.
    fn id_at(&self, c: &Coordinates) -> String {
        let mut id = format!(
            "{}-{}-ws{}",
            self.designs[c[DESIGN] as usize],
            self.variants[c[VARIANT] as usize],
            self.winds.at(c[WIND]),
        );
        if let Some(ti) = self.turbulence.at(c[TURBULENCE]) {
            id.push_str(&format!("-ti{ti}"));
        }
        id.push_str(&format!("-s{}", self.seeds.at(c[SEED])));
        let fault = &self.faults[c[FAULT] as usize];
        if &**fault != "none" {
            id.push_str(&format!("-{fault}"));
        }
        id
    }

    /// The index of the case with this id, found from the id's parts (never by listing cases).
    pub fn locate(&self, id: &str) -> Option<u64> {
        for (v, variant) in self.variants.iter().enumerate() {
            for (d, design) in self.designs.iter().enumerate() {
                let prefix = format!("{design}-{variant}-ws");
                let Some(rest) = id.strip_prefix(&prefix) else {
                    continue;
                };
                for (f, fault) in self.faults.iter().enumerate() {
                    let middle = if &**fault == "none" {
                        Some(rest)
                    } else {
                        rest.strip_suffix(&format!("-{fault}"))
                    };
                    // `WS[-tiTI]-sSEED`: numbers have no `-s` or `-ti` in them, so the last one
                    // splits.
                    let Some((speed, seed)) = middle.and_then(|m| m.rsplit_once("-s")) else {
                        continue;
                    };
                    let (ws, t) = if self.turbulence.intensities.is_empty() {
                        (speed, Some(0))
                    } else {
                        match speed.rsplit_once("-ti") {
                            Some((ws, ti)) => (ws, self.turbulence.position_of(ti)),
                            None => continue,
                        }
                    };
                    let (Some(w), Some(t), Some(s)) = (
                        self.winds.position_of(ws),
                        t,
                        seed.parse::<u64>()
                            .ok()
                            .filter(|s| s.to_string() == seed)
                            .and_then(|s| self.seeds.position_of(s)),
                    ) else {
                        continue;
                    };
                    let mut c = [0; AXIS_COUNT];
                    (
                        c[VARIANT],
                        c[DESIGN],
                        c[WIND],
                        c[TURBULENCE],
                        c[SEED],
                        c[FAULT],
                    ) = (v as u64, d as u64, w, t, s, f as u64);
                    let index = self.index(&c);
                    if self.case_id(index) == id {
                        return Some(index);
                    }
                }
            }
        }
        None
    }

    /// A case's id alone (no random streams).
    pub fn case_id(&self, index: u64) -> String {
        self.id_at(&self.coordinates(index))
    }

    /// The positions on `axis` whose value is `value` as `--cases` writes it.
    pub fn positions(&self, axis: &str, value: &str) -> Vec<u64> {
        let named = |names: &[Arc<str>]| {
            (0..names.len() as u64)
                .filter(|&i| &*names[i as usize] == value)
                .collect()
        };
        match axis {
            "variant" => named(&self.variants),
            "design" => named(&self.designs),
            "fault" => named(&self.faults),
            "seed" => value
                .parse::<u64>()
                .ok()
                .and_then(|s| self.seeds.position_of(s))
                .into_iter()
                .collect(),
            "wind_speed_mps" => value
                .parse::<f64>()
                .map(|w| self.winds.positions_near(w))
                .unwrap_or_default(),
            "turbulence_intensity" => value
                .parse::<f64>()
                .map(|t| self.turbulence.positions_near(t))
                .unwrap_or_default(),
            _ => vec![],
        }
    }

    /// Up to `most` values of an axis as `--cases` writes them, for a message.
    pub fn values(&self, axis: &str, most: u64) -> Vec<String> {
        let a = CASE_AXES.iter().position(|x| *x == axis).unwrap_or(VARIANT);
        (0..self.axis_len(a).min(most))
            .map(|i| match a {
                VARIANT => self.variants[i as usize].to_string(),
                DESIGN => self.designs[i as usize].to_string(),
                WIND => self.winds.at(i).to_string(),
                SEED => self.seeds.at(i).to_string(),
                TURBULENCE => self
                    .turbulence
                    .at(i)
                    .map_or("none".into(), |t| t.to_string()),
                _ => self.faults[i as usize].to_string(),
            })
            .collect()
    }

    pub fn axis_count(&self, axis: &str) -> u64 {
        CASE_AXES
            .iter()
            .position(|x| *x == axis)
            .map_or(0, |a| self.axis_len(a))
    }

    pub fn variant_names(&self) -> &[Arc<str>] {
        &self.variants
    }
}

/// The positions kept on one axis.
#[derive(Debug, Clone, PartialEq)]
pub enum Pick {
    All(u64),
    /// Sorted, without repeats.
    Some(Vec<u64>),
}

impl Pick {
    fn len(&self) -> u64 {
        match self {
            Pick::All(n) => *n,
            Pick::Some(v) => v.len() as u64,
        }
    }
    fn nth(&self, j: u64) -> u64 {
        match self {
            Pick::All(_) => j,
            Pick::Some(v) => v[j as usize],
        }
    }
    fn meets(&self, other: &Pick) -> bool {
        match (self, other) {
            (Pick::All(n), Pick::All(m)) => (*n).min(*m) > 0,
            (Pick::All(n), Pick::Some(v)) | (Pick::Some(v), Pick::All(n)) => {
                v.first().is_some_and(|x| x < n)
            }
            (Pick::Some(x), Pick::Some(y)) => x.iter().any(|p| y.binary_search(p).is_ok()),
        }
    }
    fn contains(&self, p: u64) -> bool {
        match self {
            Pick::All(n) => p < *n,
            Pick::Some(v) => v.binary_search(&p).is_ok(),
        }
    }
    /// How many kept positions lie below `p`.
    fn below(&self, p: u64) -> u64 {
        match self {
            Pick::All(n) => p.min(*n),
            Pick::Some(v) => v.partition_point(|&x| x < p) as u64,
        }
    }
}

/// The cases a filter keeps, resolved against the matrix: a product of axis picks (the filter's
/// `axis=value` terms) and single cases (its ids). It matches a case by its index.
#[derive(Debug, Clone)]
pub struct Selector {
    product: Option<[Pick; AXIS_COUNT]>,
    /// Indices of the cases named by id, sorted.
    ids: Vec<u64>,
}

impl Selector {
    pub fn everything(matrix: &CaseMatrix) -> Self {
        Selector {
            product: Some(std::array::from_fn(|a| Pick::All(matrix.axis_len(a)))),
            ids: vec![],
        }
    }
    pub fn nothing() -> Self {
        Selector {
            product: None,
            ids: vec![],
        }
    }
    pub fn new(product: Option<[Pick; AXIS_COUNT]>, mut ids: Vec<u64>) -> Self {
        ids.sort_unstable();
        ids.dedup();
        Selector { product, ids }
    }

    fn in_product(&self, matrix: &CaseMatrix, index: u64) -> bool {
        self.product.as_ref().is_some_and(|p| {
            let c = matrix.coordinates(index);
            (0..AXIS_COUNT).all(|a| p[a].contains(c[a]))
        })
    }

    pub fn matches_index(&self, matrix: &CaseMatrix, index: u64) -> bool {
        self.ids.binary_search(&index).is_ok() || self.in_product(matrix, index)
    }

    pub fn matches(&self, matrix: &CaseMatrix, case: &Case) -> bool {
        self.matches_index(matrix, case.index)
    }

    /// The same cases less those of `fault` at the wind speeds `keep` refuses: an event class
    /// that happens only at some wind speeds runs its fault there alone. The fault's kept cases
    /// become single cases (as many as it has), the rest stays a product.
    pub fn restricted(self, matrix: &CaseMatrix, fault: &str, keep: impl Fn(f64) -> bool) -> Self {
        let Some(&f) = matrix.positions("fault", fault).first() else {
            return self;
        };
        let wind_ok = |c: &Coordinates| {
            let mut at = *c;
            at[TURBULENCE] = 0;
            at[FAULT] = 0;
            keep(matrix.wind_at(matrix.index(&at)))
        };
        let mut ids: Vec<u64> = self
            .ids
            .iter()
            .copied()
            .filter(|&i| {
                let c = matrix.coordinates(i);
                c[FAULT] != f || wind_ok(&c)
            })
            .collect();
        let product = self.product.map(|mut p| {
            if p[FAULT].contains(f) {
                // The fault's kept cases of the product, listed.
                let mut c: Coordinates = [0; AXIS_COUNT];
                let total: u64 = (0..AXIS_COUNT)
                    .filter(|&a| a != FAULT)
                    .map(|a| p[a].len())
                    .product();
                for k in 0..total {
                    let mut rest = k;
                    for a in (0..AXIS_COUNT).rev().filter(|&a| a != FAULT) {
                        let n = p[a].len();
                        c[a] = p[a].nth(rest % n);
                        rest /= n;
                    }
                    c[FAULT] = f;
                    if wind_ok(&c) {
                        ids.push(matrix.index(&c));
                    }
                }
                let others: Vec<u64> = (0..matrix.axis_len(FAULT))
                    .filter(|&x| x != f && p[FAULT].contains(x))
                    .collect();
                p[FAULT] = Pick::Some(others);
            }
            p
        });
        Selector::new(product, ids)
    }
}

/// A run's cases in case order: a selection of the matrix, or one shard of it.
#[derive(Debug, Clone)]
pub struct CaseSet {
    matrix: Arc<CaseMatrix>,
    product: Option<[Pick; AXIS_COUNT]>,
    /// Cases named by id that the product does not hold, sorted by index, each with its
    /// position in the selection.
    extra: Vec<(u64, u64)>,
    selected: u64,
    /// A shard: per variant block, (first position in the selection, count, stride), with the
    /// shard's positions before it.
    shard: Option<Vec<(u64, u64, u64, u64)>>,
}

impl CaseSet {
    pub fn select(matrix: Arc<CaseMatrix>, sel: &Selector) -> Self {
        let product = sel
            .product
            .clone()
            .filter(|p| p.iter().all(|pick| pick.len() > 0));
        let mut set = CaseSet {
            matrix,
            product,
            extra: vec![],
            selected: 0,
            shard: None,
        };
        let outside: Vec<u64> = sel
            .ids
            .iter()
            .copied()
            .filter(|&i| !set.in_product(i))
            .collect();
        set.extra = outside
            .iter()
            .enumerate()
            .map(|(j, &i)| (i, set.product_below(i) + j as u64))
            .collect();
        set.selected = set.product_len() + set.extra.len() as u64;
        set
    }

    pub fn matrix(&self) -> &Arc<CaseMatrix> {
        &self.matrix
    }

    fn product_len(&self) -> u64 {
        self.product
            .as_ref()
            .map_or(0, |p| p.iter().map(Pick::len).product())
    }

    fn in_product(&self, index: u64) -> bool {
        self.product.as_ref().is_some_and(|p| {
            let c = self.matrix.coordinates(index);
            (0..AXIS_COUNT).all(|a| p[a].contains(c[a]))
        })
    }

    /// The product's cases with a smaller index.
    fn product_below(&self, index: u64) -> u64 {
        let Some(p) = &self.product else { return 0 };
        if index >= self.matrix.len() {
            return self.product_len();
        }
        let c = self.matrix.coordinates(index);
        let mut below = 0;
        for a in 0..AXIS_COUNT {
            let inner: u64 = p[a + 1..].iter().map(Pick::len).product();
            below += p[a].below(c[a]) * inner;
            if !p[a].contains(c[a]) {
                break;
            }
        }
        below
    }

    /// The selection's cases with a smaller index.
    fn selection_below(&self, index: u64) -> u64 {
        self.product_below(index) + self.extra.partition_point(|e| e.0 < index) as u64
    }

    /// The matrix index of the selection's `k`-th case.
    fn selection_index(&self, k: u64) -> u64 {
        if let Ok(j) = self.extra.binary_search_by_key(&k, |e| e.1) {
            return self.extra[j].0;
        }
        let before = self.extra.partition_point(|e| e.1 < k) as u64;
        let p = self
            .product
            .as_ref()
            .expect("a position outside the ids is the product's");
        let mut rest = k - before;
        let mut c = [0; AXIS_COUNT];
        for a in (0..AXIS_COUNT).rev() {
            let n = p[a].len();
            c[a] = p[a].nth(rest % n);
            rest /= n;
        }
        self.matrix.index(&c)
    }

    pub fn len(&self) -> usize {
        match &self.shard {
            Some(s) => s.last().map_or(0, |b| (b.3 + b.1) as usize),
            None => self.selected as usize,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The matrix index of the `k`-th case of the set.
    pub fn index(&self, k: usize) -> u64 {
        let k = k as u64;
        match &self.shard {
            Some(blocks) => {
                let b = blocks[blocks.partition_point(|b| b.3 + b.1 <= k)];
                self.selection_index(b.0 + b.2 * (k - b.3))
            }
            None => self.selection_index(k),
        }
    }

    /// The `k`-th case of the set.
    pub fn get(&self, k: usize) -> Case {
        self.matrix.case(self.index(k))
    }

    pub fn iter(&self) -> impl Iterator<Item = Case> + '_ {
        (0..self.len()).map(|k| self.get(k))
    }

    pub fn indices(&self) -> impl Iterator<Item = u64> + '_ {
        (0..self.len()).map(|k| self.index(k))
    }

    pub fn to_vec(&self) -> Vec<Case> {
        self.iter().collect()
    }

    /// Whether the set holds the case of this index.
    pub fn contains(&self, index: u64) -> bool {
        let selected =
            self.extra.binary_search_by_key(&index, |e| e.0).is_ok() || self.in_product(index);
        if !selected {
            return false;
        }
        let Some(blocks) = &self.shard else {
            return true;
        };
        let k = self.selection_below(index);
        blocks
            .iter()
            .any(|b| k >= b.0 && (k - b.0) % b.2 == 0 && (k - b.0) / b.2 < b.1)
    }

    /// Whether any case of the set is one the selector keeps.
    pub fn meets(&self, sel: &Selector) -> bool {
        if self.shard.is_some() {
            return self.indices().any(|i| sel.matches_index(&self.matrix, i));
        }
        let products_meet = match (&self.product, &sel.product) {
            (Some(a), Some(b)) => (0..AXIS_COUNT).all(|k| a[k].meets(&b[k])),
            _ => false,
        };
        products_meet
            || sel.ids.iter().any(|&i| self.contains(i))
            || self
                .extra
                .iter()
                .any(|e| sel.matches_index(&self.matrix, e.0))
    }

    /// Each matrix variant's positions in the selection (before any shard), empty where it
    /// has none.
    fn selection_ranges(&self) -> Vec<Range<u64>> {
        let nv = self.matrix.variants.len() as u64;
        let per = self.matrix.len() / nv.max(1);
        (0..nv)
            .map(|v| self.selection_below(v * per)..self.selection_below((v + 1) * per))
            .collect()
    }

    /// Each variant's block of the set, in case order: (variant, its positions in the set).
    pub fn variant_blocks(&self) -> Vec<(Arc<str>, Range<usize>)> {
        let ends: Vec<u64> = match &self.shard {
            Some(blocks) => blocks.iter().map(|b| b.3 + b.1).collect(),
            None => self.selection_ranges().iter().map(|r| r.end).collect(),
        };
        let mut out = vec![];
        let mut start = 0usize;
        for (name, end) in self.matrix.variants.iter().zip(ends) {
            let end = end as usize;
            if end > start {
                out.push((name.clone(), start..end));
            }
            start = end;
        }
        out
    }

    /// Shard `index` (1-based) of `count`: the selection's cases in order of falling cost (a
    /// variant's cost is `cost(variant)`, equal costs in case order) dealt to the parts in turn,
    /// so that the parts' loads differ by at most one case's cost. It depends on the study, the
    /// selection and the count only.
    pub fn shard(&self, index: u32, count: u32, cost: impl Fn(&str) -> u64) -> CaseSet {
        assert!(self.shard.is_none(), "a shard is not sharded again");
        let ranges = self.selection_ranges();
        let mut order: Vec<usize> = (0..ranges.len()).collect();
        // A stable sort: variants of equal cost keep their case order.
        order.sort_by_key(|&v| std::cmp::Reverse(cost(&self.matrix.variants[v])));
        let mut offset = vec![0u64; ranges.len()];
        let mut dealt = 0u64;
        for &v in &order {
            offset[v] = dealt;
            dealt += ranges[v].end - ranges[v].start;
        }
        let (n, part) = (count as u64, (index - 1) as u64);
        let mut blocks = vec![];
        let mut before = 0u64;
        for (r, off) in ranges.iter().zip(offset) {
            // The block's q-th case is dealt to part (off + q) mod n.
            let first = r.start + (part + n - off % n) % n;
            let taken = if first < r.end {
                (r.end - 1 - first) / n + 1
            } else {
                0
            };
            blocks.push((first, taken, n, before));
            before += taken;
        }
        CaseSet {
            shard: Some(blocks),
            ..self.clone()
        }
    }

    /// A stable description of the set, for the journal: a resumed run must run the same cases.
    pub fn digest(&self, mut also: impl FnMut(u64) -> bool) -> String {
        use sha2::{Digest, Sha256};
        let mut h = Sha256::new();
        for i in self.indices() {
            h.update(i.to_le_bytes());
            h.update([u8::from(also(i))]);
        }
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }
}

impl<'a> IntoIterator for &'a CaseSet {
    type Item = Case;
    type IntoIter = Box<dyn Iterator<Item = Case> + 'a>;
    fn into_iter(self) -> Self::IntoIter {
        Box::new(self.iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{load, CaseFilter};

    fn study(name: &str, sets: &[(&str, &str)]) -> LoadedStudy {
        let sets: Vec<(String, String)> = sets
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        load(Some(name), &sets).unwrap()
    }

    /// The matrix written out the way it is defined: nested loops over the axes, variants
    /// outermost, then designs, seeds, wind speeds and faults, each case built from its axis values (the reference the index arithmetic
    /// must reproduce, ids, streams and weights included).
    fn brute_force(s: &LoadedStudy) -> Vec<Case> {
        let m = &s.base.matrix;
        let seeds: Vec<u64> = match (&m.seeds, m.target_ci_pct) {
            (Seeds::Count(_), Some(_)) => (1..=m.max_seeds_or_default() as u64).collect(),
            (Seeds::Count(n), None) => (1..=*n as u64).collect(),
            (Seeds::List(v), _) => v.clone(),
        };
        let dist = site_distribution(&s.base);
        let mut out = vec![];
        for variant in &m.variants {
            for design in &m.designs {
                for &seed in &seeds {
                    for ws in m.wind_speeds() {
                        let tis: Vec<Option<f64>> = if m.turbulence_intensities.is_empty() {
                            vec![None]
                        } else {
                            m.turbulence_intensities.iter().map(|&t| Some(t)).collect()
                        };
                        for (j, &ti) in tis.iter().enumerate() {
                            for fault in &m.faults {
                                let mut id = format!("{design}-{variant}-ws{ws}");
                                if let Some(ti) = ti {
                                    id.push_str(&format!("-ti{ti}"));
                                }
                                id.push_str(&format!("-s{seed}"));
                                if fault != "none" {
                                    id.push_str(&format!("-{fault}"));
                                }
                                out.push(Case {
                                    index: out.len() as u64,
                                    wind_stream: stream_seed(
                                        s.base.study.seed,
                                        &format!("wind/ws{ws}/s{seed}"),
                                    ),
                                    case_stream: stream_seed(
                                        s.base.study.seed,
                                        &format!("case/{id}"),
                                    ),
                                    id,
                                    design: design.as_str().into(),
                                    variant: variant.as_str().into(),
                                    wind_speed_mps: ws,
                                    turbulence_intensity: ti,
                                    seed,
                                    fault: fault.as_str().into(),
                                    wind_bin_probability: m.wind_bins.map(|b| {
                                        bin_probability(dist.as_ref().unwrap(), ws, b.width_mps)
                                    }),
                                    wind_bin_width_mps: m.wind_bins.map(|b| b.width_mps),
                                    turbulence_probability: ti.map(|_| {
                                        let i_ref = crate::scenario::iec::reference_intensity(
                                            &s.base.wind.model.iec().unwrap().turbulence_category,
                                        )
                                        .unwrap();
                                        let t = &m.turbulence_intensities;
                                        let lo = if j == 0 { 0.0 } else { 0.5 * (t[j - 1] + t[j]) };
                                        let hi = if j + 1 == t.len() {
                                            f64::INFINITY
                                        } else {
                                            0.5 * (t[j] + t[j + 1])
                                        };
                                        crate::scenario::iec::sigma_cdf(i_ref, ws, hi * ws)
                                            - crate::scenario::iec::sigma_cdf(i_ref, ws, lo * ws)
                                    }),
                                });
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// The filter's documented meaning, case by case: any id named, or every axis named holds
    /// one of its values.
    fn brute_matches(terms: &[(&str, &str)], c: &Case) -> bool {
        let by_id = terms.iter().any(|(a, v)| *a == "case_id" && *v == c.id);
        let axes: Vec<&(&str, &str)> = terms.iter().filter(|(a, _)| *a != "case_id").collect();
        let holds = |axis: &str, v: &str| match axis {
            "design" => &*c.design == v,
            "variant" => &*c.variant == v,
            "fault" => &*c.fault == v,
            "seed" => v.parse::<u64>().is_ok_and(|s| s == c.seed),
            "turbulence_intensity" => v.parse::<f64>().is_ok_and(|t| {
                c.turbulence_intensity
                    .is_some_and(|ti| (t - ti).abs() < 1e-9)
            }),
            _ => v
                .parse::<f64>()
                .is_ok_and(|w| (w - c.wind_speed_mps).abs() < 1e-9),
        };
        let by_axes = !axes.is_empty()
            && CASE_AXES.iter().all(|axis| {
                let wanted: Vec<&str> = axes.iter().filter(|t| t.0 == *axis).map(|t| t.1).collect();
                wanted.is_empty() || wanted.iter().any(|v| holds(axis, v))
            });
        by_id || by_axes
    }

    fn studies() -> Vec<LoadedStudy> {
        vec![
            study("grid-dip", &[("matrix.seeds", "[4, 1, 9]")]),
            study("nrel5mw-turbulent", &[("matrix.seeds", "2")]),
            study(
                "nrel5mw-turbulent",
                &[
                    ("matrix.seeds", "2"),
                    ("matrix.turbulence_intensities", "[0.08, 0.12, 0.2]"),
                ],
            ),
            study(
                "nrel5mw-ripple",
                &[
                    ("matrix.seeds", "3"),
                    ("matrix.target_ci_pct", "5"),
                    ("matrix.max_seeds", "5"),
                ],
            ),
        ]
    }

    #[test]
    fn every_index_gives_the_case_the_nested_loops_give_and_every_id_its_index() {
        for s in studies() {
            let m = CaseMatrix::of(&s);
            let all = brute_force(&s);
            assert_eq!(m.len(), all.len() as u64);
            for (i, c) in all.iter().enumerate() {
                assert_eq!(m.case(i as u64), *c);
                assert_eq!(m.case_id(i as u64), c.id);
                assert_eq!(m.locate(&c.id), Some(i as u64), "{}", c.id);
                assert_eq!(m.seed_of(i as u64), c.seed);
                assert_eq!(m.wind_at(i as u64), c.wind_speed_mps);
            }
            for bad in [
                "LC0-DT1-ws8-s99",
                "LC9-DT1-ws8-s1",
                "LC0-DT1-ws8.5-s1",
                "LC0-DT1-ws8-s01",
                "",
            ] {
                assert_eq!(m.locate(bad), None, "{bad}");
            }
        }
    }

    #[test]
    fn a_selection_holds_exactly_the_cases_its_filter_matches_in_case_order() {
        let s = study("grid-dip", &[("matrix.seeds", "[4, 1, 9]")]);
        let m = Arc::new(CaseMatrix::of(&s));
        let all = brute_force(&s);
        let filters: Vec<Vec<(&str, &str)>> = vec![
            vec![("seed", "1")],
            vec![("fault", "dip90"), ("wind_speed_mps", "11.4")],
            vec![("variant", "DT2"), ("variant", "DT1"), ("seed", "9")],
            vec![("case_id", "LC0-DT2-ws16-s4-dip90")],
            vec![
                ("case_id", "LC0-DT1-ws8-s1"),
                ("case_id", "LC0-DT2-ws16-s9"),
                ("seed", "4"),
                ("variant", "DT2-TL"),
            ],
            vec![("case_id", "LC0-DT2-ws16-s4"), ("variant", "DT2")],
        ];
        for terms in filters {
            let text: Vec<String> = terms.iter().map(|(a, v)| format!("{a}={v}")).collect();
            let f = CaseFilter::parse(&text.join(","), "--cases").unwrap();
            let sel = f.resolve(&m, "--cases").unwrap();
            let set = CaseSet::select(m.clone(), &sel);
            let want: Vec<&Case> = all.iter().filter(|c| brute_matches(&terms, c)).collect();
            let got = set.to_vec();
            assert_eq!(got.len(), want.len(), "{text:?}");
            for (g, w) in got.iter().zip(&want) {
                assert_eq!(g, *w, "{text:?}");
            }
            for c in &all {
                assert_eq!(
                    set.contains(c.index),
                    brute_matches(&terms, c),
                    "{text:?} {}",
                    c.id
                );
                assert_eq!(sel.matches(&m, c), brute_matches(&terms, c));
            }
            // A variant's cases are one block of the set.
            for (name, r) in set.variant_blocks() {
                assert!(r.clone().all(|k| *set.get(k).variant == *name));
                assert_eq!(r.len(), want.iter().filter(|c| c.variant == name).count());
            }
        }
    }

    #[test]
    fn shards_partition_the_selection_with_loads_within_one_case_of_each_other() {
        let s = study("grid-dip", &[("matrix.seeds", "5")]);
        let m = Arc::new(CaseMatrix::of(&s));
        // Unequal costs by variant, as state counts are.
        let cost = |v: &str| match v {
            "DT1" => 26,
            "DT2" => 32,
            _ => 34,
        };
        for text in ["all", "seed=2,seed=5", "fault=dip90"] {
            let f = CaseFilter::parse(text, "--cases").unwrap();
            let set = CaseSet::select(m.clone(), &f.resolve(&m, "--cases").unwrap());
            for n in [1u32, 2, 3, 7, 200] {
                let mut seen = vec![0u32; m.len() as usize];
                let mut loads = vec![];
                for i in 1..=n {
                    let part = set.shard(i, n, cost);
                    let idx: Vec<u64> = part.indices().collect();
                    assert!(
                        idx.windows(2).all(|w| w[0] < w[1]),
                        "a shard keeps case order"
                    );
                    for &x in &idx {
                        seen[x as usize] += 1;
                        assert!(part.contains(x));
                    }
                    let c = part.to_vec();
                    loads.push(c.iter().map(|c| cost(&c.variant)).sum::<u64>());
                    for (name, r) in part.variant_blocks() {
                        assert!(r.clone().all(|k| *part.get(k).variant == *name));
                    }
                }
                for i in 0..m.len() {
                    let want = u32::from(set.contains(i));
                    assert_eq!(seen[i as usize], want, "{text} n={n}: case {i}");
                }
                let (lo, hi) = (loads.iter().min().unwrap(), loads.iter().max().unwrap());
                assert!(hi - lo <= 34, "{text} n={n}: loads {loads:?}");
            }
        }
    }

    #[test]
    fn a_study_at_the_case_limit_is_indexed_without_listing_it() {
        let s = study("nrel5mw-steady", &[("matrix.seeds", "50000000")]);
        let m = Arc::new(CaseMatrix::of(&s));
        assert_eq!(m.len(), 100_000_000);
        let last = m.case(m.len() - 1);
        assert_eq!(last.id, "LC0-DT1-ws16-s50000000");
        assert_eq!(m.case_id(1), "LC0-DT1-ws16-s1");
        assert_eq!(m.locate(&last.id), Some(m.len() - 1));
        let set = CaseSet::select(m.clone(), &Selector::everything(&m));
        let part = set.shard(2, 3, |_| 1);
        assert_eq!(part.len(), 33_333_333);
        assert_eq!(part.index(part.len() - 1), 99_999_997);
    }
}
