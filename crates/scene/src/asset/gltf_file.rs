//! glTF 2.0 assets through `gltf`: the triangles of every mesh of the file's default
//! scene (or its first), moved by their nodes' transforms, with its materials, cameras
//! and point lights. The document is checked
//! (`gltf_check`) before its buffers are read; the buffers are read here, as regular
//! files through the asset cap (the file and its buffers together); and a panic in the
//! gltf crate, should one still come, is an error naming the file.

use super::gltf_check::{check_meshes, placements};
use super::gltf_extras::{camera, document_notes, light};
use super::gltf_material::{material, Images};
use super::gltf_prim::add_primitive;
use super::gltf_version;
use super::source::{buffer_path, read_capped};
use super::{Loaded, MAX_ASSET_BYTES};
use glam::Mat4;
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
    // glTF 1.0 is named as such, not by serde's complaint about its first dictionary.
    let gltf::Gltf { document, mut blob } = super::gltf_quantized::parse(&bytes).map_err(|e| {
        gltf_version::older(&bytes).unwrap_or_else(|| format!("not a readable glTF file: {e}"))
    })?;
    drop(bytes);
    if let Some(why) = gltf_version::declared(&document.as_json().asset.version) {
        return Err(why);
    }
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
    let mut out = Loaded::new(document.textures().len());
    out.quantized = document
        .extensions_used()
        .any(|e| e == super::gltf_quantized::QUANTIZATION);
    let mut images = Images::new(&buffers, dir, budget);
    for m in document.materials() {
        let mat = material(&m, &mut images, &mut out.notes);
        out.materials.push(mat);
    }
    document_notes(&document, &mut out.notes);
    place_nodes(&mut out, &scene, &buffers)?;
    if out.triangles.is_empty() {
        return Err("the glTF scene holds no triangles (points and lines are not rendered)".into());
    }
    out.cameras.sort_by_key(|c| (c.index, c.node));
    Ok(out)
}

/// Every node of `scene` with its world transform: its primitives' triangles, its
/// camera and its light into `out`.
fn place_nodes(out: &mut Loaded, scene: &gltf::Scene, buffers: &[Vec<u8>]) -> Result<(), String> {
    let mut todo: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = todo.pop() {
        let m = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        todo.extend(node.children().map(|c| (c, m)));
        out.cameras.extend(camera(&node, m));
        out.light_count += light(&node, m, &mut out.lights, &mut out.notes) as usize;
        let Some(mesh) = node.mesh() else { continue };
        let name = format!("node {} mesh '{}'", node.index(), mesh.name().unwrap_or(""));
        for (k, prim) in mesh.primitives().enumerate() {
            add_primitive(out, &prim, buffers, m, &format!("{name} primitive {k}"))?;
        }
    }
    Ok(())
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
            Some(file) => {
                let missing = std::io::ErrorKind::NotFound;
                if matches!(std::fs::metadata(&file), Err(e) if e.kind() == missing) {
                    // The path as resolved (beside the glTF file, percent-decoded, made
                    // absolute), with the uri that gave it.
                    let at = std::path::absolute(&file).unwrap_or(file);
                    return Err(format!(
                        "its file `{}` (uri \"{}\") does not exist",
                        at.display(),
                        crate::error::cut(uri, 40)
                    ));
                }
                read_capped(&file, *budget)?
            }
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
