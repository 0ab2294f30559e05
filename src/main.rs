//! `restir`: ReSTIR direct illumination (Bitterli et al. 2020) in WGSL compute passes,
//! with a CPU twin of every pass and an exact reference.

use anyhow::{Context, Result};
use clap::{Parser, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use restir_eval::ErrorMetrics;
use restir_scene::{FrameState, Mis, Pass, Settings};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

const DEFAULT_SCENE: &str = "scenes/seed_checker.toml";

#[derive(Clone, Copy, Debug, PartialEq, ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
enum Backend {
    /// WGSL compute passes through wgpu (Vulkan, Metal or DX12; lavapipe without a GPU).
    Gpu,
    /// The CPU twin of every pass (Rust, multi-threaded); gives the same images.
    Cpu,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum MisArg {
    /// Z = the confidence of every reservoir whose pixel sees the sample.
    OneOverZ,
    /// Generalised balance heuristic over the source pixels' visible targets, applied
    /// to the selected sample.
    Balance,
    /// Pairwise MIS against the pixel's own reservoir, with the shadowed target (two
    /// shadow rays per reused reservoir).
    Pairwise,
}

/// Render direct illumination from point lights with ReSTIR: initial RIS, visibility,
/// temporal and spatial reuse, shading. Writes the last frame as OUT/final.png (sRGB),
/// OUT/final.exr (linear float RGB) and OUT/report.json (settings, adapter, GPU times
/// per pass and frame, error against the exact reference when asked for).
#[derive(Parser, Debug)]
#[command(name = "restir", version, about, long_about = None)]
struct Cli {
    /// Scene file (TOML, see docs/scene-format.md).
    #[arg(long, default_value = DEFAULT_SCENE)]
    scene: PathBuf,
    /// Number of frames to render; the last one is written.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..))]
    frames: u32,
    /// Image size WxH, overriding the scene's film.
    #[arg(long, value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// RIS candidates per pixel per frame (M).
    #[arg(long, default_value_t = 32)]
    candidates: u32,
    /// Neighbours combined per spatial iteration (k).
    #[arg(long, default_value_t = 5)]
    spatial_neighbors: u32,
    /// Spatial reuse iterations (n), ping-ponging reservoir buffers.
    #[arg(long, default_value_t = 1)]
    spatial_iterations: u32,
    /// Radius of the disk that spatial neighbours are drawn from, in pixels.
    #[arg(long, default_value_t = 30.0)]
    spatial_radius: f32,
    /// Cap on the previous frame's confidence, as a multiple of the current one.
    #[arg(long, default_value_t = 20.0)]
    temporal_cap: f32,
    /// Disable temporal reuse.
    #[arg(long)]
    no_temporal: bool,
    /// Disable spatial reuse.
    #[arg(long)]
    no_spatial: bool,
    /// RIS only: no temporal and no spatial reuse.
    #[arg(long)]
    ris_only: bool,
    /// Biased 1/M combination of reservoirs (the default).
    #[arg(long, conflicts_with = "unbiased")]
    biased: bool,
    /// Unbiased, visibility-aware combination (a shadow ray per combined reservoir).
    #[arg(long)]
    unbiased: bool,
    /// MIS weights of the unbiased combination.
    #[arg(long, value_enum, default_value = "one-over-z")]
    mis: MisArg,
    /// Select reused samples with the shadowed target p_hat * V at the receiving pixel
    /// (one shadow ray per reused candidate) instead of the unshadowed p_hat of DESIGN.md.
    #[arg(long)]
    reuse_visibility: bool,
    /// Seed of the counter-based random numbers.
    #[arg(long, default_value_t = 0)]
    seed: u32,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Where the passes run [default: gpu, falling back to cpu when no Vulkan driver is found].
    #[arg(long, value_enum)]
    backend: Option<Backend>,
    /// Compute the exact reference (sum over all lights with shadow rays), write it as
    /// OUT/reference.exr (and .png) and report every frame's error against it.
    #[arg(long)]
    reference: bool,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WxH, got `{s}`"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{v}` in `{s}` is not a positive integer"))
    };
    let (w, h) = (parse(w)?, parse(h)?);
    if w == 0
        || h == 0
        || w > restir_scene::file::MAX_IMAGE_SIDE
        || h > restir_scene::file::MAX_IMAGE_SIDE
    {
        return Err(format!(
            "each side of `{s}` must be between 1 and {}",
            restir_scene::file::MAX_IMAGE_SIDE
        ));
    }
    Ok((w, h))
}

impl Cli {
    fn settings(&self) -> Settings {
        Settings {
            candidates: self.candidates,
            spatial_neighbors: self.spatial_neighbors,
            spatial_iterations: self.spatial_iterations,
            spatial_radius: self.spatial_radius,
            temporal_cap: self.temporal_cap,
            temporal: !(self.no_temporal || self.ris_only),
            spatial: !(self.no_spatial || self.ris_only),
            unbiased: self.unbiased,
            mis: match self.mis {
                MisArg::OneOverZ => Mis::OneOverZ,
                MisArg::Balance => Mis::Balance,
                MisArg::Pairwise => Mis::Pairwise,
            },
            reuse_visibility: self.reuse_visibility,
            seed: self.seed,
        }
    }
}

