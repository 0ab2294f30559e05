//! `cargo bench`: per-pass GPU times (timestamp queries; median and spread over 16 frames
//! after 2 warm-up frames), the frame total and megapixels per second, biased and
//! unbiased, for the seed scene at 800x600 (uniform light sampling) and the many-lights
//! scene at 640x360 (power sampling, and power presampled into light tiles), with the
//! default settings otherwise; and the CPU twin's times (per pass and frame, wall clock)
//! for the same frames. Prints a table and writes it as CSV to target/bench/passes.csv.
//!
//! Options (after `--`): `--frames N`; `--scene FILE` and `--size WxH` bench one scene;
//! `--scaling` (as `cargo bench --bench passes -- --scaling`) instead measures how the
//! frame time and every pass grow with the number of lights (64 to 1M; power and
//! presampled), of triangles (1k to 1M) and of pixels, and writes
//! target/bench/scaling.csv and target/bench/scaling_*.png; `--axis lights|triangles|pixels`
//! runs one of the three.

use restir_frame::{FrameState, LightSamplerKind, Pass, Settings};
use restir_gpu::{GpuContext, GpuRenderer};
use std::time::Instant;

/// Adds one frame's times per pass to the lists kept per pass.
fn add_times(acc: &mut Vec<(Pass, Vec<f64>)>, frame: Vec<(Pass, f64)>) {
    for (p, ms) in frame {
        match acc.iter_mut().find(|(q, _)| *q == p) {
            Some((_, v)) => v.push(ms),
            None => acc.push((p, vec![ms])),
        }
    }
}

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
            Case {
                path: format!("{repo}/scenes/many_lights.toml"),
                size: None,
                sampler: LightSamplerKind::Presampled,
            },
        ],
    };
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
    if args.iter().any(|a| a == "--scaling") {
        scaling(&ctx, frames.min(8), arg("--axis"));
        return;
    }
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
        "{:<10} {:<26} {:>10} {:>10} {:>10} {:>10}",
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
            add_times(&mut per_pass, timings.per_pass());
        }
        let mut rows: Vec<(String, Vec<f64>)> = per_pass
            .into_iter()
            .map(|(p, v)| (p.name().to_string(), v))
            .collect();
        rows.push(("frame (gpu)".into(), totals));
        // The CPU twin, same settings, a few frames after one warm-up (wall clock).
        let mut st = FrameState::new(w, h);
        let (mut cpu, mut cpu_passes) = (Vec::new(), Vec::new());
        for f in 0..4 {
            let t = Instant::now();
            let times = restir_cpu::render_frame(&scene, &settings, f, &mut st);
            if f > 0 {
                cpu.push(t.elapsed().as_secs_f64() * 1e3);
                add_times(&mut cpu_passes, times.ms);
            }
        }
        rows.extend(
            cpu_passes
                .into_iter()
                .map(|(p, v)| (format!("{} (cpu twin)", p.name()), v)),
        );
        rows.push(("frame (cpu twin)".into(), cpu));
        for (row, mut v) in rows {
            let (med, min, max) = stats(&mut v);
            let rate = if row.starts_with("frame") {
                format!("{:.2}", mpix / (med * 1e-3))
            } else {
                String::new()
            };
            println!("{mode:<10} {row:<26} {med:>10.2} {min:>10.2} {max:>10.2} {rate:>10}");
            csv.push_str(&format!(
                "{name},{w},{h},{sampler},{mode},{row},{med:.3},{min:.3},{max:.3},{rate}\n"
            ));
        }
    }
}

/// Median frame time and per-pass medians of `frames` frames after 2 warm-up ones.
fn time_frames(
    ctx: &GpuContext,
    scene: &restir_scene::Scene,
    s: &Settings,
    (w, h): (u32, u32),
    frames: u32,
) -> (f64, Vec<(Pass, f64)>) {
    let mut g = GpuRenderer::new(ctx, scene, w, h).unwrap_or_else(|e| panic!("{e:#}"));
    let (mut totals, mut passes): (Vec<f64>, Vec<(Pass, Vec<f64>)>) = (Vec::new(), Vec::new());
    for f in 0..frames + 2 {
        let t = Instant::now();
        let timings = g.render_frame(scene, s, f).unwrap();
        if f >= 2 {
            totals.push(timings.total_ms.unwrap_or(t.elapsed().as_secs_f64() * 1e3));
            add_times(&mut passes, timings.per_pass());
        }
    }
    let med = restir_eval::median(&mut totals);
    (
        med,
        passes
            .into_iter()
            .map(|(p, mut v)| (p, restir_eval::median(&mut v)))
            .collect(),
    )
}

