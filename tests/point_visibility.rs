//! The point-light visibility words (`point_visibility`, pass `visibility`): with point
//! lights alone, a pixel's shadow ray to a light is answered from its word in a frame
//! where nothing changed since the frame rendered before (`FrameUniforms::keep_words`).
//! An answer so kept is the one tracing gives: the images are bit for bit those of runs
//! that forget every word before each frame, in a still view (where the words save rays),
//! where the camera, objects or lights move, in a hold after motion, a replay without a
//! reset, a jump, and frames without point targets in between (where a word kept past a
//! change would be wrong). Temporal reuse's rays from the previous frame's surfaces are
//! answered from that frame's words (`FrameUniforms::previous_words`) whatever moved: the
//! same images, fewer rays under motion. The twin's; GPU = twin in tests/ray_counts.rs and
//! tests/gpu_vs_cpu.rs.

mod common;
use common::*;
use restir_frame::*;

const W: u32 = 64;
const H: u32 = 48;

/// Rays over a run: the visibility pass's, temporal reuse's and all passes'.
#[derive(Clone, Copy, Debug, Default)]
struct Rays {
    visibility: u64,
    temporal: u64,
    all: u64,
}

/// The last frame's image and its rays over frames `seq` (each with its settings) on one
/// state; `forget` clears every word, this frame's and the previous frame's, before each
/// frame.
fn run(file: &str, seq: &[(u32, Settings)], forget: bool) -> (Vec<[u32; 4]>, Rays) {
    let scene = scene(file);
    let mut st = FrameState::new(W, H);
    let mut rays = Rays::default();
    for (f, s) in seq {
        if forget {
            st.point_visibility.fill(0);
            st.point_visibility_previous.fill(0);
        }
        let run = restir_cpu::render_frame(&scene, s, *f, &mut st);
        for &(p, n) in &run.rays {
            rays.all += n;
            match p {
                Pass::Visibility => rays.visibility += n,
                Pass::TemporalReuse => rays.temporal += n,
                _ => {}
            }
        }
    }
    (st.image.iter().map(|p| p.map(f32::to_bits)).collect(), rays)
}

fn frames(range: std::ops::Range<u32>, s: &Settings) -> Vec<(u32, Settings)> {
    range.map(|f| (f, s.clone())).collect()
}

/// Runs `seq` keeping and forgetting the words; the images must agree, and the kept run
/// trace at most as many rays in each pass and in all. Returns both runs' rays.
fn agree(file: &str, seq: &[(u32, Settings)], what: &str) -> (Rays, Rays) {
    let (kept, k) = run(file, seq, false);
    let (traced, t) = run(file, seq, true);
    assert!(kept == traced, "{file}, {what}: the images differ");
    assert!(
        k.visibility <= t.visibility && k.temporal <= t.temporal && k.all <= t.all,
        "{file}, {what}: {k:?} against {t:?}"
    );
    (k, t)
}

#[test]
fn a_kept_answer_is_the_traced_one() {
    let pairwise_spatial = Settings {
        unbiased: true,
        mis: Mis::Pairwise,
        ..Settings::default()
    };
    for s in [Settings::default_mode(), pairwise_spatial] {
        // A still view: frame 0 traces every pixel's ray, the seven after it mostly repeat.
        let (kept, traced) = agree("scenes/seed_checker.toml", &frames(0..8, &s), "still");
        assert!(
            2 * kept.visibility < traced.visibility,
            "the still view traced {kept:?} of {traced:?} rays"
        );
        // Under motion temporal reuse reads the previous frame's words; after a replay or
        // a jump the words are another frame's, whose tree or lights differ.
        for file in ["scenes/moving_objects.toml", "scenes/moving_lights.toml"] {
            let (kept, traced) = agree(file, &frames(0..8, &s), "moving");
            assert!(
                kept.temporal < traced.temporal,
                "{file}: temporal reuse traced {kept:?} of {traced:?} rays"
            );
            let mut replay = frames(0..6, &s);
            replay.extend(frames(0..3, &s));
            agree(file, &replay, "a replay without a reset");
            let mut jump = frames(0..3, &s);
            jump.extend(frames(6..8, &s));
            agree(file, &jump, "a jump");
        }
        // The camera moves over frames 0-15 and holds from 16 (still against 15): frames
        // 16-19 keep their words.
        let camera = "scenes/moving_camera.toml";
        let (kept, traced) = agree(camera, &frames(0..20, &s), "a hold after motion");
        assert!(
            kept.visibility < traced.visibility && kept.temporal < traced.temporal,
            "the camera's run traced {kept:?} of {traced:?} rays"
        );
        let mut replay = frames(0..20, &s);
        replay.extend(frames(0..3, &s));
        agree(camera, &replay, "a replay without a reset");
        let mut jump = frames(0..4, &s);
        jump.extend(frames(17..19, &s));
        agree(camera, &jump, "a jump into the hold");
        // Frames 5-15 without point targets (the light tree) write no word.
        let tree = Settings {
            light_sampler: LightSamplerKind::Tree,
            ..s.clone()
        };
        let mut between = frames(0..5, &s);
        between.extend(frames(5..16, &tree));
        between.extend(frames(16..19, &s));
        agree(camera, &between, "frames without point targets between");
        // Frame 0 again after frames without point targets: no previous frame, no words.
        let mut restart = frames(0..4, &s);
        restart.extend(frames(4..8, &tree));
        restart.extend(frames(0..2, &s));
        agree(
            camera,
            &restart,
            "frame 0 after frames without point targets",
        );
    }
    temporal_reuse_adds_its_rays_to_the_receivers_word();
}

/// Under motion pass `visibility` starts each word afresh and asks one light a pixel;
/// temporal reuse adds its rays from the receiver's surface (`receiver_word`), so that
/// some words know more than one light after a moving frame. Called from the test above:
/// the twin counts rays per rayon thread, which a second test of this binary running
/// beside it would add to.
fn temporal_reuse_adds_its_rays_to_the_receivers_word() {
    let scene = scene("scenes/moving_camera.toml");
    let mut st = FrameState::new(W, H);
    for f in 0..3 {
        restir_cpu::render_frame(&scene, &Settings::default_mode(), f, &mut st);
    }
    let known = |w: &&u32| (**w & 0xffff).count_ones();
    let more = st.point_visibility.iter().filter(|w| known(w) > 1).count();
    assert!(more > 0, "no word knows more than one light");
    // And every answer a word holds is the ray's.
    let at = scene.at(2);
    for (i, (w, g)) in st
        .point_visibility
        .iter()
        .zip(&st.gbuffer_current)
        .enumerate()
    {
        for l in (0..16).filter(|&l| g.hit != 0 && w & (1 << l) != 0) {
            let position = restir_cpu::geometry::light_point(&at.lights[l], 0);
            let blocked = restir_cpu::traversal::occluded_from(&at, g, position, false);
            assert_eq!(w & (1 << (16 + l)) == 0, blocked, "pixel {i}, light {l}");
        }
    }
}
