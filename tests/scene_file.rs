//! The seed scene as docs/design.md section 9 describes it, and its exposure.

mod common;
use common::*;
use restir_frame::*;
use restir_scene::*;

#[test]
fn seed_scene_matches_design_section_9() {
    let s = scene("scenes/seed_checker.toml");
    assert_eq!((s.film.width, s.film.height), (800, 600));
    assert_eq!(s.camera.projection, Projection::Orthographic);
    let spheres: Vec<&Primitive> = s
        .primitives
        .iter()
        .filter(|p| p.kind == PRIM_SPHERE)
        .collect();
    assert_eq!(spheres.len(), 96);
    for p in &spheres {
        assert_eq!(p.radius, 22.0);
        let (cx, cy) = (
            (p.p[0] + 400.0 - 25.0) / 50.0,
            (p.p[1] + 300.0 - 25.0) / 50.0,
        );
        assert_eq!(cx.fract(), 0.0);
        assert_eq!(cy.fract(), 0.0);
        assert_eq!((cx as i32 + cy as i32) % 2, 0, "sphere on an odd square");
        assert_eq!(p.p[2], 22.0);
    }
    assert_eq!(
        s.primitives.iter().filter(|p| p.kind == PRIM_QUAD).count(),
        1
    );
    assert_eq!(s.lights.len(), 7);
    let scale = 125.0 * std::f32::consts::PI;
    let l0 = &s.lights[0];
    assert_eq!(l0.position, [-200.0, -200.0, 200.0]);
    for (got, want) in l0
        .emission
        .iter()
        .zip([600.0 * scale, 120.0 * scale, 120.0 * scale])
    {
        assert!((got - want).abs() <= 1e-4 * want);
    }
    // Pixel (x, y) looks down from (x + 0.5 - 400, 299.5 - y, 100).
    let u = s.frame_uniforms(&Settings::default(), 800, 600, 0);
    let (o, d) = restir_cpu::geometry::primary_ray(&u.camera, 800, 600, 0, 0);
    assert_eq!(o.to_array(), [-399.5, 299.5, 100.0]);
    assert_eq!(d.to_array(), [0.0, 0.0, -1.0]);
}

#[test]
fn seed_exposure_clips_under_one_percent_of_the_reference() {
    let s = scene("scenes/seed_checker.toml");
    let u = s.frame_uniforms(&Settings::default(), 800, 600, 0);
    let r = restir_cpu::reference(&s, &u);
    let clipped = restir_eval::clipped_fraction(&r, s.film.exposure);
    assert!(
        clipped < 0.01,
        "{:.2}% of the reference's pixels clip",
        clipped * 100.0
    );
    // ... and the exposure is not so low that the image is dim: at 1.5x it would clip more.
    assert!(restir_eval::clipped_fraction(&r, s.film.exposure * 1.5) > clipped);
}

#[test]
fn checker_and_shadows_in_the_reference() {
    let s = scene("scenes/seed_checker.toml");
    let u = s.frame_uniforms(&Settings::default(), 800, 600, 0);
    let g = |x, y| restir_cpu::gbuffer_pixel(&s, &u, x, y);
    // (25, 25): world (-374.5, 274.5): square cx = 0, cy = 11 (odd, no sphere): albedo 0.9.
    assert_eq!(g(25, 25).albedo, [0.9; 3]);
    // (75, 25): cx = 1, cy = 11: even, a sphere top.
    assert_eq!(g(75, 25).albedo, [0.95; 3]);
    // (51, 1): the corner of that square, beside the sphere: as in the seed, spheres sit on
    // the dark squares.
    assert_eq!(g(51, 1).albedo, [0.1; 3]);
    assert!((g(75, 25).position[2] - (22.0 + (22.0f32 * 22.0 - 0.5).sqrt())).abs() < 1e-3);
    // Every plane pixel of the reference is lit by at least one light or shadowed by all;
    // somewhere shadows must remove light compared with the unshadowed sum.
    let r = restir_cpu::reference(&s, &u);
    let mut shadowed = 0;
    for i in (0..800 * 600).step_by(97) {
        let e = g(i % 800, i / 800);
        let unshadowed: f32 = s
            .lights
            .iter()
            .map(|l| {
                restir_cpu::geometry::luminance(restir_cpu::geometry::unshadowed(&s, &e, l, 0))
            })
            .sum();
        if restir_eval::luminance(&r[i as usize]) < 0.999 * unshadowed as f64 {
            shadowed += 1;
        }
    }
    assert!(
        shadowed > 100,
        "only {shadowed} sampled pixels lose light to shadows"
    );
}

