//! The obvhs CWBVH row of `cargo bench --bench rays`.

use super::{RaySet, Round, Row};
use std::time::Instant;

/// obvhs's compressed wide BVH (CWBVH, 8 children a node) traversed on the CPU over the same
/// primitives and rays: what a wide layout would give the CPU twin. A round of it, or none
/// for an empty scene.
pub fn cwbvh_round<'a>(scene: &'a restir_scene::Scene, sets: &'a [RaySet]) -> Option<Round<'a>> {
    use rayon::prelude::*;
    let aabbs: Vec<_> = scene
        .primitives
        .iter()
        .map(restir_scene::bvh::primitive_aabb)
        .collect();
    if aabbs.is_empty() {
        return None;
    }
    let t = Instant::now();
    let bvh = obvhs::cwbvh::builder::build_cwbvh(
        &aabbs,
        obvhs::BvhBuildParams::medium_build(),
        &mut std::time::Duration::default(),
    );
    println!(
        "obvhs CWBVH build {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
    let prims = &scene.primitives;
    let trace = move |s: &RaySet| -> usize {
        s.rays
            .par_iter()
            .filter(|r| {
                let (o, d) = (
                    glam::Vec3::new(r[0], r[1], r[2]),
                    glam::Vec3::new(r[4], r[5], r[6]),
                );
                let ray = obvhs::ray::Ray::new(o.into(), d.into(), 0.0, r[7]);
                let f = |_: &obvhs::ray::Ray, id: usize| {
                    restir_cpu::geometry::hit_primitive(
                        &prims[bvh.primitive_indices[id] as usize],
                        o,
                        d,
                        0.0,
                    )
                };
                if s.kind == 0 {
                    bvh.ray_traverse(ray, &mut obvhs::ray::RayHit::none(), f)
                } else {
                    !bvh.ray_traverse_miss(ray, f)
                }
            })
            .count()
    };
    Some(Box::new(move || {
        sets.iter()
            .map(|s| {
                let t = Instant::now();
                let hits = trace(s);
                Row {
                    tracer: "obvhs CWBVH".into(),
                    set: s.name,
                    rays: s.rays.len(),
                    hits,
                    ms: t.elapsed().as_secs_f64() * 1e3,
                }
            })
            .collect()
    }))
}
