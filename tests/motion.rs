//! ReSTIR in motion: each frame of the moving scenes against its own reference (verify's
//! rule at every frame), the defects motion exposes, the light list's order not mattering.

mod common;
use common::*;
use restir::render::Renderer;
use restir::verify::{verify_frames, Runs};
use restir_frame::*;

// Small images, many runs: 1/Z's heavy tails put 3 of 192 tiles past |z| = 4 now and then
// at 64x48, 192 runs, 16 frames (and pass at 512).
const SIZE: (u32, u32) = (32, 24);

/// Verdicts of every frame of `frames`, on the CPU twin (many runs of whole sequences).
fn verdicts(file: &str, s: &Settings, runs: Runs, frames: u32) -> Vec<String> {
    verdicts_of(&scene(file), file, s, runs, frames)
}

fn verdicts_of(
    scene: &restir_scene::Scene,
    file: &str,
    s: &Settings,
    runs: Runs,
    frames: u32,
) -> Vec<String> {
    let mut r = Renderer::new(None, scene, SIZE.0, SIZE.1).unwrap();
    let all: Vec<u32> = (0..frames).collect();
    verify_frames(&mut r, scene, s, runs, frames, SIZE, &all, |_, _| {})
        .unwrap()
        .into_iter()
        .map(|o| {
            let rep = o.report;
            eprintln!(
                "{file} {:?} {:?} frame {}: energy {:.5} +- {:.5}, block |z| {:.2} -> {} {:?}",
                s.mis,
                (s.temporal, s.spatial),
                rep.frames,
                rep.energy_ratio,
                rep.energy_ratio_se,
                rep.block_z_max_abs,
                rep.verdict,
                rep.reasons
            );
            rep.verdict
        })
        .collect()
}

fn unbiased() -> Settings {
    Settings {
        unbiased: true,
        spatial_radius: 5.0,
        ..Settings::default()
    }
}

/// Every frame passes, at `runs` runs or, where a frame fails, with runs added as verify
/// adds them (up to 16x: 1/Z's heavy tails fail a frame by chance, 14 of 76 sequences at
/// one count, CHANGELOG.md 2026-12-17; moving_lights at 32x24 put a tile at |z| 7.5 at
/// 768 runs and none past 3.4 at 3,072, `--seed 123`; a bias at every count).
fn all_pass(file: &str, s: &Settings, runs: u32) {
    let frames = scene(file).frames().unwrap();
    let v = verdicts(file, s, Runs::from(runs), frames);
    let failing: Vec<usize> = (1..=v.len()).filter(|&f| v[f - 1] != "PASS").collect();
    assert!(failing.is_empty(), "{file} {s:?}: frames {failing:?} fail");
}

/// Every frame of the moving camera: reprojection, disocclusion behind spheres, previous
/// targets at the previous surfaces.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn moving_camera_passes_at_every_frame() {
    let file = "scenes/moving_camera.toml";
    all_pass(file, &unbiased(), 384);
    // Pairwise with the disocclusion boost: pixels without history take 12 neighbours.
    all_pass(
        file,
        &Settings {
            mis: Mis::Pairwise,
            disocclusion_neighbors: 12,
            ..unbiased()
        },
        384,
    );
    all_pass(
        file,
        &Settings {
            spatial: false,
            ..unbiased()
        },
        384,
    );
}

/// Every frame of the moving lights, the frames right after a light switches off, on,
/// appears or vanishes included (frames 4, 5, 9, 11 of 16).
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn moving_lights_pass_at_every_frame() {
    let file = "scenes/moving_lights.toml";
    all_pass(file, &unbiased(), 384);
    all_pass(
        file,
        &Settings {
            mis: Mis::Pairwise,
            ..unbiased()
        },
        384,
    );
    all_pass(
        file,
        &Settings {
            mis: Mis::Balance,
            ..unbiased()
        },
        384,
    );
    all_pass(
        file,
        &Settings {
            spatial: false,
            mis: Mis::Pairwise,
            ..unbiased()
        },
        384,
    );
}

/// Every frame of the moving objects: rolling spheres, a sliding panel, a turning mesh;
/// moving shadows and disocclusions, the previous frame's shadow rays through the
/// previous frame's BVH.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn moving_objects_pass_at_every_frame() {
    let file = "scenes/moving_objects.toml";
    all_pass(file, &unbiased(), 384);
    // Permutation sampling reads a neighbour of the reprojected pixel: still unbiased.
    all_pass(
        file,
        &Settings {
            mis: Mis::Pairwise,
            temporal_permutation: true,
            ..unbiased()
        },
        384,
    );
    all_pass(
        file,
        &Settings {
            mis: Mis::Pairwise,
            ..unbiased()
        },
        384,
    );
}

