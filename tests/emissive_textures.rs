//! Emission textures: a textured emitter's radiance at a point is its emission times its
//! texture there, where the camera sees it (shade's `emitted`) and where a light sample
//! or the reference's points fall (`unshadowed`, through `emitter_textures`). Expected
//! values are decoded here from the texel bytes. GPU = CPU and verify:
//! scenes/clearcoat.toml (tests/gpu_vs_cpu.rs, tests/verify.rs).

mod common;
use common::textures::*;
use common::*;
use restir_frame::*;

const EMISSION: [f64; 3] = [2.0, 1.0, 0.5];

/// An emitter filling the view, facing the camera (+z): u right, v up, so pixel (x, y)
/// of an n x n image sees (u, v) = ((x + 0.5) / n, 1 - (y + 0.5) / n).
fn panel(texture: &str) -> String {
    format!(
        "[materials.glow]\nalbedo = [0.0, 0.0, 0.0]\nemission = {EMISSION:?}\nemission_texture = \"{texture}\"
[[quads]]\norigin = [-2.0, -2.0, 0.0]\nedge_u = [4.0, 0.0, 0.0]\nedge_v = [0.0, 4.0, 0.0]\nmaterial = \"glow\"\n"
    )
}

/// The camera sees each texel's centre at its pixel, times the emission (the panel
/// lights nothing it can see: it is alone and flat).
#[test]
fn the_camera_sees_each_texel_times_the_emission() {
    let dir = tmp("emission-texels");
    let s = load(&dir, &panel("tex.png")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.emitter_textures.len(), 2, "the quad's two triangles");
    let u = s.frame_uniforms(&Settings::default(), 4, 4, 0);
    assert_eq!(u.emissive_textures, 1);
    let img = restir_cpu::reference(&s, &u);
    let t = texels();
    for y in 0..4 {
        for x in 0..4 {
            let texel = t[((3 - y) * 4 + x) as usize];
            for c in 0..3 {
                let want = EMISSION[c] * linear(texel[c]);
                let got = img[(y * 4 + x) as usize][c] as f64;
                assert!(
                    (got - want).abs() < 1e-5,
                    "pixel ({x}, {y}) channel {c}: {got} against {want}"
                );
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A light sample's colour is the texture at its point: both triangles of the quad (the
/// second runs from the far corner, its coordinates (1 - a, 1 - b)) at texel centres.
#[test]
fn a_light_point_takes_the_texel_under_it() {
    let dir = tmp("emission-points");
    let s = load(&dir, &panel("tex.png")).unwrap_or_else(|e| panic!("{e}"));
    let t = texels();
    for (tri, x, y) in [
        (0, 0, 0),
        (0, 1, 2),
        (0, 2, 0),
        (1, 3, 3),
        (1, 2, 1),
        (1, 3, 1),
    ] {
        let (u, v) = ((x as f32 + 0.5) / 4.0, (y as f32 + 0.5) / 4.0);
        let (a, b) = if tri == 0 { (u, v) } else { (1.0 - u, 1.0 - v) };
        let got = restir_cpu::textures::emitter_colour(&s, tri, a, b);
        let texel = t[(y * 4 + x) as usize];
        for c in 0..3 {
            let want = linear(texel[c]);
            assert!(
                (got[c] as f64 - want).abs() < 1e-5,
                "triangle {tri} texel ({x}, {y}) channel {c}: {} against {want}",
                got[c]
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A floor under an emitter of one colour c everywhere: the reference equals the
/// untextured emitter's times c, channel by channel (same samples: the power and the
/// reference's local importance scale alike), so the lookup reaches every point of the
/// reference's Monte Carlo, and the light's power is its mean.
#[test]
fn a_uniform_texture_scales_the_light_it_gives() {
    let dir = tmp("emission-uniform");
    let c = [200u8, 90, 30];
    image::RgbImage::from_pixel(3, 2, image::Rgb(c))
        .save(dir.join("flat.png"))
        .unwrap();
    let scene = |textured: bool| {
        let tex = if textured {
            "emission_texture = \"flat.png\"\n"
        } else {
            ""
        };
        let text = format!(
            "[film]\nwidth = 16\nheight = 16\nexposure = 1.0
[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]\nview_width = 4.0
[materials.floor]\nalbedo = [0.5, 0.5, 0.5]
[materials.glow]\nalbedo = [0.0, 0.0, 0.0]\nemission = [1.0, 1.0, 1.0]\n{tex}
[[quads]]\norigin = [-2.0, -2.0, 0.0]\nedge_u = [4.0, 0.0, 0.0]\nedge_v = [0.0, 4.0, 0.0]\nmaterial = \"floor\"
[[quads]]\norigin = [-0.5, -0.5, 1.0]\nedge_u = [0.0, 1.0, 0.0]\nedge_v = [1.0, 0.0, 0.0]\nmaterial = \"glow\"\n"
        );
        let path = dir.join(format!("s{textured}.toml"));
        std::fs::write(&path, text).unwrap();
        restir_scene::load_scene(&path).unwrap_or_else(|e| panic!("{e}"))
    };
    let (plain, textured) = (scene(false), scene(true));
    let lum: f64 = (0..3).map(|k| linear(c[k]) * LUMINANCE[k] as f64).sum();
    assert!((textured.emitter_textures[0].mean as f64 - lum).abs() < 1e-5);
    let u = plain.frame_uniforms(&Settings::default(), 16, 16, 0);
    let (a, b) = (
        restir_cpu::reference(&plain, &u),
        restir_cpu::reference(&textured, &u),
    );
    let mut lit = 0;
    for (p, t) in a.iter().zip(&b) {
        for k in 0..3 {
            let want = p[k] as f64 * linear(c[k]);
            assert!(
                (t[k] as f64 - want).abs() <= 1e-5 * want + 1e-9,
                "{t:?} against {p:?}"
            );
        }
        lit += (p[1] > 0.0) as u32;
    }
    assert!(lit > 200, "only {lit} pixels lit");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_emission_texture_needs_an_emission() {
    let dir = tmp("emission-needs");
    let body = panel("tex.png").replace("emission = [2.0, 1.0, 0.5]\n", "");
    let e = load(&dir, &body).err().expect("taken").to_string();
    assert!(
        e.contains("materials.glow.emission_texture") && e.contains("needs an emission"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
