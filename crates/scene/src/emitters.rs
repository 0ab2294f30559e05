//! Emissive triangles as lights: the light list's second part, the power sampler's
//! weights, and the bound that keeps every candidate weight finite in f32.

use crate::error::{Ctx, SceneError};
use glam::Vec3;
use restir_frame::{
    EmitterTexture, Light, Material, PrimUv, Primitive, LUMINANCE, MAX_CANDIDATES, PRIM_SPHERE,
    PRIM_TRIANGLE, RAY_EPS,
};

/// The emissive triangles of `prims` (in the order given) as lights: a parallelogram
/// p, u, v as the two triangles (p, u, v) and (p + u + v, -u, -v), which face the same
/// way. Triangles of zero area (never hit, so never seen) are left out, as is an
/// emitter's back: one-sided, it emits toward `edge1 x edge2` only. An emitter whose
/// material has an emission texture gets an entry of the second list, at its corners'
/// texture coordinates (`uvs`, in `prims` order; a parallelogram's own parameters), its
/// `mean` left for `texture_means`.
pub fn emitters(
    prims: &[Primitive],
    materials: &[Material],
    uvs: &[PrimUv],
) -> (Vec<Light>, Vec<EmitterTexture>) {
    let (mut out, mut textured) = (Vec::new(), Vec::new());
    for (i, p) in prims.iter().enumerate() {
        let m = &materials[p.material as usize];
        if p.kind == PRIM_SPHERE || m.emission == [0.0; 3] {
            continue;
        }
        let (o, u, v) = (Vec3::from(p.p), Vec3::from(p.u), Vec3::from(p.v));
        let mut tris = vec![(o, u, v, corner_uvs(p, uvs.get(i), false))];
        if p.kind != PRIM_TRIANGLE {
            tris.push((o + u + v, -u, -v, corner_uvs(p, None, true)));
        }
        for (o, u, v, [uv0, uv1, uv2]) in tris {
            let area = (0.5 * u.as_dvec3().cross(v.as_dvec3()).length()) as f32;
            if !(area > 0.0 && area.is_finite()) {
                continue;
            }
            let mut l = Light {
                position: o.into(),
                emission: m.emission,
                edge1: u.into(),
                area,
                edge2: v.into(),
                ..Light::default()
            };
            if m.emission_texture != 0 {
                let texture = m.emission_texture - 1;
                textured.push(EmitterTexture {
                    uv0,
                    uv1,
                    uv2,
                    texture,
                    mean: 0.0,
                });
                l.uv = textured.len() as u32;
            }
            out.push(l);
        }
    }
    (out, textured)
}

