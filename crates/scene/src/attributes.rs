//! A mesh's per-vertex attributes (texture coordinates, normals, colours), checked and
//! turned into per-primitive tables in file order: each primitive's three corners'
//! values, which `gbuffer` interpolates at the hit. A table is empty where no primitive
//! needs it, so that a scene without the feature keeps its buffers and images.

use crate::error::{Ctx, SceneError};
use crate::format::{MeshFile, SceneFile, F3};
use glam::Vec3;
use restir_frame::{PrimColors, PrimNormals, PrimUv};

/// The primitives' vertex attributes in file order, each list empty where the scene has
/// none of it.
#[derive(Clone, Default)]
pub struct Attributes {
    pub uvs: Vec<PrimUv>,
    pub normals: Vec<PrimNormals>,
    pub colors: Vec<PrimColors>,
}

/// The attributes of the file's `shapes` spheres and quads, then its meshes' triangles;
/// texture coordinates only where a material is `textured`.
pub(crate) fn attributes(
    c: &Ctx,
    f: &SceneFile,
    shapes: usize,
    textured: bool,
) -> Result<Attributes, SceneError> {
    // A parallelogram's texture coordinates are its own parameters.
    let corners = PrimUv {
        uv0: [0.0, 0.0],
        uv1: [1.0, 0.0],
        uv2: [0.0, 1.0],
        pad: [0.0; 2],
    };
    let mut a = Attributes {
        uvs: vec![corners; shapes],
        normals: vec![PrimNormals::default(); shapes],
        colors: vec![PrimColors::default(); shapes],
    };
    for (i, mesh) in f.meshes.iter().enumerate() {
        let field = format!("meshes[{i}]");
        mesh_uvs(c, &field, mesh, &mut a.uvs)?;
        mesh_normals(c, &field, mesh, &mut a.normals)?;
        mesh_colors(c, &field, mesh, &mut a.colors)?;
    }
    if !textured {
        a.uvs.clear();
    }
    if f.meshes.iter().all(|mesh| mesh.normals.is_empty()) {
        a.normals.clear();
    }
    if f.meshes.iter().all(|mesh| mesh.colors.is_empty()) {
        a.colors.clear();
    }
    Ok(a)
}

/// A mesh's `name` values, one per position (None where it gives none), each checked by
/// `check` (the field and the value).
fn per_vertex<T, V: Copy>(
    c: &Ctx,
    field: &str,
    (name, what): (&str, &str),
    given: &[V],
    mesh: &MeshFile,
    check: impl Fn(&str, V) -> Result<T, SceneError>,
) -> Result<Option<Vec<T>>, SceneError> {
    if given.is_empty() {
        return Ok(None);
    }
    if given.len() != mesh.positions.len() {
        return Err(c.err(
            format!("{field}.{name}"),
            given.len(),
            &format!(
                "one {what} per position: the mesh has {}",
                mesh.positions.len()
            ),
        ));
    }
    let values = given
        .iter()
        .enumerate()
        .map(|(k, v)| check(&format!("{field}.{name}[{k}]"), *v))
        .collect::<Result<_, _>>()?;
    Ok(Some(values))
}

/// Each triangle's corners' values of `values` (triangles' vertices are checked by
/// `primitives::triangles`, before this).
fn corners<'a, T: Copy>(mesh: &'a MeshFile, values: &'a [T]) -> impl Iterator<Item = [T; 3]> + 'a {
    mesh.triangles
        .iter()
        .map(move |t| t.0.map(|k| values[k as usize]))
}

/// One mesh's triangles' texture coordinates into `out` (zeros if it gives none).
fn mesh_uvs(
    c: &Ctx,
    field: &str,
    mesh: &MeshFile,
    out: &mut Vec<PrimUv>,
) -> Result<(), SceneError> {
    let check = |at: &str, t: [f64; 2]| {
        if t.iter().any(|x| !x.is_finite() || x.abs() > 1e6) {
            return Err(c.err(at, t, "must be finite numbers within 1e6"));
        }
        Ok(t.map(|x| x as f32))
    };
    let Some(uvs) = per_vertex(c, field, ("uvs", "(u, v)"), &mesh.uvs, mesh, check)? else {
        out.resize(out.len() + mesh.triangles.len(), PrimUv::default());
        return Ok(());
    };
    out.extend(corners(mesh, &uvs).map(|[uv0, uv1, uv2]| PrimUv {
        uv0,
        uv1,
        uv2,
        pad: [0.0; 2],
    }));
    Ok(())
}

/// One mesh's triangles' vertex normals into `out`, each of unit length; zeros (the
/// triangle shaded flat) where the mesh gives none or a corner's is zero.
fn mesh_normals(
    c: &Ctx,
    field: &str,
    mesh: &MeshFile,
    out: &mut Vec<PrimNormals>,
) -> Result<(), SceneError> {
    // Normalised in f64: an f32 length of a normal past 1e19 overflows.
    let check = |at: &str, n: F3| {
        c.vec3(at, n, 1e30)?;
        Ok(glam::DVec3::from(n.0).normalize_or_zero().as_vec3())
    };
    let Some(unit) = per_vertex(c, field, ("normals", "normal"), &mesh.normals, mesh, check)?
    else {
        out.resize(out.len() + mesh.triangles.len(), PrimNormals::default());
        return Ok(());
    };
    out.extend(corners(mesh, &unit).map(|[a, b, c]| {
        match a == Vec3::ZERO || b == Vec3::ZERO || c == Vec3::ZERO {
            true => PrimNormals::default(),
            false => PrimNormals {
                n0: a.into(),
                n1: b.into(),
                n2: c.into(),
                ..Default::default()
            },
        }
    }));
    Ok(())
}

/// One mesh's triangles' vertex colours into `out` (white if it gives none), each in
/// [0, 1] as an albedo is.
fn mesh_colors(
    c: &Ctx,
    field: &str,
    mesh: &MeshFile,
    out: &mut Vec<PrimColors>,
) -> Result<(), SceneError> {
    let check = |at: &str, v: F3| c.albedo(at, v);
    let Some(colors) = per_vertex(c, field, ("colors", "colour"), &mesh.colors, mesh, check)?
    else {
        out.resize(out.len() + mesh.triangles.len(), PrimColors::WHITE);
        return Ok(());
    };
    out.extend(corners(mesh, &colors).map(|[c0, c1, c2]| PrimColors {
        c0,
        c1,
        c2,
        ..Default::default()
    }));
    Ok(())
}
