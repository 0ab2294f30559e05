//! BVH traversal and shadow rays: the twin of `shaders/shared/traversal.wgsl`. Both are
//! obvhs's CWBVH traversal (a port of its `traverse!` loop, step for step) with our node
//! test: boxes count from t = 0 (obvhs ignores those nearer than 1e-4, an absolute length
//! that hides blockers in a small scene), the inverse direction is exact down to 1e-20,
//! and each axis's planes are ordered by the inverse's sign (docs/numerics.md). Closest
//! hits take the same steps in the same order in both; the shader's shadow rays postpone
//! a leaf (lavapipe's lockstep threads), which changes their order, not their answer.

use crate::geometry::{hit_eps, hit_primitive, hit_quad, ray_eps, v3};
use glam::{UVec2, Vec2, Vec3, Vec3A, Vec4};
use obvhs::cwbvh::node::{extract_byte64, CwBvhNode};
use obvhs::cwbvh::CwBvh;
use restir_frame::*;
use restir_scene::Scene;

thread_local! {
    /// Rays traced on this thread (`take_ray_count`): a thread's own counter costs a ray
    /// nothing measurable, where one shared atomic would be fought over.
    static RAYS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// The rays traced since the last call, on rayon's threads and this one (benches/rays/main.rs
/// reports rays per pixel per pass with it).
pub fn take_ray_count() -> u64 {
    let pool: u64 = rayon::broadcast(|_| take_thread_rays()).iter().sum();
    pool + take_thread_rays()
}

/// The rays traced on this thread alone since its last call (a unit test's count, which
/// other tests' rays on rayon's threads do not disturb).
pub(crate) fn take_thread_rays() -> u64 {
    RAYS.with(|c| c.take())
}

/// A ray `trace` is asked for (not one into a tree without geometry): the rays WGSL's
/// `trace` adds to `ray_counts`, report.json's rays per pixel on either backend.
fn count_ray() {
    RAYS.with(|c| c.set(c.get() + 1));
}

/// 1 / d per component, with |d| held at 1e-20 or more (sign kept, -0 as negative):
/// exact where it matters (such a ray moves sideways less than 1e-20 of its length) and
/// finite, so that the node test forms neither 0 * inf nor an infinity (coordinates are
/// below 1e15). obvhs clamps at FLT_EPSILON instead, which shrinks slabs: rays within
/// t * 1.2e-7 of a box face missed what lay inside it.
fn ray_inverse(d: Vec3A) -> Vec3A {
    let tiny = Vec3A::splat(1e-20).copysign(d);
    Vec3A::ONE / Vec3A::select(d.abs().cmplt(Vec3A::splat(1e-20)), tiny, d)
}

/// Four bytes as floats.
fn bytes4(b: &[u8; 8], h: usize) -> Vec4 {
    Vec4::new(
        b[4 * h] as f32,
        b[4 * h + 1] as f32,
        b[4 * h + 2] as f32,
        b[4 * h + 3] as f32,
    )
}

/// The children of `n` whose boxes the ray (origin o, inverse direction inv) meets within
/// 0 <= t <= tmax, as obvhs's hit mask (inner children in the high byte by traversal
/// order, leaf primitives in the low 24 bits): obvhs's `intersect_ray_simd`, four children
/// at a time, with 0 for its 1e-4 and the planes' order taken from the inverse's sign.
#[inline(always)]
fn node_hits(n: &CwBvhNode, o: Vec3A, inv: Vec3A, tmax: f32, oct_inv4: u32) -> u32 {
    let scale = n.compute_extent() * inv;
    let origin = (Vec3A::from(n.p) - o) * inv;
    let neg = inv.cmplt(Vec3A::ZERO).bitmask();
    let (child_bits8, bit_index8) = n.get_child_and_index_bits(oct_inv4);
    let mut mask = 0;
    for h in 0..2 {
        let axis = |lo: &[u8; 8], hi: &[u8; 8], neg: bool, s: f32, o: f32| {
            let (l, u) = (bytes4(lo, h), bytes4(hi, h));
            let (near, far) = if neg { (u, l) } else { (l, u) };
            (near * s + o, far * s + o)
        };
        let (nx, fx) = axis(
            &n.child_min_x,
            &n.child_max_x,
            neg & 1 != 0,
            scale.x,
            origin.x,
        );
        let (ny, fy) = axis(
            &n.child_min_y,
            &n.child_max_y,
            neg & 2 != 0,
            scale.y,
            origin.y,
        );
        let (nz, fz) = axis(
            &n.child_min_z,
            &n.child_max_z,
            neg & 4 != 0,
            scale.z,
            origin.z,
        );
        let t0 = nx.max(ny).max(nz).max(Vec4::ZERO);
        let t1 = fx.min(fy).min(fz).min(Vec4::splat(tmax));
        let hit = t0.cmple(t1).bitmask();
        for j in 0..4 {
            if hit & (1 << j) != 0 {
                let c = 4 * h + j;
                mask |= extract_byte64(child_bits8, c) << extract_byte64(bit_index8, c);
            }
        }
    }
    mask
}

/// Where a tree's primitives start in the scene's list, and the scene when its
/// alpha-masked materials' holes are to be tested (`surface_at`).
#[derive(Clone, Copy)]
struct Masks<'a>(Option<(&'a Scene, usize)>);

