//! One glTF primitive's triangles: triangle lists as they are, strips and fans turned
//! into lists (with glTF's winding for each), moved by their node's transform; the
//! attributes the renderer does not read are warned of.

use super::notes::Notes;
use super::Loaded;
use glam::{Mat4, Vec3};
use gltf::accessor::Item;
use gltf::mesh::Mode;
use gltf::Semantic;

/// The triangles of a primitive of `mode` over `indices`, as glTF 2.0 (section 3.7.2.1)
/// defines them: a strip's triangle i is (i, i + 1, i + 2) for even i and (i, i + 2,
/// i + 1) for odd i, so that all face one way; a fan's is (i + 1, i + 2, 0). None for a
/// mode of points or lines.
pub(crate) fn triangles(mode: Mode, indices: &[u32]) -> Option<Vec<[u32; 3]>> {
    let n = indices.len();
    let at = |k: usize| indices[k];
    Some(match mode {
        Mode::Triangles => indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
        Mode::TriangleStrip => (0..n.saturating_sub(2))
            .map(|i| match i % 2 {
                0 => [at(i), at(i + 1), at(i + 2)],
                _ => [at(i), at(i + 2), at(i + 1)],
            })
            .collect(),
        Mode::TriangleFan => (0..n.saturating_sub(2))
            .map(|i| [at(i + 1), at(i + 2), at(0)])
            .collect(),
        _ => return None,
    })
}

/// Whether `mode` draws triangles (a list, a strip or a fan).
pub(crate) fn is_triangles(mode: Mode) -> bool {
    matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    )
}

/// Warns of the primitive's attributes that are not read.
fn attribute_notes(prim: &gltf::Primitive, at: &str, notes: &mut Notes) {
    use gltf::Semantic;
    for (semantic, _) in prim.attributes() {
        let (feature, says) = match semantic {
            Semantic::Colors(k) if k > 0 => (
                "COLOR_n past COLOR_0",
                "ignored: COLOR_0 multiplies the base colour",
            ),
            Semantic::Joints(_) | Semantic::Weights(_) => (
                "JOINTS_n/WEIGHTS_n (skinning)",
                "ignored: the mesh renders in its bind pose",
            ),
            _ => continue,
        };
        notes.add(feature, at, says);
    }
    if prim.morph_targets().next().is_some() {
        notes.add(
            "morph targets",
            at,
            "ignored: the mesh renders with its base positions",
        );
    }
}

/// Adds one (checked) primitive's triangles, moved by `m`, to `out`.
pub(super) fn add_primitive(
    out: &mut Loaded,
    prim: &gltf::Primitive,
    buffers: &[Vec<u8>],
    m: Mat4,
    at: &str,
) -> Result<(), String> {
    if !is_triangles(prim.mode()) {
        out.notes.add(
            "points and lines",
            at,
            &format!("mode {:?} is not rendered: left out", prim.mode()),
        );
        return Ok(());
    }
    attribute_notes(prim, at, &mut out.notes);
    let get = |b: gltf::Buffer| buffers.get(b.index()).map(|d| &d[..]);
    let reader = prim.reader(get);
    let positions: Vec<Vec3> = attribute(prim, get, (Semantic::Positions, false), at)?
        .ok_or(format!("{at}: no POSITION attribute"))?
        .into_iter()
        .map(|p| m.transform_point3(Vec3::from(p)))
        .collect();
    let n = positions.len() as u32;
    let uvs = texture_coordinates(prim, (get, !out.quantized), n as usize, at, &mut out.notes)?;
    let normals = vertex_normals(prim, get, m, n as usize, at)?;
    let colors = reader.read_colors(0).map(|c| {
        c.into_rgb_f32()
            .map(|v| v.map(|x| x.clamp(0.0, 1.0)))
            .collect::<Vec<_>>()
    });
    if colors.as_ref().is_some_and(|c| c.len() != n as usize) {
        return Err(format!("{at}: COLOR_0 has another count than POSITION"));
    }
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None if prim.indices().is_some() => return Err(format!("{at}: unreadable indices")),
        None => (0..n).collect(),
    };
    if prim.mode() == Mode::Triangles && indices.len() % 3 != 0 {
        return Err(format!(
            "{at}: {} indices, not a whole number of triangles",
            indices.len()
        ));
    }
    // A mirroring transform turns counter-clockwise into clockwise (glTF 2.0, 3.7.4):
    // swapping two corners keeps the front, which one-sided emitters light, where it was.
    let mirrored = m.determinant() < 0.0;
    let base = out.positions.len() as u32;
    let tris = triangles(prim.mode(), &indices).unwrap_or_default();
    for (t, tri) in tris.into_iter().enumerate() {
        if let Some(&bad) = tri.iter().find(|&&i| i >= n) {
            return Err(format!("{at} triangle {t}: no vertex {bad} (it has {n})"));
        }
        let [a, b, c] = tri.map(|i| base + i);
        out.triangles
            .push(if mirrored { [a, c, b] } else { [a, b, c] });
        out.triangle_material.push(prim.material().index());
    }
    let attributes = super::VertexAttributes {
        uvs,
        normals,
        colors,
    };
    out.add_attributes(out.positions.len(), n as usize, attributes);
    out.positions.extend(positions);
    Ok(())
}

