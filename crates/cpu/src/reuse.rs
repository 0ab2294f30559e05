//! Combining reservoirs (docs/design.md section 3; Bitterli et al. 2020, sec. 4, Alg. 4-6),
//! written once for temporal and spatial reuse: the twin of `shaders/shared/reuse.wgsl`.
//! A pass lists its sources; [`reuse`] combines them in every MIS mode.

use crate::geometry::{luminance, target_fn, unshadowed};
use crate::point_lights::PointLights;
use crate::traversal::occluded;
use restir_frame::rng::replaces;
use restir_frame::*;
use restir_scene::Scene;

/// Whether reservoir r is known to see sample y from its surface, so that a pixel sharing
/// that surface, or holding that same sample, needs no shadow ray for it.
pub fn sees(r: &Reservoir, y: Sample) -> bool {
    r.visible == 1 && holds(r, y)
}

/// Streaming combination of reservoirs at pixel q (docs/design.md section 3, step 1).
#[derive(Clone, Copy, Default)]
struct Combine {
    w_sum: f32,
    m_sum: f32,
    y: Sample,
    /// Which input the selected sample came from.
    source: u32,
    p_sel: f32,
    /// The receiver's random key: draw i of it decides candidate i's selection.
    key: u32,
    /// Where every light is a point (at most 16), the receiver's target of each, computed
    /// at once (`PointLights`).
    points: Option<[f32; 16]>,
}

