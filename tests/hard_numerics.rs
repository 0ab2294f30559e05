//! Hard cases of floats at their limits (scenes/hard/): exact light and candidate
//! selection, many candidates, weights next to a light touching a surface. Each also
//! passes the checks of tests/hard_cases.rs (common::hard).

mod common;
use common::hard::*;
use common::*;
use restir_frame::*;
use restir_gpu::GpuRenderer;

#[test]
fn light_touching_the_floor_keeps_weights_finite() {
    let file = "scenes/hard/touching_light.toml";
    // Spatial reuse is unbiased here but heavy-tailed (docs/numerics.md: the pixel under
    // the light has a target integral 1e8 times its neighbours'), so verify runs on RIS
    // and temporal reuse; every mode must stay finite and agree between the backends.
    let base = unbiased(4);
    for s in [
        Settings {
            temporal: false,
            spatial: false,
            ..base.clone()
        },
        Settings {
            spatial: false,
            ..base.clone()
        },
    ] {
        hard_case_with(file, &s);
    }
    for mis in [Mis::OneOverZ, Mis::Balance, Mis::Pairwise] {
        finite_and_agree(
            file,
            &Settings {
                mis,
                ..base.clone()
            },
        );
    }
    finite_and_agree(file, &Settings::default());
    let s = scene(file);
    let u = s.frame_uniforms(&Settings::default(), 4, 4, 0);
    let g = restir_cpu::gbuffer_pixel(&s, &u, 2, 1);
    assert_eq!(g.position, [0.5, 0.5, 0.0]);
    let r = restir_cpu::reference::reference_pixel(&s, &u, &g);
    // RAY_EPS times the hit's view depth (10), which is more than its coordinates (0.5)
    // and the light's.
    let eps = (RAY_EPS * 10.0) as f64;
    let near = 0.5 / std::f64::consts::PI * 1e20 / (eps * eps);
    // The second light: d^2 = 1.5^2 + 1.5^2 + 1, cos = 1 / d.
    let d2: f64 = 1.5 * 1.5 * 2.0 + 1.0;
    let far = 0.5 / std::f64::consts::PI * 1e19 / d2 / d2.sqrt();
    let want = near + far;
    assert!(
        (r.x as f64 - want).abs() <= 1e-5 * want,
        "reference {} against {want}",
        r.x
    );
    // At 1e25 a sum of 2^24 weights could overflow: refused, naming the light.
    let text = std::fs::read_to_string(file)
        .unwrap()
        .replace("intensity = 1e20", "intensity = 1e25");
    let Err(e) = restir_scene::parse_scene(std::path::Path::new(file), &text) else {
        panic!("a light that can overflow the weights was accepted");
    };
    assert_eq!(e.field, "lights[0].intensity");
    assert!(
        e.reason.starts_with("too bright for f32 weights"),
        "{}",
        e.reason
    );
}

/// The alias threshold of 1.3e-8 (its exact sampling probability is checked in
/// `restir_scene::lights`): no NaN or Inf with power and presampled lights, GPU = CPU.
#[test]
fn power_sampling_with_an_alias_threshold_far_below_two_to_the_minus_24() {
    let file = "scenes/hard/alias_small_threshold.toml";
    for light_sampler in [LightSamplerKind::Power, LightSamplerKind::Presampled] {
        let s = Settings {
            light_sampler,
            ..unbiased(scene(file).film.width)
        };
        finite_and_agree(file, &s);
    }
}

/// One pixel, three equal lights: the RIS estimate is the weight sum, so a lost or
/// swallowed candidate shows as missing energy (measured: at most 7.6e-5 from 1; one
/// lost block of 4096 at 2^24 candidates would be 2.4e-4). Before blocked sums and the loop limit:
/// lavapipe 0.656 at 100000 candidates, the CPU twin 0.951 at 2^24.
#[test]
fn very_many_candidates_keep_the_reference_energy_on_both_backends() {
    let file = "scenes/hard/many_candidates.toml";
    let scene = scene(file);
    let reference = mean_luminance(&restir_cpu::reference(
        &scene,
        &scene.frame_uniforms(&Settings::default(), 1, 1, 0),
    ));
    let ris = |candidates| Settings {
        candidates,
        temporal: false,
        spatial: false,
        ..Settings::default()
    };
    for m in [1 << 15, 100_000, 1 << 24] {
        let e = mean_luminance(&cpu_frames(&scene, &ris(m), 1, 1, 1).image) / reference;
        assert!((e - 1.0).abs() < 1.5e-4, "CPU, {m} candidates: energy {e}");
    }
    let ctx = gpu();
    let mut g = GpuRenderer::new(&ctx, &scene, 1, 1).unwrap();
    let m = ctx.max_candidates().min(MAX_CANDIDATES);
    g.render_frame(&scene, &ris(m), 0).unwrap();
    let e = mean_luminance(&g.read_image().unwrap()) / reference;
    assert!((e - 1.0).abs() < 1.5e-4, "GPU, {m} candidates: energy {e}");
    if m < MAX_CANDIDATES {
        let err = g.render_frame(&scene, &ris(m + 1), 1).unwrap_err();
        assert!(format!("{err}").contains("loop iterations"), "{err}");
    }
}