impl Masks<'_> {
    /// Whether the hit on primitive `id` of the tree is a surface.
    #[inline(always)]
    fn surface(&self, id: u32, o: Vec3, d: Vec3) -> bool {
        match self.0 {
            None => true,
            Some((scene, base)) => surface_at(scene, base + id as usize, o, d),
        }
    }
}

/// The nearest primitive (index into `prims`, t) with 0 < t < tmax, or with `any` the
/// first found.
fn trace(
    bvh: &CwBvh,
    prims: &[Primitive],
    masks: Masks,
    o: Vec3,
    d: Vec3,
    (tmax, any): (f32, bool),
) -> Option<(u32, f32)> {
    #[cfg(target_arch = "x86_64")]
    if crate::fast::on(crate::fast::Path::TraversalAvx2) {
        // SAFETY: the CPU has the features `trace_avx2` is compiled for.
        return unsafe { trace_avx2(bvh, prims, masks, o, d, (tmax, any)) };
    }
    trace_in::<false>(bvh, prims, masks, o, d, (tmax, any))
}

/// `trace` compiled for AVX2 (the build targets baseline x86-64, SSE2), chosen at run time
/// as Embree chooses its ISA: the twin's traversal passes took 0.75x the time. The same
/// operations in the same order give the same bits: Rust never contracts a * b + c into
/// an FMA, so enabling `fma` only lets explicit `mul_add`s (there are none) use it
/// (`avx2_traversal_is_the_baseline_one`).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn trace_avx2(
    bvh: &CwBvh,
    prims: &[Primitive],
    masks: Masks,
    o: Vec3,
    d: Vec3,
    (tmax, any): (f32, bool),
) -> Option<(u32, f32)> {
    trace_in::<true>(bvh, prims, masks, o, d, (tmax, any))
}

/// Starts loading the nodes and primitives the ray may meet next: the lines of `n`'s
/// children (the first is read at once, the others after its subtree) and those from the
/// first primitive the ray meets in `n` on, a fixed count of each whether the ray meets
/// any or not (a large tree's nodes are rarely in cache; a branch on the hit mask or a loop
/// over the children cost more, in callgrind's count of instructions and mispredicted
/// branches, than the prefetches).
#[inline(always)]
fn prefetch_next(bvh: &CwBvh, prims: &[Primitive], n: &CwBvhNode, mask: u32) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let children = bvh.nodes.as_ptr().wrapping_add(n.child_base_idx as usize);
        let first = (n.primitive_base_idx + (mask & 0x00ff_ffff).trailing_zeros()) as usize;
        let leaf = prims.as_ptr().wrapping_add(first).cast::<i8>();
        // SAFETY: a prefetch reads nothing and faults on no address.
        unsafe {
            for line in 0..10 {
                _mm_prefetch::<_MM_HINT_T0>(children.cast::<i8>().wrapping_add(64 * line));
            }
            for line in 0..3 {
                _mm_prefetch::<_MM_HINT_T0>(leaf.wrapping_add(64 * line));
            }
        }
    }
}

