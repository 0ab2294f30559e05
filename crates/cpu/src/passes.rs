//! The CPU twin: each pass of `shaders/<name>.wgsl` as a Rust function of the same name,
//! the same inputs and the same random numbers (DESIGN.md sections 2-4).

use crate::geom::*;
use glam::Vec3;
use rayon::prelude::*;
use restir_scene::lights::{LightSampler, PowerLightSampler, UniformLightSampler};
use restir_scene::rng::*;
use restir_scene::*;

fn pixel(u: &FrameUniforms, i: usize) -> (u32, u32) {
    (i as u32 % u.width, i as u32 / u.width)
}

/// Section 2, pass 0: primary rays, closest hit, surface attributes.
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
        hit: 1,
        albedo: checker_albedo(m, coord),
        pad0: 0,
    }
}

/// Light presampling (Wyman and Panteleev 2021, sec. 4.1): every tile entry an
/// independent draw by power, copied with its light's data and index.
pub fn presample_lights(scene: &Scene, u: &FrameUniforms, tiles: &mut [PointLight]) {
    if u.light_count == 0 {
        return;
    }
    let power = PowerLightSampler {
        table: &scene.light_table,
        lights: &scene.lights,
    };
    tiles.par_iter_mut().enumerate().for_each(|(k, t)| {
        let key = rng_key(k as u32, 0, u.frame, PASS_ID_PRESAMPLE_LIGHTS, u.seed);
        let (l, _) = power.sample(rng_u32(key, 0), rng_f32(key, 1));
        *t = scene.lights[l as usize];
        t.index = l;
    });
}

/// Bitterli et al. 2020, sec. 2-3 (Alg. 1-3): streaming RIS over `candidates` lights
/// drawn by the light sampler, target p_hat = unshadowed luminance.
pub fn initial_ris(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    tiles: &[PointLight],
    out: &mut [Reservoir],
) {
    out.par_iter_mut().enumerate().for_each(|(i, r)| {
        let (x, y) = pixel(u, i);
        *r = initial_ris_pixel(scene, u, &gbuf[i], tiles, x, y);
    });
}

fn initial_ris_pixel(
    scene: &Scene,
    u: &FrameUniforms,
    g: &GBufferEntry,
    tiles: &[PointLight],
    x: u32,
    y: u32,
) -> Reservoir {
    if g.hit == 0 || u.light_count == 0 {
        return Reservoir::EMPTY;
    }
    let key = rng_key(x, y, u.frame, PASS_ID_INITIAL_RIS, u.seed);
    // The light tile of this pixel's 8 x 8 block, when lights are presampled.
    let tile = (u.light_sampler == LIGHT_SAMPLER_PRESAMPLED).then(|| {
        let (bx, by) = (x / LIGHT_TILE_BLOCK, y / LIGHT_TILE_BLOCK);
        let block = rng_key(bx, by, u.frame, PASS_ID_LIGHT_TILE, u.seed);
        let first = (rng_u32(block, 0) % LIGHT_TILE_COUNT) * LIGHT_TILE_SIZE;
        &tiles[first as usize..(first + LIGHT_TILE_SIZE) as usize]
    });
    let uniform = UniformLightSampler {
        count: u.light_count,
    };
    let power = PowerLightSampler {
        table: &scene.light_table,
        lights: &scene.lights,
    };
    let sampler: &dyn LightSampler = if u.light_sampler == LIGHT_SAMPLER_POWER {
        &power
    } else {
        &uniform
    };
    let m = u.candidates as f32;
    let mut w_sum = 0.0f32;
    let mut light = NO_LIGHT;
    let mut p_sel = 0.0f32;
    for c in 0..u.candidates {
        let (l, pmf, ph) = if let Some(tile) = tile {
            let e = &tile[(rng_u32(key, 3 * c) % LIGHT_TILE_SIZE) as usize];
            (e.index, e.pmf, luminance(unshadowed(g, e)))
        } else {
            let (l, pmf) = sampler.sample(rng_u32(key, 3 * c), rng_f32(key, 3 * c + 1));
            (l, pmf, target(scene, g, l))
        };
        // w_i = p_hat / (M p_src).
        let w = ph / (m * pmf);
        w_sum += w;
        if w > 0.0 && rng_f32(key, 3 * c + 2) * w_sum < w {
            light = l;
            p_sel = ph;
        }
    }
    let w = if light != NO_LIGHT {
        w_sum / p_sel
    } else {
        0.0
    };
    Reservoir {
        light,
        w,
        m: u.candidates as f32,
        visible: 0,
    }
}

