//! The texture tables: base-colour and emission textures, the triangles' vertex
//! attributes (texture coordinates, normals, colours; `gbuffer` alone reads these) and
//! textured emitters' corners.

use super::GpuShared;

gpu_struct! {
    /// A texture: `width` x `height` texels, row 0 at the top (glTF's and
    /// the image file's order), from texel `offset` of the scene's texel list; `wrap`:
    /// how each axis repeats past [0, 1] (`WRAP_*`, s in bits 0-1, t in bits 2-3), and
    /// `TEXTURE_LINEAR` for linear texels.
    pub struct TextureInfo {
        pub offset: u32 => "u32",
        pub width: u32 => "u32",
        pub height: u32 => "u32",
        pub wrap: u32 => "u32",
    }
}

gpu_struct! {
    /// Four texels of the scene's texel list, each 8-bit RGBA (R in the low byte), as the
    /// image file holds them: decoded from sRGB to linear where sampled, unless their
    /// texture is `TEXTURE_LINEAR`.
    pub struct TexelQuad {
        pub texels: [u32; 4] => "vec4<u32>",
    }
}

gpu_struct! {
    /// A triangle's texture coordinates at its corners p, p + u, p + v (glTF's and OBJ's
    /// vertex order; a parallelogram's are its own parameters). Only scenes with a
    /// texture hold them.
    pub struct PrimUv {
        pub uv0: [f32; 2] => "vec2<f32>",
        pub uv1: [f32; 2] => "vec2<f32>",
        pub uv2: [f32; 2] => "vec2<f32>",
        pub pad: [f32; 2] => "vec2<f32>",
    }
}

gpu_struct! {
    /// A triangle's vertex normals at its corners p, p + u, p + v (unit length, in world
    /// space; all zero: the triangle has none and is shaded flat). Only scenes whose
    /// meshes bring normals hold them (`FrameUniforms::vertex_normals`).
    pub struct PrimNormals {
        pub n0: [f32; 3] => "vec3<f32>",
        pub pad0: u32 => "u32",
        pub n1: [f32; 3] => "vec3<f32>",
        pub pad1: u32 => "u32",
        pub n2: [f32; 3] => "vec3<f32>",
        pub pad2: u32 => "u32",
    }
}

gpu_struct! {
    /// A triangle's vertex colours at its corners p, p + u, p + v (linear RGB in [0, 1]),
    /// which multiply its albedo; white for a primitive without them. Only scenes whose
    /// meshes bring colours hold them (`FrameUniforms::vertex_colors`).
    pub struct PrimColors {
        pub c0: [f32; 3] => "vec3<f32>",
        pub pad0: u32 => "u32",
        pub c1: [f32; 3] => "vec3<f32>",
        pub pad1: u32 => "u32",
        pub c2: [f32; 3] => "vec3<f32>",
        pub pad2: u32 => "u32",
    }
}

impl PrimColors {
    pub const WHITE: PrimColors = PrimColors {
        c0: [1.0; 3],
        pad0: 0,
        c1: [1.0; 3],
        pad1: 0,
        c2: [1.0; 3],
        pad2: 0,
    };
}

gpu_struct! {
    /// A textured emitter (a light of the list whose `uv` is 1 + its index here): its
    /// emission texture (`TextureInfo` index) and its texture coordinates at the corners
    /// `position`, `position + edge1`, `position + edge2`; the radiance at a point is
    /// the light's `emission` times the texture's colour there. `mean`: the texture's mean
    /// luminance over the triangle (host only: the light's power for sampling).
    pub struct EmitterTexture {
        pub uv0: [f32; 2] => "vec2<f32>",
        pub uv1: [f32; 2] => "vec2<f32>",
        pub uv2: [f32; 2] => "vec2<f32>",
        pub texture: u32 => "u32",
        pub mean: f32 => "f32",
    }
}
