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
