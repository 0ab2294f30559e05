//! Meshes from asset files: `[[meshes]] file = "..."` (Wavefront OBJ through `tobj`, glTF
//! 2.0 through `gltf`, with its node transforms), read into the mesh's `positions` and
//! `triangles` before the scene is validated, placed by the mesh's `scale`, `rotation` and
//! `translation`. Every triangle gets the mesh's `material`; a glTF file read without one
//! brings its own (base colour factor as albedo, emissive factor times
//! `KHR_materials_emissive_strength` as emission; textures are not read), added to the
//! scene's materials as `FILE#INDEX`. Errors name the scene field, the asset file and the
//! mesh, node, primitive or material at fault.

use crate::error::{Ctx, SceneError};
use crate::format::{MaterialFile, MeshFile, SceneFile, F3, I3};
use glam::{Affine3A, Mat3, Vec3};
use std::path::Path;

mod gltf_check;
mod gltf_file;
mod obj;
pub(crate) mod source;

/// Largest asset file read (bytes): a glTF file and its buffers together.
pub const MAX_ASSET_BYTES: u64 = 512 << 20;
/// Most triangles one asset may hold (a glTF file's: after its nodes' instancing).
pub const MAX_ASSET_TRIANGLES: usize = 1 << 24;

/// One asset's triangles, in the asset's own coordinates.
struct Loaded {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// glTF: each triangle's material index (None: the default material), and the file's
    /// materials.
    triangle_material: Vec<Option<usize>>,
    materials: Vec<MaterialFile>,
}

/// Reads every mesh's asset file into its positions and triangles.
pub(crate) fn resolve(c: &Ctx, f: &mut SceneFile) -> Result<(), SceneError> {
    let dir = c.file.parent().unwrap_or(Path::new("."));
    let mut added: Vec<(String, MaterialFile)> = Vec::new();
    for (i, m) in f.meshes.iter_mut().enumerate() {
        let field = format!("meshes[{i}]");
        let Some(file) = m.file.clone() else {
            for (name, given) in [
                ("scale", m.scale.is_some()),
                ("rotation", m.rotation.is_some()),
                ("translation", m.translation.is_some()),
            ] {
                if given {
                    return Err(c.err(
                        format!("{field}.{name}"),
                        "",
                        "places a mesh read from `file`; this mesh has none",
                    ));
                }
            }
            continue;
        };
        if !m.positions.is_empty() || !m.triangles.is_empty() {
            return Err(c.err(
                format!("{field}.file"),
                &file,
                "give either `file` or `positions` and `triangles`, not both",
            ));
        }
        let loaded = read(c, &field, &file, &dir.join(&file))?;
        if m.material.is_none() {
            file_materials(c, &field, &file, m, &loaded, &mut added)?;
        }
        place(c, &field, &file, m, loaded)?;
    }
    for (name, mat) in added {
        if f.materials.contains_key(&name) {
            return Err(c.err(
                format!("materials.{name}"),
                &name,
                "names a material the glTF file brings too: rename it",
            ));
        }
        f.materials.insert(name, mat);
    }
    Ok(())
}

/// Reads one asset file (a regular file, through the asset cap), refusing meshes too
/// large to hold.
fn read(c: &Ctx, field: &str, file: &str, path: &Path) -> Result<Loaded, SceneError> {
    let fail = |reason: String| c.err(format!("{field}.file"), file, &reason);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_lowercase();
    let kind = match ext.as_str() {
        "obj" | "gltf" | "glb" => ext.as_str(),
        _ => {
            source::regular_file(path).map_err(fail)?;
            return Err(fail(
                "unknown asset type: .obj, .gltf and .glb are read".to_string(),
            ));
        }
    };
    let bytes = source::read_capped(path, MAX_ASSET_BYTES).map_err(fail)?;
    let loaded = match kind {
        "obj" => obj::load_obj(&bytes),
        _ => gltf_file::load_gltf(path, bytes),
    }
    .map_err(fail)?;
    if loaded.triangles.len() > MAX_ASSET_TRIANGLES {
        return Err(fail(format!(
            "{} triangles; at most {MAX_ASSET_TRIANGLES}",
            loaded.triangles.len()
        )));
    }
    Ok(loaded)
}

