//! The per-seed lifetime values of one design and variant, [damage, equivalent load, damage
//! beyond the S-N curve's end] per component: what the verdict's paired intervals and
//! lifetime_seeds are made of. They are held in memory while small and moved to an unlinked
//! temporary file beyond that, so that a study of many seeds costs memory by its batch, not by
//! its seeds: 10^6 cases of 32 components would otherwise hold some 250 MB here.

use super::mode::FailureMode;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::sync::Arc;

/// One seed's values of one component.
pub type SeedValues = [f64; 3];

/// Values kept in memory up to this many bytes per store (a few hundred seeds of a few tens of
/// components): a study of that size never touches the disk.
const IN_MEMORY_BYTES: usize = 1 << 20;

/// Bytes read at a time when a column is gathered from the file.
const READ_BYTES: usize = 1 << 20;

#[derive(Debug, Clone)]
enum Backing {
    Memory(Vec<SeedValues>),
    /// Records of `components` values each, in arrival order; shared by the snapshots of the
    /// store, which is only ever appended to.
    File(Arc<File>),
}

/// The values of the seeds that completed, in the order they completed; read back in ascending
/// seed order.
#[derive(Debug, Clone)]
pub struct SeedStore {
    components: usize,
    /// (seed, record) of every seed held.
    index: Vec<(u64, usize)>,
    backing: Backing,
}

impl PartialEq for SeedStore {
    fn eq(&self, other: &Self) -> bool {
        self.components == other.components
            && self.seeds() == other.seeds()
            && (0..self.components).all(|k| self.column(k) == other.column(k))
    }
}

impl SeedStore {
    pub fn new(components: usize) -> Self {
        SeedStore {
            components,
            index: vec![],
            backing: Backing::Memory(vec![]),
        }
    }

    /// Number of values held (seeds times components).
    pub fn len(&self) -> usize {
        self.index.len() * self.components
    }

    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    /// One seed's values, one per component.
    pub fn push(&mut self, seed: u64, values: &[SeedValues]) {
        assert_eq!(values.len(), self.components, "one value per component");
        let record = self.index.len();
        self.index.push((seed, record));
        if let Backing::Memory(v) = &mut self.backing {
            v.extend_from_slice(values);
            if v.len() * std::mem::size_of::<SeedValues>() > IN_MEMORY_BYTES {
                // Where no temporary file can be had, the values stay in memory: the run
                // holds more, and loses nothing.
                if let Ok(file) = spill(v) {
                    self.backing = Backing::File(Arc::new(file));
                }
            }
            return;
        }
        if let Backing::File(file) = &self.backing {
            if append(file, values).is_err() {
                // The file cannot grow (a full disk): everything comes back into memory.
                let mut all = self.gather_all(record);
                all.extend_from_slice(values);
                self.backing = Backing::Memory(all);
            }
        }
    }

    /// The seeds held, ascending.
    pub fn seeds(&self) -> Vec<u64> {
        self.sorted().into_iter().map(|(s, _)| s).collect()
    }

    fn sorted(&self) -> Vec<(u64, usize)> {
        let mut order = self.index.clone();
        order.sort_unstable();
        order
    }

    /// Component `k`'s values, in ascending seed order.
    pub fn column(&self, k: usize) -> Vec<SeedValues> {
        let order = self.sorted();
        let by_record = self.column_by_record(k, self.index.len());
        order.iter().map(|&(_, r)| by_record[r]).collect()
    }

    /// Component `k`'s values of the first `records` records, in record order.
    fn column_by_record(&self, k: usize, records: usize) -> Vec<SeedValues> {
        let c = self.components;
        match &self.backing {
            Backing::Memory(v) => (0..records).map(|r| v[r * c + k]).collect(),
            Backing::File(file) => {
                let mut out = Vec::with_capacity(records);
                scan(file, c, records, |record| out.push(record[k]))
                    .expect("a temporary file of seed values reads back");
                out
            }
        }
    }

