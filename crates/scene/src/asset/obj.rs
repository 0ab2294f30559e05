//! Wavefront OBJ assets through `tobj`: every model, triangulated, as one mesh, with the
//! materials of its `mtllib` files (`mtl`). The text is read here (through the asset
//! cap) and scanned first, so that what tobj would drop or blow up is refused naming its
//! line.

use super::mtl::{self, Mtl};
use super::{Loaded, MAX_ASSET_BYTES, MAX_ASSET_TRIANGLES};
use glam::Vec3;
use std::cell::Cell;
use std::path::Path;

/// Refuses, naming the line, what would not be drawn as written: a face (`f`) of fewer
/// than 3 vertices (tobj drops it), lines (`l`) and points (`p`), which are not rendered,
/// and faces of more triangles in all than an asset may hold.
fn scan(text: &[u8]) -> Result<(), String> {
    let mut triangles = 0usize;
    for (k, line) in text.split(|&b| b == b'\n').enumerate() {
        let line = String::from_utf8_lossy(line);
        let mut words = line.split_whitespace();
        let Some(first) = words.next() else { continue };
        let n = words.count();
        match first {
            "f" if n < 3 => {
                return Err(format!(
                    "line {}: a face of {n} vertices; a face needs at least 3",
                    k + 1
                ))
            }
            "f" => triangles += n - 2,
            "l" | "p" => {
                return Err(format!(
                "line {}: `{first}` draws {}, which are not rendered: only faces (`f`) are read",
                k + 1,
                if first == "l" { "lines" } else { "points" }
            ))
            }
            _ => {}
        }
        if triangles > MAX_ASSET_TRIANGLES {
            return Err(format!(
                "line {}: its faces pass {MAX_ASSET_TRIANGLES} triangles, the most an asset may hold",
                k + 1
            ));
        }
    }
    Ok(())
}

/// Every model of the OBJ file `path` (whose bytes are `text`), triangulated, as one
/// mesh, with the materials of its `mtllib`s.
pub(super) fn load_obj(path: &Path, text: &[u8]) -> Result<Loaded, String> {
    scan(text)?;
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let mtl = Mtl {
        dir: path.parent().unwrap_or(Path::new(".")),
        notes: Default::default(),
        budget: Cell::new(MAX_ASSET_BYTES.saturating_sub(text.len() as u64)),
    };
    let (models, materials) = tobj::load_obj_buf(&mut &text[..], &opts, |p| mtl.load(p))
        .map_err(|e| format!("not a readable OBJ file: {e}"))?;
    // A library that could not be read is already warned of.
    let materials = materials.unwrap_or_default();
    let mut out = Loaded::new(mtl::textures(&materials));
    out.materials = materials
        .iter()
        .enumerate()
        .map(|(k, m)| mtl.material(m, k))
        .collect();
    out.own_materials = !materials.is_empty();
    out.notes = mtl.notes.into_inner();
    for model in &models {
        add_model(&mut out, model)?;
    }
    if out.triangles.is_empty() {
        return Err("the OBJ file holds no faces".into());
    }
    Ok(out)
}

/// One model's triangles and their materials into `out`.
fn add_model(out: &mut Loaded, model: &tobj::Model) -> Result<(), String> {
    let mesh = &model.mesh;
    let at = format!("model '{}'", model.name);
    let material = mesh.material_id.filter(|&k| k < out.materials.len());
    let base = out.positions.len() as u32;
    let n = (mesh.positions.len() / 3) as u32;
    // An OBJ's v runs up from the image's bottom row; a texture's rows run down.
    let uvs = (mesh.texcoords.len() == 2 * n as usize).then(|| {
        mesh.texcoords
            .chunks_exact(2)
            .map(|t| [t[0], 1.0 - t[1]])
            .collect()
    });
    let normals = (mesh.normals.len() == 3 * n as usize).then(|| {
        mesh.normals
            .chunks_exact(3)
            .map(|v| super::finite_or_zero(Vec3::new(v[0], v[1], v[2])))
            .collect()
    });
    let colors = (mesh.vertex_color.len() == 3 * n as usize).then(|| {
        let unit = |x: f32| {
            if x.is_finite() {
                x.clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        mesh.vertex_color
            .chunks_exact(3)
            .map(|c| [unit(c[0]), unit(c[1]), unit(c[2])])
            .collect()
    });
    let attributes = super::VertexAttributes {
        uvs,
        normals,
        colors,
    };
    out.add_attributes(base as usize, n as usize, attributes);
    out.positions.extend(
        mesh.positions
            .chunks_exact(3)
            .map(|p| Vec3::new(p[0], p[1], p[2])),
    );
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        if let Some(&bad) = tri.iter().find(|&&i| i >= n) {
            return Err(format!("{at} triangle {t}: no vertex {bad} (it has {n})"));
        }
        out.triangles
            .push([base + tri[0], base + tri[1], base + tri[2]]);
        out.triangle_material.push(material);
    }
    Ok(())
}
