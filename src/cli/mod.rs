//! The command line: its options, what they mean, and the checks on them that run
//! before anything is written.

use crate::report::UsageError;
use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use restir::render::Backend;
use restir_frame::{Defect, LightSamplerKind, Mis, PointRis, Settings};
use std::path::PathBuf;

pub const DEFAULT_SCENE: &str = "scenes/seed_checker.toml";

/// Render direct illumination from point lights with ReSTIR: initial RIS, visibility,
/// temporal and spatial reuse, shading. Writes the last frame as OUT/final.png (sRGB),
/// OUT/final.exr (linear float RGB) and OUT/report.json (settings, adapter, times per
/// pass and frame (GPU timestamps, or the CPU twin's wall clock), error against the exact
/// reference when asked for).
#[derive(Parser, Debug)]
#[command(name = "restir", version, about, long_about = None, args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub render: RenderArgs,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Check unbiasedness statistically: render K independent sequences of F frames and
    /// compare the per-pixel mean of the last frame with the exact reference; a check that
    /// fails is checked again with twice the runs, up to --max-runs. Writes
    /// OUT/verify.json, OUT/verify_error.png (mean - reference in false colour: red above,
    /// blue below, full at 25%), OUT/verify_z.png (the same as z-scores, full at 5) and
    /// OUT/verify_mean.exr; exits 0 on PASS and 3 on FAIL.
    Verify(VerifyArgs),
    /// Error against time over a grid of methods: plain Monte Carlo light sampling (1 to
    /// 256 spp), RIS alone (M = 1 to 8192, and M = C averaged over 1 to 64 frames), ReSTIR
    /// biased (1/M) and unbiased (1/Z) with spatial, temporal or both reuse, and pairwise
    /// MIS with both and with temporal reuse alone (the default mode), at C = 1, 10, 50,
    /// 100 candidates. Writes OUT/sweep.csv (every frame: time, relMSE, MSE,
    /// SSIM), OUT/sweep.md (equal-error, same-candidate-count and equal-time tables) and
    /// PNG plots.
    Sweep(SweepArgs),
    /// Combine the shard folders of one `verify --shard K/N` or `sweep --shard K/N` (all
    /// N of them, any order) into exactly the result one run would have written
    /// (docs/sharding.md: the shards as a Kubernetes Indexed Job or a Slurm job array).
    Merge(MergeArgs),
    /// Write the many-lights scene (scenes/many_lights.toml has 4,096 lights) with any
    /// number of lights, for scaling runs, to standard output or --out.
    GenManyLights {
        /// Number of point lights.
        #[arg(long, default_value_t = 4096, value_parser = clap::value_parser!(u32).range(1..=16_777_216))]
        count: u32,
        /// File to write (standard output when absent).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Add a 16-frame camera animation (a pan and a zoom over the floor).
        #[arg(long)]
        moving_camera: bool,
    },
    /// Write the many-emitters scene (scenes/many_emitters.toml has 4,096 emissive
    /// triangles over the many-lights floor) with any number of emitters, for scaling
    /// runs, to standard output or --out.
    GenManyEmitters {
        /// Number of emissive triangles.
        #[arg(long, default_value_t = 4096, value_parser = clap::value_parser!(u32).range(1..=4_194_304))]
        count: u32,
        /// File to write (standard output when absent).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Add a 16-frame camera animation (the many-lights scene's pan and zoom).
        #[arg(long)]
        moving_camera: bool,
    },
    /// Write the hundred-object scene (scenes/many_objects_moving.toml: a grid of 100
    /// bunnies, each turning and sliding over 8 frames) or, with --still, its still
    /// version, to standard output or --out (in scenes/, whose assets it reads).
    GenManyObjects {
        /// File to write (standard output when absent).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The bunnies standing still at their first poses, without the animation.
        #[arg(long)]
        still: bool,
    },
    /// Write the height-field mesh that `cargo bench --bench rays` traces (a grid of
    /// triangles over the many-lights floor, lit by 64 of its lights), for timing the
    /// passes on a large tree, to standard output or --out.
    GenMesh {
        /// About this many triangles (two a grid cell, rounded up to a square grid).
        #[arg(long, default_value_t = 1_000_000, value_parser = clap::value_parser!(u32).range(1..=4_194_304))]
        triangles: u32,
        /// File to write (standard output when absent).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Scene file (TOML, see docs/scene-format.md), or a glTF 2.0 file (.gltf, .glb)
    /// rendered by itself with its own camera and lights.
    #[arg(long, default_value = DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// Number of frames to render; the last one is written (an animated scene also writes
    /// every frame as OUT/frames/NNNN.png, and the sequence as the animated PNG
    /// OUT/preview.png, beside its reference with --reference). Past an animation's end its
    /// last frame holds.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub frames: u32,
    /// Image size WxH, overriding the scene's film.
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Compute the exact reference (sum over all lights with shadow rays), write it as
    /// OUT/reference.exr (and .png) and report every frame's error against it (an
    /// animated scene: against each frame's own reference).
    #[arg(long)]
    pub reference: bool,
    /// An animated scene: also write every frame as linear OUT/frames/NNNN.exr (and,
    /// with --reference, its reference as OUT/frames/NNNN_reference.exr).
    #[arg(long)]
    pub frames_exr: bool,
    /// A still view converges: while nothing changes (camera, lights, materials,
    /// geometry) the image written and measured is the mean of the frames since the last
    /// change, which starts the mean again.
    #[arg(long)]
    pub accumulate: bool,
    /// An animated scene held at its first frame, its animation dropped (a still scene of
    /// frame 0's geometry, camera and lights): for timing moving frames against still ones
    /// (scripts/frame_cost.sh).
    #[arg(long)]
    pub still: bool,
    #[command(flatten)]
    pub mode: ModeArgs,
}

