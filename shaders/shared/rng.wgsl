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

// True with probability p exactly: a uniform real U below p, its bits drawn 32 at a time
// only as far as p's own digits reach (restir_frame::rng::bernoulli has the argument).
fn bernoulli(p: f32, key: u32, i: u32) -> bool {
    if !(p > 0.0) {
        return false;
    }
    if p >= 1.0 {
        return true;
    }
    let bits = bitcast<u32>(p);
    let e = (bits >> 23u) & 0xffu;
    var m = bits & 0x7fffffu;
    var k = 149u;
    if e != 0u {
        m = m | 0x800000u;
        k = 150u - e;
    }
    var zeros = k - 24u;
    let more = pcg_hash(key ^ i);
    var j = 0u;
    var word = rng_u32(key, i);
    // Whole words of leading zeros: at most three (zeros < 126). Unrolled, not a loop:
    // lavapipe ends an invocation after 65535 loop iterations in all, and RIS calls this
    // once a candidate.
    if zeros >= 32u {
        if word != 0u {
            return false;
        }
        zeros -= 32u;
        j = 1u;
        word = rng_u32(more, 1u);
    }
    if zeros >= 32u {
        if word != 0u {
            return false;
        }
        zeros -= 32u;
        j = 2u;
        word = rng_u32(more, 2u);
    }
    if zeros >= 32u {
        if word != 0u {
            return false;
        }
        zeros -= 32u;
        j = 3u;
        word = rng_u32(more, 3u);
    }
    if zeros > 0u && (word >> (32u - zeros)) != 0u {
        return false;
    }
    let avail = 32u - zeros;
    var low: u32;
    if avail >= 24u {
        low = (word >> (avail - 24u)) & 0xffffffu;
    } else {
        j += 1u;
        let next = rng_u32(more, j);
        low = ((word << (24u - avail)) | (next >> (8u + avail))) & 0xffffffu;
    }
    return low < m;
}

// The streaming reservoir step: whether a candidate of weight w replaces the one kept from
// candidates of total weight `before` (sum = before + w), with probability w / sum; the
// smaller of w / sum and before / sum is trialled (restir_frame::rng::replaces).
fn replaces(w: f32, before: f32, sum: f32, key: u32, i: u32) -> bool {
    if w <= before {
        return bernoulli(w / sum, key, i);
    }
    return !bernoulli(before / sum, key, i);
}

// The probability that r % n is l for a uniform 32-bit r.
fn bucket_pmf(l: u32, n: u32) -> f32 {
    let r0 = 0xffffffffu % n;
    var q = f32(0xffffffffu / n);
    var rem = r0 + 1u;
    if rem == n {
        q += 1.0;
        rem = 0u;
    }
    return (q + select(0.0, 1.0, l < rem)) * (1.0 / 4294967296.0);
}
