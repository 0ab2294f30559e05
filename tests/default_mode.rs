//! The mode a user gets without flags (`Settings::default_mode`: unbiased, pairwise MIS,
//! temporal reuse alone) is what the command line gives, and it keeps the reference's
//! energy at every frame from 1 to 64 on the seed scene, the Cornell box and
//! many_emitters, where the biased 1/M mode (the default before) loses up to 85% of it.

mod common;
use common::*;
use restir_frame::*;
use restir_scene::Scene;
use std::process::Command;

/// The settings a run without mode flags (and with `flags`) reports.
fn reported(flags: &[&str]) -> serde_json::Value {
    let out = std::env::temp_dir().join(format!(
        "restir-default-{}-{}",
        std::process::id(),
        flags.len()
    ));
    let o = Command::new(env!("CARGO_BIN_EXE_restir"))
        .args([
            "--backend",
            "cpu",
            "--size",
            "16x12",
            "--frames",
            "1",
            "--out",
        ])
        .arg(&out)
        .args(flags)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    r["settings"].clone()
}

#[test]
fn the_command_line_default_is_the_default_mode() {
    let want = serde_json::to_value(Settings::default_mode()).unwrap();
    assert_eq!(reported(&[]), want);
    assert_eq!(reported(&["--unbiased"]), want);
    let counted = serde_json::to_value(Settings {
        point_ris: PointRis::Counted,
        ..Settings::default_mode()
    })
    .unwrap();
    assert_eq!(reported(&["--point-ris", "counted"]), counted);
    // The biased 1/M mode with spatial reuse, the default before, by name (with the
    // command line's motion cap and exact point lights, which every mode gets).
    let old = serde_json::to_value(Settings {
        mis: Mis::Pairwise,
        motion_temporal_cap: MOTION_TEMPORAL_CAP,
        point_ris: PointRis::Exact,
        ..Settings::default()
    })
    .unwrap();
    assert_eq!(reported(&["--biased", "--spatial"]), old);
}

/// Per frame 1..=frames, the mean over `runs` seeds of the image's luminance over the
/// reference's, and its standard error (the reference's own included).
fn energy_per_frame(
    scene: &Scene,
    s: &Settings,
    (w, h): (u32, u32),
    runs: u32,
    frames: u32,
) -> Vec<(f64, f64)> {
    let u = scene.frame_uniforms(s, w, h, 0);
    let r = restir_cpu::reference::reference_with_error(
        scene,
        &u,
        restir_cpu::reference::REFERENCE_SAMPLES,
    );
    let e_ref = mean_luminance(&r.image);
    let se_ref = r
        .std_error
        .iter()
        .map(|e| (e[3] as f64).powi(2))
        .sum::<f64>()
        .sqrt()
        / r.std_error.len() as f64;
    let mut sums = vec![(0.0, 0.0); frames as usize];
    for seed in 0..runs {
        let s = Settings {
            seed: 1000 + seed,
            ..s.clone()
        };
        let mut st = FrameState::new(w, h);
        for f in 0..frames {
            restir_cpu::render_frame(scene, &s, f, &mut st);
            let e = mean_luminance(&st.image) / e_ref;
            sums[f as usize].0 += e;
            sums[f as usize].1 += e * e;
        }
    }
    let k = runs as f64;
    sums.iter()
        .map(|&(s1, s2)| {
            let mean = s1 / k;
            let var = ((s2 - k * mean * mean) / (k - 1.0)).max(0.0);
            (mean, (var / k + (se_ref / e_ref).powi(2)).sqrt())
        })
        .collect()
}

/// Frames whose energy is off by more than 1% and 3 standard errors.
fn darkened(e: &[(f64, f64)]) -> Vec<(usize, f64, f64)> {
    e.iter()
        .enumerate()
        .filter(|(_, (m, se))| (m - 1.0).abs() > 0.01 + 3.0 * se)
        .map(|(f, &(m, se))| (f + 1, m, se))
        .collect()
}

#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn the_default_mode_keeps_its_energy_at_every_frame_to_64() {
    let frames = 64;
    for (file, size, runs) in [
        ("scenes/seed_checker.toml", (64, 48), 16),
        ("scenes/cornell_box.toml", (32, 32), 16),
        ("scenes/many_emitters.toml", (64, 36), 48),
    ] {
        let scene = scene(file);
        let radius = (30.0 * size.0 as f32 / 800.0).max(2.0);
        let s = Settings {
            spatial_radius: radius,
            ..Settings::default_mode()
        };
        let e = energy_per_frame(&scene, &s, size, runs, frames);
        let worst = e.iter().map(|(m, _)| (m - 1.0).abs()).fold(0.0, f64::max);
        let se = e.iter().map(|(_, se)| *se).fold(0.0, f64::max);
        eprintln!("{file}: default mode, largest |energy - 1| over {frames} frames {worst:.4} (standard error at most {se:.4})");
        assert!(
            darkened(&e).is_empty(),
            "{file}: frames off: {:?}",
            darkened(&e)
        );
        if file.contains("seed") {
            // The check fails the biased 1/M mode with spatial reuse.
            let b = Settings {
                spatial_radius: radius,
                ..Settings::default()
            };
            let e = energy_per_frame(&scene, &b, size, runs, 16);
            eprintln!("{file}: biased 1/M, energy at frame 16 {:.3}", e[15].0);
            assert!(!darkened(&e).is_empty(), "{file}: the biased mode passed");
        }
    }
}

/// Mean relMSE over frames 2..N of a GPU run of `scene` at 100x75 with `flags`.
fn mean_error_under_motion(scene: &str, flags: &[&str]) -> f64 {
    let out = tmp(&format!("motion-cap-{}", flags.len()));
    let scene = repo().join(scene);
    let mut a = vec!["--scene", scene.to_str().unwrap(), "--size", "100x75"];
    a.extend(["--frames", "40", "--reference", "--backend", "gpu", "--out"]);
    a.push(out.to_str().unwrap());
    a.extend(flags);
    let o = restir(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let frames = r["per_frame"].as_array().unwrap();
    let e: Vec<f64> = frames[1..]
        .iter()
        .map(|f| f["rel_mse"].as_f64().unwrap())
        .collect();
    e.iter().sum::<f64>() / e.len() as f64
}

/// Under the creeping camera (a quarter of a pixel a frame at 100x75) the still view's
/// history cap of 20 lets the error grow frame by frame; the default mode's motion cap keeps it lower (0.049 against
/// 0.090 at 100x75, seed 0, 2026-12-24). The runs are deterministic: this fails only if the
/// motion cap stops acting or stops helping.
#[test]
fn under_motion_a_shorter_history_has_less_error() {
    let scene = "scenes/creeping_camera.toml";
    let capped = mean_error_under_motion(scene, &[]);
    let long = mean_error_under_motion(scene, &["--motion-temporal-cap", "20"]);
    eprintln!("{scene}: mean relMSE over frames 2-40 {capped:.4} (motion cap {MOTION_TEMPORAL_CAP}) against {long:.4} (20)");
    assert!(capped < 0.75 * long, "{capped} against {long}");
}
