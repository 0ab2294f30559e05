//! Constants that WGSL and Rust share. Each is defined once, here; [`wgsl_consts`] emits
//! the WGSL declarations the shaders are assembled with, so nothing is kept in sync by hand.

/// A value written as a WGSL literal of its own type.
pub trait WgslLiteral {
    fn wgsl(&self) -> String;
}
impl WgslLiteral for u32 {
    fn wgsl(&self) -> String {
        format!("{self}u")
    }
}
impl WgslLiteral for f32 {
    /// Rust's shortest round-trip form with the `f` suffix: WGSL parses it as this very f32.
    fn wgsl(&self) -> String {
        format!("{self:?}f")
    }
}
impl WgslLiteral for [f32; 3] {
    fn wgsl(&self) -> String {
        format!(
            "vec3<f32>({}, {}, {})",
            self[0].wgsl(),
            self[1].wgsl(),
            self[2].wgsl()
        )
    }
}

/// Defines `pub const`s and a function that writes them as WGSL `const`s.
macro_rules! shared_consts {
    (fn $emit:ident; $( $(#[$m:meta])* $name:ident : $ty:ty => $wgsl:literal = $val:expr; )*) => {
        $( $(#[$m])* pub const $name: $ty = $val; )*
        /// The WGSL declarations of the constants above, with the same values.
        pub fn $emit() -> String {
            use $crate::consts::WgslLiteral;
            let mut s = String::new();
            $( s.push_str(&format!("const {}: {} = {};\n", stringify!($name), $wgsl, $name.wgsl())); )*
            s
        }
    };
}
pub(crate) use shared_consts;

shared_consts! {
    fn wgsl_consts;
    /// `kind` of a [`crate::Primitive`].
    PRIM_SPHERE: u32 => "u32" = 0;
    PRIM_QUAD: u32 => "u32" = 1;
    /// A triangle (`p` = first vertex, `u`, `v` = edges to the other two).
    PRIM_TRIANGLE: u32 => "u32" = 2;
    /// How a [`crate::TextureInfo`] axis continues past [0, 1] (glTF's sampler wrap modes).
    WRAP_REPEAT: u32 => "u32" = 0;
    WRAP_CLAMP: u32 => "u32" = 1;
    WRAP_MIRROR: u32 => "u32" = 2;
    /// The bit of a [`crate::TextureInfo`]'s `wrap` set for a texture of linear values
    /// (glTF's metallicRoughnessTexture), which sampling does not decode from sRGB.
    TEXTURE_LINEAR: u32 => "u32" = 16;
    /// `light` of an empty reservoir.
    NO_LIGHT: u32 => "u32" = u32::MAX;
    /// `pixel` of a reuse source on the previous frame's surface (no current pixel's).
    NO_PIXEL: u32 => "u32" = u32::MAX;
    CAMERA_ORTHOGRAPHIC: u32 => "u32" = 0;
    CAMERA_PERSPECTIVE: u32 => "u32" = 1;
    /// `mis` in [`crate::FrameUniforms`]: the unbiased combinations (docs/design.md section 3).
    MIS_ONE_OVER_Z: u32 => "u32" = 0;
    MIS_BALANCE: u32 => "u32" = 1;
    MIS_PAIRWISE: u32 => "u32" = 2;
    LIGHT_SAMPLER_UNIFORM: u32 => "u32" = 0;
    LIGHT_SAMPLER_POWER: u32 => "u32" = 1;
    /// By power, presampled each frame into light tiles (pass `presample_lights`).
    LIGHT_SAMPLER_PRESAMPLED: u32 => "u32" = 2;
    /// Down a tree of the lights by each node's power over its squared distance
    /// (`light_tree`; Conty Estevez and Kulla 2018, without orientation cones).
    LIGHT_SAMPLER_TREE: u32 => "u32" = 3;
    /// `point_targets` in [`crate::FrameUniforms`] (0: off): RIS over the M drawn
    /// candidates, grouped by light; or each light selected in proportion to its target
    /// (`PointRis`).
    POINT_TARGETS_COUNTED: u32 => "u32" = 1;
    POINT_TARGETS_EXACT: u32 => "u32" = 2;
    /// `LightNode::child` of a leaf: this bit, and the light's index below it.
    LIGHT_TREE_LEAF: u32 => "u32" = 0x8000_0000;
    /// Light tiles (Wyman and Panteleev 2021, sec. 4.1; RTXDI's defaults): each frame,
    /// `LIGHT_TILE_COUNT` tiles of `LIGHT_TILE_SIZE` lights drawn by power, copied whole so
    /// that RIS reads a 64 KiB tile instead of the scene's light list at random.
    LIGHT_TILE_COUNT: u32 => "u32" = 128;
    LIGHT_TILE_SIZE: u32 => "u32" = 1024;
    /// Pixels in 8 x 8 blocks share a light tile.
    LIGHT_TILE_BLOCK: u32 => "u32" = 8;
    /// RIS sums candidate weights in blocks of this many (a power of two), and the block
    /// sums into a total, so that at 2^24 candidates no weight falls below half an ulp
    /// of the sum it joins.
    RIS_BLOCK: u32 => "u32" = 4096;
    /// Most lights for which `initial_ris` computes every light's RIS weight at a pixel
    /// once and looks candidates up (point lights only; the `POINT_TARGETS` override);
    /// also the size of the CPU twin's direct-mapped cache of point-light targets.
    POINT_TARGET_TABLE: u32 => "u32" = 16;
    /// Most lights that `initial_ris` reads once a pixel, before its candidates, each
    /// candidate then taking its light by selection (the `FEW_LIGHTS` override: the light
    /// count, 0 past this): lavapipe reads a texel a lane at a time, and a triangle light
    /// is four.
    FEW_LIGHTS_MAX: u32 => "u32" = 3;
    /// Depth of the BVH traversal stack (node groups of the wide BVH, one per level at
    /// most); deeper trees are refused when the scene is loaded.
    BVH_STACK: u32 => "u32" = 32;
    /// Counters a pass's rays are spread over (`ray_counts`: each the first word of a
    /// 64-byte line, chosen by the workgroup), so that threads do not wait on one address.
    RAY_COUNT_SPREAD: u32 => "u32" = 64;
    /// The list of pixels that see geometry (`active_pixels`): its first words, the indirect
    /// dispatch of the passes that run over it (workgroups x, y, z) and its length...
    ACTIVE_HEADER: u32 => "u32" = 4;
    /// ... the workgroup size of those passes ...
    ACTIVE_WORKGROUP: u32 => "u32" = 64;
    /// ... and the most workgroups a row of their dispatch holds (every adapter allows
    /// 65,535 in x; a longer list takes more rows, y: 4K is 130,000 workgroups).
    ACTIVE_ROW: u32 => "u32" = 65535;
    /// Reuse is rejected when normals are more than 25 degrees apart (docs/design.md section 3)...
    COS_NORMAL_THRESHOLD: f32 => "f32" = 0.906_307_8;
    /// ... or view depths more than 10% apart.
    DEPTH_THRESHOLD: f32 => "f32" = 0.1;
    /// How far parallelogram and triangle edges are widened, in units of the edge: shapes
    /// that share an edge then overlap instead of letting a ray through the rounding gap
    /// (docs/numerics.md).
    EDGE_EPS: f32 => "f32" = 1e-5;
    /// Shadow rays leave a surface, and stop short of a light, by this much of the
    /// largest coordinate magnitude of the points involved and of the hit's view depth:
    /// the scale of their rounding error, local to each ray (docs/numerics.md).
    RAY_EPS: f32 => "f32" = 1e-4;
    /// The least cosine between a shading normal (interpolated from vertex normals) and
    /// its triangle's own: one bent further is brought back to it, so that a shadow ray's
    /// offset along it still leaves the surface by at least this share (docs/numerics.md).
    MIN_SHADING_COS: f32 => "f32" = 0.1;
    /// The least roughness of a glossy material: GGX's distribution at roughness r peaks
    /// at 1 / (pi r^4), a delta at 0; clamped here it stays finite (at most 5.1e4) and
    /// a highlight spans pixels (docs/numerics.md).
    MIN_ROUGHNESS: f32 => "f32" = 0.05;
    /// glTF's Fresnel reflectance at normal incidence of a dielectric (IOR 1.5).
    DIELECTRIC_F0: f32 => "f32" = 0.04;
    /// Rec. 709 luminance: the target function's scalar.
    LUMINANCE: [f32; 3] => "vec3<f32>" = [0.2126, 0.7152, 0.0722];
}

/// Most RIS candidates a pixel and frame (`--candidates`): the confidence M is an f32,
/// exact for integers up to 2^24 (lavapipe allows fewer: `restir_gpu::LAVAPIPE_MAX_CANDIDATES`).
pub const MAX_CANDIDATES: u32 = 1 << 24;
/// Most spatial neighbours per pixel and iteration (`--spatial-neighbors`): each costs a
/// shadow ray in unbiased mode, so more than this is refused rather than run.
pub const MAX_NEIGHBORS: u32 = 32;
/// Most spatial iterations a frame (`--spatial-iterations`; one small uniform buffer each).
pub const MAX_SPATIAL_ITERATIONS: u32 = 16;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wgsl_literals_read_back_as_the_same_floats() {
        for v in [
            COS_NORMAL_THRESHOLD,
            DEPTH_THRESHOLD,
            EDGE_EPS,
            RAY_EPS,
            3e38,
            1.0,
            LUMINANCE[1],
        ] {
            let s = v.wgsl();
            let back: f32 = s.trim_end_matches('f').parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{s}");
        }
        let decls = wgsl_consts();
        assert!(
            decls.contains("const NO_LIGHT: u32 = 4294967295u;\n"),
            "{decls}"
        );
        assert!(
            decls.contains("const COS_NORMAL_THRESHOLD: f32 = 0.9063078f;\n"),
            "{decls}"
        );
        assert!(
            decls.contains("const LUMINANCE: vec3<f32> = vec3<f32>(0.2126f, 0.7152f, 0.0722f);\n"),
            "{decls}"
        );
    }
}