/// Every frame of the moving emitter (the Cornell box's light sliding under the ceiling):
/// samples are points of triangles that move, their previous targets evaluated where the
/// points were; against each frame's Monte Carlo reference. The light hangs 0.1 mm under
/// the ceiling, which it lights at grazing angles from very close: 1/Z's estimates there
/// are heavy-tailed: at 384 runs frame 5 drew 0.99503 +- 0.00134 (a missing tail); at 1,536
/// every frame is within 0.6 SE (`restir verify --scene scenes/moving_emitter.toml --size
/// 32x24 --frames 6 --runs 1536 --backend cpu --spatial-radius 5 --mis one-over-z --spatial
/// --seed 5000`: 0.99954 +- 0.00073).
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn moving_emitter_passes_at_every_frame() {
    let file = "scenes/moving_emitter.toml";
    all_pass(file, &unbiased(), 1536);
    let pairwise = Settings {
        mis: Mis::Pairwise,
        ..unbiased()
    };
    all_pass(file, &pairwise, 384);
}

/// Every frame of the moving Cornell box (camera and light moving together) and of the
/// creeping camera: the default mode (pairwise MIS, temporal reuse alone, its motion cap),
/// each sample shifted with its emitter and reprojected through the moving camera.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn the_default_mode_passes_at_every_frame_under_motion() {
    let default_mode = Settings {
        spatial_radius: 5.0,
        ..Settings::default_mode()
    };
    all_pass("scenes/moving_cornell.toml", &default_mode, 384);
    all_pass("scenes/creeping_camera.toml", &default_mode, 384);
}

/// Every frame of the moving textured box (camera, the glTF mesh and the coloured
/// triangle moving; textures, vertex normals and colours, a spot light), of the moving
/// glossy spheres (view-dependent targets: the previous frame's from the previous view)
/// and of the moving showcase (96 emitters, spots, textured glossy models): the default
/// mode and 1/Z with spatial reuse.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn moving_textures_and_gloss_pass_at_every_frame() {
    let default_mode = Settings {
        spatial_radius: 5.0,
        ..Settings::default_mode()
    };
    for file in [
        "scenes/moving_textured.toml",
        "scenes/moving_glossy.toml",
        "scenes/moving_showcase.toml",
        "scenes/moving_sunlit.toml",
    ] {
        all_pass(file, &default_mode, 384);
        all_pass(file, &unbiased(), 384);
    }
}

/// The checks can fail: the previous target evaluated at the current surface (invisible
/// under a still camera, where the surfaces are bitwise equal), and reuse without
/// light-id translation.
#[test]
fn motion_defects_fail() {
    for (file, defect) in [
        ("scenes/moving_camera.toml", Defect::PrevTargetAtCurrent),
        ("scenes/moving_lights.toml", Defect::PrevTargetAtCurrent),
        ("scenes/moving_lights.toml", Defect::NoLightTranslation),
        ("scenes/moving_objects.toml", Defect::PrevTargetAtCurrent),
        // The approximation a previous BVH avoids: 0.91 of the energy by frame 16.
        (
            "scenes/moving_objects.toml",
            Defect::PrevVisibilityCurrentGeometry,
        ),
    ] {
        let v = verdicts(
            file,
            &Settings {
                defect,
                ..unbiased()
            },
            // Exactly 128: a bias fails at every count, and more would only cost.
            Runs::exactly(128),
            16,
        );
        let failing = v.iter().filter(|v| *v != "PASS").count();
        assert!(
            failing >= 8,
            "{file} {defect:?}: only {failing} of 16 frames fail"
        );
    }
}

