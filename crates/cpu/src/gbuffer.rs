//! Pass `gbuffer` (docs/design.md section 2): primary rays, closest hit, surface
//! attributes. Twin of `shaders/gbuffer.wgsl`.

use crate::geometry::*;
use crate::pixel;
use crate::traversal::closest_hit;
use glam::Vec3;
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
    let (mut n, coord) = if p.kind == PRIM_SPHERE {
        ((pos - v3(p.p)) / p.radius, pos - v3(p.p))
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
        )
    };
    n = n.normalize();
    if n.dot(d) > 0.0 {
        n = -n;
    }
    let m = &scene.materials[p.material as usize];
    GBufferEntry {
        position: pos.into(),
        depth: (pos - v3(u.camera.position)).dot(v3(u.camera.forward)),
        normal: n.into(),
        hit: id as u32 + 1,
        albedo: checker_albedo(m, coord),
        object: scene.prim_objects[id].object,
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
