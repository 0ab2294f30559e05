//! The visibility-aware MIS weights of a combination (docs/design.md section 3, step 3):
//! the sums over the source pixels, and the shadow rays they need. Part of `reuse`.

use super::{holds, source_light, Bits, Combine, ReuseHooks, Source};
use crate::geometry::light_point;
use crate::traversal::{occluded_from, word_answer};
use restir_frame::*;
use restir_scene::Scene;
use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

/// The visibility-aware MIS sums of step 3, over the source pixels of the combined reservoirs.
#[derive(Clone, Copy, Default)]
pub(super) struct MisSum {
    /// Sum of M_i over sources with p'_i(y) > 0.
    z: f32,
    /// Sum of M_i p'_i(y).
    denom: f32,
    /// p'_j(y) of the source the sample came from.
    p_from: f32,
    /// p'_q(y) > 0 at the pixel itself.
    canonical_sees: bool,
}

/// The shadow rays of a combination are listed first and traced afterwards, as the shader
/// does (its lockstep threads then trace together; docs/design.md section 3). Traces the
/// rays `need` names (bit n: from source n's surface to sample y as source n's frame saw
/// it) and adds each of those sources to the MIS sums, at target 0 where its ray hit, in
/// the order of n.
pub(super) fn trace_sources(
    (scene, u, hooks): (&Scene, &FrameUniforms, &dyn ReuseHooks),
    mis: &mut MisSum,
    (listed, targets): (&[Source], &[f32]),
    need: Bits,
    c: &Combine,
) {
    let (mut left, y) = (need, c.y);
    // Source 0 (the pixel) joins first: where it does not see y, W is 0 whatever the
    // other sources add, so their rays would change nothing.
    while let Some(n) = left.first().filter(|&n| n == 0 || mis.canonical_sees) {
        left.clear(n);
        let s = listed[n as usize];
        let l = source_light(scene, s.previous, y.light).expect("a needed ray has its light");
        let pixels = (s.pixel, s.prev_pixel);
        let p = if source_occluded((scene, u, hooks), pixels, &s.g, (l, s.previous), y) {
            0.0
        } else {
            targets[n as usize]
        };
        mis.add(u, s.r.m, p, n, c);
    }
}

