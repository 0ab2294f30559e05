// Light sampling: the source pdf of RIS (docs/design.md section 3).
// Twin: crates/cpu/src/lights.rs.

// The light samplers of restir_scene::lights: uniform, or by power through the alias
// table (each light holds its pmf); presampled tiles are drawn by power too. A bucket is
// r mod N of a 32-bit random number, kept when the 32-bit coin is below its threshold.
fn sample_light(r: u32, coin: u32) -> u32 {
    let i = remainder_by(r, frame.light_count, frame.light_magic, frame.light_shift);
    if LIGHT_SAMPLER != LIGHT_SAMPLER_UNIFORM {
        let e = light_table[i];
        return select(e.other, i, coin < e.threshold);
    }
    return i;
}

fn light_pmf(l: u32) -> f32 {
    if LIGHT_SAMPLER != LIGHT_SAMPLER_UNIFORM {
        return lights_at(l).pmf;
    }
    // r % N: floor(2^32 / N) values for each light, one more for the first 2^32 mod N.
    return (frame.bucket_floor + select(0.0, 1.0, l < frame.bucket_extra)) * (1.0 / 4294967296.0);
}

// A point uniform on a triangle from a 32-bit random number: the lattice of
// restir_cpu::lights::triangle_uv, mirrored past the diagonal.
fn triangle_uv(r: u32) -> u32 {
    let a = r & 0xffffu;
    let b = r >> 16u;
    if a + b >= 0xffffu {
        return (0xffffu - a) | ((0xffffu - b) << 16u);
    }
    return r;
}

// The source density of a sample of light l drawn with probability pmf (area measure on
// a triangle).
fn source_pdf(l: Light, pmf: f32) -> f32 {
    if l.area > 0.0 {
        return pmf / l.area;
    }
    return pmf;
}

fn sample_point(l: Light, r: u32) -> u32 {
    if l.area > 0.0 {
        return triangle_uv(r);
    }
    return 0u;
}
