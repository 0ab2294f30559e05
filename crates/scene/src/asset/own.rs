//! An asset's own materials, taken by a mesh that names none: each triangle names one as
//! `FILE#INDEX` (`FILE#default` for triangles the file gives none), added to the scene's
//! materials; and how many of the asset's triangles emit, for its summary line.

use super::Loaded;
use crate::error::{Ctx, SceneError};
use crate::format::{MaterialFile, MeshFile, F3};

/// glTF's default material (white, no emission; glTF 2.0, 3.9.6), also an OBJ face's
/// that names no material of its `mtllib`.
pub(super) fn default_material() -> MaterialFile {
    MaterialFile {
        albedo: F3([1.0; 3]),
        checker: None,
        texture: None,
        image: None,
        alpha_cutoff: None,
        alpha: None,
        roughness: None,
        metallic: None,
        emission: None,
        emission_strength: None,
        emission_texture: None,
        emission_image: None,
        gloss_image: None,
    }
}

/// A mesh without a material takes the file's own: each triangle names one, and the
/// materials go to `added` for the scene.
pub(super) fn file_materials(
    c: &Ctx,
    field: &str,
    file: &str,
    m: &mut MeshFile,
    loaded: &Loaded,
    added: &mut Vec<(String, MaterialFile)>,
) -> Result<(), SceneError> {
    if !loaded.own_materials {
        return Err(c.err(
            format!("{field}.material"),
            "missing",
            "this OBJ file has no materials read (no `mtllib`, or none it names could be read): give the mesh a material",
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
        added.push((name(None), default_material()));
    }
    Ok(())
}

/// Whether `m` makes its triangles lights (an emission, not zeroed by its strength).
fn emits(m: &MaterialFile) -> bool {
    m.emission.is_some_and(|e| e.iter().any(|&x| x != 0.0)) && m.emission_strength != Some(0.0)
}

/// How many of the asset's triangles emit: with the file's materials (`given` None), or
/// with the mesh's (`given` Some: the scene's material it names, if there is one).
pub(super) fn emitters(loaded: &Loaded, given: Option<Option<&MaterialFile>>) -> usize {
    match given {
        Some(m) => m.map_or(0, |m| if emits(m) { loaded.triangles.len() } else { 0 }),
        None => loaded
            .triangle_material
            .iter()
            .filter(|k| k.is_some_and(|k| emits(&loaded.materials[k])))
            .count(),
    }
}
