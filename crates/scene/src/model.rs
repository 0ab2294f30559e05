//! A validated scene, ready to render: the scene at each frame of its animation
//! (`Scene::at`) and the uniforms of a frame (`Scene::frame_uniforms`). Those are here,
//! at the top, because they read the animation, the camera and the light tables, which
//! must not reach back up to the scene.

use crate::camera::CameraSpec;
use restir_frame::{
    AliasEntry, FrameUniforms, Light, LightLink, LightNode, LightSamplerKind, Material, MovedBox,
    ObjectMotion, PrimColors, PrimNormals, PrimObject, PrimUv, Primitive, Settings, TexelQuad,
    TextureInfo, LIGHT_SAMPLER_PRESAMPLED, POINT_TARGET_TABLE,
};
use std::borrow::Cow;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Debug, Clone, Copy)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub exposure: f32,
}

/// A validated scene with its BVH built and primitives in BVH leaf order, at one frame
/// of its animation (`Scene::at`; frame 0 as loaded).
#[derive(Clone)]
pub struct Scene {
    pub path: PathBuf,
    pub film: Film,
    pub camera: CameraSpec,
    pub materials: Vec<Material>,
    /// The base-colour textures materials name (`Material::texture`), their texels four
    /// to a quad, and each primitive's texture coordinates in `primitives` order (with
    /// moving objects both trees', since rays test alpha in either; none in a scene
    /// without textures).
    pub textures: Vec<TextureInfo>,
    pub texel_quads: Vec<TexelQuad>,
    pub prim_uvs: Vec<PrimUv>,
    /// Each primitive's vertex normals, likewise but for the current tree only (the
    /// G-buffer's; none where no mesh brings them).
    pub prim_normals: Vec<PrimNormals>,
    /// Each primitive's vertex colours, as the normals are.
    pub prim_colors: Vec<PrimColors>,
    /// Whether a material is alpha-masked (`Material::alpha_cutoff`): rays test the holes.
    pub alpha_mask: bool,
    /// The textured emitters (`Light::uv` 1 + an index here), the same in every frame:
    /// emitters keep their order (none in a scene without emission textures).
    pub emitter_textures: Vec<restir_frame::EmitterTexture>,
    /// Whether a material is glossy (`Material::roughness`): targets evaluate `brdf`.
    pub glossy: bool,
    pub primitives: Vec<Primitive>,
    pub lights: Vec<Light>,
    /// The power sampler's alias table over `lights` (weights: luminance of intensity).
    pub light_table: Vec<AliasEntry>,
    /// The light tree over `lights` (`light_tree`), for `LightSamplerKind::Tree`.
    pub light_tree: Vec<LightNode>,
    pub bvh: crate::bvh::Bvh,
    /// The frame this is, and the previous frame's camera and lights (a still scene's
    /// are its own).
    pub frame: u32,
    pub prev_camera: CameraSpec,
    pub prev_lights: Vec<Light>,
    /// Light-id translation between `prev_lights` and `lights` (`max_lights` entries).
    pub light_links: Vec<LightLink>,
    /// The bounds of the objects that moved since the previous frame (none when still):
    /// where a shadow ray may see otherwise than it did (`motion::moved_bounds`).
    pub moved: Vec<MovedBox>,
    /// The longest light list of any frame: what buffers are sized for.
    pub max_lights: usize,
    /// The camera as the file gives it, before its keys.
    pub base_camera: CameraSpec,
    pub animation: Option<Arc<crate::animation::Animation>>,
    /// Each primitive's file object, in `primitives` order.
    pub prim_objects: Vec<PrimObject>,
    /// Each file object's motion since the previous frame (identity when still).
    pub objects: Vec<ObjectMotion>,
    /// With moving objects, the previous frame's BVH, whose nodes and primitives follow
    /// the current ones in `bvh.nodes` and `primitives`; None: the geometry is still.
    pub prev_tree: Option<PrevTree>,
    /// The most nodes and primitives any frame holds (both trees): what buffers hold.
    pub max_nodes: usize,
    pub max_prims: usize,
    /// What loading found to say, one line each, for standard error: a summary line per
    /// asset file, then its warnings (features read in part or not at all).
    pub notes: Vec<String>,
    /// The light sampler the scene asks for where `--light-sampler` is not given: power
    /// for a glTF file rendered by itself that has emissive triangles, whose thousands
    /// of small emitters a uniform choice would draw far more often than their light.
    pub light_sampler: Option<LightSamplerKind>,
}

/// The previous frame's BVH, stored after the current one.
#[derive(Clone)]
pub struct PrevTree {
    pub wide: Option<obvhs::cwbvh::CwBvh>,
    pub node_offset: u32,
    pub prim_offset: u32,
    pub node_count: u32,
}

impl Scene {
    /// The current BVH's node count (the previous tree's nodes follow it).
    pub fn node_count(&self) -> u32 {
        self.prev_tree
            .as_ref()
            .map_or(self.bvh.nodes.len() as u32, |t| t.node_offset)
    }

