//! Compiles in `shaders/<pass name>.wgsl` for every pass of the pass table and every
//! shared file it lists, so that the shader of a pass is found by its name alone.

use std::collections::BTreeSet;
use std::fmt::Write;
use std::path::Path;

fn main() {
    let shaders = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shaders");
    let arm = |out: &mut String, stem: &str, file: &Path| {
        assert!(file.exists(), "missing shader {}", file.display());
        println!("cargo:rerun-if-changed={}", file.display());
        writeln!(
            out,
            "        {stem:?} => Some(include_str!({:?})),",
            file.display().to_string()
        )
        .unwrap();
    };
    let (mut passes, mut shared) = (String::new(), String::new());
    let mut stems = BTreeSet::new();
    for p in restir_frame::Pass::ALL {
        arm(
            &mut passes,
            p.name(),
            &shaders.join(format!("{}.wgsl", p.name())),
        );
        stems.extend(p.info().shared.iter().copied());
    }
    for s in stems {
        arm(&mut shared, s, &shaders.join(format!("shared/{s}.wgsl")));
    }
    let out = format!(
        "/// The WGSL file of the pass of this name, compiled in.\n\
         pub fn pass_file(name: &str) -> Option<&'static str> {{\n    match name {{\n{passes}        _ => None,\n    }}\n}}\n\
         /// The shared WGSL file of this stem, compiled in.\n\
         pub fn shared_file(stem: &str) -> Option<&'static str> {{\n    match stem {{\n{shared}        _ => None,\n    }}\n}}\n"
    );
    let dest = Path::new(&std::env::var("OUT_DIR").unwrap()).join("shader_files.rs");
    std::fs::write(dest, out).unwrap();
    println!("cargo:rerun-if-changed={}", shaders.display());
}
