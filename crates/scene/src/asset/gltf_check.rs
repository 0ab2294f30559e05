//! Checks on a glTF document made before any of its buffers is read or any triangle
//! placed: its node hierarchy has no cycle and places no more nodes, triangles and
//! vertices than an asset may hold (counted from the accessors' counts, shared children
//! counted once for each path to them), and every accessor read lies, with its type,
//! within its buffer view and the view within its buffer, so that the gltf crate's
//! readers neither panic nor stop short. A strip or fan of n corners holds n - 2
//! triangles.

use super::gltf_prim::is_triangles;
use super::gltf_quantized::{ATTRIBUTE_TYPES, QUANTIZATION};
use super::MAX_ASSET_TRIANGLES;
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use gltf::{Accessor, Document, Primitive};

/// Most vertices the nodes of one glTF file may place: three for each triangle.
const MAX_ASSET_VERTICES: u64 = 3 * MAX_ASSET_TRIANGLES as u64;

/// How many times each node is placed: the number of paths to it from the scene's
/// `roots`. Refuses a cycle, naming a node on it.
pub(super) fn placements(doc: &Document, roots: &[usize]) -> Result<Vec<u64>, String> {
    let children: Vec<Vec<usize>> = doc
        .nodes()
        .map(|n| n.children().map(|c| c.index()).collect())
        .collect();
    // Depth first, without recursion (a chain may be millions of nodes deep): 0 unseen,
    // 1 on the path being walked, 2 done. `order` lists every node after its children.
    let mut state = vec![0u8; children.len()];
    let mut order = Vec::new();
    for &root in roots {
        if state[root] != 0 {
            continue;
        }
        state[root] = 1;
        let mut path = vec![(root, 0usize)];
        while let Some((node, next)) = path.last_mut() {
            let node = *node;
            let Some(&child) = children[node].get(*next) else {
                state[node] = 2;
                order.push(node);
                path.pop();
                continue;
            };
            *next += 1;
            match state[child] {
                0 => {
                    state[child] = 1;
                    path.push((child, 0));
                }
                1 => {
                    return Err(format!(
                        "node {child} is its own ancestor (node {node} lists it as a child): the node hierarchy must have no cycle"
                    ))
                }
                _ => {}
            }
        }
    }
    let mut count = vec![0u64; children.len()];
    for &root in roots {
        count[root] = count[root].saturating_add(1);
    }
    for &node in order.iter().rev() {
        for &child in &children[node] {
            count[child] = count[child].saturating_add(count[node]);
        }
    }
    Ok(count)
}

/// The triangles and vertices one placement of `mesh` adds, every primitive's accessors
/// checked (`at` names the node and mesh).
fn mesh_size(
    mesh: &gltf::Mesh,
    at: &str,
    position_types: &[DataType],
) -> Result<(u64, u64), String> {
    let (mut triangles, mut vertices) = (0u64, 0u64);
    for (k, prim) in mesh.primitives().enumerate() {
        let at = format!("{at} primitive {k}");
        // Points and lines are left out (`gltf_prim`), their accessors never read.
        if !is_triangles(prim.mode()) {
            continue;
        }
        let (t, v) = primitive_size(&prim, &at, position_types)?;
        triangles = triangles.saturating_add(t);
        vertices = vertices.saturating_add(v);
    }
    Ok((triangles, vertices))
}

