//! Every WGSL pass parses and validates with naga, its workgroup size is the pass table's,
//! and every struct shared with Rust has the same size and field offsets on both sides.

use restir_gpu::{shader_source, PASS_TABLE};
use restir_scene::*;

fn module(pass: Pass) -> naga::Module {
    let src = shader_source(pass);
    naga::front::wgsl::parse_str(&src)
        .unwrap_or_else(|e| panic!("{}: {}", pass.name(), e.emit_to_string(&src)))
}

#[test]
fn every_pass_parses_and_validates() {
    for e in &PASS_TABLE {
        let m = module(e.pass);
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&m)
        .unwrap_or_else(|err| panic!("{} does not validate: {err:?}", e.pass.name()));
        let ep = m
            .entry_points
            .iter()
            .find(|ep| ep.name == e.entry)
            .expect("entry point");
        assert_eq!(
            ep.workgroup_size,
            e.workgroup,
            "{}: workgroup size differs from the pass table",
            e.pass.name()
        );
    }
}

#[test]
fn every_wgsl_file_is_a_pass_in_the_table() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders");
    for f in std::fs::read_dir(dir).unwrap() {
        let name = f.unwrap().file_name().into_string().unwrap();
        if let Some(stem) = name.strip_suffix(".wgsl") {
            assert!(
                PASS_TABLE.iter().any(|e| e.pass.name() == stem),
                "shaders/{name} has no pass-table row"
            );
            assert_eq!(
                restir_gpu::label(
                    PASS_TABLE
                        .iter()
                        .find(|e| e.pass.name() == stem)
                        .unwrap()
                        .pass
                ),
                format!("restir.{stem}")
            );
        }
    }
}

fn check<T: GpuShared>(m: &naga::Module, layouter: &naga::proc::Layouter) {
    let (handle, ty) = m
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(T::WGSL_NAME))
        .unwrap_or_else(|| panic!("struct {} missing from WGSL", T::WGSL_NAME));
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{} is not a struct", T::WGSL_NAME)
    };
    assert_eq!(
        *span as usize,
        std::mem::size_of::<T>(),
        "{}: WGSL size {} vs Rust {}",
        T::WGSL_NAME,
        span,
        std::mem::size_of::<T>()
    );
    assert_eq!(layouter[handle].size as usize, std::mem::size_of::<T>());
    let rust = T::rust_fields();
    assert_eq!(members.len(), rust.len(), "{}: field count", T::WGSL_NAME);
    for (m, (name, offset)) in members.iter().zip(rust) {
        assert_eq!(
            m.name.as_deref(),
            Some(name),
            "{}: field order",
            T::WGSL_NAME
        );
        assert_eq!(
            m.offset as usize,
            offset,
            "{}.{}: WGSL offset {} vs Rust {}",
            T::WGSL_NAME,
            name,
            m.offset,
            offset
        );
    }
}

#[test]
fn shared_structs_match_naga_layout() {
    let m = module(Pass::SpatialReuse);
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(m.to_ctx()).unwrap();
    check::<Primitive>(&m, &layouter);
    check::<Material>(&m, &layouter);
    check::<PointLight>(&m, &layouter);
    check::<AliasEntry>(&m, &layouter);
    check::<BvhNode>(&m, &layouter);
    check::<Camera>(&m, &layouter);
    check::<FrameUniforms>(&m, &layouter);
    check::<PassUniforms>(&m, &layouter);
    check::<GBufferEntry>(&m, &layouter);
    check::<Reservoir>(&m, &layouter);
}

#[test]
fn memory_budget_per_pixel() {
    assert!(
        std::mem::size_of::<Reservoir>() <= 32,
        "a stored reservoir is at most 32 bytes"
    );
    assert!(
        std::mem::size_of::<GBufferEntry>() <= 48,
        "a G-buffer entry is at most 48 bytes"
    );
}