#[test]
fn perspective_camera_reprojects_every_hit_to_its_pixel() {
    let s = scene("scenes/seed_perspective.toml");
    assert_eq!(s.camera.projection, Projection::Perspective);
    let (w, h) = (s.film.width, s.film.height);
    let u = s.frame_uniforms(&Settings::default(), w, h, 0);
    let (mut hits, mut sky, mut back) = (0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let g = restir_cpu::gbuffer_pixel(&s, &u, x, y);
            if g.hit == 0 {
                sky += 1;
                continue;
            }
            hits += 1;
            let p = restir_cpu::geometry::project(&u.camera, w, h, glam::Vec3::from(g.position));
            if let Some((px, py, depth)) = p {
                if (px, py) == (x, y) && (depth - g.depth).abs() <= 1e-4 * g.depth {
                    back += 1;
                }
            }
        }
    }
    assert!(
        sky > 0 && hits > 0,
        "the view holds both sky ({sky}) and geometry ({hits})"
    );
    assert!(
        back as f64 >= 0.999 * hits as f64,
        "only {back} of {hits} hits reproject to their pixel"
    );
}

#[test]
fn many_emitters_scene_is_the_generator_output() {
    let text = std::fs::read_to_string(repo().join("scenes/many_emitters.toml")).unwrap();
    assert_eq!(
        text,
        restir_scene::generate::many_emitters(4096),
        "regenerate with `restir gen-many-emitters --out scenes/many_emitters.toml`"
    );
    let moving = std::fs::read_to_string(repo().join("scenes/many_emitters_moving.toml")).unwrap();
    assert_eq!(
        moving,
        restir_scene::generate::many_emitters_moving(4096),
        "regenerate with `restir gen-many-emitters --moving-camera --out scenes/many_emitters_moving.toml`"
    );
    assert_eq!(scene_from(&moving).frames(), Some(16));
    let s = scene_from(&text);
    assert_eq!(s.lights.len(), 4096);
    assert!(s.lights.iter().all(|l| l.area > 0.0));
    let (lo, hi) = s.lights.iter().fold((f32::MAX, 0.0f32), |(a, b), l| {
        (a.min(l.area), b.max(l.area))
    });
    assert!(hi / lo > 300.0, "areas span only {:.0}x", hi / lo);
    // Every emitter faces down, toward the floor.
    for l in &s.lights {
        let n = glam::Vec3::from(l.edge1).cross(glam::Vec3::from(l.edge2));
        assert!(n.z < -0.8 * n.length(), "an emitter faces {n}");
    }
}

#[test]
fn many_lights_scene_is_the_generator_output() {
    let text = std::fs::read_to_string(repo().join("scenes/many_lights.toml")).unwrap();
    assert_eq!(
        text,
        restir_scene::generate::many_lights(4096),
        "regenerate with `restir gen-many-lights --out scenes/many_lights.toml`"
    );
    let moving = std::fs::read_to_string(repo().join("scenes/many_lights_moving.toml")).unwrap();
    assert_eq!(
        moving,
        restir_scene::generate::many_lights_moving(4096),
        "regenerate with `restir gen-many-lights --moving-camera --out scenes/many_lights_moving.toml`"
    );
    assert_eq!(scene_from(&moving).frames(), Some(16));
    let s = scene_from(&text);
    assert_eq!(s.lights.len(), 4096);
    let lum: Vec<f32> = s
        .lights
        .iter()
        .map(|l| restir_cpu::geometry::luminance(glam::Vec3::from(l.emission)))
        .collect();
    let (lo, hi) = lum
        .iter()
        .fold((f32::MAX, 0.0f32), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi / lo > 300.0, "intensities span only {:.0}x", hi / lo);
    // The same layout at other counts: the first lights sit where they sit in the 4096 scene.
    let small = scene_from(&restir_scene::generate::many_lights(64));
    assert_eq!(small.lights[5].position, s.lights[5].position);
}