/// A mesh without a material takes the glTF file's own: each triangle names one as
/// `FILE#INDEX`, and the materials go to `added` for the scene (an OBJ has none read).
fn file_materials(
    c: &Ctx,
    field: &str,
    file: &str,
    m: &mut MeshFile,
    loaded: &Loaded,
    added: &mut Vec<(String, MaterialFile)>,
) -> Result<(), SceneError> {
    if loaded.triangle_material.is_empty() {
        return Err(c.err(
            format!("{field}.material"),
            "missing",
            "an OBJ file's materials are not read: give the mesh a material",
        ));
    }
    let name = |k: Option<usize>| match k {
        Some(k) => format!("{file}#{k}"),
        None => format!("{file}#default"),
    };
    m.triangle_materials = loaded.triangle_material.iter().map(|&k| name(k)).collect();
    for (k, mat) in loaded.materials.iter().enumerate() {
        added.push((name(Some(k)), mat.clone()));
    }
    if loaded.triangle_material.contains(&None) {
        added.push((name(None), gltf_material(None)));
    }
    Ok(())
}

/// A glTF material as the scene's: base colour factor (clamped to 0..1) as albedo,
/// emissive factor and strength as emission; None: glTF's default (white, no emission).
fn gltf_material(m: Option<&gltf::Material>) -> MaterialFile {
    let f3 = |v: [f32; 3]| F3(v.map(|x| x as f64));
    let Some(m) = m else {
        return MaterialFile {
            albedo: F3([1.0; 3]),
            checker: None,
            emission: None,
            emission_strength: None,
        };
    };
    let b = m.pbr_metallic_roughness().base_color_factor();
    let e = m.emissive_factor();
    let emissive = e.iter().any(|&x| x != 0.0);
    MaterialFile {
        albedo: f3([b[0], b[1], b[2]].map(|x| x.clamp(0.0, 1.0))),
        checker: None,
        emission: emissive.then(|| f3(e)),
        emission_strength: emissive.then(|| m.emissive_strength().unwrap_or(1.0) as f64),
    }
}

/// Moves the asset's vertices by the mesh's placement into its positions and triangles.
fn place(c: &Ctx, field: &str, file: &str, m: &mut MeshFile, a: Loaded) -> Result<(), SceneError> {
    let scale = match m.scale {
        Some(s) if !(s > 0.0 && s.is_finite() && s < 1e30) => {
            return Err(c.err(
                format!("{field}.scale"),
                s,
                "must be a positive finite number",
            ))
        }
        s => s.unwrap_or(1.0) as f32,
    };
    let vec = |v: Option<F3>, name: &str| -> Result<Vec3, SceneError> {
        let v = v.map_or([0.0; 3], |v| v.0);
        if v.iter().any(|x| !x.is_finite() || x.abs() > 1e30) {
            return Err(c.err(format!("{field}.{name}"), v, "must be finite numbers"));
        }
        Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
    };
    let r = vec(m.rotation, "rotation")? * (std::f32::consts::PI / 180.0);
    let rot = Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x);
    let t = Affine3A::from_translation(vec(m.translation, "translation")?)
        * Affine3A::from_mat3(rot * scale);
    m.positions = Vec::with_capacity(a.positions.len());
    for (k, p) in a.positions.iter().enumerate() {
        let q = t.transform_point3(*p);
        if !q.is_finite() || q.abs().max_element() as f64 > crate::limits::MAX_COORD {
            return Err(c.err(
                format!("{field}.file"),
                file,
                &format!(
                    "vertex {k} is {p} ({q} placed): coordinates must be finite and within {:e}",
                    crate::limits::MAX_COORD
                ),
            ));
        }
        m.positions.push(F3([q.x as f64, q.y as f64, q.z as f64]));
    }
    m.triangles = a
        .triangles
        .iter()
        .map(|t| I3([t[0] as i64, t[1] as i64, t[2] as i64]))
        .collect();
    Ok(())
}
