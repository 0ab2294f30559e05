//! `point_ris`'s selection among the lights, in AVX2 lanes where the CPU has them, to the
//! same bits: the weights and trial probabilities are IEEE operations lane by lane, the
//! running sum is added in light order as before, and each light's trial is `bernoulli`'s
//! first comparison in a lane (its rare further words, for probabilities below 2^-32,
//! drawn by the scalar code). A twin-only speed-up: no shader file twins this one.

use restir_frame::rng::replaces;
use restir_frame::NO_LIGHT;

/// Lights 0..n with targets `ph`, candidate counts `counts` and source pmfs `pmf`, out of
/// `m` candidates.
pub struct Lights<'a> {
    pub ph: &'a [f32; 16],
    pub counts: &'a [u32; 16],
    pub pmf: &'a [f32; 16],
    pub m: f32,
    pub n: usize,
}

/// Weights w_l = n_l (p_l / (m pmf_l)) summed in light order, light l kept by
/// `replaces(w_l, before, sum, key, 3 l + 2)`. Returns the last light kept (or
/// `NO_LIGHT`), its target and the sum.
pub fn select(lights: &Lights, key: u32) -> (u32, f32, f32) {
    #[cfg(target_arch = "x86_64")]
    if crate::fast::on(crate::fast::Path::RisSelect) {
        // SAFETY: the CPU has AVX2 and FMA (checked above).
        return unsafe { select_avx2(lights, key) };
    }
    select_scalar(lights, key)
}

/// `select` one light at a time.
pub fn select_scalar(lights: &Lights, key: u32) -> (u32, f32, f32) {
    let Lights {
        ph,
        counts,
        pmf,
        m,
        n,
    } = *lights;
    let (mut w_sum, mut y, mut p_sel) = (0.0f32, NO_LIGHT, 0.0f32);
    for l in 0..n {
        let w = counts[l] as f32 * (ph[l] / (m * pmf[l]));
        let before = w_sum;
        w_sum += w;
        if w > 0.0 && replaces(w, before, w_sum, key, 3 * l as u32 + 2) {
            y = l as u32;
            p_sel = ph[l];
        }
    }
    (y, p_sel, w_sum)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn select_avx2(lights: &Lights, key: u32) -> (u32, f32, f32) {
    let Lights {
        ph,
        counts,
        pmf,
        m,
        n,
    } = *lights;
    use std::arch::x86_64::*;
    // SAFETY (loads and stores): 8 h + 8 <= 16 elements of each array.
    let ld = |a: &[f32; 16], h: usize| unsafe { _mm256_loadu_ps(a.as_ptr().add(8 * h)) };
    let halves = n.div_ceil(8);
    let mut w = [0f32; 16];
    for h in 0..halves {
        let c = unsafe { _mm256_loadu_si256(counts.as_ptr().add(8 * h).cast()) };
        let q = _mm256_div_ps(ld(ph, h), _mm256_mul_ps(_mm256_set1_ps(m), ld(pmf, h)));
        let wh = _mm256_mul_ps(_mm256_cvtepi32_ps(c), q);
        unsafe { _mm256_storeu_ps(w.as_mut_ptr().add(8 * h), wh) };
    }
    let (mut before, mut sum, mut s) = ([0f32; 16], [0f32; 16], 0.0f32);
    for l in 0..n {
        before[l] = s;
        s += w[l];
        sum[l] = s;
    }
    let (mut kept, mut tail) = (0u32, 0u32);
    let si = |v: u32| _mm256_set1_epi32(v as i32);
    let flip = |v: __m256i| _mm256_xor_si256(v, si(0x8000_0000));
    for h in 0..halves {
        let (wh, bh) = (ld(&w, h), ld(&before, h));
        // replaces: the smaller of w / sum and before / sum is trialled.
        let small = _mm256_cmp_ps::<_CMP_LE_OQ>(wh, bh);
        let p = _mm256_div_ps(_mm256_blendv_ps(bh, wh, small), ld(&sum, h));
        // bernoulli(p, key, 3 l + 2): p = mant 2^-(zeros + 24).
        let bits = _mm256_castps_si256(p);
        let e = _mm256_and_si256(_mm256_srli_epi32::<23>(bits), si(0xff));
        let normal = _mm256_xor_si256(_mm256_cmpeq_epi32(e, si(0)), si(u32::MAX));
        let mant = _mm256_or_si256(
            _mm256_and_si256(bits, si(0x7f_ffff)),
            _mm256_and_si256(normal, si(0x80_0000)),
        );
        let zeros = _mm256_blendv_epi8(
            si(125),
            _mm256_sub_epi32(si(126), _mm256_min_epu32(e, si(126))),
            normal,
        );
        let l = _mm256_add_epi32(si(8 * h as u32), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
        let draw = _mm256_add_epi32(_mm256_mullo_epi32(l, si(3)), si(2));
        let word = crate::lights::rng_u32_8(key, draw);
        let shift = _mm256_sub_epi32(si(8), _mm256_min_epu32(zeros, si(8)));
        let below = _mm256_cmpgt_epi32(flip(mant), flip(_mm256_srlv_epi32(word, shift)));
        let zero = _mm256_setzero_ps();
        let positive = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(p, zero));
        let one = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GE_OQ>(p, _mm256_set1_ps(1.0)));
        let b = _mm256_or_si256(one, _mm256_and_si256(positive, below));
        let same = _mm256_xor_si256(
            _mm256_xor_si256(b, _mm256_castps_si256(small)),
            si(u32::MAX),
        );
        let lit = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(wh, zero));
        let mask = |v: __m256i| (_mm256_movemask_ps(_mm256_castsi256_ps(v)) as u32) << (8 * h);
        kept |= mask(_mm256_and_si256(lit, same));
        // Lanes whose trial needs bernoulli's further words.
        let deep = _mm256_and_si256(_mm256_cmpgt_epi32(zeros, si(8)), positive);
        tail |= mask(_mm256_and_si256(lit, deep));
    }
    let lanes = if n >= 32 { u32::MAX } else { (1u32 << n) - 1 };
    let kept = settle_deep_trials(kept & lanes, tail & lanes, (&w, &before, &sum), key);
    if kept == 0 {
        return (NO_LIGHT, 0.0, s);
    }
    let y = 31 - kept.leading_zeros();
    (y, ph[y as usize], s)
}

