//! The exact reference for point lights (docs/design.md section 3): the sum over every light of
//! f_q(l) with a shadow ray. Deliberately brute force, like pbrt's Simple* integrators.

use crate::gbuffer::gbuffer_pixel;
use crate::geometry::*;
use crate::traversal::occluded;
use glam::Vec3;
use rayon::prelude::*;
use restir_frame::*;
use restir_scene::Scene;

/// Linear RGBA radiance of every pixel, from the same primary hits as the renderer.
pub fn reference(scene: &Scene, u: &FrameUniforms) -> Vec<[f32; 4]> {
    (0..u.width * u.height)
        .into_par_iter()
        .map(|i| {
            let g = gbuffer_pixel(scene, u, i % u.width, i / u.width);
            let c = reference_pixel(scene, u, &g);
            [c.x, c.y, c.z, 1.0]
        })
        .collect()
}

pub fn reference_pixel(scene: &Scene, u: &FrameUniforms, g: &GBufferEntry) -> Vec3 {
    if g.hit == 0 {
        return Vec3::ZERO;
    }
    // Summed in f64 so that intensities over many orders of magnitude keep their small terms.
    let mut sum = glam::DVec3::ZERO;
    for (l, light) in scene.lights.iter().enumerate() {
        let f = unshadowed(g, light, u.ray_offset);
        if luminance(f) > 0.0 && !occluded(scene, u, g, l as u32) {
            sum += f.as_dvec3();
        }
    }
    sum.as_vec3()
}
