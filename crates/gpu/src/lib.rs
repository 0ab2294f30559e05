//! The wgpu side: one context, one pass table, pipelines and buffers built from it,
//! timestamp queries per dispatch, and typed read-back for tests.

use anyhow::{anyhow, bail, Context, Result};
use restir_scene::*;
use std::collections::HashMap;
use wgpu::util::DeviceExt;

/// One row per pass: the WGSL file, entry point, workgroup size, and which reservoir
/// bindings of group 2 it uses. Pipelines are built from this table only.
pub struct PassEntry {
    pub pass: Pass,
    pub source: &'static str,
    pub entry: &'static str,
    pub workgroup: [u32; 3],
    pub reads_input: bool,
    pub writes_output: bool,
    pub grid: Grid,
}

/// What a pass's threads run over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grid {
    /// One thread per pixel.
    Pixels,
    /// One thread per light-tile entry.
    LightTiles,
}

macro_rules! shader {
    ($name:literal) => {
        include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../shaders/",
            $name,
            ".wgsl"
        ))
    };
}

pub const PASS_TABLE: [PassEntry; 7] = [
    PassEntry {
        pass: Pass::Gbuffer,
        source: shader!("gbuffer"),
        entry: "main",
        workgroup: [8, 8, 1],
        reads_input: false,
        writes_output: false,
        grid: Grid::Pixels,
    },
    PassEntry {
        pass: Pass::PresampleLights,
        source: shader!("presample_lights"),
        entry: "main",
        workgroup: [64, 1, 1],
        reads_input: false,
        writes_output: false,
        grid: Grid::LightTiles,
    },
    PassEntry {
        pass: Pass::InitialRis,
        source: shader!("initial_ris"),
        entry: "main",
        workgroup: [8, 8, 1],
        reads_input: false,
        writes_output: true,
        grid: Grid::Pixels,
    },
    PassEntry {
        pass: Pass::Visibility,
        source: shader!("visibility"),
        entry: "main",
        workgroup: [8, 8, 1],
        reads_input: false,
        writes_output: true,
        grid: Grid::Pixels,
    },
    PassEntry {
        pass: Pass::TemporalReuse,
        source: shader!("temporal_reuse"),
        entry: "main",
        workgroup: [8, 8, 1],
        reads_input: true,
        writes_output: true,
        grid: Grid::Pixels,
    },
    PassEntry {
        pass: Pass::SpatialReuse,
        source: shader!("spatial_reuse"),
        entry: "main",
        workgroup: [8, 8, 1],
        reads_input: true,
        writes_output: true,
        grid: Grid::Pixels,
    },
    PassEntry {
        pass: Pass::Shade,
        source: shader!("shade"),
        entry: "main",
        workgroup: [8, 8, 1],
        reads_input: true,
        writes_output: false,
        grid: Grid::Pixels,
    },
];

/// Shared by every pass (`shaders/shared/common.wgsl`).
pub const COMMON_WGSL: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shaders/shared/common.wgsl"
));

/// Most spatial iterations (one small uniform buffer each).
pub const MAX_SPATIAL_ITERATIONS: u32 = 16;

pub fn entry(pass: Pass) -> &'static PassEntry {
    PASS_TABLE
        .iter()
        .find(|e| e.pass == pass)
        .expect("every pass has a table row")
}

/// The GPU label of a pass: `restir.<name>`.
pub fn label(pass: Pass) -> String {
    format!("restir.{}", pass.name())
}

/// The WGSL module of a pass: the shared struct declarations and constants generated
/// from Rust, the common code, then the pass's own file.
pub fn shader_source(pass: Pass) -> String {
    format!(
        "{}\n{}\n{}\n{}",
        wgsl_consts(),
        wgsl_structs(),
        COMMON_WGSL,
        entry(pass).source
    )
}

pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    pub timestamps: bool,
}

