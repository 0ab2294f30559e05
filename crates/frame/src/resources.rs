//! The resource table: every buffer binding the passes see, once. The WGSL declarations,
//! the GPU's bind-group layouts, buffers and bind groups, the size checks against the
//! adapter's limits, the memory report and the storage-buffer count are derived from it.
//! Bind groups go by change rate: 0 = the scene (uploaded once), 1 = the frame, 2 = one
//! dispatch (docs/design.md section 2).

use crate::consts::{ACTIVE_HEADER, LIGHT_TILE_COUNT, LIGHT_TILE_SIZE, RAY_COUNT_SPREAD};
use crate::pass::Pass;
use crate::shared::*;
use std::mem::size_of;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    Uniform,
    /// Read-only storage: no pass may write it (naga refuses a store).
    Read,
    ReadWrite,
    /// Read-only scene data in an `rgba32uint` texture, [`TEXEL_ROW`] texels a row,
    /// element i in texels i T .. (i + 1) T (T = element bytes / 16), read by the generated
    /// `fn <name>_at(i: u32) -> <type>`. Lavapipe reads a storage buffer one lane at a
    /// time (a loop with a branch per lane and word, whatever the index), a texel in
    /// straight-line code: 0.5-0.7x the cost (docs/design.md section 2).
    Texels,
}

/// Texels in a row of a [`Access::Texels`] texture.
pub const TEXEL_ROW: u64 = 4096;

/// How many elements a buffer holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Count {
    /// One struct (uniforms).
    One,
    /// Two structs, of which the passes read the first (`frame_block`: `FRAME_COPY`).
    Two,
    Pixels,
    LightTiles,
    Nodes,
    Primitives,
    Materials,
    Objects,
    Lights,
    LightTable,
    LightTree,
    /// The scene's base-colour textures, their texel quads, and the triangles' texture
    /// coordinates (none in a scene without textures).
    Textures,
    TexelQuads,
    PrimUvs,
    PrimNormals,
    PrimColors,
    EmitterTextures,
    /// `RAY_COUNT_SPREAD` ray counters for each pass, a 64-byte line each.
    RayCounts,
    /// `ACTIVE_HEADER` words (an indirect dispatch's workgroups x, y, z and the list's
    /// length), then one a pixel.
    Active,
}

/// The buffer a binding is bound to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backing {
    /// A buffer of its own.
    Own,
    /// Two G-buffers swap roles every frame: `current` is the one the frame's parity
    /// names, `previous` the other.
    GbufferCurrent,
    GbufferPrevious,
    /// Two reservoir slots (A, B) ping-pong between dispatches: the dispatch names which
    /// slot is read and which is written.
    SlotIn,
    SlotOut,
    /// One small uniform buffer per spatial iteration.
    PerIteration,
}