/// The primitive's `semantic` attribute as floats, in any component type it may have
/// (`gltf_quantized`), integers normalised where the accessor says so or `normalise`;
/// None where it has none.
fn attribute<'a, 's, const N: usize>(
    prim: &gltf::Primitive<'a>,
    get: impl Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
    (semantic, normalise): (Semantic, bool),
    at: &str,
) -> Result<Option<Vec<[f32; N]>>, String>
where
    [f32; N]: Item,
    [i8; N]: Item,
    [u8; N]: Item,
    [i16; N]: Item,
    [u16; N]: Item,
{
    let Some(a) = prim.get(&semantic) else {
        return Ok(None);
    };
    let what = format!("{at}: {} accessor {}", semantic.to_string(), a.index());
    let kind = a.data_type();
    let normalized = a.normalized() || normalise;
    match super::gltf_quantized::floats(a, get, normalized) {
        Some(v) => Ok(Some(v)),
        None if kind == gltf::accessor::DataType::U32 => Err(format!(
            "{what}: componentType 5125 (UNSIGNED_INT) is not a vertex attribute's"
        )),
        None => Err(format!(
            "{what}: no bytes to read (no bufferView, or none in its buffer)"
        )),
    }
}

/// The primitive's vertex normals (NORMAL), moved by `m` (its inverse transpose, which
/// keeps them normal under a scale that differs by axis); None where it has none.
fn vertex_normals<'a, 's>(
    prim: &gltf::Primitive<'a>,
    get: impl Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
    m: Mat4,
    n: usize,
    at: &str,
) -> Result<Option<Vec<[f32; 3]>>, String> {
    let Some(normals) = attribute::<3>(prim, get, (Semantic::Normals, false), at)? else {
        return Ok(None);
    };
    let turn = m.inverse().transpose();
    let normals: Vec<[f32; 3]> = normals
        .into_iter()
        .map(|v| super::finite_or_zero(turn.transform_vector3(Vec3::from(v))))
        .collect();
    if normals.len() != n {
        return Err(format!(
            "{at}: NORMAL has {} entries for {n} positions",
            normals.len()
        ));
    }
    Ok(Some(normals))
}

