//! naga checks of the assembled shaders against the tables: every pass validates, its
//! workgroup size and the buffers it touches are the pass table's, every binding is the
//! resource table's, overrides are `Mode`'s, shared structs have Rust's layout, every
//! WGSL file is reachable from a pass, and every shared WGSL function has a Rust twin.

use super::*;
use restir_frame::resources::{resource, RESOURCES};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn module(pass: Pass) -> (naga::Module, naga::valid::ModuleInfo) {
    let src = shader_source(pass);
    let m = naga::front::wgsl::parse_str(&src)
        .unwrap_or_else(|e| panic!("{}: {}", pass.name(), e.emit_to_string(&src)));
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&m)
    .unwrap_or_else(|e| panic!("{} does not validate: {e:?}", pass.name()));
    (m, info)
}

#[test]
fn every_pass_validates_with_the_table_workgroup_size() {
    for p in Pass::ALL {
        let (m, _) = module(p);
        assert_eq!(m.entry_points.len(), 1, "{}: one entry point", p.name());
        let ep = &m.entry_points[0];
        assert_eq!(ep.name, "main");
        assert_eq!(ep.workgroup_size, p.info().workgroup, "{}", p.name());
    }
}

/// The resources a pass's entry point reads and writes, by naga's analysis of every
/// function it calls.
fn touched(pass: Pass) -> (BTreeSet<String>, BTreeSet<String>) {
    let (m, info) = module(pass);
    let ep = info.get_entry_point(0);
    let (mut reads, mut writes) = (BTreeSet::new(), BTreeSet::new());
    for (h, g) in m.global_variables.iter() {
        let name = g.name.clone().unwrap_or_default();
        if g.binding.is_none() {
            continue; // private variables (the traversal stack)
        }
        let uses = ep[h];
        if uses.contains(naga::valid::GlobalUse::READ) {
            reads.insert(name.clone());
        }
        if uses.contains(naga::valid::GlobalUse::WRITE) {
            writes.insert(name);
        }
    }
    (reads, writes)
}

#[test]
fn each_pass_touches_exactly_the_buffers_its_table_row_lists() {
    for p in Pass::ALL {
        let (reads, writes) = touched(p);
        let set = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<BTreeSet<_>>();
        assert_eq!(reads, set(p.info().reads), "{}: reads", p.name());
        assert_eq!(writes, set(p.info().writes), "{}: writes", p.name());
    }
}

#[test]
fn every_binding_is_a_resource_table_row() {
    let (m, _) = module(Pass::SpatialReuse);
    let mut seen = 0;
    for (_, g) in m.global_variables.iter() {
        let Some(b) = &g.binding else { continue };
        let name = g.name.as_deref().unwrap_or("");
        let r = resource(name);
        assert_eq!((b.group, b.binding), (r.group, r.binding), "{name}");
        seen += 1;
    }
    assert_eq!(seen, RESOURCES.len());
}

/// A pass's pipelines are specialised on the overrides its module reads, as naga finds
/// them (an `Override` expression in any function), and a pass that ignores one is built
/// once whatever its value: `still` changes between frames and only temporal reuse reads it.
#[test]
fn pipelines_specialise_on_the_overrides_their_pass_reads() {
    for pass in Pass::ALL {
        let (m, _) = module(pass);
        let bodies = m.functions.iter().map(|(_, f)| f);
        let mut read = BTreeSet::new();
        for f in bodies.chain(m.entry_points.iter().map(|e| &e.function)) {
            for (_, e) in f.expressions.iter() {
                if let naga::Expression::Override(h) = e {
                    read.insert(m.overrides[*h].name.clone().unwrap());
                }
            }
        }
        let used: BTreeSet<String> = used_overrides(pass).iter().map(|n| n.to_string()).collect();
        assert_eq!(used, read, "{}", pass.name());
        assert_eq!(
            used.contains("STILL"),
            pass == Pass::TemporalReuse,
            "{}",
            pass.name()
        );
    }
}

