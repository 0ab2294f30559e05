//! An asset's vertices moved by its mesh's `scale`, `rotation` and `translation` into the
//! mesh's positions and triangles, each checked to stay within the coordinate bound.

use super::Loaded;
use crate::error::{Ctx, SceneError};
use crate::format::{MeshFile, F3, I3};
use glam::{Affine3A, Mat3, Vec3};

/// Moves the asset's vertices by the mesh's placement into its positions and triangles.
pub(super) fn place(
    c: &Ctx,
    field: &str,
    file: &str,
    m: &mut MeshFile,
    a: &Loaded,
) -> Result<(), SceneError> {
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
    m.uvs = a.uvs.iter().map(|t| t.map(|x| x as f64)).collect();
    m.colors = a.colors.iter().map(|v| F3(v.map(|x| x as f64))).collect();
    // A uniform scale leaves a normal's direction as it was; the rotation turns it.
    m.normals = a
        .normals
        .iter()
        .map(|v| {
            let n = rot * Vec3::from(*v);
            F3([n.x as f64, n.y as f64, n.z as f64])
        })
        .collect();
    m.triangles = a
        .triangles
        .iter()
        .map(|t| I3([t[0] as i64, t[1] as i64, t[2] as i64]))
        .collect();
    Ok(())
}