/// Section 2, pass 2: W := 0 where the selected light is occluded (Bitterli 2020 sec. 4.3).
pub fn visibility(scene: &Scene, u: &FrameUniforms, gbuf: &[GBufferEntry], res: &mut [Reservoir]) {
    res.par_iter_mut().enumerate().for_each(|(i, r)| {
        let g = &gbuf[i];
        if g.hit != 0 && r.light != NO_LIGHT {
            if r.w > 0.0 && occluded(scene, u, g, r.light) {
                r.w = 0.0;
            }
            r.visible = 1;
        }
    });
}

/// Whether reservoir r is known to see `light` from its surface, so that a pixel sharing
/// that surface, or holding that same light, needs no shadow ray for it.
fn sees(r: &Reservoir, light: u32) -> bool {
    r.visible == 1 && holds(r, light)
}

/// Streaming combination of reservoirs at pixel q (DESIGN.md section 3, step 1).
#[derive(Clone, Copy, Default)]
struct Combine {
    w_sum: f32,
    m_sum: f32,
    light: u32,
    /// Which input the selected sample came from.
    source: u32,
    p_sel: f32,
}

impl Combine {
    fn new() -> Self {
        Combine {
            light: NO_LIGHT,
            ..Default::default()
        }
    }
    /// Adds reservoir `index` (0: the pixel's own). With reuse visibility the weight uses
    /// the shadowed target; the pixel's own reservoir needs no ray, since every reservoir
    /// with W > 0 then holds a sample its own surface sees.
    fn add(
        &mut self,
        scene: &Scene,
        u: &FrameUniforms,
        gq: &GBufferEntry,
        r: &Reservoir,
        index: u32,
        rand: f32,
    ) {
        self.m_sum += r.m;
        if r.light == NO_LIGHT {
            return;
        }
        let ph = target(scene, gq, r.light);
        let mut w = ph * r.w * r.m;
        if u.defect == Defect::NoNeighborW as u32 && index != 0 {
            w = ph * r.m;
        }
        if u.reuse_visibility != 0 && index != 0 && w > 0.0 && occluded(scene, u, gq, r.light) {
            w = 0.0;
        }
        self.stream(r.light, w, ph, index, rand);
    }
    /// Streaming weighted reservoir sampling of one candidate.
    fn stream(&mut self, light: u32, w: f32, p: f32, index: u32, rand: f32) {
        self.w_sum += w;
        if w > 0.0 && rand * self.w_sum < w {
            self.light = light;
            self.source = index;
            self.p_sel = p;
        }
    }
    /// Biased 1/M weight (step 2); `visible`: the pixel is known to see the selected sample.
    fn biased(&self, visible: bool) -> Reservoir {
        let w = if self.light != NO_LIGHT {
            self.w_sum / (self.m_sum * self.p_sel)
        } else {
            0.0
        };
        Reservoir {
            light: self.light,
            w,
            m: self.m_sum,
            visible: visible as u32,
        }
    }
}

/// The visibility-aware MIS sums of step 3, over the source pixels of the combined reservoirs.
#[derive(Clone, Copy, Default)]
struct Mis {
    /// Sum of M_i over sources with p'_i(y) > 0.
    z: f32,
    /// Sum of M_i p'_i(y).
    denom: f32,
    /// p'_j(y) of the source the sample came from.
    p_from: f32,
    /// p'_q(y) > 0 at the pixel itself.
    canonical_sees: bool,
}

