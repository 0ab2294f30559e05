//! The camera: as the scene file gives it, and as the passes see it for one image size.
//! The frame uniforms built from it are in `model` (`Scene::frame_uniforms`), so that
//! the camera stays below the scene that holds it.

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
