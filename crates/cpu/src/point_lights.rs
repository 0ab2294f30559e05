//! The twin's targets of every point light at one surface at once, in AVX2 lanes (eight
//! lights a vector): `unshadowed`'s operations for a point light, in its order, lane by
//! lane, so the same bits (`wide_targets_are_target_fn`). `point_ris` and reuse's
//! `Combine` take them from here: one scalar call a light had cost each a function call,
//! two divisions and a square root. A twin-only speed-up: no shader file twins this one.

use crate::geometry::{hit_eps, INV_PI};
use glam::Vec3;
use restir_frame::*;
use restir_scene::Scene;

/// The point lights (at most `POINT_TARGET_TABLE`), a coordinate to an array.
pub struct PointLights {
    count: usize,
    position: [[f32; 16]; 3],
    emission: [[f32; 16]; 3],
    /// RAY_EPS times each light's largest coordinate magnitude (`ray_eps`'s light side).
    eps: [f32; 16],
}

impl PointLights {
    /// Where every light is a plain point (no spot), there are at most 16, every material
    /// is Lambertian, and the CPU has AVX2.
    pub fn new(scene: &Scene) -> Option<PointLights> {
        #[cfg(target_arch = "x86_64")]
        if crate::fast::on(crate::fast::Path::PointLights)
            && scene.lights.len() <= 16
            && !scene.glossy
            && scene
                .lights
                .iter()
                .all(|l| l.area == 0.0 && l.edge1 == [0.0; 3])
        {
            let mut p = PointLights {
                count: scene.lights.len(),
                position: [[0.0; 16]; 3],
                emission: [[0.0; 16]; 3],
                eps: [0.0; 16],
            };
            for (i, l) in scene.lights.iter().enumerate() {
                p.eps[i] = RAY_EPS * crate::geometry::max_abs(Vec3::from(l.position));
                for c in 0..3 {
                    p.position[c][i] = l.position[c];
                    p.emission[c][i] = l.emission[c];
                }
            }
            return Some(p);
        }
        let _ = scene;
        None
    }

    /// `target_fn(scene, g, light l)` for l = 0..16 (past the lights: meaningless).
    pub fn targets(&self, g: &GBufferEntry) -> [f32; 16] {
        let mut out = [0.0; 16];
        #[cfg(target_arch = "x86_64")]
        for half in 0..self.count.div_ceil(8) {
            // SAFETY: `new` built self only where the CPU has AVX2.
            unsafe { targets8(self, half, g, &mut out) };
        }
        out
    }
}

/// Lights 8 half .. 8 half + 8 into `out`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn targets8(l: &PointLights, half: usize, g: &GBufferEntry, out: &mut [f32; 16]) {
    use std::arch::x86_64::*;
    // SAFETY: 8 half + 8 <= 16 floats of each array.
    let load = |a: &[f32; 16]| unsafe { _mm256_loadu_ps(a.as_ptr().add(8 * half)) };
    let s = _mm256_set1_ps;
    let (add, mul) = (|a, b| _mm256_add_ps(a, b), |a, b| _mm256_mul_ps(a, b));
    // `unshadowed_at`: to = y - x; d2 = to . to; cos = n . to / d.
    let to: [__m256; 3] =
        std::array::from_fn(|c| _mm256_sub_ps(load(&l.position[c]), s(g.position[c])));
    let d2 = add(add(mul(to[0], to[0]), mul(to[1], to[1])), mul(to[2], to[2]));
    let n = g.normal;
    let dot = add(
        add(mul(s(n[0]), to[0]), mul(s(n[1]), to[1])),
        mul(s(n[2]), to[2]),
    );
    let cos = _mm256_div_ps(dot, _mm256_sqrt_ps(d2));
    // albedo / pi * e * (cos / max(d2, eps^2)), eps = max(hit_eps, RAY_EPS |y|), then
    // its luminance.
    let eps = _mm256_max_ps(s(hit_eps(g)), load(&l.eps));
    let k = _mm256_div_ps(cos, _mm256_max_ps(d2, mul(eps, eps)));
    let rgb: [__m256; 3] =
        std::array::from_fn(|c| mul(mul(s(g.albedo[c] * INV_PI), load(&l.emission[c])), k));
    let lum = add(
        add(mul(rgb[0], s(LUMINANCE[0])), mul(rgb[1], s(LUMINANCE[1]))),
        mul(rgb[2], s(LUMINANCE[2])),
    );
    // Zero where !(d2 > 0) or !(cos > 0), as `unshadowed_at` returns.
    let zero = _mm256_setzero_ps();
    let lit = _mm256_and_ps(
        _mm256_cmp_ps::<_CMP_GT_OQ>(d2, zero),
        _mm256_cmp_ps::<_CMP_GT_OQ>(cos, zero),
    );
    // SAFETY: 8 floats at 8 half of a [f32; 16].
    unsafe { _mm256_storeu_ps(out.as_mut_ptr().add(8 * half), _mm256_and_ps(lum, lit)) };
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::geometry::target_fn;
    use restir_frame::rng::rng_f32;

    #[test]
    fn wide_targets_are_target_fn() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/seed_checker.toml");
        let scene = restir_scene::load_scene(&path).unwrap();
        let Some(wide) = PointLights::new(&scene) else {
            eprintln!("no AVX2 here: point_ris computes each target alone, nothing to compare");
            return;
        };
        let mut checked = 0;
        for i in 0..20_000u32 {
            let f = |k: u32| rng_f32(i, k);
            let mut g = GBufferEntry {
                position: [
                    f(0) * 900.0 - 450.0,
                    f(1) * 700.0 - 350.0,
                    f(2) * 60.0 - 5.0,
                ],
                normal: [f(3) - 0.5, f(4) - 0.5, f(5) - 0.2],
                albedo: [f(6), f(7), f(8)],
                hit: 1,
                ..Default::default()
            };
            // On a light itself (d2 = 0) and facing away from it (cos <= 0).
            if i % 50 == 0 {
                g.position = scene.lights[(i / 50) as usize % scene.lights.len()].position;
            }
            let t = wide.targets(&g);
            for l in 0..scene.lights.len() {
                let y = Sample {
                    light: l as u32,
                    uv: 0,
                };
                let want = target_fn(&scene, &g, y);
                assert_eq!(t[l].to_bits(), want.to_bits(), "surface {i}, light {l}");
                checked += (want > 0.0) as u32;
            }
        }
        assert!(checked > 20_000, "too few lit pairs ({checked}) to compare");
    }
}
