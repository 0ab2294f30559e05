//! Pass `visibility` (Bitterli et al. 2020, sec. 4.3 and sec. 6). Twin of
//! `shaders/visibility.wgsl`.

use crate::traversal::occluded;
use rayon::prelude::*;
use restir_frame::*;
use restir_scene::Scene;

// A word holds a known bit and a visible bit for each light of a `POINT_TARGETS` frame.
const _: () = assert!(POINT_TARGET_TABLE <= 16);

/// W := 0 where the selected light is occluded, so that a reservoir only holds samples its
/// own surface sees; with point lights alone, each pixel's known answers in `words`
/// (`point_visibility`).
pub fn visibility(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    res: &mut [Reservoir],
    words: &mut [u32],
) {
    // The shader runs over the pixels that see geometry alone (`active_pixels`).
    res.par_iter_mut()
        .zip(words.par_iter_mut())
        .enumerate()
        .filter(|(i, _)| gbuf[*i].hit != 0)
        .for_each(|(i, (r, w))| visibility_pixel(scene, u, &gbuf[i], r, w));
}

/// One pixel's reservoir `r` at its surface `g`, and its point-light visibility word: kept
/// where it answers for this frame's surface (`keep_words`), else started afresh.
pub fn visibility_pixel(
    scene: &Scene,
    u: &FrameUniforms,
    g: &GBufferEntry,
    r: &mut Reservoir,
    stored_word: &mut u32,
) {
    let points = u.point_targets != 0;
    let keep = u.keep_words == 1;
    let mut word = if keep { *stored_word } else { 0 };
    let before = word;
    if g.hit != 0 && r.light != NO_LIGHT {
        if r.w > 0.0 && point_blocked(scene, points, &mut word, g, r.sample()) {
            r.w = 0.0;
        }
        r.visible = 1;
    }
    if points && (!keep || word != before) {
        *stored_word = word;
    }
}

/// Whether geometry blocks surface `g` from sample `y`: from `word` where it knows (point
/// lights alone, `points`), else traced (and, with point lights alone, added to `word`).
fn point_blocked(scene: &Scene, points: bool, word: &mut u32, g: &GBufferEntry, y: Sample) -> bool {
    if !points {
        return occluded(scene, g, y);
    }
    let bit = 1u32 << y.light;
    if *word & bit == 0 {
        *word |= bit | if occluded(scene, g, y) { 0 } else { bit << 16 };
    }
    *word & (bit << 16) == 0
}

/// The dispatch on the CPU state (`restir_cpu::run_dispatch` finds it by pass name).
pub fn run(scene: &Scene, u: &FrameUniforms, d: &Dispatch, state: &mut FrameState) {
    let mut out = std::mem::take(state.slot_mut(d.output));
    let mut words = std::mem::take(&mut state.point_visibility);
    visibility(scene, u, &state.gbuffer_current, &mut out, &mut words);
    state.point_visibility = words;
    *state.slot_mut(d.output) = out;
}