/// Finds the scene: as given, or (for the default) beside this program's sources.
fn resolve_scene(p: &Path) -> PathBuf {
    if !p.exists() && p == Path::new(DEFAULT_SCENE) {
        let beside = Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_SCENE);
        if beside.exists() {
            return beside;
        }
    }
    p.to_path_buf()
}

#[derive(serde::Serialize)]
struct FrameReport {
    frame: u32,
    ms: f64,
    /// GPU milliseconds per pass (timestamp queries); empty on the CPU backend.
    passes_ms: BTreeMap<&'static str, f64>,
    #[serde(flatten)]
    error: Option<ErrorMetrics>,
}

#[derive(serde::Serialize)]
struct Report {
    command: String,
    scene: String,
    width: u32,
    height: u32,
    frames: u32,
    settings: Settings,
    backend: Backend,
    adapter: String,
    timing_source: &'static str,
    median_frame_ms: f64,
    median_pass_ms: BTreeMap<&'static str, f64>,
    per_frame: Vec<FrameReport>,
    reference: Option<ReferenceReport>,
    memory: Memory,
    exposure: f32,
    outputs: Vec<String>,
}

#[derive(serde::Serialize)]
struct ReferenceReport {
    file: String,
    ms: f64,
    clipped_fraction: f64,
    first_frame: Option<ErrorMetrics>,
    last_frame: Option<ErrorMetrics>,
}

#[derive(serde::Serialize)]
struct Memory {
    reservoir_bytes: usize,
    gbuffer_entry_bytes: usize,
    /// G-buffers (2), reservoirs (stored + 2 live), image.
    frame_buffers_mib: f64,
}

