//! docs/reference.md against the code: the committed file is what `drivelanes scenarios
//! --reference` prints, and the keys it declares are exactly the keys the study schema accepts.
//! The schema is read by probing, independently of the declaration: an unknown key in a table
//! makes serde list the table's fields, an unknown tag value its variants, and a value of the
//! wrong shape says whether a key is a table, a list of tables, a table of names or a value.

mod common;
use common::*;
use drivelanes::scenario::keys::declared;
use std::collections::BTreeSet;
use std::path::Path;
use std::rc::Rc;

#[test]
fn the_committed_reference_is_the_generated_one() {
    let o = drivelanes(&["scenarios", "--reference"]);
    assert!(o.status.success(), "{}", text(&o));
    let committed =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reference.md"))
            .unwrap();
    assert!(
        committed == String::from_utf8_lossy(&o.stdout),
        "docs/reference.md is stale: run `cargo run --release -- scenarios --reference > docs/reference.md`"
    );
}

/// The first line of the message a study with this override is refused with ("" if accepted).
fn message(key: &str, value: &str) -> String {
    match drivelanes::scenario::load(
        Some("nrel5mw-ripple"),
        &[(key.to_string(), value.to_string())],
    ) {
        Ok(_) => String::new(),
        Err(e) => e.to_string().lines().next().unwrap_or("").to_string(),
    }
}

/// The back-quoted names in `s`.
fn names(s: &str) -> Vec<String> {
    s.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The fields serde lists for an unknown `zzz_probe`, if that is the message.
fn fields(msg: &str) -> Option<Vec<String>> {
    let (_, rest) = msg.split_once("unknown field `zzz_probe`")?;
    Some(names(rest))
}

/// The variants serde lists for an unknown tag value.
fn variants(msg: &str) -> Option<Vec<String>> {
    let (_, rest) = msg.split_once("unknown variant `zzz_probe`")?;
    Some(names(rest))
}

/// Builds the override's value from the value placed at the probed path.
type Put = Rc<dyn Fn(&str) -> String>;

struct Probe {
    top: String,
    found: BTreeSet<(String, String)>,
}

impl Probe {
    fn msg(&self, put: &Put, inner: &str) -> String {
        message(&self.top, &put(inner))
    }

    fn probe(&mut self, path: &str, put: Put, when: &str) {
        if path == "variants.NAME" {
            // A variant is a partial study merged over the base: any key of the study.
            self.found.insert((path.into(), when.into()));
            return;
        }
        let msg = self.msg(&put, "{ zzz_probe = 1 }");
        let tag = msg
            .split_once("missing field `")
            .and_then(|(_, r)| r.split('`').next())
            .map(str::to_string);
        if fields(&msg).is_some() || tag.is_some() {
            let tag = tag.unwrap_or_else(|| "kind".into());
            let tagged = variants(&self.msg(&put, &format!("{{ {tag} = \"zzz_probe\" }}")));
            match tagged {
                Some(vs) if !vs.is_empty() => {
                    for v in vs {
                        self.found.insert((format!("{path}.{tag}"), v.clone()));
                        let fs = fields(
                            &self.msg(&put, &format!("{{ {tag} = \"{v}\", zzz_probe = 1 }}")),
                        )
                        .unwrap_or_default();
                        for f in fs {
                            let (put, tag, v2) = (put.clone(), tag.clone(), v.clone());
                            let f2 = f.clone();
                            self.probe(
                                &format!("{path}.{f}"),
                                Rc::new(move |val| {
                                    put(&format!("{{ {tag} = \"{v2}\", {f2} = {val} }}"))
                                }),
                                &v,
                            );
                        }
                    }
                }
                _ => {
                    for f in fields(&msg).unwrap_or_default() {
                        let (put, f2) = (put.clone(), f.clone());
                        self.probe(
                            &format!("{path}.{f}"),
                            Rc::new(move |val| put(&format!("{{ {f2} = {val} }}"))),
                            when,
                        );
                    }
                }
            }
            return;
        }
        if msg.contains("it takes a list") {
            let element = self.msg(&put, "[{ zzz_probe = 1 }]");
            if fields(&element).is_some() || element.contains("missing field `kind`") {
                let put2 = put.clone();
                self.probe(
                    &format!("{path}[]"),
                    Rc::new(move |val| put2(&format!("[{val}]"))),
                    when,
                );
                return;
            }
        }
        // A map of tables whose values are tagged answers a table with the tag's type, so its
        // shape shows only from a plain value.
        if msg.contains("it takes a table of keys")
            || self.msg(&put, "1").contains("it takes a table of keys")
        {
            let put2 = put.clone();
            self.probe(
                &format!("{path}.NAME"),
                Rc::new(move |val| put2(&format!("{{ zzz_name = {val} }}"))),
                when,
            );
            return;
        }
        assert!(
            msg.contains(&format!("`{}", path.rsplit('.').next().unwrap()))
                || msg.contains(&format!(".{}`", path.rsplit('.').next().unwrap()))
                || msg.contains("takes")
                // A unit enum reads a table as its variant's name.
                || msg.contains("unknown variant `zzz_probe`"),
            "{path}: an unexpected answer to a probe: {msg}"
        );
        self.found.insert((path.into(), when.into()));
    }
}

#[test]
fn every_key_the_schema_accepts_is_declared_and_no_other() {
    let root = fields(&message("zzz_probe", "1")).expect("the root lists its tables");
    let mut found = BTreeSet::new();
    for top in root {
        let mut p = Probe {
            top: top.clone(),
            found: BTreeSet::new(),
        };
        p.probe(&top, Rc::new(|val: &str| val.to_string()), "");
        found.extend(p.found);
    }
    assert!(found.len() > 250, "{} keys probed", found.len());
    let declared: BTreeSet<_> = declared().into_iter().collect();
    let undeclared: Vec<_> = found.difference(&declared).collect();
    let unknown: Vec<_> = declared.difference(&found).collect();
    assert!(
        undeclared.is_empty() && unknown.is_empty(),
        "accepted but not in src/scenario/keys.rs: {undeclared:#?}\ndeclared but not accepted: {unknown:#?}"
    );
}

#[test]
fn validation_messages_give_the_declared_range_and_unit() {
    let o = drivelanes(&[
        "check",
        "nrel5mw-ripple",
        "--set",
        "drivetrain.mesh_damping_ratio=2",
    ]);
    assert!(!o.status.success());
    let k = drivelanes::scenario::keys::find("drivetrain.mesh_damping_ratio").unwrap();
    assert!(
        text(&o).contains(&format!("allowed: {}", k.allowed_text())),
        "{}",
        text(&o)
    );
    let o = drivelanes(&[
        "check",
        "nrel5mw-ripple",
        "--set",
        "study.duration_s=\"long\"",
    ]);
    let k = drivelanes::scenario::keys::find("study.duration_s").unwrap();
    assert!(text(&o).contains(k.allowed), "{}", text(&o));
}
