//! Declares one module per pass (`src/<pass name>.rs`) and `run_dispatch`, which calls the
//! module's `run`, from the pass table: adding a pass needs no list edited here.

use std::fmt::Write;

fn main() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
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
        writeln!(
            out,
            "#[path = {:?}]\npub mod {name};",
            file.display().to_string()
        )
        .unwrap();
        writeln!(out, "pub use {name}::{name};").unwrap();
        writeln!(arms, "        {:?} => {name}::run(scene, u, d, s),", name).unwrap();
    }
    writeln!(
        out,
        "/// Runs one dispatch of the schedule on the CPU state.\n\
         pub fn run_dispatch(scene: &Scene, u: &FrameUniforms, d: &Dispatch, s: &mut FrameState) {{\n    \
         match d.pass.name() {{\n{arms}        other => unreachable!(\"no CPU twin for pass {{other}}\"),\n    }}\n}}"
    )
    .unwrap();
    let dest = std::path::Path::new(&std::env::var("OUT_DIR").unwrap()).join("passes.rs");
    std::fs::write(dest, out).unwrap();
    println!("cargo:rerun-if-changed=src");
}
