//! Asset materials in a TOML scene: an OBJ file's `mtllib` gives `Kd` as albedo and `Ke`
//! as emission (its emissive faces become lights), `map_Kd` as a texture (sampled:
//! tests/textures.rs), a glTF emissiveTexture as a per-point emission texture
//! (tests/emissive_textures.rs), and every asset gets a summary line and one warning per feature it holds that
//! is not read.

mod common;
use common::*;
use restir_scene::*;
use std::path::Path;

/// A scene file in `dir` whose one mesh (no material: the file's own) is `file`, loaded.
fn scene_with(dir: &Path, file: &str) -> Result<Scene, SceneError> {
    let text = format!(
        "[film]\nwidth = 8\nheight = 8\nexposure = 1.0\n[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nview_width = 4.0\n[[meshes]]\nfile = \"{file}\"\n"
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    load_scene(&path)
}

/// A PNG of `texels` (w x h, row by row) at `path`.
fn png(path: &Path, w: u32, texels: &[[u8; 3]]) {
    let h = texels.len() as u32 / w;
    image::RgbImage::from_fn(w, h, |x, y| image::Rgb(texels[(y * w + x) as usize]))
        .save(path)
        .unwrap();
}

/// The material of the primitive whose first corner is at height `z`.
fn material_at(s: &Scene, z: f32) -> restir_frame::Material {
    let p = s.primitives.iter().find(|p| p.p[2] == z).unwrap();
    s.materials[p.material as usize]
}

const OBJ: &str = "mtllib m.mtl
v 0 0 0\nv 1 0 0\nv 0 1 0
v 0 0 1\nv 1 0 1\nv 0 1 1
v 0 0 2\nv 1 0 2\nv 0 1 2
vn 0 0 1
usemtl red\nf 1//1 2//1 3//1
usemtl lamp\nf 4//1 5//1 6//1
usemtl painted\nf 7//1 8//1 9//1
";

const MTL: &str = "newmtl red\nKd 0.8 0.2 0.1\nKs 0.5 0.5 0.5
newmtl lamp\nKd 0.5 0.5 0.5\nKe 2 3 4
newmtl painted\nKd 1 0.5 1\nmap_Kd tex.png
";

#[test]
fn mtl_kd_and_ke_arrive_and_map_kd_is_a_texture() {
    let dir = tmp("mtl");
    std::fs::write(dir.join("m.obj"), OBJ).unwrap();
    std::fs::write(dir.join("m.mtl"), MTL).unwrap();
    png(&dir.join("tex.png"), 2, &[[255, 0, 0], [0, 0, 255]]);
    let s = scene_with(&dir, "m.obj").unwrap_or_else(|e| panic!("{e}"));
    let red = material_at(&s, 0.0);
    assert_eq!((red.albedo, red.emission), ([0.8, 0.2, 0.1], [0.0; 3]));
    let lamp = material_at(&s, 1.0);
    assert_eq!((lamp.albedo, lamp.emission), ([0.5; 3], [2.0, 3.0, 4.0]));
    // Kd times the texture, which the G-buffer samples.
    let painted = material_at(&s, 2.0);
    assert_eq!((painted.albedo, painted.texture), ([1.0, 0.5, 1.0], 1));
    assert_eq!((red.texture, lamp.texture), (0, 0));
    assert_eq!(s.textures.len(), 1);
    assert_eq!((s.textures[0].width, s.textures[0].height), (2, 1));
    assert_eq!(s.lights.len(), 1, "the Ke face is a light");
    assert_eq!(s.lights[0].emission, [2.0, 3.0, 4.0]);
    assert_eq!(
        s.notes[0],
        "m.obj: 3 triangles, 1 emitter, 3 materials, 1 texture, 0 cameras, 0 lights"
    );
    // Textures and vertex normals are read: no warning of them.
    assert!(
        !s.notes
            .iter()
            .any(|n| n.contains("map_Kd") || n.contains("vn")),
        "{:?}",
        s.notes
    );
    for w in ["Ks (specular) (material 0 'red')"] {
        let n = s
            .notes
            .iter()
            .filter(|n| n.starts_with("warning: m.obj: ") && n.contains(w));
        assert_eq!(n.count(), 1, "{w}: {:?}", s.notes);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_unreadable_mtllib_is_a_warning_and_the_mesh_then_needs_a_material() {
    let dir = tmp("mtl-missing");
    std::fs::write(dir.join("m.obj"), OBJ.replace("m.mtl", "gone.mtl")).unwrap();
    let Err(e) = scene_with(&dir, "m.obj") else {
        panic!("an OBJ mesh without readable materials loaded");
    };
    let e = e.to_string();
    assert!(e.contains("meshes[0].material") && e.contains("OBJ"), "{e}");
    // With a material of the scene's, it loads and says the library was not read.
    let text = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
    let text = text + "material = \"m\"\n[materials.m]\nalbedo = [0.5, 0.5, 0.5]\n";
    std::fs::write(dir.join("scene.toml"), text).unwrap();
    let s = load_scene(&dir.join("scene.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        s.notes[0].ends_with("every triangle takes the mesh's material"),
        "{:?}",
        s.notes
    );
    let warned = s
        .notes
        .iter()
        .filter(|n| n.contains("mtllib unreadable") && n.contains("gone.mtl"));
    assert_eq!(warned.count(), 1, "{:?}", s.notes);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A glTF triangle whose material's emissive factor is (2, 2, 2) under an emissive
/// texture a quarter white: the light keeps the factor and looks the texture up per point
/// (`emitter_textures`; without TEXCOORD, at (0, 0): warned), its power the texture's
/// mean over the triangle there (white).
#[test]
fn an_emissive_texture_is_looked_up_per_point() {
    let dir = tmp("emissive-texture");
    png(
        &dir.join("glow.png"),
        2,
        &[[255, 255, 255], [0, 0, 0], [0, 0, 0], [0, 0, 0]],
    );
    let mut bin: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bin.extend([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()));
    std::fs::write(dir.join("tri.bin"), bin).unwrap();
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 0, "COLOR_0": 0}, "indices": 1, "material": 0}]}],
      "materials": [{"emissiveFactor": [2.0, 2.0, 2.0], "emissiveTexture": {"index": 0}, "alphaMode": "MASK",
        "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1.0]}}],
      "textures": [{"source": 0}], "images": [{"uri": "glow.png"}],
      "buffers": [{"uri": "tri.bin", "byteLength": 44}],
      "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "max": [1.0, 1.0, 0.0], "min": [0.0, 0.0, 0.0]},
                    {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]}"#;
    std::fs::write(dir.join("t.gltf"), json).unwrap();
    let s = scene_with(&dir, "t.gltf").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.lights.len(), 1);
    assert_eq!(s.lights[0].emission, [2.0; 3], "the factor");
    assert_eq!((s.lights[0].uv, s.emitter_textures.len()), (1, 1));
    // The mean takes each lattice point's nearest texel, here all (0, 0): white (it
    // weighs the samplers only; radiance is filtered: tests/emissive_textures.rs).
    assert_eq!(s.emitter_textures[0].mean, 1.0);
    assert_eq!(
        s.notes[0],
        "t.gltf: 1 triangle, 1 emitter, 1 material, 1 texture, 0 cameras, 0 lights"
    );
    // Each feature once: the texture's missing TEXCOORD, the mask (on an emitter, whose
    // light is sampled over its whole area); the normals, colours and metallic-roughness
    // factors (glTF's defaults, 1 and 1) are read.
    let warnings: Vec<&String> = s
        .notes
        .iter()
        .filter(|n| n.starts_with("warning: t.gltf: "))
        .collect();
    for w in [
        "emissiveTexture without TEXCOORD",
        "alphaMode Mask on an emitter",
    ] {
        assert_eq!(
            warnings.iter().filter(|n| n.contains(w)).count(),
            1,
            "{w}: {warnings:?}"
        );
    }
    assert!(
        s.materials[0].alpha_cutoff == 0.0 && !s.alpha_mask,
        "an opaque emitter"
    );
    let m = s.materials[0];
    assert_eq!((m.roughness, m.metallic, s.glossy), (1.0, 1.0, true));
    assert!(
        !warnings.iter().any(|n| n.contains("metallic")),
        "{warnings:?}"
    );
    assert!(
        !warnings.iter().any(|n| n.contains("NORMAL")),
        "{warnings:?}"
    );
    assert_eq!(
        s.prim_normals.len(),
        1,
        "NORMAL (the positions' accessor) is read"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
