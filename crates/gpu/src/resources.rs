//! Buffers, bind-group layouts and bind groups, all derived from the resource table
//! (`restir_frame::resources`): no binding is listed a second time here.

use crate::{texels, GpuContext};
use anyhow::Result;
use restir_frame::resources::{Access, Backing, Resource, Sizes, RESOURCES, TEXEL_ROW};
use restir_frame::*;
use restir_scene::Scene;
use std::collections::HashMap;
use wgpu::util::DeviceExt;

/// Every buffer of one renderer.
pub struct Buffers {
    /// Rows backed by a buffer of their own, by row name.
    pub own: HashMap<&'static str, wgpu::Buffer>,
    /// Rows held in textures ([`Access::Texels`]), by row name.
    pub textures: HashMap<&'static str, wgpu::Texture>,
    /// The two G-buffers; `gbuffers[parity]` is the current one.
    pub gbuffers: [wgpu::Buffer; 2],
    /// Their copies as textures, which the passes after `gbuffer` read (`copy_gbuffer`).
    pub gbuffer_textures: [wgpu::Texture; 2],
    /// Reservoir slots A and B.
    pub slots: [wgpu::Buffer; 2],
    /// The pass uniforms of each spatial iteration.
    pub per_iteration: Vec<wgpu::Buffer>,
}

fn bytes_of<T: bytemuck::Pod>(v: &[T]) -> &[u8] {
    bytemuck::cast_slice(v)
}

/// The scene rows that change between the frames of an animation, and those that change
/// too when objects move.
pub const ANIMATED_ROWS: [&str; 5] = [
    "lights",
    "light_table",
    "light_tree",
    "lights_previous",
    "light_links",
];
pub const MOVING_ROWS: [&str; 8] = [
    "nodes",
    "primitives",
    "prim_objects",
    "prim_uvs",
    "prim_normals",
    "prim_colors",
    "objects",
    "moved",
];

impl Buffers {
    /// Writes frame f's lights and light-id translation, and with moving objects both
    /// frames' geometry (`scene` is `Scene::at(f)`).
    pub fn upload_frame(&self, ctx: &GpuContext, scene: &Scene) {
        let moving = scene.prev_tree.is_some();
        let rows = RESOURCES.iter().filter(|r| {
            ANIMATED_ROWS.contains(&r.name) || (moving && MOVING_ROWS.contains(&r.name))
        });
        for r in rows {
            if let Some(data) = scene_data(scene, r) {
                match self.textures.get(r.name) {
                    Some(t) => texels::write(ctx, t, data),
                    None => ctx.queue.write_buffer(&self.own[r.name], 0, data),
                }
            }
        }
    }
}

/// A scene row held in texel rows (at least the table's, more if the data needs them).
fn scene_texture(
    ctx: &GpuContext,
    label: &str,
    r: &Resource,
    s: &Sizes,
    data: &[u8],
) -> wgpu::Texture {
    let rows = r
        .texel_rows(s)
        .max(data.len().div_ceil(16 * TEXEL_ROW as usize) as u64);
    let t = texels::texture(&ctx.device, label, rows);
    texels::write(ctx, &t, data);
    t
}

/// A scene row's storage buffer, holding `data`.
fn scene_buffer(
    ctx: &GpuContext,
    label: &str,
    r: &Resource,
    s: &Sizes,
    data: &[u8],
) -> wgpu::Buffer {
    // Sized for the largest frame of an animation (`Sizes`); a binding cannot be empty:
    // an empty list gets one zeroed element.
    let b = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: r.bytes(s).max(r.elem_bytes).max(data.len() as u64),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ctx.queue.write_buffer(&b, 0, data);
    b
}

/// One uniform buffer of pass uniforms for each spatial iteration.
fn iteration_uniforms(device: &wgpu::Device, label: &str) -> Vec<wgpu::Buffer> {
    (0..MAX_SPATIAL_ITERATIONS)
        .map(|it| {
            let params = PassUniforms {
                iteration: it,
                ..Default::default()
            };
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::bytes_of(&params),
                usage: wgpu::BufferUsages::UNIFORM,
            })
        })
        .collect()
}

/// The scene's data for a scene row, or None for a frame row.
fn scene_data<'a>(scene: &'a Scene, r: &Resource) -> Option<&'a [u8]> {
    Some(match r.name {
        "nodes" => bytes_of(&scene.bvh.nodes),
        "primitives" => bytes_of(&scene.primitives),
        "materials" => bytes_of(&scene.materials),
        "lights" => bytes_of(&scene.lights),
        "light_table" => bytes_of(&scene.light_table),
        "light_tree" => bytes_of(&scene.light_tree),
        "lights_previous" => bytes_of(&scene.prev_lights),
        "light_links" => bytes_of(&scene.light_links),
        "prim_objects" => bytes_of(&scene.prim_objects),
        "objects" => bytes_of(&scene.objects),
        "moved" => bytes_of(&scene.moved),
        "textures" => bytes_of(&scene.textures),
        "texel_quads" => bytes_of(&scene.texel_quads),
        "prim_uvs" => bytes_of(&scene.prim_uvs),
        "prim_normals" => bytes_of(&scene.prim_normals),
        "prim_colors" => bytes_of(&scene.prim_colors),
        "emitter_textures" => bytes_of(&scene.emitter_textures),
        _ => return None,
    })
}