    /// Every value of the first `records` records, record by record.
    fn gather_all(&self, records: usize) -> Vec<SeedValues> {
        match &self.backing {
            Backing::Memory(v) => v[..records * self.components].to_vec(),
            Backing::File(file) => {
                let mut out = Vec::with_capacity(records * self.components);
                scan(file, self.components, records, |record| {
                    out.extend_from_slice(record)
                })
                .expect("a temporary file of seed values reads back");
                out
            }
        }
    }
}

/// An unlinked temporary file holding `values`: it goes when the last handle does.
fn spill(values: &[SeedValues]) -> std::io::Result<File> {
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = std::env::temp_dir().join(format!(".drivelanes-seeds-{}-{n}", std::process::id()));
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create_new(true)
        .open(&path)?;
    // Unlinked at once on Unix: nothing is left behind, whatever ends the process.
    let _ = std::fs::remove_file(&path);
    append(&file, values)?;
    Ok(file)
}

fn append(mut file: &File, values: &[SeedValues]) -> std::io::Result<()> {
    let bytes: Vec<u8> = values
        .iter()
        .flat_map(|v| v.iter().flat_map(|x| x.to_le_bytes()))
        .collect();
    file.seek(SeekFrom::End(0))?;
    file.write_all(&bytes)
}

/// Calls `each` with every record of the first `records`, in order.
fn scan(
    mut file: &File,
    components: usize,
    records: usize,
    mut each: impl FnMut(&[SeedValues]),
) -> std::io::Result<()> {
    let record_bytes = components * 24;
    let per_read = (READ_BYTES / record_bytes.max(1)).max(1);
    let mut buf = vec![0u8; per_read * record_bytes];
    let mut record = vec![[0.0; 3]; components];
    file.seek(SeekFrom::Start(0))?;
    let mut done = 0;
    while done < records {
        let n = per_read.min(records - done);
        let bytes = &mut buf[..n * record_bytes];
        file.read_exact(bytes)?;
        for chunk in bytes.chunks_exact(record_bytes) {
            for (v, x) in record.iter_mut().zip(chunk.chunks_exact(24)) {
                for (i, f) in x.chunks_exact(8).enumerate() {
                    v[i] = f64::from_le_bytes(f.try_into().expect("8 bytes"));
                }
            }
            each(&record);
        }
        done += n;
    }
    Ok(())
}

/// The (component, mode) rows of one design and variant, in the order every case gives them.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    pub component: String,
    pub mode: FailureMode,
    pub exponent: f64,
    pub unit: String,
}

/// One row of lifetime_seeds.parquet: one seed's lifetime quantity, from which every interval
/// of lifetime.parquet can be recomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedRow {
    pub design: String,
    pub variant: String,
    pub component: String,
    pub mode: FailureMode,
    pub unit: String,
    pub seed: u64,
    pub damage: Option<f64>,
    pub damage_beyond_curve: Option<f64>,
    pub equivalent_load: f64,
}

/// One design and variant's seed values (see `seed_store`): lifetime_seeds' rows are made from
/// them as they are written, so that a study of many seeds never holds them as rows.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedBlock {
    pub(super) design: String,
    pub(super) variant: String,
    pub(super) keys: Vec<Key>,
    /// The classes' names, production first, where the study has events: the store then holds
    /// after the totals each class's [damage, sum w L^m N, damage beyond the curve] per key.
    pub(super) classes: Vec<String>,
    pub(super) store: SeedStore,
}

impl SeedBlock {
    /// Its number of rows (seeds times components).
    pub fn len(&self) -> usize {
        self.store.len() / (1 + self.classes.len())
    }

    pub fn is_empty(&self) -> bool {
        self.store.is_empty()
    }

    pub fn design(&self) -> &str {
        &self.design
    }

    pub fn variant(&self) -> &str {
        &self.variant
    }

    pub fn classes(&self) -> &[String] {
        &self.classes
    }

    /// Its seeds, ascending.
    pub fn seeds(&self) -> Vec<u64> {
        self.store.seeds()
    }

