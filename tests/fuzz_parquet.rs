//! A thousand damaged copies of a run's tables, read in-process by every reader the commands
//! use (`inspect` and `rate`'s column and LDD readers, `aggregate`'s cases and damage reader,
//! the report's run loader): each gives a result or an error that names the file, and none
//! panics. The damage is a seeded draw: bytes flipped, a span overwritten (length fields
//! included, which a decoder trusts), or the file cut short.

mod common;

use common::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// Copies of each table, damaged, read by the reader that table's command uses.
const MUTATIONS_PER_TABLE: usize = 200;

fn damage(clean: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut bytes = clean.to_vec();
    match rng.random_range(0..4) {
        0 => {
            for _ in 0..rng.random_range(1..=4) {
                let at = rng.random_range(0..bytes.len());
                bytes[at] ^= 1 << rng.random_range(0..8);
            }
        }
        1 => {
            // Four bytes at once: a length or an offset in a header or the footer.
            let at = rng.random_range(0..bytes.len().saturating_sub(4).max(1));
            for b in bytes.iter_mut().skip(at).take(4) {
                *b = rng.random();
            }
        }
        2 => {
            // Inside the footer, where the schema and the pages' offsets are.
            let tail = bytes.len().min(600);
            let at = bytes.len() - 1 - rng.random_range(8..tail.max(9));
            bytes[at] = rng.random();
        }
        _ => {
            let keep = rng.random_range(0..bytes.len());
            bytes.truncate(keep);
        }
    }
    bytes
}

#[test]
fn a_thousand_damaged_tables_never_panic_a_reader() {
    let run = run_study(
        "fuzz-parquet",
        "nrel5mw-steady",
        &[
            "--series",
            "all",
            "--set",
            "study.duration_s=2",
            "--set",
            "study.transient_s=1.5",
        ],
    );
    let copy = temp_path("fuzz-parquet-copy");
    copy_dir(&run, &copy);
    let case = "LC0-DT1-ws8-s1";
    type Reader = fn(&Path, &Path, &str) -> Result<(), String>;
    let readers: [(&str, Reader); 5] = [
        ("series", |file, _, _| {
            drivelanes::commands::rate::read_columns(file)
                .map(|_| ())
                .map_err(|e| e.to_string())
        }),
        ("ldd", |file, _, case| {
            let pick = drivelanes::commands::rate::LddPick {
                case: Some(case.to_string()),
                component: Some("hs_a".into()),
            };
            drivelanes::commands::rate::read_ldd(file, &pick)
                .map(|_| ())
                .map_err(|e| e.to_string())
        }),
        ("damage", |file, dir, _| {
            drivelanes::output::run_damage::read_case_damage(&dir.join("cases"), file)
                .map(|_| ())
                .map_err(|e| e.to_string())
        }),
        ("cases", |file, dir, _| {
            drivelanes::output::run_damage::read_case_damage(file, &dir.join("damage"))
                .map(|_| ())
                .map_err(|e| e.to_string())
        }),
        ("lifetime", |_, dir, _| {
            drivelanes::report::data::load(dir)
                .map(|_| ())
                .map_err(|e| e.to_string())
        }),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let (mut refused, mut read) = (0, 0);
    for (table, reader) in readers {
        let file = copy.join(table).join("data.parquet");
        let clean = std::fs::read(&file).unwrap();
        reader(&file, &copy, case).unwrap_or_else(|e| panic!("the clean {table}: {e}"));
        for k in 0..MUTATIONS_PER_TABLE {
            let bytes = damage(&clean, &mut rng);
            std::fs::write(&file, &bytes).unwrap();
            let got = std::panic::catch_unwind(|| reader(&file, &copy, case));
            match got {
                Err(_) => panic!("{table}, damaged copy {k}: a reader panicked"),
                Ok(Err(e)) => {
                    refused += 1;
                    // Said of the file (or its table folder), so that the user knows which.
                    assert!(
                        e.contains(table),
                        "{table}, copy {k}: the error does not name the table: {e}"
                    );
                }
                // A flipped bit in a value that still decodes is data, not damage a reader
                // can see: the journal's checksums are what catch those.
                Ok(Ok(())) => read += 1,
            }
        }
        std::fs::write(&file, &clean).unwrap();
    }
    eprintln!("{refused} damaged copies refused with the file named, {read} read as data");
    assert_eq!(refused + read, 5 * MUTATIONS_PER_TABLE);
    // Most damage lands in compressed pages, headers or the footer, and is found.
    assert!(
        refused > 5 * MUTATIONS_PER_TABLE / 2,
        "{refused} refused, {read} read"
    );
}