/// The light list reordered every frame or kept in file order: the same references at
/// every frame, the same previous lights through the translation, and both pass.
#[test]
fn reordering_the_light_list_changes_nothing_but_the_random_streams() {
    let file = "scenes/moving_lights.toml";
    let text = std::fs::read_to_string(repo().join(file)).unwrap();
    let plain = text.replace("shuffle_lights = true", "shuffle_lights = false");
    assert_ne!(plain, text);
    let (a, b) = (scene(file), scene_from(&plain));
    for f in 0..16 {
        let (sa, sb) = (a.at(f), b.at(f));
        assert_eq!(sa.lights.len(), sb.lights.len(), "frame {f}");
        let ua = sa.frame_uniforms(&unbiased(), SIZE.0, SIZE.1, f);
        let ra = restir_cpu::reference(&sa, &ua);
        let rb = restir_cpu::reference(&sb, &sb.frame_uniforms(&unbiased(), SIZE.0, SIZE.1, f));
        let diff = ra
            .iter()
            .zip(&rb)
            .map(|(x, y)| (x[0] - y[0]).abs() / x[0].abs().max(1e-30))
            .fold(0.0, f32::max);
        assert!(diff < 1e-5, "frame {f}: references differ by {diff}");
        // Each light of this frame that existed before maps to the same previous light.
        for (k, l) in sa.lights.iter().enumerate() {
            let p = sa.light_links[k].to_previous;
            if p != NO_LIGHT {
                let prev = sa.prev_lights[p as usize];
                let back = sa.light_links[p as usize].to_current;
                assert_eq!(back, k as u32, "frame {f}: translation is not a round trip");
                if f > 0 {
                    let moved =
                        (glam::Vec3::from(prev.position) - glam::Vec3::from(l.position)).length();
                    assert!(moved < 70.0, "frame {f}: light {k} jumped {moved} units");
                }
            }
        }
        if f > 0 && a.animation.as_ref().unwrap().shuffle_lights {
            assert_ne!(
                sa.lights, sb.lights,
                "frame {f}: the shuffle kept file order"
            );
        }
    }
    // Past its end the animation holds: frame 20 is frame 15, and nothing moves.
    let (end, past) = (a.at(15), a.at(20));
    let places = |l: &[Light]| {
        l.iter()
            .map(|l| (l.position, l.emission))
            .collect::<Vec<_>>()
    };
    assert!(places(&past.prev_lights) == places(&past.lights) && past.lights == end.lights);
    assert_ne!(places(&end.prev_lights), places(&end.lights));
    let s = Settings {
        mis: Mis::Pairwise,
        ..unbiased()
    };
    let v = verdicts_of(&b, "moving_lights in file order", &s, Runs::from(384), 16);
    assert!(v.iter().all(|v| v == "PASS"), "in file order: {v:?}");
}

/// An animated render writes every frame (PNG, and EXR when asked), the sequence as an
/// animated PNG beside its reference, and each frame's artefacts in report.json.
#[test]
fn an_animated_render_writes_frames_preview_and_artefacts() {
    let out = std::env::temp_dir().join(format!("restir-motion-{}", std::process::id()));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_restir"))
        .current_dir(repo())
        .args([
            "--scene",
            "scenes/moving_lights.toml",
            "--size",
            "20x15",
            "--frames",
            "6",
        ])
        .args([
            "--reference",
            "--frames-exr",
            "--backend",
            "cpu",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in 1..=6 {
        for name in [".png", ".exr", "_reference.exr"].map(|e| format!("{f:04}{e}")) {
            assert!(out.join("frames").join(&name).is_file(), "{name}");
        }
    }
    // Each frame's reference is that frame's: the lights move.
    let exr = |name: &str| std::fs::read(out.join("frames").join(name)).unwrap();
    assert_ne!(exr("0001_reference.exr"), exr("0006_reference.exr"));
    let apng = std::fs::read(out.join("preview.png")).unwrap();
    let count = |tag: &[u8]| apng.windows(4).filter(|w| *w == tag).count();
    assert_eq!(
        (count(b"acTL"), count(b"fcTL")),
        (1, 6),
        "an animated PNG of 6 frames"
    );
    // IHDR width: the frame and its reference side by side.
    assert_eq!(u32::from_be_bytes(apng[16..20].try_into().unwrap()), 40);
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let frames = report["per_frame"].as_array().unwrap();
    assert!(frames[1]["artefacts"]["flicker"].as_f64().unwrap() > 0.0);
    // Frame 4 loses a light and frame 5 gains one (scenes/moving_lights.toml).
    let lag = report["lag"].as_array().unwrap();
    assert!(
        lag.iter()
            .any(|e| e["frame"] == 4 && e["change"] == "vanished"),
        "{lag:?}"
    );
    assert!(
        lag.iter()
            .any(|e| e["frame"] == 5 && e["change"] == "appeared"),
        "{lag:?}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// `restir verify` on an animation checks all of its frames unless told otherwise (it had
/// checked 4 of 16).
#[test]
fn verify_checks_every_frame_of_an_animation_by_default() {
    let out = std::env::temp_dir().join(format!("restir-verify-frames-{}", std::process::id()));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_restir"))
        .args([
            "verify",
            "--backend",
            "cpu",
            "--runs",
            "2",
            "--size",
            "16x12",
            "--scene",
        ])
        .arg(repo().join("scenes/moving_lights.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        matches!(o.status.code(), Some(0 | 3)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("verify.json")).unwrap()).unwrap();
    let want = scene("scenes/moving_lights.toml").frames().unwrap() as usize;
    assert_eq!(v["per_frame"].as_array().unwrap().len(), want);
    let _ = std::fs::remove_dir_all(&out);
}
