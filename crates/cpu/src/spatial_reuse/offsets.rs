//! `neighbor_offset` four draws at a time in AVX2 lanes, bit for bit the same offsets: the
//! twin's spatial pass spent 8% of an unbiased frame on its neighbours' offsets (perf),
//! five libm `sincosf` calls a pixel among them; with the lanes it took 0.92x the time.
//!
//! The sine and cosine are glibc's `sincosf` method (the one `f32::sin` and `f32::cos`
//! call on this platform): the angle in f64, reduced by the nearest multiple of pi/2, then
//! one polynomial pair in f64, rounded to f32. Every angle the offsets can draw is
//! 2 pi k / 2^24 for k < 2^24 (`rng_f32` has 24 bits), and for each of them these lanes
//! give libm's two floats exactly: `wide_sin_cos_is_libms_for_every_angle` checks all
//! 16,777,216. The rest (hashes, square root, products, floor) are the scalar operations
//! lane by lane, which IEEE rounding makes the same.

use super::neighbor_offset;
use std::cell::Cell;

/// The last four draws computed on this thread: a pixel asks for its draws 0, 1, 2, ... in
/// turn, and each four come from one vector computation.
#[derive(Clone, Copy)]
struct Four {
    key: u32,
    first: u32,
    radius: u32,
    d: [(i32, i32); 4],
}

thread_local! {
    static LAST: Cell<Four> = const {
        Cell::new(Four { key: 0, first: u32::MAX, radius: 0, d: [(0, 0); 4] })
    };
}

/// `neighbor_offset(key, k, radius)`, from the AVX2 lanes where the CPU has them and the
/// radius keeps every product far inside i32 (the lanes' float-to-int conversion differs
/// from Rust's saturating cast only outside it).
pub fn neighbor_offset_wide(key: u32, k: u32, radius: f32) -> (i32, i32) {
    #[cfg(target_arch = "x86_64")]
    if crate::fast::on(crate::fast::Path::SpatialOffsets) && radius.abs() < (1 << 20) as f32 {
        let first = k & !3;
        return LAST.with(|last| {
            let mut f = last.get();
            if (f.key, f.first, f.radius) != (key, first, radius.to_bits()) {
                // SAFETY: the CPU has AVX2 and FMA (checked above).
                let d = unsafe { offsets4(key, first, radius) };
                f = Four {
                    key,
                    first,
                    radius: radius.to_bits(),
                    d,
                };
                last.set(f);
            }
            f.d[(k & 3) as usize]
        });
    }
    neighbor_offset(key, k, radius)
}

/// Draws 0..8 of `neighbor_offset(key, k, radius)`, from the lanes where
/// `neighbor_offset_wide` would take them.
pub fn first_offsets(key: u32, radius: f32) -> [(i32, i32); 8] {
    #[cfg(target_arch = "x86_64")]
    if crate::fast::on(crate::fast::Path::SpatialOffsets) && radius.abs() < (1 << 20) as f32 {
        // SAFETY: the CPU has AVX2 and FMA (checked above).
        let (a, b) = unsafe { (offsets4(key, 0, radius), offsets4(key, 4, radius)) };
        return std::array::from_fn(|k| if k < 4 { a[k] } else { b[k - 4] });
    }
    std::array::from_fn(|k| neighbor_offset(key, k as u32, radius))
}

/// glibc's `sincosf` constants (its `__sincosf_table[0]`), by their bits: the cosine
/// polynomial c0..c4, the sine's s1..s3, pi/2 and 2/pi.
#[cfg(target_arch = "x86_64")]
mod coef {
    const fn f(bits: u64) -> f64 {
        f64::from_bits(bits)
    }
    pub const C: [f64; 5] = [
        f(0x3ff0000000000000),
        f(0xbfdffffffd0c621c),
        f(0x3fa55553e1068f19),
        f(0xbf56c087e89a359d),
        f(0x3ef99343027bf8c3),
    ];
    pub const S: [f64; 3] = [
        f(0xbfc555545995a603),
        f(0x3f81107605230bc4),
        f(0xbf2994eb3774cf24),
    ];
    pub const HPI: f64 = f(0x3ff921fb54442d18);
    /// 2 / pi, times 2^24: the quadrant lands in the bits above 24 of the truncated product.
    pub const HPI_INV_2_24: f64 = f(0x4164_5f30_6dc9_c883);
}

