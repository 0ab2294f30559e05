//! Alpha masks (glTF's alphaMode MASK): where a material's alpha times its texture's is
//! below its cutoff, camera and shadow rays pass; the alpha here is computed by hand.

mod common;
use common::textures::*;
use common::*;
use restir_frame::*;
use restir_scene::*;
use std::path::Path;

/// A 2 x 2 alpha texture: opaque at texels (0, 0) and (1, 1), holes at the others.
fn write_alpha_png(path: &Path) {
    let a = [255u8, 0, 0, 255];
    image::RgbaImage::from_fn(2, 2, |x, y| {
        image::Rgba([200, 200, 200, a[(y * 2 + x) as usize]])
    })
    .save(path)
    .unwrap();
}

/// The bilinear alpha of that texture at (u, v), repeating (computed here).
fn alpha_at(u: f64, v: f64) -> f64 {
    let a = |x: i64, y: i64| {
        if x.rem_euclid(2) == y.rem_euclid(2) {
            1.0
        } else {
            0.0
        }
    };
    let (x, y) = (u * 2.0 - 0.5, v * 2.0 - 0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (i, j) = (x0 as i64, y0 as i64);
    let top = a(i, j) * (1.0 - fx) + a(i + 1, j) * fx;
    let bottom = a(i, j + 1) * (1.0 - fx) + a(i + 1, j + 1) * fx;
    top * (1.0 - fy) + bottom * fy
}

/// An alpha-masked grille (cutoff 0.5) over the left half of a floor, a light to its
/// left: camera rays see the floor through its holes and shadow rays from the right half
/// of the floor reach the light through them, as the alpha computed here says.
#[test]
fn alpha_masked_holes_let_camera_and_shadow_rays_through() {
    let dir = tmp("texture-alpha");
    write_alpha_png(&dir.join("a.png"));
    let text = "[film]\nwidth = 32\nheight = 16\nexposure = 1.0
[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]\nview_width = 4.0
[materials.floor]\nalbedo = [0.5, 0.5, 0.5]
[materials.grille]\nalbedo = [1.0, 1.0, 1.0]\ntexture = \"a.png\"\nalpha_cutoff = 0.5
[[quads]]\norigin = [-2.0, -1.0, 0.0]\nedge_u = [4.0, 0.0, 0.0]\nedge_v = [0.0, 2.0, 0.0]\nmaterial = \"floor\"
[[quads]]\norigin = [-2.0, 1.0, 1.0]\nedge_u = [2.0, 0.0, 0.0]\nedge_v = [0.0, -2.0, 0.0]\nmaterial = \"grille\"
[[lights]]\nposition = [-3.0, 0.0, 2.0]\ncolor = [1.0, 1.0, 1.0]\nintensity = 1.0\n";
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let s = load_scene(&dir.join("s.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.alpha_mask);
    let u = s.frame_uniforms(&Settings::default(), 32, 16, 0);
    let mut g = vec![GBufferEntry::default(); 32 * 16];
    restir_cpu::gbuffer::gbuffer(&s, &u, &mut g);
    let img = restir_cpu::reference(&s, &u);
    let (mut holes, mut bars, mut lit, mut shadowed) = (0, 0, 0, 0);
    for y in 0..16 {
        for x in 0..32 {
            let k = y * 32 + x;
            let (px, py) = (-2.0 + (x as f64 + 0.5) / 8.0, 1.0 - (y as f64 + 0.5) / 8.0);
            let z = g[k].position[2];
            if px < 0.0 {
                // The grille's parameters: u along +x from x = -2, v down from y = 1.
                let a = alpha_at((px + 2.0) / 2.0, (1.0 - py) / 2.0);
                if a > 0.55 {
                    assert_eq!(z, 1.0, "pixel ({x}, {y}): the grille (alpha {a})");
                    bars += 1;
                } else if a < 0.45 {
                    assert_eq!(
                        z, 0.0,
                        "pixel ({x}, {y}): the floor through a hole (alpha {a})"
                    );
                    holes += 1;
                }
                continue;
            }
            // From the floor at (px, py, 0) to the light the ray meets z = 1 halfway.
            let (cx, cy) = ((px - 3.0) / 2.0, py / 2.0);
            let a = alpha_at((cx + 2.0) / 2.0, (1.0 - cy) / 2.0);
            if a > 0.55 {
                assert_eq!(
                    img[k][1], 0.0,
                    "pixel ({x}, {y}): in the bars' shadow (alpha {a})"
                );
                shadowed += 1;
            } else if a < 0.45 {
                assert!(
                    img[k][1] > 0.0,
                    "pixel ({x}, {y}): lit through a hole (alpha {a})"
                );
                lit += 1;
            }
        }
    }
    assert!(
        holes > 30 && bars > 30 && lit > 30 && shadowed > 30,
        "{holes} {bars} {lit} {shadowed}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// glTF's alphaMode MASK arrives as the cutoff over the base colour's alpha; bad values
/// in a scene file are refused by name.
#[test]
fn alpha_cutoffs_arrive_from_gltf_and_bad_ones_are_refused() {
    let dir = tmp("texture-alpha-gltf");
    gltf_square(&dir);
    let json = std::fs::read_to_string(dir.join("sq.gltf"))
        .unwrap()
        .replace(
            r#""baseColorFactor": [0.5, 1.0, 0.8, 1.0]"#,
            r#""baseColorFactor": [0.5, 1.0, 0.8, 0.8]"#,
        );
    let json = json.replace(
        r#""materials": [{"#,
        r#""materials": [{"alphaMode": "MASK", "alphaCutoff": 0.4, "#,
    );
    std::fs::write(dir.join("sq.gltf"), json).unwrap();
    let s = load(&dir, "[[meshes]]\nfile = \"sq.gltf\"\n").unwrap_or_else(|e| panic!("{e}"));
    let m = s.materials.iter().find(|m| m.texture != 0).unwrap();
    assert!(
        (m.alpha_cutoff - 0.5).abs() < 1e-6,
        "0.4 / 0.8: {}",
        m.alpha_cutoff
    );
    assert!(
        !s.notes.iter().any(|n| n.contains("alphaMode")),
        "{:?}",
        s.notes
    );
    for (extra, field) in [
        ("alpha_cutoff = 1.5\n", "materials.t.alpha_cutoff"),
        (
            "alpha_cutoff = 0.5\nemission = [1.0, 1.0, 1.0]\n",
            "materials.t.alpha_cutoff",
        ),
        ("alpha_cutoff = 0.5\nalpha = -1.0\n", "materials.t.alpha"),
    ] {
        let body = format!("{}{extra}{QUAD}", MATERIAL);
        let e = load(&dir, &body).err().expect("refused").to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
