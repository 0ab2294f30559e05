//! Light sampling, the source pdf of RIS: the twin of `shaders/shared/lights.wgsl`, through
//! the samplers of `restir_scene::lights` (uniform, or by power through the alias table).

use restir_frame::rng::rng_u32;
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

impl LightDraw<'_> {
    /// How many of candidates 0..m, candidate c drawing its light from `rng_u32(key, 3 c)`
    /// (and its coin from 3 c + 1) as `point_ris` draws them, drew each light (at most
    /// `POINT_TARGET_TABLE` lights). Uniform draws of two or more lights are counted in
    /// AVX2 lanes where the CPU has them, 8 candidates a vector (counts are integers: the
    /// same whichever way): hashing and a remainder a candidate had cost 60% of `initial_ris`.
    pub fn counts(&self, key: u32, m: u32) -> [u32; POINT_TARGET_TABLE as usize] {
        let f = self.f;
        let mut counts = [0u32; POINT_TARGET_TABLE as usize];
        #[cfg(target_arch = "x86_64")]
        if f.light_sampler == LIGHT_SAMPLER_UNIFORM
            && (2..=POINT_TARGET_TABLE).contains(&f.light_count)
            && crate::fast::on(crate::fast::Path::LightCounts)
        {
            // SAFETY: the CPU has AVX2 (checked above).
            unsafe {
                if f.light_count <= 8 {
                    uniform_counts::<8>(key, m, f, &mut counts)
                } else {
                    uniform_counts::<16>(key, m, f, &mut counts)
                }
            };
            return counts;
        }
        for c in 0..m {
            counts[self.sample(rng_u32(key, 3 * c), rng_u32(key, 3 * c + 1)) as usize] += 1;
        }
        counts
    }
}

/// `LightDraw::counts` for the uniform sampler over 2 to 16 lights: `rng_u32` and
/// `remainder_by` lane by lane, then for each light the lanes that drew it, counted in N
/// vectors (8 or 16: a constant, so that they stay in registers).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn uniform_counts<const N: usize>(key: u32, m: u32, f: &FrameUniforms, counts: &mut [u32; 16]) {
    use std::arch::x86_64::*;
    let s = |v: u32| _mm256_set1_epi32(v as i32);
    let mul = _mm256_mullo_epi32;
    // Draw i = 3 c of lanes c0 .. c0 + 8: i * golden ratio, stepped 24 draws a vector.
    let mut h = mul(_mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21), s(GOLD));
    let step = s(24u32.wrapping_mul(GOLD));
    let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let mut acc = [_mm256_setzero_si256(); N];
    for c0 in (0..m).step_by(8) {
        let r = pcg_hash8(_mm256_xor_si256(s(key), h));
        // remainder_by(r, n, magic, shift), n >= 2: q = mul_hi(magic, r).
        let even = _mm256_srli_epi64::<32>(_mm256_mul_epu32(r, s(f.light_magic)));
        let odd = _mm256_mul_epu32(_mm256_srli_epi64::<32>(r), s(f.light_magic));
        let q = _mm256_blend_epi32::<0b1010_1010>(even, odd);
        let t = _mm256_add_epi32(_mm256_srli_epi32::<1>(_mm256_sub_epi32(r, q)), q);
        let quotient = _mm256_srl_epi32(t, _mm_cvtsi32_si128(f.light_shift as i32));
        let mut light = _mm256_sub_epi32(r, mul(quotient, s(f.light_count)));
        // Lanes past m draw no light.
        let past = _mm256_cmpgt_epi32(_mm256_add_epi32(lane, s(c0)), s(m - 1));
        light = _mm256_or_si256(light, past);
        for (l, a) in acc.iter_mut().enumerate() {
            *a = _mm256_sub_epi32(*a, _mm256_cmpeq_epi32(light, s(l as u32)));
        }
        h = _mm256_add_epi32(h, step);
    }
    // Each vector's lanes summed, eight vectors at a time: a tree of pairwise sums.
    for (group, out) in acc.chunks_exact(8).zip(counts.chunks_exact_mut(8)) {
        let h = |i: usize| _mm256_hadd_epi32(group[i], group[i + 1]);
        let (h0, h1) = (_mm256_hadd_epi32(h(0), h(2)), _mm256_hadd_epi32(h(4), h(6)));
        let sums = _mm256_add_epi32(
            _mm256_permute2x128_si256::<0x20>(h0, h1),
            _mm256_permute2x128_si256::<0x31>(h0, h1),
        );
        // SAFETY: 8 u32 into a chunk of 8.
        unsafe { _mm256_storeu_si256(out.as_mut_ptr().cast(), sums) };
    }
}

/// `rng_u32`'s multiplier of the draw index.
#[cfg(target_arch = "x86_64")]
const GOLD: u32 = 0x9E3779B9;

/// `rng::pcg_hash` of eight words at once.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn pcg_hash8(v: std::arch::x86_64::__m256i) -> std::arch::x86_64::__m256i {
    use std::arch::x86_64::*;
    let (s, mul) = (|v: u32| _mm256_set1_epi32(v as i32), _mm256_mullo_epi32);
    let state = _mm256_add_epi32(mul(v, s(747796405)), s(2891336453));
    let by = _mm256_add_epi32(_mm256_srli_epi32::<28>(state), s(4));
    let word = mul(
        _mm256_xor_si256(_mm256_srlv_epi32(state, by), state),
        s(277803737),
    );
    _mm256_xor_si256(_mm256_srli_epi32::<22>(word), word)
}

/// `rng_u32(key, i)` of eight draws i at once.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) fn rng_u32_8(key: u32, i: std::arch::x86_64::__m256i) -> std::arch::x86_64::__m256i {
    use std::arch::x86_64::*;
    let gold = _mm256_mullo_epi32(i, _mm256_set1_epi32(GOLD as i32));
    pcg_hash8(_mm256_xor_si256(_mm256_set1_epi32(key as i32), gold))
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

    /// The lanes count what the draws, one at a time, give: 2 to 16 lights (divisors
    /// with and without a shift, powers of two), candidate counts with and without a
    /// partial last vector.
    #[test]
    fn light_counts_are_the_draws_counted() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/seed_checker.toml");
        let scene = restir_scene::load_scene(&path).unwrap();
        let mut u = scene.frame_uniforms(&Settings::default(), 8, 8, 0);
        for n in 2..=16u32 {
            (u.light_count, u.light_magic, u.light_shift) = {
                let (magic, shift) = restir_frame::rng::divisor_magic(n);
                (n, magic, shift)
            };
            let draw = LightDraw::new(&scene, &u);
            for (key, m) in [
                (1u32, 1u32),
                (2, 7),
                (3, 8),
                (4, 9),
                (5, 32),
                (6, 1000),
                (7, 4099),
            ] {
                let key = key.wrapping_mul(0x2545F491) ^ n;
                let mut want = [0u32; 16];
                for c in 0..m {
                    let (r, coin) = (rng_u32(key, 3 * c), rng_u32(key, 3 * c + 1));
                    want[sample_light(&scene, &u, r, coin) as usize] += 1;
                }
                assert_eq!(draw.counts(key, m), want, "{n} lights, {m} candidates");
            }
        }
    }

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