/// The texture coordinates the primitive's base-colour texture reads (its `texCoord`
/// set; integers normalised where the accessor says so or `normalise`), or without one
/// its emission or metallic-roughness texture, one per position, moved by its
/// KHR_texture_transform if it has one; None without such a texture, and warned of
/// without the set.
fn texture_coordinates<'a, 's>(
    prim: &gltf::Primitive<'a>,
    (get, normalise): (impl Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>, bool),
    n: usize,
    at: &str,
    notes: &mut Notes,
) -> Result<Option<Vec<[f32; 2]>>, String> {
    let material = prim.material();
    let pbr = material.pbr_metallic_roughness();
    let textures = [
        ("baseColorTexture", pbr.base_color_texture()),
        ("emissiveTexture", material.emissive_texture()),
        ("metallicRoughnessTexture", pbr.metallic_roughness_texture()),
    ];
    let mut textures = textures
        .into_iter()
        .filter_map(|(name, t)| Some((name, t?)));
    let Some((first, t)) = textures.next() else {
        return Ok(None);
    };
    let coordinates = |t: &gltf::texture::Info| (t.tex_coord(), t.texture_transform().is_some());
    for (name, _) in textures.filter(|(_, o)| coordinates(o) != coordinates(&t)) {
        notes.add(
            &format!("{name} on other coordinates"),
            at,
            &format!("sampled at the {first}'s (its texCoord or KHR_texture_transform differ)"),
        );
    }
    let feature = format!("{first} without TEXCOORD");
    let transform = t.texture_transform();
    let set = transform
        .as_ref()
        .and_then(|x| x.tex_coord())
        .unwrap_or(t.tex_coord());
    let Some(uvs) = attribute::<2>(prim, get, (Semantic::TexCoords(set), normalise), at)? else {
        notes.add(
            &feature,
            at,
            &format!("no TEXCOORD_{set}: its texture is sampled at (0, 0) alone"),
        );
        return Ok(None);
    };
    let uvs: Vec<[f32; 2]> = match transform {
        Some(x) => {
            let m = uv_transform(x.offset(), x.rotation(), x.scale());
            uvs.into_iter().map(m).collect()
        }
        None => uvs,
    };
    if uvs.len() != n {
        return Err(format!(
            "{at}: TEXCOORD_{set} has {} entries for {n} positions",
            uvs.len()
        ));
    }
    Ok(Some(uvs))
}

/// KHR_texture_transform's matrix, translation * rotation * scale, on (u, v, 1):
/// u' = cos sx u + sin sy v + ox, v' = -sin sx u + cos sy v + oy. The rotation's sign is
/// the one the Khronos sample TextureTransformTest (assimp-testmodels) shows right: its
/// arrow points at the green marker, where the other sign points at the red one.
pub(crate) fn uv_transform(
    offset: [f32; 2],
    rotation: f32,
    scale: [f32; 2],
) -> impl Fn([f32; 2]) -> [f32; 2] {
    let (s, c) = rotation.sin_cos();
    move |[u, v]| {
        let (su, sv) = (scale[0] * u, scale[1] * v);
        [c * su + s * sv + offset[0], -s * su + c * sv + offset[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// By hand: offset (0.5, 0), a quarter turn, scale (2, 1) take (1, 0) through (2, 0)
    /// and (0, -2) to (0.5, -2), and (0, 1) through (0, 1) and (1, 0) to (1.5, 0).
    #[test]
    fn texture_transforms_follow_the_extensions_matrix() {
        let m = uv_transform([0.5, 0.0], std::f32::consts::FRAC_PI_2, [2.0, 1.0]);
        let near =
            |a: [f32; 2], b: [f32; 2]| (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6;
        assert!(near(m([1.0, 0.0]), [0.5, -2.0]), "{:?}", m([1.0, 0.0]));
        assert!(near(m([0.0, 1.0]), [1.5, 0.0]), "{:?}", m([0.0, 1.0]));
        assert!(near(m([0.0, 0.0]), [0.5, 0.0]));
    }

    #[test]
    fn strips_and_fans_become_triangles_facing_one_way() {
        let strip = triangles(Mode::TriangleStrip, &[0, 1, 2, 3, 4]).unwrap();
        assert_eq!(strip, [[0, 1, 2], [1, 3, 2], [2, 3, 4]]);
        let fan = triangles(Mode::TriangleFan, &[0, 1, 2, 3]).unwrap();
        assert_eq!(fan, [[1, 2, 0], [2, 3, 0]]);
        assert!(triangles(Mode::TriangleStrip, &[0, 1]).unwrap().is_empty());
        assert!(triangles(Mode::Lines, &[0, 1]).is_none());
    }
}
