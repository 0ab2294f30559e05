//! Emissive triangles as lights: the light list's second part, the power sampler's
//! weights, and the bound that keeps every candidate weight finite in f32.

use crate::error::{Ctx, SceneError};
use glam::Vec3;
use restir_frame::{
    ray_offset, Light, Material, Primitive, LUMINANCE, MAX_CANDIDATES, PRIM_SPHERE, PRIM_TRIANGLE,
};

/// The emissive triangles of `prims` (in the order given) as lights: a parallelogram
/// p, u, v as the two triangles (p, u, v) and (p + u + v, -u, -v), which face the same
/// way. Triangles of zero area (never hit, so never seen) are left out, as is an
/// emitter's back: one-sided, it emits toward `edge1 x edge2` only.
pub fn emitters(prims: &[Primitive], materials: &[Material]) -> Vec<Light> {
    let mut out = Vec::new();
    for p in prims {
        let e = materials[p.material as usize].emission;
        if p.kind == PRIM_SPHERE || e == [0.0; 3] {
            continue;
        }
        let (o, u, v) = (
            glam::Vec3::from(p.p),
            glam::Vec3::from(p.u),
            glam::Vec3::from(p.v),
        );
        let mut tris = vec![(o, u, v)];
        if p.kind != PRIM_TRIANGLE {
            tris.push((o + u + v, -u, -v));
        }
        for (o, u, v) in tris {
            let area = (0.5 * u.as_dvec3().cross(v.as_dvec3()).length()) as f32;
            if area > 0.0 && area.is_finite() {
                out.push(Light {
                    position: o.into(),
                    emission: e,
                    edge1: u.into(),
                    area,
                    edge2: v.into(),
                    ..Light::default()
                });
            }
        }
    }
    out
}

/// The power sampler's weights: each light's flux over 4 pi, in luminance: I for a point
/// light, Le A / 4 for a one-sided triangle (its flux is pi Le A).
pub fn light_power(lights: &[Light]) -> Vec<f64> {
    lights
        .iter()
        .map(|l| {
            let lum: f64 = l
                .emission
                .iter()
                .zip(LUMINANCE)
                .map(|(c, k)| (c * k) as f64)
                .sum();
            if l.area > 0.0 {
                lum * l.area as f64 / 4.0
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

/// Refuses lights so bright that a sum of candidate weights could overflow f32. Within
/// the shadow-ray offset eps the falloff is held at 1 / eps^2, so a target is at most
/// L / (pi eps^2) for a point light of luminance L (albedo <= 1), and a weight
/// target / pdf at most N L_max / (pi eps^2) (uniform pmf 1/N; the power pmf gives no
/// more). A triangle's pdf is pmf / A and its target at most Le / (pi eps^2), so it
/// counts with L = Le A. MAX_CANDIDATES weights must stay below f32::MAX / 16
/// (docs/numerics.md). `bright`: (field, its value, L) for each point light and emissive
/// material; `count` lights in all.
pub(crate) fn weights_stay_finite(
    c: &Ctx,
    bright: &[(String, f64, f64)],
    count: usize,
    extent: f32,
) -> Result<(), SceneError> {
    let Some((field, value, brightest)) = bright.iter().max_by(|a, b| a.2.total_cmp(&b.2)) else {
        return Ok(());
    };
    let eps = ray_offset(extent) as f64;
    let per_luminance = count as f64 * MAX_CANDIDATES as f64 / (std::f64::consts::PI * eps * eps);
    let limit = f32::MAX as f64 / 16.0;
    if brightest * per_luminance <= limit {
        return Ok(());
    }
    let allowed = value * limit / (brightest * per_luminance);
    Err(c.err(
        field.clone(),
        value,
        &format!(
            "too bright for f32 weights (docs/numerics.md): at most {allowed:.3e} with {count} lights and shadow-ray offset {eps:.2e}; weight sums could reach {:.1e}",
            brightest * per_luminance
        ),
    ))
}