/// How to get a Vulkan driver on a machine without a GPU.
pub const INSTALL_HINT: &str =
    "install a Vulkan driver; without a GPU, Mesa's lavapipe works: apt-get install -y mesa-vulkan-drivers";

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
        let needed = 12;
        if limits.max_storage_buffers_per_shader_stage < needed {
            bail!(
                "adapter {} offers {} storage buffers per shader stage; the passes need {needed}",
                info.name,
                limits.max_storage_buffers_per_shader_stage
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
        Ok(GpuContext {
            device,
            queue,
            info,
            limits,
            timestamps,
        })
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
}

/// GPU time of one dispatch.
#[derive(Clone, Debug)]
pub struct DispatchTime {
    pub pass: Pass,
    pub iteration: u32,
    pub ms: f64,
}

/// Timings of one run of dispatches; `total_ms` spans the first start to the last end.
#[derive(Clone, Debug, Default)]
pub struct Timings {
    pub dispatches: Vec<DispatchTime>,
    pub total_ms: Option<f64>,
}

impl Timings {
    /// Milliseconds per pass name (spatial iterations summed).
    pub fn per_pass(&self) -> Vec<(Pass, f64)> {
        let mut out: Vec<(Pass, f64)> = Vec::new();
        for d in &self.dispatches {
            match out.iter_mut().find(|(p, _)| *p == d.pass) {
                Some((_, ms)) => *ms += d.ms,
                None => out.push((d.pass, d.ms)),
            }
        }
        out
    }
}

/// The mode fields of [`FrameUniforms`] that the shaders are specialised on (WGSL
/// `override` constants of the same names in upper case).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Mode {
    pub unbiased: bool,
    pub mis: u32,
    pub reuse_visibility: bool,
    pub shade_ray: bool,
    pub light_sampler: u32,
}

impl Mode {
    pub fn of(u: &FrameUniforms) -> Mode {
        Mode {
            unbiased: u.unbiased != 0,
            mis: u.mis,
            reuse_visibility: u.reuse_visibility != 0,
            shade_ray: u.shade_ray != 0,
            light_sampler: u.light_sampler,
        }
    }
    fn constants(&self) -> Vec<(&'static str, f64)> {
        let b = |v: bool| if v { 1.0 } else { 0.0 };
        vec![
            ("UNBIASED", b(self.unbiased)),
            ("MIS", self.mis as f64),
            ("REUSE_VISIBILITY", b(self.reuse_visibility)),
            ("SHADE_RAY", b(self.shade_ray)),
            ("LIGHT_SAMPLER", self.light_sampler as f64),
        ]
    }
}

/// Two timestamps per dispatch: gbuffer, presample_lights, initial_ris, visibility,
/// temporal_reuse, the spatial iterations, shade.
const MAX_QUERIES: u32 = 2 * (5 + MAX_SPATIAL_ITERATIONS + 1);

pub struct GpuRenderer<'c> {
    ctx: &'c GpuContext,
    pub width: u32,
    pub height: u32,
    modules: HashMap<Pass, wgpu::ShaderModule>,
    pipeline_layout: wgpu::PipelineLayout,
    pipelines: HashMap<(Pass, Mode), wgpu::ComputePipeline>,
    scene_group: wgpu::BindGroup,
    frame_groups: [wgpu::BindGroup; 2],
    pass_groups: HashMap<(Slot, Slot, u32), wgpu::BindGroup>,
    frame_uniforms: wgpu::Buffer,
    gbuffers: [wgpu::Buffer; 2],
    stored: wgpu::Buffer,
    slots: [wgpu::Buffer; 2],
    image: wgpu::Buffer,
    light_tiles: wgpu::Buffer,
    queries: Option<(wgpu::QuerySet, wgpu::Buffer, wgpu::Buffer)>,
    /// Which G-buffer is current: flips at every frame, like `FrameState::begin_frame`.
    parity: usize,
}

fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: false },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn bind(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    buffers: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}

/// A storage buffer holding `data`, or one zeroed element when it is empty.
fn storage_init<T: bytemuck::Pod + Default>(
    device: &wgpu::Device,
    label: &str,
    data: &[T],
) -> wgpu::Buffer {
    let one = [T::default()];
    let contents: &[T] = if data.is_empty() { &one } else { data };
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::cast_slice(contents),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
    })
}