#[test]
fn overrides_are_the_mode_fields() {
    let (m, _) = module(Pass::Shade);
    let wgsl: BTreeSet<String> = m
        .overrides
        .iter()
        .filter_map(|(_, o)| o.name.clone())
        .collect();
    let mode = Mode::of(&FrameUniforms::default());
    let rust: BTreeSet<String> = mode
        .overrides()
        .iter()
        .map(|(n, _, _)| n.to_string())
        .collect();
    assert_eq!(wgsl, rust);
    for (name, _, _) in mode.overrides() {
        let field = name.to_lowercase();
        assert!(
            FrameUniforms::rust_fields()
                .iter()
                .any(|(f, _)| *f == field),
            "override {name} is no FrameUniforms field"
        );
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
    let size = std::mem::size_of::<T>();
    assert_eq!(
        *span as usize,
        size,
        "{}: WGSL size {span} vs Rust {size}",
        T::WGSL_NAME
    );
    assert_eq!(layouter[handle].size as usize, size);
    let rust = T::rust_fields();
    assert_eq!(members.len(), rust.len(), "{}: field count", T::WGSL_NAME);
    for (m, (name, offset)) in members.iter().zip(rust) {
        assert_eq!(
            m.name.as_deref(),
            Some(name),
            "{}: field order",
            T::WGSL_NAME
        );
        assert_eq!(m.offset as usize, offset, "{}.{name}: offset", T::WGSL_NAME);
    }
}

#[test]
fn shared_structs_match_naga_layout() {
    let (m, _) = module(Pass::SpatialReuse);
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(m.to_ctx()).unwrap();
    check::<Primitive>(&m, &layouter);
    check::<Material>(&m, &layouter);
    check::<TextureInfo>(&m, &layouter);
    check::<TexelQuad>(&m, &layouter);
    check::<PrimUv>(&m, &layouter);
    check::<PrimNormals>(&m, &layouter);
    check::<PrimColors>(&m, &layouter);
    check::<Light>(&m, &layouter);
    check::<Sample>(&m, &layouter);
    check::<AliasEntry>(&m, &layouter);
    check::<LightLink>(&m, &layouter);
    check::<MovedBox>(&m, &layouter);
    check::<BvhNode>(&m, &layouter);
    check::<Camera>(&m, &layouter);
    check::<FrameUniforms>(&m, &layouter);
    check::<PassUniforms>(&m, &layouter);
    check::<GBufferEntry>(&m, &layouter);
    check::<Reservoir>(&m, &layouter);
    assert!(
        std::mem::size_of::<Reservoir>() <= 32,
        "a stored reservoir is at most 32 bytes"
    );
    assert!(
        std::mem::size_of::<GBufferEntry>() <= 64,
        "a G-buffer entry is at most 64 bytes"
    );
}

fn stems(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.strip_suffix(".wgsl").map(str::to_string)
        })
        .collect();
    v.sort();
    v
}

/// Each file under shaders/ is the one its pass (by name) or the pass table (by shared
/// stem) assembles, as it is on disk: wiring a pass to another pass's file, or a file
/// that no pass reaches, fails here.
#[test]
fn every_wgsl_file_is_assembled_by_the_pass_of_its_name() {
    for stem in stems(&repo().join("shaders")) {
        let pass = Pass::ALL.into_iter().find(|p| p.name() == stem);
        let pass = pass.unwrap_or_else(|| panic!("shaders/{stem}.wgsl is no pass's"));
        let disk = std::fs::read_to_string(repo().join(format!("shaders/{stem}.wgsl"))).unwrap();
        assert_eq!(pass_source(pass), disk, "{stem}");
        assert!(shader_source(pass).ends_with(&disk));
    }
    for stem in stems(&repo().join("shaders/shared")) {
        let disk =
            std::fs::read_to_string(repo().join(format!("shaders/shared/{stem}.wgsl"))).unwrap();
        assert_eq!(shared_file(&stem), Some(disk.as_str()), "shared/{stem}");
        assert!(
            Pass::ALL
                .iter()
                .any(|p| p.info().shared.contains(&stem.as_str())),
            "shaders/shared/{stem}.wgsl is used by no pass"
        );
    }
}

/// WGSL functions whose Rust twin has other names, and why.
const TWIN_ALIASES: [(&str, &[&str]); 19] = [
    // The list of pixels that see geometry, which the passes after `gbuffer` run over:
    // the twin walks every pixel and skips the others (`par_pixels_tiled`, `filter`).
    ("active_pixel", &[]),
    ("list_active", &[]),
    // A workgroup's rays into its pass's counter: the twin counts per thread
    // (`count_ray`) and sums the threads' counts after the pass (`take_ray_count`).
    ("count_rays", &["count_ray", "take_ray_count"]),
    // Temporal reuse's pairwise rays traced as one list a workgroup: the twin traces each
    // where `reuse` asks (reuse/mis.rs `source_occluded`), with the same answers.
    ("queued_rays", &[]),
    ("list_rays", &[]),
    ("queue_ray", &[]),
    ("trace_queue", &[]),
    ("finish_listed", &[]),
    // Which BVH a ray goes through: `any_hit_in`'s `previous`.
    ("tree_of", &["any_hit_in"]),
    // The host computes object motions (restir_scene::motion, which also applies them).
    ("object_motion_apply", &[]),
    // The passes' source lists are closures named `source` in the Rust twins.
    ("reuse_source", &[]),
    // The Rust sources say whether they are the previous frame's (`Source::previous`), and
    // `reuse::source_light` takes that instead of the source's number.
    ("source_light", &[]),
    // A hook of the reuse passes: temporal reuse's twin is `visibility_unchanged` in
    // temporal_reuse.rs; spatial reuse has no unchanged sources and never asks.
    ("visibility_unchanged", &[]),
    // Also a hook: temporal reuse's twin is `unchanged_sources_only` in temporal_reuse.rs;
    // spatial reuse passes false to `reuse_pixel`.
    ("unchanged_sources_only", &[]),
    // A hook too: whether the pass keeps its receiver's word, the twin's `receiver_word`
    // (Some in temporal reuse where it has rays, None in spatial reuse).
    ("records_words", &["receiver_word"]),
    // A reservoir's sample, and whether two samples are one: `Reservoir::sample`
    // (restir-frame, beside the struct) and `==` on `Sample` in Rust.
    ("sample_of", &[]),
    // The shader's first reused source, listed once: the twin lists every source once
    // (`reuse`'s `listed`).
    ("source_of", &[]),
    ("same_sample", &[]),
    // The order spatial reuse's workgroups take their tiles in: the twin orders its
    // pixels alike with `restir_cpu::par_pixels_tiled` (lib.rs); neither changes a bit.
    ("swizzled", &[]),
];