impl Mis {
    fn add(
        &mut self,
        scene: &Scene,
        u: &FrameUniforms,
        src: &GBufferEntry,
        r: &Reservoir,
        index: u32,
        c: &Combine,
        twin: Option<&Reservoir>,
    ) {
        let m = r.m;
        // In unbiased mode every reservoir with W > 0 holds a sample its own surface sees
        // (the visibility pass, this combination and shading keep that invariant), so a
        // source that holds the selected light (the one it came from, at least) needs no
        // shadow ray. With reuse visibility the selected sample is also known to be
        // visible at the pixel itself (index 0). `twin` is the reservoir of a source with a
        // bitwise identical surface (temporal reuse under a still camera): what it holds,
        // this surface sees too.
        let known = holds(r, c.light)
            || (u.reuse_visibility != 0 && index == 0)
            || twin.is_some_and(|t| holds(t, c.light));
        let p = visible_target_if(scene, u, src, c.light, !known);
        if p > 0.0 || u.defect == Defect::ZWithoutVisibility as u32 {
            self.z += m;
        }
        if p > 0.0 {
            self.denom += m * p;
        }
        if index == c.source {
            self.p_from = p;
        }
        if index == 0 {
            self.canonical_sees = p > 0.0;
        }
    }
    fn finish(&self, u: &FrameUniforms, c: &Combine) -> Reservoir {
        let mut w = 0.0;
        if c.light != NO_LIGHT && self.canonical_sees {
            if u.mis == MIS_BALANCE {
                if self.denom > 0.0 {
                    w = c.w_sum * self.p_from / (c.p_sel * self.denom);
                }
            } else if self.z > 0.0 {
                w = c.w_sum / (self.z * c.p_sel);
            }
        }
        // Unbiased: W > 0 only where the pixel sees the sample (canonical_sees).
        Reservoir {
            light: c.light,
            w,
            m: c.m_sum,
            visible: 1,
        }
    }
}

/// p'_i(y): a source surface's target with its own visibility, where `trace` says that it
/// is not known already.
fn visible_target_if(
    scene: &Scene,
    u: &FrameUniforms,
    src: &GBufferEntry,
    light: u32,
    trace: bool,
) -> f32 {
    let p = target(scene, src, light);
    if p > 0.0 && trace && occluded(scene, u, src, light) {
        0.0
    } else {
        p
    }
}

/// Bitwise equal position and normal: every shadow ray from one is the other's too.
fn same_surface(a: &GBufferEntry, b: &GBufferEntry) -> bool {
    let bits = |v: [f32; 3]| v.map(f32::to_bits);
    bits(a.position) == bits(b.position) && bits(a.normal) == bits(b.normal)
}

/// Whether reservoir r holds `light` with W > 0, so that its surface sees it (the unbiased
/// invariant; for point lights a sample is its light).
fn holds(r: &Reservoir, light: u32) -> bool {
    r.light == light && r.w > 0.0
}

/// a / (a + b), 0 when both are 0.
fn pair_share(a: f32, b: f32) -> f32 {
    if a + b > 0.0 {
        a / (a + b)
    } else {
        0.0
    }
}

/// Pairwise MIS (Bitterli 2022, dissertation sec. 9.1; Lin et al. 2022): with k reused
/// reservoirs i and the canonical c (the pixel's own), target t = p_hat_q * V_q and
/// a_i = M_i p'_i, b = (M_c / k) t: m_i(x) = a_i / (a_i + b) / k for reused samples and
/// m_c(x) = sum_i b / (a_i + b) / k for the canonical one; they sum to 1 for every x.
/// A reservoir with W > 0 sees its sample (see Mis::add), so p'_i(y_i) needs no ray.
struct Pairwise {
    c: Combine,
    k: f32,
    m_canonical: f32,
}