/// The most bytes of nodes and primitives a tree may hold and not be prefetched (one
/// core's L2 cache, where a small tree stays and a prefetch is only work).
const NEAR_BYTES: usize = 512 << 10;

/// Whether a ray through this tree prefetches its next nodes: a large tree's.
fn prefetched(bvh: &CwBvh, prims: &[Primitive]) -> bool {
    std::mem::size_of_val(&bvh.nodes[..]) + std::mem::size_of_val(prims) > NEAR_BYTES
        && crate::fast::on(crate::fast::Path::Prefetch)
}

/// `trace`'s body, inlined into both builds of it with everything it calls; `WIDE` (only
/// from `trace_avx2`) tests nodes with `node_hits8`.
///
/// The loop is obvhs's `traverse!`, step for step: node groups (first child index, hit
/// bits of inner children in the high byte by traversal order, the node's imask below)
/// and primitive groups (first index, hit bits), the highest bit first. obvhs pops the
/// stack in two places (at once where a node leaves no primitives to test, else after
/// testing them, by way of an empty node step) and pushes a group only if it has children
/// left; this loop pops in one, after the primitives, which gives the same order, and
/// pushes every group, keeping it only if it has children left (an add, not a branch).
/// One group a level; the scene loader keeps the tree at most BVH_STACK levels deep.
#[inline(always)]
fn trace_in<const WIDE: bool>(
    bvh: &CwBvh,
    prims: &[Primitive],
    masks: Masks,
    o: Vec3,
    d: Vec3,
    (tmax, any): (f32, bool),
) -> Option<(u32, f32)> {
    count_ray();
    let (oa, inv) = (Vec3A::from(o), ray_inverse(Vec3A::from(d)));
    let mut tmax = tmax;
    let mut best = None;
    let oct = octant_inv4(d);
    #[cfg(target_arch = "x86_64")]
    let planes = Planes::new(inv);
    let far = prefetched(bvh, prims);
    let hits = |n: &CwBvhNode, tmax: f32| {
        #[cfg(target_arch = "x86_64")]
        let mask = if WIDE {
            // SAFETY: WIDE is only set by `trace_avx2`, which runs where the CPU has AVX2.
            unsafe { node_hits8(n, oa, inv, &planes, tmax, oct) }
        } else {
            node_hits(n, oa, inv, tmax, oct)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let mask = node_hits(n, oa, inv, tmax, oct);
        if far {
            prefetch_next(bvh, prims, n, mask);
        }
        mask
    };
    // obvhs's `traverse!` loop, step for step (the doc comment above).
    let mut stack = [UVec2::ZERO; BVH_STACK as usize];
    let mut depth = 0;
    let mut current = UVec2::new(0, 0x8000_0000);
    let mut group = UVec2::ZERO;
    'found: loop {
        while group.y != 0 {
            let bit = 31 - group.y.leading_zeros();
            group.y &= !(1u32 << bit);
            let id = group.x + bit;
            let t = hit_primitive(&prims[id as usize], o, d, 0.0);
            // Alpha-masked materials' holes are not hit.
            if t < tmax && masks.surface(id, o, d) {
                tmax = t;
                best = Some((id, t));
                if any {
                    break 'found;
                }
            }
        }
        if (current.y >> 24) | depth as u32 == 0 {
            break;
        }
        if current.y >> 24 == 0 {
            depth -= 1;
            current = stack[depth];
        }
        let hits_imask = current.y;
        let offset = 31 - hits_imask.leading_zeros();
        current.y &= !(1u32 << offset);
        stack[depth] = current;
        depth += (current.y >> 24 != 0) as usize;
        let slot = (offset - 24) ^ (oct & 0xff);
        let relative = (hits_imask & !(u32::MAX << slot)).count_ones();
        let node = &bvh.nodes[(current.x + relative) as usize];
        let mask = hits(node, tmax);
        current = UVec2::new(
            node.child_base_idx,
            (mask & 0xff00_0000) | node.imask as u32,
        );
        group = UVec2::new(node.primitive_base_idx, mask & 0x00ff_ffff);
    }
    best
}

