//! report.json's rays per pixel: the rays `trace` counts in WGSL (`ray_counts`) against
//! those the twin counts (`restir_cpu::traversal::take_ray_count`), pass by pass and frame
//! by frame, in modes where every ray-tracing pass traces. One test in this file: the
//! twin's counters are per thread of rayon's pool, which another test's rays would join.

mod common;
use common::*;
use restir_frame::*;
use restir_gpu::GpuRenderer;

const W: u32 = 96;
const H: u32 = 72;

/// Counts of the two backends over `frames` frames; the G-buffer's exactly (one primary
/// ray a pixel), the others within 0.1% (the backends' floats differ in the last bits,
/// and so, in a few pixels, do the samples whose rays are traced).
fn counts_agree(file: &str, s: &Settings, frames: u32) -> Vec<(Pass, u64)> {
    let ctx = gpu();
    let scene = scene(file);
    let mut g = GpuRenderer::new(&ctx, &scene, W, H).unwrap();
    let mut st = FrameState::new(W, H);
    let mut total: Vec<(Pass, u64)> = Vec::new();
    for f in 0..frames {
        let gpu = g.render_frame(&scene, s, f).unwrap().rays;
        let cpu = restir_cpu::render_frame(&scene, s, f, &mut st).rays;
        let passes: Vec<Pass> = cpu.iter().map(|(p, _)| *p).collect();
        assert_eq!(
            gpu.iter().map(|(p, _)| *p).collect::<Vec<_>>(),
            passes,
            "{file} frame {f}: the passes counted"
        );
        // A still frame after the first holds the GPU's G-buffer (tests/held_gbuffer.rs);
        // the twin traces it again.
        let held = f > 0 && scene.at(f).frame_uniforms(s, W, H, f).still == 1;
        for ((pass, n_gpu), (_, n_cpu)) in gpu.iter().zip(&cpu) {
            let what = format!("{file} frame {f} pass {}", pass.name());
            if *pass == Pass::Gbuffer {
                assert_eq!(*n_cpu, (W * H) as u64, "{what}: one primary ray a pixel");
                let want = if held { 0 } else { *n_cpu };
                assert_eq!(*n_gpu, want, "{what}: held {held}");
            } else {
                let slack = (*n_cpu / 1000).max(2);
                assert!(
                    n_gpu.abs_diff(*n_cpu) <= slack,
                    "{what}: {n_gpu} rays counted in WGSL, {n_cpu} by the twin"
                );
            }
            match total.iter_mut().find(|(p, _)| p == pass) {
                Some((_, t)) => *t += n_cpu,
                None => total.push((*pass, *n_cpu)),
            }
        }
    }
    total
}

fn rays(total: &[(Pass, u64)], pass: Pass) -> u64 {
    total
        .iter()
        .find(|(p, _)| *p == pass)
        .map_or(0, |(_, n)| *n)
}

#[test]
fn wgsl_counts_the_rays_the_twin_traces() {
    // Biased spatiotemporal reuse: shading traces a ray where reuse could not tell.
    let biased = Settings::default();
    let t = counts_agree("scenes/seed_checker.toml", &biased, 3);
    assert!(
        rays(&t, Pass::Shade) > 0,
        "biased shading traced no ray: {t:?}"
    );
    // Pairwise MIS: two rays a neighbour where the samples differ.
    let pairwise = Settings {
        unbiased: true,
        mis: Mis::Pairwise,
        ..Settings::default()
    };
    let t = counts_agree("scenes/seed_checker.toml", &pairwise, 3);
    assert!(
        rays(&t, Pass::SpatialReuse) > rays(&t, Pass::Visibility),
        "{t:?}"
    );
    // Moving objects: unbiased temporal reuse traces in the previous frame's geometry.
    let temporal = Settings {
        unbiased: true,
        spatial: false,
        ..Settings::default()
    };
    let t = counts_agree("scenes/moving_objects.toml", &temporal, 3);
    assert!(rays(&t, Pass::TemporalReuse) > 0, "{t:?}");
}
