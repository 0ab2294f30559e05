//! KHR_mesh_quantization (web-optimised assets, gltfpack's output): a quad whose
//! positions are UNSIGNED_SHORT integers that its node's scale and translation bring
//! back, its normals normalised BYTEs and its texture coordinates normalised SHORTs (one
//! at -32768, held at -1) that KHR_texture_transform scales, loads as the same quad
//! written in FLOAT does: the
//! same triangles, vertex normals and texture coordinates, and no warning. A file that
//! requires another unknown extension is still refused, naming it.

mod common;
use common::*;
use std::path::{Path, PathBuf};

const Q: [[u16; 3]; 4] = [
    [0, 0, 0],
    [65535, 0, 0],
    [65535, 65535, 1000],
    [0, 65535, 1000],
];
const N: [[i8; 3]; 4] = [[0, 0, 127], [90, 0, 90], [0, -90, 90], [-30, 60, 100]];
const UV: [[i16; 2]; 4] = [[0, 0], [32767, 0], [32767, 32767], [0, -32768]];
const SCALE: f32 = 2.0 / 65535.0;

/// A glTF file of one indexed quad: `bin` holds positions, normals, coordinates and six
/// u16 indices (`views`: their byte offset, length and stride), `accessors` their JSON.
fn write(
    dir: &Path,
    name: &str,
    bin: &[u8],
    views: &[(usize, usize, usize)],
    rest: &str,
) -> PathBuf {
    let views: Vec<String> = views
        .iter()
        .map(|&(o, l, s)| {
            let stride = if s > 0 {
                format!(r#", "byteStride": {s}"#)
            } else {
                String::new()
            };
            format!(r#"{{"buffer": 0, "byteOffset": {o}, "byteLength": {l}{stride}}}"#)
        })
        .collect();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, {rest}
  "scene": 0, "scenes": [{{"nodes": [0]}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}}, "indices": 3, "material": 0}}]}}],
  "images": [{{"uri": "t.png"}}], "textures": [{{"source": 0}}],
  "buffers": [{{"uri": "{name}.bin", "byteLength": {}}}], "bufferViews": [{}]}}"#,
        bin.len(),
        views.join(", ")
    );
    std::fs::write(dir.join(format!("{name}.bin")), bin).unwrap();
    std::fs::write(dir.join(name), json).unwrap();
    dir.join(name)
}

const INDICES: [u16; 6] = [0, 1, 2, 0, 2, 3];

fn quantized(dir: &Path, required: &str) -> PathBuf {
    let mut bin = Vec::new();
    for q in Q {
        bin.extend(q.iter().flat_map(|x| x.to_le_bytes()));
        bin.extend([0, 0]); // to the 4-byte stride
    }
    for n in N {
        bin.extend(n.map(|x| x as u8));
        bin.push(0);
    }
    bin.extend(UV.iter().flatten().flat_map(|x| x.to_le_bytes()));
    bin.extend(INDICES.iter().flat_map(|x| x.to_le_bytes()));
    let rest = format!(
        r#""extensionsUsed": ["KHR_mesh_quantization", "KHR_texture_transform"{required}], "extensionsRequired": ["KHR_mesh_quantization"{required}],
  "nodes": [{{"mesh": 0, "scale": [{SCALE:e}, {SCALE:e}, {SCALE:e}], "translation": [-1.0, -1.0, 0.0]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0, "extensions": {{"KHR_texture_transform": {{"scale": [0.5, 0.5]}}}}}}}}}}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5123, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [65535, 65535, 1000]}},
    {{"bufferView": 1, "componentType": 5120, "normalized": true, "count": 4, "type": "VEC3"}},
    {{"bufferView": 2, "componentType": 5122, "normalized": true, "count": 4, "type": "VEC2"}},
    {{"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}}],"#
    );
    let views = [(0, 32, 8), (32, 16, 4), (48, 16, 4), (64, 12, 0)];
    write(dir, "quantized.gltf", &bin, &views, &rest)
}

/// The same quad in FLOAT: each value as glTF's dequantization gives it.
fn float(dir: &Path) -> PathBuf {
    let p = Q.map(|q| q.map(|x| x as f32 * SCALE));
    let p = p.map(|v| [v[0] - 1.0, v[1] - 1.0, v[2]]);
    let n = N.map(|v| v.map(|x| (x as f32 / 127.0).max(-1.0)));
    let uv = UV.map(|v| v.map(|x| 0.5 * (x as f32 / 32767.0).max(-1.0)));
    let mut bin: Vec<u8> = p
        .iter()
        .chain(&n)
        .flatten()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    bin.extend(uv.iter().flatten().flat_map(|x| x.to_le_bytes()));
    bin.extend(INDICES.iter().flat_map(|x| x.to_le_bytes()));
    let rest = r#""nodes": [{"mesh": 0}],
  "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0.0305]},
    {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
    {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
    {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}],"#;
    let views = [(0, 48, 0), (48, 48, 0), (96, 32, 0), (128, 12, 0)];
    write(dir, "float.gltf", &bin, &views, rest)
}

/// Every f32 of a scene's triangles, vertex normals and texture coordinates.
fn numbers(s: &restir_scene::Scene) -> Vec<f32> {
    let mut v: Vec<f32> = bytemuck::cast_slice(&s.primitives).to_vec();
    v.extend_from_slice(bytemuck::cast_slice(&s.prim_normals));
    v.extend_from_slice(bytemuck::cast_slice(&s.prim_uvs));
    v
}

#[test]
fn a_quantized_quad_loads_as_the_same_quad_in_float() {
    let dir = tmp("quantized");
    textures::write_png(&dir.join("t.png"));
    let q = restir_scene::load_scene(&quantized(&dir, "")).unwrap_or_else(|e| panic!("{e}"));
    let f = restir_scene::load_scene(&float(&dir)).unwrap_or_else(|e| panic!("{e}"));
    assert!(!q.prim_normals.is_empty() && !q.prim_uvs.is_empty());
    let (a, b) = (numbers(&q), numbers(&f));
    assert_eq!(a.len(), b.len());
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-6 * y.abs().max(1.0),
            "number {k}: {x} against {y}"
        );
    }
    let warned: Vec<&String> = q
        .notes
        .iter()
        .filter(|n| n.starts_with("warning"))
        .collect();
    assert!(warned.is_empty(), "{warned:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn another_required_extension_is_refused_by_name() {
    let dir = tmp("meshopt");
    textures::write_png(&dir.join("t.png"));
    let path = quantized(&dir, r#", "EXT_meshopt_compression""#);
    let e = match restir_scene::load_scene(&path) {
        Ok(_) => panic!("loaded a file that requires EXT_meshopt_compression"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("EXT_meshopt_compression"), "{e}");
    assert!(!e.contains("KHR_mesh_quantization"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
