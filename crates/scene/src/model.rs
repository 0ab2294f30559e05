//! A validated scene, ready to render.

use crate::camera::CameraSpec;
use restir_frame::{AliasEntry, Material, PointLight, Primitive};
use std::path::PathBuf;

#[derive(Debug, Clone, Copy)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub exposure: f32,
}

/// A validated scene with its BVH built and primitives in BVH leaf order.
pub struct Scene {
    pub path: PathBuf,
    pub film: Film,
    pub camera: CameraSpec,
    pub materials: Vec<Material>,
    pub primitives: Vec<Primitive>,
    pub lights: Vec<PointLight>,
    /// The power sampler's alias table over `lights` (weights: luminance of intensity).
    pub light_table: Vec<AliasEntry>,
    pub bvh: crate::bvh::Bvh,
    /// Diagonal of the geometry's bounding box (1 for an empty scene): the length scale
    /// that shadow-ray offsets are relative to.
    pub extent: f32,
}

impl Scene {
    /// Shadow rays start this far off the surface (`FrameUniforms::ray_offset`).
    pub fn ray_offset(&self) -> f32 {
        restir_frame::ray_offset(self.extent)
    }

    /// The element counts of the resource table for this scene at an image size.
    pub fn sizes(&self, width: u32, height: u32) -> restir_frame::resources::Sizes {
        restir_frame::resources::Sizes {
            pixels: width as u64 * height as u64,
            nodes: self.bvh.nodes.len() as u64,
            primitives: self.primitives.len() as u64,
            materials: self.materials.len() as u64,
            lights: self.lights.len() as u64,
            light_table: self.light_table.len() as u64,
        }
    }
}