impl<'c> GpuRenderer<'c> {
    pub fn new(ctx: &'c GpuContext, scene: &Scene, width: u32, height: u32) -> Result<Self> {
        let device = &ctx.device;
        let n = width as u64 * height as u64;
        let max = ctx.limits.max_storage_buffer_binding_size as u64;
        for (what, bytes) in [
            ("G-buffer", n * std::mem::size_of::<GBufferEntry>() as u64),
            (
                "light list",
                (scene.lights.len() * std::mem::size_of::<PointLight>()) as u64,
            ),
            (
                "light table",
                (scene.light_table.len() * std::mem::size_of::<AliasEntry>()) as u64,
            ),
            (
                "BVH",
                (scene.bvh.nodes.len() * std::mem::size_of::<BvhNode>()) as u64,
            ),
            (
                "primitive list",
                (scene.primitives.len() * std::mem::size_of::<Primitive>()) as u64,
            ),
        ] {
            if bytes > max {
                bail!(
                    "the {what} of {} needs {:.1} MiB in one storage buffer; adapter {} allows {:.1} MiB (try a smaller --size or scene)",
                    scene.path.display(),
                    bytes as f64 / 1048576.0,
                    ctx.info.name,
                    max as f64 / 1048576.0
                );
            }
        }
        let layout0 = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("restir.scene"),
            entries: &[
                storage_entry(0),
                storage_entry(1),
                storage_entry(2),
                storage_entry(3),
                storage_entry(4),
            ],
        });
        let layout1 = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("restir.frame"),
            entries: &[
                uniform_entry(0),
                storage_entry(1),
                storage_entry(2),
                storage_entry(3),
                storage_entry(4),
                storage_entry(5),
            ],
        });
        let layout2 = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("restir.pass"),
            entries: &[uniform_entry(0), storage_entry(1), storage_entry(2)],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("restir"),
            bind_group_layouts: &[Some(&layout0), Some(&layout1), Some(&layout2)],
            immediate_size: 0,
        });
        let mut modules = HashMap::new();
        for e in &PASS_TABLE {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(&label(e.pass)),
                source: wgpu::ShaderSource::Wgsl(shader_source(e.pass).into()),
            });
            modules.insert(e.pass, module);
        }

        let nodes = storage_init(device, "restir.nodes", &scene.bvh.nodes);
        let prims = storage_init(device, "restir.primitives", &scene.primitives);
        let mats = storage_init(device, "restir.materials", &scene.materials);
        let lights = storage_init(device, "restir.lights", &scene.lights);
        let table = storage_init(device, "restir.light_table", &scene.light_table);
        let scene_group = bind(
            device,
            "restir.scene",
            &layout0,
            &[&nodes, &prims, &mats, &lights, &table],
        );

        let rw = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST;
        let buffer = |label: &str, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: rw,
                mapped_at_creation: false,
            })
        };
        let gb_size = n * std::mem::size_of::<GBufferEntry>() as u64;
        let res_size = n * std::mem::size_of::<Reservoir>() as u64;
        let gbuffers = [
            buffer("restir.gbuffer0", gb_size),
            buffer("restir.gbuffer1", gb_size),
        ];
        let stored = buffer("restir.stored", res_size);
        let slots = [
            buffer("restir.reservoirs_a", res_size),
            buffer("restir.reservoirs_b", res_size),
        ];
        let image = buffer("restir.image", n * 16);
        let light_tiles = buffer(
            "restir.light_tiles",
            (LIGHT_TILE_COUNT * LIGHT_TILE_SIZE) as u64 * std::mem::size_of::<PointLight>() as u64,
        );
        let frame_uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("restir.frame_uniforms"),
            size: std::mem::size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_groups = [0usize, 1].map(|p| {
            bind(
                device,
                "restir.frame",
                &layout1,
                &[
                    &frame_uniforms,
                    &gbuffers[p],
                    &gbuffers[1 - p],
                    &stored,
                    &image,
                    &light_tiles,
                ],
            )
        });
        let mut pass_groups = HashMap::new();
        for it in 0..MAX_SPATIAL_ITERATIONS {
            let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("restir.pass_uniforms"),
                contents: bytemuck::bytes_of(&PassUniforms {
                    iteration: it,
                    ..Default::default()
                }),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            for (input, output) in [(Slot::A, Slot::B), (Slot::B, Slot::A)] {
                let g = bind(
                    device,
                    "restir.pass",
                    &layout2,
                    &[
                        &params,
                        &slots[slot_index(input)],
                        &slots[slot_index(output)],
                    ],
                );
                pass_groups.insert((input, output, it), g);
            }
        }
        let queries = ctx.timestamps.then(|| {
            let set = device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("restir.timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: MAX_QUERIES,
            });
            let size = MAX_QUERIES as u64 * 8;
            let resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("restir.timestamps.resolve"),
                size,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let readback = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("restir.timestamps.readback"),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            (set, resolve, readback)
        });
        Ok(GpuRenderer {
            ctx,
            width,
            height,
            modules,
            pipeline_layout,
            pipelines: HashMap::new(),
            scene_group,
            frame_groups,
            pass_groups,
            frame_uniforms,
            gbuffers,
            stored,
            slots,
            image,
            light_tiles,
            queries,
            parity: 0,
        })
    }

    /// The pipeline of a pass specialised for a mode, built on first use.
    fn pipeline(&mut self, pass: Pass, mode: Mode) {
        if self.pipelines.contains_key(&(pass, mode)) {
            return;
        }
        let constants = mode.constants();
        let pipeline = self
            .ctx
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(&label(pass)),
                layout: Some(&self.pipeline_layout),
                module: &self.modules[&pass],
                entry_point: Some(entry(pass).entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                cache: None,
            });
        self.pipelines.insert((pass, mode), pipeline);
    }

    /// The G-buffer just written becomes the previous one.
    pub fn begin_frame(&mut self) {
        self.parity = 1 - self.parity;
    }

    /// Runs `dispatches` with uniforms `u` in one submission and waits for them.
    pub fn run(&mut self, u: &FrameUniforms, dispatches: &[Dispatch]) -> Result<Timings> {
        if dispatches.len() as u32 * 2 > MAX_QUERIES {
            bail!(
                "{} dispatches in one frame; at most {}",
                dispatches.len(),
                MAX_QUERIES / 2
            );
        }
        if u.defect != 0 {
            bail!("deliberately broken estimators (defects) exist in the CPU twin only: use --backend cpu");
        }
        let mode = Mode::of(u);
        for d in dispatches {
            self.pipeline(d.pass, mode);
        }
        let device = &self.ctx.device;
        self.ctx
            .queue
            .write_buffer(&self.frame_uniforms, 0, bytemuck::bytes_of(u));
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("restir.frame"),
        });
        for (k, d) in dispatches.iter().enumerate() {
            let e = entry(d.pass);
            if d.iteration >= MAX_SPATIAL_ITERATIONS {
                bail!(
                    "spatial iteration {} beyond the supported {MAX_SPATIAL_ITERATIONS}",
                    d.iteration
                );
            }
            // Passes that touch one slot bind the other one on the unused side, so that no
            // buffer is bound twice as writable storage.
            let (input, output) = match (e.reads_input, e.writes_output) {
                (true, true) => (d.input, d.output),
                (true, false) => (d.input, d.input.other()),
                _ => (d.output.other(), d.output),
            };
            if input == output {
                bail!(
                    "pass {} reads and writes reservoir slot {:?}",
                    d.pass.name(),
                    input
                );
            }
            let label = label(d.pass);
            let timestamp_writes =
                self.queries
                    .as_ref()
                    .map(|(set, _, _)| wgpu::ComputePassTimestampWrites {
                        query_set: set,
                        beginning_of_pass_write_index: Some(2 * k as u32),
                        end_of_pass_write_index: Some(2 * k as u32 + 1),
                    });
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(&label),
                timestamp_writes,
            });
            pass.set_pipeline(&self.pipelines[&(d.pass, mode)]);
            pass.set_bind_group(0, &self.scene_group, &[]);
            pass.set_bind_group(1, &self.frame_groups[self.parity], &[]);
            pass.set_bind_group(2, &self.pass_groups[&(input, output, d.iteration)], &[]);
            let (gx, gy) = match e.grid {
                Grid::Pixels => (
                    self.width.div_ceil(e.workgroup[0]),
                    self.height.div_ceil(e.workgroup[1]),
                ),
                Grid::LightTiles => (
                    (LIGHT_TILE_COUNT * LIGHT_TILE_SIZE).div_ceil(e.workgroup[0]),
                    1,
                ),
            };
            pass.dispatch_workgroups(gx, gy, 1);
        }
        let count = dispatches.len() as u32 * 2;
        if let Some((set, resolve, readback)) = &self.queries {
            enc.resolve_query_set(set, 0..count, resolve, 0);
            enc.copy_buffer_to_buffer(resolve, 0, readback, 0, count as u64 * 8);
        }
        self.ctx.queue.submit([enc.finish()]);
        let Some((_, _, readback)) = &self.queries else {
            self.wait()?;
            return Ok(Timings::default());
        };
        let ticks: Vec<u64> = self.map_read(readback, count as u64 * 8)?;
        let period = self.ctx.queue.get_timestamp_period() as f64 * 1e-6;
        let ms = |a: u64, b: u64| b.saturating_sub(a) as f64 * period;
        Ok(Timings {
            dispatches: dispatches
                .iter()
                .enumerate()
                .map(|(k, d)| DispatchTime {
                    pass: d.pass,
                    iteration: d.iteration,
                    ms: ms(ticks[2 * k], ticks[2 * k + 1]),
                })
                .collect(),
            total_ms: Some(ms(ticks[0], ticks[count as usize - 1])),
        })
    }

    /// One whole frame of the schedule.
    pub fn render_frame(
        &mut self,
        scene: &Scene,
        settings: &Settings,
        frame: u32,
    ) -> Result<Timings> {
        let u = settings.frame_uniforms(scene, self.width, self.height, frame);
        self.begin_frame();
        self.run(&u, &settings.schedule())
    }

    fn wait(&self) -> Result<()> {
        self.ctx
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow!("GPU wait failed: {e}"))?;
        Ok(())
    }

    fn map_read<T: bytemuck::Pod>(&self, buffer: &wgpu::Buffer, size: u64) -> Result<Vec<T>> {
        let slice = buffer.slice(0..size);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .context("map callback lost")?
            .map_err(|e| anyhow!("buffer map failed: {e}"))?;
        let data = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| anyhow!("buffer map failed: {e:?}"))?;
            bytemuck::cast_slice(&view).to_vec()
        };
        buffer.unmap();
        Ok(data)
    }

    /// Copies a GPU buffer back (the typed read-back helper).
    fn read<T: bytemuck::Pod>(&self, src: &wgpu::Buffer) -> Result<Vec<T>> {
        let size = src.size();
        let staging = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("restir.readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
        self.ctx.queue.submit([enc.finish()]);
        self.map_read(&staging, size)
    }

    pub fn read_image(&self) -> Result<Vec<[f32; 4]>> {
        self.read(&self.image)
    }

    /// Every frame buffer, by role, as the CPU twin holds them.
    pub fn read_state(&self) -> Result<FrameState> {
        Ok(FrameState {
            width: self.width,
            height: self.height,
            gbuffer_current: self.read(&self.gbuffers[self.parity])?,
            gbuffer_previous: self.read(&self.gbuffers[1 - self.parity])?,
            stored: self.read(&self.stored)?,
            a: self.read(&self.slots[0])?,
            b: self.read(&self.slots[1])?,
            image: self.read(&self.image)?,
            light_tiles: self.read(&self.light_tiles)?,
        })
    }

    /// Uploads a CPU state, so that a pass can be compared from identical inputs.
    pub fn write_state(&self, s: &FrameState) -> Result<()> {
        if (s.width, s.height) != (self.width, self.height) {
            bail!(
                "state is {}x{}, renderer {}x{}",
                s.width,
                s.height,
                self.width,
                self.height
            );
        }
        let q = &self.ctx.queue;
        q.write_buffer(
            &self.gbuffers[self.parity],
            0,
            bytemuck::cast_slice(&s.gbuffer_current),
        );
        q.write_buffer(
            &self.gbuffers[1 - self.parity],
            0,
            bytemuck::cast_slice(&s.gbuffer_previous),
        );
        q.write_buffer(&self.stored, 0, bytemuck::cast_slice(&s.stored));
        q.write_buffer(&self.slots[0], 0, bytemuck::cast_slice(&s.a));
        q.write_buffer(&self.slots[1], 0, bytemuck::cast_slice(&s.b));
        q.write_buffer(&self.image, 0, bytemuck::cast_slice(&s.image));
        q.write_buffer(&self.light_tiles, 0, bytemuck::cast_slice(&s.light_tiles));
        q.submit([]);
        self.wait()
    }
}

fn slot_index(s: Slot) -> usize {
    match s {
        Slot::A => 0,
        Slot::B => 1,
    }
}