impl Pairwise {
    fn new(k: u32) -> Self {
        Pairwise {
            c: Combine::new(),
            k: k as f32,
            m_canonical: 0.0,
        }
    }
    #[allow(clippy::too_many_arguments)]
    fn neighbor(
        &mut self,
        scene: &Scene,
        u: &FrameUniforms,
        gq: &GBufferEntry,
        own: &Reservoir,
        gi: &GBufferEntry,
        ri: &Reservoir,
        index: u32,
        rand: f32,
        same_surface: bool,
    ) {
        self.c.m_sum += ri.m;
        let b_scale = own.m / self.k;
        // On a bitwise identical surface each side sees what the other holds.
        if ri.light != NO_LIGHT && ri.w > 0.0 {
            let trace = !holds(own, ri.light) && !same_surface;
            let t = visible_target_if(scene, u, gq, ri.light, trace);
            let a = ri.m * target(scene, gi, ri.light);
            let w = pair_share(a, b_scale * t) / self.k * t * ri.w;
            self.c.stream(ri.light, w, t, index, rand);
        }
        if own.light != NO_LIGHT && own.w > 0.0 {
            let trace = !holds(ri, own.light) && !same_surface;
            let a = ri.m * visible_target_if(scene, u, gi, own.light, trace);
            let b = b_scale * target(scene, gq, own.light);
            self.m_canonical += pair_share(b, a) / self.k;
        }
    }
    fn finish(mut self, scene: &Scene, gq: &GBufferEntry, own: &Reservoir, rand: f32) -> Reservoir {
        let m_c = if self.k > 0.0 { self.m_canonical } else { 1.0 };
        self.c.m_sum += own.m;
        if own.light != NO_LIGHT && own.w > 0.0 {
            let t = target(scene, gq, own.light);
            self.c.stream(own.light, m_c * t * own.w, t, 0, rand);
        }
        let w = if self.c.light != NO_LIGHT {
            self.c.w_sum / self.c.p_sel
        } else {
            0.0
        };
        // Selected with the shadowed target: W > 0 only where the pixel sees the sample.
        Reservoir {
            light: self.c.light,
            w,
            m: self.c.m_sum,
            visible: 1,
        }
    }
}

/// Bitterli 2020 sec. 4.2 (Alg. 4-6) with the M cap of sec. 6: combine the pixel's
/// reservoir with the previous frame's at the reprojected pixel.
pub fn temporal_reuse(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    gbuf_prev: &[GBufferEntry],
    stored: &[Reservoir],
    input: &[Reservoir],
    out: &mut [Reservoir],
) {
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let (x, y) = pixel(u, i);
        let g = &gbuf[i];
        let cur = input[i];
        if g.hit == 0 {
            *o = cur;
            return;
        }
        let key = rng_key(x, y, u.frame, PASS_ID_TEMPORAL, u.seed);
        let mut prev_index = None;
        if let Some((px, py, depth)) = project(&u.prev_camera, u.width, u.height, v3(g.position)) {
            let j = (py * u.width + px) as usize;
            if similar(g, &gbuf_prev[j], depth) {
                let mut prev = stored[j];
                prev.m = prev.m.min(u.temporal_cap * cur.m);
                prev_index = Some((j, prev));
            }
        }
        if u.unbiased != 0 && u.mis == MIS_PAIRWISE {
            let mut pw = Pairwise::new(prev_index.is_some() as u32);
            if let Some((j, prev)) = prev_index {
                let same = same_surface(g, &gbuf_prev[j]);
                pw.neighbor(
                    scene,
                    u,
                    g,
                    &cur,
                    &gbuf_prev[j],
                    &prev,
                    1,
                    rng_f32(key, 1),
                    same,
                );
            }
            *o = pw.finish(scene, g, &cur, rng_f32(key, 0));
            return;
        }
        let mut c = Combine::new();
        c.add(scene, u, g, &cur, 0, rng_f32(key, 0));
        if let Some((_, prev)) = prev_index {
            c.add(scene, u, g, &prev, 1, rng_f32(key, 1));
        }
        let same = prev_index.is_some_and(|(j, _)| same_surface(g, &gbuf_prev[j]));
        if u.unbiased == 0 {
            // The sample is its own (or the same light), or comes from a bitwise identical
            // previous surface that saw it: either way this surface sees it.
            let known = u.reuse_visibility != 0
                || sees(&cur, c.light)
                || (same && prev_index.is_some_and(|(_, p)| sees(&p, c.light)));
            *o = c.biased(known);
            return;
        }
        let mut mis = Mis::default();
        if c.light != NO_LIGHT {
            let twin = |r| if same { Some(r) } else { None };
            mis.add(
                scene,
                u,
                g,
                &cur,
                0,
                &c,
                prev_index.as_ref().and_then(|(_, p)| twin(p)),
            );
            if let Some((j, prev)) = prev_index {
                mis.add(scene, u, &gbuf_prev[j], &prev, 1, &c, twin(&cur));
            }
        }
        *o = mis.finish(u, &c);
    });
}

