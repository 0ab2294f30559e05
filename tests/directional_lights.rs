//! Directional lights (a `[[lights]]` table's `direction`, KHR_lights_punctual's
//! `directional`): an irradiance that arrives along one direction everywhere, without
//! falloff (restir_scene's directional.rs). The exact reference on a floor under one, with
//! a blocker's parallel shadow, is checked against E albedo cos / pi computed here; the
//! samplers' power weighs it by the scene's cross-section; bad tables are refused by
//! name. GPU = CPU and verify: scenes/sunlit.toml and moving_sunlit.toml
//! (tests/gpu_vs_cpu.rs, tests/verify.rs, tests/motion.rs).

mod common;
use common::*;
use restir_frame::*;

/// `FLOOR_32` and a 1 x 1 blocker 1 unit above its centre, under `light`.
fn floor_scene(light: &str) -> String {
    format!(
        "{FLOOR_32}[[quads]]\norigin = [-0.5, -0.5, 1.0]\nedge_u = [1.0, 0.0, 0.0]\nedge_v = [0.0, 1.0, 0.0]\nmaterial = \"m\"
[[lights]]\n{light}"
    )
}

/// The sun travels along (0.6, 0, -0.8): cos 0.8 on the floor, whose blocker's shadow
/// falls 0.75 along +x, on [0.25, 1.25] x [-0.5, 0.5]; the camera sees the floor in it
/// past x = 0.5. Every other pixel gets E 0.5 0.8 / pi, at any distance.
#[test]
fn the_reference_under_a_directional_light_is_e_cos_with_a_parallel_shadow() {
    let sun = "direction = [0.6, 0.0, -0.8]\ncolor = [1.0, 1.0, 1.0]\nintensity = 2.0\n";
    let s = scene_from(&floor_scene(sun));
    let u = s.frame_uniforms(&Settings::default(), 32, 32, 0);
    let img = restir_cpu::reference(&s, &u);
    let lit = 2.0 * 0.5 * 0.8 / std::f64::consts::PI;
    let (mut shadowed, mut open) = (0, 0);
    for y in 0..32 {
        for x in 0..32 {
            let (px, py) = (-2.0 + (x as f64 + 0.5) / 8.0, 2.0 - (y as f64 + 0.5) / 8.0);
            let on_blocker = px.abs() < 0.5 && py.abs() < 0.5;
            let in_shadow = (0.25..1.25).contains(&px) && py.abs() < 0.5;
            // The blocker's top (its normal +z) is lit as the floor is.
            let want = if in_shadow && !on_blocker { 0.0 } else { lit };
            let got = img[(y * 32 + x) as usize][1] as f64;
            assert!(
                (got - want).abs() <= 1e-5 * want.max(1e-3),
                "pixel ({x}, {y}) at ({px}, {py}): {got} against {want}"
            );
            match (on_blocker, in_shadow) {
                (false, true) => shadowed += 1,
                (false, false) => open += 1,
                _ => {}
            }
        }
    }
    assert!(shadowed >= 48 && open > 800, "{shadowed} {open}");
}

/// The power sampler weighs a directional light as the flux the scene's bounding sphere
/// (radius R) intercepts, E pi R^2, against a point light's 4 pi I; the light tree keeps
/// it apart from the others at its root, in a box at the scene's centre.
#[test]
fn a_directional_light_is_weighed_by_the_scenes_cross_section() {
    let lights = "direction = [0.6, 0.0, -0.8]\ncolor = [1.0, 1.0, 1.0]\nintensity = 2.0
[[lights]]\nposition = [0.0, 0.0, 3.0]\ncolor = [1.0, 1.0, 1.0]\nintensity = 5.0\n";
    let s = scene_from(&floor_scene(lights));
    let r2 = 0.25 * (16.0 + 16.0 + 1.0);
    let want = (2.0 * std::f64::consts::PI * r2) / (4.0 * std::f64::consts::PI * 5.0);
    let got = s.lights[0].pmf as f64 / s.lights[1].pmf as f64;
    assert!((got / want - 1.0).abs() < 1e-5, "{got} against {want}");
    let tree = restir_scene::light_tree::build(&s.lights, &s.emitter_textures);
    let root = tree[0];
    let sun = tree[root.child as usize];
    assert_eq!(
        sun.child, LIGHT_TREE_LEAF,
        "the sun is the root's first child"
    );
    let (c, half) = ([0.0, 0.0, 0.5], r2.sqrt() / (2.0 * 3f64.sqrt()));
    for k in 0..3 {
        assert!(
            (sun.lo[k] as f64 - (c[k] - half)).abs() < 1e-5,
            "{:?}",
            sun.lo
        );
        assert!(
            (sun.hi[k] as f64 - (c[k] + half)).abs() < 1e-5,
            "{:?}",
            sun.hi
        );
    }
}

