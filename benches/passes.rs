//! `cargo bench`: per-pass GPU times (timestamp queries; median and spread over 16 frames
//! after 2 warm-up frames), the frame total and megapixels per second, biased and
//! unbiased, for the seed scene at 800x600 (uniform light sampling) and the many-lights
//! scene at 640x360 (power sampling), with the default settings otherwise; and the CPU
//! twin's time for the same frames. Prints a table and writes it as CSV to
//! target/bench/passes.csv.
//!
//! Options (after `--`): `--frames N`; `--scene FILE` and `--size WxH` bench one scene.

use restir_gpu::{GpuContext, GpuRenderer};
use restir_scene::{FrameState, LightSamplerKind, Pass, Settings};
use std::time::Instant;

fn stats(v: &mut [f64]) -> (f64, f64, f64) {
    let med = restir_eval::median(v);
    (med, v[0], v[v.len() - 1])
}

struct Case {
    path: String,
    size: Option<(u32, u32)>,
    sampler: LightSamplerKind,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let frames: u32 = arg("--frames")
        .map(|v| v.parse().expect("--frames N"))
        .unwrap_or(16);
    let size = arg("--size").map(|s| {
        let (a, b) = s.split_once('x').expect("--size WxH");
        (a.parse().unwrap(), b.parse().unwrap())
    });
    let repo = env!("CARGO_MANIFEST_DIR");
    let cases = match arg("--scene") {
        Some(path) => vec![Case {
            path,
            size,
            sampler: LightSamplerKind::Uniform,
        }],
        None => vec![
            Case {
                path: format!("{repo}/scenes/seed_checker.toml"),
                size: None,
                sampler: LightSamplerKind::Uniform,
            },
            Case {
                path: format!("{repo}/scenes/many_lights.toml"),
                size: None,
                sampler: LightSamplerKind::Power,
            },
        ],
    };
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
    println!(
        "{frames} frames after 2 warm-up, on {}",
        ctx.adapter_description()
    );
    if !ctx.timestamps {
        println!("(adapter has no timestamp queries: pass times unavailable, frame times are wall clock)");
    }
    let mut csv = String::from(
        "scene,width,height,light_sampler,mode,row,median_ms,min_ms,max_ms,mpix_per_s\n",
    );
    for case in cases {
        bench(&ctx, &case, frames, &mut csv);
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("passes.csv");
    std::fs::write(&path, csv).unwrap();
    println!("wrote {}", path.display());
}

fn bench(ctx: &GpuContext, case: &Case, frames: u32, csv: &mut String) {
    let scene = restir_scene::load_scene(std::path::Path::new(&case.path))
        .unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = case.size.unwrap_or((scene.film.width, scene.film.height));
    let name = std::path::Path::new(&case.path)
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let sampler = format!("{:?}", case.sampler).to_lowercase();
    println!(
        "\nscene {name} {w}x{h}, {} lights, {sampler} light sampling",
        scene.lights.len()
    );
    println!(
        "{:<10} {:<16} {:>10} {:>10} {:>10} {:>10}",
        "mode", "pass", "median ms", "min ms", "max ms", "Mpix/s"
    );
    let mpix = (w * h) as f64 / 1e6;
    for unbiased in [false, true] {
        let mode = if unbiased { "unbiased" } else { "biased" };
        let settings = Settings {
            unbiased,
            light_sampler: case.sampler,
            ..Settings::default()
        };
        let mut g = GpuRenderer::new(ctx, &scene, w, h).unwrap();
        let mut per_pass: Vec<(Pass, Vec<f64>)> = Vec::new();
        let mut totals = Vec::new();
        for f in 0..frames + 2 {
            let t = Instant::now();
            let timings = g.render_frame(&scene, &settings, f).unwrap();
            let wall = t.elapsed().as_secs_f64() * 1e3;
            if f < 2 {
                continue;
            }
            totals.push(timings.total_ms.unwrap_or(wall));
            for (p, ms) in timings.per_pass() {
                match per_pass.iter_mut().find(|(q, _)| *q == p) {
                    Some((_, v)) => v.push(ms),
                    None => per_pass.push((p, vec![ms])),
                }
            }
        }
        let mut rows: Vec<(String, Vec<f64>)> = per_pass
            .into_iter()
            .map(|(p, v)| (p.name().to_string(), v))
            .collect();
        rows.push(("frame (gpu)".into(), totals));
        // The CPU twin, same settings, a few frames after one warm-up.
        let mut st = FrameState::new(w, h);
        let mut cpu = Vec::new();
        for f in 0..4 {
            let t = Instant::now();
            restir_cpu::render_frame(&scene, &settings, f, &mut st);
            if f > 0 {
                cpu.push(t.elapsed().as_secs_f64() * 1e3);
            }
        }
        rows.push(("frame (cpu twin)".into(), cpu));
        for (row, mut v) in rows {
            let (med, min, max) = stats(&mut v);
            let rate = if row.starts_with("frame") {
                format!("{:.2}", mpix / (med * 1e-3))
            } else {
                String::new()
            };
            println!("{mode:<10} {row:<16} {med:>10.2} {min:>10.2} {max:>10.2} {rate:>10}");
            csv.push_str(&format!(
                "{name},{w},{h},{sampler},{mode},{row},{med:.3},{min:.3},{max:.3},{rate}\n"
            ));
        }
    }
}
