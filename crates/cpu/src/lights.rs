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

/// [`sample_light`] for many draws in one frame, the same lights: the bucket r mod N
/// taken as the shader takes it, by a multiplication and shifts from the frame's magic
/// number (`rng::remainder_by`, `FrameUniforms::light_magic`) instead of a division
/// (`initial_ris` draws 15 million at 800x600).
pub struct LightDraw<'a> {
    scene: &'a Scene,
    f: &'a FrameUniforms,
}

impl<'a> LightDraw<'a> {
    pub fn new(scene: &'a Scene, f: &'a FrameUniforms) -> Self {
        LightDraw { scene, f }
    }
    /// The light [`sample_light`] draws from `r` and `coin`.
    #[inline]
    pub fn sample(&self, r: u32, coin: u32) -> u32 {
        let f = self.f;
        let i = restir_frame::rng::remainder_by(r, f.light_count, f.light_magic, f.light_shift);
        if f.light_sampler == LIGHT_SAMPLER_UNIFORM {
            i
        } else {
            power(self.scene).pick(i, coin)
        }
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

/// A point uniform on a triangle from a 32-bit random number r: its halves a, b are
/// lattice coordinates (a + 1/2) / 2^16, (b + 1/2) / 2^16 along the two edges, and a point
/// on or past the diagonal (a + b >= 2^16 - 1) is mirrored to (2^16 - 1 - a, 2^16 - 1 - b).
/// Every lattice point below the diagonal then has probability 2^-31 (itself and its
/// mirror), the 65,536 on it 2^-32 (only their mirror, also on it): a uniform lattice of
/// the triangle but for its hypotenuse row, which has half its share (2^-16 of the draws
/// for 2^-15 of the points; docs/estimators.md).
pub fn triangle_uv(r: u32) -> u32 {
    let (a, b) = (r & 0xffff, r >> 16);
    if a + b >= 0xffff {
        (0xffff - a) | ((0xffff - b) << 16)
    } else {
        r
    }
}

/// The source density of a sample of light l drawn with probability `pmf`: a point
/// light's pmf, a triangle's pmf / area (area measure).
pub fn source_pdf(l: &Light, pmf: f32) -> f32 {
    if l.area > 0.0 {
        pmf / l.area
    } else {
        pmf
    }
}

/// Sample uv for light l from random number r: a point on a triangle, 0 for a point light.
pub fn sample_point(l: &Light, r: u32) -> u32 {
    if l.area > 0.0 {
        triangle_uv(r)
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn light_draw_draws_what_sample_light_draws() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        for (file, sampler) in [
            ("seed_checker.toml", LightSamplerKind::Uniform),
            ("many_lights.toml", LightSamplerKind::Uniform),
            ("many_lights.toml", LightSamplerKind::Power),
            ("many_emitters.toml", LightSamplerKind::Power),
        ] {
            let scene = restir_scene::load_scene(&dir.join(file)).unwrap();
            let s = Settings {
                light_sampler: sampler,
                ..Settings::default()
            };
            let u = scene.frame_uniforms(&s, 8, 8, 0);
            let draw = LightDraw::new(&scene, &u);
            for i in 0..20_000u32 {
                let (r, coin) = (
                    restir_frame::rng::rng_u32(7, 2 * i),
                    restir_frame::rng::rng_u32(7, 2 * i + 1),
                );
                assert_eq!(
                    draw.sample(r, coin),
                    sample_light(&scene, &u, r, coin),
                    "{file}"
                );
            }
        }
    }
}