impl Combine {
    fn new(key: u32, points: Option<[f32; 16]>) -> Self {
        Combine {
            y: Sample::NONE,
            key,
            points,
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
        draw: u32,
    ) {
        self.m_sum += r.m;
        if r.light == NO_LIGHT {
            return;
        }
        let ph = self.target(scene, gq, r.sample());
        let mut w = ph * r.w * r.m;
        if crate::defect(u) == Defect::NoNeighborW as u32 && index != 0 {
            w = ph * r.m;
        }
        if u.reuse_visibility != 0 && index != 0 && w > 0.0 && occluded(scene, gq, r.sample()) {
            w = 0.0;
        }
        self.stream(r.sample(), w, ph, index, draw);
    }
    /// The receiver's target p_hat_q(y): from the point lights' table, else computed. (A
    /// memo of the targets by sample, for sources holding the same one, gained the
    /// twin's reuse passes 0-3% by 2026-12-23, `scripts/fast_paths.sh`: removed.)
    fn target(&self, scene: &Scene, gq: &GBufferEntry, y: Sample) -> f32 {
        if let Some(t) = &self.points {
            return t[y.light as usize];
        }
        target_fn(scene, gq, y)
    }
    /// Streaming weighted reservoir sampling of one candidate, kept with probability
    /// w / w_sum exactly.
    fn stream(&mut self, y: Sample, w: f32, p: f32, index: u32, draw: u32) {
        let before = self.w_sum;
        self.w_sum += w;
        if w > 0.0 && replaces(w, before, self.w_sum, self.key, draw) {
            self.y = y;
            self.source = index;
            self.p_sel = p;
        }
    }
    /// Biased 1/M weight (step 2); `visible`: the pixel is known to see the selected sample.
    fn biased(&self, visible: bool) -> Reservoir {
        let w = if self.y.light != NO_LIGHT {
            self.w_sum / (self.m_sum * self.p_sel)
        } else {
            0.0
        };
        Reservoir {
            light: self.y.light,
            uv: self.y.uv,
            w,
            m: self.m_sum,
            visible: visible as u32,
        }
    }
}

/// Light `light` (an index into this frame's list) as a source's frame saw it: for a
/// source of the previous frame (temporal reuse) the previous frame's copy, through the
/// light-id translation; None where the light did not exist then.
pub fn source_light(scene: &Scene, previous: bool, light: u32) -> Option<&Light> {
    if !previous {
        return Some(&scene.lights[light as usize]);
    }
    let k = scene.light_links[light as usize].to_previous;
    (k != NO_LIGHT).then(|| &scene.prev_lights[k as usize])
}

/// p_i(y): a source surface's target in the source's own frame (`source_light`): a sample
/// is a light and a point of it, which moves with it (no Jacobian: docs/estimators.md).
pub fn source_target(scene: &Scene, src: &GBufferEntry, previous: bool, y: Sample) -> f32 {
    source_light(scene, previous, y.light)
        .map_or(0.0, |l| luminance(unshadowed(scene, src, l, y.uv)))
}

/// Bitwise equal position and normal: every shadow ray from one is the other's too.
pub fn same_surface(a: &GBufferEntry, b: &GBufferEntry) -> bool {
    let bits = |v: [f32; 3]| v.map(f32::to_bits);
    bits(a.position) == bits(b.position) && bits(a.normal) == bits(b.normal)
}

/// Every field bitwise equal (the entry's words): every target at one is the other's.
pub fn same_entry(a: &GBufferEntry, b: &GBufferEntry) -> bool {
    let bits = |v: [f32; 3]| v.map(f32::to_bits);
    same_surface(a, b)
        && bits(a.albedo) == bits(b.albedo)
        && bits(a.view) == bits(b.view)
        && a.depth.to_bits() == b.depth.to_bits()
        && (a.hit, a.object, a.gloss) == (b.hit, b.object, b.gloss)
}

/// Whether reservoir r holds sample y (the same light and point) with W > 0, so that its
/// surface sees it (the unbiased invariant).
pub fn holds(r: &Reservoir, y: Sample) -> bool {
    r.sample() == y && r.w > 0.0
}

/// One reservoir offered to a combination, with the surface it was made at.
#[derive(Clone, Copy)]
pub struct Source {
    /// False for a rejected neighbour (off screen, dissimilar surface): not combined.
    pub valid: bool,
    pub g: GBufferEntry,
    /// `g` and `r` are the previous frame's (temporal reuse): the source's targets and
    /// shadow rays use the previous frame's lights.
    pub previous: bool,
    pub r: Reservoir,
    /// The draw of the receiver's key that decides whether its sample is selected.
    pub draw: u32,
    /// Its surface is bitwise the receiver's: each sees what the other holds.
    pub unchanged: bool,
    /// The pixel whose surface this frame's `g` is, or `NO_PIXEL` (the previous frame's).
    pub pixel: u32,
    /// The previous frame's pixel whose surface `g` is (temporal reuse's source), or
    /// `NO_PIXEL`.
    pub prev_pixel: u32,
}

/// Combines sources 0..count at the pixel with G-buffer entry `gq`, for every MIS mode.
/// `source(n)` lists them: n = 0 is the pixel's own (canonical) reservoir, 1..count the
/// reused ones. `unchanged_only`: every valid source is unchanged and whose visibility is unchanged,
/// so none needs a ray (the shader compiles its tracing out; here it is checked).
#[allow(clippy::too_many_arguments)]
pub fn reuse(
    ctx: ReuseCtx,
    u: &FrameUniforms,
    gq: &GBufferEntry,
    key: u32,
    count: u32,
    unchanged_only: bool,
    source: impl Fn(u32) -> Source,
) -> Reservoir {
    // Listed once here (the shader keeps the first and lists the others again at each
    // use, since lavapipe zeroes a per-thread array for every thread): listing them at
    // each use (neighbour offsets, G-buffer reads, similarity tests) cost the CPU twin's
    // unbiased frame 14%. The list
    // is the thread's scratch, not a new one each pixel; the pixel's own target of the
    // selected sample is p_sel (the same value, one evaluation fewer).
    SCRATCH.with_borrow_mut(|(listed, targets)| {
        listed.clear();
        listed.extend((0..count).map(&source));
        reuse_listed(ctx, u, gq, key, unchanged_only, listed, targets)
    })
}

thread_local! {
    /// `reuse`'s sources and their targets at the selected sample.
    static SCRATCH: std::cell::RefCell<(Vec<Source>, Vec<f32>)> = Default::default();
}

/// What a reuse pass adds to the shared code: the WGSL passes' hook functions, which
/// `shaders/shared/reuse.wgsl` calls and each pass file defines.
pub trait ReuseHooks: Sync {
    /// Whether this frame's visibility of sample y from surface g is the previous
    /// frame's, so that an unchanged source's reservoir tells what g sees.
    fn visibility_unchanged(
        &self,
        scene: &Scene,
        u: &FrameUniforms,
        g: &GBufferEntry,
        y: Sample,
    ) -> bool;
    /// The pixels' point-light visibility words (`point_visibility`), which the reuse
    /// passes read.
    fn point_words(&self) -> &[u32];
    /// Pixel `pixel`'s point-light visibility word in the previous frame
    /// (`source_occluded`).
    fn previous_word(&self, pixel: u32) -> u32;
    /// The receiver's word, where the pass records its rays' answers (`records_words`).
    fn receiver_word(&self) -> Option<&ReceiverWord>;
}

/// A reuse pass's scene, its point lights' wide targets and its hooks.
pub type ReuseCtx<'a> = (&'a Scene, Option<&'a PointLights>, &'a dyn ReuseHooks);

/// `reuse_listed` with pairwise MIS.
fn pairwise_listed(
    (scene, hooks): (&Scene, &dyn ReuseHooks),
    u: &FrameUniforms,
    gq: &GBufferEntry,
    key: u32,
    unchanged_only: bool,
    listed: &[Source],
) -> Reservoir {
    let (own, count) = (&listed[0], listed.len() as u32);
    // The valid neighbours are counted in the loop that lists their rays.
    let (mut k, mut need) = (0, Bits::default());
    for n in (1..count).filter(|&n| listed[n as usize].valid) {
        k += 1;
        let s = &listed[n as usize];
        pairwise_needs_rays((scene, hooks), u, &mut need, gq, &own.r, s, n);
    }
    assert_no_rays(u, unchanged_only, need);
    let blocked = trace_pairs((scene, u, hooks), listed, need, &own.r);
    let mut pw = Pairwise::new(k, key, scene, gq, &own.r);
    for (n, s) in listed.iter().enumerate().skip(1) {
        if s.valid {
            pw.neighbor((scene, u), gq, &own.r, s, n as u32, blocked);
        }
    }
    pw.finish(&own.r, own.draw)
}

