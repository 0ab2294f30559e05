//! The numerical hard cases of scenes/hard/ (each file states what it tests and what the
//! right answer is): no NaN or Inf in the image or the reservoirs, the unbiased energy of
//! the reference within the verify rule, and the GPU equal to the CPU twin. The cases of
//! exact sampling and float limits are in tests/hard_numerics.rs.

mod common;
use common::hard::*;
use common::*;
use restir::render::Renderer;
use restir::verify::{verify, Runs};
use restir_frame::*;
use restir_gpu::{GpuRenderer, StateTransfer};

#[test]
fn light_almost_touching_and_lights_far_away() {
    hard_case("scenes/hard/near_light.toml");
}

#[test]
fn intensities_over_twelve_orders_of_magnitude() {
    let file = "scenes/hard/intensity_range.toml";
    hard_case(file);
    // Power sampling through light tiles: pmfs down to 1e-12 of the total, and tiles
    // that hold the weakest lights rarely or never. Its R and B tiles are heavy-tailed
    // (coloured lights drawn rarely): at 128 runs 3 of 108 tiles still show |z| > 4, at
    // 256 none.
    let s = Settings {
        light_sampler: LightSamplerKind::Presampled,
        ..unbiased(scene(file).film.width)
    };
    hard_case_runs(file, &s, 256, true);
}

#[test]
fn grazing_and_in_plane_lights() {
    hard_case("scenes/hard/grazing.toml");
}

#[test]
fn sky_pixels_next_to_geometry() {
    hard_case("scenes/hard/sky.toml");
}

#[test]
fn degenerate_triangles_and_coincident_lights() {
    let s = scene("scenes/hard/degenerate.toml");
    assert_eq!(
        s.primitives
            .iter()
            .filter(|p| p.kind == PRIM_TRIANGLE)
            .count(),
        5
    );
    assert_eq!(s.lights[0].position, s.lights[1].position);
    hard_case("scenes/hard/degenerate.toml");
}

#[test]
fn image_sizes_off_the_workgroup_grid() {
    hard_case("scenes/hard/odd_size.toml");
    // ... and a single pixel.
    let ctx = gpu();
    let scene = scene("scenes/hard/odd_size.toml");
    let s = unbiased(1);
    let mut r = Renderer::new(Some(&ctx), &scene, 1, 1).unwrap();
    let rep = verify(&mut r, &scene, &s, Runs::from(32), 4, (1, 1), |_, _| {})
        .unwrap()
        .report;
    assert_eq!(rep.verdict, "PASS", "1x1: {:?}", rep.reasons);
}

/// Every light behind the surface or occluded: W exactly 0, the image exactly black.
#[test]
fn all_lights_behind_or_occluded_give_exact_zeros() {
    let ctx = gpu();
    let scene = scene("scenes/hard/occluded.toml");
    let (w, h) = (scene.film.width, scene.film.height);
    let u = scene.frame_uniforms(&Settings::default(), w, h, 0);
    assert!(
        restir_cpu::reference(&scene, &u)
            .iter()
            .all(|p| p[..3] == [0.0; 3]),
        "the reference is not black"
    );
    for s in [
        unbiased(w),
        Settings::default(),
        Settings {
            mis: Mis::Pairwise,
            ..unbiased(w)
        },
    ] {
        let cpu = cpu_frames(&scene, &s, w, h, 3);
        let mut g = GpuRenderer::new(&ctx, &scene, w, h).unwrap();
        for f in 0..3 {
            g.render_frame(&scene, &s, f).unwrap();
        }
        for st in [g.read_state().unwrap(), cpu] {
            assert!(
                st.image.iter().all(|p| p[..3] == [0.0; 3]),
                "{s:?}: a pixel is not black"
            );
            for r in st.a.iter().chain(&st.b).chain(&st.stored) {
                assert_eq!(r.w, 0.0, "{s:?}: W = {} where nothing is visible", r.w);
            }
        }
    }
}

/// Scaled by 1e-3 and 1e4: no acne on the open floor (the reference equals the unshadowed
/// sum there) and no light leaking under the wall (exactly 0 behind it).
#[test]
fn tiny_and_huge_scene_scales_have_no_acne_and_no_leaks() {
    for (file, scale) in [
        ("scenes/hard/scale_small.toml", 1e-3f32),
        ("scenes/hard/scale_large.toml", 1e4),
    ] {
        let scene = scene(file);
        let (w, h) = (scene.film.width, scene.film.height);
        let u = scene.frame_uniforms(&Settings::default(), w, h, 0);
        let r = restir_cpu::reference(&scene, &u);
        let (mut lit, mut behind) = (0, 0);
        for i in 0..(w * h) as usize {
            let g = restir_cpu::gbuffer_pixel(&scene, &u, i as u32 % w, i as u32 / w);
            if g.hit == 0 {
                continue;
            }
            let on_floor = g.normal == [0.0, 0.0, 1.0] && g.position[2] == 0.0;
            let p = glam::Vec3::from(g.position) / scale;
            let on_small_sphere = (p - glam::Vec3::new(2.2, 3.0, 0.6)).length() < 0.61;
            let (x, y) = (p.x, p.y);
            let lum = restir_eval::luminance(&r[i]);
            let open: f32 = scene
                .lights
                .iter()
                .map(|l| {
                    restir_cpu::geometry::luminance(restir_cpu::geometry::unshadowed(
                        &scene, &g, l, 0,
                    ))
                })
                .sum();
            if (on_floor && x > 1.2 && y < 1.5) || (on_small_sphere && open > 0.0) {
                assert!(
                    (lum - open as f64).abs() <= 1e-5 * open as f64,
                    "{file}: acne at {p}: {lum} vs {open}"
                );
                lit += 1;
            } else if on_floor && x < 0.8 && y.abs() < 2.0 {
                assert_eq!(lum, 0.0, "{file}: light leaks under the wall at ({x}, {y})");
                behind += 1;
            }
        }
        assert!(
            lit > 100 && behind > 50,
            "{file}: {lit} lit and {behind} shadowed floor pixels checked"
        );
        hard_case(file);
    }
}

