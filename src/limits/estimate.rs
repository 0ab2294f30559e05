//! The peak resident memory of a run, counted from what it allocates, before any of it
//! is: the process as it stands (binary, libraries, the loaded scene), the frame buffers
//! (on lavapipe the GPU's "device memory" is host memory too), the staging copies of
//! uploads and read-backs, and the images each command keeps. Measured against
//! `/usr/bin/time -v` on the seed scene (docs/numerics.md, "Limits on input"): never
//! below the peak, at most 1.3x it from 800x600 up and 1.5x at 16x16.

use crate::cli::{ModeArgs, RenderArgs, SweepArgs, VerifyArgs};
use restir::render::Backend;
use restir_frame::resources::{frame_memory, Access, Backing, Sizes, RESOURCES};
use restir_scene::Scene;

/// The command whose run is estimated, with its flags.
#[derive(Clone, Copy)]
pub enum Work<'a> {
    Render(&'a RenderArgs),
    Verify(&'a VerifyArgs),
    Sweep(&'a SweepArgs),
}

impl Work<'_> {
    pub fn mode(&self) -> &ModeArgs {
        match self {
            Work::Render(a) => &a.mode,
            Work::Verify(a) => &a.mode,
            Work::Sweep(a) => &a.mode,
        }
    }
}

const MIB: u64 = 1 << 20;
/// One linear HDR image, `[f32; 4]` a pixel.
const IMAGE: u64 = 16;
/// `restir_cpu::reference_with_error` beyond the image it returns: its `(Vec3, [f32; 4])`
/// a pixel (28 bytes) and the standard errors (16), dropped once it returns.
const REFERENCE_TRANSIENT: u64 = 44;
/// What writing final.png and final.exr (and each frame's) adds: the RGB8 tone-mapped
/// copy (3 bytes) and the encoders' buffers; with the twin's threads' growth, 198 bytes
/// a pixel were measured where the state and image are 188.
const WRITERS: u64 = 16;
/// The twin's threads: stacks touched, the allocator's per-thread arenas, the PNG and
/// EXR encoders' fixed buffers (a 16x16 twin run peaks 15 MiB: 6 MiB before it renders,
/// 8 MiB of light tiles).
const CPU_FIXED: u64 = 8 * MIB;
/// Lavapipe's fixed cost: its libraries' pages (LLVM), the compiled pipelines and
/// wgpu's own state. A 16x16 GPU render peaks at 142 MiB (162 MiB with Mesa's shader
/// cache cold) against 15 MiB on the twin.
const GPU_FIXED: u64 = 160 * MIB;
/// `restir sweep` builds the pipelines of every method's mode: 40 MiB more than a
/// render at 16x16 (cold shader cache).
const SWEEP_PIPELINES: u64 = 64 * MIB;
/// One checked frame of `restir verify` (`src/verify/frame.rs`, `FrameCheck`): the
/// reference and its standard errors (2 x 16), their four f64 channels (2 x 32), the
/// luminance (8), three region indices (3 x 8); the runs' sums in total and of the block
/// being rendered (2 x `VERIFY_SUMS`); then what its result adds (the mean image, z-scores
/// and mismatch flags: 21) while the others still stand.
const VERIFY_FRAME: u64 = 128 + 2 * VERIFY_SUMS + 21;
/// A block's sums (`src/verify/sums.rs`, `Sums`): the f64 sum and sum of squares (16),
/// the first run's channels (32), the RGB sums (24) and two flags. A shard keeps each of
/// its blocks' and their bytes for the file, and the references' (64).
const VERIFY_SUMS: u64 = 74;
/// ... and the largest passing allocation: reading the cached reference (its file's
/// bytes and their copy, 2 x 32, and the image and standard errors split off, 32).
const VERIFY_TRANSIENT: u64 = 96;

/// Whether the estimate is the GPU backend's: `--backend gpu`, and no `--backend` (the
/// GPU is tried first; where it falls back to the twin, the GPU's larger figure stands).
pub fn is_gpu(mode: &ModeArgs) -> bool {
    mode.backend != Some(Backend::Cpu)
}

/// Bytes of the frame's buffers: on the GPU every buffer and texture of the resource
/// table (`frame_memory`: the G-buffer pair and their texture copies, the stored
/// reservoirs, the image, the light tiles, both reservoir slots); the twin's
/// `FrameState` holds the same buffers but the texture copies and uniforms.
fn frame_bytes(s: &Sizes, gpu: bool) -> u64 {
    if gpu {
        return frame_memory(s).iter().map(|(_, b)| b).sum();
    }
    RESOURCES
        .iter()
        .filter(|r| !r.is_scene() && !matches!(r.access, Access::Texels | Access::Uniform))
        .map(|r| match r.backing {
            Backing::GbufferCurrent => 2 * r.bytes(s),
            _ => r.bytes(s),
        })
        .sum()
}

/// Peak bytes a run of `work` on `scene` at `width` x `height` holds on the GPU backend
/// (lavapipe) or the twin, `resident` being what the process holds now (VmRSS: the
/// binary, its libraries, the loaded scene).
pub fn estimate(
    scene: &Scene,
    (width, height): (u32, u32),
    work: Work,
    resident: u64,
    gpu: bool,
) -> u64 {
    let s = scene.sizes(width, height);
    let state = frame_bytes(&s, gpu);
    // The twin's FrameState, which `reset` builds anew while the old one still stands; on
    // the GPU the host FrameState it uploads and wgpu's staging copy of it.
    let host_state = frame_bytes(&s, false);
    let reset = if gpu { 2 * host_state } else { host_state };
    let scene_rows: u64 = RESOURCES
        .iter()
        .filter(|r| r.is_scene())
        .map(|r| r.bytes(&s))
        .sum();
    // The scene on the GPU (its buffers and textures, and the staging copies of their
    // upload); an animation also copies the rows of each frame (`Scene::at`).
    let animated = scene.animation.is_some();
    let scene_copies = scene_rows * (2 * gpu as u64 + animated as u64);
    // A read-back image: the twin's clone; on the GPU a staging buffer and its copy.
    let readback = if gpu { 2 * IMAGE } else { IMAGE };
    let fixed = if gpu { GPU_FIXED } else { CPU_FIXED };
    let per_pixel = match work {
        Work::Render(a) => readback + WRITERS + render_images(a, animated),
        Work::Verify(a) => {
            let checked = match animated {
                true => a.frames.or(scene.frames()).unwrap_or(4) as u64,
                false => 1,
            };
            let blocks = a.shard.map_or(0, |k| {
                k.part(restir::verify::block_count(a.runs)).len() as u64
            });
            let shard = a.shard.map_or(0, |_| 2 * blocks * VERIFY_SUMS + 64);
            readback + checked * (VERIFY_FRAME + shard) + VERIFY_TRANSIENT
        }
        Work::Sweep(a) => {
            // A reference for each frame of an animation, the frame's accumulated image
            // and SSIM's two f64 luminance images.
            let references = match scene.frames() {
                Some(n) => a.frames.max(n) as u64,
                None => 1,
            };
            readback + references * IMAGE + REFERENCE_TRANSIENT + IMAGE + 16
        }
    };
    // `verify` and `sweep` reset the renderer before every run or method.
    let resets = !matches!(work, Work::Render(_)) as u64 * reset;
    let sweep = (gpu && matches!(work, Work::Sweep(_))) as u64 * SWEEP_PIPELINES;
    resident + fixed + sweep + scene_copies + state + resets + s.pixels * per_pixel
}

/// Host bytes a pixel of the images a render keeps beside the frame buffers.
fn render_images(a: &RenderArgs, animated: bool) -> u64 {
    let mut b = 0;
    if a.reference {
        // The last frame's reference, and another frame's at a time in an animation.
        b += IMAGE + REFERENCE_TRANSIENT + animated as u64 * IMAGE;
    }
    if animated {
        // preview.png keeps every frame tone-mapped (RGB8), beside its reference.
        b += a.frames as u64 * if a.reference { 6 } else { 3 };
        if a.reference {
            // The artefacts' tracker (`src/artefacts.rs`): this and the previous frame's
            // G-buffer (64) and f64 error and reference luminance (16), the disoccluded
            // mask, the autocorrelation's and the lag events' per-pixel vectors.
            b += 2 * (64 + 16) + 32;
        }
    }
    if a.accumulate {
        // Two blocks of f64 RGB sums (three while a new block replaces the older one)
        // and the mean image.
        b += 3 * 24 + IMAGE;
    }
    b
}