/// (sin, cos) of four f32 angles in [0, 120), as libm's `sincosf` gives them.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn sin_cos4(
    theta: std::arch::x86_64::__m128,
) -> (std::arch::x86_64::__m128, std::arch::x86_64::__m128) {
    use coef::*;
    use std::arch::x86_64::*;
    let x = _mm256_cvtps_pd(theta);
    // The quadrant n: ((i32)(x * 2^24 * 2/pi) + 2^23) >> 24, as glibc rounds it.
    let t = _mm256_cvttpd_epi32(_mm256_mul_pd(x, _mm256_set1_pd(HPI_INV_2_24)));
    let n = _mm_srai_epi32::<24>(_mm_add_epi32(t, _mm_set1_epi32(0x80_0000)));
    let xr = _mm256_fnmadd_pd(_mm256_cvtepi32_pd(n), _mm256_set1_pd(HPI), x);
    // Sign bit of each f64 lane from bit 1 of an i32 lane.
    let bit1 = |v: __m128i| {
        _mm256_slli_epi64::<62>(_mm256_and_si256(
            _mm256_cvtepi32_epi64(v),
            _mm256_set1_epi64x(2),
        ))
    };
    // The sine's sign is negative in quadrants 1 and 2, the cosine's in 2 and 3.
    let xs = _mm256_xor_pd(
        xr,
        _mm256_castsi256_pd(bit1(_mm_add_epi32(n, _mm_set1_epi32(1)))),
    );
    let x2 = _mm256_mul_pd(xr, xr);
    let x4 = _mm256_mul_pd(x2, x2);
    let x3 = _mm256_mul_pd(x2, xs);
    let c = |i: usize| _mm256_set1_pd(C[i]);
    let s = |i: usize| _mm256_set1_pd(S[i]);
    let c2 = _mm256_fmadd_pd(x2, c(4), c(3));
    let s1 = _mm256_fmadd_pd(x2, s(2), s(1));
    let c1 = _mm256_fmadd_pd(x2, c(1), c(0));
    let x5 = _mm256_mul_pd(x3, x2);
    let x6 = _mm256_mul_pd(x4, x2);
    let sp = _mm256_fmadd_pd(x3, s(0), xs);
    let cp = _mm256_fmadd_pd(x4, c(2), c1);
    let sv = _mm256_fmadd_pd(x5, s1, sp);
    let cv = _mm256_xor_pd(_mm256_fmadd_pd(x6, c2, cp), _mm256_castsi256_pd(bit1(n)));
    // Odd quadrants swap the two polynomials.
    let odd = _mm256_castsi256_pd(_mm256_cmpeq_epi64(
        _mm256_cvtepi32_epi64(_mm_and_si128(n, _mm_set1_epi32(1))),
        _mm256_set1_epi64x(1),
    ));
    let sin = _mm256_blendv_pd(sv, cv, odd);
    let cos = _mm256_blendv_pd(cv, sv, odd);
    (_mm256_cvtpd_ps(sin), _mm256_cvtpd_ps(cos))
}

