//! Small glTF files written by a test: one mesh of unindexed primitives, its buffer
//! beside it, and whatever nodes, cameras, lights and materials the test gives.

use std::path::{Path, PathBuf};

/// One primitive: its positions (no indices), its mode (4 triangles, 5 strip, 6 fan)
/// and its material.
pub struct Prim<'a> {
    pub positions: &'a [[f32; 3]],
    pub mode: u32,
    pub material: Option<usize>,
}

/// A glTF file `name` in `dir`, its buffer `name.bin` beside it: mesh 0 holds `prims`,
/// `nodes` and `roots` are the node list and the scene's roots (JSON), and `extra` is
/// more members of the document, each followed by a comma.
pub fn gltf(
    dir: &Path,
    name: &str,
    prims: &[Prim],
    nodes: &str,
    roots: &str,
    extra: &str,
) -> PathBuf {
    let (mut bin, mut views, mut accessors, mut json_prims) = (vec![], vec![], vec![], vec![]);
    for (k, p) in prims.iter().enumerate() {
        let lo = (0..3).map(|i| p.positions.iter().map(|v| v[i]).fold(f32::MAX, f32::min));
        let hi = (0..3).map(|i| p.positions.iter().map(|v| v[i]).fold(f32::MIN, f32::max));
        let (lo, hi): (Vec<f32>, Vec<f32>) = (lo.collect(), hi.collect());
        views.push(format!(
            r#"{{"buffer": 0, "byteOffset": {}, "byteLength": {}}}"#,
            bin.len(),
            12 * p.positions.len()
        ));
        bin.extend(p.positions.iter().flatten().flat_map(|f| f.to_le_bytes()));
        accessors.push(format!(
            r#"{{"bufferView": {k}, "componentType": 5126, "count": {}, "type": "VEC3", "min": {lo:?}, "max": {hi:?}}}"#,
            p.positions.len()
        ));
        let material = p
            .material
            .map_or(String::new(), |m| format!(r#", "material": {m}"#));
        json_prims.push(format!(
            r#"{{"attributes": {{"POSITION": {k}}}, "mode": {}{material}}}"#,
            p.mode
        ));
    }
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, {extra} "scene": 0, "scenes": [{{"nodes": {roots}}}], "nodes": {nodes},
  "meshes": [{{"name": "m", "primitives": [{}]}}],
  "buffers": [{{"uri": "{name}.bin", "byteLength": {}}}],
  "bufferViews": [{}], "accessors": [{}]}}"#,
        json_prims.join(", "),
        bin.len(),
        views.join(", "),
        accessors.join(", ")
    );
    std::fs::write(dir.join(format!("{name}.bin")), bin).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, json).unwrap();
    path
}

pub const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

pub fn triangle() -> Prim<'static> {
    Prim {
        positions: &TRIANGLE,
        mode: 4,
        material: None,
    }
}
