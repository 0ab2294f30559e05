//! Base-colour textures: the G-buffer's albedo is the material's times its texture's
//! sRGB texels decoded and filtered bilinearly, row 0 at v = 0, repeating; a quad takes
//! its own parameters as texture coordinates, a mesh its `uvs`, a glTF file its TEXCOORD
//! and an OBJ file its `vt` (v flipped), all four alike. Expected values are decoded here
//! from the texel bytes, not by the renderer's code. GPU = CPU: tests/gpu_vs_cpu.rs.

mod common;
use common::textures::*;
use common::*;
use restir_frame::*;
use restir_scene::*;

const ALBEDO: [f64; 3] = [0.5, 1.0, 0.8];

/// The CPU twin's G-buffer albedo of an n x n image of `scene`.
fn albedos(scene: &Scene, n: u32) -> Vec<[f32; 3]> {
    let u = scene.frame_uniforms(&Settings::default(), n, n, 0);
    let mut g = vec![GBufferEntry::default(); (n * n) as usize];
    restir_cpu::gbuffer::gbuffer(scene, &u, &mut g);
    assert!(g.iter().all(|e| e.hit != 0), "every pixel sees the square");
    g.iter().map(|e| e.albedo).collect()
}

fn assert_close(what: &str, got: &[[f32; 3]], want: &[[f64; 3]]) {
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        for c in 0..3 {
            assert!(
                (g[c] as f64 - w[c]).abs() < 1e-5,
                "{what}: pixel {k} channel {c}: {} against {}",
                g[c],
                w[c]
            );
        }
    }
}

