//! The BVH: built on the host by obvhs (BVH2), traversed on the CPU through obvhs and in
//! WGSL (`shaders/shared/traversal.wgsl`) by a port of obvhs's stack traversal.

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use restir_frame::{BvhNode, Primitive, BVH_STACK, PRIM_SPHERE, PRIM_TRIANGLE};

#[derive(Clone)]
pub struct Bvh {
    /// None for a scene without geometry.
    pub bvh2: Option<Bvh2>,
    /// The GPU copy of `bvh2.nodes`.
    pub nodes: Vec<BvhNode>,
}

pub fn primitive_aabb(p: &Primitive) -> Aabb {
    let o = Vec3A::from(p.p);
    if p.kind == PRIM_SPHERE {
        let r = Vec3A::splat(p.radius);
        Aabb {
            min: o - r,
            max: o + r,
        }
    } else {
        let (u, v) = (Vec3A::from(p.u), Vec3A::from(p.v));
        let far = if p.kind == PRIM_TRIANGLE {
            o
        } else {
            o + u + v
        };
        let pts = [o, o + u, o + v, far];
        let mut b = Aabb { min: o, max: o };
        for q in pts {
            b.min = b.min.min(q);
            b.max = b.max.max(q);
        }
        // Flat boxes (an axis-aligned quad) are valid for the slab test, but a tiny pad
        // keeps them robust against the reciprocal direction's rounding.
        let pad = (b.max - b.min).max_element() * 1e-6;
        b.min -= Vec3A::splat(pad);
        b.max += Vec3A::splat(pad);
        b
    }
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
    /// Builds the BVH and returns the primitives reordered into leaf order.
    pub fn build(prims: Vec<Primitive>) -> Result<(Bvh, Vec<Primitive>), String> {
        if prims.is_empty() {
            return Ok((
                Bvh {
                    bvh2: None,
                    nodes: Vec::new(),
                },
                prims,
            ));
        }
        let aabbs: Vec<Aabb> = prims.iter().map(primitive_aabb).collect();
        let bvh2 = obvhs::bvh2::builder::build_bvh2(
            &aabbs,
            obvhs::BvhBuildParams::medium_build(),
            &mut std::time::Duration::default(),
        );
        // The traversal pushes at most one node per level.
        let depth = bvh2.depth(0);
        if depth >= BVH_STACK as usize {
            return Err(format!(
                "the BVH is {depth} levels deep; the GPU traversal stack holds {BVH_STACK}"
            ));
        }
        let ordered = bvh2
            .primitive_indices
            .iter()
            .map(|&i| prims[i as usize])
            .collect();
        let nodes = bvh2
            .nodes
            .iter()
            .map(|n| BvhNode {
                min: Vec3::from(n.aabb.min).into(),
                prim_count: n.prim_count,
                max: Vec3::from(n.aabb.max).into(),
                first_index: n.first_index,
            })
            .collect();
        Ok((
            Bvh {
                bvh2: Some(bvh2),
                nodes,
            },
            ordered,
        ))
    }

    pub fn extent(&self) -> f32 {
        match self.nodes.first() {
            Some(root) => {
                let d = (Vec3::from(root.max) - Vec3::from(root.min)).length();
                if d > 0.0 && d.is_finite() {
                    d
                } else {
                    1.0
                }
            }
            None => 1.0,
        }
    }
}
