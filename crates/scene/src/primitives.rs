//! The scene file's spheres, quads and meshes checked and turned into primitives (file
//! order), and the scene's geometry built from them: the BVH, with moving objects one
//! per frame. Every error names the field and the value.

use crate::animation::Animation;
use crate::attributes::{attributes, Attributes};
use crate::error::{Ctx, SceneError};
use crate::format::{MeshFile, SceneFile};
use crate::limits::MAX_COORD;
use crate::motion::{animation_geometry, build, FrameGeometry, MAX_MOVING_PRIMITIVE_FRAMES};
use glam::{Affine3A, Vec3};
use restir_frame::{Material, Primitive, PRIM_QUAD, PRIM_SPHERE, PRIM_TRIANGLE};
use std::collections::BTreeMap;

/// The materials a primitive may name: their values (emission) and each name's index.
pub(crate) struct Materials<'a> {
    pub c: &'a Ctx<'a>,
    pub list: &'a [Material],
    pub ids: &'a BTreeMap<String, u32>,
}

impl Materials<'_> {
    /// The index of material `name`; an unknown name's error lists the known ones.
    fn id(&self, field: String, name: &str) -> Result<u32, SceneError> {
        self.ids.get(name).copied().ok_or_else(|| {
            let known: Vec<&str> = self.ids.keys().map(|s| s.as_str()).collect();
            self.c.err(
                field,
                name,
                &format!("no such material (defined: {})", known.join(", ")),
            )
        })
    }
}

/// Every primitive of the file: spheres, then quads, then mesh triangles (an object's
/// number and the crowded check's field names follow this order), and their vertex
/// attributes (`attributes`).
pub(crate) fn primitives(
    f: &SceneFile,
    m: &Materials,
) -> Result<(Vec<Primitive>, Attributes), SceneError> {
    let mut prims = Vec::new();
    spheres(f, m, &mut prims)?;
    quads(f, m, &mut prims)?;
    let shapes = prims.len();
    for (i, mesh) in f.meshes.iter().enumerate() {
        triangles(&format!("meshes[{i}]"), mesh, m, &mut prims)?;
    }
    let textured = m
        .list
        .iter()
        .any(|mat| mat.texture != 0 || mat.emission_texture != 0 || mat.gloss_texture != 0);
    Ok((prims, attributes(m.c, f, shapes, textured)?))
}

fn spheres(f: &SceneFile, m: &Materials, prims: &mut Vec<Primitive>) -> Result<(), SceneError> {
    let c = m.c;
    for (i, s) in f.spheres.iter().enumerate() {
        let field = format!("spheres[{i}]");
        let material = m.id(format!("{field}.material"), &s.material)?;
        if m.list[material as usize].emission != [0.0; 3] {
            return Err(c.err(
                format!("{field}.material"),
                &s.material,
                "emissive spheres are not supported (emitters are triangles and quads)",
            ));
        }
        if m.list[material as usize].texture != 0 || m.list[material as usize].alpha_cutoff != 0.0 {
            return Err(c.err(
                format!("{field}.material"),
                &s.material,
                "textured and alpha-masked spheres are not supported (textures and masks go on triangles and quads)",
            ));
        }
        prims.push(Primitive {
            p: c.vec3(&format!("{field}.center"), s.center, MAX_COORD)?
                .into(),
            kind: PRIM_SPHERE,
            u: [0.0; 3],
            material,
            v: [0.0; 3],
            radius: c.positive(&format!("{field}.radius"), s.radius, MAX_COORD)?,
        });
    }
    Ok(())
}

fn quads(f: &SceneFile, m: &Materials, prims: &mut Vec<Primitive>) -> Result<(), SceneError> {
    let c = m.c;
    for (i, q) in f.quads.iter().enumerate() {
        let field = format!("quads[{i}]");
        let u = c.vec3(&format!("{field}.edge_u"), q.edge_u, MAX_COORD)?;
        let v = c.vec3(&format!("{field}.edge_v"), q.edge_v, MAX_COORD)?;
        let n = u.cross(v);
        if !(n.length_squared() > 0.0) || !n.length_squared().is_finite() {
            return Err(c.err(
                format!("{field}.edge_v"),
                q.edge_v,
                "edge_u and edge_v must span a parallelogram of non-zero area whose squared area is finite in f32 (below 3e38)",
            ));
        }
        let o = c.vec3(&format!("{field}.origin"), q.origin, MAX_COORD)?;
        for (k, corner) in [o + u, o + v, o + u + v].iter().enumerate() {
            if corner.abs().max_element() as f64 > MAX_COORD {
                return Err(c.err(
                    format!("{field}.edge_u"),
                    q.edge_u,
                    &format!("corner {k} lies beyond {MAX_COORD:e}"),
                ));
            }
        }
        prims.push(Primitive {
            p: o.into(),
            kind: PRIM_QUAD,
            u: u.into(),
            material: m.id(format!("{field}.material"), &q.material)?,
            v: v.into(),
            radius: 0.0,
        });
    }
    Ok(())
}

