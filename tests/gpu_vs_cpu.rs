//! The GPU passes against their CPU twins: per pass from identical uploaded inputs, then
//! whole runs. Needs a Vulkan adapter (lavapipe on machines without a GPU).

mod common;
use common::twin_compare::*;
use common::*;
use restir_frame::*;
use restir_gpu::{GpuRenderer, StateTransfer};

const W: u32 = 160;
const H: u32 = 120;

/// Every dispatch of frame 2 (after two frames of history), from the CPU twin's state.
fn per_pass(scene_file: &str, settings: Settings) {
    per_pass_at(scene_file, settings, 2);
}

/// Frame `frame` (of an animation: that frame's scene), pass by pass, from the CPU twin's state.
fn per_pass_at(scene_file: &str, settings: Settings, frame: u32) {
    let ctx = gpu();
    let loaded = scene(scene_file);
    let mut state = cpu_frames(&loaded, &settings, W, H, frame);
    let scene = loaded.at(frame);
    let mut u = scene.frame_uniforms(&settings, W, H, frame);
    state.start_frame(&mut u, frame); // as `render_frame` starts it
    let mut gpu = GpuRenderer::new(&ctx, &loaded, W, H).unwrap();
    gpu.set_frame(&scene);
    let mut checked = Vec::new();
    for d in settings.schedule() {
        gpu.write_state(&state).unwrap();
        gpu.run(&u, &[d]).unwrap();
        let got = gpu.read_state().unwrap();
        restir_cpu::run_dispatch(&scene, &u, &d, &mut state);
        let what = format!("{scene_file} {}[{}]", d.pass.name(), d.iteration);
        match d.pass {
            Pass::Gbuffer => compare_gbuffers(&got.gbuffer_current, &state.gbuffer_current),
            // Integer draws and one float comparison per entry: bit-identical.
            Pass::PresampleLights => {
                let same = got
                    .light_tiles
                    .iter()
                    .zip(&state.light_tiles)
                    .filter(|(g, c)| g == c)
                    .count();
                assert_eq!(same, state.light_tiles.len(), "{what}: light tiles differ");
                let distinct: std::collections::HashSet<u32> =
                    state.light_tiles.iter().map(|e| e.index).collect();
                // The tree's tiles hold each block's nearby lights: fewer distinct ones.
                let share = match settings.light_sampler {
                    LightSamplerKind::Tree => 4,
                    _ => 2,
                };
                assert!(
                    distinct.len() * share > scene.lights.len(),
                    "{what}: tiles hold only {} distinct lights: the comparison is too weak",
                    distinct.len()
                );
            }
            Pass::Shade => {
                compare_images(&what, &got.image, &state.image, 0.999, 1e-4);
                compare_reservoirs(&format!("{what} stored"), &got.stored, &state.stored);
            }
            _ => compare_reservoirs(&what, got.slot(d.output), state.slot(d.output)),
        }
        let words = got.point_visibility == state.point_visibility;
        assert!(words, "{what}: the point-light visibility words differ");
        checked.push(d.pass);
    }
    for p in Pass::ALL {
        let scheduled =
            p != Pass::PresampleLights || settings.light_sampler == LightSamplerKind::Presampled;
        assert!(
            !scheduled || checked.contains(&p),
            "{} was not compared",
            p.name()
        );
    }
}

/// Moving frames: the camera moved, lights moved, appeared, vanished and were reordered.
#[test]
fn per_pass_on_moving_frames_matches_cpu_twin() {
    for (file, frame) in [
        ("scenes/moving_camera.toml", 7),
        ("scenes/moving_lights.toml", 5),
        ("scenes/moving_lights.toml", 9),
        ("scenes/moving_objects.toml", 6),
        ("scenes/moving_emitter.toml", 5),
        ("scenes/moving_cornell.toml", 6),
        ("scenes/moving_textured.toml", 6),
        ("scenes/moving_glossy.toml", 6),
        ("scenes/moving_showcase.toml", 6),
        ("scenes/moving_sunlit.toml", 6),
    ] {
        for mis in [Mis::OneOverZ, Mis::Pairwise] {
            per_pass_at(
                file,
                Settings {
                    mis,
                    ..scaled_settings(W, true)
                },
                frame,
            );
        }
        per_pass_at(file, scaled_settings(W, false), frame);
    }
    for mis in [Mis::OneOverZ, Mis::Pairwise] {
        let permuted = Settings {
            temporal_permutation: true,
            mis,
            ..scaled_settings(W, true)
        };
        per_pass_at("scenes/moving_objects.toml", permuted, 6);
    }
    let boosted = Settings {
        disocclusion_neighbors: 12,
        point_ris: PointRis::Exact,
        ..scaled_settings(W, true)
    };
    per_pass_at("scenes/moving_camera.toml", boosted, 7);
}

#[test]
fn per_pass_biased_matches_cpu_twin() {
    per_pass("scenes/seed_checker.toml", scaled_settings(W, false));
}

#[test]
fn per_pass_unbiased_matches_cpu_twin() {
    per_pass("scenes/seed_checker.toml", scaled_settings(W, true));
}

