//! Unit tests of the resource table (resources.rs).

use super::*;
use crate::pass::PASS_TABLE;

#[test]
fn bindings_are_unique_and_dense_per_group() {
    for g in 0..3 {
        let mut b: Vec<u32> = RESOURCES
            .iter()
            .filter(|r| r.group == g)
            .map(|r| r.binding)
            .collect();
        b.sort();
        assert_eq!(b, (0..b.len() as u32).collect::<Vec<_>>(), "group {g}");
    }
    let mut names: Vec<_> = RESOURCES.iter().map(|r| r.name).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), RESOURCES.len());
}

#[test]
fn nothing_written_is_bound_read_only() {
    for i in &PASS_TABLE {
        for w in i.writes {
            assert_eq!(
                resource(w).access,
                Access::ReadWrite,
                "{} writes `{w}`",
                i.name
            );
        }
    }
}

#[test]
fn frame_memory_counts_two_gbuffers_three_reservoir_buffers_image_and_tiles() {
    let s = Sizes {
        pixels: 100,
        ..Default::default()
    };
    let total: u64 = frame_memory(&s).iter().map(|(_, b)| b).sum();
    let tiles = (LIGHT_TILE_COUNT * LIGHT_TILE_SIZE) as u64 * 64;
    let uniforms = (2 * size_of::<FrameUniforms>() + size_of::<PassUniforms>()) as u64;
    // Each G-buffer's texture copy is a whole row of texels.
    let copies = 2 * 16 * TEXEL_ROW;
    let ray_counts = (Pass::ALL.len() as u32 * RAY_COUNT_SPREAD * 64) as u64;
    let active = 4 * (100 + ACTIVE_HEADER as u64);
    // A pixel: two G-buffer entries, three reservoirs, its colour and its point-light
    // visibility words, this frame's and the previous frame's.
    assert_eq!(
        total,
        100 * (2 * 64 + 3 * 20 + 16 + 2 * 4) + copies + tiles + uniforms + ray_counts + active
    );
}

#[test]
fn declarations_name_group_binding_access_and_type() {
    assert_eq!(
        resource("gbuffer_out").wgsl(),
        "@group(1) @binding(6) var<storage, read_write> gbuffer_out: array<GBufferEntry>;\n"
    );
    assert!(resource("gbuffer_previous")
        .wgsl()
        .starts_with("@group(1) @binding(2) var gbuffer_previous: texture_2d<u32>;\n"));
    assert_eq!(
        resource("frame_block").wgsl(),
        "@group(1) @binding(0) var<uniform> frame_block: array<FrameUniforms, 2>;\n"
    );
}

/// A texel table's reader takes word w of element i from component w % 4 of texel
/// i T + w / 4: a primitive (48 bytes) is three texels, its `kind` word 3 of the first.
#[test]
fn texel_readers_assemble_each_field_from_its_words() {
    let s = resource("primitives").wgsl();
    assert!(s.starts_with("@group(0) @binding(1) var primitives: texture_2d<u32>;\n"));
    assert!(s.contains("fn primitives_at(i: u32) -> Primitive {"));
    assert!(s.contains("let t2 = textureLoad(primitives, vec2<u32>((i * 3u + 2u) % 4096u, (i * 3u + 2u) / 4096u), 0);"));
    assert!(s.contains("return Primitive(bitcast<vec3<f32>>(vec3<u32>(t0[0], t0[1], t0[2])), t0[3], bitcast<vec3<f32>>(vec3<u32>(t1[0], t1[1], t1[2])), t1[3], bitcast<vec3<f32>>(vec3<u32>(t2[0], t2[1], t2[2])), bitcast<f32>(t2[3]));"), "{s}");
    // A BVH node's vec2 fields straddle texels.
    let n = resource("nodes").wgsl();
    assert!(
        n.contains("vec2<u32>(t1[2], t1[3]), vec2<u32>(t2[0], t2[1])"),
        "{n}"
    );
    // A light's last two texels (edges, index, uv: zero on a point light) are fetched
    // only in a pipeline for a frame with triangles.
    let l = resource("lights").wgsl();
    assert!(
        l.contains("    var t2 = vec4<u32>(0u);\n    var t3 = vec4<u32>(0u);\n    if TRIANGLE_LIGHTS {\n        t2 = textureLoad(lights, "),
        "{l}"
    );
    assert!(l.contains("t1[0], t1[1], t1[2])), bitcast<f32>(t1[3]), bitcast<vec3<f32>>(vec3<u32>(t2[0], t2[1], t2[2])), t2[3]"), "{l}");
    let area = Light::rust_fields()
        .iter()
        .find(|f| f.0 == "area")
        .unwrap()
        .1;
    assert_eq!(area, 12, "the area word is word 3 of texel 0");
    let rows = |n: u64| {
        resource("lights").texel_rows(&Sizes {
            lights: n,
            ..Default::default()
        })
    };
    // 4 texels a light, 4096 a row; an empty list still gets a row.
    assert_eq!((rows(0), rows(1024), rows(1025)), (1, 1, 2));
}

/// WebGPU's default limit of 16 sampled textures a stage (what a portable adapter offers
/// at least; `GpuContext::new` checks the adapter's): more texel tables than that would
/// need another layout.
#[test]
fn the_texel_tables_fit_webgpus_default_limit() {
    assert_eq!(sampled_textures_per_stage(), 13);
    assert!(sampled_textures_per_stage() <= 16);
}
