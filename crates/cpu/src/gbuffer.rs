//! Pass `gbuffer` (docs/design.md section 2): primary rays, closest hit, surface
//! attributes. Twin of `shaders/gbuffer.wgsl`.

use crate::geometry::*;
use crate::pixel;
use crate::textures::{prim_uv, texture_rgba};
use crate::traversal::closest_hit;
use glam::{Vec2, Vec3};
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
        view: (-d).into(),
        gloss: gloss_of(scene, &scene.materials[p.material as usize], id, ab),
    }
}

/// The G-buffer's `gloss` of material m on primitive `id` at (a, b) = `ab`: 0 for a
/// Lambertian one; else its roughness and metallic times its metallicRoughnessTexture's
/// green and blue there (`gloss_of` in gbuffer.wgsl).
fn gloss_of(scene: &Scene, m: &Material, id: usize, ab: Vec2) -> u32 {
    if m.roughness == 0.0 {
        return 0;
    }
    let (mut r, mut metal) = (m.roughness, m.metallic);
    if m.gloss_texture != 0 {
        let t = texture_rgba(scene, m.gloss_texture - 1, prim_uv(scene, id, ab));
        (r, metal) = ((r * t.y).max(MIN_ROUGHNESS), metal * t.z);
    }
    pack_gloss(r, metal)
}

/// The albedo of primitive `id` at the hit: its material's or its checker's at `coord`,
/// times its texture and its vertex colours at (a, b) = `ab` (`albedo_at` in gbuffer.wgsl).
fn albedo_at(scene: &Scene, u: &FrameUniforms, id: usize, coord: Vec3, ab: Vec2) -> Vec3 {
    let p = &scene.primitives[id];
    let m = &scene.materials[p.material as usize];
    let mut albedo = Vec3::from(checker_albedo(m, coord));
    if u.base_textures != 0 && m.texture != 0 {
        albedo *= texture_rgba(scene, m.texture - 1, prim_uv(scene, id, ab)).truncate();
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
