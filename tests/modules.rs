//! Data flows one way between the files of each crate: no file uses, directly or through
//! others, a file that uses it. A file's module is its path (`reuse/mis.rs` is
//! `reuse::mis`); it uses another where it names `crate::m`, `super::m` or a sibling's
//! `m::` path, or an item the crate root re-exports from m. A child may use its own
//! ancestors (`super::`): the parent owns it. The crate root (lib.rs, main.rs) and test
//! modules are left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn rs_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rs_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// `a/b.rs` and `a/b/mod.rs` -> "a::b".
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|l| l == "mod") {
        parts.pop();
    }
    parts.join("::")
}

/// The text of a file without its comments and inline test module.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]\nmod tests {").next().unwrap();
    text.lines()
        .map(|l| l.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

/// Names the crate root re-exports (`pub use m::{A, B}` / `pub use m::A`) -> m.
fn reexports(root: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for l in root.lines().map(str::trim) {
        let Some(rest) = l.strip_prefix("pub use ") else {
            continue;
        };
        let rest = rest.trim_end_matches(';');
        let Some((m, items)) = rest.split_once("::") else {
            continue;
        };
        let items = items.trim_start_matches('{').trim_end_matches('}');
        for it in items.split(',') {
            let it = it.trim().rsplit("::").next().unwrap().trim();
            if !it.is_empty() && it != "*" {
                out.insert(it.to_string(), m.to_string());
            }
        }
    }
    out
}

/// Each module's uses of the crate's other modules (not its ancestors).
fn graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rs_files(src, &mut files);
    let root_file = ["lib.rs", "main.rs"]
        .map(|f| src.join(f))
        .into_iter()
        .find(|p| p.exists());
    let root = root_file
        .as_ref()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .unwrap_or_default();
    let re = reexports(&root);
    let mods: BTreeMap<String, String> = files
        .iter()
        .filter(|f| Some(*f) != root_file.as_ref() && !f.ends_with("tests.rs"))
        .map(|f| {
            (
                module_of(src, f),
                code(&std::fs::read_to_string(f).unwrap()),
            )
        })
        .collect();
    // `w` as a path of its own: no identifier or path before it, none continuing it.
    let word = |t: &str, w: &str| {
        t.match_indices(w).any(|(i, _)| {
            let before = t[..i].chars().next_back();
            let after = t[i + w.len()..].chars().next();
            !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':')
                && !after.is_some_and(|c| c.is_alphanumeric() || c == '_')
        })
    };
    let mut g = BTreeMap::new();
    for (m, text) in &mods {
        let parent = m.rsplit_once("::").map_or("", |p| p.0);
        let mut uses = BTreeSet::new();
        for other in mods
            .keys()
            .filter(|o| *o != m && !m.starts_with(&format!("{o}::")))
        {
            let leaf = other.rsplit("::").next().unwrap();
            let other_parent = other.rsplit_once("::").map_or("", |p| p.0);
            let named = word(text, &format!("crate::{other}"))
                || (other_parent == parent && word(text, &format!("super::{leaf}")))
                || (other_parent == *m && word(text, &format!("{leaf}::")));
            let via_root = re
                .iter()
                .filter(|(_, src_mod)| *src_mod == other)
                .any(|(item, _)| word(text, &format!("crate::{item}")));
            if named || via_root {
                uses.insert(other.clone());
            }
        }
        g.insert(m.clone(), uses);
    }
    g
}

/// A cycle of `g`, if it has one.
fn cycle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        g: &BTreeMap<String, BTreeSet<String>>,
        n: &str,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == n) {
            return Some(path[i..].to_vec());
        }
        if done.contains(n) {
            return None;
        }
        path.push(n.to_string());
        for m in g.get(n).into_iter().flatten() {
            if let Some(c) = visit(g, m, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    g.keys()
        .find_map(|n| visit(g, n, &mut Vec::new(), &mut done))
}

#[test]
fn no_file_uses_a_file_that_uses_it() {
    let (mut checked, mut circles) = (0, Vec::new());
    for dir in [
        "src",
        "crates/frame/src",
        "crates/scene/src",
        "crates/cpu/src",
        "crates/gpu/src",
        "crates/eval/src",
    ] {
        let g = graph(&repo().join(dir));
        checked += g.values().map(BTreeSet::len).sum::<usize>();
        if let Some(c) = cycle(&g) {
            circles.push(format!("{dir}: {} -> {}", c.join(" -> "), c[0]));
        }
    }
    assert!(
        circles.is_empty(),
        "circles of uses:\n{}",
        circles.join("\n")
    );
    assert!(
        checked > 50,
        "only {checked} uses found: the scan reads nothing"
    );
}

#[test]
fn the_circle_check_finds_circles() {
    let g: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec!["a"]),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.into_iter().map(String::from).collect()))
    .collect();
    assert_eq!(cycle(&g).unwrap(), ["a", "b", "c"]);
    let mut g = g;
    g.get_mut("c").unwrap().clear();
    assert_eq!(cycle(&g), None);
    let text = "use crate::pass::{Pass};\nfn f() { super::schedule::run(); }\n// crate::shade::x\n";
    assert!(code(text).contains("crate::pass::"));
    assert!(!code(text).contains("crate::shade"));
}