/// The texture coordinates at a light's corners: a triangle's own (`uv`), a
/// parallelogram's parameters for its first half (0,0), (1,0), (0,1) or, `second`, for
/// (p + u + v, -u, -v): (1,1), (0,1), (1,0).
fn corner_uvs(p: &Primitive, uv: Option<&PrimUv>, second: bool) -> [[f32; 2]; 3] {
    match (p.kind == PRIM_TRIANGLE, second, uv) {
        (true, _, Some(t)) => [t.uv0, t.uv1, t.uv2],
        (true, _, None) => [[0.0; 2]; 3],
        (false, false, _) => [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        (false, true, _) => [[1.0, 1.0], [0.0, 1.0], [1.0, 0.0]],
    }
}

/// The least `mean` of a textured emitter, as a share of its texture's brightest texel:
/// its emission over its mean, what a weight carries beyond an untextured light's, is at
/// most 1 / MEAN_FLOOR (`weights_stay_finite`).
pub(crate) const MEAN_FLOOR: f32 = 1e-3;

/// Each textured emitter's `mean`: its texture's mean luminance over the triangle (8 x 8
/// points of its lattice, the nearest texel each), held above `MEAN_FLOOR` of the
/// texture's brightest texel so that a light that emits anywhere keeps a positive power
/// (its pmf must not be 0 where it emits; only the sampler's efficiency depends on the
/// mean).
pub(crate) fn texture_means(list: &mut [EmitterTexture], textures: &crate::textures::Textures) {
    // Each texture's brightest texel once: a texture is shared by all of a mesh's emitters.
    let mut brightest = std::collections::HashMap::new();
    for e in list {
        let mut sum = 0.0;
        for i in 0..8 {
            for j in 0..8 {
                let (mut a, mut b) = ((i as f32 + 0.5) / 8.0, (j as f32 + 0.5) / 8.0);
                if a + b > 1.0 {
                    (a, b) = (1.0 - a, 1.0 - b);
                }
                let uv = [0, 1]
                    .map(|k| e.uv0[k] + (e.uv1[k] - e.uv0[k]) * a + (e.uv2[k] - e.uv0[k]) * b);
                sum += textures.luminance_at(e.texture, uv);
            }
        }
        let top = *brightest
            .entry(e.texture)
            .or_insert_with(|| textures.brightest(e.texture));
        e.mean = (sum / 64.0).max(MEAN_FLOOR * top);
    }
}

/// The power sampler's weights: each light's flux over 4 pi, in luminance: I for a point
/// light, Le A / 4 for a one-sided triangle (its flux is pi Le A), times a textured
/// emitter's mean (`textured`, `Light::uv`); E pi R^2 / 4 pi for a directional light, the
/// flux its cross-section -area over the scene's bounding sphere receives.
pub fn light_power(lights: &[Light], textured: &[EmitterTexture]) -> Vec<f64> {
    lights
        .iter()
        .map(|l| {
            let scale = match l.uv {
                0 => 1.0,
                k => textured[k as usize - 1].mean as f64,
            };
            let lum: f64 = l
                .emission
                .iter()
                .zip(LUMINANCE)
                .map(|(c, k)| (c * k) as f64)
                .sum();
            if l.area > 0.0 {
                scale * lum * l.area as f64 / 4.0
            } else if l.area < 0.0 {
                lum * -l.area as f64 / (4.0 * std::f64::consts::PI)
            } else {
                lum
            }
        })
        .collect()
}

/// Per material, its largest triangle's luminance * area (a parallelogram's halves):
/// what bounds the weights of its emitters (`weights_stay_finite`); 0 if not emissive.
pub fn brightest_triangles(prims: &[Primitive], materials: &[Material]) -> Vec<f64> {
    let mut emitter_bright = vec![0.0f64; materials.len()];
    for p in prims.iter().filter(|p| p.kind != PRIM_SPHERE) {
        let m = &materials[p.material as usize];
        let area = 0.5
            * Vec3::from(p.u)
                .as_dvec3()
                .cross(Vec3::from(p.v).as_dvec3())
                .length();
        let lum = Vec3::from(m.emission).dot(Vec3::from(LUMINANCE)) as f64;
        let b = &mut emitter_bright[p.material as usize];
        *b = b.max(lum * area);
    }
    emitter_bright
}

/// A lower bound, over every surface point x that the camera can see, of the distance
/// max(d, eps) at which any of `lights` is held (`geometry::unshadowed_at`: the falloff
/// is cos / max(d^2, eps^2), eps = RAY_EPS max(|x|, depth(x), |y|), largest coordinate
/// magnitudes). eps >= RAY_EPS |y| directly; and depth(x) >= depth(y) - d, so
/// max(d, RAY_EPS depth(x)) >= RAY_EPS depth(y) / (1 + RAY_EPS). Halved for f32 rounding.
/// A light at the origin and at the camera's depth has no bound (0).
pub(crate) fn falloff_floor(lights: &[Light], cam: &crate::CameraSpec) -> f64 {
    let (o, fwd) = (
        cam.position.as_dvec3(),
        (cam.look_at - cam.position).as_dvec3(),
    );
    let fwd = fwd.normalize();
    let k = RAY_EPS as f64;
    let floor = |l: &Light| {
        let p = Vec3::from(l.position).as_dvec3();
        let pts = match l.area > 0.0 {
            true => [
                p,
                p + Vec3::from(l.edge1).as_dvec3(),
                p + Vec3::from(l.edge2).as_dvec3(),
            ],
            false => [p; 3],
        };
        let lo = pts[0].min(pts[1]).min(pts[2]);
        let hi = pts[0].max(pts[1]).max(pts[2]);
        // The smallest largest-magnitude coordinate of a point in the light's box.
        let near = lo.max(-hi).max(glam::DVec3::ZERO).max_element();
        let depth = pts
            .iter()
            .map(|&y| (y - o).dot(fwd))
            .fold(f64::INFINITY, f64::min);
        0.5 * k * near.max(depth / (1.0 + k))
    };
    lights.iter().map(floor).fold(f64::INFINITY, f64::min)
}

/// The largest f_r cos over the materials, in units of a white Lambertian's 1 / pi: 1, or
/// for a glossy material of roughness r (alpha = r^2) 1 + 1 / r^6, since its diffuse is at
/// most 1 / pi, F at most 1, D at most 1 / (pi r^4) and V cos_i at most 1 / r^2 (its
/// square roots stay at least alpha). 6.4e7 at the least roughness.
pub(crate) fn reflect_max(materials: &[restir_frame::Material]) -> f64 {
    materials
        .iter()
        .filter(|m| m.roughness > 0.0)
        // A metallicRoughnessTexture may bring any texel down to the least roughness.
        .map(|m| match m.gloss_texture {
            0 => m.roughness,
            _ => restir_frame::MIN_ROUGHNESS,
        })
        .map(|r| 1.0 + (r as f64).powi(-6))
        .fold(1.0, f64::max)
}

/// Refuses lights so bright that a sum of candidate weights could overflow f32. Nearer
/// than `floor` (`falloff_floor`, over every frame) the falloff is held, so a target is
/// at most `reflect` L / (pi floor^2) for a point light of luminance L (albedo <= 1,
/// `reflect_max`), and a weight
/// target / pdf at most N L_max / (pi floor^2) (uniform pmf 1/N; the power pmf gives no
/// more, but for a textured emitter's, which its mean scales: `reflect` carries that
/// too). A triangle's pdf is pmf / A and its target at most Le / (pi floor^2), so it
/// counts with L = Le A. A directional light's target is at most E (no falloff) and its
/// power E R^2 / 4, so it counts with L = E max(floor^2, R^2 / 4) (`file::brightest`;
/// R >= 2 floor keeps its own power-sampled weight within the bound too).
/// MAX_CANDIDATES weights must stay below f32::MAX / 16 (docs/numerics.md). `bright`:
/// (field, its value, L) for each light of the file and emissive material; `count`
/// lights in all.
pub(crate) fn weights_stay_finite(
    c: &Ctx,
    bright: &[(String, f64, f64)],
    count: usize,
    floor: f64,
    reflect: f64,
) -> Result<(), SceneError> {
    let Some((field, value, brightest)) = bright.iter().max_by(|a, b| a.2.total_cmp(&b.2)) else {
        return Ok(());
    };
    // A light at the camera's depth at the origin: its falloff has no bound but f32's.
    let eps = floor.max(1e-30);
    let per_luminance =
        reflect * count as f64 * MAX_CANDIDATES as f64 / (std::f64::consts::PI * eps * eps);
    let limit = f32::MAX as f64 / 16.0;
    if brightest * per_luminance <= limit {
        return Ok(());
    }
    let allowed = value * limit / (brightest * per_luminance);
    Err(c.err(
        field.clone(),
        value,
        &format!(
            "too bright for f32 weights (docs/numerics.md): at most {allowed:.3e} with {count} lights held at distance {eps:.2e} (a light's largest coordinate and view depth, times RAY_EPS); weight sums could reach {:.1e}",
            brightest * per_luminance
        ),
    ))
}
