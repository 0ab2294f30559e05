//! BVH traversal and shadow rays: the twin of `shaders/shared/traversal.wgsl`. The WGSL is
//! a port of obvhs's `Bvh2` traversal, which this file calls; its internals
//! (`safe_inverse`, `aabb_t`, `intersect_leaf`) are obvhs's own here.

use crate::geometry::{hit_primitive, v3};
use glam::{Vec3, Vec3A};
use restir_frame::*;
use restir_scene::Scene;

thread_local! {
    /// Rays traced on this thread (`take_ray_count`): a thread's own counter costs a ray
    /// nothing measurable, where one shared atomic would be fought over.
    static RAYS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// The rays traced since the last call, on rayon's threads and this one (benches/rays.rs
/// reports rays per pixel per pass with it).
pub fn take_ray_count() -> u64 {
    let pool: u64 = rayon::broadcast(|_| RAYS.with(|c| c.take())).iter().sum();
    pool + RAYS.with(|c| c.take())
}

fn obvhs_ray(o: Vec3, d: Vec3, tmax: f32) -> obvhs::ray::Ray {
    RAYS.with(|c| c.set(c.get() + 1));
    obvhs::ray::Ray::new(Vec3A::from(o), Vec3A::from(d), 0.0, tmax)
}

/// Closest hit: (primitive index, t).
pub fn closest_hit(scene: &Scene, o: Vec3, d: Vec3) -> Option<(usize, f32)> {
    let bvh = scene.bvh.bvh2.as_ref()?;
    let mut hit = obvhs::ray::RayHit::none();
    let prims = &scene.primitives;
    if bvh.ray_traverse(obvhs_ray(o, d, f32::INFINITY), &mut hit, |_, id| {
        hit_primitive(&prims[id], o, d, 0.0)
    }) {
        Some((hit.primitive_id as usize, hit.t))
    } else {
        None
    }
}

/// Any hit with 0 < t < tmax.
pub fn any_hit(scene: &Scene, o: Vec3, d: Vec3, tmax: f32) -> bool {
    any_hit_in(scene, false, o, d, tmax)
}

/// Any hit with 0 < t < tmax in this frame's geometry, or with `previous` in the previous
/// frame's (the same, unless objects move).
pub fn any_hit_in(scene: &Scene, previous: bool, o: Vec3, d: Vec3, tmax: f32) -> bool {
    let (bvh, base) = match (&scene.prev_tree, previous) {
        (Some(t), true) => (t.bvh2.as_ref(), t.prim_offset as usize),
        _ => (scene.bvh.bvh2.as_ref(), 0),
    };
    let Some(bvh) = bvh else {
        return false;
    };
    let prims = &scene.primitives[base..];
    !bvh.ray_traverse_miss(obvhs_ray(o, d, tmax), |_, id| {
        hit_primitive(&prims[id], o, d, 0.0)
    })
}

/// Whether geometry blocks the segment from the surface (offset along its normal) to
/// sample y's point.
pub fn occluded(scene: &Scene, u: &FrameUniforms, g: &GBufferEntry, y: Sample) -> bool {
    let l = &scene.lights[y.light as usize];
    occluded_from(scene, u, g, crate::geometry::light_point(l, y.uv), false)
}

/// Whether geometry blocks the segment from surface `g` to a light at `light_position`,
/// in this frame's geometry or (`previous`) the previous frame's. The segment stops the
/// offset short of its end, so that an emitter does not block a point on itself.
pub fn occluded_from(
    scene: &Scene,
    u: &FrameUniforms,
    g: &GBufferEntry,
    light_position: Vec3,
    previous: bool,
) -> bool {
    let o = v3(g.position) + v3(g.normal) * u.ray_offset;
    let to = light_position - o;
    let dist = to.length();
    let tmax = dist - u.ray_offset;
    if !(tmax > 0.0) {
        return false;
    }
    any_hit_in(scene, previous, o, to / dist, tmax)
}
