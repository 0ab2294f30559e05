//! The repository keeps its shape: no source file over 400 lines, the README's layout is
//! the tree, docs/design.md holds the pass graph the tables give, and nothing cites a
//! design document outside the repository.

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