/// The lights' texel reader relies on this (`Light::POINT_TEXELS`): a plain point light of
/// a list is whole in its first two texels, the rest zero (a spot light's axis and falloff
/// are in the rest, a directional light's scene centre too); and a frame's
/// `triangle_lights` says whether either of its lists holds a triangle, a spot or a
/// directional light, so that a pipeline for a frame without one can skip the last two
/// texels of every light.
#[test]
fn point_lights_are_whole_in_their_first_texels_in_every_scene_and_frame() {
    let mut seen = [false; 2];
    for e in std::fs::read_dir(repo().join("scenes")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let base = load_scene(&p).unwrap_or_else(|e| panic!("{e}"));
        let frames = base.animation.as_ref().map_or(1, |a| a.frames);
        for f in 0..frames {
            let s = base.at(f);
            let mut any = false;
            for l in s.lights.iter().chain(&s.prev_lights) {
                let words: &[u32] = bytemuck::cast_slice(std::slice::from_ref(l));
                if l.area.to_bits() == 0 && l.edge1 != [0.0; 3] {
                    // A spot: a unit axis, a falloff that reaches 1 within its cone.
                    let axis = glam::Vec3::from(l.edge1).length();
                    assert!((axis - 1.0).abs() < 1e-6 && l.edge2[0] > 0.0, "{l:?}");
                    any = true;
                } else if l.area.to_bits() == 0 {
                    let past = &words[4 * Light::POINT_TEXELS..];
                    assert!(
                        past.iter().all(|&w| w == 0),
                        "{}: frame {f}: {l:?}",
                        p.display()
                    );
                } else if l.area < 0.0 {
                    // A directional light: its cross-section and the scene's centre.
                    assert!(l.edge1 != [0.0; 3] && l.edge2 == [0.0; 3], "{l:?}");
                    any = true;
                } else {
                    assert!(l.area > 0.0, "{}: frame {f}: {l:?}", p.display());
                    any = true;
                }
            }
            let u = s.frame_uniforms(&Settings::default(), 8, 8, f);
            assert_eq!(u.triangle_lights, any as u32, "{} frame {f}", p.display());
            seen[any as usize] = true;
        }
    }
    assert_eq!(
        seen,
        [true, true],
        "scenes with and without triangle lights"
    );
}

/// `point_targets` (initial RIS looks each candidate's weight up in a per-pixel table of
/// the lights) holds only for a list of at most POINT_TARGET_TABLE point lights, no more
/// than the candidates, drawn from the list rather than from presampled tiles; 2 where the
/// lights are selected exactly.
#[test]
fn point_targets_only_for_few_point_lights_drawn_from_the_list() {
    let scene = |f: &str| load_scene(&repo().join("scenes").join(f)).unwrap();
    let (seed, many, cornell) = (
        scene("seed_checker.toml"),
        scene("many_lights.toml"),
        scene("cornell_box.toml"),
    );
    let flag = |s: &Scene, light_sampler, candidates| {
        let settings = Settings {
            light_sampler,
            candidates,
            ..Settings::default()
        };
        s.frame_uniforms(&settings, 8, 8, 0).point_targets
    };
    use LightSamplerKind::*;
    assert_eq!(flag(&seed, Uniform, 32), 1);
    assert_eq!(flag(&seed, Power, 7), 1, "as many candidates as lights");
    assert_eq!(flag(&seed, Power, 6), 0, "fewer candidates than lights");
    assert_eq!(flag(&seed, Presampled, 32), 0, "presampled tiles");
    assert_eq!(flag(&many, Uniform, 32), 0, "4,096 lights");
    assert!(cornell.lights.len() <= 16, "a few lights, triangles");
    assert_eq!(flag(&cornell, Uniform, 32), 0, "triangles");
    let exact = Settings {
        point_ris: PointRis::Exact,
        ..Settings::default()
    };
    assert_eq!(seed.frame_uniforms(&exact, 8, 8, 0).point_targets, 2);
    assert_eq!(cornell.frame_uniforms(&exact, 8, 8, 0).point_targets, 0);
}