#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// Scene file (TOML, see docs/scene-format.md), or a glTF 2.0 file (.gltf, .glb)
    /// rendered by itself with its own camera and lights.
    #[arg(long, default_value = DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// Independent sequences (seeds --seed, --seed + 1, ...).
    #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub runs: u32,
    /// A check that fails is checked again with twice the runs (the first kept), up to
    /// this many; the verdict is the last count's. Estimators with long tails fail at few
    /// runs by chance, a bias at every count (docs/design.md, section 6) [default: 16 x
    /// --runs; a shard: --runs, and no more].
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=1_600_000))]
    pub max_runs: Option<u32>,
    /// Frames per sequence; the last one is compared (an animated scene: every one, each
    /// against its own reference) [default: an animation's frame count, else 4].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub frames: Option<u32>,
    /// Image size WxH, overriding the scene's film.
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Do only shard K of N (0 <= K < N) of the work and write it to --out for
    /// `restir merge`: each shard can run on its own machine (docs/sharding.md).
    #[arg(long, value_parser = restir::shard::parse, value_name = "K/N")]
    pub shard: Option<restir::shard::Shard>,
    #[command(flatten)]
    pub mode: ModeArgs,
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    /// Scene file (TOML, see docs/scene-format.md), or a glTF 2.0 file (.gltf, .glb)
    /// rendered by itself with its own camera and lights.
    #[arg(long, default_value = DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// Image size WxH [default: a quarter of the scene's film on each side].
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Frames per ReSTIR run.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub frames: u32,
    /// Sweep an animated scene: every method renders every frame of the animation (MC and
    /// RIS afresh each frame), each frame against its own reference; the table compares
    /// mean relMSE over the animation at equal ms per frame (--frames is ignored).
    #[arg(long)]
    pub animated: bool,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Do only shard K of N (0 <= K < N) of the work and write it to --out for
    /// `restir merge`: each shard can run on its own machine (docs/sharding.md).
    #[arg(long, value_parser = restir::shard::parse, value_name = "K/N")]
    pub shard: Option<restir::shard::Shard>,
    #[command(flatten)]
    pub mode: ModeArgs,
}

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shard folders (each one's --out).
    #[arg(required = true, num_args = 1..)]
    pub shards: Vec<PathBuf>,
    /// Output folder: what the unsharded command writes there.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct ModeArgs {
    /// RIS candidates per pixel per frame (M): 1 to 16777216 (2^24: M is counted in f32);
    /// on lavapipe at most 32768 (it stops a shader after 65535 loop iterations). Where
    /// --point-ris exact selects the lights, only the reservoir's confidence.
    #[arg(long, default_value_t = 32)]
    pub candidates: u32,
    /// Neighbours combined per spatial iteration (k).
    #[arg(long, default_value_t = 5)]
    pub spatial_neighbors: u32,
    /// Neighbours for a pixel without temporal history (disoccluded, or the first frame;
    /// RTXDI's disocclusion boost), if more than --spatial-neighbors; 0: off.
    #[arg(long, default_value_t = 0)]
    pub disocclusion_neighbors: u32,
    /// Spatial reuse iterations (n), ping-ponging reservoir buffers.
    #[arg(long, default_value_t = 1)]
    pub spatial_iterations: u32,
    /// Radius of the disk that spatial neighbours are drawn from, in pixels.
    #[arg(long, default_value_t = 30.0)]
    pub spatial_radius: f32,
    /// Cap on the previous frame's confidence, as a multiple of the current one, in a
    /// still frame. Default: 10000 with temporal reuse alone (a still view converges as
    /// 1 / frames), 20 with spatial reuse or --temporal-permutation (docs/results.md).
    #[arg(long)]
    pub temporal_cap: Option<f32>,
    /// The same cap in a frame where anything moved or a light changed its power: a long
    /// history, gathered for another surface or light, outweighs the fresh candidates.
    #[arg(long, default_value_t = restir_frame::MOTION_TEMPORAL_CAP)]
    pub motion_temporal_cap: f32,
    /// RIS candidates in a frame where anything moved or a light changed its power, whose
    /// shortened history leans on the frame's own; 0: as --candidates [default: 3 x
    /// --candidates in a scene of more than 16 lights (many_emitters_moving: 96 had 0.68x
    /// the error per unit time of 32, docs/results.md); else as --candidates; sweep: as
    /// each family's].
    #[arg(long)]
    pub motion_candidates: Option<u32>,
    /// Disable temporal reuse.
    #[arg(long)]
    pub no_temporal: bool,
    /// Spatial reuse (k neighbours in a disk, n iterations): off by default, since at equal
    /// time temporal reuse alone had less error on every scene measured (docs/results.md).
    #[arg(long, overrides_with = "no_spatial")]
    pub spatial: bool,
    /// No spatial reuse (the default).
    #[arg(long, overrides_with = "spatial")]
    pub no_spatial: bool,
    /// RIS only: no temporal and no spatial reuse.
    #[arg(long)]
    pub ris_only: bool,
    /// Bitterli et al.'s biased 1/M combination: cheaper, but it darkens, more each frame
    /// (a sample's confidence M is counted for neighbours that cannot produce it, and the
    /// stored reservoirs carry the loss on): 0.53 of the reference's energy at frame 16 on
    /// the seed scene with --spatial, 0.79 on scenes/moving_camera.toml.
    #[arg(long, conflicts_with = "unbiased")]
    pub biased: bool,
    /// Unbiased, visibility-aware combination (the default).
    #[arg(long)]
    pub unbiased: bool,
    /// MIS weights of the unbiased combination.
    #[arg(long, value_enum, default_value = "pairwise")]
    pub mis: Mis,
    /// Select reused samples with the shadowed target p_hat * V at the receiving pixel
    /// (one shadow ray per reused candidate) instead of the unshadowed p_hat (docs/estimators.md).
    #[arg(long)]
    pub reuse_visibility: bool,
    /// Temporal reuse reads the previous reservoir a random -1..1 pixel off the
    /// reprojected one in x and y (RTXDI's permutation sampling: decorrelates neighbouring
    /// pixels' histories; unbiased modes stay unbiased).
    #[arg(long)]
    pub temporal_permutation: bool,
    /// Seed of the counter-based random numbers.
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Where the passes run [default: gpu, falling back to cpu when no Vulkan driver is found].
    #[arg(long, value_enum)]
    pub backend: Option<Backend>,
    /// How RIS draws candidate lights (the source pdf) [default: tree for more than 16
    /// lights; else uniform, or power for a glTF file rendered by itself that has
    /// emissive triangles].
    #[arg(long, value_enum)]
    pub light_sampler: Option<LightSamplerKind>,
    /// With at most 16 lights, all points, and no more than --candidates: how RIS weighs
    /// each light [default: exact; sweep: counted, its families being named by their
    /// candidate counts].
    #[arg(long, value_enum)]
    pub point_ris: Option<PointRis>,
    /// A glTF file rendered by itself (--scene model.glb): which of its cameras, counted
    /// from 0 in the order of the file's cameras [default: its first; with none, one
    /// framed from the model's bounds].
    #[arg(long)]
    pub camera: Option<u32>,
    /// Most host memory a run may need, e.g. 8G or 512M (estimated before allocating)
    /// [default: 3/4 of this machine's RAM or the cgroup's memory.max; RLIMIT_AS and
    /// RLIMIT_DATA bind too].
    #[arg(long, value_parser = crate::limits::parse_bytes)]
    pub max_memory: Option<u64>,
    /// A deliberately broken estimator (CPU twin only, in the tests' builds), to see the
    /// checks fail.
    #[arg(long, value_enum, hide = true)]
    pub defect: Option<Defect>,
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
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
    pub fn settings(&self) -> Settings {
        Settings {
            candidates: self.candidates,
            spatial_neighbors: self.spatial_neighbors,
            disocclusion_neighbors: self.disocclusion_neighbors,
            spatial_iterations: self.spatial_iterations,
            spatial_radius: self.spatial_radius,
            temporal_cap: self
                .temporal_cap
                .unwrap_or(restir_frame::default_temporal_cap(
                    self.spatial && !self.ris_only,
                    self.temporal_permutation,
                )),
            motion_temporal_cap: self.motion_temporal_cap,
            motion_candidates: self.motion_candidates.unwrap_or(0),
            temporal: !(self.no_temporal || self.ris_only),
            spatial: self.spatial && !self.ris_only,
            unbiased: !self.biased,
            mis: self.mis,
            reuse_visibility: self.reuse_visibility,
            temporal_permutation: self.temporal_permutation,
            seed: self.seed,
            light_sampler: self.light_sampler.unwrap_or(LightSamplerKind::Uniform),
            defect: self.defect.unwrap_or(Defect::None),
            point_ris: self.point_ris.unwrap_or(PointRis::Exact),
        }
    }

    /// The GPU context the options ask for, refusing a candidate count the options give
    /// that the adapter cannot run (lavapipe: at most 32768); the default motion candidates
    /// of `settings` are held within it instead.
    pub fn gpu(&self, settings: &mut Settings) -> Result<Option<restir_gpu::GpuContext>> {
        let ctx = match self.backend {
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
        if let Some(c) = &ctx {
            c.check_candidates("--candidates", self.candidates)
                .map_err(UsageError)?;
            match self.motion_candidates {
                Some(m) => c
                    .check_candidates("--motion-candidates", m)
                    .map_err(UsageError)?,
                None => {
                    settings.motion_candidates = settings.motion_candidates.min(c.max_candidates())
                }
            }
        }
        Ok(ctx)
    }
}

#[cfg(test)]
mod tests;
