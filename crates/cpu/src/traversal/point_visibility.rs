//! The point-light visibility words' reader (`point_visibility`), part of the twin of
//! `shaders/shared/traversal.wgsl`: the reuse passes and `shade` ask it for a shadow ray.

use super::occluded_from;
use crate::geometry::light_point;
use restir_frame::*;
use restir_scene::Scene;

/// `occluded_from` from surface `g`, pixel `pixel`'s (`NO_PIXEL`: the previous frame's),
/// to a point of light `l` (sample `y`, as its frame saw it: `previous`): with point lights
/// alone, from the pixel's `point_visibility` word in `words` where it holds the answer
/// (pass `visibility` keeps them), else traced (a defect may trace the previous frame's
/// rays in this frame's geometry).
pub fn occluded_at(
    (scene, u, words): (&Scene, &FrameUniforms, &[u32]),
    pixel: u32,
    g: &GBufferEntry,
    l: &Light,
    y: Sample,
    previous: bool,
) -> bool {
    if u.point_targets != 0 && !previous && pixel != NO_PIXEL && y.light < POINT_TARGET_TABLE {
        let word = words[pixel as usize];
        let bit = 1u32 << y.light;
        if word & bit != 0 {
            return word & (bit << 16) == 0;
        }
    }
    let geometry_previous =
        previous && crate::defect(u) != Defect::PrevVisibilityCurrentGeometry as u32;
    occluded_from(scene, g, light_point(l, y.uv), geometry_previous)
}

/// What a `point_visibility` word says of the light at `bit`: 0 nothing, 1 visible, 2
/// blocked.
pub fn word_answer(word: u32, bit: u32) -> u32 {
    match (word & bit != 0, word & (bit << 16) != 0) {
        (false, _) => 0,
        (true, true) => 1,
        (true, false) => 2,
    }
}
