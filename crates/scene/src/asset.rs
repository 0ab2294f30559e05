//! Meshes from asset files: `[[meshes]] file = "..."` (Wavefront OBJ through `tobj`, glTF
//! 2.0 through `gltf`, with its node transforms), read into the mesh's `positions` and
//! `triangles` before the scene is validated, placed by the mesh's `scale`, `rotation` and
//! `translation`. Every triangle gets the mesh's `material`; a file read without one
//! brings its own (`own`: a glTF file's base colour and emissive colour, an OBJ file's
//! `Kd` and `Ke` from its `mtllib`, each with its texture), added to the
//! scene's materials as `FILE#INDEX`. A glTF file rendered by itself is a scene of one
//! such mesh whose film, camera and lights come from the file (`direct`). What a file
//! holds that is not read is warned of, once per feature (`notes`). Errors name the
//! scene field, the asset file and the mesh, node, primitive or material at fault.

use crate::error::{Ctx, SceneError};
use crate::format::{MaterialFile, SceneFile};
use glam::Vec3;
use gltf_extras::{FileCamera, FileLight};
use notes::{Counts, Notes};
use restir_frame::LightSamplerKind;
use std::path::Path;

pub(crate) mod direct;
mod gltf_check;
mod gltf_extras;
mod gltf_file;
mod gltf_material;
mod gltf_prim;
mod gltf_quantized;
mod gltf_version;
mod mtl;
mod notes;
mod obj;
mod own;
mod place;
pub(crate) mod source;

/// Largest asset file read (bytes): a glTF file and its buffers together.
pub const MAX_ASSET_BYTES: u64 = 512 << 20;
/// Most triangles one asset may hold (a glTF file's: after its nodes' instancing).
pub const MAX_ASSET_TRIANGLES: usize = 1 << 24;

/// One asset's triangles, in the asset's own coordinates, and what else it holds.
pub(crate) struct Loaded {
    positions: Vec<Vec3>,
    /// Each position's texture coordinates, once any vertex has them (zeros for those
    /// that have none); empty before.
    uvs: Vec<[f32; 2]>,
    /// Each position's vertex normal, likewise (zeros for those that have none).
    normals: Vec<[f32; 3]>,
    /// Each position's vertex colour, likewise (white for those that have none).
    colors: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
    /// Each triangle's material index into `materials` (None: the default material).
    triangle_material: Vec<Option<usize>>,
    materials: Vec<MaterialFile>,
    /// Whether the file brings materials a mesh without `material` may take: a glTF
    /// file always (its default one at least), an OBJ file those of its `mtllib`.
    own_materials: bool,
    /// The cameras and point lights its nodes place (glTF), cameras in `--camera` order.
    cameras: Vec<FileCamera>,
    lights: Vec<FileLight>,
    /// Every light placed, of any kind.
    light_count: usize,
    textures: usize,
    /// Whether the glTF file uses KHR_mesh_quantization: without it, integer texture
    /// coordinates are read normalised as the gltf crate read them (core glTF allows no
    /// other).
    quantized: bool,
    notes: Notes,
}

impl Loaded {
    fn new(textures: usize) -> Self {
        Loaded {
            positions: Vec::new(),
            uvs: Vec::new(),
            normals: Vec::new(),
            colors: Vec::new(),
            triangles: Vec::new(),
            triangle_material: Vec::new(),
            materials: Vec::new(),
            own_materials: true,
            cameras: Vec::new(),
            lights: Vec::new(),
            light_count: 0,
            textures,
            quantized: false,
            notes: Notes::default(),
        }
    }

    /// The texture coordinates, normals and colours of the `n` positions about to be
    /// added after `base`: those given, or zeros (white) where some vertex before had them.
    fn add_attributes(&mut self, base: usize, n: usize, a: VertexAttributes) {
        extend(&mut self.uvs, base, n, a.uvs, [0.0; 2]);
        extend(&mut self.normals, base, n, a.normals, [0.0; 3]);
        extend(&mut self.colors, base, n, a.colors, [1.0; 3]);
    }
}

/// What one primitive or model brings per vertex, each None where it brings none.
struct VertexAttributes {
    uvs: Option<Vec<[f32; 2]>>,
    normals: Option<Vec<[f32; 3]>>,
    colors: Option<Vec<[f32; 3]>>,
}