#[test]
fn per_pass_unbiased_pairwise_matches_cpu_twin() {
    // Point lights weighed by their drawn candidates, and selected exactly (the default).
    for point_ris in [PointRis::Counted, PointRis::Exact] {
        per_pass(
            "scenes/seed_checker.toml",
            Settings {
                mis: Mis::Pairwise,
                point_ris,
                ..scaled_settings(W, true)
            },
        );
    }
}

#[test]
fn per_pass_reuse_visibility_matches_cpu_twin() {
    per_pass(
        "scenes/seed_checker.toml",
        Settings {
            reuse_visibility: true,
            ..scaled_settings(W, true)
        },
    );
    per_pass(
        "scenes/seed_checker.toml",
        Settings {
            reuse_visibility: true,
            ..scaled_settings(W, false)
        },
    );
}

#[test]
fn per_pass_unbiased_balance_two_iterations_matches_cpu_twin() {
    per_pass(
        "scenes/seed_checker.toml",
        Settings {
            mis: Mis::Balance,
            spatial_iterations: 2,
            ..scaled_settings(W, true)
        },
    );
}

/// Four unbiased frames, each backend on its own. A pass's rare disagreements (a
/// selection decided by the last bit of a float sum, at most 0.1% of pixels) spread to
/// the pixels that reuse them over later passes and frames, so a whole run is held to
/// 99% of pixels within 1e-3 and the mean luminance within 1e-3.
#[test]
fn whole_unbiased_run_matches_cpu_twin() {
    let ctx = gpu();
    let scene = scene("scenes/seed_checker.toml");
    let settings = scaled_settings(W, true);
    let cpu = cpu_frames(&scene, &settings, W, H, 4);
    let mut gpu = GpuRenderer::new(&ctx, &scene, W, H).unwrap();
    for f in 0..4 {
        gpu.render_frame(&scene, &settings, f).unwrap();
    }
    let img = gpu.read_image().unwrap();
    compare_images("4-frame unbiased run", &img, &cpu.image, 0.99, 1e-3);
}

#[test]
fn empty_scene_and_single_primitive() {
    let ctx = gpu();
    let empty = TINY.split("[[spheres]]").next().unwrap().to_string()
        + "[[lights]]\nposition = [0.0, 0.0, 5.0]\ncolor = [1.0, 1.0, 1.0]\nintensity = 10.0\n";
    let single = TINY.split("[[quads]]").next().unwrap().to_string()
        + "[[lights]]\nposition = [0.0, 0.0, 5.0]\ncolor = [1.0, 1.0, 1.0]\nintensity = 10.0\n";
    for (text, expect_hits) in [(empty, false), (single, true)] {
        let scene = scene_from(&text);
        let s = Settings {
            unbiased: true,
            ..Settings::default()
        };
        let cpu = cpu_frames(&scene, &s, 16, 16, 2);
        let mut g = GpuRenderer::new(&ctx, &scene, 16, 16).unwrap();
        for f in 0..2 {
            g.render_frame(&scene, &s, f).unwrap();
        }
        let got = g.read_state().unwrap();
        let hits = cpu.gbuffer_current.iter().filter(|e| e.hit != 0).count();
        assert_eq!(hits > 0, expect_hits);
        assert_eq!(
            got.gbuffer_current.iter().filter(|e| e.hit != 0).count(),
            hits
        );
        compare_images("tiny", &got.image, &cpu.image, 1.0, 1e-4);
        assert!(restir_eval::all_finite(&got.image));
    }
}

#[test]
fn per_pass_power_sampler_on_many_lights_matches_cpu_twin() {
    for unbiased in [true, false] {
        per_pass(
            "scenes/many_lights.toml",
            Settings {
                light_sampler: LightSamplerKind::Power,
                ..scaled_settings(W, unbiased)
            },
        );
    }
}

#[test]
fn per_pass_presampled_lights_on_many_lights_match_cpu_twin() {
    for unbiased in [true, false] {
        per_pass(
            "scenes/many_lights.toml",
            Settings {
                light_sampler: LightSamplerKind::Presampled,
                ..scaled_settings(W, unbiased)
            },
        );
    }
}

/// The light tree's tiles (`presample_lights` walking the tree at each block's centre,
/// `initial_ris` drawing from its block's tile) on point lights and emissive triangles.
#[test]
fn per_pass_light_tree_matches_cpu_twin() {
    for file in ["scenes/many_lights.toml", "scenes/cornell_box.toml"] {
        for unbiased in [true, false] {
            per_pass(
                file,
                Settings {
                    light_sampler: LightSamplerKind::Tree,
                    ..scaled_settings(W, unbiased)
                },
            );
        }
    }
}

/// Frames of at most FEW_LIGHTS_MAX lights, which `initial_ris` reads once a pixel: the
/// Cornell box's two triangles, and a quad beside a point light (three lights).
#[test]
fn per_pass_few_lights_matches_cpu_twin() {
    for file in ["scenes/cornell_box.toml", "scenes/hard/far_object.toml"] {
        per_pass(file, scaled_settings(W, false));
        let pairwise = Settings {
            mis: Mis::Pairwise,
            ..scaled_settings(W, true)
        };
        per_pass(file, pairwise);
    }
}

