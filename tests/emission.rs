//! Camera-visible emission against the scene's numbers, by hand: `shade::emitted` is shared
//! by the renderer and the reference, so neither can check it. An emitter seen from its
//! front shows exactly its material's emission, seen from its back nothing (one-sided),
//! on both backends and in the reference.

mod common;
use common::*;
use restir_frame::*;
use restir_gpu::{GpuRenderer, StateTransfer};

/// Two emissive squares side by side under an orthographic camera looking down -z: the
/// left one faces the camera (edge_u x edge_v = +z), the right one faces away. Black
/// (albedo 0), nothing else in the scene, so no pixel receives light.
const TWO_SIDES: &str = r#"
[film]
width = 16
height = 8
exposure = 1.0

[camera]
projection = "orthographic"
position = [0.0, 0.0, 10.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
view_width = 8.0

[materials.front]
albedo = [0.0, 0.0, 0.0]
emission = [2.0, 3.0, 4.0]

[materials.back]
albedo = [0.0, 0.0, 0.0]
emission = [5.0, 6.0, 7.0]

[[quads]]
origin = [-3.5, -1.5, 0.0]
edge_u = [3.0, 0.0, 0.0]
edge_v = [0.0, 3.0, 0.0]
material = "front"

[[quads]]
origin = [0.5, -1.5, 0.0]
edge_u = [0.0, 3.0, 0.0]
edge_v = [3.0, 0.0, 0.0]
material = "back"
"#;

#[test]
fn emitters_show_their_emission_from_the_front_and_nothing_from_the_back() {
    let scene = scene_from(TWO_SIDES);
    let (w, h) = (scene.film.width, scene.film.height);
    let s = Settings::default();
    let u = scene.frame_uniforms(&s, w, h, 0);
    // Pixel centres at x = -4 + (i + 0.5) / 2, y = 2 - (j + 0.5) / 2.
    let want = |i: u32, j: u32| {
        let (x, y) = (-4.0 + (i as f32 + 0.5) * 0.5, 2.0 - (j as f32 + 0.5) * 0.5);
        let inside = |x0: f32| x > x0 && x < x0 + 3.0 && y.abs() < 1.5;
        if inside(-3.5) {
            [2.0, 3.0, 4.0]
        } else {
            // The back of the right square, and the sky.
            [0.0; 3]
        }
    };
    let ctx = gpu();
    let mut g = GpuRenderer::new(&ctx, &scene, w, h).unwrap();
    g.render_frame(&scene, &s, 0).unwrap();
    let images = [
        ("reference", restir_cpu::reference(&scene, &u)),
        ("CPU twin", cpu_frames(&scene, &s, w, h, 1).image),
        ("GPU", g.read_state().unwrap().image),
    ];
    for (what, img) in &images {
        let mut front = 0;
        for j in 0..h {
            for i in 0..w {
                let px = img[(j * w + i) as usize];
                assert_eq!(px[..3], want(i, j), "{what}: pixel ({i}, {j})");
                front += (want(i, j)[0] > 0.0) as u32;
            }
        }
        assert_eq!(front, 6 * 6, "{what}: the front square covers 6 x 6 pixels");
    }
}