/// obvhs's `ray_get_octant_inv4`: which way the ray runs on each axis, in each byte, the
/// order in which its traversal takes a node's children.
fn octant_inv4(d: Vec3) -> u32 {
    (if d.x < 0.0 { 0 } else { 0x0404_0404 })
        | (if d.y < 0.0 { 0 } else { 0x0202_0202 })
        | (if d.z < 0.0 { 0 } else { 0x0101_0101 })
}

/// Closest hit: (primitive index, t).
pub fn closest_hit(scene: &Scene, o: Vec3, d: Vec3) -> Option<(usize, f32)> {
    let bvh = scene.bvh.wide.as_ref()?;
    let masks = Masks(scene.alpha_mask.then_some((scene, 0)));
    trace(bvh, &scene.primitives, masks, o, d, (f32::INFINITY, false)).map(|(i, t)| (i as usize, t))
}

/// Any hit with 0 < t < tmax.
pub fn any_hit(scene: &Scene, o: Vec3, d: Vec3, tmax: f32) -> bool {
    any_hit_in(scene, false, o, d, tmax)
}

/// Any hit with 0 < t < tmax in this frame's geometry, or with `previous` in the previous
/// frame's (the same, unless objects move).
pub fn any_hit_in(scene: &Scene, previous: bool, o: Vec3, d: Vec3, tmax: f32) -> bool {
    let (bvh, base) = match (&scene.prev_tree, previous) {
        (Some(t), true) => (t.wide.as_ref(), t.prim_offset as usize),
        _ => (scene.bvh.wide.as_ref(), 0),
    };
    let Some(bvh) = bvh else {
        return false;
    };
    let masks = Masks(scene.alpha_mask.then_some((scene, base)));
    trace(bvh, &scene.primitives[base..], masks, o, d, (tmax, true)).is_some()
}

/// Whether geometry blocks the segment from the surface (offset along its normal) to
/// sample y's point.
pub fn occluded(scene: &Scene, g: &GBufferEntry, y: Sample) -> bool {
    let l = &scene.lights[y.light as usize];
    occluded_from(scene, g, crate::geometry::light_point(l, y.uv), false)
}

/// Whether geometry blocks the segment from surface `g` to a light at `light_position`,
/// in this frame's geometry or (`previous`) the previous frame's. The segment starts the
/// hit's offset off the surface and stops the ray's short of its end, so that an emitter
/// does not block a point on itself (`geometry::ray_eps`).
pub fn occluded_from(
    scene: &Scene,
    g: &GBufferEntry,
    light_position: Vec3,
    previous: bool,
) -> bool {
    let o = v3(g.position) + v3(g.normal) * hit_eps(g);
    let to = light_position - o;
    let dist = to.length();
    let tmax = dist - ray_eps(g, light_position);
    if !(tmax > 0.0) {
        return false;
    }
    any_hit_in(scene, previous, o, to / dist, tmax)
}

#[cfg(target_arch = "x86_64")]
mod avx2;
mod point_visibility;
#[cfg(target_arch = "x86_64")]
use avx2::{node_hits8, Planes};
pub use point_visibility::{occluded_at, word_answer};

/// Whether ray (o, d)'s hit on primitive `k` (of the list, either tree) is a surface
/// (`surface_at` in traversal.wgsl): always unless its material is alpha-masked, where
/// the texture's alpha at the hit must reach the cutoff.
pub fn surface_at(scene: &Scene, k: usize, o: Vec3, d: Vec3) -> bool {
    let p = &scene.primitives[k];
    let m = &scene.materials[p.material as usize];
    if m.alpha_cutoff == 0.0 {
        return true;
    }
    if m.texture == 0 {
        return m.alpha_cutoff <= 1.0;
    }
    let (_, a, b) = hit_quad(
        v3(p.p),
        v3(p.u),
        v3(p.v),
        o,
        d,
        0.0,
        p.kind == PRIM_TRIANGLE,
    );
    let uv = crate::textures::prim_uv(scene, k, Vec2::new(a, b));
    crate::textures::texture_rgba(scene, m.texture - 1, uv).w >= m.alpha_cutoff
}

#[cfg(test)]
mod tests;