pub struct Resource {
    /// The WGSL variable name.
    pub name: &'static str,
    /// What it holds, in a few words, for messages.
    pub what: &'static str,
    pub group: u32,
    pub binding: u32,
    pub access: Access,
    /// WGSL element type (the buffer is `array<ty>` unless `count` is `One`).
    pub ty: &'static str,
    pub elem_bytes: u64,
    /// The element type's fields (name, byte offset) and WGSL types: the texel reader's.
    pub fields: fn() -> Vec<(&'static str, usize)>,
    pub types: fn() -> Vec<&'static str>,
    pub count: Count,
    pub backing: Backing,
}

macro_rules! row {
    ($name:literal, $g:literal, $b:literal, $access:ident, $ty:ty, $count:ident, $backing:ident, $what:literal) => {
        Resource {
            name: $name,
            what: $what,
            group: $g,
            binding: $b,
            access: Access::$access,
            ty: <$ty as GpuShared>::WGSL_NAME,
            elem_bytes: size_of::<$ty>() as u64,
            fields: <$ty as GpuShared>::rust_fields,
            types: <$ty as GpuShared>::wgsl_types,
            count: Count::$count,
            backing: Backing::$backing,
        }
    };
}

/// A buffer element that is a WGSL type of its own, no struct to declare.
macro_rules! plain_element {
    ($(#[$m:meta])* $name:ident($inner:ty) => $wgsl:literal) => {
        $(#[$m])*
        #[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
        #[repr(C)]
        pub struct $name(pub $inner);
        impl GpuShared for $name {
            const WGSL_NAME: &'static str = $wgsl;
            fn wgsl_decl() -> String {
                String::new()
            }
            fn rust_fields() -> Vec<(&'static str, usize)> {
                Vec::new()
            }
            fn wgsl_types() -> Vec<&'static str> {
                Vec::new()
            }
        }
    };
}

plain_element!(
    /// Linear HDR radiance, RGBA (`array<vec4<f32>>`).
    Rgba([f32; 4]) => "vec4<f32>"
);
plain_element!(
    /// A word of an `array<atomic<u32>>`: the ray counters (each thread adds the rays it
    /// traced to one of its pass's `RAY_COUNT_SPREAD` counters, every 16th word, which the
    /// host sums after the submission) and the list of pixels that see geometry.
    AtomicU32(u32) => "atomic<u32>"
);
plain_element!(
    /// A plain `u32`: a pixel's point-light visibility word (`point_visibility`).
    Word(u32) => "u32"
);

// One row per line: the table reads as a table.
#[rustfmt::skip]
pub const RESOURCES: [Resource; 31] = [
    row!("nodes", 0, 0, Texels, BvhNode, Nodes, Own, "BVH"),
    row!("primitives", 0, 1, Texels, Primitive, Primitives, Own, "primitive list"),
    row!("materials", 0, 2, Read, Material, Materials, Own, "material list"),
    row!("lights", 0, 3, Texels, Light, Lights, Own, "light list"),
    row!("light_table", 0, 4, Read, AliasEntry, LightTable, Own, "light table"),
    // The previous frame's lights, where temporal reuse evaluates the previous target.
    row!("lights_previous", 0, 5, Texels, Light, Lights, Own, "previous light list"),
    row!("light_links", 0, 6, Read, LightLink, Lights, Own, "light-id translation"),
    row!("prim_objects", 0, 7, Read, PrimObject, Primitives, Own, "primitive-object list"),
    row!("objects", 0, 8, Read, ObjectMotion, Objects, Own, "object-motion list"),
    // At most one entry per object; `frame.moved_count` of them hold.
    row!("moved", 0, 9, Read, MovedBox, Objects, Own, "moved-object bounds"),
    row!("light_tree", 0, 10, Texels, LightNode, LightTree, Own, "light tree"),
    // Read by `gbuffer` alone, for a material with a texture.
    row!("textures", 0, 11, Texels, TextureInfo, Textures, Own, "texture list"),
    row!("texel_quads", 0, 12, Texels, TexelQuad, TexelQuads, Own, "texture texel"),
    row!("prim_uvs", 0, 13, Texels, PrimUv, PrimUvs, Own, "texture-coordinate list"),
    row!("prim_normals", 0, 14, Texels, PrimNormals, PrimNormals, Own, "vertex-normal list"),
    row!("prim_colors", 0, 15, Texels, PrimColors, PrimColors, Own, "vertex-colour list"),
    // Read wherever a target or shading looks up a textured emitter's emission.
    row!("emitter_textures", 0, 16, Texels, EmitterTexture, EmitterTextures, Own, "textured-emitter list"),
    // Read through `load_frame` into the private `frame` (`FRAME_COPY`).
    row!("frame_block", 1, 0, Uniform, FrameUniforms, Two, Own, "frame uniform"),
    // The passes after `gbuffer` read the G-buffers as texels: copies of the buffer that
    // `gbuffer` writes (`gbuffer_out`), made after it.
    row!("gbuffer_current", 1, 1, Texels, GBufferEntry, Pixels, GbufferCurrent, "G-buffer"),
    row!("gbuffer_previous", 1, 2, Texels, GBufferEntry, Pixels, GbufferPrevious, "previous G-buffer"),
    // The reservoirs shading kept for the next frame's temporal reuse.
    row!("stored", 1, 3, ReadWrite, Reservoir, Pixels, Own, "stored reservoir"),
    row!("image", 1, 4, ReadWrite, Rgba, Pixels, Own, "image"),
    // This frame's light tiles (`presample_lights`), tile after tile.
    row!("light_tiles", 1, 5, ReadWrite, Light, LightTiles, Own, "light-tile"),
    row!("gbuffer_out", 1, 6, ReadWrite, GBufferEntry, Pixels, GbufferCurrent, "G-buffer"),
    // Cleared before each submission, read back after it (report.json's rays per pixel).
    row!("ray_counts", 1, 7, ReadWrite, AtomicU32, RayCounts, Own, "ray counter"),
    // The pixels that see geometry, listed by `gbuffer` (each + 1, in no fixed order) for
    // the passes after it, which run over them alone: on lavapipe a pixel that returns at
    // once still pays for the masked rest of a pass (docs/design.md section 2).
    row!("active_pixels", 1, 8, ReadWrite, AtomicU32, Active, Own, "active-pixel list"),
    // With point lights alone, what each pixel's shadow rays to them found, while nothing
    // changes (pass `visibility`): bit l known, bit 16 + l visible.
    row!("point_visibility", 1, 9, ReadWrite, Word, Pixels, Own, "point-light visibility"),
    // The previous frame's words, copied there by the renderer before a frame where the
    // words answer for the previous frame (`previous_words`; else stale and unread):
    // temporal reuse reads the previous surfaces' answers there.
    row!("point_visibility_previous", 1, 10, ReadWrite, Word, Pixels, Own, "previous point-light visibility"),
    row!("pass_params", 2, 0, Uniform, PassUniforms, One, PerIteration, "pass uniform"),
    row!("reservoirs_in", 2, 1, Read, Reservoir, Pixels, SlotIn, "reservoir"),
    row!("reservoirs_out", 2, 2, ReadWrite, Reservoir, Pixels, SlotOut, "reservoir"),
];

/// The element counts a scene and an image size give.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sizes {
    pub pixels: u64,
    pub nodes: u64,
    pub primitives: u64,
    pub materials: u64,
    pub lights: u64,
    pub light_table: u64,
    pub light_tree: u64,
    pub objects: u64,
    pub textures: u64,
    pub texel_quads: u64,
    pub prim_uvs: u64,
    pub prim_normals: u64,
    pub prim_colors: u64,
    pub emitter_textures: u64,
}

impl Resource {
    pub fn elements(&self, s: &Sizes) -> u64 {
        match self.count {
            Count::One => 1,
            Count::Two => 2,
            Count::Pixels => s.pixels,
            Count::LightTiles => (LIGHT_TILE_COUNT * LIGHT_TILE_SIZE) as u64,
            Count::Nodes => s.nodes,
            Count::Primitives => s.primitives,
            Count::Materials => s.materials,
            Count::Objects => s.objects,
            Count::Lights => s.lights,
            Count::LightTable => s.light_table,
            Count::LightTree => s.light_tree,
            Count::Textures => s.textures,
            Count::TexelQuads => s.texel_quads,
            Count::PrimUvs => s.prim_uvs,
            Count::PrimNormals => s.prim_normals,
            Count::PrimColors => s.prim_colors,
            Count::EmitterTextures => s.emitter_textures,
            Count::RayCounts => (crate::Pass::ALL.len() as u32 * RAY_COUNT_SPREAD * 16) as u64,
            Count::Active => s.pixels + ACTIVE_HEADER as u64,
        }
    }
    /// Bytes of the buffer behind this binding; an empty array still gets one element,
    /// since a binding cannot be empty. A texture: whole rows.
    pub fn bytes(&self, s: &Sizes) -> u64 {
        let b = self.elem_bytes * self.elements(s).max(1);
        if self.access == Access::Texels {
            return b.div_ceil(16 * TEXEL_ROW) * 16 * TEXEL_ROW;
        }
        b
    }
    /// Rows of a [`Access::Texels`] texture.
    pub fn texel_rows(&self, s: &Sizes) -> u64 {
        self.bytes(s) / (16 * TEXEL_ROW)
    }
    /// Data of the scene, uploaded once (group 0).
    pub fn is_scene(&self) -> bool {
        self.group == 0
    }
    /// The WGSL declaration.
    pub fn wgsl(&self) -> String {
        let space = match self.access {
            Access::Uniform => "uniform".to_string(),
            Access::Read => "storage, read".to_string(),
            Access::ReadWrite => "storage, read_write".to_string(),
            Access::Texels => return self.texel_reader(),
        };
        let ty = match self.count {
            Count::One => self.ty.to_string(),
            Count::Two => format!("array<{}, 2>", self.ty),
            _ => format!("array<{}>", self.ty),
        };
        format!(
            "@group({}) @binding({}) var<{space}> {}: {ty};\n",
            self.group, self.binding, self.name
        )
    }
}

pub fn resource(name: &str) -> &'static Resource {
    RESOURCES
        .iter()
        .find(|r| r.name == name)
        .unwrap_or_else(|| panic!("no resource `{name}` in the table"))
}