/// A primitive's triangles and vertices, its POSITION (of one of `position_types`) and
/// index accessors checked.
fn primitive_size(
    prim: &Primitive,
    at: &str,
    position_types: &[DataType],
) -> Result<(u64, u64), String> {
    let positions = prim
        .get(&gltf::Semantic::Positions)
        .ok_or(format!("{at}: no POSITION attribute"))?;
    check_accessor(&positions, at, "POSITION", position_types)?;
    if positions.dimensions() != Dimensions::Vec3 {
        return Err(format!(
            "{at}: POSITION accessor {} has type {}; positions are \"VEC3\"",
            positions.index(),
            type_name(positions.dimensions())
        ));
    }
    let n = positions.count() as u64;
    check_attributes(prim, at, n as usize)?;
    let corners = match prim.indices() {
        Some(i) => {
            let unsigned = [DataType::U8, DataType::U16, DataType::U32];
            check_accessor(&i, at, "indices", &unsigned)?;
            if i.dimensions() != Dimensions::Scalar {
                return Err(format!(
                    "{at}: index accessor {} has type {}; indices are \"SCALAR\"",
                    i.index(),
                    type_name(i.dimensions())
                ));
            }
            i.count() as u64
        }
        None => n,
    };
    match prim.mode() {
        Mode::Triangles if corners % 3 != 0 => Err(format!(
            "{at}: {corners} indices, not a whole number of triangles"
        )),
        Mode::Triangles => Ok((corners / 3, n)),
        mode if corners < 3 => Err(format!(
            "{at}: a {mode:?} of {corners} vertices; it needs at least 3"
        )),
        _ => Ok((corners - 2, n)),
    }
}

/// The vertex attributes the renderer reads besides POSITION (NORMAL, each TEXCOORD_n,
/// COLOR_0): of a type and component type glTF allows them, one per position, within
/// their views, so that no read comes short or reserves more than the positions do.
fn check_attributes(prim: &Primitive, at: &str, n: usize) -> Result<(), String> {
    use gltf::Semantic;
    let colour_types = [DataType::F32, DataType::U8, DataType::U16];
    for (semantic, a) in prim.attributes() {
        let (types, dims): (&[DataType], &[Dimensions]) = match semantic {
            Semantic::Normals => (&ATTRIBUTE_TYPES, &[Dimensions::Vec3]),
            Semantic::TexCoords(_) => (&ATTRIBUTE_TYPES, &[Dimensions::Vec2]),
            Semantic::Colors(0) => (&colour_types, &[Dimensions::Vec3, Dimensions::Vec4]),
            _ => continue,
        };
        let what = semantic.to_string();
        check_accessor(&a, at, &what, types)?;
        if !dims.contains(&a.dimensions()) {
            return Err(format!(
                "{at}: {what} accessor {} has type {}",
                a.index(),
                type_name(a.dimensions())
            ));
        }
        if a.count() != n {
            return Err(format!(
                "{at}: {what} accessor {} has {} elements for {n} positions",
                a.index(),
                a.count()
            ));
        }
    }
    Ok(())
}

/// An accessor of one of `types` with at least one element, lying within its buffer
/// view (and any sparse indices and values within theirs), each view within its buffer.
fn check_accessor(a: &Accessor, at: &str, what: &str, types: &[DataType]) -> Result<(), String> {
    let at = format!("{at}: {what} accessor {}", a.index());
    if !types.contains(&a.data_type()) {
        let allowed: Vec<String> = types.iter().map(|t| t.as_gl_enum().to_string()).collect();
        return Err(format!(
            "{at}: componentType {} ({}); {what} must be {}",
            a.data_type().as_gl_enum(),
            component_name(a.data_type()),
            allowed.join(" or ")
        ));
    }
    if a.count() == 0 {
        return Err(format!("{at}: count 0"));
    }
    let size = a.size() as u64;
    if let Some(view) = a.view() {
        span(&at, &view, a.offset(), a.count(), size)?;
    }
    if let Some(sparse) = a.sparse() {
        let n = sparse.count();
        if n == 0 || n > a.count() {
            return Err(format!(
                "{at}: {n} sparse values; 1 to its count {} may be",
                a.count()
            ));
        }
        let (i, v) = (sparse.indices(), sparse.values());
        let index_size = i.index_type().size() as u64;
        span(
            &format!("{at} sparse indices"),
            &i.view(),
            i.offset(),
            n,
            index_size,
        )?;
        span(
            &format!("{at} sparse values"),
            &v.view(),
            v.offset(),
            n,
            size,
        )?;
    }
    Ok(())
}

/// An accessor's `type` as the file writes it ("VEC3", "SCALAR"), not the gltf crate's
/// variant name.
fn type_name(d: Dimensions) -> String {
    format!("\"{}\"", format!("{d:?}").to_uppercase())
}

