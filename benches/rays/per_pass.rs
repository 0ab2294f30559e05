//! Per pass of a real frame: rays traced per pixel (counted in the CPU twin, which traces
//! the GPU's rays: same state, same random numbers) and milliseconds per million rays on
//! both backends, so that a pass that traces fewer rays and one that traces them faster
//! can be told apart. Writes target/bench/rays_per_pass.csv.

use super::median;
use restir_frame::*;
use restir_gpu::{GpuContext, GpuRenderer};
use std::collections::BTreeMap;
use std::time::Instant;

/// Frames rendered before the measured ones (temporal reuse needs a history).
const WARM: u32 = 2;
const MEASURED: u32 = 3;

pub fn per_pass(
    ctx: &GpuContext,
    name: &str,
    scene: &restir_scene::Scene,
    w: u32,
    h: u32,
) -> String {
    let mut csv = String::new();
    // The command line's default mode: unbiased, pairwise MIS, temporal reuse only.
    let temporal_only = Settings {
        spatial: false,
        unbiased: true,
        mis: Mis::Pairwise,
        ..Settings::default()
    };
    let modes = [
        ("default", temporal_only.clone()),
        (
            "biased temporal",
            Settings {
                unbiased: false,
                ..temporal_only
            },
        ),
        ("biased spatial", Settings::default()),
        (
            "unbiased spatial",
            Settings {
                unbiased: true,
                ..Settings::default()
            },
        ),
        (
            "pairwise spatial",
            Settings {
                unbiased: true,
                mis: Mis::Pairwise,
                ..Settings::default()
            },
        ),
    ];
    let pixels = (w * h) as f64;
    for (mode, s) in modes {
        // GPU pass times, median over the measured frames.
        let mut gpu = GpuRenderer::new(ctx, scene, w, h).unwrap_or_else(|e| panic!("{e:#}"));
        let mut gpu_ms: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
        for f in 0..WARM + MEASURED {
            let t = gpu
                .render_frame(scene, &s, f)
                .unwrap_or_else(|e| panic!("{e:#}"));
            for (p, ms) in t.per_pass() {
                if f >= WARM {
                    gpu_ms.entry(p.name()).or_default().push(ms);
                }
            }
        }
        // CPU: rays and time per dispatch, summed per pass, over the measured frames.
        let mut st = FrameState::new(w, h);
        let mut cpu: BTreeMap<&str, (u64, f64)> = BTreeMap::new();
        for f in 0..WARM + MEASURED {
            let sc = scene.at(f);
            let mut u = sc.frame_uniforms(&s, w, h, f);
            // The point-light visibility words as `render_frame` keeps them.
            st.start_frame(&mut u, f);
            st.words_of = (u.point_targets != 0).then_some(f);
            for d in s.schedule() {
                restir_cpu::traversal::take_ray_count();
                let t = Instant::now();
                restir_cpu::run_dispatch(&sc, &u, &d, &mut st);
                let ms = t.elapsed().as_secs_f64() * 1e3;
                let rays = restir_cpu::traversal::take_ray_count();
                if f >= WARM {
                    let e = cpu.entry(d.pass.name()).or_default();
                    e.0 += rays;
                    e.1 += ms;
                }
            }
        }
        println!(
            "\n{name} {w}x{h}, {mode}: rays per pass (frames {WARM}-{})",
            WARM + MEASURED - 1
        );
        println!(
            "{:<18} {:>11} {:>9} {:>12} {:>9} {:>12}",
            "pass", "rays/pixel", "WGSL ms", "WGSL ms/Mray", "CPU ms", "CPU ms/Mray"
        );
        let (mut total_rays, mut total_gpu, mut total_cpu) = (0.0, 0.0, 0.0);
        for (pass, (rays, cpu_ms)) in &cpu {
            let rays = *rays as f64 / MEASURED as f64;
            let cpu_ms = cpu_ms / MEASURED as f64;
            let g = gpu_ms.get(pass).map_or(f64::NAN, |v| median(v.clone()));
            let per = |ms: f64| {
                if rays > 0.0 {
                    format!("{:.1}", ms / (rays / 1e6))
                } else {
                    "-".into()
                }
            };
            println!(
                "{pass:<18} {:>11.3} {g:>9.2} {:>12} {cpu_ms:>9.2} {:>12}",
                rays / pixels,
                per(g),
                per(cpu_ms)
            );
            csv.push_str(&format!(
                "{name},{mode},{pass},{:.4},{g:.3},{cpu_ms:.3}\n",
                rays / pixels
            ));
            total_rays += rays;
            total_gpu += g;
            total_cpu += cpu_ms;
        }
        println!(
            "{:<18} {:>11.3} {total_gpu:>9.2} {:>12.1} {total_cpu:>9.2} {:>12.1}",
            "frame",
            total_rays / pixels,
            total_gpu / (total_rays / 1e6),
            total_cpu / (total_rays / 1e6)
        );
        csv.push_str(&format!(
            "{name},{mode},frame,{:.4},{total_gpu:.3},{total_cpu:.3}\n",
            total_rays / pixels
        ));
    }
    csv
}
