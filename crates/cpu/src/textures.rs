//! Shared: textures, sampled by `gbuffer` for the albedo (base colour) and the gloss
//! (metallic-roughness), by every ray's traversal where a material is alpha-masked, and
//! wherever a textured emitter's radiance is evaluated. Twin of
//! `shaders/shared/textures.wgsl`.

use glam::{IVec2, Vec2, Vec3, Vec4};
use restir_frame::*;
use restir_scene::Scene;

/// Texture k's linear colour (RGB) and alpha at `uv`: its texels decoded from sRGB
/// (linear ones as they are, `TEXTURE_LINEAR`) and filtered bilinearly, `uv` wrapped
/// first (`texture_rgba` in textures.wgsl).
pub fn texture_rgba(scene: &Scene, k: u32, uv: Vec2) -> Vec4 {
    let t = &scene.textures[k as usize];
    let (ws, wt) = (t.wrap & 3, (t.wrap >> 2) & 3);
    let x = Vec2::new(wrap_coord(uv.x, ws), wrap_coord(uv.y, wt))
        * Vec2::new(t.width as f32, t.height as f32)
        - 0.5;
    let x0 = x.floor();
    let f = x - x0;
    let i = IVec2::new(x0.x as i32, x0.y as i32);
    let xs = [
        wrap_index(i.x, t.width, ws),
        wrap_index(i.x + 1, t.width, ws),
    ];
    let ys = [
        wrap_index(i.y, t.height, wt),
        wrap_index(i.y + 1, t.height, wt),
    ];
    let c00 = texel(scene, t, xs[0], ys[0]);
    let c10 = texel(scene, t, xs[1], ys[0]);
    let c01 = texel(scene, t, xs[0], ys[1]);
    let c11 = texel(scene, t, xs[1], ys[1]);
    let top = c00 + (c10 - c00) * f.x;
    let bottom = c01 + (c11 - c01) * f.x;
    top + (bottom - top) * f.y
}

/// `c` brought into [0, 1] (repeat: [0, 1); mirror: [0, 2), its period).
fn wrap_coord(c: f32, mode: u32) -> f32 {
    match mode {
        WRAP_CLAMP => c.clamp(0.0, 1.0),
        WRAP_MIRROR => c - 2.0 * (c * 0.5).floor(),
        _ => c - c.floor(),
    }
}

/// Texel index `i` on an axis of `n` texels, wrapped as `mode` says.
fn wrap_index(i: i32, n: u32, mode: u32) -> u32 {
    let m = n as i32;
    match mode {
        WRAP_CLAMP => i.clamp(0, m - 1) as u32,
        WRAP_MIRROR => {
            let k = ((i % (2 * m)) + 2 * m) % (2 * m);
            (if k >= m { 2 * m - 1 - k } else { k }) as u32
        }
        _ => (((i % m) + m) % m) as u32,
    }
}

fn texel(scene: &Scene, t: &TextureInfo, x: u32, y: u32) -> Vec4 {
    let k = t.offset + y * t.width + x;
    let w = scene.texel_quads[(k / 4) as usize].texels[(k % 4) as usize];
    let byte = |s: u32| ((w >> s) & 0xff) as f32 / 255.0;
    if t.wrap & TEXTURE_LINEAR != 0 {
        return Vec4::new(byte(0), byte(8), byte(16), byte(24));
    }
    let c = |s: u32| srgb_to_linear(byte(s));
    Vec4::new(c(0), c(8), c(16), byte(24))
}

/// The sRGB transfer function undone (IEC 61966-2-1).
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Primitive `k`'s texture coordinates at (a, b) = `ab` along its edges (`prim_uv` in
/// textures.wgsl).
pub fn prim_uv(scene: &Scene, k: usize, ab: Vec2) -> Vec2 {
    let t = &scene.prim_uvs[k];
    let (uv0, uv1, uv2) = (Vec2::from(t.uv0), Vec2::from(t.uv1), Vec2::from(t.uv2));
    uv0 + (uv1 - uv0) * ab.x + (uv2 - uv0) * ab.y
}

/// The colour of textured emitter k's texture at the point (a, b) along its edges
/// (`emitter_colour` in textures.wgsl, which takes the sample's lattice point).
pub fn emitter_colour(scene: &Scene, k: u32, a: f32, b: f32) -> Vec3 {
    let t = &scene.emitter_textures[k as usize];
    let (uv0, uv1, uv2) = (Vec2::from(t.uv0), Vec2::from(t.uv1), Vec2::from(t.uv2));
    texture_rgba(scene, t.texture, uv0 + (uv1 - uv0) * a + (uv2 - uv0) * b).truncate()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// glTF's three wrap modes on an axis of 4 texels (glTF 2.0 section 3.8.4.4).
    #[test]
    fn texel_indices_wrap_as_gltf_samplers_do() {
        let at = |mode| [-5, -1, 0, 3, 4, 5, 8].map(|i| wrap_index(i, 4, mode));
        assert_eq!(at(WRAP_REPEAT), [3, 3, 0, 3, 0, 1, 0]);
        assert_eq!(at(WRAP_CLAMP), [0, 0, 0, 3, 3, 3, 3]);
        assert_eq!(at(WRAP_MIRROR), [3, 0, 0, 3, 3, 2, 0]);
        assert_eq!(wrap_coord(-0.25, WRAP_REPEAT), 0.75);
        assert_eq!(wrap_coord(-0.25, WRAP_MIRROR), 1.75);
        assert_eq!(wrap_coord(1.5, WRAP_CLAMP), 1.0);
    }
}
