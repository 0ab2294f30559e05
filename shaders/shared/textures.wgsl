// Shared: textures, sampled by `gbuffer` for the albedo (base colour) and the gloss
// (metallic-roughness), by every ray's traversal where a material is alpha-masked
// (traversal's `surface_at`), and wherever a textured emitter's radiance is evaluated.
// Twin: restir_cpu::textures.

// Texture k's linear colour at `uv` (its RGB) and its alpha (glTF 2.0 section 3.8.4:
// sRGB colour unless TEXTURE_LINEAR, linear alpha, filtered bilinearly as glTF's default
// sampler does; no mipmaps, so that a texture seen from afar aliases). `uv` is wrapped
// first, so that texel indices stay small whatever it is.
fn texture_rgba(k: u32, uv: vec2<f32>) -> vec4<f32> {
    let t = textures_at(k);
    let ws = t.wrap & 3u;
    let wt = (t.wrap >> 2u) & 3u;
    let x = vec2<f32>(wrap_coord(uv.x, ws), wrap_coord(uv.y, wt))
        * vec2<f32>(f32(t.width), f32(t.height)) - 0.5;
    let x0 = floor(x);
    let f = x - x0;
    let i = vec2<i32>(x0);
    let xs = vec2<u32>(wrap_index(i.x, t.width, ws), wrap_index(i.x + 1, t.width, ws));
    let ys = vec2<u32>(wrap_index(i.y, t.height, wt), wrap_index(i.y + 1, t.height, wt));
    let c00 = texel(t, xs.x, ys.x);
    let c10 = texel(t, xs.y, ys.x);
    let c01 = texel(t, xs.x, ys.y);
    let c11 = texel(t, xs.y, ys.y);
    let top = c00 + (c10 - c00) * f.x;
    let bottom = c01 + (c11 - c01) * f.x;
    return top + (bottom - top) * f.y;
}

// `c` brought into [0, 1] (repeat: [0, 1); mirror: [0, 2), its period).
fn wrap_coord(c: f32, mode: u32) -> f32 {
    if mode == WRAP_CLAMP {
        return clamp(c, 0.0, 1.0);
    }
    if mode == WRAP_MIRROR {
        return c - 2.0 * floor(c * 0.5);
    }
    return c - floor(c);
}

// Texel index `i` on an axis of `n` texels, wrapped as `mode` says.
fn wrap_index(i: i32, n: u32, mode: u32) -> u32 {
    let m = i32(n);
    if mode == WRAP_CLAMP {
        return u32(clamp(i, 0, m - 1));
    }
    if mode == WRAP_MIRROR {
        let k = ((i % (2 * m)) + 2 * m) % (2 * m);
        return u32(select(k, 2 * m - 1 - k, k >= m));
    }
    return u32(((i % m) + m) % m);
}

fn texel(t: TextureInfo, x: u32, y: u32) -> vec4<f32> {
    let k = t.offset + y * t.width + x;
    let c = unpack4x8unorm(texel_quads_at(k / 4u).texels[k % 4u]);
    if (t.wrap & TEXTURE_LINEAR) != 0u {
        return c;
    }
    return vec4<f32>(srgb_to_linear(c.x), srgb_to_linear(c.y), srgb_to_linear(c.z), c.w);
}

// The sRGB transfer function undone (IEC 61966-2-1).
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        return c / 12.92;
    }
    return pow((c + 0.055) / 1.055, 2.4);
}

// Primitive `k`'s texture coordinates at (a, b) = `ab` along its edges.
fn prim_uv(k: u32, ab: vec2<f32>) -> vec2<f32> {
    let t = prim_uvs_at(k);
    return t.uv0 + (t.uv1 - t.uv0) * ab.x + (t.uv2 - t.uv0) * ab.y;
}

// The colour of textured emitter k's texture (`emitter_textures`) at the lattice point of
// sample `uv` (`light_point`'s barycentrics), which multiplies the light's emission.
fn emitter_colour(k: u32, uv: u32) -> vec3<f32> {
    let t = emitter_textures_at(k);
    let a = (f32(uv & 0xffffu) + 0.5) * (1.0 / 65536.0);
    let b = (f32(uv >> 16u) + 0.5) * (1.0 / 65536.0);
    return texture_rgba(t.texture, t.uv0 + (t.uv1 - t.uv0) * a + (t.uv2 - t.uv0) * b).rgb;
}
