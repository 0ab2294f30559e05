//! Pass `temporal_reuse` (Bitterli et al. 2020, sec. 4.2, Alg. 4-6; the M cap of sec. 6).
//! Twin of `shaders/temporal_reuse.wgsl`.

use crate::geometry::{project, similar, v3};
use crate::pixel;
use crate::reuse::{reuse, same_surface, Source};
use rayon::prelude::*;
use restir_frame::rng::*;
use restir_frame::*;
use restir_scene::Scene;

/// Combine the pixel's reservoir with the previous frame's at the reprojected pixel.
pub fn temporal_reuse(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    gbuf_prev: &[GBufferEntry],
    stored: &[Reservoir],
    input: &[Reservoir],
    out: &mut [Reservoir],
) {
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let (x, y) = pixel(u, i);
        let g = &gbuf[i];
        let cur = input[i];
        if g.hit == 0 {
            *o = cur;
            return;
        }
        let key = rng_key(x, y, u.frame, PASS_ID_TEMPORAL, u.seed);
        // Source 0: the pixel's own reservoir; 1: the stored one at the reprojected pixel,
        // its confidence capped at `temporal_cap` times the pixel's own.
        let source = |n: u32| {
            let mut s = Source {
                valid: true,
                g: *g,
                r: cur,
                rand: rng_f32(key, 0),
                twin: false,
            };
            if n == 0 {
                return s;
            }
            s.valid = false;
            s.rand = rng_f32(key, 1);
            if let Some((px, py, depth)) = project(&u.prev_camera, u.width, u.height, v3(g.position)) {
                let j = (py * u.width + px) as usize;
                if similar(g, &gbuf_prev[j], depth) {
                    s.valid = true;
                    s.g = gbuf_prev[j];
                    s.r = stored[j];
                    s.r.m = s.r.m.min(u.temporal_cap * cur.m);
                    s.twin = same_surface(g, &gbuf_prev[j]);
                }
            }
            s
        };
        *o = reuse(scene, u, g, 2, source);
    });
}
