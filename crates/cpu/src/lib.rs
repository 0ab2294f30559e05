//! The CPU twin: each pass of `shaders/<name>.wgsl` as a Rust function of the same name
//! in `<name>.rs`, with the same inputs and the same random numbers, and each shared WGSL
//! file `shaders/shared/<stem>.wgsl` as `<stem>.rs` (docs/design.md section 5); plus the
//! exact reference integrator.

pub mod geometry;
pub mod lights;
pub mod reference;
pub mod reuse;
pub mod traversal;

pub mod gbuffer;
pub mod initial_ris;
pub mod presample_lights;
pub mod shade;
pub mod spatial_reuse;
pub mod temporal_reuse;
pub mod visibility;

pub use gbuffer::{gbuffer, gbuffer_pixel};
pub use initial_ris::initial_ris;
pub use presample_lights::presample_lights;
pub use reference::reference;
pub use shade::shade;
pub use spatial_reuse::spatial_reuse;
pub use temporal_reuse::temporal_reuse;
pub use visibility::visibility;

use restir_frame::*;
use restir_scene::Scene;

fn pixel(u: &FrameUniforms, i: usize) -> (u32, u32) {
    (i as u32 % u.width, i as u32 / u.width)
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
    let u = scene.frame_uniforms(settings, s.width, s.height, frame);
    s.begin_frame();
    for d in settings.schedule() {
        run_dispatch(scene, &u, &d, s);
    }
}
