//! Pass `spatial_reuse` (Bitterli et al. 2020, sec. 4.2-4.3, Alg. 4-6). Twin of
//! `shaders/spatial_reuse.wgsl`.

use crate::geometry::similar;
use crate::point_lights::PointLights;
use crate::reuse::{reuse_pixel, Receiver, ReceiverWord, ReuseHooks, Source};
use restir_frame::rng::*;
use restir_frame::*;
use restir_scene::Scene;

mod offsets;
use offsets::{first_offsets, neighbor_offset_wide};

/// The neighbour offset of draw k: uniform in a disk of radius R, rounded to a pixel
/// (`neighbor_offset_wide` computes four at once, to the same bits).
pub fn neighbor_offset(key: u32, k: u32, radius: f32) -> (i32, i32) {
    let r = radius * rng_f32(key, 2 * k).sqrt();
    let theta = 2.0 * std::f32::consts::PI * rng_f32(key, 2 * k + 1);
    (
        floor_to_i32(r * theta.cos() + 0.5),
        floor_to_i32(r * theta.sin() + 0.5),
    )
}

/// `v.floor() as i32` without a call to libm's `floorf` (baseline x86-64 has no rounding
/// instruction): truncate, then step down where that rounded up (negative fractions).
fn floor_to_i32(v: f32) -> i32 {
    let t = v as i32;
    t.saturating_sub(((t as f32) > v) as i32)
}

/// k: the neighbours of a pixel whose reservoir is `own`, more for one without temporal
/// history (M at most the candidate count: disoccluded, or the first frame). M counts
/// which sources were valid (geometry, neighbour draws), never what samples they hold, so
/// choosing k by it keeps every combination unbiased.
pub fn neighbor_count(u: &FrameUniforms, own: &Reservoir) -> u32 {
    let fresh = own.m <= u.candidates as f32;
    if fresh && u.disocclusion_neighbors > u.spatial_neighbors {
        u.disocclusion_neighbors
    } else {
        u.spatial_neighbors
    }
}

/// The neighbour at offset (dx, dy) of pixel i, where on screen and not the pixel itself.
fn neighbour_at(u: &FrameUniforms, i: usize, (dx, dy): (i32, i32)) -> Option<usize> {
    let (x, y) = crate::pixel(u, i);
    let (nx, ny) = (x as i32 + dx, y as i32 + dy);
    let outside = nx < 0 || ny < 0 || nx >= u.width as i32 || ny >= u.height as i32;
    (!((dx == 0 && dy == 0) || outside)).then(|| (ny as u32 * u.width + nx as u32) as usize)
}

/// Combine with k neighbours drawn uniformly in a disk of radius R; run n times,
/// ping-ponging the reservoir slots.
pub fn spatial_reuse(
    scene: &Scene,
    u: &FrameUniforms,
    iteration: u32,
    gbuf: &[GBufferEntry],
    input: &[Reservoir],
    out: &mut [Reservoir],
    words: &[u32],
) {
    let pass_id = PASS_ID_SPATIAL + iteration;
    let radius = u.spatial_radius;
    let at = |i, d| neighbour_at(u, i, d);
    let key = |i: usize| {
        let (x, y) = crate::pixel(u, i);
        rng_key(x, y, u.frame, pass_id, u.seed)
    };
    let points = PointLights::new(scene);
    let hooks = SpatialHooks(words);
    let sp = (scene, points.as_ref(), &hooks as &dyn ReuseHooks);
    let prefetching = crate::fast::on(crate::fast::Path::Prefetch);
    crate::par_pixels_tiled(out, u.width as usize, |i| {
        // The shader runs over the pixels that see geometry alone (`active_pixels`).
        if gbuf[i].hit == 0 {
            return None;
        }
        // This pixel's first draws, planned by the pixel before it where that was the one
        // before in memory; each pixel asks the cache for the next one's neighbours, whose
        // G-buffer and reservoir loads had stalled 9% of a frame (perf).
        let k = key(i);
        let first = match PLANNED.get() {
            _ if gbuf[i].hit == 0 => [(0, 0); 8],
            (pk, pr, d) if (pk, pr) == (k, radius.to_bits()) => d,
            _ => first_offsets(k, radius),
        };
        if i + 1 < gbuf.len() && gbuf[i + 1].hit != 0 && prefetching {
            let next_key = key(i + 1);
            let next = first_offsets(next_key, radius);
            let n = (neighbor_count(u, &input[i + 1]) as usize).min(8);
            for &d in &next[..n] {
                if let Some(j) = at(i + 1, d) {
                    prefetch(&gbuf[j].normal);
                    prefetch(&input[j]);
                }
            }
            PLANNED.set((next_key, radius.to_bits(), next));
        }
        // Source 0: the pixel's own reservoir; n >= 1: neighbour draw n - 1, valid when it
        // lies on screen, is not the pixel itself and passes the similarity test.
        let source = |q: &Receiver, n: u32| {
            let mut s = Source {
                valid: n == 0,
                g: q.g,
                previous: false,
                r: q.own,
                draw: 2 * neighbor_count(u, &q.own) + n,
                unchanged: false,
                pixel: q.pixel,
                prev_pixel: NO_PIXEL,
            };
            if n == 0 {
                return s;
            }
            let d = match first.get(n as usize - 1) {
                Some(&d) => d,
                None => neighbor_offset_wide(q.key, n - 1, radius),
            };
            if let Some(j) = at(i, d).filter(|&j| similar(&q.g, &gbuf[j], q.g.depth)) {
                s.valid = true;
                s.g = gbuf[j];
                s.r = input[j];
                s.pixel = j as u32;
            }
            s
        };
        let count = neighbor_count(u, &input[i]) + 1;
        Some(reuse_pixel(sp, u, i, gbuf, input, k, count, false, source))
    });
}