/// 1000 frames of temporal reuse on a still camera: M stays capped, weights finite, the
/// GPU still equals the CPU twin, and over 16 independent runs the energy is kept.
#[test]
fn a_thousand_frames_of_temporal_reuse() {
    let ctx = gpu();
    let scene = scene("scenes/hard/long_run.toml");
    let (w, h) = (scene.film.width, scene.film.height);
    let s = Settings {
        spatial: false,
        ..unbiased(w)
    };
    let cap_m = (s.temporal_cap + 1.0) * s.candidates as f32;
    let mut g = GpuRenderer::new(&ctx, &scene, w, h).unwrap();
    for f in 0..1000 {
        g.render_frame(&scene, &s, f).unwrap();
    }
    let got = g.read_state().unwrap();
    finite_state("1000 frames (GPU)", &got);
    let max_m = got.stored.iter().map(|r| r.m).fold(0.0, f32::max);
    assert!(max_m <= cap_m, "M grew to {max_m}, beyond {cap_m}");
    assert!(
        max_m >= 0.9 * cap_m,
        "M only reached {max_m}: the cap was never tested"
    );
    let cpu = cpu_frames(&scene, &s, w, h, 1000);
    agree("after 1000 frames", &got.image, &cpu.image, 0.95);
    let mut r = Renderer::new(None, &scene, w, h).unwrap();
    let rep = verify(&mut r, &scene, &s, Runs::from(16), 1000, (w, h), |_, _| {})
        .unwrap()
        .report;
    assert_eq!(rep.verdict, "PASS", "{:?}", rep.reasons);
}

/// An empty scene and one without lights: a black image and a notice, not a crash.
#[test]
fn empty_scene_and_no_lights_render_black_with_a_notice() {
    for (file, notice) in [
        ("scenes/hard/empty.toml", "no geometry"),
        ("scenes/hard/no_lights.toml", "no lights"),
    ] {
        let out = std::env::temp_dir().join(format!("restir-hard-{}-{notice}", std::process::id()));
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_restir"))
            .args([
                "--scene",
                repo().join(file).to_str().unwrap(),
                "--frames",
                "2",
                "--unbiased",
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{file}: {err}");
        assert!(err.contains(notice), "{file}: no notice in {err}");
        let (_, _, px) = restir_eval::read_exr(&out.join("final.exr")).unwrap();
        assert!(
            px.iter().all(|p| p[..3] == [0.0; 3]),
            "{file}: the image is not black"
        );
    }
}

/// A sphere far off to the side (scenes/hard/far_object.toml) changes no pixel: the image
/// of every mode and the reference are bit for bit those without it, at 1e5, 1e6 and 1e14
/// (shadow-ray offsets and the falloff clamp are local to each hit and ray). With the
/// offset taken from the scene's size, 1e5 had darkened the image 5x.
#[test]
fn a_far_object_changes_no_pixel() {
    let file = "scenes/hard/far_object.toml";
    let text = std::fs::read_to_string(repo().join(file)).unwrap();
    let near = scene_from(text.split_once("# FAR:").unwrap().0);
    let (w, h) = (near.film.width, near.film.height);
    let modes = [
        Settings::default(),
        unbiased(w),
        Settings {
            mis: Mis::Pairwise,
            ..unbiased(w)
        },
    ];
    let u = near.frame_uniforms(&Settings::default(), w, h, 0);
    let want_ref = restir_cpu::reference(&near, &u);
    let want: Vec<_> = modes
        .iter()
        .map(|s| cpu_frames(&near, s, w, h, 3).image)
        .collect();
    assert!(mean_luminance(&want[0]) > 0.01, "the scene is lit");
    for x in ["1e5", "1e6", "1e14"] {
        let far = scene_from(&text.replace("center = [1e14,", &format!("center = [{x},")));
        assert_eq!(far.primitives.len(), near.primitives.len() + 1, "{x}");
        let bits = |img: &[[f32; 4]]| {
            img.iter()
                .flatten()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
        };
        assert!(
            bits(&restir_cpu::reference(&far, &u)) == bits(&want_ref),
            "sphere at x = {x}: the reference changed"
        );
        for (s, want) in modes.iter().zip(&want) {
            let got = cpu_frames(&far, s, w, h, 3).image;
            assert!(
                bits(&got) == bits(want),
                "sphere at x = {x}, {s:?}: mean luminance {} against {}",
                mean_luminance(&got),
                mean_luminance(want)
            );
        }
    }
    hard_case(file);
}
