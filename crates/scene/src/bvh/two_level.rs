//! The BVH of an animation with moving objects, without a rebuild a frame: the objects that
//! never move share one tree and each moving object has its own, all built once by obvhs
//! (at frame 0's poses); each frame refits the moving objects' trees (`refit`) and places
//! every tree under a small top-level tree over their roots' boxes, one tree of world-space
//! boxes that the traversals walk as they walk any (the trees are joined, not instanced).

use super::{build_params, leaf_boxes, refit::refit, Bvh};
use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::cwbvh::CwBvh;
use restir_frame::Primitive;
use std::borrow::Cow;

/// The trees of an animation's objects, built once.
pub struct ObjectTrees {
    groups: Vec<Group>,
    /// The pad of every box: from the bounds of the whole animation, so that a tree built
    /// once holds in every frame (`super::scale_pad`).
    pad: Vec3A,
}

/// One tree: the still objects' primitives or one moving object's.
struct Group {
    /// The group's primitives (file indices) in its tree's leaf order.
    leaves: Vec<u32>,
    nodes: Vec<CwBvhNode>,
    /// The root's box where the group never moves.
    still: Option<Aabb>,
}

impl ObjectTrees {
    /// Builds the trees of `prims` (frame 0's, file order; `object[i]` is primitive i's
    /// object, `moves[o]` whether object o ever moves).
    pub fn build(prims: &[Primitive], object: &[u32], moves: &[bool], pad: Vec3A) -> Self {
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); moves.len() + 1];
        for (i, &o) in object.iter().enumerate() {
            let g = if moves[o as usize] { o as usize + 1 } else { 0 };
            members[g].push(i as u32);
        }
        let groups = members
            .iter()
            .enumerate()
            .filter(|(_, m)| !m.is_empty())
            .map(|(g, m)| {
                let mine: Vec<Primitive> = m.iter().map(|&i| prims[i as usize]).collect();
                let tree = build(&leaf_boxes(&mine, pad), 3);
                Group {
                    leaves: tree
                        .primitive_indices
                        .iter()
                        .map(|&k| m[k as usize])
                        .collect(),
                    still: (g == 0).then_some(tree.total_aabb),
                    nodes: tree.nodes,
                }
            })
            .collect();
        ObjectTrees { groups, pad }
    }

    /// The BVH of frame `prims` (file order, every object at this frame's pose).
    pub fn frame(&self, prims: &[Primitive], bounds: (Vec3A, Vec3A)) -> Result<Bvh, String> {
        let trees: Vec<(Cow<[CwBvhNode]>, Aabb)> = self
            .groups
            .iter()
            .map(|g| match g.still {
                Some(b) => (Cow::Borrowed(&g.nodes[..]), b),
                None => {
                    let mine: Vec<Primitive> =
                        g.leaves.iter().map(|&i| prims[i as usize]).collect();
                    let mut nodes = g.nodes.clone();
                    let b = refit(&mut nodes, &leaf_boxes(&mine, self.pad));
                    (Cow::Owned(nodes), b)
                }
            })
            .collect();
        let leaves: Vec<u32> = self.groups.iter().flat_map(|g| g.leaves.clone()).collect();
        let nodes = match &trees[..] {
            [] => return Ok(Bvh::empty()),
            [(one, _)] => one.to_vec(),
            _ => {
                let roots: Vec<Aabb> = trees.iter().map(|t| t.1).collect();
                join(&build(&roots, 1), &trees, &self.groups)?
            }
        };
        let total = trees.iter().skip(1).fold(trees[0].1, |a, t| a.union(&t.1));
        let wide = CwBvh {
            nodes,
            primitive_indices: leaves,
            total_aabb: total,
            exact_node_aabbs: None,
            uses_spatial_splits: false,
        };
        Bvh::wrap(wide, bounds)
    }
}

/// obvhs's tree over `boxes`, at most `per_leaf` of them a leaf.
fn build(boxes: &[Aabb], per_leaf: u32) -> CwBvh {
    let params = obvhs::BvhBuildParams {
        max_prims_per_leaf: per_leaf,
        ..obvhs::BvhBuildParams::medium_build()
    };
    obvhs::cwbvh::builder::build_cwbvh(boxes, build_params(params), &mut Default::default())
}

/// One node list: the top-level tree `top` (over the groups' roots, one a leaf), each
/// group's root in place of the leaf that held it, then every group's nodes, their child
/// and primitive indices moved to where they now stand.
fn join(
    top: &CwBvh,
    trees: &[(Cow<[CwBvhNode]>, Aabb)],
    groups: &[Group],
) -> Result<Vec<CwBvhNode>, String> {
    let top_size = top.nodes.len() + trees.len();
    let total = top_size + trees.iter().map(|t| t.0.len()).sum::<usize>();
    let mut out = Vec::with_capacity(total);
    out.resize(top_size, CwBvhNode::default());
    let mut at = Vec::new();
    let mut first_leaf = 0u32;
    for ((nodes, _), g) in trees.iter().zip(groups) {
        let base = out.len() as u32;
        at.push(shifted(nodes[0], base, first_leaf));
        out.extend(nodes.iter().map(|&n| shifted(n, base, first_leaf)));
        first_leaf += g.leaves.len() as u32;
    }
    let mut next = 1;
    place(top, 0, 0, &mut out, &mut next, &at)?;
    if next != top_size {
        return Err(format!(
            "the top-level tree placed {next} nodes of {top_size}"
        ));
    }
    Ok(out)
}

/// Node `n` with its child nodes `base` and its primitives `first_leaf` further on.
fn shifted(mut n: CwBvhNode, base: u32, first_leaf: u32) -> CwBvhNode {
    n.child_base_idx += base;
    n.primitive_base_idx += first_leaf;
    n
}

/// Writes top-level node `t` at `o`, its children at the next free places from `next`:
/// each internal child placed in turn, each leaf replaced by its group's root (`roots`).
fn place(
    top: &CwBvh,
    t: usize,
    o: usize,
    out: &mut [CwBvhNode],
    next: &mut usize,
    roots: &[CwBvhNode],
) -> Result<(), String> {
    let n = top.nodes[t];
    let mut m = n;
    (m.imask, m.primitive_base_idx, m.child_base_idx) = (0, 0, *next as u32);
    let first = *next;
    *next += (0..8).filter(|&c| !n.is_child_empty(c)).count();
    let mut rank = 0;
    for c in 0..8 {
        if n.is_child_empty(c) {
            continue;
        }
        // Every child is now a node: the slot's bit in imask, and the meta obvhs gives an
        // internal child (its slot plus 24, high bits 001).
        m.imask |= 1 << c;
        m.child_meta[c] = 0b0010_0000 | (24 + c as u8);
        let here = first + rank;
        rank += 1;
        if n.is_leaf(c) {
            let (p, count) = n.child_primitives(c);
            if count != 1 {
                return Err(format!("a top-level leaf holds {count} trees"));
            }
            out[here] = roots[top.primitive_indices[p as usize] as usize];
        } else {
            place(top, n.child_node_index(c) as usize, here, out, next, roots)?;
        }
    }
    out[o] = m;
    Ok(())
}
