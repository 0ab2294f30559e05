//! The CPU twin: each pass of `shaders/<name>.wgsl` as a Rust function of the same name
//! in `<name>.rs`, with the same inputs and the same random numbers, and each shared WGSL
//! file `shaders/shared/<stem>.wgsl` as `<stem>.rs` (docs/design.md section 5); plus the
//! exact reference integrator.

pub mod fast;
pub mod geometry;
pub mod light_tree;
pub mod lights;
pub mod point_lights;
pub mod reference;
pub mod reuse;
pub mod textures;
pub mod traversal;

// One module per pass, `<pass name>.rs`, in the pass table's order; build.rs refuses a
// pass without its module here and writes `run_dispatch` from the table.
pub mod gbuffer;
pub mod initial_ris;
pub mod presample_lights;
pub mod shade;
pub mod spatial_reuse;
pub mod temporal_reuse;
pub mod visibility;
include!(concat!(env!("OUT_DIR"), "/passes.rs"));

pub use gbuffer::gbuffer_pixel;
pub use reference::reference;

use restir_frame::*;
use restir_scene::Scene;

/// Pixel i's (x, y) in a `u.width`-wide image.
pub(crate) fn pixel(u: &FrameUniforms, i: usize) -> (u32, u32) {
    (i as u32 % u.width, i as u32 / u.width)
}

/// What a frame of the twin took: each pass's wall-clock milliseconds and rays (spatial
/// iterations summed), in schedule order.
pub struct FrameRun {
    pub ms: Vec<(Pass, f64)>,
    pub rays: Vec<(Pass, u64)>,
}

/// One whole frame: swap G-buffers, then run the schedule.
/// Frame `frame` of the scene's animation (a still scene: any frame).
pub fn render_frame(
    scene: &Scene,
    settings: &Settings,
    frame: u32,
    state: &mut FrameState,
) -> FrameRun {
    let scene = &*scene.at(frame);
    let mut u = scene.frame_uniforms(settings, state.width, state.height, frame);
    state.start_frame(&mut u, frame);
    let mut times = Vec::new();
    let mut rays: Vec<(Pass, u64)> = Vec::new();
    for d in settings.schedule() {
        traversal::take_ray_count();
        let t = std::time::Instant::now();
        run_dispatch(scene, &u, &d, state);
        times.push((d.pass, t.elapsed().as_secs_f64() * 1e3));
        let n = traversal::take_ray_count();
        match rays.iter_mut().find(|(p, _)| *p == d.pass) {
            Some((_, sum)) => *sum += n,
            None => rays.push((d.pass, n)),
        }
    }
    state.words_of = (u.point_targets != 0).then_some(frame);
    FrameRun {
        ms: ms_per_pass(times),
        rays,
    }
}

/// `out[i] = f(i)` for every pixel i of a `width`-wide image where `f` gives a value (the
/// others are left: a pass's pixels that see no geometry), in parallel, over bands of
/// `BAND` rows, each walked in blocks of `BLOCK` columns: a pass that reads neighbours
/// within a radius (spatial reuse: 30 pixels) then finds most of them in the cache, where
/// whole rows swept the neighbourhoods past it (the seed at 800x600: the twin's spatial
/// pass 0.93x the time; the shaders' list of pixels goes down bands of 64 rows too, in
/// strips of 64 columns, `swizzled` in gbuffer.wgsl).
pub fn par_pixels_tiled<T: Send>(
    out: &mut [T],
    width: usize,
    f: impl Fn(usize) -> Option<T> + Sync,
) {
    use rayon::prelude::*;
    const BAND: usize = 64;
    const BLOCK: usize = 32;
    // Rayon splits the units (a band's block) in halves down to single ones, so that
    // each thread still walks consecutive blocks of a band while the last units are
    // shared out one at a time: ten whole bands (800x600) had left a core idle for up to
    // a band's time at the end of the pass.
    let (height, blocks) = (out.len() / width.max(1), width.div_ceil(BLOCK));
    let at = Shared(out.as_mut_ptr());
    (0..height.div_ceil(BAND) * blocks)
        .into_par_iter()
        .for_each(|unit| {
            let (y0, x0) = ((unit / blocks) * BAND, (unit % blocks) * BLOCK);
            for y in y0..(y0 + BAND).min(height) {
                for x in x0..(x0 + BLOCK).min(width) {
                    let i = y * width + x;
                    // SAFETY: the units cover each pixel of `out` once (its rows, the band's;
                    // its columns, the block's), so no two threads write one element.
                    if let Some(v) = f(i) {
                        unsafe { *at.get().add(i) = v };
                    }
                }
            }
        });
}

/// `out`'s elements, written by several threads at indices that never meet.
struct Shared<T>(*mut T);
// SAFETY: `par_pixels_tiled` writes each element through it from one thread only.
unsafe impl<T: Send> Sync for Shared<T> {}
impl<T> Shared<T> {
    fn get(&self) -> *mut T {
        self.0
    }
}

#[cfg(test)]
mod tests {
    /// Every pixel once, for sizes with partial bands and blocks, a single row or column.
    #[test]
    fn tiled_pixels_are_each_computed_once() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        for (w, h) in [(1, 1), (1, 130), (130, 1), (31, 65), (33, 129), (800, 600)] {
            let calls = AtomicUsize::new(0);
            let mut out = vec![usize::MAX; w * h];
            super::par_pixels_tiled(&mut out, w, |i| {
                calls.fetch_add(1, Ordering::Relaxed);
                Some(i)
            });
            assert_eq!(calls.into_inner(), w * h, "{w}x{h}");
            assert!(out.iter().enumerate().all(|(i, &v)| v == i), "{w}x{h}");
        }
    }
}

/// The frame's deliberately broken estimator (`Defect`), read where the twin implements
/// each: the constant 0 (none) in builds without restir-frame's `defects` feature, so that
/// no release build takes any of their branches.
#[inline(always)]
pub fn defect(u: &FrameUniforms) -> u32 {
    if restir_frame::DEFECTS {
        u.defect
    } else {
        0
    }
}