fn scaling(ctx: &GpuContext, frames: u32, axis: Option<String>) {
    use restir_eval::plot::{Plot, Series};
    use restir_scene::generate;
    let run = |a: &str| axis.as_deref().is_none_or(|x| x == a);
    println!(
        "scaling, {frames} frames after 2 warm-up, biased defaults, on {}",
        ctx.adapter_description()
    );
    let mut csv = String::from("axis,count,width,height,light_sampler,frame_ms");
    for p in Pass::ALL {
        csv.push_str(&format!(",{}_ms", p.name()));
    }
    csv.push('\n');
    let row = |axis: &str,
               count: u64,
               scene: &restir_scene::Scene,
               size: (u32, u32),
               light_sampler: LightSamplerKind,
               csv: &mut String| {
        let settings = Settings {
            light_sampler,
            ..Settings::default()
        };
        let (ms, passes) = time_frames(ctx, scene, &settings, size, frames);
        let p = |n: Pass| passes.iter().find(|(q, _)| *q == n).map(|x| x.1);
        let sampler = format!("{light_sampler:?}").to_lowercase();
        let mut line = format!(
            "{axis:<10} {count:>9}  {}x{}  {sampler:<10}  frame {ms:8.2} ms ",
            size.0, size.1
        );
        csv.push_str(&format!(
            "{axis},{count},{},{},{sampler},{ms:.3}",
            size.0, size.1
        ));
        // A pass the schedule does not run gets "-" and an empty CSV cell.
        for n in Pass::ALL {
            match p(n) {
                Some(ms) => {
                    line.push_str(&format!(" {} {ms:.2}", n.name()));
                    csv.push_str(&format!(",{ms:.3}"));
                }
                None => {
                    line.push_str(&format!(" {} -", n.name()));
                    csv.push(',');
                }
            }
        }
        println!("{line}");
        csv.push('\n');
        ms
    };
    let parse = |text: &str| {
        restir_scene::parse_scene(std::path::Path::new("generated.toml"), text)
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let samplers = [LightSamplerKind::Power, LightSamplerKind::Presampled];
    let mut lights = vec![Vec::new(); 2];
    for n in [64u32, 4096, 65536, 1 << 20]
        .into_iter()
        .filter(|_| run("lights"))
    {
        let scene = parse(&generate::many_lights(n));
        for (k, s) in samplers.into_iter().enumerate() {
            lights[k].push((
                n as f64,
                row("lights", n as u64, &scene, (640, 360), s, &mut csv),
            ));
        }
    }
    let mut tris = Vec::new();
    for n in [1_000u32, 16_000, 256_000, 1_000_000]
        .into_iter()
        .filter(|_| run("triangles"))
    {
        let scene = parse(&generate::mesh_scene(n));
        let count = scene.primitives.len() as u64;
        tris.push((
            count as f64,
            row(
                "triangles",
                count,
                &scene,
                (640, 360),
                LightSamplerKind::Presampled,
                &mut csv,
            ),
        ));
    }
    let mut pixels = Vec::new();
    let seed = restir_scene::load_scene(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/seed_checker.toml"
    )))
    .unwrap();
    for (w, h) in [(200, 150), (400, 300), (800, 600), (1600, 1200)]
        .into_iter()
        .filter(|_| run("pixels"))
    {
        pixels.push((
            (w * h) as f64,
            row(
                "pixels",
                (w * h) as u64,
                &seed,
                (w, h),
                LightSamplerKind::Uniform,
                &mut csv,
            ),
        ));
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("scaling.csv"), csv).unwrap();
    let series = |name: &str, points: Vec<(f64, f64)>| Series {
        name: name.into(),
        points,
    };
    let [power, presampled] = [lights[0].clone(), lights[1].clone()];
    for (file, what, x_label, series) in [
        (
            "scaling_lights.png",
            "point lights (many_lights, 640x360)",
            "point lights",
            vec![
                series("power sampling", power),
                series("presampled light tiles", presampled),
            ],
        ),
        (
            "scaling_triangles.png",
            "triangles (height-field mesh, 640x360, presampled)",
            "triangles",
            vec![series("biased, defaults", tris)],
        ),
        (
            "scaling_pixels.png",
            "pixels (seed scene, uniform)",
            "pixels",
            vec![series("biased, defaults", pixels)],
        ),
    ] {
        if series.iter().all(|s| s.points.is_empty()) {
            continue;
        }
        Plot {
            title: format!("frame ms against {what}"),
            x_label: x_label.into(),
            y_label: "ms per frame".into(),
            log_x: true,
            log_y: true,
            series,
        }
        .write_png(&dir.join(file))
        .unwrap();
    }
    println!("wrote {}/scaling.csv and scaling_*.png", dir.display());
}
