//! Pass `gbuffer` (docs/design.md section 2): primary rays, closest hit, surface
//! attributes. Twin of `shaders/gbuffer.wgsl`.

use crate::geometry::*;
use crate::pixel;
use crate::traversal::closest_hit;
use glam::{IVec2, Vec2, Vec3};
use rayon::prelude::*;
use restir_frame::*;
use restir_scene::Scene;

pub fn gbuffer(scene: &Scene, u: &FrameUniforms, out: &mut [GBufferEntry]) {
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        let (x, y) = pixel(u, i);
        *g = gbuffer_pixel(scene, u, x, y);
    });
}

pub fn gbuffer_pixel(scene: &Scene, u: &FrameUniforms, x: u32, y: u32) -> GBufferEntry {
    let (o, d) = primary_ray(&u.camera, u.width, u.height, x, y);
    let Some((id, t)) = closest_hit(scene, o, d) else {
        return GBufferEntry::default();
    };
    let p = &scene.primitives[id];
    let pos = o + d * t;
    let (mut n, coord, ab) = if p.kind == PRIM_SPHERE {
        ((pos - v3(p.p)) / p.radius, pos - v3(p.p), Vec2::ZERO)
    } else {
        let (_, a, b) = hit_quad(
            v3(p.p),
            v3(p.u),
            v3(p.v),
            o,
            d,
            0.0,
            p.kind == PRIM_TRIANGLE,
        );
        (
            v3(p.u).cross(v3(p.v)),
            Vec3::new(a * v3(p.u).length(), b * v3(p.v).length(), 0.0),
            Vec2::new(a, b),
        )
    };
    n = n.normalize();
    if n.dot(d) > 0.0 {
        n = -n;
    }
    if u.vertex_normals != 0 && p.kind == PRIM_TRIANGLE {
        n = shading_normal(&scene.prim_normals[id], ab, n);
    }
    GBufferEntry {
        position: pos.into(),
        depth: (pos - v3(u.camera.position)).dot(v3(u.camera.forward)),
        normal: n.into(),
        hit: id as u32 + 1,
        albedo: albedo_at(scene, u, id, coord, ab).into(),
        object: scene.prim_objects[id].object,
    }
}

/// The albedo of primitive `id` at the hit: its material's or its checker's at `coord`,
/// times its texture and its vertex colours at (a, b) = `ab` (`albedo_at` in gbuffer.wgsl).
fn albedo_at(scene: &Scene, u: &FrameUniforms, id: usize, coord: Vec3, ab: Vec2) -> Vec3 {
    let p = &scene.primitives[id];
    let m = &scene.materials[p.material as usize];
    let mut albedo = Vec3::from(checker_albedo(m, coord));
    if m.texture != 0 {
        let t = &scene.prim_uvs[id];
        let (uv0, uv1, uv2) = (Vec2::from(t.uv0), Vec2::from(t.uv1), Vec2::from(t.uv2));
        let uv = uv0 + (uv1 - uv0) * ab.x + (uv2 - uv0) * ab.y;
        albedo *= texture_colour(scene, m.texture - 1, uv);
    }
    if u.vertex_colors != 0 && p.kind == PRIM_TRIANGLE {
        let c = &scene.prim_colors[id];
        albedo *= v3(c.c0) * (1.0 - ab.x - ab.y) + v3(c.c1) * ab.x + v3(c.c2) * ab.y;
    }
    albedo
}

/// The shading normal at (a, b) = `ab` of a triangle with vertex normals `s`, on the side
/// of its own normal `n` and within `MIN_SHADING_COS` of it (`shading_normal` in
/// gbuffer.wgsl); `n` where the triangle has none.
pub fn shading_normal(s: &PrimNormals, ab: Vec2, n: Vec3) -> Vec3 {
    let (n0, n1, n2) = (v3(s.n0), v3(s.n1), v3(s.n2));
    let mut m = n0 * (1.0 - ab.x - ab.y) + n1 * ab.x + n2 * ab.y;
    let len = m.length();
    if n0 == Vec3::ZERO || !(len > 0.0) {
        return n;
    }
    m /= len;
    let mut t = m.dot(n);
    if t < 0.0 {
        m = -m;
        t = -t;
    }
    if t < MIN_SHADING_COS {
        let tangent = (m - n * t).normalize();
        m = n * MIN_SHADING_COS + tangent * (1.0 - MIN_SHADING_COS * MIN_SHADING_COS).sqrt();
    }
    m
}

/// A base-colour texture's linear colour at `uv`: sRGB texels filtered bilinearly, `uv`
/// wrapped first (`texture_colour` in gbuffer.wgsl).
pub fn texture_colour(scene: &Scene, k: u32, uv: Vec2) -> Vec3 {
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

fn texel(scene: &Scene, t: &TextureInfo, x: u32, y: u32) -> Vec3 {
    let k = t.offset + y * t.width + x;
    let w = scene.texel_quads[(k / 4) as usize].texels[(k % 4) as usize];
    let c = |s: u32| srgb_to_linear(((w >> s) & 0xff) as f32 / 255.0);
    Vec3::new(c(0), c(8), c(16))
}

/// The sRGB transfer function undone (IEC 61966-2-1).
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The dispatch on the CPU state (`restir_cpu::run_dispatch` finds it by pass name).
pub fn run(scene: &Scene, u: &FrameUniforms, _d: &Dispatch, state: &mut FrameState) {
    gbuffer(scene, u, &mut state.gbuffer_current);
    // The passes after this one run over the pixels that see geometry alone (the
    // shader's list, `active_pixels`): the others' image is black here, as shading made it.
    for (px, g) in state.image.iter_mut().zip(&state.gbuffer_current) {
        if g.hit == 0 {
            *px = [0.0, 0.0, 0.0, 1.0];
        }
    }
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