/// One mesh's triangles, each with the mesh's material or, read from a glTF file
/// without one, its own.
fn triangles(
    field: &str,
    mesh: &MeshFile,
    m: &Materials,
    prims: &mut Vec<Primitive>,
) -> Result<(), SceneError> {
    let c = m.c;
    let given = match &mesh.material {
        Some(name) => Some(m.id(format!("{field}.material"), name)?),
        None if mesh.triangle_materials.is_empty() => {
            return Err(c.err(
                format!("{field}.material"),
                "missing",
                "a mesh needs a material (a glTF file's own are used when it has none)",
            ))
        }
        None => None,
    };
    let mut positions = Vec::with_capacity(mesh.positions.len());
    for (k, p) in mesh.positions.iter().enumerate() {
        positions.push(c.vec3(&format!("{field}.positions[{k}]"), *p, MAX_COORD)?);
    }
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let mut v = [Vec3::ZERO; 3];
        for (k, &idx) in tri.iter().enumerate() {
            if idx < 0 || idx as usize >= positions.len() {
                return Err(c.err(
                    format!("{field}.triangles[{t}][{k}]"),
                    idx,
                    &format!("no such vertex (the mesh has {})", positions.len()),
                ));
            }
            v[k] = positions[idx as usize];
        }
        let material = match given {
            Some(id) => id,
            None => m.id(format!("{field}.file"), &mesh.triangle_materials[t])?,
        };
        // Zero-area triangles are kept: they are never hit (docs/numerics.md).
        prims.push(Primitive {
            p: v[0].into(),
            kind: PRIM_TRIANGLE,
            u: (v[1] - v[0]).into(),
            material,
            v: (v[2] - v[0]).into(),
            radius: 0.0,
        });
    }
    Ok(())
}

/// Refuses more primitives on one bounding box than a BVH can separate, naming the
/// first of them by its file field.
pub(crate) fn separable(c: &Ctx, f: &SceneFile, prims: &[Primitive]) -> Result<(), SceneError> {
    let Some((first, count)) = crate::bvh::crowded(prims) else {
        return Ok(());
    };
    let n = (f.spheres.len(), f.quads.len());
    let field = if first < n.0 {
        format!("spheres[{first}]")
    } else if first < n.0 + n.1 {
        format!("quads[{}]", first - n.0)
    } else {
        let mut t = first - n.0 - n.1;
        let mut m = 0;
        while t >= f.meshes[m].triangles.len() {
            t -= f.meshes[m].triangles.len();
            m += 1;
        }
        format!("meshes[{m}].triangles[{t}]")
    };
    Err(c.err(
        field,
        count,
        &format!(
            "{count} primitives share this one's bounding box; a BVH cannot separate them (at most {} may)",
            crate::bvh::MAX_COINCIDENT
        ),
    ))
}

/// The scene's geometry at load: with moving objects every frame's (kept in the animation)
/// and frame 0's returned; otherwise the one still frame. `prims` are in file order.
pub(crate) fn scene_geometry(
    c: &Ctx,
    f: &SceneFile,
    prims: Vec<Primitive>,
    attributes: &Attributes,
    materials: &[Material],
    animation: Option<&mut Animation>,
) -> Result<FrameGeometry, SceneError> {
    let (ns, nq) = (f.spheres.len() as u32, f.quads.len() as u32);
    let mut object: Vec<u32> = (0..ns + nq).collect();
    for (m, mesh) in f.meshes.iter().enumerate() {
        object.extend(std::iter::repeat_n(
            ns + nq + m as u32,
            mesh.triangles.len(),
        ));
    }
    let count = (ns + nq) as usize + f.meshes.len();
    let fail = |reason: String| SceneError {
        file: c.file.to_path_buf(),
        field: String::new(),
        value: String::new(),
        reason,
    };
    match animation {
        Some(a) if a.moving_objects => {
            let total = a.frames as u64 * prims.len() as u64;
            if total > MAX_MOVING_PRIMITIVE_FRAMES {
                return Err(c.err(
                    "animation.frames",
                    a.frames,
                    &format!("with moving objects, frames x primitives may be at most {MAX_MOVING_PRIMITIVE_FRAMES} (every frame's BVH is kept); here {total}"),
                ));
            }
            a.geometry = animation_geometry(
                &prims,
                &object,
                attributes,
                &a.objects,
                a.frames,
                materials,
                &mut a.object_trees_ms,
            )
            .map_err(fail)?;
            Ok(a.geometry[0].clone())
        }
        _ => build(
            prims,
            &object,
            attributes,
            vec![Affine3A::IDENTITY; count],
            materials,
        )
        .map_err(fail),
    }
}
