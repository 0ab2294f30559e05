//! Wavefront OBJ assets through `tobj`: every model, triangulated, as one mesh. The text
//! is read here (through the asset cap) and scanned first, so that what tobj would drop
//! or blow up is refused naming its line; `mtllib` files are never opened (the mesh's
//! `material` is used).

use super::{Loaded, MAX_ASSET_TRIANGLES};
use glam::Vec3;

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

/// Every model of an OBJ file's text, triangulated, as one mesh.
pub(super) fn load_obj(text: &[u8]) -> Result<Loaded, String> {
    scan(text)?;
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    // Its materials are not read (the mesh's `material` is used): no .mtl is opened, so
    // a missing one is no error and a device or FIFO named there is never read.
    let (models, _materials) = tobj::load_obj_buf(&mut &text[..], &opts, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| format!("not a readable OBJ file: {e}"))?;
    let mut out = Loaded {
        positions: Vec::new(),
        triangles: Vec::new(),
        triangle_material: Vec::new(),
        materials: Vec::new(),
    };
    for model in &models {
        let mesh = &model.mesh;
        let base = out.positions.len() as u32;
        let n = (mesh.positions.len() / 3) as u32;
        out.positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
            if let Some(&bad) = tri.iter().find(|&&i| i >= n) {
                return Err(format!(
                    "model '{}' triangle {t}: no vertex {bad} (it has {n})",
                    model.name
                ));
            }
            out.triangles
                .push([base + tri[0], base + tri[1], base + tri[2]]);
        }
    }
    if out.triangles.is_empty() {
        return Err("the OBJ file holds no faces".into());
    }
    Ok(out)
}
