//! The point-light visibility words (`point_visibility`, pass `visibility`): with point
//! lights alone, a pixel's shadow ray to a light is answered from its word in a frame
//! where nothing changed. An answer so kept is the one tracing gives: the images are bit
//! for bit those of runs that forget every word before each frame, in a still view (where
//! the words save rays) and where the camera, objects or lights move (where a word kept
//! past a change would be wrong). The twin's; GPU = twin in tests/ray_counts.rs and
//! tests/gpu_vs_cpu.rs.

mod common;
use common::*;
use restir_frame::*;

const W: u32 = 64;
const H: u32 = 48;
const FRAMES: u32 = 8;

/// The last frame's image and the visibility pass's rays over `FRAMES` frames; `forget`
/// clears every word before each frame.
fn run(file: &str, s: &Settings, forget: bool) -> (Vec<[f32; 4]>, u64) {
    let scene = scene(file);
    let mut st = FrameState::new(W, H);
    let mut rays = 0;
    for f in 0..FRAMES {
        if forget {
            st.point_visibility.fill(0);
        }
        let run = restir_cpu::render_frame(&scene, s, f, &mut st);
        rays += run
            .rays
            .iter()
            .filter(|(p, _)| *p == Pass::Visibility)
            .map(|(_, n)| n)
            .sum::<u64>();
    }
    (st.image, rays)
}

fn bits(image: &[[f32; 4]]) -> Vec<[u32; 4]> {
    image.iter().map(|p| p.map(f32::to_bits)).collect()
}

#[test]
fn a_kept_answer_is_the_traced_one() {
    let pairwise_spatial = Settings {
        unbiased: true,
        mis: Mis::Pairwise,
        ..Settings::default()
    };
    for s in [Settings::default_mode(), pairwise_spatial] {
        for file in [
            "scenes/seed_checker.toml",
            "scenes/moving_camera.toml",
            "scenes/moving_objects.toml",
            "scenes/moving_lights.toml",
        ] {
            let (kept, kept_rays) = run(file, &s, false);
            let (traced, traced_rays) = run(file, &s, true);
            assert!(bits(&kept) == bits(&traced), "{file}: the images differ");
            assert!(
                kept_rays <= traced_rays,
                "{file}: {kept_rays} > {traced_rays}"
            );
            if file == "scenes/seed_checker.toml" {
                // Frame 0 traces every pixel's ray; the seven later ones mostly repeat.
                assert!(
                    2 * kept_rays < traced_rays,
                    "{file}: the still view traced {kept_rays} of {traced_rays} rays"
                );
            }
        }
    }
}