/// The top-level functions of a WGSL text that have no twin in the Rust text: `fn name`,
/// or for `type_method` a method `fn method` beside `impl Type`.
fn missing_twins(wgsl: &str, rust: &str, main_twin: &str) -> Vec<String> {
    let mut missing = Vec::new();
    for line in wgsl.lines() {
        let Some(rest) = line.strip_prefix("fn ") else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let has =
            |n: &str| rust.contains(&format!("fn {n}(")) || rust.contains(&format!("fn {n}<"));
        let twin = match name.as_str() {
            "main" => has(main_twin),
            n => match TWIN_ALIASES.iter().find(|(w, _)| *w == n) {
                Some((_, rust_names)) => rust_names.iter().all(|r| has(r)),
                None => {
                    // `type_method` twins `Type::method` (`mis_sum_add`: `MisSum::add`).
                    has(n)
                        || n.match_indices('_').any(|(i, _)| {
                            let ty: String = n[..i]
                                .split('_')
                                .map(|w| format!("{}{}", w[..1].to_uppercase(), &w[1..]))
                                .collect();
                            rust.contains(&format!("impl {ty} ")) && has(&n[i + 1..])
                        })
                }
            },
        };
        if !twin {
            missing.push(name);
        }
    }
    missing
}

/// The Rust module a WGSL file pairs with by stem, in the CPU twin or (RNG) the frame
/// crate: `<stem>.rs`, or for `<a>_<b>` the child module `<a>/<b>.rs`; with its own
/// children, `<stem>/*.rs`.
fn rust_twin(stem: &str) -> String {
    let splits = stem
        .match_indices('_')
        .map(|(i, _)| format!("{}/{}", &stem[..i], &stem[i + 1..]));
    for dir in ["crates/cpu/src", "crates/frame/src"] {
        for module in std::iter::once(stem.to_string()).chain(splits.clone()) {
            let file = repo().join(format!("{dir}/{module}.rs"));
            let Ok(mut s) = std::fs::read_to_string(&file) else {
                continue;
            };
            if let Ok(children) = std::fs::read_dir(repo().join(format!("{dir}/{module}"))) {
                for e in children {
                    let p = e.unwrap().path();
                    if p.extension().is_some_and(|x| x == "rs") {
                        s += &std::fs::read_to_string(p).unwrap();
                    }
                }
            }
            return s;
        }
    }
    panic!("shaders/.../{stem}.wgsl has no Rust module {stem}.rs in crates/cpu or crates/frame")
}

#[test]
fn every_wgsl_function_has_a_rust_twin_of_the_same_name() {
    let mut checked = 0;
    for (dir, stems) in [
        ("shaders/shared", stems(&repo().join("shaders/shared"))),
        ("shaders", stems(&repo().join("shaders"))),
    ] {
        for stem in stems {
            let wgsl = std::fs::read_to_string(repo().join(format!("{dir}/{stem}.wgsl"))).unwrap();
            let missing = missing_twins(&wgsl, &rust_twin(&stem), &stem);
            assert!(
                missing.is_empty(),
                "{dir}/{stem}.wgsl: no Rust twin for {missing:?}"
            );
            checked += wgsl.lines().filter(|l| l.starts_with("fn ")).count();
        }
    }
    assert!(checked > 40, "only {checked} functions checked");
    // The check can fail: a function the Rust side lacks, and a method of a type that
    // the Rust side does not implement, are reported.
    let wgsl = "fn holds(a: u32) -> bool {}\nfn combine_add() {}\nfn lost() {}\n";
    let rust = "pub fn holds(a: u32) -> bool {}\nimpl Mis {\n    fn add() {}\n}\n";
    assert_eq!(missing_twins(wgsl, rust, "x"), ["combine_add", "lost"]);
}