impl MisSum {
    /// Adds source `index` (its reservoir's M is `m`) at target p = p'_index(y): 0 where
    /// its shadow ray to the selected sample hit.
    fn add(&mut self, u: &FrameUniforms, m: f32, p: f32, index: u32, c: &Combine) {
        if p > 0.0 || crate::defect(u) == Defect::ZWithoutVisibility as u32 {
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
    /// Adds source `index` (surface src, reservoir r, target p = p_index(y) unshadowed)
    /// unless it must first trace a shadow ray to the selected sample: then returns true,
    /// and `trace_sources` adds it after the ray. In unbiased mode every reservoir with
    /// W > 0 holds a sample its own surface sees (the visibility pass, this combination
    /// and shading keep that invariant), so a source that holds the selected sample (the
    /// one it came from, at least) needs no ray.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn add_unless_ray(
        &mut self,
        (scene, hooks): (&Scene, &dyn ReuseHooks),
        u: &FrameUniforms,
        src: &GBufferEntry,
        p: f32,
        r: &Reservoir,
        index: u32,
        c: &Combine,
        unchanged_res: Option<&Reservoir>,
    ) -> bool {
        // With reuse visibility the selected sample is also known to be visible at the
        // pixel itself (index 0). `unchanged_res` is the reservoir of a source with a bitwise
        // identical surface (temporal reuse under a still camera): what it holds, this
        // surface sees too, where nothing that moved is in the way.
        let known = holds(r, c.y)
            || (u.reuse_visibility != 0 && index == 0)
            || unchanged_res
                .is_some_and(|t| holds(t, c.y) && hooks.visibility_unchanged(scene, u, src, c.y));
        if !known && p > 0.0 {
            return true;
        }
        self.add(u, r.m, p, index, c);
        false
    }
    pub(super) fn finish(&self, u: &FrameUniforms, c: &Combine) -> Reservoir {
        let mut w = 0.0;
        if c.y.light != NO_LIGHT && self.canonical_sees {
            if u.mis == MIS_BALANCE {
                if self.denom > 0.0 {
                    // Two ratios of like quantities: w_sum * p_from overflowed f32 next to
                    // a light touching the floor (touching_light.toml).
                    w = (c.w_sum / c.p_sel) * (self.p_from / self.denom);
                }
            } else if self.z > 0.0 {
                w = c.w_sum / (self.z * c.p_sel);
            }
        }
        // Unbiased: W > 0 only where the pixel sees the sample (canonical_sees).
        Reservoir {
            light: c.y.light,
            uv: c.y.uv,
            w,
            m: c.m_sum,
            visible: 1,
        }
    }
}

/// `occluded_at` from source surface g (this frame's pixel `pixel`, or the previous
/// frame's `prev_pixel`) to sample y of light `l` as the source's frame saw it
/// (`previous`): a ray from the previous frame's surface from that frame's
/// `point_visibility` word where it holds the answer (`previous_words`). That frame's pass
/// `visibility` (or, with `keep_words`, an earlier still frame's, of the same surface)
/// traced the same segment in the same geometry (the surface's G-buffer entry, the light
/// where it was then, that frame's tree), so the answer is the ray's. A defect
/// that traces the previous frame's rays in this frame's geometry reads no word.
pub(super) fn source_occluded(
    (scene, u, hooks): (&Scene, &FrameUniforms, &dyn ReuseHooks),
    (pixel, prev_pixel): (u32, u32),
    g: &GBufferEntry,
    (l, previous): (&Light, bool),
    y: Sample,
) -> bool {
    // The light's index in the source's frame's list (`SourceLight::index` in WGSL).
    let index = if previous {
        scene.light_links[y.light as usize].to_previous
    } else {
        y.light
    };
    let broken = crate::defect(u) == Defect::PrevVisibilityCurrentGeometry as u32;
    let (known, record) = word_known((u, hooks), (pixel, prev_pixel), (index, previous), y);
    if known != 0 {
        return known == 2;
    }
    let blocked = occluded_from(scene, g, light_point(l, y.uv), previous && !broken);
    if let Some((r, bit)) = record {
        let w = r.word.load(Relaxed) | bit | if blocked { 0 } else { bit << 16 };
        r.word.store(w, Relaxed);
    }
    blocked
}

/// `source_occluded`'s answer from a word (1 visible, 2 blocked), or 0: the ray is traced,
/// at one call for every path as in the WGSL (where lavapipe's lockstep threads would
/// trace once a call), with the receiver's word and its bit for it where it records. A
/// defect that traces the previous frame's rays in this frame's geometry reads no
/// previous word.
fn word_known<'a>(
    (u, hooks): (&FrameUniforms, &'a dyn ReuseHooks),
    (pixel, prev_pixel): (u32, u32),
    (index, previous): (u32, bool),
    y: Sample,
) -> (u32, Option<(&'a ReceiverWord, u32)>) {
    let broken = crate::defect(u) == Defect::PrevVisibilityCurrentGeometry as u32;
    if u.point_targets != 0
        && previous
        && prev_pixel != NO_PIXEL
        && u.previous_words == 1
        && index < POINT_TARGET_TABLE
        && !broken
    {
        let known = word_answer(hooks.previous_word(prev_pixel), 1u32 << index);
        if known != 0 {
            return (known, None);
        }
    }
    let receiver = hooks.receiver_word().filter(|r| r.pixel == pixel);
    if let Some(r) = receiver.filter(|_| !previous && index < POINT_TARGET_TABLE) {
        let bit = 1u32 << index;
        return (word_answer(r.word.load(Relaxed), bit), Some((r, bit)));
    }
    if u.point_targets != 0 && !previous && pixel != NO_PIXEL && y.light < POINT_TARGET_TABLE {
        // `occluded_at`'s word.
        let word = hooks.point_words()[pixel as usize];
        return (word_answer(word, 1u32 << y.light), None);
    }
    (0, None)
}

/// The receiver's `point_visibility` word while a pass that records its rays' answers
/// combines its sources (reuse.wgsl's `receiver_word`; temporal reuse, with point lights
/// alone): written back after, where a ray from the receiver's surface to a point light
/// added to it, so that the passes after it and the next frame (`previous_words`) read the
/// answer. Each thread writes its own pixel's word alone, and temporal reuse reads no other
/// pixel's this frame: no thread order matters. (Spatial reuse reads its neighbours' words,
/// so it records none.)
pub struct ReceiverWord {
    pub pixel: u32,
    pub word: AtomicU32,
}