/// A vertex normal as read, or zero (none: flat shading) where it is not finite.
fn finite_or_zero(v: Vec3) -> [f32; 3] {
    match v.is_finite() {
        true => v.to_array(),
        false => [0.0; 3],
    }
}

/// `list` (one per vertex, or empty while no vertex has one) with the `n` vertices from
/// `base` on given `values` (`none` for none), kept empty while none are given.
fn extend<T: Copy>(list: &mut Vec<T>, base: usize, n: usize, values: Option<Vec<T>>, none: T) {
    match values {
        Some(mut v) => {
            list.resize(base, none);
            list.append(&mut v);
        }
        None if !list.is_empty() => list.resize(base + n, none),
        None => {}
    }
}

/// What reading the assets found: the lines to print when the scene loads (a summary per
/// asset, then its warnings), and the light sampler a glTF file rendered by itself asks
/// for when `--light-sampler` is not given.
#[derive(Default)]
pub(crate) struct Resolved {
    pub notes: Vec<String>,
    pub light_sampler: Option<LightSamplerKind>,
}

/// One asset as read, for the summary and for a glTF file rendered by itself.
struct Found {
    file: String,
    counts: Counts,
    /// Whether its own materials are used (the mesh has no `material`).
    own: bool,
    warnings: Vec<String>,
    cameras: Vec<FileCamera>,
    lights: Vec<FileLight>,
}

/// Reads every mesh's asset file into its positions and triangles; a glTF file rendered
/// by itself (`SceneFile::direct`) also gives the film, the camera and the lights.
pub(crate) fn resolve(c: &Ctx, f: &mut SceneFile) -> Result<Resolved, SceneError> {
    let Some(d) = f.direct else {
        let found = resolve_meshes(c, f)?;
        let mut out = Resolved::default();
        for a in found {
            let mut line = format!("{}: {}", a.file, a.counts.phrase());
            if !a.own {
                line += "; every triangle takes the mesh's material";
            }
            if a.counts.cameras + a.counts.lights > 0 {
                line += "; its cameras and lights are not used (the scene file gives its own)";
            }
            // A file placed by many meshes (a hundred bunnies) is said once.
            for l in std::iter::once(line).chain(a.warnings) {
                if !out.notes.contains(&l) {
                    out.notes.push(l);
                }
            }
        }
        return Ok(out);
    };
    // The file is the scene: its errors name it, not the mesh it stands in.
    let mut found = resolve_meshes(c, f).map_err(|mut e| {
        e.field.clear();
        e.value.clear();
        e
    })?;
    let a = found.remove(0);
    let (said, light_sampler) = direct::complete(c, f, d, &a)?;
    let mut notes = vec![format!("{}: {}; {said}", a.file, a.counts.phrase())];
    notes.extend(a.warnings);
    Ok(Resolved {
        notes,
        light_sampler,
    })
}

/// `resolve` for every mesh with a `file`: each asset read and placed.
fn resolve_meshes(c: &Ctx, f: &mut SceneFile) -> Result<Vec<Found>, SceneError> {
    let dir = c.file.parent().unwrap_or(Path::new("."));
    let mut added: Vec<(String, MaterialFile)> = Vec::new();
    let mut found = Vec::new();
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
        let own = m.material.is_none();
        if own {
            own::file_materials(c, &field, &file, m, &loaded, &mut added)?;
        }
        let emitters = own::emitters(&loaded, m.material.as_ref().map(|n| f.materials.get(n)));
        place::place(c, &field, &file, m, &loaded)?;
        found.push(Found {
            counts: Counts {
                triangles: loaded.triangles.len(),
                emitters,
                materials: loaded.materials.len(),
                textures: loaded.textures,
                cameras: loaded.cameras.len(),
                lights: loaded.light_count,
            },
            own,
            warnings: loaded.notes.lines(&file, own),
            file,
            cameras: loaded.cameras,
            lights: loaded.lights,
        });
    }
    for (name, mat) in added {
        if f.materials.contains_key(&name) {
            return Err(c.err(
                format!("materials.{name}"),
                &name,
                "names a material the asset file brings too: rename it",
            ));
        }
        f.materials.insert(name, mat);
    }
    Ok(found)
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
        "obj" => obj::load_obj(path, &bytes),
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