/// The BVH's node test at its extremes (docs/numerics.md, "BVH node test"): a direction
/// component of -0, a direction 1e-9 off an axis beside a box face, and a blocker nearer
/// than 1e-4. Our traversal finds each hit; obvhs's own traversal of the same tree misses
/// each (the three things our node test does not copy from it), so each case tells.
#[test]
fn traversal_finds_hits_at_the_node_test_extremes() {
    use glam::Vec3;
    use restir_cpu::traversal::{any_hit, closest_hit};
    let one_quad = |origin: [f32; 3], size: f32| {
        scene_from(&format!(
            "[film]\nwidth = 4\nheight = 4\nexposure = 1.0\n[camera]\n\
             projection = \"orthographic\"\nview_width = 2.0\nposition = [0.0, 0.0, 1.0]\n\
             look_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n\
             [materials.m]\nalbedo = [0.5, 0.5, 0.5]\n[[quads]]\norigin = {origin:?}\n\
             edge_u = [{size}, 0.0, 0.0]\nedge_v = [0.0, {size}, 0.0]\nmaterial = \"m\"\n"
        ))
    };
    let obvhs_hits = |s: &restir_scene::Scene, o: Vec3, d: Vec3, tmax: f32| {
        let ray = obvhs::ray::Ray::new(o.into(), d.into(), 0.0, tmax);
        !s.bvh
            .wide
            .as_ref()
            .unwrap()
            .ray_traverse_miss(ray, |_, id| {
                restir_cpu::geometry::hit_primitive(&s.primitives[id], o, d, 0.0)
            })
    };
    let floor = one_quad([-1.0, -1.0, 0.0], 2.0);
    let cases = [
        // -0: obvhs's plane order (by the direction's sign) and inverse (by the sign bit)
        // disagree, and every box the ray lies in is culled.
        (
            &floor,
            Vec3::new(0.3, 0.2, 1.0),
            Vec3::new(-0.0, 0.0, -1.0),
            1.0,
        ),
        // 1e-9 off the z axis, 8.3e-5 inside the box's face (its pads): obvhs's inverse,
        // clamped at 2^23, ends the slab at t = 700.
        (
            &floor,
            Vec3::new(-1.0 + 1e-6, 0.0, 1000.0),
            Vec3::new(-1e-9, 0.0, -1.0),
            1000.0,
        ),
    ];
    for (s, o, d, t) in cases {
        let hit = closest_hit(s, o, d).map(|h| h.1);
        assert!(
            hit.is_some_and(|h| (h - t).abs() <= 1e-6 * t),
            "{o} {d}: {hit:?}, want {t}"
        );
        assert!(any_hit(s, o, d, 2.0 * t), "{o} {d}");
        assert!(!obvhs_hits(s, o, d, 2.0 * t), "obvhs now finds {o} {d}");
    }
    // A blocker 5e-5 along a shadow ray (a scene scaled by 1e-3 has such distances).
    let blocker = one_quad([-1e-4, -1e-4, 5e-5], 2e-4);
    let (o, d) = (Vec3::ZERO, Vec3::Z);
    assert!(any_hit(&blocker, o, d, 1.0));
    assert!(
        !obvhs_hits(&blocker, o, d, 1.0),
        "obvhs now finds the blocker"
    );
}

/// scenes/hard/axis_rays.toml: primary rays with a -0 component see the floor in every
/// pixel on both backends, and the case passes the hard-case checks.
#[test]
fn rays_with_a_negative_zero_component_see_the_floor() {
    let file = "scenes/hard/axis_rays.toml";
    hard_case(file);
    let s = scene(file);
    let (w, h) = (s.film.width, s.film.height);
    let forward = s.camera.build(w, h).forward[0];
    assert!(forward == 0.0 && forward.is_sign_negative(), "{forward}");
    use restir_gpu::StateTransfer;
    let ctx = gpu();
    let mut g = GpuRenderer::new(&ctx, &s, w, h).unwrap();
    g.render_frame(&s, &Settings::default(), 0).unwrap();
    let got = g.read_state().unwrap();
    let u = s.frame_uniforms(&Settings::default(), w, h, 0);
    for (i, e) in got.gbuffer_current.iter().enumerate() {
        let (x, y) = (i as u32 % w, i as u32 / w);
        assert!(e.hit != 0, "GPU: pixel {x},{y} misses");
        assert!(
            restir_cpu::gbuffer_pixel(&s, &u, x, y).hit != 0,
            "CPU: {x},{y}"
        );
    }
}

/// Hits do not depend on the tree (docs/numerics.md, "BVH node test"): primary rays over
/// the generated height-field mesh through obvhs's medium and fast builds of the same
/// triangles. With boxes padded by 1e-6 of their size, less than the ray test's edge
/// widening, 38 of the 480,000 rays differed.
#[test]
fn hits_do_not_depend_on_the_tree() {
    let text = restir_scene::generate::mesh_scene(TREE_TRIANGLES);
    let medium = scene_from(&text);
    let mut fast = medium.clone();
    (fast.bvh, fast.primitives) = restir_scene::bvh::Bvh::build_with(
        medium.primitives.clone(),
        obvhs::BvhBuildParams::fast_build(),
    )
    .unwrap();
    let (w, h) = TREE_IMAGE;
    let u = medium.frame_uniforms(&Settings::default(), w, h, 0);
    let (mut hits, mut differ) = (0u32, 0u32);
    for y in 0..h {
        for x in 0..w {
            let a = restir_cpu::gbuffer_pixel(&medium, &u, x, y).hit != 0;
            let b = restir_cpu::gbuffer_pixel(&fast, &u, x, y).hit != 0;
            hits += a as u32;
            differ += (a != b) as u32;
        }
    }
    eprintln!(
        "{} rays: {hits} hits, {differ} differ between the trees",
        w * h
    );
    assert!(hits > w * h / 2, "{hits}");
    assert_eq!(differ, 0);
}

const TREE_TRIANGLES: u32 = 1_000_000;
const TREE_IMAGE: (u32, u32) = (800, 600);