/// A componentType's name in the glTF specification.
fn component_name(t: DataType) -> &'static str {
    match t {
        DataType::I8 => "BYTE",
        DataType::U8 => "UNSIGNED_BYTE",
        DataType::I16 => "SHORT",
        DataType::U16 => "UNSIGNED_SHORT",
        DataType::U32 => "UNSIGNED_INT",
        DataType::F32 => "FLOAT",
    }
}

/// `count` elements of `size` bytes from `offset` in `view`, at its stride, end within
/// the view, and the view within its buffer's byteLength.
fn span(
    at: &str,
    view: &gltf::buffer::View,
    offset: usize,
    count: usize,
    size: u64,
) -> Result<(), String> {
    let stride = view.stride().map_or(size, |s| s as u64);
    if stride < size {
        return Err(format!(
            "{at}: buffer view {} has byteStride {stride}, less than its elements' {size} bytes",
            view.index()
        ));
    }
    let end = (offset as u64)
        .saturating_add(stride.saturating_mul(count as u64 - 1))
        .saturating_add(size);
    if end > view.length() as u64 {
        return Err(format!(
            "{at}: {count} elements from byte {offset} end at byte {end}, past buffer view {} ({} bytes)",
            view.index(),
            view.length()
        ));
    }
    let view_end = (view.offset() as u64).saturating_add(view.length() as u64);
    let buffer = view.buffer();
    if view_end > buffer.length() as u64 {
        return Err(format!(
            "{at}: buffer view {} ends at byte {view_end}, past buffer {} ({} bytes)",
            view.index(),
            buffer.index(),
            buffer.length()
        ));
    }
    Ok(())
}

/// Checks every mesh the nodes place (`count`: each node's placements) and the totals
/// they come to, before anything is read: nodes placed, triangles and vertices.
pub(super) fn check_meshes(doc: &Document, count: &[u64]) -> Result<(), String> {
    let cap = MAX_ASSET_TRIANGLES as u64;
    let nodes: u64 = count.iter().fold(0, |a, &c| a.saturating_add(c));
    if nodes > cap {
        let k = (0..count.len()).max_by_key(|&k| count[k]).unwrap_or(0);
        return Err(format!(
            "its nodes are placed {nodes} times in all; at most {cap} (node {k}: {} times, through shared children)",
            count[k]
        ));
    }
    // Positions are FLOAT, or integers where the file uses KHR_mesh_quantization.
    let position_types = match doc.extensions_used().any(|e| e == QUANTIZATION) {
        true => &ATTRIBUTE_TYPES[..],
        false => &ATTRIBUTE_TYPES[..1],
    };
    // Each mesh placed: its triangles and vertices (checked once, however often it is
    // placed) and its placements.
    let mut meshes: Vec<Option<((u64, u64), u64)>> = vec![None; doc.meshes().len()];
    for node in doc.nodes().filter(|n| count[n.index()] > 0) {
        let Some(mesh) = node.mesh() else { continue };
        let placed = match &mut meshes[mesh.index()] {
            Some((_, placed)) => placed,
            slot => {
                let at = format!("node {} mesh '{}'", node.index(), mesh.name().unwrap_or(""));
                &mut slot.insert((mesh_size(&mesh, &at, position_types)?, 0)).1
            }
        };
        *placed = placed.saturating_add(count[node.index()]);
    }
    for (what, max, of) in [
        (
            "triangles",
            cap,
            (|s: (u64, u64)| s.0) as fn((u64, u64)) -> u64,
        ),
        ("vertices", MAX_ASSET_VERTICES, |s| s.1),
    ] {
        let each = |m: &Option<((u64, u64), u64)>| m.map_or(0, |(s, n)| of(s).saturating_mul(n));
        let total = meshes.iter().map(each).fold(0u64, u64::saturating_add);
        if total > max {
            let k = (0..meshes.len()).max_by_key(|&k| each(&meshes[k])).unwrap();
            let (size, placed) = meshes[k].unwrap();
            return Err(format!(
                "its nodes place {total} {what}; at most {max} (mesh {k}: {} {what}, placed {placed} times)",
                of(size)
            ));
        }
    }
    Ok(())
}
