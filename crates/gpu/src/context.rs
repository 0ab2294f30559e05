//! The device: one context built once, and device errors as messages instead of panics.

use anyhow::{anyhow, bail, Context, Result};
use std::sync::{Arc, Mutex};

pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    pub timestamps: bool,
    /// The first error no scope caught (wgpu's default handler would panic).
    uncaptured: Arc<Mutex<Option<String>>>,
}

/// How to get a Vulkan driver on a machine without a GPU.
pub const INSTALL_HINT: &str =
    "install a Vulkan driver; without a GPU, Mesa's lavapipe works: apt-get install -y mesa-vulkan-drivers";

/// Most RIS candidates on lavapipe: half its loop limit, the rest left to the other loops.
pub const LAVAPIPE_MAX_CANDIDATES: u32 = 1 << 15;

/// A wgpu error on one line: its sources joined, labels included.
pub fn one_line(e: &wgpu::Error) -> String {
    let mut parts = vec![e.to_string()];
    let mut src = std::error::Error::source(e);
    while let Some(s) = src {
        parts.push(s.to_string());
        src = s.source();
    }
    let text = parts.join(": ");
    let words: Vec<&str> = text.split_whitespace().collect();
    words.join(" ")
}

impl GpuContext {
    /// The first high-performance adapter on Vulkan, Metal or DX12 (not GL: it has no
    /// storage buffers in every stage we need).
    pub fn new() -> Result<Self> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::PRIMARY,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| anyhow!("no GPU adapter found ({e}); {INSTALL_HINT}"))?;
        let info = adapter.get_info();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let limits = adapter.limits();
        let needed = restir_frame::resources::storage_buffers_per_stage();
        if limits.max_storage_buffers_per_shader_stage < needed {
            bail!(
                "adapter {} offers {} storage buffers per shader stage; the passes need {needed}",
                info.name,
                limits.max_storage_buffers_per_shader_stage
            );
        }
        let textures = restir_frame::resources::sampled_textures_per_stage();
        if limits.max_sampled_textures_per_shader_stage < textures {
            bail!(
                "adapter {} offers {} sampled textures per shader stage; the passes need {textures}",
                info.name,
                limits.max_sampled_textures_per_shader_stage
            );
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("restir"),
            required_features: if timestamps {
                wgpu::Features::TIMESTAMP_QUERY
            } else {
                wgpu::Features::empty()
            },
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .with_context(|| format!("cannot open device {}", info.name))?;
        let uncaptured = Arc::new(Mutex::new(None));
        let slot = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let mut s = slot.lock().unwrap_or_else(|p| p.into_inner());
            s.get_or_insert_with(|| one_line(&e));
        }));
        Ok(GpuContext {
            device,
            queue,
            info,
            limits,
            timestamps,
            uncaptured,
        })
    }

    /// Most RIS candidates per pixel this adapter runs correctly. Lavapipe (llvmpipe) ends
    /// a shader invocation after 65535 loop iterations in all (Mesa's
    /// LP_MAX_TGSI_LOOP_ITERATIONS: one counter for every loop, never reset), and RIS
    /// iterates once a candidate; other drivers have no such limit.
    pub fn max_candidates(&self) -> u32 {
        if self.info.driver.contains("llvmpipe") || self.info.name.contains("llvmpipe") {
            LAVAPIPE_MAX_CANDIDATES
        } else {
            restir_frame::MAX_CANDIDATES
        }
    }

    /// Refuses a candidate count above `max_candidates`, naming the option that gave it
    /// and saying what to do instead.
    pub fn check_candidates(&self, option: &str, candidates: u32) -> Result<(), String> {
        if candidates <= self.max_candidates() {
            return Ok(());
        }
        Err(format!(
            "{option} {candidates} exceeds the {} that {} runs correctly (lavapipe stops a shader after 65535 loop iterations); use --backend cpu (up to {}) or fewer",
            self.max_candidates(),
            self.info.name,
            restir_frame::MAX_CANDIDATES
        ))
    }

    pub fn adapter_description(&self) -> String {
        format!(
            "{} ({:?}, {:?}, driver {} {})",
            self.info.name,
            self.info.backend,
            self.info.device_type,
            self.info.driver,
            self.info.driver_info
        )
    }

    /// Runs `f` inside error scopes for validation, out-of-memory and internal errors;
    /// an error becomes one line that says what was being done (`what`) and wgpu's
    /// message, which names the resource by its label.
    pub fn checked<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let internal = self.device.push_error_scope(wgpu::ErrorFilter::Internal);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = f();
        let errors = [
            pollster::block_on(validation.pop()),
            pollster::block_on(internal.pop()),
            pollster::block_on(oom.pop()),
        ];
        if let Some(e) = errors.into_iter().flatten().next() {
            bail!("GPU error while {what}: {}", one_line(&e));
        }
        self.take_uncaptured(what)?;
        Ok(value)
    }

    /// Fails if the device reported an error that no scope caught.
    pub fn take_uncaptured(&self, what: &str) -> Result<()> {
        let e = self
            .uncaptured
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take();
        match e {
            Some(e) => bail!("GPU error while {what}: {e}"),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx() -> GpuContext {
        GpuContext::new().unwrap_or_else(|e| {
            panic!("this test needs a Vulkan adapter and found none: {e:#}\n{INSTALL_HINT}")
        })
    }

    /// A buffer that is both mappable for reading and storage is invalid without a
    /// feature we never ask for.
    fn invalid_buffer(ctx: &GpuContext) -> wgpu::Buffer {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("restir.test_invalid"),
            size: 64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        })
    }

    #[test]
    fn a_device_error_is_one_line_naming_the_step_and_the_buffer() {
        let ctx = ctx();
        let err = ctx
            .checked("allocating the test buffer", || invalid_buffer(&ctx))
            .err()
            .expect("an invalid buffer must fail");
        let msg = format!("{err:#}");
        assert!(!msg.contains('\n'), "not one line: {msg}");
        assert!(msg.contains("allocating the test buffer"), "{msg}");
        assert!(msg.contains("restir.test_invalid"), "{msg}");
        // A valid step afterwards is not blamed for it.
        ctx.checked("nothing", || ()).unwrap();
    }

    #[test]
    fn an_error_outside_any_scope_is_reported_by_the_next_step() {
        let ctx = ctx();
        let _ = invalid_buffer(&ctx);
        let err = ctx
            .checked("the next step", || ())
            .err()
            .expect("must fail");
        let msg = format!("{err:#}");
        assert!(
            msg.contains("the next step") && msg.contains("restir.test_invalid"),
            "{msg}"
        );
        ctx.take_uncaptured("again").unwrap();
    }
}