enum Renderer<'c> {
    Gpu(restir_gpu::GpuRenderer<'c>),
    Cpu(FrameState),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(se) = e.downcast_ref::<restir_scene::SceneError>() {
                eprintln!("error: {se}");
                return ExitCode::from(2);
            }
            if let Some(UsageError(msg)) = e.downcast_ref::<UsageError>() {
                eprintln!("error: {msg}");
                return ExitCode::from(2);
            }
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

#[derive(Debug)]
struct UsageError(String);
impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for UsageError {}

fn run(cli: Cli) -> Result<()> {
    let scene_path = resolve_scene(&cli.scene);
    let scene = restir_scene::load_scene(&scene_path)?;
    let settings = cli.settings();
    settings.validate().map_err(UsageError)?;
    if settings.spatial && settings.spatial_iterations > restir_gpu::MAX_SPATIAL_ITERATIONS {
        return Err(UsageError(format!(
            "--spatial-iterations must be at most {}",
            restir_gpu::MAX_SPATIAL_ITERATIONS
        ))
        .into());
    }
    let (width, height) = cli.size.unwrap_or((scene.film.width, scene.film.height));
    if scene.primitives.is_empty() {
        eprintln!(
            "notice: {} has no geometry: the image is black",
            scene_path.display()
        );
    } else if scene.lights.is_empty() {
        eprintln!(
            "notice: {} has no lights: the image is black",
            scene_path.display()
        );
    }

    let ctx = match cli.backend {
        Some(Backend::Cpu) => None,
        Some(Backend::Gpu) => Some(restir_gpu::GpuContext::new()?),
        None => match restir_gpu::GpuContext::new() {
            Ok(c) => Some(c),
            Err(e) => {
                eprintln!("notice: no GPU adapter ({e:#}); falling back to --backend cpu");
                None
            }
        },
    };
    let (backend, adapter) = match &ctx {
        Some(c) => (Backend::Gpu, c.adapter_description()),
        None => (
            Backend::Cpu,
            format!("CPU twin, {} threads", rayon_threads()),
        ),
    };
    let mut renderer = match &ctx {
        Some(c) => Renderer::Gpu(restir_gpu::GpuRenderer::new(c, &scene, width, height)?),
        None => Renderer::Cpu(FrameState::new(width, height)),
    };
    std::fs::create_dir_all(&cli.out)
        .with_context(|| format!("cannot create output folder {}", cli.out.display()))?;
    let mut outputs = Vec::new();

    let reference = if cli.reference {
        let t = Instant::now();
        let u = settings.frame_uniforms(&scene, width, height, 0);
        let r = restir_cpu::reference(&scene, &u);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let path = cli.out.join("reference.exr");
        restir_eval::write_exr(&path, width, height, &r)?;
        outputs.push(path.display().to_string());
        let png = cli.out.join("reference.png");
        restir_eval::write_png(&png, width, height, &r, scene.film.exposure)?;
        outputs.push(png.display().to_string());
        eprintln!(
            "reference: {} lights x {} pixels in {:.0} ms -> {}",
            scene.lights.len(),
            width * height,
            ms,
            path.display()
        );
        Some((r, ms))
    } else {
        None
    };

    let pb = ProgressBar::new(cli.frames as u64);
    pb.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {elapsed} elapsed, eta {eta}")
            .unwrap(),
    );
    let mut per_frame = Vec::new();
    let mut image = Vec::new();
    for frame in 0..cli.frames {
        let last = frame + 1 == cli.frames;
        let t = Instant::now();
        let (ms, passes_ms) = match &mut renderer {
            Renderer::Gpu(g) => {
                let timings = g.render_frame(&scene, &settings, frame)?;
                let wall = t.elapsed().as_secs_f64() * 1e3;
                let mut passes = BTreeMap::new();
                for (p, ms) in timings.per_pass() {
                    passes.insert(p.name(), ms);
                }
                (timings.total_ms.unwrap_or(wall), passes)
            }
            Renderer::Cpu(s) => {
                restir_cpu::render_frame(&scene, &settings, frame, s);
                (t.elapsed().as_secs_f64() * 1e3, BTreeMap::new())
            }
        };
        if last || reference.is_some() {
            image = match &renderer {
                Renderer::Gpu(g) => g.read_image()?,
                Renderer::Cpu(s) => s.image.clone(),
            };
        }
        let error = reference
            .as_ref()
            .map(|(r, _)| restir_eval::error_metrics(&image, r));
        pb.suspend(|| match &error {
            Some(e) => println!(
                "frame {:>4}  {:>9.2} ms  relMSE {:.5}  energy {:.4}",
                frame + 1,
                ms,
                e.rel_mse,
                e.energy_ratio
            ),
            None => println!("frame {:>4}  {:>9.2} ms", frame + 1, ms),
        });
        pb.inc(1);
        per_frame.push(FrameReport {
            frame: frame + 1,
            ms,
            passes_ms,
            error,
        });
    }
    pb.finish_and_clear();
    if !restir_eval::all_finite(&image) {
        eprintln!("warning: the image holds NaN or Inf values");
    }

    let png = cli.out.join("final.png");
    let exr = cli.out.join("final.exr");
    restir_eval::write_png(&png, width, height, &image, scene.film.exposure)?;
    restir_eval::write_exr(&exr, width, height, &image)?;
    outputs.push(png.display().to_string());
    outputs.push(exr.display().to_string());

    // Medians over frames after the first (which pays for pipeline warm-up).
    let steady: Vec<&FrameReport> = per_frame
        .iter()
        .skip(if per_frame.len() > 1 { 1 } else { 0 })
        .collect();
    let median_frame_ms = restir_eval::median(&mut steady.iter().map(|f| f.ms).collect::<Vec<_>>());
    let mut median_pass_ms = BTreeMap::new();
    for p in Pass::ALL {
        let mut v: Vec<f64> = steady
            .iter()
            .filter_map(|f| f.passes_ms.get(p.name()).copied())
            .collect();
        if !v.is_empty() {
            median_pass_ms.insert(p.name(), restir_eval::median(&mut v));
        }
    }
    let n = (width * height) as f64;
    let res = std::mem::size_of::<restir_scene::Reservoir>();
    let gb = std::mem::size_of::<restir_scene::GBufferEntry>();
    let report = Report {
        command: std::env::args().collect::<Vec<_>>().join(" "),
        scene: scene_path.display().to_string(),
        width,
        height,
        frames: cli.frames,
        settings,
        backend,
        adapter,
        timing_source: match &ctx {
            Some(c) if c.timestamps => "GPU timestamp queries",
            _ => "wall clock",
        },
        median_frame_ms,
        median_pass_ms,
        reference: reference.as_ref().map(|(r, ms)| ReferenceReport {
            file: cli.out.join("reference.exr").display().to_string(),
            ms: *ms,
            clipped_fraction: restir_eval::clipped_fraction(r, scene.film.exposure),
            first_frame: per_frame.first().and_then(|f| f.error),
            last_frame: per_frame.last().and_then(|f| f.error),
        }),
        per_frame,
        memory: Memory {
            reservoir_bytes: res,
            gbuffer_entry_bytes: gb,
            frame_buffers_mib: n * (2 * gb + 3 * res + 16) as f64 / 1048576.0,
        },
        exposure: scene.film.exposure,
        outputs,
    };
    let json = cli.out.join("report.json");
    restir_eval::write_atomic(&json, |tmp| {
        std::fs::write(tmp, serde_json::to_string_pretty(&report)? + "\n")
            .with_context(|| format!("cannot write {}", json.display()))
    })?;
    println!(
        "{} {}x{}, {} frames, median {:.2} ms/frame on {} -> {}",
        scene_path.display(),
        width,
        height,
        cli.frames,
        median_frame_ms,
        report.adapter,
        cli.out.display()
    );
    Ok(())
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}