/// The WGSL declarations of every binding.
pub fn wgsl_bindings() -> String {
    RESOURCES
        .iter()
        .map(Resource::wgsl)
        .chain([FRAME_COPY.into()])
        .collect()
}

/// The frame's uniforms as the passes read them: a private copy that each pass's `main`
/// loads first, from `frame_block[pass_params.frame_slot & 1u]` (always the first).
/// Lavapipe (Mesa 22.3) specialises a pipeline on the uniform-buffer words that its
/// branches test, reading them at each bind and rebuilding the pipeline's code from
/// them: with `frame` itself the uniform buffer, `gbuffer` was rebuilt at every frame of
/// the Cornell box and the many-lights scenes, 3-5 ms a frame from Mesa's shader cache and
/// 250-430 ms without it (every frame of a moving camera, whose words are new each time).
/// A word read at an offset the compiler cannot know is not one it specialises on: a
/// two-element array (a one-element one's index is clamped to the constant 0) indexed by
/// a uniform the host keeps at 0.
const FRAME_COPY: &str = "var<private> frame: FrameUniforms;

fn load_frame() {
    frame = frame_block[pass_params.frame_slot & 1u];
}
";

/// Storage buffers one compute stage binds (the adapter must offer as many).
pub fn storage_buffers_per_stage() -> u32 {
    RESOURCES
        .iter()
        .filter(|r| matches!(r.access, Access::Read | Access::ReadWrite))
        .count() as u32
}