    /// The element counts of the resource table for this scene at an image size.
    pub fn sizes(&self, width: u32, height: u32) -> restir_frame::resources::Sizes {
        restir_frame::resources::Sizes {
            pixels: width as u64 * height as u64,
            nodes: self.max_nodes as u64,
            primitives: self.max_prims as u64,
            materials: self.materials.len() as u64,
            lights: self.max_lights as u64,
            light_table: self.max_lights as u64,
            light_tree: (2 * self.max_lights).saturating_sub(1) as u64,
            objects: self.objects.len() as u64,
            textures: self.textures.len() as u64,
            texel_quads: self.texel_quads.len() as u64,
            // With moving objects both trees' (`Scene::at`), as many as the primitives.
            prim_uvs: if self.prim_uvs.is_empty() {
                0
            } else {
                self.max_prims as u64
            },
            prim_normals: self.prim_normals.len() as u64,
            prim_colors: self.prim_colors.len() as u64,
            emitter_textures: self.emitter_textures.len() as u64,
        }
    }
}

impl Scene {
    /// The scene at frame f of its animation, with frame f - 1's camera and lights as
    /// the previous ones (frame 0 is its own previous frame); a still scene is itself.
    pub fn at(&self, f: u32) -> Cow<'_, Scene> {
        let Some(a) = &self.animation else {
            return Cow::Borrowed(self);
        };
        // Past the last frame the animation holds: its previous frame is the same frame.
        let p = f.saturating_sub(1).min(a.frames - 1);
        let f = f.min(a.frames - 1);
        let (mut lights, ids) = a.lights(f);
        let (prev_lights, prev_ids) = a.lights(p);
        let (light_table, pmf) = crate::lights::alias_table(&crate::emitters::light_power(
            &lights,
            &self.emitter_textures,
        ));
        for (l, p) in lights.iter_mut().zip(pmf) {
            l.pmf = p;
        }
        let mut s = self.clone();
        if a.moving_objects {
            let (cur, prev) = (&a.geometry[f as usize], &a.geometry[p as usize]);
            let node_offset = cur.bvh.nodes.len() as u32;
            s.bvh = crate::bvh::Bvh {
                wide: cur.bvh.wide.clone(),
                nodes: [&cur.bvh.nodes[..], &prev.bvh.nodes[..]].concat(),
                bounds: cur.bvh.bounds,
            };
            s.primitives = [&cur.primitives[..], &prev.primitives[..]].concat();
            s.prim_objects = [&cur.objects[..], &prev.objects[..]].concat();
            // Rays test alpha in either tree: both trees' coordinates, as `primitives`.
            s.prim_uvs = [&cur.uvs[..], &prev.uvs[..]].concat();
            s.prim_normals = cur.normals.clone();
            s.prim_colors = cur.colors.clone();
            s.prev_tree = Some(PrevTree {
                wide: prev.bvh.wide.clone(),
                node_offset,
                prim_offset: cur.primitives.len() as u32,
                node_count: prev.bvh.nodes.len() as u32,
            });
            s.objects = crate::motion::motions(&cur.poses, &prev.poses);
            s.moved = crate::motion::moved_bounds(cur, prev);
        }
        s.camera = a.camera_at(&self.base_camera, f);
        s.prev_camera = a.camera_at(&self.base_camera, p);
        s.light_links = crate::animation::light_links(&prev_ids, &ids, self.max_lights);
        s.lights = lights;
        s.prev_lights = prev_lights;
        s.light_table = light_table;
        s.light_tree = crate::light_tree::build(&s.lights, &s.emitter_textures);
        s.frame = f;
        Cow::Owned(s)
    }

    pub fn frames(&self) -> Option<u32> {
        self.animation.as_ref().map(|a| a.frames)
    }
}

