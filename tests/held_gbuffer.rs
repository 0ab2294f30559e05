//! A still frame right after the frame whose G-buffer is current holds that G-buffer on the
//! GPU instead of tracing it again (`GpuRenderer::render_frame`): it traces no primary ray,
//! and the state it leaves is bit for bit the one that tracing leaves. Any other frame (a
//! moving one, one out of order, the first after a state written from the host) traces.

mod common;
use common::*;
use restir_frame::*;
use restir_gpu::{GpuRenderer, StateTransfer};

const W: u32 = 48;
const H: u32 = 36;

/// The primary rays `gbuffer` traced in each frame of `order`, and the state after each,
/// through `render_frame` or, with `trace`, through `run` (which always traces).
fn frames(file: &str, s: &Settings, order: &[u32], trace: bool) -> Vec<(u64, FrameState)> {
    let ctx = gpu();
    let scene = scene(file);
    let mut g = GpuRenderer::new(&ctx, &scene, W, H).unwrap();
    let mut out = Vec::new();
    // The frame whose point-light visibility words the state holds, as `render_frame`
    // keeps it, so that both ways keep the same words.
    let mut words_of = None;
    for &f in order {
        let t = if trace {
            let at = scene.at(f);
            g.set_frame(&at);
            let mut u = at.frame_uniforms(s, W, H, f);
            set_words(&mut u, f, words_of);
            // `render_frame` copies the words that answer for the previous frame first.
            if u.previous_words == 1 {
                let mut st = g.read_state().unwrap();
                st.keep_previous_words(&u);
                g.write_state(&st).unwrap();
            }
            words_of = (u.point_targets != 0).then_some(f);
            g.begin_frame();
            g.run(&u, &s.schedule()).unwrap()
        } else {
            g.render_frame(&scene, s, f).unwrap()
        };
        let primary = t.rays.iter().find(|(p, _)| *p == Pass::Gbuffer).unwrap().1;
        out.push((primary, g.read_state().unwrap()));
    }
    out
}

/// Which frames of `order` hold their G-buffer: still, and right after the frame before.
fn held(file: &str, s: &Settings, order: &[u32]) -> Vec<bool> {
    let scene = scene(file);
    (0..order.len())
        .map(|k| {
            let f = order[k];
            let still = scene.at(f).frame_uniforms(s, W, H, f).still == 1;
            still && k > 0 && order[k - 1] + 1 == f
        })
        .collect()
}

#[test]
fn a_held_g_buffer_is_the_traced_one_bit_for_bit() {
    let s = Settings::default_mode();
    for (file, order) in [
        ("scenes/cornell_box.toml", vec![0, 1, 2, 3]),
        // Out of order: 5 after 1 and 2 after 6 trace.
        ("scenes/seed_checker.toml", vec![0, 1, 5, 6, 2]),
        // Moving frames, then the last one held: frame 16 copies frame 15's G-buffer, where
        // the buffer it overwrites holds frame 14's, seen from elsewhere.
        ("scenes/moving_camera.toml", (13..19).collect()),
    ] {
        let want = held(file, &s, &order);
        assert!(
            want.contains(&true) && want.contains(&false),
            "{file}: {want:?}"
        );
        let got = frames(file, &s, &order, false);
        let traced = frames(file, &s, &order, true);
        for (k, ((rays, a), (traced_rays, b))) in got.iter().zip(&traced).enumerate() {
            let what = format!("{file} frame {} (held: {})", order[k], want[k]);
            assert_eq!(*traced_rays, (W * H) as u64, "{what}: run traces");
            assert_eq!(*rays, if want[k] { 0 } else { (W * H) as u64 }, "{what}");
            for ((role, x), (_, y)) in a.buffers().into_iter().zip(b.buffers()) {
                assert!(x == y, "{what}: {role:?} differs from the traced frame's");
            }
        }
    }
}
