//! The reference (docs/design.md section 3): deliberately brute force, like pbrt's Simple*
//! integrators. Point lights: exact, the sum over every light of f_q(l) with a shadow ray.
//! Emissive triangles have no closed form under occlusion: a Monte Carlo estimate with its
//! standard error, stratified over every emitter (few emitters: strata of each; many: a
//! stratified draw over all of them by a per-pixel importance).

use crate::gbuffer::gbuffer_pixel;
use crate::geometry::*;
use crate::shade::emitted;
use crate::traversal::{occluded, occluded_from};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use restir_frame::rng::{rng_f32, rng_key};
use restir_frame::*;
use restir_scene::Scene;

/// How hard the Monte Carlo part works: `batches` independent estimates (their spread
/// gives the standard error), each of about `rays` shadow rays per pixel. With at most
/// rays / 16 emitters each gets g x g jittered strata, g = floor(sqrt(rays / emitters));
/// with more, `rays` draws stratified over the emitters' cumulative importance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSamples {
    pub batches: u32,
    pub rays: u32,
}

/// 16 batches of 128 rays: 2,048 shadow rays per pixel (the Cornell box's two triangles:
/// 8 x 8 strata each, 1,024 rays per triangle).
pub const REFERENCE_SAMPLES: ReferenceSamples = ReferenceSamples {
    batches: 16,
    rays: 128,
};

/// A reference image and its standard error per pixel (R, G, B, and luminance in the
/// fourth channel; 0 where exact).
pub struct Reference {
    pub image: Vec<[f32; 4]>,
    pub std_error: Vec<[f32; 4]>,
}

/// Linear RGBA radiance of every pixel, from the same primary hits as the renderer.
pub fn reference(scene: &Scene, u: &FrameUniforms) -> Vec<[f32; 4]> {
    reference_with_error(scene, u, REFERENCE_SAMPLES).image
}

pub fn reference_with_error(scene: &Scene, u: &FrameUniforms, n: ReferenceSamples) -> Reference {
    let px: Vec<(Vec3, [f32; 4])> = (0..u.width * u.height)
        .into_par_iter()
        .map(|i| {
            let g = gbuffer_pixel(scene, u, i % u.width, i / u.width);
            reference_pixel_with_error(scene, u, &g, i, n)
        })
        .collect();
    Reference {
        image: px.iter().map(|(c, _)| [c.x, c.y, c.z, 1.0]).collect(),
        std_error: px.iter().map(|(_, e)| *e).collect(),
    }
}

pub fn reference_pixel(scene: &Scene, u: &FrameUniforms, g: &GBufferEntry) -> Vec3 {
    reference_pixel_with_error(scene, u, g, 0, REFERENCE_SAMPLES).0
}

/// (mean, standard error of R, G, B and luminance) at surface g; `pixel` seeds the Monte
/// Carlo part.
pub fn reference_pixel_with_error(
    scene: &Scene,
    u: &FrameUniforms,
    g: &GBufferEntry,
    pixel: u32,
    n: ReferenceSamples,
) -> (Vec3, [f32; 4]) {
    if g.hit == 0 {
        return (Vec3::ZERO, [0.0; 4]);
    }
    // Summed in f64 so that intensities over many orders of magnitude keep their small terms.
    let mut sum = emitted(scene, u, g, pixel as usize).as_dvec3();
    let mut triangles = false;
    for (l, light) in scene.lights.iter().enumerate() {
        if light.area > 0.0 {
            triangles = true;
            continue;
        }
        let f = unshadowed(scene, g, light, 0);
        let y = Sample {
            light: l as u32,
            uv: 0,
        };
        if luminance(f) > 0.0 && !occluded(scene, g, y) {
            sum += f.as_dvec3();
        }
    }
    if !triangles {
        return (sum.as_vec3(), [0.0; 4]);
    }
    let tris: Vec<&Light> = scene.lights.iter().filter(|l| l.area > 0.0).collect();
    let grid = (n.rays as f64 / tris.len() as f64).sqrt() as u32;
    let importance = (grid < 4).then(|| Importance::new(scene, &tris, g));
    // Batches as (R, G, B, luminance), for the standard error of each.
    let lum = v3(LUMINANCE).as_dvec3();
    let (mut mean, mut sq) = (glam::DVec4::ZERO, glam::DVec4::ZERO);
    for b in 0..n.batches {
        let key = rng_key(pixel, b, u.frame, u32::MAX, u.seed);
        let e = match &importance {
            None => strata(scene, g, &tris, key, grid),
            Some(imp) => imp.batch(scene, g, &tris, key, n.rays),
        };
        let e = glam::DVec4::from((e, e.dot(lum)));
        mean += e;
        sq += e * e;
    }
    let k = n.batches as f64;
    mean /= k;
    let var = ((sq / k - mean * mean) * (k / (k - 1.0).max(1.0))).max(glam::DVec4::ZERO);
    let se = (var / k).map(f64::sqrt).as_vec4();
    ((sum + mean.truncate()).as_vec3(), se.to_array())
}