/// `reuse` over its listed sources; `targets` is scratch for p_n(y).
fn reuse_listed(
    (scene, points, hooks): ReuseCtx,
    u: &FrameUniforms,
    gq: &GBufferEntry,
    key: u32,
    unchanged_only: bool,
    listed: &[Source],
    targets: &mut Vec<f32>,
) -> Reservoir {
    let count = listed.len() as u32;
    // By reference: copying each source at each use had cost the twin's unbiased
    // spatial and temporal passes 3-5%.
    let source = |n: u32| &listed[n as usize];
    let own = source(0);
    if u.unbiased != 0 && u.mis == MIS_PAIRWISE {
        return pairwise_listed((scene, hooks), u, gq, key, unchanged_only, listed);
    }
    let mut c = Combine::new(key, points.map(|p| p.targets(gq)));
    c.add(scene, u, gq, &own.r, 0, own.draw);
    // A source on the receiver's own surface (temporal reuse under a still camera).
    let mut unchanged_res = None;
    for n in 1..count {
        let s = source(n);
        if s.valid {
            c.add(scene, u, gq, &s.r, n, s.draw);
            if s.unchanged {
                unchanged_res = Some(s.r);
            }
        }
    }
    if u.unbiased == 0 {
        // Known where the sample is the pixel's own light, or comes from its unchanged surface
        // that saw it.
        let known = u.reuse_visibility != 0
            || sees(&own.r, c.y)
            || unchanged_res
                .is_some_and(|t| sees(&t, c.y) && hooks.visibility_unchanged(scene, u, gq, c.y));
        return c.biased(known);
    }
    let mut mis = MisSum::default();
    if c.y.light != NO_LIGHT {
        // Sources that need no shadow ray join the sums now; those that need one after
        // the trace, at target 0 where it hit.
        let mut need = Bits::default();
        // The pixel's own target at y is p_sel: `target_fn` at the pixel, so the same bits.
        targets.clear();
        targets.push(c.p_sel);
        if mis.add_unless_ray(
            (scene, hooks),
            u,
            gq,
            c.p_sel,
            &own.r,
            0,
            &c,
            unchanged_res.as_ref(),
        ) {
            need.set(0);
        }
        for n in 1..count {
            let s = source(n);
            let unchanged_res = s.unchanged.then_some(&own.r);
            let p = if s.valid {
                source_target(scene, &s.g, s.previous, c.y)
            } else {
                0.0
            };
            targets.push(p);
            if s.valid && mis.add_unless_ray((scene, hooks), u, &s.g, p, &s.r, n, &c, unchanged_res)
            {
                need.set(n);
            }
        }
        assert_no_rays(u, unchanged_only, need);
        trace_sources((scene, u, hooks), &mut mis, (listed, targets), need, &c);
    }
    mis.finish(u, &c)
}

/// With `unchanged_only` no ray is listed, unless a defect broke the invariant that makes
/// unchanged sources need none (a reservoir with W > 0 sees its sample).
fn assert_no_rays(u: &FrameUniforms, unchanged_only: bool, need: Bits) {
    let free = !unchanged_only || crate::defect(u) != Defect::None as u32;
    debug_assert!(
        free || need.first().is_none(),
        "an unchanged source needs a ray"
    );
}

/// The pixel that receives a combination.
pub struct Receiver {
    /// Its pixel's index.
    pub pixel: u32,
    pub g: GBufferEntry,
    pub key: u32,
    pub own: Reservoir,
}

/// The whole of a reuse pass at pixel i, one that sees geometry (the callers skip the
/// others, as the shaders run over `gbuffer`'s list): it combines `count` sources, listed by `source(receiver, n)`, with the random numbers of
/// `key` (the pixel's `rng_key` for its pass; `unchanged_only` as in [`reuse`]).
#[allow(clippy::too_many_arguments)]
pub fn reuse_pixel(
    ctx: ReuseCtx,
    u: &FrameUniforms,
    i: usize,
    gbuf: &[GBufferEntry],
    input: &[Reservoir],
    key: u32,
    count: u32,
    unchanged_only: bool,
    source: impl Fn(&Receiver, u32) -> Source,
) -> Reservoir {
    let g = gbuf[i];
    let own = input[i];
    let q = Receiver {
        pixel: i as u32,
        g,
        key,
        own,
    };
    reuse(ctx, u, &g, q.key, count, unchanged_only, |n| source(&q, n))
}

mod mis;
pub use mis::ReceiverWord;
use mis::{source_occluded, trace_sources, MisSum};

mod pairwise;
pub use pairwise::pair_share;
use pairwise::{pairwise_needs_rays, trace_pairs, Bits, Pairwise};

#[cfg(test)]
mod tests;
