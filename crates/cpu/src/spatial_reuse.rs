//! Pass `spatial_reuse` (Bitterli et al. 2020, sec. 4.2-4.3, Alg. 4-6). Twin of
//! `shaders/spatial_reuse.wgsl`.

use crate::geometry::similar;
use crate::pixel;
use crate::reuse::{reuse, Source};
use rayon::prelude::*;
use restir_frame::rng::*;
use restir_frame::*;
use restir_scene::Scene;

/// The neighbour offset of draw k: uniform in a disk of radius R, rounded to a pixel.
pub fn neighbor_offset(key: u32, k: u32, radius: f32) -> (i32, i32) {
    let r = radius * rng_f32(key, 2 * k).sqrt();
    let theta = 2.0 * std::f32::consts::PI * rng_f32(key, 2 * k + 1);
    (
        (r * theta.cos() + 0.5).floor() as i32,
        (r * theta.sin() + 0.5).floor() as i32,
    )
}

/// Combine with k neighbours drawn uniformly in a disk of radius R; run n times,
/// ping-ponging the reservoir slots.
pub fn spatial_reuse(
    scene: &Scene,
    u: &FrameUniforms,
    iteration: u32,
    gbuf: &[GBufferEntry],
    input: &[Reservoir],
    out: &mut [Reservoir],
) {
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let (x, y) = pixel(u, i);
        let g = &gbuf[i];
        if g.hit == 0 {
            *o = input[i];
            return;
        }
        let key = rng_key(x, y, u.frame, PASS_ID_SPATIAL + iteration, u.seed);
        let k = u.spatial_neighbors;
        // Source 0: the pixel's own reservoir; n >= 1: neighbour draw n - 1, valid when it
        // lies on screen, is not the pixel itself and passes the similarity test.
        let source = |n: u32| {
            let mut s = Source {
                valid: n == 0,
                g: *g,
                r: input[i],
                rand: rng_f32(key, 2 * k + n),
                twin: false,
            };
            if n == 0 {
                return s;
            }
            let (dx, dy) = neighbor_offset(key, n - 1, u.spatial_radius);
            let (nx, ny) = (x as i32 + dx, y as i32 + dy);
            let outside = nx < 0 || ny < 0 || nx >= u.width as i32 || ny >= u.height as i32;
            if (dx == 0 && dy == 0) || outside {
                return s;
            }
            let j = (ny as u32 * u.width + nx as u32) as usize;
            if similar(g, &gbuf[j], g.depth) {
                s.valid = true;
                s.g = gbuf[j];
                s.r = input[j];
            }
            s
        };
        *o = reuse(scene, u, g, k + 1, source);
    });
}
