//! The BVH: built on the host by obvhs as a compressed wide BVH (CWBVH: 8 children a
//! node, Ylitie et al. 2017), traversed on the CPU (`restir_cpu::traversal`) and in WGSL
//! (`shaders/shared/traversal.wgsl`) by one port of obvhs's traversal.

pub mod refit;
pub mod two_level;

use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::cwbvh::CwBvh;
use restir_frame::{BvhNode, Primitive, BVH_STACK, EDGE_EPS, PRIM_SPHERE, PRIM_TRIANGLE};

#[derive(Clone)]
pub struct Bvh {
    /// None for a scene without geometry.
    pub wide: Option<CwBvh>,
    /// The GPU copy of `wide.nodes` (the same bytes).
    pub nodes: Vec<BvhNode>,
    /// The union of the primitives' corners (zero without geometry).
    pub bounds: (Vec3A, Vec3A),
}

/// The number of node levels of the tree (the root alone: 1): the traversal keeps at most
/// one node group a level on its stack.
fn depth(nodes: &[obvhs::cwbvh::node::CwBvhNode]) -> usize {
    let mut deepest = 0;
    let mut todo = vec![(0usize, 1usize)];
    while let Some((i, d)) = todo.pop() {
        deepest = deepest.max(d);
        let n = &nodes[i];
        for c in 0..8 {
            if !n.is_leaf(c) {
                todo.push((n.child_node_index(c) as usize, d + 1));
            }
        }
    }
    deepest
}

/// The box of a primitive's corners (a sphere's cube).
fn corners_box(p: &Primitive) -> Aabb {
    let o = Vec3A::from(p.p);
    if p.kind == PRIM_SPHERE {
        let r = Vec3A::splat(p.radius);
        return Aabb {
            min: o - r,
            max: o + r,
        };
    }
    let (u, v) = (Vec3A::from(p.u), Vec3A::from(p.v));
    let far = if p.kind == PRIM_TRIANGLE {
        o
    } else {
        o + u + v
    };
    let mut b = Aabb { min: o, max: o };
    for q in [o, o + u, o + v, far] {
        b.min = b.min.min(q);
        b.max = b.max.max(q);
    }
    b
}

/// A primitive's box in the BVH: its corners' box holding every point its ray test
/// accepts.
pub fn primitive_aabb(p: &Primitive) -> Aabb {
    holding_accepted(p, corners_box(p))
}

/// Corner box `b` of `p` grown to hold every point `p`'s ray test accepts.
fn holding_accepted(p: &Primitive, mut b: Aabb) -> Aabb {
    if p.kind != PRIM_SPHERE {
        // The ray test accepts points up to EDGE_EPS (in a and b) past the edges, up to
        // EDGE_EPS (|u| + |v|) outside the corners' box: the box holds twice that, so
        // that every point the test accepts is inside it (and no box is flat).
        let pad = 2.0 * EDGE_EPS * (Vec3A::from(p.u).length() + Vec3A::from(p.v).length());
        b.min -= Vec3A::splat(pad);
        b.max += Vec3A::splat(pad);
    }
    b
}

/// Most primitives that may share one bounding box: obvhs cannot split such a set, and
/// builds a tree as deep as it is large (20,000 coincident spheres took 13 s and gave
/// 19,995 levels).
pub const MAX_COINCIDENT: usize = 32;

/// The first primitive of the largest set sharing one bounding box, and the set's size,
/// when it is larger than `MAX_COINCIDENT`.
pub fn crowded(prims: &[Primitive]) -> Option<(usize, usize)> {
    let mut sets: std::collections::HashMap<[u32; 6], (usize, usize)> = Default::default();
    for (i, p) in prims.iter().enumerate() {
        let b = primitive_aabb(p);
        let key = [b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z].map(f32::to_bits);
        sets.entry(key).or_insert((i, 0)).1 += 1;
    }
    sets.into_values()
        .filter(|&(_, n)| n > MAX_COINCIDENT)
        .max_by_key(|&(first, n)| (n, std::cmp::Reverse(first)))
}

impl Bvh {
    /// The BVH of a scene without geometry.
    pub fn empty() -> Bvh {
        Bvh {
            wide: None,
            nodes: Vec::new(),
            bounds: (Vec3A::ZERO, Vec3A::ZERO),
        }
    }

    /// Builds the BVH and returns the primitives reordered into leaf order.
    pub fn build(prims: Vec<Primitive>) -> Result<(Bvh, Vec<Primitive>), String> {
        Self::build_with(prims, obvhs::BvhBuildParams::medium_build())
    }

    /// `build` with obvhs's build parameters (a test builds other trees of one scene).
    pub fn build_with(
        prims: Vec<Primitive>,
        params: obvhs::BvhBuildParams,
    ) -> Result<(Bvh, Vec<Primitive>), String> {
        if prims.is_empty() {
            return Ok((Bvh::empty(), prims));
        }
        let bounds = corner_bounds(&prims);
        let aabbs = leaf_boxes(&prims, scale_pad(bounds));
        let wide = obvhs::cwbvh::builder::build_cwbvh(
            &aabbs,
            build_params(params),
            &mut Default::default(),
        );
        let ordered = wide
            .primitive_indices
            .iter()
            .map(|&i| prims[i as usize])
            .collect();
        Ok((Self::wrap(wide, bounds)?, ordered))
    }

    /// The BVH of tree `wide` (its `primitive_indices` those of the primitives whose
    /// corners' bounds are `bounds`), refused where too deep for the GPU's stack.
    pub fn wrap(wide: CwBvh, bounds: (Vec3A, Vec3A)) -> Result<Bvh, String> {
        let depth = depth(&wide.nodes);
        if depth > BVH_STACK as usize {
            return Err(format!(
                "the BVH is {depth} levels deep; the GPU traversal stack holds {BVH_STACK}"
            ));
        }
        let nodes = bytemuck::cast_slice(&wide.nodes).to_vec();
        Ok(Bvh {
            wide: Some(wide),
            nodes,
            bounds,
        })
    }
}

/// obvhs's build parameters `params` as the scene's trees use them.
pub fn build_params(params: obvhs::BvhBuildParams) -> obvhs::BvhBuildParams {
    // Split primitives would appear twice in `primitive_indices`.
    obvhs::BvhBuildParams {
        pre_split: false,
        ..params
    }
}

/// The union of the primitives' corners (`prims` not empty).
pub fn corner_bounds(prims: &[Primitive]) -> (Vec3A, Vec3A) {
    prims.iter().map(corners_box).fold(
        (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY)),
        |(lo, hi), b| (lo.min(b.min), hi.max(b.max)),
    )
}

/// The pad every box gets in a scene whose corners' bounds are `bounds`. The node test's
/// planes are rounded at the coordinates' precision, which a box's own pad need not cover
/// (a small triangle far from the origin): every box also gets 1e-6 of the scene's scale,
/// 8 of its ulps (docs/numerics.md).
pub fn scale_pad(bounds: (Vec3A, Vec3A)) -> Vec3A {
    let scale = (bounds.1 - bounds.0)
        .length()
        .max(bounds.0.abs().max(bounds.1.abs()).max_element());
    Vec3A::splat(1e-6 * scale)
}

/// The primitives' boxes in the tree: each holding every point its ray test accepts,
/// grown by `pad`.
pub fn leaf_boxes(prims: &[Primitive], pad: Vec3A) -> Vec<Aabb> {
    prims
        .iter()
        .map(|p| {
            let b = primitive_aabb(p);
            Aabb {
                min: b.min - pad,
                max: b.max + pad,
            }
        })
        .collect()
}
