//! Plain-data types shared with WGSL. Each is defined once, here: the macro emits the
//! Rust struct and the WGSL declaration that the shaders are assembled with, and a naga
//! test (`restir-gpu`, `pipelines`) checks through naga's layouter that every field sits
//! at the same offset on both sides.

/// A struct mirrored in WGSL.
pub trait GpuShared: bytemuck::Pod {
    const WGSL_NAME: &'static str;
    /// The WGSL `struct` declaration.
    fn wgsl_decl() -> String;
    /// (field name, byte offset) in declaration order.
    fn rust_fields() -> Vec<(&'static str, usize)>;
    /// The fields' WGSL types, in declaration order.
    fn wgsl_types() -> Vec<&'static str>;
}

macro_rules! gpu_struct {
    ($(#[$m:meta])* pub struct $name:ident { $( $(#[$fm:meta])* pub $field:ident : $ty:ty => $wgsl:literal ),* $(,)? }) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name { $( $(#[$fm])* pub $field: $ty ),* }
        impl GpuShared for $name {
            const WGSL_NAME: &'static str = stringify!($name);
            fn wgsl_decl() -> String {
                let mut s = format!("struct {} {{\n", stringify!($name));
                $( s.push_str(&format!("    {}: {},\n", stringify!($field), $wgsl)); )*
                s.push_str("}\n");
                s
            }
            fn rust_fields() -> Vec<(&'static str, usize)> {
                vec![$((stringify!($field), std::mem::offset_of!($name, $field))),*]
            }
            fn wgsl_types() -> Vec<&'static str> {
                vec![$($wgsl),*]
            }
        }
    };
}

use crate::consts::NO_LIGHT;

mod textures;
mod uniforms;
pub use textures::*;
pub use uniforms::*;

gpu_struct! {
    /// A sphere (`p` = centre, `radius`), a parallelogram or a triangle (`p` = corner,
    /// `u`, `v` = edges),
    /// stored in BVH leaf order so that a leaf's primitive index addresses this array directly.
    pub struct Primitive {
        pub p: [f32; 3] => "vec3<f32>",
        pub kind: u32 => "u32",
        pub u: [f32; 3] => "vec3<f32>",
        pub material: u32 => "u32",
        pub v: [f32; 3] => "vec3<f32>",
        pub radius: f32 => "f32",
    }
}

gpu_struct! {
    /// Albedo (a glossy material's base colour); with `checker_size > 0` a checkerboard
    /// of `albedo` and `albedo2`.
    /// `emission`: RGB radiance (W / (m^2 sr)) leaving the front of an emissive triangle
    /// or parallelogram (the side its `u x v` faces), colour * strength; zero elsewhere.
    pub struct Material {
        pub albedo: [f32; 3] => "vec3<f32>",
        pub checker_size: f32 => "f32",
        pub albedo2: [f32; 3] => "vec3<f32>",
        /// 0: none; else 1 + the index in the scene's `textures` of a base-colour texture
        /// whose colour, at a triangle's or parallelogram's texture coordinates
        /// (`PrimUv`), multiplies `albedo` (`gbuffer`).
        pub texture: u32 => "u32",
        pub emission: [f32; 3] => "vec3<f32>",
        /// 0: opaque; else alpha-masked (glTF's alphaMode MASK): a hit is a surface where
        /// the texture's alpha reaches this (the file's cutoff over the material's own
        /// alpha; above 1 without a texture: never), a hole elsewhere, for every ray.
        pub alpha_cutoff: f32 => "f32",
        /// 0: Lambertian (`albedo / pi`); else glTF's metallic-roughness BRDF (`brdf`),
        /// its roughness, clamped at load to at least `MIN_ROUGHNESS`, with `albedo` as
        /// base colour.
        pub roughness: f32 => "f32",
        pub metallic: f32 => "f32",
        /// 0: none; else 1 + the index in `textures` of an emission texture whose colour
        /// multiplies `emission` (its emitters' entries in `emitter_textures`, and
        /// shade's `emitted`).
        pub emission_texture: u32 => "u32",
        /// 0: none; else 1 + the index in `textures` of a glossy material's glTF
        /// metallicRoughnessTexture (linear): its green channel multiplies `roughness`,
        /// its blue `metallic`, at the base colour's texture coordinates (`gbuffer`).
        pub gloss_texture: u32 => "u32",
    }
}

gpu_struct! {
    /// A light of the scene's one list: a point light (`area` 0; `emission` is RGB
    /// radiant intensity in W/sr, colour * intensity * scale; a spot light's axis in
    /// `edge1` and its falloff's scale and offset in `edge2`, zeros otherwise), a
    /// directional light (`area` < 0, -area its cross-section over the scene's bounding
    /// sphere and `edge1` that sphere's centre; `position` the point 1e18 away toward the
    /// light; `emission` RGB irradiance; restir_scene's directional.rs) or an emissive
    /// triangle (corner `position`, edges `edge1`, `edge2`, `area`; `emission` is RGB
    /// radiance in W / (m^2 sr), emitted on the side `edge1 x edge2` faces only).
    pub struct Light {
        pub position: [f32; 3] => "vec3<f32>",
        pub area: f32 => "f32",
        pub emission: [f32; 3] => "vec3<f32>",
        /// Its probability under the power sampler: kept here, in the texels that RIS
        /// reads for the target anyway, rather than in a second random read.
        pub pmf: f32 => "f32",
        pub edge1: [f32; 3] => "vec3<f32>",
        /// In a light tile: its index in the scene's list, so that the copy names its
        /// light; 0 in the list.
        pub index: u32 => "u32",
        pub edge2: [f32; 3] => "vec3<f32>",
        /// In a light tile: the point drawn on the triangle (`Sample::uv`); in the list: 0,
        /// or for a textured emitter 1 + its entry in `emitter_textures` (the tiles' copies
        /// are never evaluated: RIS reads the light from the list by `index`).
        pub uv: u32 => "u32",
    }
}

impl Light {
    /// A light of the list with `area` 0 (a point light) is whole in its first this many
    /// texels (16 bytes each) of the `lights` textures: its edges, index and uv are zero.
    /// A pipeline for a frame without triangles (`FrameUniforms::triangle_lights` = 0)
    /// fetches only those: a specialisation, not a branch per light, since lavapipe runs
    /// the body of every branch, masked (docs/design.md section 2).
    pub const POINT_TEXELS: usize = 2;
}

gpu_struct! {
    /// A light sample y: the light and, on an emissive triangle, the point `uv` (two
    /// 16-bit lattice coordinates along its edges, `restir_cpu::lights::triangle_uv`); 0 for a
    /// point light. Two samples are the same sample when both words are equal.
    pub struct Sample {
        pub light: u32 => "u32",
        pub uv: u32 => "u32",
    }
}

impl Sample {
    pub const NONE: Sample = Sample {
        light: NO_LIGHT,
        uv: 0,
    };
}

gpu_struct! {
    /// The file object a primitive belongs to (`primitives` order).
    pub struct PrimObject {
        pub object: u32 => "u32",
    }
}

gpu_struct! {
    /// Where a point of an object was in the previous frame: the affine map
    /// previous pose * current pose^-1, as three rows (x' = row . (x, 1)).
    pub struct ObjectMotion {
        pub row0: [f32; 4] => "vec4<f32>",
        pub row1: [f32; 4] => "vec4<f32>",
        pub row2: [f32; 4] => "vec4<f32>",
    }
}

gpu_struct! {
    /// The bounds of an object that moved since the previous frame, around both of its
    /// poses and widened by twice the shadow-ray offset (`motion::moved_bounds`).
    pub struct MovedBox {
        pub min: [f32; 3] => "vec3<f32>",
        pub pad0: u32 => "u32",
        pub max: [f32; 3] => "vec3<f32>",
        pub pad1: u32 => "u32",
    }
}

gpu_struct! {
    /// Light-id translation between the previous frame's light list and this one's (lists
    /// change length and order when lights appear, vanish or are reordered). Entry i
    /// holds where the previous list's light i is now, and where this list's light i was;
    /// `NO_LIGHT` for a light that is gone, or new.
    pub struct LightLink {
        pub to_current: u32 => "u32",
        pub to_previous: u32 => "u32",
    }
}

gpu_struct! {
    /// One bucket of the power sampler's alias table (`lights::alias_table`): keep the
    /// bucket's light when a uniform 32-bit coin is below `threshold`, else take `other`,
    /// so that the bucket keeps it with probability exactly threshold / 2^32. 8 bytes: at
    /// a million lights the table is read at random, once per candidate.
    pub struct AliasEntry {
        pub threshold: u32 => "u32",
        pub other: u32 => "u32",
    }
}

gpu_struct! {
    /// A node of the light tree (`restir_scene::light_tree`): the box of its lights'
    /// points and their total power (the power sampler's weight); an inner node's
    /// children are `child` and `child + 1`, a leaf is `LIGHT_TREE_LEAF | light`.
    pub struct LightNode {
        pub lo: [f32; 3] => "vec3<f32>",
        pub power: f32 => "f32",
        pub hi: [f32; 3] => "vec3<f32>",
        pub child: u32 => "u32",
    }
}

gpu_struct! {
    /// obvhs's `CwBvhNode` (a compressed wide node: 8 children, boxes quantised to a byte
    /// per plane in the node's grid), 80 bytes, the same bytes with the byte arrays read as
    /// words: child c's byte is byte c % 4 of word c / 4.
    pub struct BvhNode {
        /// The grid's origin (the node's box minimum).
        pub p: [f32; 3] => "vec3<f32>",
        /// Bytes 0-2: the grid's scale exponents on x, y, z; byte 3: which children are
        /// inner nodes.
        pub e_imask: u32 => "u32",
        pub child_base: u32 => "u32",
        pub prim_base: u32 => "u32",
        /// Per child: inner (001 and 24 + slot) or leaf (unary count and offset).
        pub child_meta: [u32; 2] => "vec2<u32>",
        pub min_x: [u32; 2] => "vec2<u32>",
        pub max_x: [u32; 2] => "vec2<u32>",
        pub min_y: [u32; 2] => "vec2<u32>",
        pub max_y: [u32; 2] => "vec2<u32>",
        pub min_z: [u32; 2] => "vec2<u32>",
        pub max_z: [u32; 2] => "vec2<u32>",
    }
}

gpu_struct! {
    /// A camera reduced to what ray generation and reprojection need.
    pub struct Camera {
        pub position: [f32; 3] => "vec3<f32>",
        pub kind: u32 => "u32",
        pub right: [f32; 3] => "vec3<f32>",
        /// Orthographic: half the view width in world units; perspective: tan(fov_x / 2).
        pub half_w: f32 => "f32",
        pub up: [f32; 3] => "vec3<f32>",
        pub half_h: f32 => "f32",
        pub forward: [f32; 3] => "vec3<f32>",
        pub pad0: u32 => "u32",
    }
}

gpu_struct! {
    /// One pixel's primary hit. 64 bytes.
    pub struct GBufferEntry {
        pub position: [f32; 3] => "vec3<f32>",
        /// View depth along the camera's forward axis.
        pub depth: f32 => "f32",
        /// Faces the camera.
        pub normal: [f32; 3] => "vec3<f32>",
        /// 0: nothing (sky); else 1 + the index of the primitive hit in this frame's
        /// list (shading adds an emitter's own radiance from it).
        pub hit: u32 => "u32",
        pub albedo: [f32; 3] => "vec3<f32>",
        /// The file object (sphere, quad or mesh) hit: temporal reuse rejects a
        /// previous pixel on another object.
        pub object: u32 => "u32",
        /// The unit direction back along the camera ray: the BRDF's outgoing direction,
        /// kept so that the previous frame's target sees the previous camera.
        pub view: [f32; 3] => "vec3<f32>",
        /// 0: Lambertian; else the material's roughness and metallic at the hit, each as
        /// 16 bits (`pack_gloss`), roughness low (never 0: `MIN_ROUGHNESS`).
        pub gloss: u32 => "u32",
    }
}

gpu_struct! {
    /// A reservoir as stored in buffers (20 bytes); the live one in a pass also keeps w_sum.
    pub struct Reservoir {
        /// The selected sample's light, or `NO_LIGHT`, and its point (`Sample`).
        pub light: u32 => "u32",
        pub uv: u32 => "u32",
        /// Unbiased contribution weight W.
        pub w: f32 => "f32",
        /// Confidence: the number of candidates this reservoir stands for.
        pub m: f32 => "f32",
        /// 1 when this reservoir's own surface is known to see its sample (if W > 0):
        /// traced, or carried over from a source that shares the surface or the sample.
        /// Biased shading traces its shadow ray only where it is 0.
        pub visible: u32 => "u32",
    }
}

impl GBufferEntry {
    /// A Lambertian hit's `view` and `gloss`, the last texel, are read by no pass: a
    /// pipeline for a frame without glossy materials (`FrameUniforms::glossy` = 0) fetches
    /// only the texels before them (the fourth cost its readers 6% of the seed scene's
    /// frame).
    pub const LAMBERTIAN_TEXELS: usize = 3;
}

impl Reservoir {
    pub const EMPTY: Reservoir = Reservoir {
        light: NO_LIGHT,
        uv: 0,
        w: 0.0,
        m: 0.0,
        visible: 0,
    };
    pub fn sample(&self) -> Sample {
        Sample {
            light: self.light,
            uv: self.uv,
        }
    }
}

/// The WGSL declarations of every shared struct, in dependency order.
pub fn wgsl_structs() -> String {
    [
        Primitive::wgsl_decl(),
        Material::wgsl_decl(),
        TextureInfo::wgsl_decl(),
        TexelQuad::wgsl_decl(),
        PrimUv::wgsl_decl(),
        PrimNormals::wgsl_decl(),
        PrimColors::wgsl_decl(),
        EmitterTexture::wgsl_decl(),
        Light::wgsl_decl(),
        Sample::wgsl_decl(),
        AliasEntry::wgsl_decl(),
        LightNode::wgsl_decl(),
        LightLink::wgsl_decl(),
        PrimObject::wgsl_decl(),
        ObjectMotion::wgsl_decl(),
        MovedBox::wgsl_decl(),
        BvhNode::wgsl_decl(),
        Camera::wgsl_decl(),
        FrameUniforms::wgsl_decl(),
        PassUniforms::wgsl_decl(),
        GBufferEntry::wgsl_decl(),
        Reservoir::wgsl_decl(),
    ]
    .join("\n")
}