/// `few_lights` (initial RIS reads every light once a pixel, before its candidates) is the
/// light count up to FEW_LIGHTS_MAX and 0 past it, frame by frame.
#[test]
fn few_lights_is_the_light_count_up_to_its_limit() {
    let scene = |f: &str| load_scene(&repo().join("scenes").join(f)).unwrap();
    let count = |s: &Scene, f: u32| {
        s.at(f)
            .frame_uniforms(&Settings::default(), 8, 8, f)
            .few_lights
    };
    assert_eq!(
        count(&scene("cornell_box.toml"), 0),
        2,
        "one quad: two triangles"
    );
    assert_eq!(count(&scene("moving_cornell.toml"), 9), 2);
    assert_eq!(
        count(&scene("hard/far_object.toml"), 0),
        3,
        "a quad and a point"
    );
    assert_eq!(count(&scene("seed_checker.toml"), 0), 0, "seven lights");
    assert_eq!(count(&scene("many_emitters.toml"), 0), 0);
    assert_eq!(restir_frame::FEW_LIGHTS_MAX, 3);
}

/// `still` (temporal reuse takes only unchanged sources and its pipeline traces no ray) holds
/// exactly where nothing moved since the previous frame and no permutation moves the
/// temporal neighbour: every frame of a still scene and frame 0 of an animation (its own
/// previous frame), no later frame of a moving camera, lights or objects. Those frames, and
/// those alone, cap the history at the motion cap.
#[test]
fn still_exactly_where_nothing_moved() {
    let scene = |f: &str| load_scene(&repo().join("scenes").join(f)).unwrap();
    let uniforms = |s: &Scene, f: u32, permutation: bool| {
        let settings = Settings {
            temporal_permutation: permutation,
            temporal_cap: 20.0,
            motion_temporal_cap: 5.0,
            ..Settings::default()
        };
        let u = s.at(f).frame_uniforms(&settings, 8, 8, f);
        (u.still, u.temporal_cap)
    };
    for name in ["seed_checker.toml", "many_lights.toml", "cornell_box.toml"] {
        let s = scene(name);
        for f in 0..3 {
            assert_eq!(uniforms(&s, f, false), (1, 20.0), "{name} frame {f}");
            assert_eq!(
                uniforms(&s, f, true),
                (0, 20.0),
                "{name} frame {f}, permutation"
            );
        }
    }
    for name in [
        "moving_camera.toml",
        "moving_lights.toml",
        "moving_objects.toml",
        "moving_emitter.toml",
        "moving_cornell.toml",
        "many_lights_moving.toml",
        "many_emitters_moving.toml",
    ] {
        let s = scene(name);
        assert_eq!(uniforms(&s, 0, false), (1, 20.0), "{name} frame 0");
        for f in 1..4 {
            assert_eq!(uniforms(&s, f, false), (0, 5.0), "{name} frame {f}");
        }
    }
}

/// `restir gen-mesh` writes the rays bench's mesh: a scene that loads, with the triangles
/// asked for (rounded up to a square grid) and 64 lights; a count out of range is refused.
#[test]
fn gen_mesh_writes_the_bench_mesh() {
    let file = std::env::temp_dir().join(format!("restir-gen-mesh-{}.toml", std::process::id()));
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_restir"))
            .args(args)
            .output()
            .expect("the binary runs")
    };
    let out = file.to_str().unwrap();
    let o = run(&["gen-mesh", "--triangles", "150", "--out", out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = load_scene(&file).unwrap();
    let _ = std::fs::remove_file(&file);
    // ceil(sqrt(75)) = 9 cells a side, two triangles a cell.
    assert_eq!((s.primitives.len(), s.lights.len()), (162, 64));
    for n in ["0", "4194305"] {
        let o = run(&["gen-mesh", "--triangles", n]);
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains("--triangles"));
    }
    // An --out in a folder that is not there is a wrong argument, for every generator.
    for gen in [
        "gen-mesh",
        "gen-many-lights",
        "gen-many-emitters",
        "gen-many-objects",
    ] {
        let o = run(&[gen, "--out", "/nonexistent-restir/x.toml"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{gen}: {err}");
        assert!(
            err.contains("/nonexistent-restir is not a folder"),
            "{gen}: {err}"
        );
    }
}
