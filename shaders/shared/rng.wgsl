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

// The high 32 bits of a b, from 16-bit halves.
fn mul_hi(a: u32, b: u32) -> u32 {
    let a0 = a & 0xffffu;
    let a1 = a >> 16u;
    let b0 = b & 0xffffu;
    let b1 = b >> 16u;
    let mid = ((a0 * b0) >> 16u) + ((a1 * b0) & 0xffffu) + a0 * b1;
    return a1 * b1 + ((a1 * b0) >> 16u) + (mid >> 16u);
}

// r mod d from d's magic and shift (restir_frame::rng::divisor_magic): lavapipe divides
// integers lane by lane.
fn remainder_by(r: u32, d: u32, magic: u32, shift: u32) -> u32 {
    let q = mul_hi(magic, r);
    let t = ((r - q) >> 1u) + q;
    let quotient = select(t >> shift, r, d <= 1u);
    return r - quotient * d;
}

// True with probability p exactly: a uniform real U below p, its bits drawn 32 at a time
// only as far as p's own digits reach (restir_frame::rng::bernoulli has the argument).
// p = m 2^-(zeros + 24): for zeros <= 8 the first word decides in one comparison.
fn bernoulli(p: f32, key: u32, i: u32) -> bool {
    let bits = bitcast<u32>(p);
    let e = (bits >> 23u) & 0xffu;
    let m = (bits & 0x7fffffu) | select(0u, 0x800000u, e != 0u);
    let zeros = select(125u, 126u - min(e, 126u), e != 0u);
    let word = rng_u32(key, i);
    var below = (word >> (8u - min(zeros, 8u))) < m;
    if zeros > 8u && p > 0.0 {
        below = bernoulli_tail(m, zeros, word, key, i);
    }
    return p >= 1.0 || (p > 0.0 && below);
}

// U < m 2^-(zeros + 24) for zeros > 8, given U's first word: its leading zeros must be
// zero bits of U (whole further words of them at most three times: zeros < 126), then
// 24 bits below m. Unrolled, not a loop: lavapipe ends an invocation after 65535 loop
// iterations in all. Further words come from the key pcg_hash(key ^ i).
fn bernoulli_tail(m: u32, zeros_in: u32, first: u32, key: u32, i: u32) -> bool {
    var zeros = zeros_in;
    var word = first;
    var j = 0u;
    if zeros >= 32u {
        if word != 0u {
            return false;
        }
        zeros -= 32u;
        j = 1u;
        word = rng_u32(pcg_hash(key ^ i), 1u);
    }
    if zeros >= 32u {
        if word != 0u {
            return false;
        }
        zeros -= 32u;
        j = 2u;
        word = rng_u32(pcg_hash(key ^ i), 2u);
    }
    if zeros >= 32u {
        if word != 0u {
            return false;
        }
        zeros -= 32u;
        j = 3u;
        word = rng_u32(pcg_hash(key ^ i), 3u);
    }
    if zeros <= 8u {
        return (word >> (8u - zeros)) < m;
    }
    if (word >> (32u - zeros)) != 0u {
        return false;
    }
    let next = rng_u32(pcg_hash(key ^ i), j + 1u);
    return ((word << (zeros - 8u)) | (next >> (40u - zeros))) < m;
}

// The streaming reservoir step: whether a candidate of weight w replaces the one kept from
// candidates of total weight `before` (sum = before + w), with probability w / sum; the
// smaller of w / sum and before / sum is trialled (restir_frame::rng::replaces).
fn replaces(w: f32, before: f32, sum: f32, key: u32, i: u32) -> bool {
    let small = w <= before;
    let b = bernoulli(select(before, w, small) / sum, key, i);
    return b == small;
}
