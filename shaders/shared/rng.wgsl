// Counter-based randomness (docs/design.md section 4). Twin: crates/frame/src/rng.rs;
// the PASS_ID constants are generated from it.

fn pcg_hash(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

fn rng_key(px: u32, py: u32, frame_index: u32, pass_id: u32, seed: u32) -> u32 {
    var h = pcg_hash(seed);
    h = pcg_hash(h ^ px);
    h = pcg_hash(h ^ py);
    h = pcg_hash(h ^ frame_index);
    return pcg_hash(h ^ pass_id);
}

fn rng_u32(key: u32, i: u32) -> u32 {
    return pcg_hash(key ^ (i * 0x9E3779B9u));
}

fn rng_f32(key: u32, i: u32) -> f32 {
    return f32(rng_u32(key, i) >> 8u) * (1.0 / 16777216.0);
}
