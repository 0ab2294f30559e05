//! The camera: as the scene file gives it, and as the passes see it for one frame.

use crate::model::Scene;
use glam::Vec3;
use restir_frame::*;
use serde::Deserialize;

#[derive(Deserialize, Debug, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum Projection {
    Orthographic,
    Perspective,
}

/// The validated camera as the file gave it; [`CameraSpec::build`] makes the GPU camera
/// for one image size.
#[derive(Debug, Clone, Copy)]
pub struct CameraSpec {
    pub projection: Projection,
    pub position: Vec3,
    pub look_at: Vec3,
    pub up: Vec3,
    /// Orthographic view width in world units, or perspective vertical field of view in degrees.
    pub view_width: f32,
    pub fov_y: f32,
}

impl CameraSpec {
    pub fn build(&self, width: u32, height: u32) -> Camera {
        let forward = (self.look_at - self.position).normalize();
        let right = forward.cross(self.up).normalize();
        let up = right.cross(forward);
        let aspect = width as f32 / height as f32;
        let (kind, half_w, half_h) = match self.projection {
            Projection::Orthographic => (
                CAMERA_ORTHOGRAPHIC,
                self.view_width * 0.5,
                self.view_width * 0.5 / aspect,
            ),
            Projection::Perspective => {
                let t = (self.fov_y.to_radians() * 0.5).tan();
                (CAMERA_PERSPECTIVE, t * aspect, t)
            }
        };
        Camera {
            position: self.position.into(),
            kind,
            right: right.into(),
            half_w,
            up: up.into(),
            half_h,
            forward: forward.into(),
            pad0: 0,
        }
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
                .any(|l| l.area.to_bits() != 0) as u32,
            node_count: self.node_count(),
            prev_node_offset: self.prev_tree.as_ref().map_or(0, |t| t.node_offset),
            prev_prim_offset: self.prev_tree.as_ref().map_or(0, |t| t.prim_offset),
            prev_node_count: self
                .prev_tree
                .as_ref()
                .map_or(self.node_count(), |t| t.node_count),
            ..settings.mode_uniforms()
        };
        // Presampled lights draw from tiles, whose entries are no list index to look up.
        u.point_targets = (u.triangle_lights == 0
            && u.light_sampler != LIGHT_SAMPLER_PRESAMPLED
            && u.light_count <= POINT_TARGET_TABLE.min(u.candidates))
            as u32;
        u.still = self.still_since_previous(&u) as u32;
        u
    }

    /// Whether this frame's camera, lights and geometry are bitwise the previous frame's
    /// (a still scene, frame 0, a pause in an animation) and the temporal neighbour is the
    /// reprojected pixel itself: then each pixel's G-buffer entry is its previous one, a
    /// valid temporal source is a twin surface, and the twin shortcut holds for every
    /// light (`FrameUniforms::still`).
    fn still_since_previous(&self, u: &FrameUniforms) -> bool {
        // Where a light is (not its power or pmf, which shadow rays do not see).
        let shape = |l: &Light| [l.position, l.edge1, l.edge2].map(|v| v.map(f32::to_bits));
        let lights_stayed = self.lights.len() == self.prev_lights.len()
            && self.lights.iter().enumerate().all(|(k, l)| {
                let link = self.light_links[k];
                link.to_current == k as u32
                    && link.to_previous == k as u32
                    && shape(l) == shape(&self.prev_lights[k])
            });
        u.temporal_permutation == 0
            && bytemuck::bytes_of(&u.camera) == bytemuck::bytes_of(&u.prev_camera)
            && self.moved.is_empty()
            && lights_stayed
    }
}
