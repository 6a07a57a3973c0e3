//! The source's shape, as DESIGN.md's layout states it: the crate's top-level modules import each
//! other without a cycle (data flows scenario -> excitation/model -> program -> solve ->
//! reduce/fatigue -> output/report, and only pipeline knows the order), and no source file is
//! longer than 1,000 lines.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Top-level module of a file under src/: its folder, or its stem for src/NAME.rs.
fn top_module(root: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(root).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

/// The `crate::NAME` paths a file's code names: comments dropped, and its test module (from the
/// first `#[cfg(test)]` on) left out, since a test may build its fixtures with any module.
fn crate_imports(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("#[cfg(test)]") {
            break;
        }
        let code = line.split("//").next().unwrap();
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.insert(name);
            }
            rest = after;
        }
        // A grouped import: `use crate::{a, b::c}`.
        if let Some(i) = code.find("crate::{") {
            let group = &code[i + "crate::{".len()..];
            for part in group.split(',') {
                let name: String = part
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.insert(name);
                }
            }
        }
    }
    out
}

/// Module -> the modules it imports, between the crate's top-level modules.
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let root = src();
    let mut files = vec![];
    sources(&root, &mut files);
    let tops: BTreeSet<String> = files
        .iter()
        .map(|f| top_module(&root, f))
        .filter(|m| m != "lib" && m != "main")
        .collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let m = top_module(&root, f);
        if m == "lib" || m == "main" {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        let deps = graph.entry(m.clone()).or_default();
        for d in crate_imports(&text) {
            if d != m && tops.contains(&d) {
                deps.insert(d);
            }
        }
    }
    graph
}

/// The import cycles of the graph, each as the path that closes it.
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    fn visit(
        g: &BTreeMap<String, BTreeSet<String>>,
        n: &str,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
        found: &mut Vec<Vec<String>>,
    ) {
        if let Some(i) = path.iter().position(|p| p == n) {
            let mut c = path[i..].to_vec();
            c.push(n.to_string());
            found.push(c);
            return;
        }
        if done.contains(n) {
            return;
        }
        path.push(n.to_string());
        for d in g.get(n).into_iter().flatten() {
            visit(g, d, path, done, found);
        }
        path.pop();
        done.insert(n.to_string());
    }
    let mut found = vec![];
    let mut done = BTreeSet::new();
    for n in graph.keys() {
        visit(graph, n, &mut vec![], &mut done, &mut found);
    }
    found
}

#[test]
fn the_cycle_finder_finds_a_planted_cycle() {
    // The checker itself, on a graph with one cycle (a -> b -> c -> a) and a branch off it.
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (a, b) in [("a", "b"), ("b", "c"), ("c", "a"), ("c", "d")] {
        g.entry(a.into()).or_default().insert(b.into());
    }
    assert_eq!(cycles(&g), vec![vec!["a", "b", "c", "a"]]);
    assert_eq!(
        crate_imports(
            "use crate::{program::Lane, solve};\nlet x = crate::model::f(); // crate::report\n#[cfg(test)]\nuse crate::output;"
        ),
        ["model", "program", "solve"].map(String::from).into()
    );
}

#[test]
fn top_level_modules_import_each_other_without_a_cycle() {
    let g = module_graph();
    assert!(g.len() >= 10, "{g:?}");
    let c = cycles(&g);
    assert!(
        c.is_empty(),
        "import cycles between top-level modules: {c:?}\ngraph: {g:#?}"
    );
}

#[test]
fn no_source_file_is_longer_than_1000_lines() {
    let mut files = vec![];
    sources(&src(), &mut files);
    let long: Vec<(String, usize)> = files
        .iter()
        .map(|f| {
            (
                f.display().to_string(),
                std::fs::read_to_string(f).unwrap().lines().count(),
            )
        })
        .filter(|(_, n)| *n > 1000)
        .collect();
    assert!(long.is_empty(), "{long:?}");
}

/// A file's module path under src/: `a/b.rs` and `a/b/mod.rs` are `a::b`, lib.rs the root.
fn module_path(root: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(root).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    parts
}

/// The paths a line's code names from `crate::` or `super::` on, and, in a file with child
/// modules, from a child's name on: each as its segments, a group `a::{b, c::d}` giving one path
/// per member (one level deep, as the source writes them).
fn named_paths(code: &str, children: &BTreeSet<String>) -> Vec<(String, Vec<String>)> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '*')
            .collect()
    };
    let mut out = vec![];
    let bytes = code.as_bytes();
    let mut i = 0;
    while i < code.len() {
        let word_start = i == 0
            || !(bytes[i - 1].is_ascii_alphanumeric()
                || bytes[i - 1] == b'_'
                || bytes[i - 1] == b':');
        let head = ident(&code[i..]);
        if !word_start || head.is_empty() || !code[i + head.len()..].starts_with("::") {
            i += code[i..].chars().next().map_or(1, char::len_utf8);
            continue;
        }
        let base = if head == "crate" || head == "super" || children.contains(&head) {
            head.clone()
        } else {
            i += head.len();
            continue;
        };
        let mut segs = vec![];
        let mut j = i + base.len();
        while code[j..].starts_with("::") {
            j += 2;
            if code[j..].starts_with('{') {
                let end = code[j..].find('}').map_or(code.len(), |e| j + e);
                for member in code[j + 1..end].split(',') {
                    let m: Vec<String> = member.trim().split("::").map(ident).collect();
                    if !m[0].is_empty() {
                        out.push((base.clone(), [segs.clone(), m].concat()));
                    }
                }
                segs.clear();
                j = end;
                break;
            }
            let s = ident(&code[j..]);
            if s.is_empty() {
                break;
            }
            j += s.len();
            segs.push(s);
        }
        if !segs.is_empty() {
            out.push((base, segs));
        }
        i = j.max(i + 1);
    }
    out
}

