//! Pass `temporal_reuse` (Bitterli et al. 2020, sec. 4.2, Alg. 4-6; the M cap of sec. 6).
//! Twin of `shaders/temporal_reuse.wgsl`.

use crate::geometry::{project, similar, v3};
use crate::point_lights::PointLights;
use crate::reuse::{reuse_pixel, same_surface, Receiver, ReceiverWord, ReuseHooks, Source};
use glam::Vec3;
use rayon::prelude::*;
use restir_frame::rng::*;
use restir_frame::*;
use restir_scene::motion::object_motion_apply;
use restir_scene::Scene;
use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

/// The previous frame's reservoir with its light index translated into this frame's
/// list; a reservoir whose light is gone keeps its confidence M and holds nothing.
pub fn translated(scene: &Scene, u: &FrameUniforms, r: Reservoir) -> Reservoir {
    let mut r = r;
    if r.light == NO_LIGHT {
        return r;
    }
    r.light = if crate::defect(u) == Defect::NoLightTranslation as u32 {
        // The previous index read as a current one (and past the list's end, as none).
        if r.light < u.light_count {
            r.light
        } else {
            NO_LIGHT
        }
    } else {
        scene.light_links[r.light as usize].to_current
    };
    if r.light == NO_LIGHT {
        r.w = 0.0;
    }
    r
}

/// The previous frame's pixel that saw surface point g (moved `offset` pixels): moved
/// back with its object, seen by the previous camera, on the same object and passing the
/// similarity test; None for a disocclusion (or off screen).
pub fn reprojected(
    scene: &Scene,
    u: &FrameUniforms,
    g: &GBufferEntry,
    gbuf_prev: &[GBufferEntry],
    offset: (i32, i32),
) -> Option<usize> {
    let was = match u.objects_still {
        1 => v3(g.position),
        _ => object_motion_apply(&scene.objects[g.object as usize], v3(g.position)),
    };
    let (px, py, depth) = project(&u.prev_camera, u.width, u.height, was)?;
    let (x, y) = (px as i32 + offset.0, py as i32 + offset.1);
    if x < 0 || y < 0 || x >= u.width as i32 || y >= u.height as i32 {
        return None;
    }
    let j = (y as u32 * u.width + x as u32) as usize;
    (similar(g, &gbuf_prev[j], depth) && gbuf_prev[j].object == g.object).then_some(j)
}

/// Whether segment a-b meets box m widened by `margin` (slab test; a zero direction
/// component is replaced by a tiny one so that no 0 * inf arises): it must never answer
/// "misses" for a segment that meets the box.
pub fn segment_meets_box(a: Vec3, b: Vec3, m: &MovedBox, margin: f32) -> bool {
    let d = b - a;
    let d = Vec3::select(d.cmpeq(Vec3::ZERO), Vec3::splat(1e-30), d);
    let inv = Vec3::ONE / d;
    let ta = (v3(m.min) - margin - a) * inv;
    let tb = (v3(m.max) + margin - a) * inv;
    let (lo, hi) = (ta.min(tb), ta.max(tb));
    let near = lo.x.max(lo.y).max(lo.z);
    let far = hi.x.min(hi.y).min(hi.z);
    near <= far && far >= 0.0 && near <= 1.0
}

/// Whether this frame's visibility of sample y from surface g is the previous frame's:
/// its light is where it was (corner and edges bitwise, so the point is too) and the
/// segment, widened by twice the ray's offset, meets no object that moved. Then a
/// reservoir of an unchanged surface (bitwise last frame's) that holds the sample tells this
/// surface sees it.
pub fn visibility_unchanged(scene: &Scene, u: &FrameUniforms, g: &GBufferEntry, y: Sample) -> bool {
    // A still frame: every light where it was, in the same place in the list, nothing moved.
    // Debug builds still check, so that a frame wrongly taken as still is caught.
    if u.still != 0 {
        debug_assert!(
            light_and_segment_unchanged(scene, u, g, y),
            "an unchanged source needs a ray: a still frame whose light or objects moved"
        );
        return true;
    }
    light_and_segment_unchanged(scene, u, g, y)
}

