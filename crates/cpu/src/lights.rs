//! Light sampling, the source pdf of RIS: the twin of `shaders/shared/lights.wgsl`, through
//! the samplers of `restir_scene::lights` (uniform, or by power through the alias table).

use restir_frame::*;
use restir_scene::lights::{LightSampler, PowerLightSampler, UniformLightSampler};
use restir_scene::Scene;

/// The light drawn from a 32-bit random number `r` and a 32-bit coin; presampled tiles
/// are filled by power too.
pub fn sample_light(scene: &Scene, f: &FrameUniforms, r: u32, coin: u32) -> u32 {
    if f.light_sampler != LIGHT_SAMPLER_UNIFORM {
        power(scene).sample(r, coin).0
    } else {
        uniform(f).sample(r, coin).0
    }
}

/// The probability that [`sample_light`] gives light `l`.
pub fn light_pmf(scene: &Scene, f: &FrameUniforms, l: u32) -> f32 {
    if f.light_sampler != LIGHT_SAMPLER_UNIFORM {
        power(scene).pmf(l)
    } else {
        // `UniformLightSampler::pmf` from the frame's bucket counts, as the shader reads it.
        restir_frame::rng::counts_pmf(l, f.bucket_floor, f.bucket_extra)
    }
}

fn power(scene: &Scene) -> PowerLightSampler<'_> {
    PowerLightSampler {
        table: &scene.light_table,
        lights: &scene.lights,
    }
}

fn uniform(f: &FrameUniforms) -> UniformLightSampler {
    UniformLightSampler {
        count: f.light_count,
    }
}