/// The neighbour offset of draw k: uniform in a disk of radius R, rounded to a pixel.
pub fn neighbor_offset(key: u32, k: u32, radius: f32) -> (i32, i32) {
    let r = radius * rng_f32(key, 2 * k).sqrt();
    let theta = 2.0 * std::f32::consts::PI * rng_f32(key, 2 * k + 1);
    (
        (r * theta.cos() + 0.5).floor() as i32,
        (r * theta.sin() + 0.5).floor() as i32,
    )
}

/// Bitterli 2020 sec. 4.2-4.3 (Alg. 4-6): combine with k neighbours drawn in a disk.
pub fn spatial_reuse(
    scene: &Scene,
    u: &FrameUniforms,
    iteration: u32,
    gbuf: &[GBufferEntry],
    input: &[Reservoir],
    out: &mut [Reservoir],
) {
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let (x, y) = pixel(u, i);
        let g = &gbuf[i];
        if g.hit == 0 {
            *o = input[i];
            return;
        }
        let key = rng_key(x, y, u.frame, PASS_ID_SPATIAL + iteration, u.seed);
        let k = u.spatial_neighbors;
        // Neighbour n if it is accepted; called twice with the same draws (selection,
        // then MIS) rather than keeping a per-thread array, as the shader does.
        let neighbor = |n: u32| -> Option<usize> {
            let (dx, dy) = neighbor_offset(key, n, u.spatial_radius);
            let (nx, ny) = (x as i32 + dx, y as i32 + dy);
            let outside = nx < 0 || ny < 0 || nx >= u.width as i32 || ny >= u.height as i32;
            if (dx == 0 && dy == 0) || outside {
                return None;
            }
            let j = (ny as u32 * u.width + nx as u32) as usize;
            similar(g, &gbuf[j], g.depth).then_some(j)
        };
        if u.unbiased != 0 && u.mis == MIS_PAIRWISE {
            let mut pw = Pairwise::new((0..k).filter(|&n| neighbor(n).is_some()).count() as u32);
            for n in 0..k {
                if let Some(j) = neighbor(n) {
                    pw.neighbor(
                        scene,
                        u,
                        g,
                        &input[i],
                        &gbuf[j],
                        &input[j],
                        n + 1,
                        rng_f32(key, 2 * k + 1 + n),
                        false,
                    );
                }
            }
            *o = pw.finish(scene, g, &input[i], rng_f32(key, 2 * k));
            return;
        }
        let mut c = Combine::new();
        c.add(scene, u, g, &input[i], 0, rng_f32(key, 2 * k));
        for n in 0..k {
            if let Some(j) = neighbor(n) {
                c.add(scene, u, g, &input[j], n + 1, rng_f32(key, 2 * k + 1 + n));
            }
        }
        if u.unbiased == 0 {
            // Known only where the sample is the pixel's own light.
            *o = c.biased(u.reuse_visibility != 0 || sees(&input[i], c.light));
            return;
        }
        let mut mis = Mis::default();
        if c.light != NO_LIGHT {
            mis.add(scene, u, g, &input[i], 0, &c, None);
            for n in 0..k {
                if let Some(j) = neighbor(n) {
                    mis.add(scene, u, &gbuf[j], &input[j], n + 1, &c, None);
                }
            }
        }
        *o = mis.finish(u, &c);
    });
}