    /// (component, mode, unit) of each key.
    pub fn keys(&self) -> impl Iterator<Item = (&str, FailureMode, &str)> + '_ {
        self.keys
            .iter()
            .map(|k| (k.component.as_str(), k.mode, k.unit.as_str()))
    }

    /// Every class's `class_column` of key `k`, production first.
    pub fn class_columns(&self, k: usize) -> Vec<Vec<(u64, SeedValues)>> {
        (0..self.classes.len())
            .map(|c| self.class_column(k, c))
            .collect()
    }

    /// Class `class`'s (seed, [damage, sum w L^m N, beyond]) of key `k`, seeds ascending.
    pub fn class_column(&self, k: usize, class: usize) -> Vec<(u64, SeedValues)> {
        let at = (1 + class) * self.keys.len() + k;
        self.store
            .seeds()
            .into_iter()
            .zip(self.store.column(at))
            .collect()
    }

    /// Its rows, component by component, each component's seeds ascending; one component's
    /// values are read at a time.
    pub fn rows(&self) -> impl Iterator<Item = SeedRow> + '_ {
        let seeds = self.store.seeds();
        (0..self.keys.len()).flat_map(move |k| {
            let t = &self.keys[k];
            let shaft = t.mode.is_shaft();
            let gear = t.mode.is_gear();
            let column = self.store.column(k);
            let seeds = seeds.clone();
            column.into_iter().zip(seeds).map(move |(v, seed)| SeedRow {
                design: self.design.clone(),
                variant: self.variant.clone(),
                component: t.component.clone(),
                mode: t.mode,
                unit: t.unit.clone(),
                seed,
                damage: (!shaft).then_some(v[0]),
                damage_beyond_curve: gear.then_some(v[2]),
                equivalent_load: v[1],
            })
        })
    }

    /// One component's (seed, damage, equivalent load), seeds ascending; damage 0 for a shaft.
    pub(super) fn column(
        &self,
        component: &str,
        mode: FailureMode,
    ) -> Option<Vec<(u64, f64, f64)>> {
        let k = self
            .keys
            .iter()
            .position(|t| t.component == component && t.mode == mode)?;
        Some(
            self.store
                .seeds()
                .into_iter()
                .zip(self.store.column(k))
                .map(|(s, v)| (s, if mode.is_shaft() { 0.0 } else { v[0] }, v[1]))
                .collect(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values that change with seed, component and slot, bit patterns included.
    fn value(seed: u64, k: usize) -> SeedValues {
        let s = seed as f64;
        [
            s.sqrt() * (k + 1) as f64,
            1.0 / (s + k as f64),
            (s * 1e-300).sin(),
        ]
    }

    #[test]
    fn columns_read_back_bit_for_bit_in_seed_order_in_memory_and_from_the_file() {
        for (components, seeds) in [(3usize, 5u64), (32, 4000)] {
            let mut store = SeedStore::new(components);
            // Seeds complete out of order (shards, resumes): a fixed permutation.
            let order: Vec<u64> = (0..seeds).map(|i| (i * 7919) % seeds + 1).collect();
            let mut snapshot = None;
            for (n, &s) in order.iter().enumerate() {
                let v: Vec<SeedValues> = (0..components).map(|k| value(s, k)).collect();
                store.push(s, &v);
                if n == order.len() / 2 {
                    snapshot = Some(store.clone());
                }
            }
            let bytes = seeds as usize * components * 24;
            assert_eq!(
                matches!(store.backing, Backing::File(_)),
                bytes > IN_MEMORY_BYTES,
                "{bytes} bytes"
            );
            assert_eq!(store.seeds(), (1..=seeds).collect::<Vec<_>>());
            for k in [0, components / 2, components - 1] {
                let col = store.column(k);
                for (i, v) in col.iter().enumerate() {
                    let want = value(i as u64 + 1, k);
                    assert_eq!(v.map(f64::to_bits), want.map(f64::to_bits));
                }
            }
            // A snapshot keeps what it held, whatever came after it.
            let snap = snapshot.unwrap();
            let mut held: Vec<u64> = order[..=order.len() / 2].to_vec();
            held.sort_unstable();
            assert_eq!(snap.seeds(), held);
            let col = snap.column(components - 1);
            assert_eq!(col.len(), held.len());
            assert_eq!(col[0], value(held[0], components - 1));
        }
    }
}
