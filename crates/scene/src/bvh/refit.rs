//! Refitting a CWBVH whose primitives moved: the same tree, each node's boxes recomputed
//! from its primitives' new boxes and quantised as obvhs quantises them
//! (`obvhs::cwbvh::bvh2_to_cwbvh`), so that a tree refitted to the boxes it was built from
//! is its own bytes again (a test checks it). A rigid motion keeps an object's tree a good
//! one; only its boxes change.

use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::cwbvh::node::CwBvhNode;

/// obvhs's quantisation: a node's child planes are 8-bit steps of its box.
const DENOM: f32 = 1.0 / 255.0;

/// Refits `nodes` (a tree from obvhs, root at 0) to `leaf_boxes`, the primitives' boxes in
/// its `primitive_indices` order; returns the root's box.
pub fn refit(nodes: &mut [CwBvhNode], leaf_boxes: &[Aabb]) -> Aabb {
    refit_node(nodes, leaf_boxes, 0)
}

fn refit_node(nodes: &mut [CwBvhNode], leaf_boxes: &[Aabb], i: usize) -> Aabb {
    let node = nodes[i];
    let mut children = [None; 8];
    for (c, slot) in children.iter_mut().enumerate() {
        if node.is_child_empty(c) {
            continue;
        }
        *slot = Some(if node.is_leaf(c) {
            let (first, count) = node.child_primitives(c);
            let boxes = &leaf_boxes[first as usize..(first + count) as usize];
            boxes.iter().skip(1).fold(boxes[0], |a, b| a.union(b))
        } else {
            refit_node(nodes, leaf_boxes, node.child_node_index(c) as usize)
        });
    }
    let whole = children
        .iter()
        .flatten()
        .fold(Aabb::empty(), |a, b| a.union(b));
    quantise(&mut nodes[i], &whole, &children);
    whole
}

/// Sets node's origin, exponents and child planes for its box `whole` and children's
/// boxes, in obvhs's arithmetic (`Bvh2Converter::convert_to_cwbvh_impl`).
fn quantise(node: &mut CwBvhNode, whole: &Aabb, children: &[Option<Aabb>; 8]) {
    let p = whole.min;
    node.p = p.into();
    let e = ((whole.max - whole.min).max(Vec3A::splat(1e-20)) * DENOM)
        .log2()
        .ceil()
        .exp2();
    let rcp_e = 1.0 / e;
    node.e = [e.x, e.y, e.z].map(|c| (c.to_bits() >> 23) as u8);
    for (c, b) in children.iter().enumerate() {
        let Some(b) = b else { continue };
        let lo = ((b.min - p) * rcp_e)
            .floor()
            .clamp(Vec3A::ZERO, Vec3A::splat(255.0));
        let hi = ((b.max - p) * rcp_e)
            .ceil()
            .clamp(Vec3A::ZERO, Vec3A::splat(255.0));
        node.child_min_x[c] = lo.x as u8;
        node.child_min_y[c] = lo.y as u8;
        node.child_min_z[c] = lo.z as u8;
        node.child_max_x[c] = hi.x as u8;
        node.child_max_y[c] = hi.y as u8;
        node.child_max_z[c] = hi.z as u8;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use obvhs::cwbvh::CwBvh;

    /// Boxes of `n` small cubes scattered over a 100-unit cube.
    fn boxes(n: u32, seed: u32) -> Vec<Aabb> {
        (0..n)
            .map(|i| {
                let key = restir_frame::rng::rng_key(i, seed, 0, 0, 16);
                let f = |k| restir_frame::rng::rng_f32(key, k);
                let c = Vec3A::new(f(0), f(1), f(2)) * 100.0;
                let r = Vec3A::splat(0.05 + f(3));
                Aabb {
                    min: c - r,
                    max: c + r,
                }
            })
            .collect()
    }

    fn tree(b: &[Aabb]) -> CwBvh {
        let params = crate::bvh::build_params(obvhs::BvhBuildParams::medium_build());
        obvhs::cwbvh::builder::build_cwbvh(b, params, &mut Default::default())
    }

    fn in_leaf_order(t: &CwBvh, b: &[Aabb]) -> Vec<Aabb> {
        t.primitive_indices.iter().map(|&i| b[i as usize]).collect()
    }

    #[test]
    fn a_tree_refitted_to_its_own_boxes_is_its_own_bytes() {
        for n in [1, 2, 9, 1000] {
            let b = boxes(n, 0);
            let t = tree(&b);
            let mut nodes = t.nodes.clone();
            let root = refit(&mut nodes, &in_leaf_order(&t, &b));
            let (got, want): (&[u8], &[u8]) =
                (bytemuck::cast_slice(&nodes), bytemuck::cast_slice(&t.nodes));
            assert!(got == want, "{n} boxes: the refit changed the tree");
            assert_eq!((root.min, root.max), (t.total_aabb.min, t.total_aabb.max));
        }
    }

    /// After the boxes move, every box lies within its leaf's planes (the node test's
    /// conservativeness rests on it), and the planes changed.
    #[test]
    fn a_refitted_tree_holds_the_moved_boxes() {
        let (b, moved) = (boxes(1000, 0), boxes(1000, 1));
        let t = tree(&b);
        let mut nodes = t.nodes.clone();
        refit(&mut nodes, &in_leaf_order(&t, &moved));
        assert!(nodes != t.nodes);
        let leaves = in_leaf_order(&t, &moved);
        let mut seen = 0;
        let mut todo = vec![0usize];
        while let Some(i) = todo.pop() {
            let n = &nodes[i];
            for c in 0..8 {
                if n.is_child_empty(c) {
                    continue;
                }
                // Within rounding: the planes are rebuilt in floats here (the scene's
                // trees pad every box by 1e-6 of the scene's size for it).
                let planes = n.child_aabb(c);
                let slack = Vec3A::splat(1e-4);
                let inside = |b: &Aabb| {
                    (planes.min - slack).cmple(b.min).all() && b.max.cmple(planes.max + slack).all()
                };
                if n.is_leaf(c) {
                    let (first, count) = n.child_primitives(c);
                    for b in &leaves[first as usize..(first + count) as usize] {
                        assert!(inside(b), "node {i} child {c}: {b:?} outside {planes:?}");
                        seen += 1;
                    }
                } else {
                    todo.push(n.child_node_index(c) as usize);
                }
            }
        }
        assert_eq!(seen, 1000);
    }
}
