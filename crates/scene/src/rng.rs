//! Counter-based randomness (DESIGN.md section 4), bit-identical to `shaders/shared/common.wgsl`.

/// PCG's RXS-M-XS output permutation of one LCG step: a bijection on u32.
#[inline(always)]
pub fn pcg_hash(v: u32) -> u32 {
    let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

/// Pass identifiers mixed into the key; spatial iterations add their index.
pub const PASS_ID_INITIAL_RIS: u32 = 1;
/// Keyed by light-tile entry, not pixel.
pub const PASS_ID_PRESAMPLE_LIGHTS: u32 = 2;
pub const PASS_ID_TEMPORAL: u32 = 3;
/// Keyed by 8 x 8 pixel block: which light tile the block's RIS draws from.
pub const PASS_ID_LIGHT_TILE: u32 = 4;
pub const PASS_ID_SPATIAL: u32 = 16;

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
