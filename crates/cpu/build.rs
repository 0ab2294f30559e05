//! Checks that lib.rs declares one module per pass (`src/<pass name>.rs`), and writes
//! `run_dispatch`, which calls the module's `run`, from the pass table.

use std::fmt::Write;

fn main() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let mut out = String::new();
    let mut arms = String::new();
    for p in restir_frame::Pass::ALL {
        let name = p.name();
        let file = src.join(format!("{name}.rs"));
        assert!(
            file.exists(),
            "pass `{name}` has no CPU twin {}",
            file.display()
        );
        println!("cargo:rerun-if-changed={}", file.display());
        // Declared in lib.rs, not here: a `mod` in an included file would be looked for
        // beside OUT_DIR, which only an absolute path attribute fixes (and a copied tree
        // then compiled the original's files).
        assert!(
            lib.contains(&format!("\npub mod {name};\n")),
            "pass `{name}`: declare its twin in crates/cpu/src/lib.rs as `pub mod {name};`"
        );
        writeln!(out, "pub use {name}::{name};").unwrap();
        writeln!(
            arms,
            "        {:?} => {name}::run(scene, u, d, state),",
            name
        )
        .unwrap();
    }
    writeln!(
        out,
        "/// Runs one dispatch of the schedule on the CPU state.\n\
         pub fn run_dispatch(scene: &Scene, u: &FrameUniforms, d: &Dispatch, state: &mut FrameState) {{\n    \
         match d.pass.name() {{\n{arms}        other => unreachable!(\"no CPU twin for pass {{other}}\"),\n    }}\n}}"
    )
    .unwrap();
    writeln!(
        out,
        "/// A hash of the source of this crate and the two it builds on (scene, frame): what\n\
         /// computes the references, so that a cache of them is keyed by it.\n\
         pub const SOURCE_HASH: u64 = {:#018x};",
        source_hash(&src)
    )
    .unwrap();
    let dest = std::path::Path::new(&std::env::var("OUT_DIR").unwrap()).join("passes.rs");
    std::fs::write(dest, out).unwrap();
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=../scene/src");
    println!("cargo:rerun-if-changed=../frame/src");
}

/// FNV-1a over the paths (relative) and contents of every file under the three crates'
/// `src`, in sorted order.
fn source_hash(src: &std::path::Path) -> u64 {
    let root = src.join("../../..");
    let mut files = Vec::new();
    for dir in ["crates/cpu/src", "crates/scene/src", "crates/frame/src"] {
        collect(&root, &root.join(dir), &mut files);
    }
    files.sort();
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for (name, bytes) in files {
        for &b in name.as_bytes().iter().chain(&[0]).chain(&bytes) {
            h = (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    h
}

fn collect(root: &std::path::Path, dir: &std::path::Path, out: &mut Vec<(String, Vec<u8>)>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            collect(root, &p, out);
        } else {
            let name = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
            out.push((name, std::fs::read(&p).unwrap()));
        }
    }
}
