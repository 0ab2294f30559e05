//! BVH traversal and shadow rays: the twin of `shaders/shared/traversal.wgsl`. Both are
//! obvhs's CWBVH traversal (its `traverse!` loop, which this file calls) with our node
//! test: boxes count from t = 0 (obvhs ignores those nearer than 1e-4, an absolute length
//! that hides blockers in a small scene), the inverse direction is exact down to 1e-20,
//! and each axis's planes are ordered by the inverse's sign (docs/numerics.md). Closest
//! hits take the same steps in the same order in both; the shader's shadow rays postpone
//! a leaf (lavapipe's lockstep threads), which changes their order, not their answer.

use crate::geometry::{hit_primitive, v3};
use glam::{UVec2, Vec3, Vec3A, Vec4};
use obvhs::cwbvh::node::{extract_byte64, CwBvhNode};
use obvhs::cwbvh::CwBvh;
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
    let pool: u64 = rayon::broadcast(|_| take_thread_rays()).iter().sum();
    pool + take_thread_rays()
}

/// The rays traced on this thread alone since its last call (a unit test's count, which
/// other tests' rays on rayon's threads do not disturb).
pub(crate) fn take_thread_rays() -> u64 {
    RAYS.with(|c| c.take())
}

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

/// The nearest primitive (index into `prims`, t) with 0 < t < tmax, or with `any` the
/// first found.
fn trace(
    bvh: &CwBvh,
    prims: &[Primitive],
    o: Vec3,
    d: Vec3,
    tmax: f32,
    any: bool,
) -> Option<(u32, f32)> {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has the features `trace_avx2` is compiled for.
        return unsafe { trace_avx2(bvh, prims, o, d, tmax, any) };
    }
    trace_in::<false>(bvh, prims, o, d, tmax, any)
}

/// Whether this CPU runs `trace_avx2` (std caches the answer).
#[cfg(target_arch = "x86_64")]
pub(crate) fn has_avx2() -> bool {
    std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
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
    o: Vec3,
    d: Vec3,
    tmax: f32,
    any: bool,
) -> Option<(u32, f32)> {
    trace_in::<true>(bvh, prims, o, d, tmax, any)
}

/// `node_hits` eight children at a time, with AVX2's 256-bit registers: the same
/// operations on each child in the same order, so the same mask. The near and far planes
/// are read at byte offsets chosen once a ray (`Planes`), as Embree's node test does.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
fn node_hits8(n: &CwBvhNode, o: Vec3A, inv: Vec3A, planes: &Planes, tmax: f32, oct: u32) -> u32 {
    use std::arch::x86_64::*;
    let scale = n.compute_extent() * inv;
    let origin = (Vec3A::from(n.p) - o) * inv;
    let node = std::ptr::from_ref(n).cast::<u8>();
    // A plane of the eight children (bytes at offset `at`) as distances along the ray.
    macro_rules! plane {
        ($at:expr, $s:expr, $o:expr) => {{
            // SAFETY: `Planes` holds offsets of [u8; 8] fields of CwBvhNode.
            let q = unsafe { _mm_loadl_epi64(node.add($at).cast::<__m128i>()) };
            let q = _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(q));
            _mm256_add_ps(_mm256_mul_ps(q, _mm256_set1_ps($s)), _mm256_set1_ps($o))
        }};
    }
    let nx = plane!(planes.near[0], scale.x, origin.x);
    let fx = plane!(planes.far[0], scale.x, origin.x);
    let ny = plane!(planes.near[1], scale.y, origin.y);
    let fy = plane!(planes.far[1], scale.y, origin.y);
    let nz = plane!(planes.near[2], scale.z, origin.z);
    let fz = plane!(planes.far[2], scale.z, origin.z);
    let t0 = _mm256_max_ps(
        _mm256_max_ps(_mm256_max_ps(nx, ny), nz),
        _mm256_setzero_ps(),
    );
    let t1 = _mm256_min_ps(
        _mm256_min_ps(_mm256_min_ps(fx, fy), fz),
        _mm256_set1_ps(tmax),
    );
    let hit = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_LE_OS>(t0, t1));
    let (child_bits8, bit_index8) = n.get_child_and_index_bits(oct);
    let bytes = |w: u64| _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(w as i64));
    let bits = _mm256_sllv_epi32(bytes(child_bits8), bytes(bit_index8));
    let bits = _mm256_and_si256(bits, hit);
    let x = _mm_or_si128(
        _mm256_castsi256_si128(bits),
        _mm256_extracti128_si256::<1>(bits),
    );
    let x = _mm_or_si128(x, _mm_shuffle_epi32::<0b01_00_11_10>(x));
    let x = _mm_or_si128(x, _mm_shuffle_epi32::<0b10_11_00_01>(x));
    _mm_cvtsi128_si32(x) as u32
}

