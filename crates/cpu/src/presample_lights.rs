//! Pass `presample_lights` (Wyman and Panteleev 2021, sec. 4.1). Twin of
//! `shaders/presample_lights.wgsl`.

use crate::lights::{sample_light, sample_point};
use rayon::prelude::*;
use restir_frame::rng::*;
use restir_frame::*;
use restir_scene::Scene;

/// Light presampling (Wyman and Panteleev 2021, sec. 4.1): every tile entry an
/// independent draw by power (a uniform point on a triangle), copied with its light's data,
/// index and point.
pub fn presample_lights(scene: &Scene, u: &FrameUniforms, tiles: &mut [Light]) {
    if u.light_count == 0 {
        return;
    }
    tiles.par_iter_mut().enumerate().for_each(|(k, t)| {
        let key = rng_key(k as u32, 0, u.frame, PASS_ID_PRESAMPLE_LIGHTS, u.seed);
        let l = sample_light(scene, u, rng_u32(key, 0), rng_u32(key, 1));
        *t = scene.lights[l as usize];
        t.index = l;
        t.uv = sample_point(t, rng_u32(key, 2));
    });
}

/// The dispatch on the CPU state (`restir_cpu::run_dispatch` finds it by pass name).
pub fn run(scene: &Scene, u: &FrameUniforms, _d: &Dispatch, state: &mut FrameState) {
    presample_lights(scene, u, &mut state.light_tiles);
}
