//! Pass `shade` (docs/design.md section 3, shading; Bitterli et al. 2020, sec. 3 eq. 6).
//! Twin of `shaders/shade.wgsl`.

use crate::geometry::*;
use crate::textures::texture_rgba;
use crate::traversal::occluded_at;
use glam::Vec3;
use rayon::prelude::*;
use restir_frame::*;
use restir_scene::Scene;

/// Shading: f_q(y) * W with a final shadow ray; the stored reservoir gets
/// W = 0 where its sample is occluded, as the next frame's MIS requires.
pub fn shade(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    input: &[Reservoir],
    image: &mut [[f32; 4]],
    stored: &mut [Reservoir],
    words: &[u32],
) {
    image
        .par_iter_mut()
        .zip(stored.par_iter_mut())
        .enumerate()
        // The shader runs over the pixels that see geometry alone (`active_pixels`); the
        // G-buffer pass blackens the others' image.
        .filter(|(i, _)| gbuf[*i].hit != 0)
        .for_each(|(i, (px, st))| {
            (*px, *st) = shade_pixel((scene, u, words), &gbuf[i], input[i], i)
        });
}

/// Pixel i (surface g, reservoir r): its colour and the reservoir kept.
pub fn shade_pixel(
    (scene, u, words): (&Scene, &FrameUniforms, &[u32]),
    g: &GBufferEntry,
    mut r: Reservoir,
    i: usize,
) -> ([f32; 4], Reservoir) {
    let mut color = Vec3::ZERO;
    if g.hit != 0 && r.light != NO_LIGHT {
        let f = unshadowed(scene, g, &scene.lights[r.light as usize], r.uv);
        // Without biased unshadowed reuse, W > 0 implies visible (see MisSum::add_unless_ray);
        // with it, a ray where the combination could not tell.
        let shade = luminance(f) > 0.0 && r.w > 0.0;
        let l = &scene.lights[r.light as usize];
        let pixel = i as u32;
        if shade
            && (u.shade_ray == 0
                || r.visible == 1
                || !occluded_at((scene, u, words), pixel, g, l, r.sample(), false))
        {
            color = f * r.w * emitter_side_scale(u, g, l);
        } else {
            r.w = 0.0;
        }
        r.visible = 1;
    }
    color += emitted(scene, u, g, i);
    color *= defect_scale(u, i);
    ([color.x, color.y, color.z, 1.0], r)
}

/// The radiance the surface itself emits toward the camera: its material's emission where
/// the camera sees the front of an emitter (the side `u x v` faces), else 0; times its
/// emission texture where pixel i's camera ray meets it (`emitted` in shade.wgsl).
pub fn emitted(scene: &Scene, u: &FrameUniforms, g: &GBufferEntry, i: usize) -> Vec3 {
    if g.hit == 0 {
        return Vec3::ZERO;
    }
    let k = g.hit as usize - 1;
    let p = &scene.primitives[k];
    let front = v3(p.u).cross(v3(p.v)).dot(v3(g.normal)) > 0.0;
    if p.kind == PRIM_SPHERE || !front {
        return Vec3::ZERO;
    }
    let m = &scene.materials[p.material as usize];
    if u.emissive_textures != 0 && m.emission_texture != 0 {
        let (x, y) = crate::pixel(u, i);
        let (o, d) = primary_ray(&u.camera, u.width, u.height, x, y);
        let (_, a, b) = hit_quad(
            v3(p.p),
            v3(p.u),
            v3(p.v),
            o,
            d,
            0.0,
            p.kind == PRIM_TRIANGLE,
        );
        let uv = crate::textures::prim_uv(scene, k, glam::Vec2::new(a, b));
        return v3(m.emission) * texture_rgba(scene, m.emission_texture - 1, uv).truncate();
    }
    v3(m.emission)
}

/// The dispatch on the CPU state (`restir_cpu::run_dispatch` finds it by pass name).
pub fn run(scene: &Scene, u: &FrameUniforms, d: &Dispatch, state: &mut FrameState) {
    let input = state.slot(d.input).to_vec();
    shade(
        scene,
        u,
        &state.gbuffer_current,
        &input,
        &mut state.image,
        &mut state.stored,
        &state.point_visibility,
    );
}

/// The deliberate biases of `Defect::ScaleImage`, `ScaleRegion` and `ScaleTiles` (the
/// CPU twin only), which `restir verify` must detect.
fn defect_scale(u: &FrameUniforms, i: usize) -> f32 {
    let (x, y) = (i as u32 % u.width, i as u32 / u.width);
    let in_region = x < u.width.div_ceil(4) && y < u.height.div_ceil(4);
    let tile_row = u.height / 8 * 4;
    let in_tile = |at: u32| (at / 4 * 4..at / 4 * 4 + 4).contains(&x);
    let in_tiles = (tile_row..tile_row + 4).contains(&y)
        && [u.width / 4, u.width / 2, 3 * u.width / 4]
            .into_iter()
            .any(in_tile);
    match crate::defect(u) {
        d if d == Defect::ScaleImage as u32 => 1.005,
        d if d == Defect::ScaleRegion as u32 && in_region => 1.05,
        d if d == Defect::ScaleTiles as u32 && in_tiles => 1.2,
        _ => 1.0,
    }
}

/// `Defect::EmitterSide`'s scale of light l at surface g.
fn emitter_side_scale(u: &FrameUniforms, g: &GBufferEntry, l: &Light) -> f32 {
    let side = l.area > 0.0 && g.position[0] > l.position[0];
    match crate::defect(u) == Defect::EmitterSide as u32 && side {
        true => 1.05,
        false => 1.0,
    }
}