impl Scene {
    /// The uniforms of frame `frame`: the settings' mode fields, this scene's camera, its
    /// previous camera and counts. `self` is the scene at that frame (`Scene::at`).
    pub fn frame_uniforms(
        &self,
        settings: &Settings,
        width: u32,
        height: u32,
        frame: u32,
    ) -> FrameUniforms {
        let camera = self.camera.build(width, height);
        let (bucket_floor, bucket_extra) =
            restir_frame::rng::bucket_counts(self.lights.len() as u32);
        let (light_magic, light_shift) = restir_frame::rng::divisor_magic(self.lights.len() as u32);
        let mut u = FrameUniforms {
            bucket_floor,
            bucket_extra,
            light_magic,
            light_shift,
            camera,
            prev_camera: self.prev_camera.build(width, height),
            moved_count: self.moved.len() as u32,
            width,
            height,
            frame,
            light_count: self.lights.len() as u32,
            triangle_lights: self
                .lights
                .iter()
                .chain(&self.prev_lights)
                .rev()
                .any(|l| l.area.to_bits() != 0 || l.edge1 != [0.0; 3])
                as u32,
            node_count: self.node_count(),
            prev_node_offset: self.prev_tree.as_ref().map_or(0, |t| t.node_offset),
            prev_prim_offset: self.prev_tree.as_ref().map_or(0, |t| t.prim_offset),
            prev_node_count: self
                .prev_tree
                .as_ref()
                .map_or(self.node_count(), |t| t.node_count),
            ..settings.mode_uniforms()
        };
        let moved = !self.nothing_moved(&u);
        // A light whose power or colour changed leaves what each surface sees as it was,
        // but the history's samples were drawn for the old light: shortened as under motion,
        // and the frame's own candidates count for more.
        if moved || !self.lights_kept_their_emission() {
            u.temporal_cap = settings.motion_temporal_cap;
            if settings.motion_candidates > 0 {
                u.candidates = settings.motion_candidates;
            }
        }
        // Presampled lights draw from tiles, whose entries are no list index to look up.
        let point_targets = u.triangle_lights == 0
            && u.light_sampler != LIGHT_SAMPLER_PRESAMPLED
            && u.light_sampler != restir_frame::LIGHT_SAMPLER_TREE
            && u.light_count <= POINT_TARGET_TABLE.min(u.candidates);
        u.point_targets = match (point_targets, settings.point_ris) {
            (false, _) => 0,
            (true, restir_frame::PointRis::Counted) => restir_frame::POINT_TARGETS_COUNTED,
            (true, restir_frame::PointRis::Exact) => restir_frame::POINT_TARGETS_EXACT,
        };
        u.still = (u.temporal_permutation == 0 && !moved) as u32;
        u.same_lights = (u.still == 1 && self.lights_kept_their_targets()) as u32;
        u.objects_still = self.objects_stand_still() as u32;
        u.temporal_cap = u.temporal_cap.min(restir_frame::history_cap(u.candidates));
        u.vertex_normals = !self.prim_normals.is_empty() as u32;
        u.vertex_colors = !self.prim_colors.is_empty() as u32;
        u.base_textures = self.materials.iter().any(|m| m.texture != 0) as u32;
        u.alpha_mask = self.alpha_mask as u32;
        u.glossy = self.glossy as u32;
        u.emissive_textures = !self.emitter_textures.is_empty() as u32;
        u.few_lights = match u.light_count <= restir_frame::FEW_LIGHTS_MAX {
            true => u.light_count,
            false => 0,
        };
        if u.light_sampler == restir_frame::LIGHT_SAMPLER_TREE {
            (u.tile_block, u.tile_blocks_x, u.tile_entries) =
                restir_frame::tree_tiles(width, height);
            (u.tile_magic, u.tile_shift) = restir_frame::rng::divisor_magic(u.tile_entries);
        }
        u
    }

    /// Whether this frame's camera, lights and geometry are bitwise the previous frame's
    /// (a still scene, frame 0, a pause in an animation). With the temporal neighbour the
    /// reprojected pixel itself (no permutation) the frame is still: each pixel's G-buffer
    /// entry is its previous one, a valid temporal source is an unchanged surface, and the
    /// unchanged-surface shortcut holds for every light (`FrameUniforms::still`). Otherwise
    /// temporal reuse caps the history at `Settings::motion_temporal_cap`.
    fn lights_kept_their_emission(&self) -> bool {
        let emission = |l: &Light| l.emission.map(f32::to_bits);
        self.lights.len() == self.prev_lights.len()
            && self
                .lights
                .iter()
                .zip(&self.prev_lights)
                .all(|(l, p)| emission(l) == emission(p))
    }

    /// Whether every light is bitwise the previous frame's in every field a target reads:
    /// all but the power sampler's pmf (an animated scene's previous lights carry none).
    fn lights_kept_their_targets(&self) -> bool {
        let seen = |l: &Light| bytemuck::bytes_of(&Light { pmf: 0.0, ..*l }).to_vec();
        self.lights
            .iter()
            .map(seen)
            .eq(self.prev_lights.iter().map(seen))
    }

    /// Whether every object's motion since the previous frame is exactly the identity.
    fn objects_stand_still(&self) -> bool {
        let bits = |rows: [[f32; 4]; 3]| rows.map(|r| r.map(f32::to_bits));
        let identity = bits([
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
        ]);
        self.objects
            .iter()
            .all(|m| bits([m.row0, m.row1, m.row2]) == identity)
    }

    fn nothing_moved(&self, u: &FrameUniforms) -> bool {
        // Where a light is (not its power or pmf, which shadow rays do not see).
        let shape = |l: &Light| [l.position, l.edge1, l.edge2].map(|v| v.map(f32::to_bits));
        let lights_stayed = self.lights.len() == self.prev_lights.len()
            && self.lights.iter().enumerate().all(|(k, l)| {
                let link = self.light_links[k];
                link.to_current == k as u32
                    && link.to_previous == k as u32
                    && shape(l) == shape(&self.prev_lights[k])
            });
        bytemuck::bytes_of(&u.camera) == bytemuck::bytes_of(&u.prev_camera)
            && self.moved.is_empty()
            && lights_stayed
    }
}
