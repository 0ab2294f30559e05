//! The numerical hard cases of scenes/hard/ (each file states what it tests and what the
//! right answer is): no NaN or Inf in the image or the reservoirs, the unbiased energy of
//! the reference within the verify rule, and the GPU equal to the CPU twin.

mod common;
use common::*;
use restir::render::Renderer;
use restir::verify::verify;
use restir_frame::*;
use restir_gpu::{GpuRenderer, StateTransfer};

fn unbiased(w: u32) -> Settings {
    Settings {
        unbiased: true,
        spatial_radius: (30.0 * w as f32 / 800.0).max(3.0),
        ..Settings::default()
    }
}

fn finite_state(what: &str, s: &FrameState) {
    assert!(
        restir_eval::all_finite(&s.image),
        "{what}: NaN or Inf in the image"
    );
    for r in s.a.iter().chain(&s.b).chain(&s.stored) {
        assert!(
            r.w.is_finite() && r.w >= 0.0 && r.m.is_finite() && r.m >= 0.0,
            "{what}: bad reservoir {r:?}"
        );
    }
}

/// At least `frac` of the pixels of the GPU image within 1e-3 of the CPU twin's.
fn agree(what: &str, gpu: &[[f32; 4]], cpu: &[[f32; 4]], frac: f64) {
    let close = gpu
        .iter()
        .zip(cpu)
        .filter(|(a, b)| {
            (0..3).all(|k| (a[k] - b[k]).abs() <= 1e-3 * a[k].abs().max(b[k].abs()) + 1e-30)
        })
        .count();
    assert!(
        close as f64 >= frac * gpu.len() as f64,
        "{what}: GPU and CPU agree on {close} of {} pixels",
        gpu.len()
    );
}

/// GPU against CPU over 4 unbiased frames, then verify on the GPU.
fn hard_case(file: &str) {
    let w = scene(file).film.width;
    hard_case_with(file, &unbiased(w));
}

fn hard_case_with(file: &str, s: &Settings) {
    hard_case_runs(file, s, 32, false);
}

/// GPU against CPU over 4 frames, then verify with `runs` runs (on the CPU twin when
/// `on_cpu`: heavy-tailed cases need many runs, which the twin renders faster).
fn hard_case_runs(file: &str, s: &Settings, runs: u32, on_cpu: bool) {
    let ctx = gpu();
    let scene = scene(file);
    let (w, h) = (scene.film.width, scene.film.height);
    let s = s.clone();
    let cpu = cpu_frames(&scene, &s, w, h, 4);
    let mut g = GpuRenderer::new(&ctx, &scene, w, h).unwrap();
    for f in 0..4 {
        g.render_frame(&scene, &s, f).unwrap();
    }
    let got = g.read_state().unwrap();
    finite_state(&format!("{file} (GPU)"), &got);
    finite_state(&format!("{file} (CPU)"), &cpu);
    agree(&format!("{file}: 4 frames"), &got.image, &cpu.image, 0.99);
    let mut r = Renderer::new((!on_cpu).then_some(&ctx), &scene, w, h).unwrap();
    let rep = verify(&mut r, &scene, &s, runs, 4, (w, h), |_| {})
        .unwrap()
        .report;
    eprintln!(
        "{file}: energy {:.5} +- {:.5}, tiles {:.2}% -> {}",
        rep.energy_ratio,
        rep.energy_ratio_se,
        100.0 * rep.tile_z_above_4,
        rep.verdict
    );
    assert_eq!(rep.verdict, "PASS", "{file}: {:?}", rep.reasons);
}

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
    let rep = verify(&mut r, &scene, &s, 32, 4, (1, 1), |_| {})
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
                .map(|l| restir_cpu::geometry::luminance(restir_cpu::geometry::unshadowed(&g, l)))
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
    let rep = verify(&mut r, &scene, &s, 16, 1000, (w, h), |_| {})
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

/// GPU against CPU over 4 frames, finite everywhere (no verify: the case's rare samples
/// carry its energy, beyond what a test's runs can see).
fn finite_and_agree(file: &str, s: &Settings) {
    let ctx = gpu();
    let scene = scene(file);
    let (w, h) = (scene.film.width, scene.film.height);
    let cpu = cpu_frames(&scene, s, w, h, 4);
    let mut g = GpuRenderer::new(&ctx, &scene, w, h).unwrap();
    for f in 0..4 {
        g.render_frame(&scene, s, f).unwrap();
    }
    let got = g.read_state().unwrap();
    finite_state(&format!("{file} (GPU)"), &got);
    finite_state(&format!("{file} (CPU)"), &cpu);
    agree(&format!("{file}: 4 frames"), &got.image, &cpu.image, 0.99);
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
