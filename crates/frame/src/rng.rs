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

#[cfg(test)]
mod tests {
    use super::*;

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
}
