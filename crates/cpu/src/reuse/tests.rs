//! Unit tests of `reuse`: known answers in every MIS mode, and a defect they catch.

use super::*;
use crate::temporal_reuse::TemporalHooks;
use restir_frame::Mis as MisMode;

/// A floor z = 0 under one light at height 2.
const FLOOR: &str = r#"
[film]
width = 4
height = 4
exposure = 1.0
[camera]
projection = "orthographic"
position = [0.0, 0.0, 5.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
view_width = 4.0
[materials.m]
albedo = [0.5, 0.5, 0.5]
[[quads]]
origin = [-2.0, -2.0, 0.0]
edge_u = [4.0, 0.0, 0.0]
edge_v = [0.0, 4.0, 0.0]
material = "m"
[[lights]]
position = [0.5, 0.0, 2.0]
color = [1.0, 1.0, 1.0]
intensity = 3.0
"#;

fn setup(unbiased: bool, mis: MisMode) -> (Scene, FrameUniforms, GBufferEntry) {
    let scene = restir_scene::parse_scene(std::path::Path::new("floor.toml"), FLOOR).unwrap();
    let s = Settings {
        unbiased,
        mis,
        ..Settings::default()
    };
    let u = scene.frame_uniforms(&s, 4, 4, 0);
    let g = GBufferEntry {
        position: [0.0, 0.0, 0.0],
        depth: 5.0,
        normal: [0.0, 0.0, 1.0],
        hit: 1,
        albedo: [0.5, 0.5, 0.5],
        ..Default::default()
    };
    (scene, u, g)
}

const MODES: [(bool, MisMode); 4] = [
    (false, MisMode::OneOverZ),
    (true, MisMode::OneOverZ),
    (true, MisMode::Balance),
    (true, MisMode::Pairwise),
];

fn source(g: GBufferEntry, r: Reservoir, valid: bool, unchanged: bool) -> Source {
    Source {
        valid,
        g,
        previous: false,
        r,
        draw: 1,
        unchanged,
        pixel: NO_PIXEL,
        prev_pixel: NO_PIXEL,
    }
}

#[test]
fn a_reservoir_combined_alone_or_with_rejected_sources_keeps_its_weight() {
    let r = Reservoir {
        light: 0,
        uv: 0,
        w: 0.37,
        m: 5.0,
        visible: 1,
    };
    for (unbiased, mis) in MODES {
        let (scene, u, g) = setup(unbiased, mis);
        for count in [1, 4] {
            let out = reuse(
                (&scene, None, &TemporalHooks(&[], &[], None)),
                &u,
                &g,
                9,
                count,
                false,
                |n| source(g, r, n == 0, false),
            );
            assert_eq!((out.light, out.m), (0, 5.0), "{mis:?} unbiased={unbiased}");
            assert!(
                (out.w - 0.37).abs() <= 1e-6,
                "{mis:?} unbiased={unbiased}: W {}",
                out.w
            );
        }
    }
}

/// Two copies of one reservoir on one surface: every weighting must give back its W
/// with twice its confidence (1/Z: Z = 2M; balance: two equal shares; pairwise: the
/// canonical and the reused copy each get 1/2).
/// `reuse` of two copies of `r` on surface `g`, both marked unchanged.
fn two_on_one_surface(
    scene: &Scene,
    u: &FrameUniforms,
    g: GBufferEntry,
    r: Reservoir,
) -> Reservoir {
    reuse(
        (scene, None, &TemporalHooks(&[], &[], None)),
        u,
        &g,
        9,
        2,
        false,
        |_| source(g, r, true, true),
    )
}

#[test]
fn two_copies_on_one_surface_keep_the_weight_and_add_the_confidence() {
    let r = Reservoir {
        light: 0,
        uv: 0,
        w: 0.8,
        m: 3.0,
        visible: 1,
    };
    for (unbiased, mis) in MODES {
        let (scene, u, g) = setup(unbiased, mis);
        let out = two_on_one_surface(&scene, &u, g, r);
        assert_eq!((out.light, out.m), (0, 6.0), "{mis:?} unbiased={unbiased}");
        assert!(
            (out.w - 0.8).abs() <= 1e-6,
            "{mis:?} unbiased={unbiased}: W {}",
            out.w
        );
    }
}

/// The seed implementation's bug (reuse weights without the neighbour's W) changes
/// the answer of the case above: the check has power.
#[test]
fn the_no_neighbor_w_defect_changes_the_combined_weight() {
    let r = Reservoir {
        light: 0,
        uv: 0,
        w: 0.8,
        m: 3.0,
        visible: 1,
    };
    let (scene, mut u, g) = setup(true, MisMode::OneOverZ);
    u.defect = Defect::NoNeighborW as u32;
    let out = two_on_one_surface(&scene, &u, g, r);
    assert!((out.w - 0.8).abs() > 0.01, "W {}", out.w);
}

/// The floor, with a quad at z = 1 between the origin and the light where `blocked`.
fn floor(blocked: bool) -> Scene {
    let quad = "[[quads]]\norigin = [-0.5, -0.5, 1.0]\nedge_u = [1.25, 0.0, 0.0]\n\
                edge_v = [0.0, 1.0, 0.0]\nmaterial = \"m\"\n";
    let text = format!("{FLOOR}\n{}", if blocked { quad } else { "" });
    restir_scene::parse_scene(std::path::Path::new("floor.toml"), &text).unwrap()
}

/// For counting rays in `scene`: `setup`'s uniforms, the pixel's surface at the origin,
/// and another surface (away from the blocker) that sees the light.
fn ray_case(mis: MisMode) -> (FrameUniforms, GBufferEntry, GBufferEntry) {
    let (_, u, g) = setup(true, mis);
    let lit = GBufferEntry {
        position: [1.8, 1.8, 0.0],
        ..g
    };
    (u, g, lit)
}

/// Light 0's sample with W > 0, and a reservoir holding nothing.
const HELD: Reservoir = Reservoir {
    light: 0,
    uv: 0,
    w: 0.5,
    m: 2.0,
    visible: 1,
};
const EMPTY: Reservoir = Reservoir {
    light: NO_LIGHT,
    w: 0.0,
    ..HELD
};

/// `reuse` at a pixel on surface `g` holding nothing, with three neighbours on surface
/// `other` holding `held`; and the rays it traced (this thread's).
fn traced(
    scene: &Scene,
    u: &FrameUniforms,
    g: GBufferEntry,
    other: GBufferEntry,
    held: [Reservoir; 3],
) -> (Reservoir, u64) {
    let sources = [
        source(g, EMPTY, true, false),
        source(other, held[0], true, false),
        source(other, held[1], true, false),
        source(other, held[2], true, false),
    ];
    crate::traversal::take_thread_rays();
    let ctx: ReuseCtx = (scene, None, &TemporalHooks(&[], &[], None));
    let out = reuse(ctx, u, &g, 9, 4, false, |n| sources[n as usize]);
    (out, crate::traversal::take_thread_rays())
}

/// Pairwise MIS: three neighbours hold the one point light that the pixel (holding
/// nothing) must test, through one ray from it, shared; blocked or not, each neighbour
/// gets its answer (W = 0 under the blocker, W > 0 without).
#[test]
fn pairwise_traces_one_ray_from_the_pixel_to_a_point_light() {
    for lit in [false, true] {
        let scene = floor(!lit);
        let (u, g, other) = ray_case(MisMode::Pairwise);
        let (out, rays) = traced(&scene, &u, g, other, [HELD; 3]);
        assert_eq!(rays, 1, "lit {lit}");
        assert_eq!(out.w > 0.0, lit, "W {}", out.w);
        assert!(!lit || out.light == 0);
    }
}

/// A pixel under a blocker (a quad between it and the light) receives a neighbour's sample
/// that two other neighbours, holding nothing, would need rays for: 1/Z traces the pixel's
/// own ray first and, since it is blocked (W = 0 whatever Z is), none of theirs.
#[test]
fn a_blocked_pixel_traces_no_neighbour_rays() {
    let scene = floor(true);
    let (u, g, lit) = ray_case(MisMode::OneOverZ);
    let held = [HELD, EMPTY, EMPTY];
    let (out, rays) = traced(&scene, &u, g, lit, held);
    assert_eq!((out.light, out.w, out.m), (0, 0.0, 8.0));
    assert_eq!(rays, 1);
    // The neighbours' surface sees the light: unblocked, each of them needs its ray.
    let (out, rays) = traced(&scene, &u, lit, lit, held);
    assert!(out.w > 0.0);
    assert_eq!(rays, 3);
}