impl Buffers {
    pub fn new(ctx: &GpuContext, scene: &Scene, s: &Sizes) -> Result<Buffers> {
        let device = &ctx.device;
        let frame_storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
        let create = |label: String, r: &Resource, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&label),
                size: r.bytes(s),
                usage,
                mapped_at_creation: false,
            })
        };
        let mut own = HashMap::new();
        let mut textures = HashMap::new();
        let (mut gbuffers, mut slots, mut per_iteration) = (Vec::new(), Vec::new(), Vec::new());
        let mut gbuffer_textures = Vec::new();
        for r in &RESOURCES {
            let label = format!("restir.{}", r.name);
            match (r.backing, scene_data(scene, r)) {
                (Backing::Own, Some(data)) if r.access == Access::Texels => {
                    textures.insert(r.name, scene_texture(ctx, &label, r, s, data));
                }
                (Backing::Own, Some(data)) => {
                    own.insert(r.name, scene_buffer(ctx, &label, r, s, data));
                }
                (Backing::Own, None) => {
                    let usage = if r.access == Access::Uniform {
                        uniform
                    } else {
                        frame_storage
                    };
                    own.insert(r.name, create(label, r, usage));
                }
                (Backing::GbufferCurrent, _) if r.access == Access::Texels => {
                    for k in 0..2 {
                        let label = format!("restir.{}{k}", r.name);
                        gbuffer_textures.push(texels::texture(device, &label, r.texel_rows(s)));
                    }
                }
                (Backing::GbufferCurrent, _) => {
                    for k in 0..2 {
                        gbuffers.push(create(format!("restir.gbuffer{k}"), r, frame_storage));
                    }
                }
                (Backing::SlotIn, _) => {
                    for k in ["a", "b"] {
                        slots.push(create(format!("restir.reservoirs_{k}"), r, frame_storage));
                    }
                }
                (Backing::PerIteration, _) => per_iteration = iteration_uniforms(device, &label),
                // The partners of the pairs above.
                (Backing::GbufferPrevious | Backing::SlotOut, _) => {}
            }
        }
        fn pair<T>(v: Vec<T>) -> [T; 2] {
            v.try_into()
                .unwrap_or_else(|_| panic!("the table has both halves of each pair"))
        }
        Ok(Buffers {
            own,
            textures,
            gbuffers: pair(gbuffers),
            gbuffer_textures: pair(gbuffer_textures),
            slots: pair(slots),
            per_iteration,
        })
    }

    /// The texture behind texel row `r` at frame parity `parity`.
    pub fn texture(&self, r: &Resource, parity: usize) -> &wgpu::Texture {
        match r.backing {
            Backing::GbufferCurrent => &self.gbuffer_textures[parity],
            Backing::GbufferPrevious => &self.gbuffer_textures[1 - parity],
            _ => &self.textures[r.name],
        }
    }

    /// Records the copy of G-buffer k into its texture: after the `gbuffer` pass, and
    /// after the state is written from the host.
    pub fn copy_gbuffer(&self, enc: &mut wgpu::CommandEncoder, k: usize) {
        let b = &self.gbuffers[k];
        texels::copy(enc, b, &self.gbuffer_textures[k], b.size());
    }

    /// Records the copy of the previous G-buffer into G-buffer k: a still frame's, which
    /// `gbuffer` did not trace.
    pub fn hold_gbuffer(&self, enc: &mut wgpu::CommandEncoder, k: usize) {
        let b = &self.gbuffers[k];
        enc.copy_buffer_to_buffer(&self.gbuffers[1 - k], 0, b, 0, b.size());
    }

    /// The buffer behind row `r` for one dispatch.
    pub fn resolve(&self, r: &Resource, parity: usize, d: &Dispatch) -> &wgpu::Buffer {
        match r.backing {
            Backing::Own => &self.own[r.name],
            Backing::GbufferCurrent => &self.gbuffers[parity],
            Backing::GbufferPrevious => &self.gbuffers[1 - parity],
            Backing::SlotIn => &self.slots[slot_index(d.input)],
            Backing::SlotOut => &self.slots[slot_index(d.output)],
            Backing::PerIteration => &self.per_iteration[d.iteration as usize],
        }
    }
}

pub fn slot_index(s: Slot) -> usize {
    match s {
        Slot::A => 0,
        Slot::B => 1,
    }
}

/// The layout of bind group `group`, from the table.
pub fn layout(device: &wgpu::Device, group: u32) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = RESOURCES
        .iter()
        .filter(|r| r.group == group)
        .map(|r| wgpu::BindGroupLayoutEntry {
            binding: r.binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: match r.access {
                Access::Texels => wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Uint,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                a => wgpu::BindingType::Buffer {
                    ty: match a {
                        Access::Uniform => wgpu::BufferBindingType::Uniform,
                        Access::Read => wgpu::BufferBindingType::Storage { read_only: true },
                        _ => wgpu::BufferBindingType::Storage { read_only: false },
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
            },
            count: None,
        })
        .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(&format!("restir.group{group}")),
        entries: &entries,
    })
}

/// Bind group `group` with each row's buffer for dispatch `d` at frame parity `parity`.
pub fn bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    buffers: &Buffers,
    group: u32,
    parity: usize,
    d: &Dispatch,
) -> wgpu::BindGroup {
    let views: Vec<(u32, wgpu::TextureView)> = RESOURCES
        .iter()
        .filter(|r| r.group == group && r.access == Access::Texels)
        .map(|r| {
            (
                r.binding,
                buffers.texture(r, parity).create_view(&Default::default()),
            )
        })
        .collect();
    let entries: Vec<wgpu::BindGroupEntry> = RESOURCES
        .iter()
        .filter(|r| r.group == group)
        .map(|r| wgpu::BindGroupEntry {
            binding: r.binding,
            resource: match views.iter().find(|(b, _)| *b == r.binding) {
                Some((_, v)) => wgpu::BindingResource::TextureView(v),
                None => buffers.resolve(r, parity, d).as_entire_binding(),
            },
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(&format!("restir.group{group}")),
        layout,
        entries: &entries,
    })
}