/// The test of `visibility_unchanged` outside still frames.
fn light_and_segment_unchanged(
    scene: &Scene,
    u: &FrameUniforms,
    g: &GBufferEntry,
    y: Sample,
) -> bool {
    let k = scene.light_links[y.light as usize].to_previous;
    if k == NO_LIGHT {
        return false;
    }
    let (l, was) = (
        &scene.lights[y.light as usize],
        &scene.prev_lights[k as usize],
    );
    let shape = |l: &Light| [l.position, l.edge1, l.edge2].map(v3);
    if shape(l) != shape(was) {
        return false;
    }
    let p = crate::geometry::light_point(l, y.uv);
    let margin = 2.0 * crate::geometry::ray_eps(g, p);
    let moved = &scene.moved[..u.moved_count as usize];
    !moved
        .iter()
        .any(|m| segment_meets_box(v3(g.position), p, m, margin))
}

/// The temporal pass's hooks into the shared reuse code (`shaders/temporal_reuse.wgsl`'s),
/// with the pixels' point-light visibility words, this frame's and the previous frame's,
/// and the receiver's, which its rays add to (with point lights alone).
pub struct TemporalHooks<'a>(pub &'a [u32], pub &'a [u32], pub Option<ReceiverWord>);

impl ReuseHooks for TemporalHooks<'_> {
    fn point_words(&self) -> &[u32] {
        self.0
    }
    fn previous_word(&self, pixel: u32) -> u32 {
        self.1[pixel as usize]
    }
    /// The receiver's rays from its own surface add to its word.
    fn receiver_word(&self) -> Option<&ReceiverWord> {
        self.2.as_ref()
    }
    fn visibility_unchanged(
        &self,
        scene: &Scene,
        u: &FrameUniforms,
        g: &GBufferEntry,
        y: Sample,
    ) -> bool {
        visibility_unchanged(scene, u, g, y)
    }
}

/// In a still frame (`FrameUniforms::still`: nothing moved, no permutation) the
/// reprojected pixel's surface is the receiver's, bitwise; a source that is not (never
/// seen) is rejected, so that every valid source is unchanged and no combination needs a
/// shadow ray (the shader's pipeline is then built without them).
pub fn unchanged_sources_only(u: &FrameUniforms) -> bool {
    u.still != 0
}

/// The temporal neighbour's offset: with `temporal_permutation` -1..1 in x and y from
/// draw 2 of the receiver's key, else none.
pub fn permutation(u: &FrameUniforms, key: u32) -> (i32, i32) {
    if u.temporal_permutation == 0 {
        return (0, 0);
    }
    let r = rng_u32(key, 2);
    ((r % 3) as i32 - 1, ((r / 3) % 3) as i32 - 1)
}

