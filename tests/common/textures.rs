//! The textured scenes tests/textures.rs and tests/alpha_mask.rs share: a 4 x 4 texture,
//! a square quad and mesh filling an orthographic view, the same square as a glTF file.

use restir_scene::*;
use std::path::Path;

/// 4 x 4 texels, all different, none grey.
pub fn texels() -> Vec<[u8; 3]> {
    (0..16u8)
        .map(|k| {
            let (x, y) = (k % 4, k / 4);
            [20 + 60 * x, 30 + 50 * y, 240 - 25 * x - 30 * y]
        })
        .collect()
}

/// The sRGB transfer function undone, in f64 (IEC 61966-2-1): expected values decoded
/// here from texel bytes, not by the renderer's code.
pub fn linear(byte: u8) -> f64 {
    let c = byte as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

pub fn write_png(path: &Path) {
    let t = texels();
    image::RgbImage::from_fn(4, 4, |x, y| image::Rgb(t[(y * 4 + x) as usize]))
        .save(path)
        .unwrap();
}

pub const HEAD: &str = "[film]\nwidth = 8\nheight = 8\nexposure = 1.0
[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]\nview_width = 4.0
[[lights]]\nposition = [0.0, 0.0, 5.0]\ncolor = [1.0, 1.0, 1.0]\nintensity = 1.0
";

pub const MATERIAL: &str = "[materials.t]\nalbedo = [0.5, 1.0, 0.8]\ntexture = \"tex.png\"\n";

/// A 4 x 4 parallelogram filling the view, its origin at the top left, edge_u right
/// and edge_v down: pixel (x, y) of an n x n image sees (u, v) = ((x, y) + 0.5) / n.
pub const QUAD: &str = "[[quads]]\norigin = [-2.0, 2.0, 0.0]\nedge_u = [4.0, 0.0, 0.0]
edge_v = [0.0, -4.0, 0.0]\nmaterial = \"t\"\n";

/// The same square as two triangles whose corners carry the quad's parameters.
pub const MESH: &str = "[[meshes]]
positions = [[-2.0, 2.0, 0.0], [2.0, 2.0, 0.0], [-2.0, -2.0, 0.0], [2.0, -2.0, 0.0]]
triangles = [[0, 1, 2], [1, 3, 2]]
uvs = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]
material = \"t\"\n";

/// The scene of `body` in `dir` (with tex.png beside it), loaded.
pub fn load(dir: &Path, body: &str) -> Result<Scene, SceneError> {
    write_png(&dir.join("tex.png"));
    let path = dir.join("scene.toml");
    std::fs::write(&path, format!("{HEAD}{body}")).unwrap();
    load_scene(&path)
}

/// sq.gltf in `dir`: the square's four corners, TEXCOORD_0 and six indices, its base
/// colour (0.5, 1, 0.8) times tex.png.
pub fn gltf_square(dir: &Path) {
    let positions: [[f32; 3]; 4] = [
        [-2.0, 2.0, 0.0],
        [2.0, 2.0, 0.0],
        [-2.0, -2.0, 0.0],
        [2.0, -2.0, 0.0],
    ];
    let uvs: [[f32; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
    let indices: [u32; 6] = [0, 1, 2, 1, 3, 2];
    let mut bin: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bin.extend(uvs.iter().flatten().flat_map(|f| f.to_le_bytes()));
    bin.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    std::fs::write(dir.join("sq.bin"), &bin).unwrap();
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
  "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 1.0, 0.8, 1.0], "baseColorTexture": {"index": 0}, "metallicFactor": 0.0}}],
  "textures": [{"source": 0}], "images": [{"uri": "tex.png"}],
  "buffers": [{"uri": "sq.bin", "byteLength": 104}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 32},
    {"buffer": 0, "byteOffset": 80, "byteLength": 24}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-2.0, -2.0, 0.0], "max": [2.0, 2.0, 0.0]},
    {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
    {"bufferView": 2, "componentType": 5125, "count": 6, "type": "SCALAR"}]}"#;
    std::fs::write(dir.join("sq.gltf"), json).unwrap();
}
