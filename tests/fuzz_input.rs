//! Random mutations of the shipped scenarios never panic the parser, the validator or the model
//! assembly, and every rejection of the study file names the file and the key or the line.

use drivelanes::error::Error;
use drivelanes::pipeline::prepare_loaded;
use drivelanes::scenario::{self, Origin, EMBEDDED};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One random edit of a study text: the kinds of slip a user makes, and worse.
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let n = lines.len();
    let pick = rng.random_range(0..n);
    match rng.random_range(0..9) {
        // A line lost, doubled, or two swapped.
        0 => {
            lines.remove(pick);
        }
        1 => {
            let l = lines[pick].clone();
            lines.insert(pick, l);
        }
        2 => {
            let other = rng.random_range(0..n);
            lines.swap(pick, other);
        }
        // A number replaced by an odd one.
        3 => {
            let odd = [
                "0",
                "-1",
                "1e300",
                "-0.0",
                "nan",
                "inf",
                "1e-300",
                "4294967296",
                "\"x\"",
                "[]",
            ];
            let v = odd[rng.random_range(0..odd.len())];
            if let Some((k, _)) = lines[pick].clone().split_once('=') {
                lines[pick] = format!("{k}= {v}");
            }
        }
        // A character changed.
        4 => {
            let mut b: Vec<char> = lines[pick].chars().collect();
            if !b.is_empty() {
                let at = rng.random_range(0..b.len());
                let chars = [
                    '=', '[', ']', '"', '{', '}', ',', '.', '#', 'x', '9', ' ', '-',
                ];
                b[at] = chars[rng.random_range(0..chars.len())];
                lines[pick] = b.into_iter().collect();
            }
        }
        // The file cut short.
        5 => lines.truncate(pick),
        // A key renamed.
        6 => {
            if let Some((k, v)) = lines[pick].clone().split_once('=') {
                lines[pick] = format!("{}x ={v}", k.trim_end());
            }
        }
        // A key added with a value of the wrong kind.
        7 => lines.insert(pick, "extra_key = { a = 1 }".into()),
        // A table header duplicated or broken.
        _ => {
            if let Some(h) = lines.iter().position(|l| l.starts_with('[')) {
                let l = lines[h].clone();
                lines.insert(pick, l.replace(']', ""));
            }
        }
    }
    lines.join("\n")
}

#[test]
fn ten_thousand_mutated_studies_never_panic_and_every_rejection_is_located() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261213);
    let (mut refused, mut accepted, mut assembled) = (0, 0, 0);
    let per = 10_000usize.div_ceil(EMBEDDED.len());
    for (name, text) in EMBEDDED {
        for i in 0..per {
            // One to three edits at a time.
            let mut t = text.to_string();
            for _ in 0..rng.random_range(1..=3) {
                t = mutate(&t, &mut rng);
            }
            let label = format!("<embedded {name}>");
            let loaded = std::panic::catch_unwind(|| {
                scenario::load_text(Origin::Embedded(name), label.clone(), t.clone(), &[])
            })
            .unwrap_or_else(|_| panic!("{name} mutation {i} panicked the parser:\n{t}"));
            match loaded {
                Err(Error::Input(e)) => {
                    refused += 1;
                    assert!(!e.source.is_empty(), "{name} {i}: no file named: {e}");
                    assert!(
                        e.key.is_some() || e.line.is_some(),
                        "{name} mutation {i}: neither key nor line in `{e}`\n{t}"
                    );
                }
                Err(other) => panic!("{name} mutation {i}: not an input error: {other}\n{t}"),
                Ok(study) => {
                    accepted += 1;
                    // Assembly and the stability check of every accepted study: no panic, and a
                    // refusal is a message.
                    {
                        assembled += 1;
                        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                            prepare_loaded(study, None, None)
                        }))
                        .unwrap_or_else(|_| {
                            panic!("{name} mutation {i} panicked the assembly:\n{t}")
                        });
                        if let Err(e) = r {
                            assert!(!e.to_string().is_empty());
                        }
                    }
                }
            }
        }
    }
    eprintln!("{refused} refused, {accepted} accepted ({assembled} assembled)");
    assert!(refused + accepted >= 10_000);
    // The mutations reach past the parser: several hundred studies stay valid and are assembled
    // (seen: 9050 refused, 953 accepted).
    assert!(
        refused > 1000 && accepted > 500,
        "the mutations are too mild or too harsh"
    );
}
