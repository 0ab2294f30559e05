//! glTF 2.0 assets through `gltf`: the triangles of every mesh of the file's default
//! scene (or its first), moved by their nodes' transforms. The document is checked
//! (`gltf_check`) before its buffers are read; the buffers are read here, as regular
//! files through the asset cap (the file and its buffers together); and a panic in the
//! gltf crate, should one still come, is an error naming the file.

use super::gltf_check::{check_meshes, placements};
use super::source::{buffer_path, read_capped};
use super::{gltf_material, Loaded, MAX_ASSET_BYTES};
use glam::{Mat4, Vec3};
use std::cell::Cell;
use std::path::Path;

thread_local! {
    /// Set while this thread reads a glTF file under `guarded`: its panics are reported
    /// as errors, not printed.
    static QUIET: Cell<bool> = const { Cell::new(false) };
}

/// `f()`, a panic in it turned into an error (the panic hook, chained once to the one
/// in place, prints nothing for this thread meanwhile).
fn guarded<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info)
            }
        }));
    });
    let was = QUIET.with(|q| q.replace(true));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    QUIET.with(|q| q.set(was));
    r.unwrap_or_else(|panic| {
        let msg = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(format!(
            "the glTF reader failed on it ({}): the file is malformed",
            crate::error::cut(&msg, 60)
        ))
    })
}

/// The triangles of the glTF file `path`, whose bytes are `bytes`.
pub(super) fn load_gltf(path: &Path, bytes: Vec<u8>) -> Result<Loaded, String> {
    guarded(|| load(path, bytes))
}

fn load(path: &Path, bytes: Vec<u8>) -> Result<Loaded, String> {
    let mut budget = MAX_ASSET_BYTES.saturating_sub(bytes.len() as u64);
    let gltf::Gltf { document, mut blob } =
        gltf::Gltf::from_slice(&bytes).map_err(|e| format!("not a readable glTF file: {e}"))?;
    drop(bytes);
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or("the glTF file has no scene")?;
    let roots: Vec<usize> = scene.nodes().map(|n| n.index()).collect();
    let count = placements(&document, &roots)?;
    check_meshes(&document, &count)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut buffers = Vec::new();
    for b in document.buffers() {
        let data = read_buffer(&b, dir, &mut blob, &mut budget)
            .map_err(|e| format!("its buffers cannot be read: buffer {}: {e}", b.index()))?;
        buffers.push(data);
    }
    let mut out = Loaded {
        positions: Vec::new(),
        triangles: Vec::new(),
        triangle_material: Vec::new(),
        materials: document
            .materials()
            .map(|m| gltf_material(Some(&m)))
            .collect(),
    };
    let mut todo: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = todo.pop() {
        let m = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        todo.extend(node.children().map(|c| (c, m)));
        let Some(mesh) = node.mesh() else { continue };
        let name = format!("node {} mesh '{}'", node.index(), mesh.name().unwrap_or(""));
        for (k, prim) in mesh.primitives().enumerate() {
            add_primitive(
                &mut out,
                &prim,
                &buffers,
                m,
                &format!("{name} primitive {k}"),
            )?;
        }
    }
    if out.triangles.is_empty() {
        return Err("the glTF scene holds no triangles".into());
    }
    Ok(out)
}

/// One buffer's bytes: the binary chunk, a `data:` URI, or a regular file beside the
/// glTF file, its declared byteLength and its file within what is left of `budget`.
fn read_buffer(
    b: &gltf::Buffer,
    dir: &Path,
    blob: &mut Option<Vec<u8>>,
    budget: &mut u64,
) -> Result<Vec<u8>, String> {
    let declared = b.length() as u64;
    if declared > *budget {
        return Err(format!(
            "byteLength {declared}; at most {MAX_ASSET_BYTES} ({} MiB, the glTF file and its buffers together)",
            MAX_ASSET_BYTES >> 20
        ));
    }
    let data = match b.source() {
        gltf::buffer::Source::Bin => blob.take().ok_or("no binary chunk holds it")?,
        gltf::buffer::Source::Uri(uri) => match buffer_path(dir, uri)? {
            Some(file) => read_capped(&file, *budget)?,
            None => {
                gltf::buffer::Data::from_source(b.source(), None)
                    .map_err(|e| format!("its data URI: {e}"))?
                    .0
            }
        },
    };
    if (data.len() as u64) < declared {
        return Err(format!(
            "holds {} bytes; its byteLength is {declared}",
            data.len()
        ));
    }
    *budget -= (data.len() as u64).min(*budget);
    Ok(data)
}

/// Adds one (checked) primitive's triangles, moved by `m`, to `out`.
fn add_primitive(
    out: &mut Loaded,
    prim: &gltf::Primitive,
    buffers: &[Vec<u8>],
    m: Mat4,
    at: &str,
) -> Result<(), String> {
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d[..]));
    let positions: Vec<Vec3> = reader
        .read_positions()
        .ok_or(format!("{at}: no readable POSITION attribute"))?
        .map(|p| m.transform_point3(Vec3::from(p)))
        .collect();
    let n = positions.len() as u32;
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None if prim.indices().is_some() => return Err(format!("{at}: unreadable indices")),
        None => (0..n).collect(),
    };
    if indices.len() % 3 != 0 {
        return Err(format!(
            "{at}: {} indices, not a whole number of triangles",
            indices.len()
        ));
    }
    let base = out.positions.len() as u32;
    for (t, tri) in indices.chunks_exact(3).enumerate() {
        if let Some(&bad) = tri.iter().find(|&&i| i >= n) {
            return Err(format!("{at} triangle {t}: no vertex {bad} (it has {n})"));
        }
        out.triangles
            .push([base + tri[0], base + tri[1], base + tri[2]]);
        out.triangle_material.push(prim.material().index());
    }
    out.positions.extend(positions);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_in_the_gltf_reader_is_an_error_not_a_crash() {
        let r: Result<(), String> = guarded(|| unreachable!("a float index type"));
        let e = r.unwrap_err();
        assert!(
            e.contains("glTF reader failed") && e.contains("float index"),
            "{e}"
        );
        assert_eq!(guarded(|| Ok(3)), Ok(3));
    }
}
