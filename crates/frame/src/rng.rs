//! Counter-based randomness (docs/design.md section 4), bit-identical to its twin
//! `shaders/shared/rng.wgsl`.

/// PCG's RXS-M-XS output permutation of one LCG step: a bijection on u32.
#[inline(always)]
pub fn pcg_hash(v: u32) -> u32 {
    let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

crate::consts::shared_consts! {
    fn wgsl_rng_consts;
    /// Pass identifiers mixed into the key; spatial iterations add their index.
    PASS_ID_INITIAL_RIS: u32 => "u32" = 1;
    /// Keyed by light-tile entry, not pixel.
    PASS_ID_PRESAMPLE_LIGHTS: u32 => "u32" = 2;
    PASS_ID_TEMPORAL: u32 => "u32" = 3;
    /// Keyed by 8 x 8 pixel block: which light tile the block's RIS draws from.
    PASS_ID_LIGHT_TILE: u32 => "u32" = 4;
    PASS_ID_SPATIAL: u32 => "u32" = 16;
}

/// The per-pixel, per-pass key; each draw then costs one hash.
#[inline(always)]
pub fn rng_key(px: u32, py: u32, frame: u32, pass_id: u32, seed: u32) -> u32 {
    let mut h = pcg_hash(seed);
    h = pcg_hash(h ^ px);
    h = pcg_hash(h ^ py);
    h = pcg_hash(h ^ frame);
    pcg_hash(h ^ pass_id)
}

#[inline(always)]
pub fn rng_u32(key: u32, i: u32) -> u32 {
    pcg_hash(key ^ i.wrapping_mul(0x9E3779B9))
}

/// A float in [0, 1) with 24 random bits.
#[inline(always)]
pub fn rng_f32(key: u32, i: u32) -> f32 {
    (rng_u32(key, i) >> 8) as f32 * (1.0 / 16777216.0)
}

/// True with probability `p` exactly (for an f32 p in [0, 1]): whether a uniform real U in
/// [0, 1) lies below p, with U's binary digits drawn 32 at a time only as far as p's own
/// digits reach. p = m 2^-k with a 24-bit integer m, so U < p exactly when U's first
/// k - 24 bits are 0 and its next 24 bits, as an integer, are below m. The first word is
/// draw `i` of `key`; the rare further ones (only when U starts with 8 or more zero bits
/// and p is that small) come from a key of their own. A 24-bit float compared with p
/// would keep a candidate of weight 1e-8 of the sum with probability 2^-24 instead.
#[inline]
pub fn bernoulli(p: f32, key: u32, i: u32) -> bool {
    let bits = p.to_bits();
    let e = (bits >> 23) & 0xff;
    let m = (bits & 0x7f_ffff) | if e != 0 { 0x80_0000 } else { 0 };
    // p = m 2^-(zeros + 24); p < 1 has e <= 126.
    let zeros = if e != 0 { 126 - e.min(126) } else { 125 };
    let word = rng_u32(key, i);
    // For zeros <= 8 the first word holds U's zeros + 24 leading bits: one comparison.
    let mut below = (word >> (8 - zeros.min(8))) < m;
    if zeros > 8 && p > 0.0 {
        below = bernoulli_tail(m, zeros, word, key, i);
    }
    p >= 1.0 || (p > 0.0 && below)
}

/// U < m 2^-(zeros + 24) for zeros > 8, given U's first word: whole further words of zero
/// bits (at most three: zeros < 126), then 24 bits below m. Further words come from the
/// key `pcg_hash(key ^ i)`, hashed only when needed.
fn bernoulli_tail(m: u32, mut zeros: u32, first: u32, key: u32, i: u32) -> bool {
    let more = || pcg_hash(key ^ i);
    let mut word = first;
    let mut j = 0;
    while zeros >= 32 {
        if word != 0 {
            return false;
        }
        zeros -= 32;
        j += 1;
        word = rng_u32(more(), j);
    }
    if zeros <= 8 {
        return (word >> (8 - zeros)) < m;
    }
    if (word >> (32 - zeros)) != 0 {
        return false;
    }
    let next = rng_u32(more(), j + 1);
    ((word << (zeros - 8)) | (next >> (40 - zeros))) < m
}

/// The streaming reservoir step: whether a new candidate of weight `w` replaces the one
/// kept from candidates of total weight `before` (`sum` = before + w, rounded), which must
/// happen with probability w / sum. The smaller of w / sum and before / sum is the one
/// trialled, since an f32 near 1 cannot hold 1 - 1e-8: a kept candidate of 1e-8 of the
/// weight survives a heavy newcomer with its probability, not with 0.
#[inline]
pub fn replaces(w: f32, before: f32, sum: f32, key: u32, i: u32) -> bool {
    let small = w <= before;
    let b = bernoulli(if small { w } else { before } / sum, key, i);
    b == small
}

/// How `r % n` spreads a uniform 32-bit r over n buckets: (floor(2^32 / n) as an f32, and
/// 2^32 mod n, the number of buckets that get one value more).
#[inline]
pub fn bucket_counts(n: u32) -> (f32, u32) {
    let n = n.max(1);
    let mut q = (u32::MAX / n) as f32;
    let mut rem = (u32::MAX % n).wrapping_add(1);
    if rem == n {
        q += 1.0;
        rem = 0;
    }
    (q, rem)
}

/// The probability that `r % n` is `l` for a uniform 32-bit r: floor(2^32 / n) / 2^32, or
/// one 2^-32 more for the first 2^32 mod n values of l.
#[inline]
pub fn bucket_pmf(l: u32, n: u32) -> f32 {
    let (q, rem) = bucket_counts(n);
    counts_pmf(l, q, rem)
}

/// The same from `bucket_counts` (which the frame uniforms carry).
#[inline]
pub fn counts_pmf(l: u32, q: f32, rem: u32) -> f32 {
    (q + if l < rem { 1.0 } else { 0.0 }) * (1.0 / 4294967296.0)
}

/// The high 32 bits of the 64-bit product a b (WGSL has no 64-bit integers: its twin
/// multiplies 16-bit halves).
#[inline(always)]
pub fn mul_hi(a: u32, b: u32) -> u32 {
    ((a as u64 * b as u64) >> 32) as u32
}

/// The magic number and shift of [`remainder_by`] for divisor d (libdivide's branch-free
/// unsigned 32-bit division, Granlund and Montgomery 1994): for d = 2^k, magic 0 and
/// shift k - 1; otherwise magic = 2^(32 + k + 1) / d + 1 - 2^32 (rounded as libdivide
/// does) and shift k, with k = floor(log2 d). d = 0 and 1 give (0, 0) (a remainder of 0).
pub fn divisor_magic(d: u32) -> (u32, u32) {
    if d <= 1 {
        return (0, 0);
    }
    let k = 31 - d.leading_zeros();
    if d.is_power_of_two() {
        return (0, k - 1);
    }
    let wide = (1u64 << k) << 32;
    let (m, rem) = ((wide / d as u64) as u32, (wide % d as u64) as u32);
    let twice = rem.wrapping_add(rem);
    let m = m
        .wrapping_add(m)
        .wrapping_add((twice >= d || twice < rem) as u32);
    (m.wrapping_add(1), k)
}

/// r mod d, exact for every r, from d's [`divisor_magic`]: a multiplication and shifts
/// instead of an integer division, which a SIMD back end such as lavapipe does lane by
/// lane.
#[inline(always)]
pub fn remainder_by(r: u32, d: u32, magic: u32, shift: u32) -> u32 {
    let q = mul_hi(magic, r);
    let t = ((r - q) >> 1) + q;
    let quotient = if d <= 1 { r } else { t >> shift };
    r.wrapping_sub(quotient.wrapping_mul(d))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `remainder_by` is `%` for every divisor up to 2,000, powers of two and their
    /// neighbours, the largest ones, at the edges and on pseudo-random dividends.
    #[test]
    fn remainder_by_is_the_remainder() {
        let mut r = 12345u32;
        let powers = (1..32).flat_map(|k| [(1u32 << k) - 1, 1 << k, (1 << k) + 1]);
        for d in (1..2000)
            .chain(powers)
            .chain([4095, 65537, u32::MAX - 1, u32::MAX])
        {
            let (magic, shift) = divisor_magic(d);
            let check = |v: u32| {
                assert_eq!(remainder_by(v, d, magic, shift), v % d, "{v} % {d}");
            };
            for v in [
                0,
                1,
                d - 1,
                d,
                d.wrapping_add(1),
                u32::MAX,
                u32::MAX - 1,
                u32::MAX - d,
            ] {
                check(v);
            }
            for _ in 0..200 {
                r = pcg_hash(r);
                check(r);
            }
        }
    }

    #[test]
    fn pcg_hash_is_a_bijection_on_a_sample_and_floats_stay_below_one() {
        let mut seen = std::collections::HashSet::new();
        for v in 0..100_000u32 {
            assert!(seen.insert(pcg_hash(v.wrapping_mul(2_654_435_761))));
        }
        let key = rng_key(3, 4, 5, PASS_ID_SPATIAL, 6);
        let mut mean = 0.0f64;
        for i in 0..100_000 {
            let u = rng_f32(key, i);
            assert!((0.0..1.0).contains(&u));
            mean += u as f64 / 100_000.0;
        }
        assert!((mean - 0.5).abs() < 0.005, "mean {mean}");
        // u32::MAX >> 8 is the largest draw: 1 - 2^-24, not 1.
        assert!(((u32::MAX >> 8) as f32 * (1.0 / 16777216.0)) < 1.0);
    }

    /// U < p decided exactly from U's first 64 bits (enough for p >= 2^-40): compare the
    /// integer U64 with p 2^64, which is m 2^(64 - k).
    fn exact_below(p: f32, key: u32, i: u32) -> Option<bool> {
        let bits = p.to_bits();
        let e = (bits >> 23) & 0xff;
        let (m, k) = ((bits & 0x7f_ffff) | 0x80_0000, 150 - e);
        if k > 64 {
            return None;
        }
        let more = pcg_hash(key ^ i);
        let (w0, w1) = (rng_u32(key, i) as u128, rng_u32(more, 1) as u128);
        let u = (w0 << 32) | w1;
        let bound = (m as u128) << (64 - k);
        Some(u < bound)
    }

    /// The Bernoulli draw agrees with the exact comparison U < p for every p down to
    /// 2^-40 (and the 24-bit comparison it replaces does not), and its frequency is p.
    #[test]
    fn bernoulli_is_an_exact_comparison_with_p() {
        let key = rng_key(7, 7, 7, 7, 7);
        let mut checked = 0;
        for t in 0..4000u32 {
            // p from 1 down to 2^-40, log-uniform, and words that start with zeros.
            let p = 2f32.powf(-40.0 * rng_f32(key, 2 * t));
            for i in [t, t + 100_000] {
                let Some(exact) = exact_below(p, key, i) else {
                    continue;
                };
                assert_eq!(bernoulli(p, key, i), exact, "p = {p:e}, draw {i}");
                checked += 1;
            }
        }
        assert!(checked > 7000);
        // A forced first word of 0 (U below 2^-32) must still compare the next word.
        let mut found = false;
        for i in 0..u32::MAX {
            if rng_u32(key, i) >> 20 == 0 {
                let p = 2f32.powi(-12) * 1.5;
                assert_eq!(bernoulli(p, key, i), exact_below(p, key, i).unwrap());
                found = true;
                break;
            }
        }
        assert!(found);
        // The 24-bit rule it replaces fails the same check: a first word below 2^8 makes
        // u = 0 < p for every p, though U < 1e-9 only for a word of 4 or less.
        let old = |p: f32, i: u32| ((rng_u32(key, i) >> 8) as f32 * (1.0 / 16777216.0)) < p;
        let i = (0..u32::MAX)
            .find(|&i| (5..256).contains(&rng_u32(key, i)))
            .unwrap();
        assert!(old(1e-9, i) && !bernoulli(1e-9, key, i));
        assert_eq!(exact_below(1e-9, key, i), Some(false));
        // The frequency test: p = 0.3, 1e-3, and the 24-bit rule's failure at 1e-8 shown
        // by its own arithmetic: u = k 2^-24 < 1e-8 holds for k = 0, probability 6e-8.
        for p in [0.3f32, 1e-3] {
            let n = 400_000;
            let hits = (0..n).filter(|&i| bernoulli(p, key, i)).count() as f64;
            let sd = (n as f64 * p as f64 * (1.0 - p as f64)).sqrt();
            assert!(
                (hits - n as f64 * p as f64).abs() < 5.0 * sd,
                "p = {p}: {hits} of {n}"
            );
        }
        assert!(!bernoulli(0.0, key, 0) && bernoulli(1.0, key, 0));
    }

    #[test]
    fn bucket_probabilities_of_r_mod_n_sum_to_one_and_are_exact() {
        for n in [1u32, 2, 3, 7, 4096, 1_000_000, 16_777_216, u32::MAX] {
            let q = (1u64 << 32) / n as u64;
            let rem = (1u64 << 32) % n as u64;
            for l in [0, rem.saturating_sub(1) as u32, rem as u32, n - 1] {
                if l >= n {
                    continue;
                }
                let exact = (q + u64::from(u64::from(l) < rem)) as f64 / 4294967296.0;
                let got = bucket_pmf(l, n) as f64;
                assert!(
                    (got - exact).abs() <= 1e-7 * exact,
                    "n {n} l {l}: {got} vs {exact}"
                );
            }
        }
        assert_eq!(bucket_pmf(0, 1), 1.0);
    }
}
