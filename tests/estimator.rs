//! Estimator truth on the seed scene: unbiased ReSTIR averaged over 32 seeds keeps the
//! exact reference's energy within 1%, with no NaN or Inf anywhere; the same check
//! rejects the biased 1/M combination, which shows that it has the power to fail.

mod common;
use common::*;
use restir_frame::*;
use restir_gpu::{GpuRenderer, StateTransfer};

const W: u32 = 160;
const H: u32 = 120;
const SEEDS: u32 = 32;
const FRAMES: u32 = 4;

/// Mean over seeds of the last frame's image energy, divided by the reference's.
fn energy_ratio(settings: &Settings) -> f64 {
    let ctx = gpu();
    let scene = scene("scenes/seed_checker.toml");
    let u = scene.frame_uniforms(&settings, W, H, 0);
    let reference = restir_cpu::reference(&scene, &u);
    let mut g = GpuRenderer::new(&ctx, &scene, W, H).unwrap();
    let mut sum = 0.0;
    for seed in 0..SEEDS {
        let s = Settings {
            seed,
            ..settings.clone()
        };
        // A fresh history per seed: empty stored reservoirs and G-buffers.
        g.write_state(&FrameState::new(W, H)).unwrap();
        for f in 0..FRAMES {
            g.render_frame(&scene, &s, f).unwrap();
        }
        let st = g.read_state().unwrap();
        assert!(
            restir_eval::all_finite(&st.image),
            "seed {seed}: NaN or Inf in the image"
        );
        for r in st.a.iter().chain(&st.b).chain(&st.stored) {
            assert!(
                r.w.is_finite() && r.m.is_finite() && r.w >= 0.0,
                "seed {seed}: bad reservoir {r:?}"
            );
        }
        sum += mean_luminance(&st.image);
    }
    let ratio = sum / SEEDS as f64 / mean_luminance(&reference);
    eprintln!("{settings:?}: energy ratio over {SEEDS} seeds = {ratio:.5}");
    ratio
}

#[test]
fn unbiased_restir_keeps_reference_energy_within_one_percent() {
    for (mis, reuse_visibility) in [
        (Mis::OneOverZ, false),
        (Mis::Balance, false),
        (Mis::Pairwise, false),
        (Mis::OneOverZ, true),
    ] {
        let r = energy_ratio(&Settings {
            mis,
            reuse_visibility,
            ..scaled_settings(W, true)
        });
        assert!(
            (r - 1.0).abs() < 0.01,
            "unbiased ({mis:?}, {reuse_visibility}) energy ratio {r:.4} is not within 1% of 1"
        );
    }
}

#[test]
fn the_energy_check_rejects_the_biased_combination() {
    let r = energy_ratio(&scaled_settings(W, false));
    assert!(
        (r - 1.0).abs() >= 0.01,
        "biased energy ratio {r:.4}: the 1% check should have rejected it"
    );
}
