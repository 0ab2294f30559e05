//! Pass `initial_ris` (Bitterli et al. 2020, sec. 2-3, Alg. 1-3). Twin of
//! `shaders/initial_ris.wgsl`.

use crate::geometry::*;
use crate::lights::{light_pmf, sample_light};
use crate::pixel;
use rayon::prelude::*;
use restir_frame::rng::*;
use restir_frame::*;
use restir_scene::Scene;

/// Bitterli et al. 2020, sec. 2-3 (Alg. 1-3): streaming RIS over `candidates` lights
/// drawn by the light sampler, target p_hat = unshadowed luminance.
pub fn initial_ris(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    tiles: &[PointLight],
    out: &mut [Reservoir],
) {
    out.par_iter_mut().enumerate().for_each(|(i, r)| {
        let (x, y) = pixel(u, i);
        *r = initial_ris_pixel(scene, u, &gbuf[i], tiles, x, y);
    });
}

fn initial_ris_pixel(
    scene: &Scene,
    u: &FrameUniforms,
    g: &GBufferEntry,
    tiles: &[PointLight],
    x: u32,
    y: u32,
) -> Reservoir {
    if g.hit == 0 || u.light_count == 0 {
        return Reservoir::EMPTY;
    }
    let key = rng_key(x, y, u.frame, PASS_ID_INITIAL_RIS, u.seed);
    // The light tile of this pixel's 8 x 8 block, when lights are presampled.
    let tile = (u.light_sampler == LIGHT_SAMPLER_PRESAMPLED).then(|| {
        let (bx, by) = (x / LIGHT_TILE_BLOCK, y / LIGHT_TILE_BLOCK);
        let block = rng_key(bx, by, u.frame, PASS_ID_LIGHT_TILE, u.seed);
        let first = (rng_u32(block, 0) % LIGHT_TILE_COUNT) * LIGHT_TILE_SIZE;
        &tiles[first as usize..(first + LIGHT_TILE_SIZE) as usize]
    });
    let m = u.candidates as f32;
    let mut w_sum = 0.0f32;
    let mut light = NO_LIGHT;
    let mut p_sel = 0.0f32;
    for c in 0..u.candidates {
        let (l, pmf, ph) = if let Some(tile) = tile {
            let e = &tile[(rng_u32(key, 3 * c) % LIGHT_TILE_SIZE) as usize];
            (e.index, e.pmf, luminance(unshadowed(g, e)))
        } else {
            let l = sample_light(scene, u, rng_u32(key, 3 * c), rng_f32(key, 3 * c + 1));
            (l, light_pmf(scene, u, l), target_fn(scene, g, l))
        };
        // w_i = p_hat / (M p_src).
        let w = ph / (m * pmf);
        w_sum += w;
        if w > 0.0 && rng_f32(key, 3 * c + 2) * w_sum < w {
            light = l;
            p_sel = ph;
        }
    }
    let w = if light != NO_LIGHT {
        w_sum / p_sel
    } else {
        0.0
    };
    Reservoir {
        light,
        w,
        m: u.candidates as f32,
        visible: 0,
    }
}

/// The dispatch on the CPU state (`restir_cpu::run_dispatch` finds it by pass name).
pub fn run(scene: &Scene, u: &FrameUniforms, d: &Dispatch, s: &mut FrameState) {
    let mut out = std::mem::take(s.slot_mut(d.output));
    initial_ris(scene, u, &s.gbuffer_current, &s.light_tiles, &mut out);
    *s.slot_mut(d.output) = out;
}