/// Byte offsets in a `CwBvhNode` of each axis's near and far child planes for a ray whose
/// inverse direction is `inv` (the min planes where the inverse is positive).
#[cfg(target_arch = "x86_64")]
struct Planes {
    near: [usize; 3],
    far: [usize; 3],
}

#[cfg(target_arch = "x86_64")]
impl Planes {
    fn new(inv: Vec3A) -> Planes {
        use std::mem::offset_of;
        let lo = [
            offset_of!(CwBvhNode, child_min_x),
            offset_of!(CwBvhNode, child_min_y),
            offset_of!(CwBvhNode, child_min_z),
        ];
        let hi = [
            offset_of!(CwBvhNode, child_max_x),
            offset_of!(CwBvhNode, child_max_y),
            offset_of!(CwBvhNode, child_max_z),
        ];
        let neg = inv.cmplt(Vec3A::ZERO).bitmask();
        let pick = |a: usize, on_neg: bool| if on_neg { hi[a] } else { lo[a] };
        Planes {
            near: std::array::from_fn(|a| pick(a, neg & (1 << a) != 0)),
            far: std::array::from_fn(|a| pick(a, neg & (1 << a) == 0)),
        }
    }
}

/// Starts loading the inner children of `n` once the ray meets one of them (`mask`'s high
/// byte): the first is read at once, the others after its subtree, and a large tree's
/// nodes are rarely in cache (a 1M-triangle mesh's shadow rays from random points, one
/// thread, alternating: 0.69-0.91 -> 0.87-1.07 Mrays/s, closest hits 0.65-0.75 -> 0.83-0.91;
/// the bunny's, whose tree is in cache, the same).
/// Loading only the children met saved nothing more.
#[inline(always)]
fn prefetch_children(bvh: &CwBvh, n: &CwBvhNode, mask: u32) {
    #[cfg(target_arch = "x86_64")]
    if mask >> 24 != 0 {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let first = bvh.nodes.as_ptr().wrapping_add(n.child_base_idx as usize);
        for c in 0..n.imask.count_ones() as usize {
            let at = first.wrapping_add(c).cast::<i8>();
            // SAFETY: a prefetch reads nothing and faults on no address.
            unsafe {
                _mm_prefetch::<_MM_HINT_T0>(at);
                _mm_prefetch::<_MM_HINT_T0>(at.wrapping_add(79));
            }
        }
    }
}

/// `trace`'s body, inlined into both builds of it with everything it calls; `WIDE` (only
/// from `trace_avx2`) tests nodes with `node_hits8`.
#[inline(always)]
fn trace_in<const WIDE: bool>(
    bvh: &CwBvh,
    prims: &[Primitive],
    o: Vec3,
    d: Vec3,
    tmax: f32,
    any: bool,
) -> Option<(u32, f32)> {
    count_ray();
    let (oa, inv) = (Vec3A::from(o), ray_inverse(Vec3A::from(d)));
    let mut tmax = tmax;
    let mut best = None;
    let mut state = bvh.new_traversal(Vec3A::from(d));
    let mut node: &CwBvhNode;
    #[cfg(target_arch = "x86_64")]
    let planes = Planes::new(inv);
    let hits = |n: &CwBvhNode, tmax: f32, oct: u32| {
        #[cfg(target_arch = "x86_64")]
        let mask = if WIDE {
            // SAFETY: WIDE is only set by `trace_avx2`, which runs where the CPU has AVX2.
            unsafe { node_hits8(n, oa, inv, &planes, tmax, oct) }
        } else {
            node_hits(n, oa, inv, tmax, oct)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let mask = node_hits(n, oa, inv, tmax, oct);
        prefetch_children(bvh, n, mask);
        mask
    };
    'found: {
        obvhs::traverse!(bvh, node, state, hits(node, tmax, state.oct_inv4), {
            let t = hit_primitive(&prims[state.primitive_id as usize], o, d, 0.0);
            if t < tmax {
                tmax = t;
                best = Some((state.primitive_id, t));
                if any {
                    break 'found;
                }
            }
        });
    }
    best
}

/// Closest hit: (primitive index, t).
pub fn closest_hit(scene: &Scene, o: Vec3, d: Vec3) -> Option<(usize, f32)> {
    let bvh = scene.bvh.wide.as_ref()?;
    trace(bvh, &scene.primitives, o, d, f32::INFINITY, false).map(|(i, t)| (i as usize, t))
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
    trace(bvh, &scene.primitives[base..], o, d, tmax, true).is_some()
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

#[cfg(test)]
#[path = "traversal_tests.rs"]
mod tests;
