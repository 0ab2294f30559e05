//! Pass `visibility` (Bitterli et al. 2020, sec. 4.3 and sec. 6). Twin of
//! `shaders/visibility.wgsl`.

use crate::traversal::occluded;
use rayon::prelude::*;
use restir_frame::*;
use restir_scene::Scene;

/// W := 0 where the selected light is occluded, so that a reservoir only holds samples its
/// own surface sees.
pub fn visibility(scene: &Scene, gbuf: &[GBufferEntry], res: &mut [Reservoir]) {
    res.par_iter_mut()
        .enumerate()
        .for_each(|(i, r)| visibility_pixel(scene, &gbuf[i], r));
}

/// One pixel's reservoir `r` at its surface `g`.
pub fn visibility_pixel(scene: &Scene, g: &GBufferEntry, r: &mut Reservoir) {
    if g.hit != 0 && r.light != NO_LIGHT {
        if r.w > 0.0 && occluded(scene, g, r.sample()) {
            r.w = 0.0;
        }
        r.visible = 1;
    }
}

/// The dispatch on the CPU state (`restir_cpu::run_dispatch` finds it by pass name).
pub fn run(scene: &Scene, _u: &FrameUniforms, d: &Dispatch, state: &mut FrameState) {
    let mut out = std::mem::take(state.slot_mut(d.output));
    visibility(scene, &state.gbuffer_current, &mut out);
    *state.slot_mut(d.output) = out;
}