#[test]
fn per_pass_perspective_matches_cpu_twin() {
    per_pass("scenes/seed_perspective.toml", scaled_settings(W, true));
    // A real scanned mesh (the Stanford bunny, 3,674 triangles) read from its OBJ file.
    let pairwise = Settings {
        mis: Mis::Pairwise,
        ..scaled_settings(W, true)
    };
    per_pass("scenes/bunny.toml", pairwise);
}

/// Base-colour textures from a glTF file (mirrored-repeat and clamp-to-edge) and from the
/// scene file (repeat), and vertex colours: the G-buffer's albedo, and every pass after it.
#[test]
fn per_pass_with_textures_matches_cpu_twin() {
    let file = "scenes/textured_box.toml";
    let s = scene(file);
    let wraps: Vec<u32> = s.textures.iter().map(|t| t.wrap).collect();
    let (mirror_clamp, repeat) = (WRAP_MIRROR | WRAP_CLAMP << 2, WRAP_REPEAT);
    assert!(
        wraps.contains(&mirror_clamp) && wraps.contains(&repeat),
        "{wraps:?}"
    );
    per_pass(file, scaled_settings(W, true));
}

/// Glossy materials (glTF's metallic-roughness BRDF): the G-buffer's view and gloss, and
/// the view-dependent target in every pass, biased and unbiased.
#[test]
fn per_pass_with_glossy_materials_matches_cpu_twin() {
    let file = "scenes/glossy.toml";
    assert!(scene(file).glossy);
    per_pass(file, scaled_settings(W, true));
    per_pass(file, scaled_settings(W, false));
}

/// A directional light (no falloff, shadow rays to its far point) beside a point light
/// and an emitter, under the uniform, power and tree samplers.
#[test]
fn per_pass_with_a_directional_light_matches_cpu_twin() {
    let file = "scenes/sunlit.toml";
    assert!(scene(file).lights.iter().any(|l| l.area < 0.0));
    for light_sampler in [
        LightSamplerKind::Uniform,
        LightSamplerKind::Power,
        LightSamplerKind::Tree,
    ] {
        let s = scaled_settings(W, true);
        per_pass(file, Settings { light_sampler, ..s });
    }
}

/// Emission textures (ClearCoatTest's labels: 36 textured emitters among glossy spheres):
/// every target's per-point emission and the camera-visible labels.
#[test]
fn per_pass_with_emission_textures_matches_cpu_twin() {
    let file = "scenes/clearcoat.toml";
    assert_eq!(scene(file).emitter_textures.len(), 36);
    per_pass(file, scaled_settings(W, true));
}

/// Vertex normals: the glTF engine's (121,496 triangles), interpolated in `gbuffer`.
#[test]
fn per_pass_with_vertex_normals_matches_cpu_twin() {
    let file = "scenes/engine.toml";
    assert!(!scene(file).prim_normals.is_empty());
    per_pass(file, scaled_settings(W, true));
}

/// Emissive triangles (the Cornell box's ceiling light): samples are points on them, drawn
/// by both twins from the same random numbers, in every sampler and MIS mode.
#[test]
fn per_pass_with_triangle_lights_matches_cpu_twin() {
    let file = "scenes/cornell_box.toml";
    per_pass(file, scaled_settings(W, true));
    per_pass(file, scaled_settings(W, false));
    per_pass(
        file,
        Settings {
            mis: Mis::Pairwise,
            ..scaled_settings(W, true)
        },
    );
    per_pass(
        file,
        Settings {
            light_sampler: LightSamplerKind::Presampled,
            ..scaled_settings(W, true)
        },
    );
}

/// Sizes that are not multiples of `gbuffer`'s 64x1 strips: every pixel is written, the
/// edge ones included, and the run matches the CPU twin. 100x75 has a full band of
/// `gbuffer`'s swizzled strips and a part of one (`swizzled`, 64 rows a band).
#[test]
fn odd_image_sizes_match_cpu_twin() {
    let ctx = gpu();
    let scene = scene("scenes/seed_checker.toml");
    for (w, h) in [(1, 1), (37, 17), (333, 17), (100, 75)] {
        let settings = scaled_settings(w, true);
        let cpu = cpu_frames(&scene, &settings, w, h, 2);
        let mut g = GpuRenderer::new(&ctx, &scene, w, h).unwrap();
        // Poison the image so that an unwritten pixel cannot pass as black.
        let mut poisoned = FrameState::new(w, h);
        poisoned.image.iter_mut().for_each(|p| *p = [f32::NAN; 4]);
        g.write_state(&poisoned).unwrap();
        for f in 0..2 {
            g.render_frame(&scene, &settings, f).unwrap();
        }
        let img = g.read_image().unwrap();
        assert!(
            restir_eval::all_finite(&img),
            "{w}x{h}: a pixel was not written"
        );
        compare_images(&format!("{w}x{h}"), &img, &cpu.image, 0.99, 1e-3);
    }
}