/// The spatial pass's hooks into the shared reuse code (`shaders/spatial_reuse.wgsl`'s),
/// with the pixels' point-light visibility words.
pub struct SpatialHooks<'a>(pub &'a [u32]);

impl ReuseHooks for SpatialHooks<'_> {
    fn point_words(&self) -> &[u32] {
        self.0
    }
    /// No spatial source is the receiver's unchanged surface, so this hook is never asked.
    fn visibility_unchanged(
        &self,
        _: &Scene,
        _: &FrameUniforms,
        _: &GBufferEntry,
        _: Sample,
    ) -> bool {
        false
    }
    /// No spatial source is the previous frame's, so this hook is never asked.
    fn previous_word(&self, _: u32) -> u32 {
        0
    }
    /// Neighbours read each other's words in this pass: none is written.
    fn receiver_word(&self) -> Option<&ReceiverWord> {
        None
    }
}

/// A key, a radius's bits and the first eight draws of the two (they depend on nothing
/// else).
type Plan = (u32, u32, [(i32, i32); 8]);

thread_local! {
    /// The plan of the pixel after the last one on this thread, made by that last one.
    static PLANNED: std::cell::Cell<Plan> = const { std::cell::Cell::new((0, u32::MAX, [(0, 0); 8])) };
}

/// Asks the cache for the line holding `v` (a hint: no effect on any value).
fn prefetch<T>(v: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch reads nothing the program sees; the pointer is a reference's.
    unsafe {
        use std::arch::x86_64::*;
        _mm_prefetch::<_MM_HINT_T0>((v as *const T).cast());
    }
}

/// The dispatch on the CPU state (`restir_cpu::run_dispatch` finds it by pass name).
pub fn run(scene: &Scene, u: &FrameUniforms, d: &Dispatch, state: &mut FrameState) {
    let mut out = std::mem::take(state.slot_mut(d.output));
    spatial_reuse(
        scene,
        u,
        d.iteration,
        &state.gbuffer_current,
        state.slot(d.input),
        &mut out,
        &state.point_visibility,
    );
    *state.slot_mut(d.output) = out;
}

#[cfg(test)]
mod tests {
    use super::floor_to_i32;

    #[test]
    fn floor_to_i32_is_floor_then_cast() {
        let mut v: Vec<f32> = vec![0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 2.5, -2.5, 1e-30, -1e-30];
        v.extend([
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            3e9,
            -3e9,
            -2147483648.0,
        ]);
        v.extend((-4000..4000).map(|i| i as f32 * 0.01137));
        // Next to integers (above and below, both signs) and to i32's ends.
        for k in [1.0f32, 2.0, 30.0, 2147483520.0, 2147483648.0, 2147483904.0] {
            for x in [k, -k] {
                v.extend([
                    f32::from_bits(x.to_bits() - 1),
                    x,
                    f32::from_bits(x.to_bits() + 1),
                ]);
            }
        }
        for x in v {
            assert_eq!(floor_to_i32(x), x.floor() as i32, "{x}");
        }
    }
}