/// Section 3, shading: f_q(y) * W with a final shadow ray; the stored reservoir gets
/// W = 0 where its sample is occluded, as the next frame's MIS requires.
pub fn shade(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    input: &[Reservoir],
    image: &mut [[f32; 4]],
    stored: &mut [Reservoir],
) {
    image
        .par_iter_mut()
        .zip(stored.par_iter_mut())
        .enumerate()
        .for_each(|(i, (px, st))| {
            let g = &gbuf[i];
            let mut r = input[i];
            let mut color = Vec3::ZERO;
            if g.hit != 0 && r.light != NO_LIGHT {
                let f = unshadowed(g, &scene.lights[r.light as usize]);
                // Without biased unshadowed reuse, W > 0 implies visible (see Mis::add);
                // with it, a ray where the combination could not tell.
                let shade = luminance(f) > 0.0 && r.w > 0.0;
                if shade && (u.shade_ray == 0 || r.visible == 1 || !occluded(scene, u, g, r.light))
                {
                    color = f * r.w;
                } else {
                    r.w = 0.0;
                }
                r.visible = 1;
            }
            *px = [color.x, color.y, color.z, 1.0];
            *st = r;
        });
}

/// Runs one dispatch of the schedule on the CPU state.
pub fn run_dispatch(scene: &Scene, u: &FrameUniforms, d: &Dispatch, s: &mut FrameState) {
    match d.pass {
        Pass::Gbuffer => gbuffer(scene, u, &mut s.gbuffer_current),
        Pass::PresampleLights => presample_lights(scene, u, &mut s.light_tiles),
        Pass::InitialRis => {
            let mut out = std::mem::take(s.slot_mut(d.output));
            initial_ris(scene, u, &s.gbuffer_current, &s.light_tiles, &mut out);
            *s.slot_mut(d.output) = out;
        }
        Pass::Visibility => {
            let mut out = std::mem::take(s.slot_mut(d.output));
            visibility(scene, u, &s.gbuffer_current, &mut out);
            *s.slot_mut(d.output) = out;
        }
        Pass::TemporalReuse => {
            let mut out = std::mem::take(s.slot_mut(d.output));
            temporal_reuse(
                scene,
                u,
                &s.gbuffer_current,
                &s.gbuffer_previous,
                &s.stored,
                s.slot(d.input),
                &mut out,
            );
            *s.slot_mut(d.output) = out;
        }
        Pass::SpatialReuse => {
            let mut out = std::mem::take(s.slot_mut(d.output));
            spatial_reuse(
                scene,
                u,
                d.iteration,
                &s.gbuffer_current,
                s.slot(d.input),
                &mut out,
            );
            *s.slot_mut(d.output) = out;
        }
        Pass::Shade => {
            let input = s.slot(d.input).to_vec();
            shade(
                scene,
                u,
                &s.gbuffer_current,
                &input,
                &mut s.image,
                &mut s.stored,
            );
        }
    }
}

/// One whole frame: swap G-buffers, then run the schedule.
pub fn render_frame(scene: &Scene, settings: &Settings, frame: u32, s: &mut FrameState) {
    let u = settings.frame_uniforms(scene, s.width, s.height, frame);
    s.begin_frame();
    for d in settings.schedule() {
        run_dispatch(scene, &u, &d, s);
    }
}
