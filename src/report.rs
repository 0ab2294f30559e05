//! What a run writes about itself (report.json), the JSON writer, and the errors that
//! exit 2.

use anyhow::{Context, Result};
use restir::render::Backend;
use restir_eval::ErrorMetrics;
use restir_frame::Settings;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(serde::Serialize)]
pub struct FrameReport {
    pub frame: u32,
    pub ms: f64,
    /// Milliseconds per pass: GPU timestamp queries, or the CPU twin's wall clock.
    pub passes_ms: BTreeMap<&'static str, f64>,
    /// Rays per pixel each pass traced (counted by `trace`, in WGSL or in the twin), and
    /// their sum over the frame.
    pub rays_per_pixel: BTreeMap<&'static str, f64>,
    pub frame_rays_per_pixel: f64,
    #[serde(flatten)]
    pub error: Option<ErrorMetrics>,
    /// With `--accumulate`: how many frames the image is the mean of.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accumulated: Option<u32>,
    /// An animated scene with `--reference`: this frame's temporal artefacts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub artefacts: Option<restir::artefacts::FrameArtefacts>,
}

#[derive(serde::Serialize)]
pub struct Report {
    pub command: String,
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    pub settings: Settings,
    pub backend: Backend,
    pub adapter: String,
    pub timing_source: &'static str,
    /// The CPU twin's speed paths this run took (`restir_cpu::fast`; none under
    /// `RESTIR_TWIN_PLAIN=all`); empty on the GPU.
    pub twin_speed_paths: Vec<&'static str>,
    pub median_frame_ms: f64,
    pub median_pass_ms: BTreeMap<&'static str, f64>,
    /// Reading the scene and making all it needs (every frame's BVH included), ms.
    pub load_ms: f64,
    /// With moving objects: the animation's bounds (every frame posed) and the objects'
    /// trees, once at load, ms.
    pub object_trees_ms: Option<f64>,
    /// With moving objects: each animation frame's BVH (the frame posed, those trees
    /// refitted and joined, at load), ms.
    pub bvh_build_ms: Option<Vec<f64>>,
    /// An animated scene with `--reference`: each change of the light list and the
    /// frames its region took to come within 5% of its reference.
    pub lag: Option<Vec<restir::artefacts::LagEvent>>,
    pub per_frame: Vec<FrameReport>,
    pub reference: Option<ReferenceReport>,
    pub memory: Memory,
    pub exposure: f32,
    pub outputs: Vec<String>,
}

#[derive(serde::Serialize)]
pub struct ReferenceReport {
    pub file: String,
    pub ms: f64,
    pub clipped_fraction: f64,
    pub first_frame: Option<ErrorMetrics>,
    pub last_frame: Option<ErrorMetrics>,
}

#[derive(serde::Serialize)]
pub struct Memory {
    pub reservoir_bytes: usize,
    pub gbuffer_entry_bytes: usize,
    /// Every frame buffer of the resource table (G-buffers, reservoirs, image, light
    /// tiles, uniforms), in MiB; the light tiles are allocated whatever the sampler.
    pub buffers_mib: BTreeMap<&'static str, f64>,
    /// Their sum.
    pub frame_buffers_mib: f64,
}

impl Memory {
    pub fn of(width: u32, height: u32) -> Memory {
        let sizes = restir_frame::resources::Sizes {
            pixels: width as u64 * height as u64,
            ..Default::default()
        };
        let mib = |b: u64| b as f64 / 1048576.0;
        let buffers = restir_frame::resources::frame_memory(&sizes);
        Memory {
            reservoir_bytes: std::mem::size_of::<restir_frame::Reservoir>(),
            gbuffer_entry_bytes: std::mem::size_of::<restir_frame::GBufferEntry>(),
            frame_buffers_mib: mib(buffers.iter().map(|(_, b)| b).sum()),
            buffers_mib: buffers.into_iter().map(|(n, b)| (n, mib(b))).collect(),
        }
    }
}

#[derive(Debug)]
pub struct UsageError(pub String);
impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for UsageError {}

/// Pretty JSON, written through a temporary file (no partial file on failure).
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    restir_eval::write_atomic(path, |tmp| {
        std::fs::write(tmp, serde_json::to_string_pretty(value)? + "\n")
            .with_context(|| format!("cannot write {}", path.display()))
    })
}

pub fn adapter_of(ctx: &Option<restir_gpu::GpuContext>) -> String {
    match ctx {
        Some(c) => c.adapter_description(),
        None => format!("CPU twin, {} threads", rayon_threads()),
    }
}

pub fn rayon_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}
