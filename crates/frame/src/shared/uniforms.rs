//! The uniforms: a frame's (camera, mode, sizes) and a dispatch's.

use super::{Camera, GpuShared};

gpu_struct! {
    /// Everything that is constant for one frame (the resource table's `frame`).
    pub struct FrameUniforms {
        pub camera: Camera => "Camera",
        pub prev_camera: Camera => "Camera",
        pub width: u32 => "u32",
        pub height: u32 => "u32",
        pub frame: u32 => "u32",
        pub seed: u32 => "u32",
        pub candidates: u32 => "u32",
        pub light_count: u32 => "u32",
        pub node_count: u32 => "u32",
        /// 1 for the visibility-aware unbiased combination, 0 for the biased 1/M one.
        pub unbiased: u32 => "u32",
        pub mis: u32 => "u32",
        pub spatial_neighbors: u32 => "u32",
        /// Neighbours of a pixel without temporal history (its reservoir's M at most the
        /// candidate count): RTXDI's disocclusion boost; 0 or at most `spatial_neighbors`: off.
        pub disocclusion_neighbors: u32 => "u32",
        pub spatial_radius: f32 => "f32",
        pub temporal_cap: f32 => "f32",
        /// 1: reuse selects with the shadowed target p_hat_q * V_q (see `Settings`).
        pub reuse_visibility: u32 => "u32",
        /// 1 when shading must trace its shadow ray: only biased reuse with the
        /// unshadowed target can hand it a sample its pixel does not see.
        pub shade_ray: u32 => "u32",
        /// A deliberately broken estimator ([`crate::Defect`]); the CPU twin only, to show
        /// that the statistical checks can fail. The GPU refuses anything but 0.
        pub defect: u32 => "u32",
        /// `LIGHT_SAMPLER_UNIFORM`, `LIGHT_SAMPLER_POWER`, `LIGHT_SAMPLER_PRESAMPLED` or
        /// `LIGHT_SAMPLER_TREE`.
        pub light_sampler: u32 => "u32",
        /// `rng::bucket_counts(light_count)`: floor(2^32 / N) and 2^32 mod N, so that the
        /// uniform pmf of a light costs no integer division per candidate.
        pub bucket_floor: f32 => "f32",
        pub bucket_extra: u32 => "u32",
        /// `rng::divisor_magic(light_count)`: a light is drawn as r mod N without an
        /// integer division (`rng::remainder_by`).
        pub light_magic: u32 => "u32",
        pub light_shift: u32 => "u32",
        /// How many entries of `moved` (the bounds of the objects that moved since the
        /// previous frame) hold: a shadow ray that meets none of them, to a light that
        /// stayed, sees in this frame what it saw in the previous one (the unchanged-surface shortcut).
        pub moved_count: u32 => "u32",
        /// Where the previous frame's BVH and primitives start in `nodes` and `primitives`
        /// (0 for still geometry: they are the current ones), and its node count.
        pub prev_node_offset: u32 => "u32",
        pub prev_prim_offset: u32 => "u32",
        pub prev_node_count: u32 => "u32",
        /// 1: the temporal neighbour moves by a random -1..1 pixel in x and y (RTXDI's
        /// permutation sampling), to decorrelate neighbouring pixels' histories.
        pub temporal_permutation: u32 => "u32",
        /// 1 when this frame's or the previous frame's light list holds an emissive
        /// triangle, a spot or a directional light; 0: every light is a plain point light, whole in its
        /// first [`Light::POINT_TEXELS`] texels (pipelines specialise on it).
        pub triangle_lights: u32 => "u32",
        /// Not 0: `initial_ris` computes every light's target at the pixel once (no
        /// triangle, at most `POINT_TARGET_TABLE` lights and no more than the candidates,
        /// lights not presampled or in a tree; pipelines specialise on it), and weighs each
        /// light by its drawn candidates (`POINT_TARGETS_COUNTED`) or by its target alone
        /// (`POINT_TARGETS_EXACT`, `PointRis::Exact`).
        pub point_targets: u32 => "u32",
        /// 1: nothing moved since the previous frame (camera, lights, objects) and the
        /// temporal neighbour is the reprojected pixel itself (no permutation): temporal
        /// reuse then takes the previous reservoir only from an unchanged surface, which needs
        /// no shadow ray (`Scene::frame_uniforms`; pipelines specialise on it).
        pub still: u32 => "u32",
        /// The light tree's tiles (`LIGHT_SAMPLER_TREE`, `tree_tiles`): one per square
        /// block of `tile_block` pixels, `tile_blocks_x` blocks a row, `tile_entries`
        /// entries each; 0 under the other samplers.
        pub tile_block: u32 => "u32",
        pub tile_blocks_x: u32 => "u32",
        pub tile_entries: u32 => "u32",
        /// The light count where it is at most [`FEW_LIGHTS_MAX`], else 0: `initial_ris`
        /// then reads every light once a pixel, before its candidates (pipelines
        /// specialise on it).
        pub few_lights: u32 => "u32",
        /// 1 where the scene's meshes bring vertex normals (`prim_normals`): `gbuffer`
        /// then shades with them.
        pub vertex_normals: u32 => "u32",
        /// 1 where the scene's meshes bring vertex colours (`prim_colors`).
        pub vertex_colors: u32 => "u32",
        /// 1 where a material is alpha-masked (`Material::alpha_cutoff`): every ray's
        /// traversal tests its hits' alpha (pipelines specialise on it).
        pub alpha_mask: u32 => "u32",
        /// 1 where a material is glossy (`Material::roughness`): targets and shading
        /// evaluate `brdf` (pipelines specialise on it).
        pub glossy: u32 => "u32",
        /// 1 where an emitter is textured (`emitter_textures`): targets look its emission
        /// up per point (pipelines specialise on it).
        pub emissive_textures: u32 => "u32",
        /// 1: the frame is `still` and every light is bitwise the previous frame's in all
        /// but the power sampler's pmf (its power and colour too), so that a source at a
        /// G-buffer entry bitwise the receiver's has the receiver's targets
        /// (`mirrors_receiver`: not computed again).
        pub same_lights: u32 => "u32",
        /// 1: every object's motion (`objects`) is exactly the identity, so that temporal
        /// reuse reprojects a point without reading it.
        pub objects_still: u32 => "u32",
        /// `rng::divisor_magic(tile_entries)`: a tree candidate's entry is r mod
        /// `tile_entries` without an integer division (`rng::remainder_by`).
        pub tile_magic: u32 => "u32",
        pub tile_shift: u32 => "u32",
        /// 1: each pixel's `point_visibility` word holds answers for its surface in this
        /// frame, so that pass `visibility` adds to it (the renderer's `words_kept`).
        pub keep_words: u32 => "u32",
        /// 1: each pixel's `point_visibility` word holds answers for its surface in the
        /// previous frame (`words_previous`): the renderer copies them into
        /// `point_visibility_previous` before the frame, for temporal reuse.
        pub previous_words: u32 => "u32",
        /// 1 where a material has a base-colour texture (`Material::texture`): `gbuffer`
        /// samples it (pipelines specialise on it).
        pub base_textures: u32 => "u32",
        /// Pads 1-3: to the struct's WGSL alignment (16 bytes), which the two-copy uniform
        /// block's array stride needs.
        pub pad1: u32 => "u32",
        pub pad2: u32 => "u32",
        pub pad3: u32 => "u32",
    }
}

gpu_struct! {
    /// Per-dispatch parameters (the resource table's `pass_params`).
    pub struct PassUniforms {
        pub iteration: u32 => "u32",
        /// Always 0: which of `frame_block`'s two copies the passes read (`load_frame`), a
        /// value the shader compiler cannot see, so that lavapipe does not specialise a
        /// pipeline on the frame's uniforms and rebuild it every frame.
        pub frame_slot: u32 => "u32",
        pub pad1: u32 => "u32",
        pub pad2: u32 => "u32",
    }
}