#[test]
fn bad_directional_lights_are_refused_by_name() {
    let light = |rest: &str| format!("color = [1.0, 1.0, 1.0]\nintensity = 1.0\n{rest}\n");
    let cases = [
        (light("direction = [0.0, 0.0, 0.0]"), "lights[0].direction"),
        (
            light("direction = [0.0, 0.0, -1.0]\nposition = [0.0, 0.0, 1.0]"),
            "lights[0].direction",
        ),
        (light(""), "lights[0]"),
        (
            light("direction = [0.0, 0.0, -1.0]\nspot = { direction = [0.0, 0.0, -1.0], outer_angle = 30.0 }"),
            "lights[0].spot",
        ),
        (
            light("direction = [0.0, 0.0, -1.0]\nkeys = [{ frame = 0, intensity = 2.0 }]")
                + "[animation]\nframes = 4\n",
            "lights[0].keys[0]",
        ),
    ];
    for (text, field) in cases {
        let e = match restir_scene::parse_scene(std::path::Path::new("s.toml"), &floor_scene(&text))
        {
            Ok(_) => panic!("loaded: {text}"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(&format!("field `{field}`")), "{field}: {e}");
    }
}

/// RIS alone and pairwise MIS with temporal and spatial reuse (unbiased) pass verify on
/// scenes/sunlit.toml under the samplers that weigh the sun by its power: the alias
/// table and the light tree's tiles (the uniform sampler: tests/verify.rs).
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_power_and_tree_sampling_pass_under_a_directional_light() {
    let ctx = gpu();
    let scene = scene("scenes/sunlit.toml");
    let mut r = restir::render::Renderer::new(Some(&ctx), &scene, 64, 36).unwrap();
    let ris = Settings {
        temporal: false,
        spatial: false,
        unbiased: true,
        ..Settings::default()
    };
    let pairwise = Settings {
        unbiased: true,
        spatial_radius: 2.4,
        mis: Mis::Pairwise,
        ..Settings::default()
    };
    for (s, frames) in [(ris, 1), (pairwise, 4)] {
        for light_sampler in [LightSamplerKind::Power, LightSamplerKind::Tree] {
            let s = Settings {
                light_sampler,
                ..s.clone()
            };
            let runs = restir::verify::Runs::from(32);
            let out = restir::verify::verify(&mut r, &scene, &s, runs, frames, (64, 36), |_, _| {});
            let rep = out.unwrap().report;
            assert_eq!(rep.verdict, "PASS", "{s:?}: {:?}", rep.reasons);
        }
    }
}

/// The weight bound (docs/numerics.md): a sun of irradiance 1e24 beside a point light
/// counts at its power E R^2 / 4, which the power sampler's pmf of the point light
/// divides by (weight sums to 2e38 at 2^24 candidates; as a point light held at the
/// floor, 1e31): refused by name. At 1e20 it loads.
#[test]
fn a_sun_too_bright_for_f32_weights_is_refused_by_name() {
    let with = |e: &str| {
        floor_scene(&format!(
            "direction = [0.6, 0.0, -0.8]\ncolor = [1.0, 1.0, 1.0]\nintensity = {e}
[[lights]]\nposition = [0.0, 0.0, 3.0]\ncolor = [1.0, 1.0, 1.0]\nintensity = 1.0\n"
        ))
    };
    let path = std::path::Path::new("s.toml");
    assert!(restir_scene::parse_scene(path, &with("1e20")).is_ok());
    let e = match restir_scene::parse_scene(path, &with("1e24")) {
        Ok(_) => panic!("loaded a sun of 1e24"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("field `lights[0].intensity`") && e.contains("too bright"),
        "{e}"
    );
}