/// The lights whose trial the 8 lanes could not settle (`tail`: bernoulli needs its
/// further words) trialled one by one with `replaces`, the plain path.
#[cfg(target_arch = "x86_64")]
fn settle_deep_trials(
    mut kept: u32,
    mut tail: u32,
    (w, before, sum): (&[f32; 16], &[f32; 16], &[f32; 16]),
    key: u32,
) -> u32 {
    while tail != 0 {
        let l = tail.trailing_zeros() as usize;
        tail &= tail - 1;
        kept &= !(1 << l);
        if replaces(w[l], before[l], sum[l], key, 3 * l as u32 + 2) {
            kept |= 1 << l;
        }
    }
    kept
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use restir_frame::rng::{rng_f32, rng_u32};

    /// The lanes select what the scalar loop selects, to the bits of the target and the
    /// sum: 1 to 16 lights, lights never drawn, targets of 0, tiny ones whose trials need
    /// `bernoulli`'s further words, and huge ones.
    #[test]
    fn wide_selection_is_the_scalar_one() {
        if !crate::fast::has_avx2() {
            eprintln!("no AVX2 here: the scalar selection is used, nothing to compare");
            return;
        }
        let (mut deep, mut kept) = (0, 0);
        for i in 0..200_000u32 {
            let f = |k: u32| rng_f32(i, k);
            let n = 1 + (rng_u32(i, 0) % 16) as usize;
            let scale = [1.0, 1e-12, 1e-30, 1e30][(rng_u32(i, 1) % 4) as usize];
            let ph: [f32; 16] = std::array::from_fn(|l| match rng_u32(i, 2 + l as u32) % 5 {
                0 => 0.0,
                1 => f(40 + l as u32) * scale,
                _ => f(40 + l as u32) * 10.0,
            });
            let counts = std::array::from_fn(|l| rng_u32(i, 20 + l as u32) % 9);
            let pmf = std::array::from_fn(|l| if l < n { 0.02 + f(60 + l as u32) } else { 1.0 });
            let (m, key) = (1.0 + (rng_u32(i, 80) % 64) as f32, rng_u32(i, 81));
            let (ph, counts, pmf) = (&ph, &counts, &pmf);
            let lights = Lights {
                ph,
                counts,
                pmf,
                m,
                n,
            };
            let (wide, want) = (select(&lights, key), select_scalar(&lights, key));
            let bits = |r: (u32, f32, f32)| (r.0, r.1.to_bits(), r.2.to_bits());
            assert_eq!(bits(wide), bits(want), "case {i}: {n} lights");
            kept += (want.0 != NO_LIGHT) as u32;
            // A trial below 2^-32 (or p = 0 from underflow) somewhere: the tail's lanes.
            deep += (scale < 1e-10 && want.2 > 0.0) as u32;
        }
        assert!(kept > 150_000 && deep > 20_000, "kept {kept}, deep {deep}");
    }
}
