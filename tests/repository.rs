//! The repository keeps its shape: no source file over 400 lines and no function over 80,
//! the README's layout is the tree, docs/design.md holds the pass graph the tables give,
//! the docs cite only names that exist, and nothing cites a design document outside the
//! repository.

use std::path::{Path, PathBuf};

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn sources() -> Vec<PathBuf> {
    let mut all = Vec::new();
    for d in ["crates", "src", "shaders", "tests", "benches"] {
        files(&repo().join(d), &mut all);
    }
    all.retain(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("rs" | "wgsl")));
    all
}

#[test]
fn no_source_file_is_over_400_lines() {
    let all = sources();
    assert!(all.len() > 40, "only {} source files found", all.len());
    for p in all {
        let n = std::fs::read_to_string(&p).unwrap().lines().count();
        assert!(n <= 400, "{} has {n} lines", p.display());
    }
}

#[test]
fn nothing_cites_a_design_document_outside_the_repository() {
    let mut all = sources();
    for d in ["docs", "scenes", "scripts"] {
        files(&repo().join(d), &mut all);
    }
    all.push(repo().join("README.md"));
    for p in all
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e != "png"))
    {
        let text = std::fs::read_to_string(p).unwrap();
        let outside = concat!("DESIGN", ".md");
        assert!(!text.contains(outside), "{} cites {outside}", p.display());
    }
}