/// Draws first..first + 4 of `neighbor_offset`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn offsets4(key: u32, first: u32, radius: f32) -> [(i32, i32); 4] {
    use std::arch::x86_64::*;
    // rng_u32(key, i) for i = 2k (radius, low lanes) and 2k + 1 (angle, high lanes).
    let k = _mm256_add_epi32(
        _mm256_set1_epi32(2 * first as i32),
        _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7),
    );
    let mul = |a: __m256i, b: u32| _mm256_mullo_epi32(a, _mm256_set1_epi32(b as i32));
    let v = _mm256_xor_si256(_mm256_set1_epi32(key as i32), mul(k, 0x9E37_79B9));
    // pcg_hash, lane by lane.
    let state = _mm256_add_epi32(
        mul(v, 747_796_405),
        _mm256_set1_epi32(2_891_336_453u32 as i32),
    );
    let shift = _mm256_add_epi32(_mm256_srli_epi32::<28>(state), _mm256_set1_epi32(4));
    let word = mul(
        _mm256_xor_si256(_mm256_srlv_epi32(state, shift), state),
        277_803_737,
    );
    let h = _mm256_xor_si256(_mm256_srli_epi32::<22>(word), word);
    let u = _mm256_mul_ps(
        _mm256_cvtepi32_ps(_mm256_srli_epi32::<8>(h)),
        _mm256_set1_ps(1.0 / 16_777_216.0),
    );
    let r = _mm_mul_ps(_mm_set1_ps(radius), _mm_sqrt_ps(_mm256_castps256_ps128(u)));
    let theta = _mm_mul_ps(
        _mm_set1_ps(2.0 * std::f32::consts::PI),
        _mm256_extractf128_ps::<1>(u),
    );
    let (sin, cos) = sin_cos4(theta);
    let half = _mm_set1_ps(0.5);
    let at = |t: __m128| _mm_cvttps_epi32(_mm_floor_ps(_mm_add_ps(_mm_mul_ps(r, t), half)));
    let (mut dx, mut dy) = ([0i32; 4], [0i32; 4]);
    // SAFETY: each store writes 16 bytes into a [i32; 4].
    unsafe {
        _mm_storeu_si128(dx.as_mut_ptr().cast(), at(cos));
        _mm_storeu_si128(dy.as_mut_ptr().cast(), at(sin));
    }
    std::array::from_fn(|i| (dx[i], dy[i]))
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    #[test]
    fn wide_sin_cos_is_libms_for_every_angle() {
        if !crate::fast::has_avx2() {
            eprintln!("no AVX2 here: the scalar offsets are used, nothing to compare");
            return;
        }
        use std::arch::x86_64::*;
        let mut differ = 0;
        for k in (0u32..1 << 24).step_by(4) {
            let theta: [f32; 4] = std::array::from_fn(|i| {
                2.0 * std::f32::consts::PI * ((k + i as u32) as f32 * (1.0 / 16_777_216.0))
            });
            let (mut s, mut c) = ([0f32; 4], [0f32; 4]);
            // SAFETY: AVX2 checked above; the stores write 16 bytes into [f32; 4].
            unsafe {
                let (sv, cv) = sin_cos4(_mm_loadu_ps(theta.as_ptr()));
                _mm_storeu_ps(s.as_mut_ptr(), sv);
                _mm_storeu_ps(c.as_mut_ptr(), cv);
            }
            for i in 0..4 {
                let t = std::hint::black_box(theta[i]);
                if s[i].to_bits() != t.sin().to_bits() || c[i].to_bits() != t.cos().to_bits() {
                    differ += 1;
                }
            }
        }
        assert_eq!(differ, 0, "angles whose sine or cosine differ from libm's");
    }

    #[test]
    fn wide_offsets_are_the_scalar_ones() {
        for key in (0..2000u32).map(|i| restir_frame::rng::pcg_hash(i)) {
            for radius in [0.0, 1.0, 6.0, 30.0, 30.5, 1000.0, 1e6, 2e6, f32::INFINITY] {
                let first = first_offsets(key, radius);
                for k in 0..13 {
                    if k < 8 {
                        assert_eq!(first[k as usize], neighbor_offset(key, k, radius));
                    }
                    assert_eq!(
                        neighbor_offset_wide(key, k, radius),
                        neighbor_offset(key, k, radius),
                        "key {key}, draw {k}, radius {radius}"
                    );
                }
            }
        }
    }
}
