//! The hard cases' checks (tests/hard_cases.rs, tests/hard_numerics.rs): finite
//! reservoirs and images, GPU = CPU twin, and the verify rule on a scenes/hard/ file.

use super::*;
use restir::render::Renderer;
use restir::verify::{verify, Runs};
use restir_gpu::{GpuRenderer, StateTransfer};

pub fn unbiased(w: u32) -> Settings {
    Settings {
        unbiased: true,
        spatial_radius: (30.0 * w as f32 / 800.0).max(3.0),
        ..Settings::default()
    }
}

pub fn finite_state(what: &str, s: &FrameState) {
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
pub fn agree(what: &str, gpu: &[[f32; 4]], cpu: &[[f32; 4]], frac: f64) {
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
pub fn hard_case(file: &str) {
    let w = scene(file).film.width;
    hard_case_with(file, &unbiased(w));
}

pub fn hard_case_with(file: &str, s: &Settings) {
    hard_case_runs(file, s, 32, false);
}

/// GPU against CPU over 4 frames, then verify with `runs` runs (on the CPU twin when
/// `on_cpu`: heavy-tailed cases need many runs, which the twin renders faster).
pub fn hard_case_runs(file: &str, s: &Settings, runs: u32, on_cpu: bool) {
    let ctx = gpu();
    let scene = scene(file);
    let (w, h) = (scene.film.width, scene.film.height);
    finite_and_agree(file, s);
    let mut r = Renderer::new((!on_cpu).then_some(&ctx), &scene, w, h).unwrap();
    let rep = verify(&mut r, &scene, s, Runs::from(runs), 4, (w, h), |_, _| {})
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

/// GPU against CPU over 4 frames, finite everywhere (no verify: the case's rare samples
/// carry its energy, beyond what a test's runs can see).
pub fn finite_and_agree(file: &str, s: &Settings) {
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