/// A point uniform on triangle l from the unit square (mirrored past the diagonal, as
/// `lights::triangle_uv` does), and f_q there with visibility.
fn contribution(scene: &Scene, g: &GBufferEntry, l: &Light, a: f32, b: f32) -> DVec3 {
    let (a, b) = if a + b > 1.0 {
        (1.0 - a, 1.0 - b)
    } else {
        (a, b)
    };
    let y = v3(l.position) + v3(l.edge1) * a + v3(l.edge2) * b;
    let f = unshadowed_at(scene, g, l, a, b);
    if luminance(f) > 0.0 && !occluded_from(scene, g, y, false) {
        f.as_dvec3()
    } else {
        DVec3::ZERO
    }
}

/// One estimate over few emitters: for each, grid x grid jittered strata of the unit
/// square (covering the triangle twice over), weighted by area / strata.
fn strata(scene: &Scene, g: &GBufferEntry, tris: &[&Light], key: u32, grid: u32) -> DVec3 {
    let mut total = DVec3::ZERO;
    let mut draw = 0;
    for l in tris {
        let mut s = DVec3::ZERO;
        for j in 0..grid * grid {
            let a = ((j % grid) as f32 + rng_f32(key, draw)) / grid as f32;
            let b = ((j / grid) as f32 + rng_f32(key, draw + 1)) / grid as f32;
            draw += 2;
            s += contribution(scene, g, l, a, b);
        }
        total += s * (l.area as f64 / (grid * grid) as f64);
    }
    total
}

/// Many emitters: each pixel draws them with probability half by power, half by the
/// unshadowed contribution of the triangle's centroid (a defensive mixture: every emitter
/// of positive power keeps a positive probability, so the estimate is unbiased wherever
/// the centroid misleads), through the cumulative sum, stratified.
struct Importance {
    cdf: Vec<f64>,
}

impl Importance {
    fn new(scene: &Scene, tris: &[&Light], g: &GBufferEntry) -> Self {
        // The power sampler's pmf (proportional to power, and positive for every emitter
        // of positive power), held by each light: nothing to recompute per pixel.
        let power: Vec<f64> = tris.iter().map(|l| l.pmf as f64).collect();
        let local: Vec<f64> = tris
            .iter()
            .map(|l| {
                luminance(unshadowed_at(scene, g, l, 1.0 / 3.0, 1.0 / 3.0)) as f64 * l.area as f64
            })
            .collect();
        let (tp, tl) = (power.iter().sum::<f64>(), local.iter().sum::<f64>());
        let mut acc = 0.0;
        let cdf = power
            .iter()
            .zip(&local)
            .map(|(p, l)| {
                acc += if tl > 0.0 {
                    0.5 * p / tp + 0.5 * l / tl
                } else {
                    p / tp
                };
                acc
            })
            .collect();
        Importance { cdf }
    }
    fn batch(
        &self,
        scene: &Scene,
        g: &GBufferEntry,
        tris: &[&Light],
        key: u32,
        rays: u32,
    ) -> DVec3 {
        let total = *self.cdf.last().unwrap();
        let mut sum = DVec3::ZERO;
        for j in 0..rays {
            let t = (j as f64 + rng_f32(key, 3 * j) as f64) / rays as f64 * total;
            let e = self.cdf.partition_point(|&c| c <= t).min(tris.len() - 1);
            let p = (self.cdf[e] - if e > 0 { self.cdf[e - 1] } else { 0.0 }) / total;
            let l = tris[e];
            let f = contribution(
                scene,
                g,
                l,
                rng_f32(key, 3 * j + 1),
                rng_f32(key, 3 * j + 2),
            );
            sum += f * (l.area as f64 / p);
        }
        sum / rays as f64
    }
}