/// Pixel (x, y) of the 4 x 4 image sees texel (x, y)'s centre: its colour alone.
#[test]
fn each_texel_lands_on_its_pixel_times_the_albedo() {
    let dir = tmp("texture-texels");
    let s = load(&dir, &format!("{MATERIAL}{QUAD}")).unwrap_or_else(|e| panic!("{e}"));
    let t = texels();
    let want: Vec<[f64; 3]> = t
        .iter()
        .map(|b| [0, 1, 2].map(|c| ALBEDO[c] * linear(b[c])))
        .collect();
    assert_close("4 x 4", &albedos(&s, 4), &want);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The 8 x 8 image's pixels fall a quarter texel off the texel centres: each is 3/4 of
/// its nearest texel and 1/4 of the next one on each axis; at the borders the next one
/// is across the texture (it repeats).
fn bilinear_8x8() -> Vec<[f64; 3]> {
    let t = texels();
    // Pixel p of 8 on an axis: (texel, weight) pairs.
    let taps = |p: i32| -> [(usize, f64); 2] {
        let k = p / 2;
        let other = if p % 2 == 0 { k - 1 } else { k + 1 };
        [(k as usize, 0.75), (other.rem_euclid(4) as usize, 0.25)]
    };
    let mut want = Vec::new();
    for y in 0..8 {
        for x in 0..8 {
            let mut c = [0.0; 3];
            for (ty, wy) in taps(y) {
                for (tx, wx) in taps(x) {
                    for (ch, v) in c.iter_mut().enumerate() {
                        *v += wx * wy * linear(t[ty * 4 + tx][ch]);
                    }
                }
            }
            want.push([0, 1, 2].map(|ch| ALBEDO[ch] * c[ch]));
        }
    }
    want
}

#[test]
fn between_texel_centres_the_filter_is_bilinear_and_repeats() {
    let dir = tmp("texture-bilinear");
    let s = load(&dir, &format!("{MATERIAL}{QUAD}")).unwrap_or_else(|e| panic!("{e}"));
    assert_close("quad 8 x 8", &albedos(&s, 8), &bilinear_8x8());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The square as a mesh with `uvs`, as an OBJ file (`vt` counts v up from the image's
/// bottom row) and as a glTF file (TEXCOORD_0, v down) is textured as the quad is.
#[test]
fn a_mesh_an_obj_and_a_gltf_file_take_their_texture_coordinates_as_the_quad_does() {
    let dir = tmp("texture-assets");
    let want = bilinear_8x8();
    let mesh = load(&dir, &format!("{MATERIAL}{MESH}")).unwrap_or_else(|e| panic!("{e}"));
    assert_close("mesh", &albedos(&mesh, 8), &want);

    let obj = "mtllib m.mtl\nv -2 2 0\nv 2 2 0\nv -2 -2 0\nv 2 -2 0
vt 0 1\nvt 1 1\nvt 0 0\nvt 1 0\nusemtl t\nf 1/1 2/2 3/3\nf 2/2 4/4 3/3\n";
    std::fs::write(dir.join("m.obj"), obj).unwrap();
    std::fs::write(
        dir.join("m.mtl"),
        "newmtl t\nKd 0.5 1 0.8\nmap_Kd tex.png\n",
    )
    .unwrap();
    let s = load(&dir, "[[meshes]]\nfile = \"m.obj\"\n").unwrap_or_else(|e| panic!("{e}"));
    assert_close("OBJ", &albedos(&s, 8), &want);

    gltf_square(&dir);
    let s = load(&dir, "[[meshes]]\nfile = \"sq.gltf\"\n").unwrap_or_else(|e| panic!("{e}"));
    assert!(
        !s.notes.iter().any(|n| n.contains("baseColorTexture")),
        "{:?}",
        s.notes
    );
    assert_close("glTF", &albedos(&s, 8), &want);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// What a texture cannot be given with is refused, naming the field and the value.
#[test]
fn bad_textures_and_texture_coordinates_are_refused_by_name() {
    let dir = tmp("texture-errors");
    let sphere = "[[spheres]]\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nmaterial = \"t\"\n";
    let cases = [
        (
            format!("{}{QUAD}", MATERIAL.replace("tex.png", "gone.png")),
            "materials.t.texture",
            "gone.png",
        ),
        (
            format!("{}{QUAD}", MATERIAL.replace("tex.png", "scene.toml")),
            "materials.t.texture",
            "decoded",
        ),
        (
            format!("{MATERIAL}checker = {{ albedo = [0.1, 0.1, 0.1], size = 1.0 }}\n{QUAD}"),
            "materials.t.texture",
            "not both",
        ),
        (
            format!("{MATERIAL}{sphere}"),
            "spheres[0].material",
            "alpha-masked spheres",
        ),
        (
            format!("{MATERIAL}{}", MESH.replace(", [1.0, 1.0]]", "]")),
            "meshes[0].uvs",
            "one (u, v) per position",
        ),
        (
            format!("{MATERIAL}{}", MESH.replace("[1.0, 1.0]]", "[1.0, 1e9]]")),
            "meshes[0].uvs[3]",
            "finite",
        ),
    ];
    for (body, field, says) in cases {
        let Err(e) = load(&dir, &body) else {
            panic!("loaded: {body}");
        };
        let e = e.to_string();
        assert!(e.contains(field) && e.contains(says), "{field}: {e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A scene without textures holds no texture tables: its buffers are as they were.
#[test]
fn a_scene_without_textures_holds_no_texture_coordinates() {
    let s = scene("scenes/cornell_box.toml");
    assert!(s.textures.is_empty() && s.texel_quads.is_empty() && s.prim_uvs.is_empty());
    let s = scene("scenes/textured_box.toml");
    assert_eq!(s.prim_uvs.len(), s.primitives.len());
    assert_eq!(
        s.textures.len(),
        3,
        "the box's logo, the floor's and the grille"
    );
}

/// A glTF texture's KHR_texture_transform (offset and scale here; the rotation's sign is
/// the one the Khronos sample TextureTransformTest shows right, asset/gltf_prim.rs) moves
/// its coordinates: the square with offset (0.25, 0) and scale (0.5, 1) is textured as a
/// mesh whose coordinates are (0.5 u + 0.25, v), and no warning is left of it.
#[test]
fn a_gltf_texture_transform_moves_the_texture_coordinates() {
    let dir = tmp("texture-transform");
    gltf_square(&dir);
    let json = std::fs::read_to_string(dir.join("sq.gltf")).unwrap().replace(
        r#""baseColorTexture": {"index": 0}"#,
        r#""baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"offset": [0.25, 0.0], "scale": [0.5, 1.0]}}}"#,
    );
    let json = json.replace(
        r#"{"asset": {"version": "2.0"},"#,
        r#"{"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_texture_transform"],"#,
    );
    std::fs::write(dir.join("sq.gltf"), json).unwrap();
    let s = load(&dir, "[[meshes]]\nfile = \"sq.gltf\"\n").unwrap_or_else(|e| panic!("{e}"));
    assert!(
        !s.notes.iter().any(|n| n.contains("KHR_texture_transform")),
        "{:?}",
        s.notes
    );
    let moved = MESH.replace(
        "uvs = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]",
        "uvs = [[0.25, 0.0], [0.75, 0.0], [0.25, 1.0], [0.75, 1.0]]",
    );
    let want = load(&dir, &format!("{MATERIAL}{moved}")).unwrap_or_else(|e| panic!("{e}"));
    let want: Vec<[f64; 3]> = albedos(&want, 8).iter().map(|a| a.map(f64::from)).collect();
    assert_close("transformed", &albedos(&s, 8), &want);
    std::fs::remove_dir_all(&dir).unwrap();
}
