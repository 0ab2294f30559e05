//! The AVX2 build's node test (`trace_avx2`): `node_hits` for eight children at once.

use glam::Vec3A;
use obvhs::cwbvh::node::CwBvhNode;

/// `node_hits` eight children at a time, with AVX2's 256-bit registers: the same
/// operations on each child in the same order, so the same mask. The near and far planes
/// are read at byte offsets chosen once a ray (`Planes`), as Embree's node test does.
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
pub(super) fn node_hits8(
    n: &CwBvhNode,
    o: Vec3A,
    inv: Vec3A,
    planes: &Planes,
    tmax: f32,
    oct: u32,
) -> u32 {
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
pub(super) struct Planes {
    near: [usize; 3],
    far: [usize; 3],
}

impl Planes {
    pub(super) fn new(inv: Vec3A) -> Planes {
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
