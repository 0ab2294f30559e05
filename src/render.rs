//! One renderer over the two backends: the WGSL passes (wgpu) or their CPU twin.

use anyhow::Result;
use restir_frame::{FrameState, Settings};
use restir_gpu::{GpuContext, GpuRenderer};
use restir_scene::Scene;
use std::collections::BTreeMap;
use std::time::Instant;

#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// WGSL compute passes through wgpu (Vulkan, Metal or DX12; lavapipe without a GPU).
    Gpu,
    /// The CPU twin of every pass (Rust, multi-threaded); gives the same images.
    Cpu,
}

pub enum Renderer<'c> {
    Gpu(GpuRenderer<'c>),
    Cpu(FrameState),
}

/// The time of one frame: GPU timestamp total (or wall clock) and ms per pass (GPU
/// timestamps, or the CPU twin's wall clock).
pub struct FrameTime {
    pub ms: f64,
    pub passes_ms: BTreeMap<&'static str, f64>,
    /// Rays each pass traced (counted in WGSL, or by the twin).
    pub rays: BTreeMap<&'static str, u64>,
}

impl<'c> Renderer<'c> {
    pub fn new(
        ctx: Option<&'c GpuContext>,
        scene: &Scene,
        width: u32,
        height: u32,
    ) -> Result<Self> {
        Ok(match ctx {
            Some(c) => Renderer::Gpu(GpuRenderer::new(c, scene, width, height)?),
            None => Renderer::Cpu(FrameState::new(width, height)),
        })
    }

    pub fn backend(&self) -> Backend {
        match self {
            Renderer::Gpu(_) => Backend::Gpu,
            Renderer::Cpu(_) => Backend::Cpu,
        }
    }

    /// Forgets all history (G-buffers, stored reservoirs), as before a first frame.
    pub fn reset(&mut self) -> Result<()> {
        match self {
            Renderer::Gpu(g) => g.reset(),
            Renderer::Cpu(state) => {
                *state = FrameState::new(state.width, state.height);
                Ok(())
            }
        }
    }

    pub fn frame(&mut self, scene: &Scene, settings: &Settings, frame: u32) -> Result<FrameTime> {
        let t = Instant::now();
        match self {
            Renderer::Gpu(g) => {
                let timings = g.render_frame(scene, settings, frame)?;
                let wall = t.elapsed().as_secs_f64() * 1e3;
                let passes_ms = timings
                    .per_pass()
                    .into_iter()
                    .map(|(p, ms)| (p.name(), ms))
                    .collect();
                Ok(FrameTime {
                    ms: timings.total_ms.unwrap_or(wall),
                    passes_ms,
                    rays: named(timings.rays),
                })
            }
            Renderer::Cpu(state) => {
                let run = restir_cpu::render_frame(scene, settings, frame, state);
                Ok(FrameTime {
                    ms: t.elapsed().as_secs_f64() * 1e3,
                    passes_ms: named(run.ms),
                    rays: named(run.rays),
                })
            }
        }
    }

    /// The last frame's linear HDR image.
    pub fn image(&self) -> Result<Vec<[f32; 4]>> {
        match self {
            Renderer::Gpu(g) => g.read_image(),
            Renderer::Cpu(state) => Ok(state.image.clone()),
        }
    }
}

/// Per-pass values by pass name.
fn named<T>(per_pass: Vec<(restir_frame::Pass, T)>) -> BTreeMap<&'static str, T> {
    per_pass.into_iter().map(|(p, v)| (p.name(), v)).collect()
}
