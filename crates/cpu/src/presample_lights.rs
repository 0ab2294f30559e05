//! Pass `presample_lights` (Wyman and Panteleev 2021, sec. 4.1). Twin of
//! `shaders/presample_lights.wgsl`.

use crate::light_tree::sample_tree;
use crate::lights::{sample_light, sample_point};
use rayon::prelude::*;
use restir_frame::rng::*;
use restir_frame::*;
use restir_scene::Scene;

/// Light presampling (Wyman and Panteleev 2021, sec. 4.1): every tile entry an
/// independent draw by power (a uniform point on a triangle), copied with its light's data,
/// index and point.
pub fn presample_lights(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    tiles: &mut [Light],
) {
    if u.light_count == 0 {
        return;
    }
    let blocks = u.tile_blocks_x * u.height.div_ceil(u.tile_block.max(1));
    tiles.par_iter_mut().enumerate().for_each(|(k, t)| {
        let key = rng_key(k as u32, 0, u.frame, PASS_ID_PRESAMPLE_LIGHTS, u.seed);
        if u.light_sampler == LIGHT_SAMPLER_TREE {
            if k as u32 >= blocks * u.tile_entries {
                return;
            }
            let (l, pmf) = tree_entry(scene, u, gbuf, k as u32, key);
            *t = scene.lights[l as usize];
            t.index = l;
            t.pmf = pmf;
            t.uv = sample_point(t, rng_u32(key, 2));
            return;
        }
        let l = sample_light(scene, u, rng_u32(key, 0), rng_u32(key, 1));
        *t = scene.lights[l as usize];
        t.index = l;
        t.uv = sample_point(t, rng_u32(key, 2));
    });
}

/// Entry k of the light tree's tiles: a draw down the tree near the surface at its
/// block's centre pixel (see the shader), and its pmf.
pub fn tree_entry(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    k: u32,
    key: u32,
) -> (u32, f32) {
    let b = k / u.tile_entries;
    let half = u.tile_block / 2;
    let x = ((b % u.tile_blocks_x) * u.tile_block + half).min(u.width - 1);
    let y = ((b / u.tile_blocks_x) * u.tile_block + half).min(u.height - 1);
    let g = &gbuf[(y * u.width + x) as usize];
    let p = glam::Vec3::from(g.position);
    sample_tree(&scene.light_tree, p, g.hit != 0, rng_u32(key, 0))
}

/// The dispatch on the CPU state (`restir_cpu::run_dispatch` finds it by pass name).
pub fn run(scene: &Scene, u: &FrameUniforms, _d: &Dispatch, state: &mut FrameState) {
    presample_lights(scene, u, &state.gbuffer_current, &mut state.light_tiles);
}