/// The README's layout block: (path, description) per entry.
fn readme_layout() -> Vec<String> {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let section = readme
        .split("## Layout\n")
        .nth(1)
        .expect("README has a Layout section");
    let block = section.split("```").nth(1).expect("a code block");
    block
        .lines()
        .filter(|l| !l.starts_with(' ') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect()
}

#[test]
fn the_readme_layout_is_the_tree() {
    let listed = readme_layout();
    for p in &listed {
        assert!(
            repo().join(p).exists(),
            "README lists {p}, which does not exist"
        );
    }
    let mut must = Vec::new();
    for dir in ["crates", "src"] {
        for e in std::fs::read_dir(repo().join(dir)).unwrap() {
            let name = e.unwrap().file_name().into_string().unwrap();
            let p = format!("{dir}/{name}");
            must.push(if repo().join(&p).is_dir() {
                format!("{p}/")
            } else {
                p
            });
        }
    }
    for p in must {
        let p = if p.starts_with("crates/") {
            p.trim_end_matches('/').to_string()
        } else {
            p
        };
        assert!(listed.contains(&p), "README's layout does not list {p}");
    }
}

#[test]
fn the_design_holds_the_pass_graph_of_the_tables() {
    let design = std::fs::read_to_string(repo().join("docs/design.md")).unwrap();
    let graph = restir_frame::resources::pass_graph();
    assert!(
        design.contains(&graph),
        "docs/design.md section 2 differs from the tables; it should read:\n{graph}"
    );
}

/// Every code name that docs/ cites in backticks exists: a file path (`x/y.rs`, or its
/// end), a test or function in it (`tests/x.rs::name`), and each segment of a Rust path
/// (`restir_scene::emitters::falloff_floor`, `FrameUniforms::still`) as a word of the code
/// (comments left out). Names that were (history) go to CHANGELOG.md.
#[test]
fn every_code_name_the_docs_cite_exists() {
    let mut all = Vec::new();
    for d in [
        "crates", "src", "shaders", "tests", "benches", "scripts", "scenes", "docs", ".ci",
    ] {
        files(&repo().join(d), &mut all);
    }
    for f in ["Cargo.toml", "README.md", "CHANGELOG.md"] {
        all.push(repo().join(f));
    }
    let rel: Vec<String> = all
        .iter()
        .map(|p| {
            p.strip_prefix(repo())
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let code: String = sources()
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .flat_map(|t| {
            t.lines()
                .map(|l| l.split("//").next().unwrap().to_string())
                .collect::<Vec<_>>()
        })
        .collect::<Vec<_>>()
        .join("\n");
    let is_word = |w: &str| {
        code.match_indices(w).any(|(i, _)| {
            let b = code[..i].chars().next_back();
            let a = code[i + w.len()..].chars().next();
            let ident = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
            !ident(b) && !ident(a)
        })
    };
    // The hypothetical pass of docs/design.md's worked example, and its naming pattern.
    let examples = ["FinalVisibility", "final_visibility", "Type"];
    let mut docs = Vec::new();
    files(&repo().join("docs"), &mut docs);
    let (mut checked, mut missing) = (0, Vec::new());
    for d in docs
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
    {
        let text = std::fs::read_to_string(d).unwrap();
        for (k, quoted) in text.split('`').enumerate() {
            // Outputs, devices and options are no files of the repository.
            let elsewhere = ["/", "OUT/", "out/", "target/", "--", "[", "\""];
            if k % 2 == 0 || quoted.contains(' ') || elsewhere.iter().any(|p| quoted.starts_with(p))
            {
                continue;
            }
            if examples.iter().any(|e| quoted.contains(e)) {
                continue;
            }
            let name = quoted.split('(').next().unwrap();
            let (file, item) = match name.split_once(".rs::") {
                Some((f, i)) => (Some(format!("{f}.rs")), Some(i)),
                None => (None, None),
            };
            let is_file = |n: &str| {
                let exts = [".rs", ".wgsl", ".toml", ".sh", ".md", ".c"];
                n.contains('/') || exts.iter().any(|e| n.ends_with(e)) && !n.contains("::")
            };
            let what = d.strip_prefix(repo()).unwrap().display();
            if let Some(f) = file.or_else(|| is_file(name).then(|| name.to_string())) {
                checked += 1;
                // A folder (`scenes/hard/`) by itself, a file by its path or its end.
                let dir = f.ends_with('/') && repo().join(&f).is_dir();
                let found = rel
                    .iter()
                    .find(|r| dir || **r == f || r.ends_with(&format!("/{f}")));
                match (found, item) {
                    (None, _) => missing.push(format!("{what}: `{quoted}`: no such file")),
                    (Some(r), Some(item)) => {
                        let t = std::fs::read_to_string(repo().join(r)).unwrap();
                        if !t.contains(&format!("fn {item}(")) {
                            missing.push(format!("{what}: `{quoted}`: no fn {item} in {r}"));
                        }
                    }
                    _ => {}
                }
            } else if name.contains("::")
                && name
                    .chars()
                    .all(|c| c.is_alphanumeric() || c == '_' || c == ':')
            {
                checked += 1;
                for seg in name.split("::").filter(|s| !s.is_empty()) {
                    let krate = seg.strip_prefix("restir_").map(|c| format!("crates/{c}"));
                    let ok = match krate {
                        Some(c) => repo().join(c).is_dir(),
                        None => is_word(seg),
                    };
                    if !ok {
                        missing.push(format!("{what}: `{quoted}`: `{seg}` is in no code"));
                    }
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "docs cite names that do not exist:\n{}",
        missing.join("\n")
    );
    assert!(checked > 50, "only {checked} names checked");
}

/// (line, indent, name) of each `fn` that has a body, and the line of its closing brace
/// (the next line with a `}` at its indent).
fn functions(text: &str) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let indent = l.len() - t.len();
        let t = ["pub(crate) ", "pub(super) ", "pub ", "const ", "unsafe "]
            .iter()
            .fold(t, |t, p| t.strip_prefix(p).unwrap_or(t));
        let Some(rest) = t.strip_prefix("fn ") else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let Some(open) = (i..lines.len()).find(|&j| lines[j].trim_end().ends_with(['{', ';']))
        else {
            continue;
        };
        if lines[open].trim_end().ends_with(';') {
            continue;
        }
        let close = (open + 1..lines.len()).find(|&k| {
            let l = lines[k];
            l.len() > indent && l[..indent].trim().is_empty() && l[indent..].starts_with('}')
        });
        if let Some(close) = close {
            out.push((name, close - i + 1));
        }
    }
    out
}

/// No function of the crates or the program is over 80 lines: short functions, each one
/// step. (A function that has to be longer would be listed in `still_long` with its cap.)
#[test]
fn no_function_is_over_80_lines() {
    let still_long: [(&str, &str, usize); 0] = [];
    let mut all = Vec::new();
    for d in ["crates", "src"] {
        files(&repo().join(d), &mut all);
    }
    let (mut counted, mut long) = (0, Vec::new());
    for p in all
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
    {
        let rel = p
            .strip_prefix(repo())
            .unwrap()
            .to_string_lossy()
            .into_owned();
        if rel.ends_with("tests.rs") || rel.contains("/tests/") {
            continue;
        }
        for (name, n) in functions(&std::fs::read_to_string(p).unwrap()) {
            counted += 1;
            let cap = still_long
                .iter()
                .find(|(f, fn_name, _)| *f == rel && *fn_name == name)
                .map_or(80, |s| s.2);
            if n > cap {
                long.push(format!("{rel}: fn {name} has {n} lines (at most {cap})"));
            }
        }
    }
    assert!(counted > 300, "only {counted} functions found");
    assert!(long.is_empty(), "functions too long:\n{}", long.join("\n"));
    let text = "fn a() {\n    x;\n}\n    pub fn b() -> u32 {\n        if y {\n        }\n    }\n";
    assert_eq!(
        functions(text),
        [("a".to_string(), 3), ("b".to_string(), 4)]
    );
}