/// Textures (the texel tables) one compute stage binds (the adapter must offer as many;
/// WebGPU's default is 16).
pub fn sampled_textures_per_stage() -> u32 {
    RESOURCES
        .iter()
        .filter(|r| r.access == Access::Texels)
        .count() as u32
}

/// Every buffer and texture of the frame (groups 1 and 2, one per binding, the G-buffer
/// pair twice; per-iteration uniforms counted once) with its size in bytes: what
/// `report.json` lists as memory.
pub fn frame_memory(s: &Sizes) -> Vec<(&'static str, u64)> {
    RESOURCES
        .iter()
        .filter(|r| !r.is_scene())
        .map(|r| match (r.backing, r.access) {
            // The two G-buffers; the texel rows are their texture copies.
            (Backing::GbufferCurrent, Access::ReadWrite) => (r.name, 2 * r.bytes(s)),
            _ => (r.name, r.bytes(s)),
        })
        .collect()
}

/// The pass graph of docs/design.md section 2: what each pass reads and writes.
pub fn pass_graph() -> String {
    let mut s = String::from("| pass | reads | writes |\n|---|---|---|\n");
    for p in Pass::ALL {
        let i = p.info();
        let list = |v: &[&str]| {
            v.iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        s.push_str(&format!(
            "| `{}` | {} | {} |\n",
            i.name,
            list(i.reads),
            list(i.writes)
        ));
    }
    s
}

#[cfg(test)]
mod tests;
mod texel_reader;
