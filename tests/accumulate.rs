//! A still view converges: the default mode's history grows with the frames (but not
//! where a light changes its power, nor past what f32 weights allow); and
//! `--accumulate`, the mean of the frames so far, goes on falling where a history held at
//! 20 times the candidates stops; where every frame changes (a moving camera) each mean
//! holds one frame and the image is bitwise the one without it.

mod common;
use common::repo;
use std::path::Path;
use std::process::Command;

/// A CPU-twin run's report; `extra` flags after the common ones.
fn run(scene: &str, size: &str, frames: &str, out: &Path, extra: &[&str]) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_restir"))
        .args([
            "--backend",
            "cpu",
            "--reference",
            "--size",
            size,
            "--frames",
            frames,
            "--scene",
        ])
        .arg(repo().join(scene))
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("restir-accumulate-{}-{name}", std::process::id()))
}

/// The default mode's still view: its history grows with the frames (the still cap,
/// `STILL_TEMPORAL_CAP`), so its error goes on falling as 1 / frames (relMSE 0.0124 at
/// frame 32, 0.0035 at 128); with the history held at 20 times the candidates it stops
/// by about frame 40 (0.0128, 0.0111), and the mean of its frames goes on (0.0047).
#[test]
fn a_still_view_converges() {
    let (a, b, c) = (tmp("still-acc"), tmp("still"), tmp("still-20"));
    let seed = "scenes/seed_checker.toml";
    let cap_20 = ["--temporal-cap", "20"];
    let acc = run(
        seed,
        "64x48",
        "128",
        &a,
        &["--accumulate", cap_20[0], cap_20[1]],
    );
    let one = run(seed, "64x48", "128", &b, &[]);
    let full = run(seed, "64x48", "128", &c, &cap_20);
    let err = |r: &serde_json::Value, f: usize| r["per_frame"][f]["rel_mse"].as_f64().unwrap();
    assert!(
        err(&one, 127) < 0.4 * err(&one, 31),
        "the default stopped converging: relMSE {} at frame 32, {} at 128",
        err(&one, 31),
        err(&one, 127)
    );
    assert!(err(&one, 127) < 0.5 * err(&full, 127));
    // The mean of frames 64 to 128, of the same first frame.
    assert_eq!(acc["per_frame"][127]["accumulated"], 65);
    assert_eq!(err(&acc, 0), err(&full, 0));
    assert!(
        err(&acc, 127) < 0.6 * err(&full, 127),
        "relMSE at frame 128: {} accumulated, {} not",
        err(&acc, 127),
        err(&full, 127)
    );
    for r in [&acc, &one] {
        let energy = r["per_frame"][127]["energy_ratio"].as_f64().unwrap();
        assert!((energy - 1.0).abs() < 0.01, "energy {energy}");
    }
    for d in [a, b, c] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_moving_camera_starts_the_mean_at_every_frame() {
    let (a, b) = (tmp("moving-acc"), tmp("moving"));
    let acc = run(
        "scenes/moving_camera.toml",
        "32x24",
        "4",
        &a,
        &["--accumulate"],
    );
    run("scenes/moving_camera.toml", "32x24", "4", &b, &[]);
    for f in 0..4 {
        assert_eq!(acc["per_frame"][f]["accumulated"], 1, "frame {f}");
    }
    let read = |d: &Path| std::fs::read(d.join("final.exr")).unwrap();
    assert!(read(&a) == read(&b), "the image changed");
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A light that changes only its power keeps every surface's visibility (`still`) but
/// shortens the history to the motion cap, as motion does: its samples were drawn for the
/// old light; such a frame takes the motion candidates. And the cap never lets a history's
/// M times the bounded weights overflow (`restir_frame::history_cap`: 15 at
/// MAX_CANDIDATES candidates).
#[test]
fn a_light_changing_its_power_shortens_the_history() {
    let text = |keys: &str| {
        format!(
            "[film]\nwidth = 8\nheight = 8\nexposure = 1.0
[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]\nview_width = 4.0
[materials.m]\nalbedo = [0.5, 0.5, 0.5]
[[quads]]\norigin = [-2.0, -2.0, 0.0]\nedge_u = [4.0, 0.0, 0.0]\nedge_v = [0.0, 4.0, 0.0]\nmaterial = \"m\"
[[lights]]\nposition = [0.0, 0.0, 2.0]\ncolor = [1.0, 1.0, 1.0]\nintensity = 1.0\n{keys}
[animation]\nframes = 4\n"
        )
    };
    let settings = restir_frame::Settings {
        temporal_cap: 10_000.0,
        motion_temporal_cap: 5.0,
        motion_candidates: 96,
        ..restir_frame::Settings::default()
    };
    let at = |s: &restir_scene::Scene, f: u32, settings: &restir_frame::Settings| {
        let u = s.at(f).frame_uniforms(settings, 8, 8, f);
        (u.still, u.temporal_cap, u.candidates)
    };
    // Whether a source on the receiver's own surface may take the receiver's targets
    // (`same_lights`: never where a light's power changed), and whether reprojection may
    // skip the object motions (`objects_still`).
    let shortcuts = |s: &restir_scene::Scene, f: u32| {
        let u = s.at(f).frame_uniforms(&settings, 8, 8, f);
        (u.same_lights, u.objects_still)
    };
    let dimming = restir_scene::parse_scene(
        std::path::Path::new("dim.toml"),
        &text("keys = [{ frame = 0, intensity = 1.0 }, { frame = 3, intensity = 4.0 }]"),
    )
    .unwrap();
    let steady = restir_scene::parse_scene(std::path::Path::new("steady.toml"), &text("")).unwrap();
    for f in 1..4 {
        assert_eq!(at(&dimming, f, &settings), (1, 5.0, 96), "frame {f}");
        assert_eq!(at(&steady, f, &settings), (1, 10_000.0, 32), "frame {f}");
        assert_eq!(shortcuts(&dimming, f), (0, 1), "frame {f}");
        assert_eq!(shortcuts(&steady, f), (1, 1), "frame {f}");
    }
    let most = restir_frame::Settings {
        candidates: restir_frame::MAX_CANDIDATES,
        ..settings.clone()
    };
    let top = restir_frame::MAX_CANDIDATES;
    assert_eq!(at(&steady, 1, &most), (1, 15.0, top));
    // Under motion the bound is the motion candidates' (15 at the most, below a cap of 100).
    let most_moving = restir_frame::Settings {
        motion_candidates: top,
        motion_temporal_cap: 100.0,
        ..settings.clone()
    };
    assert_eq!(at(&dimming, 1, &most_moving), (1, 15.0, top));
    // 0: the candidates in every frame.
    let same = restir_frame::Settings {
        motion_candidates: 0,
        ..settings
    };
    assert_eq!(at(&dimming, 1, &same), (1, 5.0, 32));
    // Reuse that reads other pixels' histories keeps Bitterli et al.'s 20.
    assert_eq!(restir_frame::default_temporal_cap(false, false), 10_000.0);
    assert_eq!(restir_frame::default_temporal_cap(true, false), 20.0);
    assert_eq!(restir_frame::default_temporal_cap(false, true), 20.0);
}

/// Under motion a scene of more than 16 lights takes three times the candidates unless told
/// otherwise (`restir_frame::default_motion_candidates`); a scene of few lights keeps its
/// count (0 in the report: as `candidates`).
#[test]
fn many_lights_take_more_candidates_under_motion() {
    let out = tmp("motion_candidates");
    for (scene, extra, want) in [
        ("scenes/many_lights_moving.toml", &[][..], 96),
        (
            "scenes/many_lights_moving.toml",
            &["--candidates", "8"][..],
            24,
        ),
        (
            "scenes/many_lights_moving.toml",
            &["--motion-candidates", "40"][..],
            40,
        ),
        ("scenes/moving_camera.toml", &[][..], 0),
    ] {
        let report = run(scene, "8x8", "1", &out, extra);
        assert_eq!(
            report["settings"]["motion_candidates"], want,
            "{scene} {extra:?}"
        );
    }
    // A sweep's families draw their counts: the options are refused, and nothing written.
    for (option, value) in [("--motion-candidates", "8"), ("--point-ris", "exact")] {
        let o = Command::new(env!("CARGO_BIN_EXE_restir"))
            .args(["sweep", option, value, "--scene"])
            .arg(repo().join("scenes/many_lights_moving.toml"))
            .arg("--out")
            .arg(out.join("sweep"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("is not for it") && err.contains(option),
            "{err}"
        );
        assert!(!out.join("sweep").exists());
    }
    let _ = std::fs::remove_dir_all(&out);
}