/// Combine the pixel's reservoir with the previous frame's at the reprojected pixel.
pub fn temporal_reuse(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    gbuf_prev: &[GBufferEntry],
    stored: &[Reservoir],
    input: &[Reservoir],
    out: &mut [Reservoir],
    (words, previous): (&mut [u32], &[u32]),
) {
    // Source 0: the pixel's own reservoir; 1: the stored one at the reprojected pixel,
    // its confidence capped at `temporal_cap` times the pixel's own.
    let unchanged_only = unchanged_sources_only(u);
    let source = |q: &Receiver, n: u32| {
        let mut s = Source {
            valid: true,
            g: q.g,
            previous: false,
            r: q.own,
            draw: 0,
            unchanged: false,
            pixel: q.pixel,
            prev_pixel: NO_PIXEL,
        };
        if n == 0 {
            return s;
        }
        s.valid = false;
        s.draw = 1;
        s.pixel = NO_PIXEL;
        let j = reprojected(scene, u, &q.g, gbuf_prev, permutation(u, q.key));
        // A surface bitwise last frame's sees what it saw where nothing moved
        // (`visibility_unchanged`, asked per light).
        let unchanged = j.is_some_and(|j| same_surface(&q.g, &gbuf_prev[j]));
        if let Some(j) = j.filter(|_| unchanged || !unchanged_only) {
            s.valid = true;
            // The reservoir's targets are the previous frame's: its surface, lights.
            s.g = gbuf_prev[j];
            s.prev_pixel = j as u32;
            s.previous = true;
            if crate::defect(u) == Defect::PrevTargetAtCurrent as u32 {
                (s.g, s.previous) = (q.g, false);
            }
            s.r = translated(scene, u, stored[j]);
            s.r.m = s.r.m.min(u.temporal_cap * q.own.m);
            s.unchanged = unchanged;
        }
        s
    };
    let points = PointLights::new(scene);
    // The receiver's word (`receiver_word`), where its rays may add to it (a still frame
    // has none): every ray from the receiver's surface asks it first. Elsewhere (a still
    // frame's rays, which only a defect traces) they read the words as the pass began.
    let records = u.point_targets != 0 && !unchanged_only;
    let began = words.to_vec();
    // The shader runs over the pixels that see geometry alone (`active_pixels`).
    out.par_iter_mut()
        .zip(words.par_iter_mut())
        .enumerate()
        .filter(|(i, _)| gbuf[*i].hit != 0)
        .for_each(|(i, (o, w))| {
            let word = |w| ReceiverWord {
                pixel: i as u32,
                word: AtomicU32::new(w),
            };
            let hooks = TemporalHooks(&began, previous, records.then(|| word(*w)));
            let sp = (scene, points.as_ref(), &hooks as &dyn ReuseHooks);
            let (x, y) = crate::pixel(u, i);
            let key = rng_key(x, y, u.frame, PASS_ID_TEMPORAL, u.seed);
            *o = reuse_pixel(sp, u, i, gbuf, input, key, 2, unchanged_only, source);
            if let Some(r) = &hooks.2 {
                *w = r.word.load(Relaxed);
            }
        });
}

/// The dispatch on the CPU state (`restir_cpu::run_dispatch` finds it by pass name).
pub fn run(scene: &Scene, u: &FrameUniforms, d: &Dispatch, state: &mut FrameState) {
    let mut out = std::mem::take(state.slot_mut(d.output));
    let mut words = std::mem::take(&mut state.point_visibility);
    let (g, gp) = (&state.gbuffer_current, &state.gbuffer_previous);
    temporal_reuse(
        scene,
        u,
        g,
        gp,
        &state.stored,
        state.slot(d.input),
        &mut out,
        (&mut words, &state.point_visibility_previous),
    );
    state.point_visibility = words;
    *state.slot_mut(d.output) = out;
}

#[cfg(test)]
mod tests {
    use crate::run_dispatch;
    use restir_frame::*;