/// File -> the files it imports: each named path resolved to the deepest module file it
/// reaches (a path that names an item of a folder's mod.rs, or its glob, reaches that mod.rs).
/// Test modules (from the first `#[cfg(test)]`) and the `*_tests.rs` files they include are
/// left out; main.rs is the binary.
fn file_graph() -> BTreeMap<String, BTreeSet<String>> {
    let root = src();
    let mut files = vec![];
    sources(&root, &mut files);
    files.retain(|f| {
        let name = f.file_name().unwrap().to_string_lossy();
        name != "main.rs" && !name.ends_with("_tests.rs")
    });
    let by_module: BTreeMap<Vec<String>, String> = files
        .iter()
        .map(|f| {
            let rel = f.strip_prefix(&root).unwrap().display().to_string();
            (module_path(&root, f), rel)
        })
        .collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let here = module_path(&root, f);
        let rel = f.strip_prefix(&root).unwrap().display().to_string();
        let children: BTreeSet<String> = by_module
            .keys()
            .filter(|m| m.len() == here.len() + 1 && m.starts_with(&here))
            .map(|m| m.last().unwrap().clone())
            .collect();
        // A file's `super` is its module's parent: for a/b.rs that is a, for a/b/mod.rs a too.
        let text = std::fs::read_to_string(f).unwrap();
        let deps = graph.entry(rel.clone()).or_default();
        for line in text.lines() {
            if line.trim_start().starts_with("#[cfg(test)]") {
                break;
            }
            let code = line.split("//").next().unwrap();
            for (base, segs) in named_paths(code, &children) {
                let mut module = match base.as_str() {
                    "crate" => vec![],
                    "super" => here[..here.len().saturating_sub(1)].to_vec(),
                    child => [here.clone(), vec![child.to_string()]].concat(),
                };
                let mut rest = segs.as_slice();
                while let Some(first) = rest.first() {
                    if first == "super" {
                        module.pop();
                    } else {
                        let deeper = [module.clone(), vec![first.clone()]].concat();
                        if !by_module.contains_key(&deeper) {
                            break;
                        }
                        module = deeper;
                    }
                    rest = &rest[1..];
                }
                if let Some(target) = by_module.get(&module) {
                    if *target != rel {
                        deps.insert(target.clone());
                    }
                }
            }
        }
    }
    graph
}

#[test]
fn the_file_graph_resolves_climbs_siblings_and_children() {
    let kids: BTreeSet<String> = ["lanes".to_string()].into();
    assert_eq!(
        named_paths(
            "use super::{options::RunOptions, Prepared}; let x = lanes::solve(crate::a::b::C);",
            &kids
        ),
        vec![
            (
                "super".to_string(),
                vec!["options".to_string(), "RunOptions".to_string()]
            ),
            ("super".to_string(), vec!["Prepared".to_string()]),
            ("lanes".to_string(), vec!["solve".to_string()]),
            (
                "crate".to_string(),
                ["a", "b", "C"].map(String::from).to_vec()
            ),
        ]
    );
    let g = file_graph();
    // The resolution itself, on imports the source has: a sibling, a leaf of another folder,
    // and mod.rs reaching its children.
    assert!(
        g["pipeline/batches.rs"].contains("pipeline/folder.rs"),
        "{:?}",
        g["pipeline/batches.rs"]
    );
    assert!(
        g["commands/run.rs"].contains("pipeline/mod.rs"),
        "{:?}",
        g["commands/run.rs"]
    );
    assert!(
        g["commands/mod.rs"].contains("commands/run.rs"),
        "{:?}",
        g["commands/mod.rs"]
    );
}

#[test]
fn no_import_inside_a_folder_runs_back_up_and_no_files_import_each_other() {
    let root = src();
    let g = file_graph();
    // `cargo test --release --test layout -- --nocapture no_import_inside` prints the graph.
    for (file, deps) in &g {
        println!(
            "{file} -> {}",
            deps.iter().cloned().collect::<Vec<_>>().join(", ")
        );
    }
    // A climb: a file importing the mod.rs of a folder it lies in, while that mod.rs calls it,
    // itself or through the folder's other files. Shared types belong in a leaf file both
    // import.
    let reaches = |from: &str, to: &str| {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from.to_string()];
        while let Some(f) = todo.pop() {
            if f == to {
                return true;
            }
            if seen.insert(f.clone()) {
                todo.extend(g.get(&f).into_iter().flatten().cloned());
            }
        }
        false
    };
    let mut climbs = vec![];
    for (file, deps) in &g {
        let here = module_path(&root, &root.join(file));
        for d in deps {
            let target = module_path(&root, &root.join(d));
            let ancestor = target.len() < here.len() && here.starts_with(&target);
            if d.ends_with("mod.rs") && ancestor && reaches(d, file) {
                climbs.push(format!("{file} -> {d}"));
            }
        }
    }
    assert!(climbs.is_empty(), "imports that run back up: {climbs:#?}");
    let c = cycles(&g);
    assert!(c.is_empty(), "files that import each other: {c:?}");
}
