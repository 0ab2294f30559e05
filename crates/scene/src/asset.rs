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
use glam::{Affine3A, Mat3, Mat4, Vec3};
use std::path::Path;

/// Largest asset file read (bytes, buffers of a glTF included).
pub const MAX_ASSET_BYTES: u64 = 512 << 20;
/// Most triangles one asset may hold.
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

/// Reads one asset file, refusing files and meshes too large to hold before reading
/// them whole.
fn read(c: &Ctx, field: &str, file: &str, path: &Path) -> Result<Loaded, SceneError> {
    let fail = |reason: String| c.err(format!("{field}.file"), file, &reason);
    let size = std::fs::metadata(path)
        .map_err(|e| fail(format!("cannot read {}: {e}", path.display())))?
        .len();
    if size > MAX_ASSET_BYTES {
        return Err(fail(format!(
            "{size} bytes; assets are read up to {MAX_ASSET_BYTES}"
        )));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_lowercase();
    let loaded = match ext.as_str() {
        "obj" => load_obj(path),
        "gltf" | "glb" => load_gltf(path),
        _ => Err("unknown asset type: .obj, .gltf and .glb are read".to_string()),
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

/// Every model of an OBJ file, triangulated, as one mesh.
fn load_obj(path: &Path) -> Result<Loaded, String> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    // Its materials are not read (the mesh's `material` is used), so a missing .mtl is no error.
    let (models, _materials) =
        tobj::load_obj(path, &opts).map_err(|e| format!("not a readable OBJ file: {e}"))?;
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

/// The triangles of every mesh of a glTF file's default scene (or its first), moved by
/// their nodes' transforms.
fn load_gltf(path: &Path) -> Result<Loaded, String> {
    let gltf = gltf::Gltf::open(path).map_err(|e| format!("not a readable glTF file: {e}"))?;
    let buffers = gltf::import_buffers(&gltf.document, path.parent(), gltf.blob.clone())
        .map_err(|e| format!("its buffers cannot be read: {e}"))?;
    let scene = gltf
        .document
        .default_scene()
        .or_else(|| gltf.document.scenes().next())
        .ok_or("the glTF file has no scene")?;
    let mut out = Loaded {
        positions: Vec::new(),
        triangles: Vec::new(),
        triangle_material: Vec::new(),
        materials: gltf
            .document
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
            let at = format!("{name} primitive {k}");
            if prim.mode() != gltf::mesh::Mode::Triangles {
                return Err(format!(
                    "{at}: mode {:?}; only triangles are read",
                    prim.mode()
                ));
            }
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let positions: Vec<Vec3> = reader
                .read_positions()
                .ok_or(format!(
                    "{at}: no readable POSITION attribute (none, or its accessor reaches past its buffer)"
                ))?
                .map(|p| m.transform_point3(Vec3::from(p)))
                .collect();
            let n = positions.len() as u32;
            let indices: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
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
        }
    }
    if out.triangles.is_empty() {
        return Err("the glTF scene holds no triangles".into());
    }
    Ok(out)
}