    /// The moved-box test answers "meets" for every shadow ray that meets a box: the ray
    /// starts `hit_eps` off the surface and ends `ray_eps` short of the light, so each of
    /// its points is within `hit_eps` of the segment x-y, which the margin of twice the
    /// ray's offset holds. Without the margin the test misses some of them.
    #[test]
    fn the_moved_box_margin_holds_every_shadow_ray_that_meets_the_box() {
        use super::segment_meets_box;
        use crate::geometry::{hit_eps, ray_eps, v3};
        use glam::Vec3;
        let f = |i: u32, k: u32| restir_frame::rng::rng_f32(i, k);
        let v = |i: u32, k: u32, s: f32| {
            Vec3::new(f(i, k) - 0.5, f(i, k + 1) - 0.5, f(i, k + 2) - 0.5) * s
        };
        let (mut met, mut missed_without) = (0, 0);
        for i in 0..100_000 {
            let g = GBufferEntry {
                position: v(i, 0, 4.0).into(),
                normal: v(i, 3, 1.0).normalize().into(),
                depth: 1.0 + 9.0 * f(i, 6),
                hit: 1,
                ..Default::default()
            };
            let (x, y) = (v3(g.position), v(i, 7, 20.0));
            let o = x + v3(g.normal) * hit_eps(&g);
            let (to, e) = (y - o, ray_eps(&g, y));
            let tmax = to.length() - e;
            if !(tmax > 0.0) {
                continue;
            }
            let end = o + to.normalize() * tmax;
            // A box of up to one offset across, up to 1.5 offsets off the ray.
            let c = o.lerp(end, f(i, 10)) + v(i, 11, 3.0 * e);
            let half = Vec3::splat(0.5 * e * f(i, 14));
            let m = MovedBox {
                min: (c - half).into(),
                max: (c + half).into(),
                ..Default::default()
            };
            if segment_meets_box(o, end, &m, 0.0) {
                met += 1;
                assert!(
                    segment_meets_box(x, y, &m, 2.0 * e),
                    "ray {i} meets the box; the test missed it"
                );
                missed_without += !segment_meets_box(x, y, &m, 0.0) as u32;
            }
        }
        eprintln!("{met} rays met boxes, {missed_without} missed without the margin");
        assert!(
            met > 5_000 && missed_without > 100,
            "{met} rays met boxes, {missed_without} missed without the margin"
        );
    }

    /// Every buffer after each of 4 frames of `file` at 40x30, `still` forced to the value
    /// given; and whether `Scene::frame_uniforms` set it in every frame.
    fn frames(file: &str, settings: &Settings, still: bool) -> (Vec<Vec<u8>>, bool) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenes")
            .join(file);
        let scene = restir_scene::load_scene(&path).unwrap();
        let (mut s, mut out, mut set) = (FrameState::new(40, 30), Vec::new(), true);
        for f in 0..4 {
            let scene = scene.at(f);
            let mut u = scene.frame_uniforms(settings, 40, 30, f);
            set &= u.still == 1;
            u.still = still as u32;
            s.begin_frame();
            for d in settings.schedule() {
                run_dispatch(&scene, &u, &d, &mut s);
            }
            out.push(s.buffers().iter().flat_map(|(_, b)| b.to_vec()).collect());
        }
        (out, set)
    }

    /// `still` forced on frames whose lights move: unchanged sources then need rays, and the
    /// CPU twin's check says so (debug builds, as tests are).
    #[test]
    #[cfg(debug_assertions)]
    #[should_panic(expected = "an unchanged source needs a ray")]
    fn still_forced_where_lights_move_is_caught() {
        let settings = Settings {
            unbiased: true,
            spatial_radius: 6.0,
            ..Settings::default()
        };
        frames("moving_lights.toml", &settings, true);
    }

    /// In a still frame taking only unchanged temporal sources rejects none that the general
    /// combination takes, and (debug assertions) none of them needs a ray: every buffer
    /// is bitwise the same.
    #[test]
    fn still_frames_equal_the_general_combination() {
        let modes = [
            (false, Mis::OneOverZ),
            (true, Mis::OneOverZ),
            (true, Mis::Pairwise),
        ];
        for (unbiased, mis) in modes {
            let settings = Settings {
                unbiased,
                mis,
                spatial_radius: 6.0,
                ..Settings::default()
            };
            let (general, set) = frames("seed_checker.toml", &settings, false);
            assert!(set, "the seed scene is still in every frame");
            let (still, _) = frames("seed_checker.toml", &settings, true);
            for (f, (a, b)) in general.iter().zip(&still).enumerate() {
                assert!(a == b, "unbiased {unbiased} {mis:?}: frame {f} differs");
            }
        }
    }
}
