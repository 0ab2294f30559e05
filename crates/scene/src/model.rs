//! A validated scene, ready to render.

use crate::camera::CameraSpec;
use restir_frame::{
    AliasEntry, Light, LightLink, Material, MovedBox, ObjectMotion, PrimObject, Primitive,
};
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
    pub primitives: Vec<Primitive>,
    pub lights: Vec<Light>,
    /// The power sampler's alias table over `lights` (weights: luminance of intensity).
    pub light_table: Vec<AliasEntry>,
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
            objects: self.objects.len() as u64,
        }
    }
}
