//! `restir`: ReSTIR direct illumination (Bitterli et al. 2020) in WGSL compute passes,
//! with a CPU twin of every pass and an exact reference.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use restir::render::{Backend, Renderer};
use restir_eval::ErrorMetrics;
use restir_scene::{Defect, LightSamplerKind, Mis, Pass, Scene, Settings};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

const DEFAULT_SCENE: &str = "scenes/seed_checker.toml";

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

#[derive(Clone, Copy, Debug, ValueEnum)]
enum LightSamplerArg {
    /// Every light equally likely.
    Uniform,
    /// In proportion to power, through an alias table.
    Power,
    /// By power, presampled each frame into 128 tiles of 1024 lights; each 8x8 pixel
    /// block draws from one tile (coherent reads: use it for many lights).
    Presampled,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum DefectArg {
    /// Reuse weights without the reused reservoir's W.
    NoNeighborW,
    /// Z counts every reservoir's confidence, visible or not.
    ZWithoutVisibility,
}

/// Render direct illumination from point lights with ReSTIR: initial RIS, visibility,
/// temporal and spatial reuse, shading. Writes the last frame as OUT/final.png (sRGB),
/// OUT/final.exr (linear float RGB) and OUT/report.json (settings, adapter, GPU times
/// per pass and frame, error against the exact reference when asked for).
#[derive(Parser, Debug)]
#[command(name = "restir", version, about, long_about = None, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    render: RenderArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Check unbiasedness statistically: render K independent sequences of F frames and
    /// compare the per-pixel mean of the last frame with the exact reference. Writes
    /// OUT/verify.json, OUT/verify_error.png (mean - reference in false colour: red above,
    /// blue below, full at 25%), OUT/verify_z.png (the same as z-scores, full at 5) and
    /// OUT/verify_mean.exr; exits 0 on PASS and 3 on FAIL.
    Verify(VerifyArgs),
    /// Error against time over a grid of methods: plain Monte Carlo light sampling (1 to
    /// 256 spp), RIS alone (M = 1 to 8192, and M = C averaged over 1 to 64 frames), ReSTIR
    /// biased and unbiased with spatial, temporal or both reuse at C = 1, 10, 50, 100
    /// candidates, and pairwise MIS. Writes OUT/sweep.csv (every frame: time, relMSE, MSE,
    /// SSIM), OUT/sweep.md (equal-error, same-candidate-count and equal-time tables) and
    /// PNG plots.
    Sweep(SweepArgs),
    /// Write the many-lights scene (scenes/many_lights.toml has 4,096 lights) with any
    /// number of lights, for scaling runs, to standard output or --out.
    GenManyLights {
        /// Number of point lights.
        #[arg(long, default_value_t = 4096, value_parser = clap::value_parser!(u32).range(1..=16_777_216))]
        count: u32,
        /// File to write (standard output when absent).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Args, Debug)]
struct RenderArgs {
    /// Scene file (TOML, see docs/scene-format.md).
    #[arg(long, default_value = DEFAULT_SCENE)]
    scene: PathBuf,
    /// Number of frames to render; the last one is written.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..))]
    frames: u32,
    /// Image size WxH, overriding the scene's film.
    #[arg(long, value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Compute the exact reference (sum over all lights with shadow rays), write it as
    /// OUT/reference.exr (and .png) and report every frame's error against it.
    #[arg(long)]
    reference: bool,
    #[command(flatten)]
    mode: ModeArgs,
}

#[derive(Args, Debug)]
struct VerifyArgs {
    /// Scene file (TOML, see docs/scene-format.md).
    #[arg(long, default_value = DEFAULT_SCENE)]
    scene: PathBuf,
    /// Independent sequences (seeds --seed, --seed + 1, ...).
    #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(2..))]
    runs: u32,
    /// Frames per sequence; the last one is compared.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..))]
    frames: u32,
    /// Image size WxH, overriding the scene's film.
    #[arg(long, value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    #[command(flatten)]
    mode: ModeArgs,
}

#[derive(Args, Debug)]
struct SweepArgs {
    /// Scene file (TOML, see docs/scene-format.md).
    #[arg(long, default_value = DEFAULT_SCENE)]
    scene: PathBuf,
    /// Image size WxH [default: a quarter of the scene's film on each side].
    #[arg(long, value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Frames per ReSTIR run.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..))]
    frames: u32,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    #[command(flatten)]
    mode: ModeArgs,
}

#[derive(Args, Debug)]
struct ModeArgs {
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
    /// Where the passes run [default: gpu, falling back to cpu when no Vulkan driver is found].
    #[arg(long, value_enum)]
    backend: Option<Backend>,
    /// How RIS draws candidate lights (the source pdf).
    #[arg(long, value_enum, default_value = "uniform")]
    light_sampler: LightSamplerArg,
    /// A deliberately broken estimator (CPU twin only), to see the checks fail.
    #[arg(long, value_enum, hide = true)]
    defect: Option<DefectArg>,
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

impl ModeArgs {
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
            light_sampler: match self.light_sampler {
                LightSamplerArg::Uniform => LightSamplerKind::Uniform,
                LightSamplerArg::Power => LightSamplerKind::Power,
                LightSamplerArg::Presampled => LightSamplerKind::Presampled,
            },
            defect: match self.defect {
                None => Defect::None,
                Some(DefectArg::NoNeighborW) => Defect::NoNeighborW,
                Some(DefectArg::ZWithoutVisibility) => Defect::ZWithoutVisibility,
            },
        }
    }

    fn gpu(&self) -> Result<Option<restir_gpu::GpuContext>> {
        Ok(match self.backend {
            Some(Backend::Cpu) => None,
            Some(Backend::Gpu) => Some(restir_gpu::GpuContext::new()?),
            None => match restir_gpu::GpuContext::new() {
                Ok(c) => Some(c),
                Err(e) => {
                    eprintln!("notice: no GPU adapter ({e:#}); falling back to --backend cpu");
                    None
                }
            },
        })
    }
}

/// Loads the scene and checks the settings: everything that can fail on user input,
/// before anything is written.
fn prepare(scene: &Path, mode: &ModeArgs) -> Result<(Scene, Settings)> {
    let scene = restir_scene::load_scene(&resolve_scene(scene))?;
    let settings = mode.settings();
    settings.validate().map_err(UsageError)?;
    if settings.spatial && settings.spatial_iterations > restir_gpu::MAX_SPATIAL_ITERATIONS {
        return Err(UsageError(format!(
            "--spatial-iterations must be at most {}",
            restir_gpu::MAX_SPATIAL_ITERATIONS
        ))
        .into());
    }
    if settings.defect != Defect::None && mode.backend != Some(Backend::Cpu) {
        return Err(
            UsageError("--defect exists in the CPU twin only: add --backend cpu".into()).into(),
        );
    }
    if scene.primitives.is_empty() {
        eprintln!(
            "notice: {} has no geometry: the image is black",
            scene.path.display()
        );
    } else if scene.lights.is_empty() {
        eprintln!(
            "notice: {} has no lights: the image is black",
            scene.path.display()
        );
    }
    Ok((scene, settings))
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
    /// The light tiles of `--light-sampler presampled` (allocated whatever the sampler).
    light_tiles_mib: f64,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Verify(args)) => verify(args),
        Some(Command::Sweep(args)) => sweep(args).map(|()| ExitCode::SUCCESS),
        Some(Command::GenManyLights { count, out }) => {
            gen_many_lights(count, out).map(|()| ExitCode::SUCCESS)
        }
        None => render(cli.render).map(|()| ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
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

/// Pretty JSON, written through a temporary file (no partial file on failure).
fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    restir_eval::write_atomic(path, |tmp| {
        std::fs::write(tmp, serde_json::to_string_pretty(value)? + "\n")
            .with_context(|| format!("cannot write {}", path.display()))
    })
}

fn adapter_of(ctx: &Option<restir_gpu::GpuContext>) -> String {
    match ctx {
        Some(c) => c.adapter_description(),
        None => format!("CPU twin, {} threads", rayon_threads()),
    }
}

fn gen_many_lights(count: u32, out: Option<PathBuf>) -> Result<()> {
    let text = restir_scene::generate::many_lights(count);
    match out {
        Some(p) => restir_eval::write_atomic(&p, |tmp| {
            std::fs::write(tmp, &text).with_context(|| format!("cannot write {}", p.display()))
        }),
        None => {
            use std::io::Write;
            std::io::stdout().write_all(text.as_bytes())?;
            Ok(())
        }
    }
}

/// Progress of a long command: a bar on a terminal; in a log (stderr not a terminal,
/// where the bar would stay hidden) one line per step.
struct Progress {
    bar: ProgressBar,
    what: &'static str,
    len: usize,
    start: std::time::Instant,
}

impl Progress {
    fn new(len: usize, what: &'static str) -> Self {
        let bar = if std::io::stderr().is_terminal() {
            ProgressBar::new(len as u64)
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template(&format!(
                "{{bar:40}} {{pos}}/{{len}} {what}, {{elapsed}} elapsed, eta {{eta}}"
            ))
            .unwrap(),
        );
        Progress {
            bar,
            what,
            len,
            start: std::time::Instant::now(),
        }
    }
    fn set(&self, done: usize) {
        if self.bar.is_hidden() {
            eprintln!(
                "{done}/{} {}, {:.0} s elapsed",
                self.len,
                self.what,
                self.start.elapsed().as_secs_f64()
            );
        } else {
            self.bar.set_position(done as u64);
        }
    }
    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

fn sweep(args: SweepArgs) -> Result<()> {
    let (scene, settings) = prepare(&args.scene, &args.mode)?;
    let (width, height) = args.size.unwrap_or((
        (scene.film.width / 4).max(1),
        (scene.film.height / 4).max(1),
    ));
    let ctx = args.mode.gpu()?;
    let mut renderer = Renderer::new(ctx.as_ref(), &scene, width, height)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create output folder {}", args.out.display()))?;
    let methods = restir::sweep::methods(&settings, args.frames);
    let progress = Progress::new(methods.len(), "methods");
    let rows = restir::sweep::run(&mut renderer, &scene, &methods, (width, height), |k| {
        progress.set(k)
    })?;
    progress.finish();
    restir::sweep::write(&rows, args.frames, &args.out)?;
    println!(
        "{} {}x{}, {} methods on {}",
        scene.path.display(),
        width,
        height,
        methods.len(),
        adapter_of(&ctx)
    );
    println!(
        "command: {}",
        std::env::args().collect::<Vec<_>>().join(" ")
    );
    println!("{}", restir::sweep::tables(&rows, args.frames));
    println!(
        "wrote {}/sweep.csv, sweep.md and sweep_*.png",
        args.out.display()
    );
    Ok(())
}

fn verify(args: VerifyArgs) -> Result<ExitCode> {
    let (scene, settings) = prepare(&args.scene, &args.mode)?;
    let (width, height) = args.size.unwrap_or((scene.film.width, scene.film.height));
    let ctx = args.mode.gpu()?;
    let mut renderer = Renderer::new(ctx.as_ref(), &scene, width, height)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create output folder {}", args.out.display()))?;
    let progress = Progress::new(args.runs as usize, "runs");
    let out = restir::verify::verify(
        &mut renderer,
        &scene,
        &settings,
        args.runs,
        args.frames,
        (width, height),
        |r| progress.set(r as usize),
    )?;
    progress.finish();
    let r = &out.report;
    println!(
        "{} {}x{}, {} runs x {} frames on {}",
        r.scene,
        width,
        height,
        r.runs,
        r.frames,
        adapter_of(&ctx)
    );
    println!(
        "energy ratio     {:.5} +- {:.5} (99.9%: {:.5} .. {:.5})",
        r.energy_ratio, r.energy_ratio_se, r.energy_ratio_ci999[0], r.energy_ratio_ci999[1]
    );
    println!(
        "pixel z-scores   |z| > 3: {:.4}% (normal: {:.4}%), |z| > 4: {:.4}% (normal: {:.4}%) over {} pixels",
        100.0 * r.z_above_3, 100.0 * r.normal_above_3, 100.0 * r.z_above_4, 100.0 * r.normal_above_4, r.z_pixels
    );
    println!(
        "zero variance    {} pixels equal to the reference, {} not",
        r.zero_variance_exact, r.zero_variance_mismatch
    );
    println!(
        "tile z-scores    |z| > 4: {:.2}% of {} tiles, mean z {:.3}, max |z| {:.2}",
        100.0 * r.tile_z_above_4,
        r.tiles,
        r.tile_z_mean,
        r.tile_z_max_abs
    );
    println!("relMSE of mean   {:.6}", r.rel_mse_of_mean);
    println!("rule: {}", r.rule);
    for reason in &r.reasons {
        println!("  - {reason}");
    }
    println!("verdict: {}", r.verdict);
    write_json(&args.out.join("verify.json"), &out.report)?;
    restir_eval::write_rgb8_png(
        &args.out.join("verify_error.png"),
        width,
        height,
        &restir::verify::error_image(&out),
    )?;
    restir_eval::write_rgb8_png(
        &args.out.join("verify_z.png"),
        width,
        height,
        &restir::verify::z_image(&out),
    )?;
    restir_eval::write_exr(&args.out.join("verify_mean.exr"), width, height, &out.mean)?;
    Ok(if r.verdict == "PASS" {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

fn render(cli: RenderArgs) -> Result<()> {
    let (scene, settings) = prepare(&cli.scene, &cli.mode)?;
    let scene_path = scene.path.clone();
    let (width, height) = cli.size.unwrap_or((scene.film.width, scene.film.height));
    let ctx = cli.mode.gpu()?;
    let adapter = adapter_of(&ctx);
    let mut renderer = Renderer::new(ctx.as_ref(), &scene, width, height)?;
    let backend = renderer.backend();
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
        let ft = renderer.frame(&scene, &settings, frame)?;
        let (ms, passes_ms) = (ft.ms, ft.passes_ms);
        if last || reference.is_some() {
            image = renderer.image()?;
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
            light_tiles_mib: (restir_scene::LIGHT_TILE_COUNT * restir_scene::LIGHT_TILE_SIZE)
                as f64
                * std::mem::size_of::<restir_scene::PointLight>() as f64
                / 1048576.0,
        },
        exposure: scene.film.exposure,
        outputs,
    };
    write_json(&cli.out.join("report.json"), &report)?;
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
