//! The light tree of `LightSamplerKind::Tree` (Conty Estevez and Kulla 2018, "Importance
//! Sampling of Many Lights with Adaptive Tree Splitting", without the orientation cones):
//! a binary tree over the scene's lights, each node the box of its lights' points and
//! their total power. RIS walks it down from the root per candidate, choosing a child by
//! its power over the squared distance to it (`restir_cpu::light_tree::sample_tree`,
//! twin of `shaders/shared/light_tree.wgsl`); the pmf is the product of the choices made.

use restir_frame::{Light, LightNode, LIGHT_TREE_LEAF};

/// The tree over `lights`, root first: 2 n - 1 nodes for n lights (none for none).
/// Each inner node splits its lights at the median of their centres along the widest
/// axis of the centres' box: deterministic, and balanced (depth ceil(log2 n)); the root
/// of a scene with directional lights and others splits them apart first.
pub fn build(lights: &[Light], textured: &[restir_frame::EmitterTexture]) -> Vec<LightNode> {
    if lights.is_empty() {
        return Vec::new();
    }
    assert!(
        lights.len() < LIGHT_TREE_LEAF as usize,
        "too many lights for the tree"
    );
    // Every light's box, centre and power once: `Scene::at` rebuilds the tree each frame
    // of an animation.
    let power = crate::emitters::light_power(lights, textured);
    let boxes: Vec<_> = lights.iter().map(light_box).collect();
    let centres: Vec<[f32; 3]> = boxes
        .iter()
        .map(|(a, b)| [0, 1, 2].map(|k| 0.5 * (a[k] + b[k])))
        .collect();
    let directional: Vec<bool> = lights.iter().map(|l| l.area < 0.0).collect();
    let parts = Parts {
        power: &power,
        boxes: &boxes,
        centres: &centres,
        directional: &directional,
    };
    let mut order: Vec<u32> = (0..lights.len() as u32).collect();
    let mut nodes = vec![LightNode::default(); 2 * lights.len() - 1];
    let mut next = 1;
    fill(&parts, &mut order, 0, &mut nodes, &mut next);
    nodes
}

/// Each light's power, box and centre.
struct Parts<'a> {
    power: &'a [f64],
    boxes: &'a [([f32; 3], [f32; 3])],
    centres: &'a [[f32; 3]],
    directional: &'a [bool],
}

/// A light's points' box. A directional light's is a cube at the scene's centre whose
/// diagonal is the scene's radius R (`restir_scene::directional`): `tree_weight` takes its
/// power E R^2 / 4 over a quarter of that diagonal's square, E itself, within the cube,
/// and at least E / 4 within the scene: comparable to a point light's I / d^2.
fn light_box(l: &Light) -> ([f32; 3], [f32; 3]) {
    if l.area < 0.0 {
        let half = (-l.area as f64 / std::f64::consts::PI).sqrt() / (2.0 * 3f64.sqrt());
        let c = l.edge1.map(|x| x as f64);
        return (c.map(|x| (x - half) as f32), c.map(|x| (x + half) as f32));
    }
    let p = l.position;
    let mut b = (p, p);
    if l.area > 0.0 {
        for e in [l.edge1, l.edge2] {
            for k in 0..3 {
                b.0[k] = b.0[k].min(p[k] + e[k]);
                b.1[k] = b.1[k].max(p[k] + e[k]);
            }
        }
    }
    b
}

/// The box of `order`'s boxes (`of`: each light's), or of their centres.
fn union(order: &[u32], of: impl Fn(u32) -> ([f32; 3], [f32; 3])) -> ([f32; 3], [f32; 3]) {
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for &l in order {
        let (a, b) = of(l);
        for k in 0..3 {
            (lo[k], hi[k]) = (lo[k].min(a[k]), hi[k].max(b[k]));
        }
    }
    (lo, hi)
}

/// Node `at` over the lights `order`; its children go to `next` and `next + 1`. Returns
/// the node's power.
fn fill(p: &Parts, order: &mut [u32], at: usize, nodes: &mut [LightNode], next: &mut usize) -> f64 {
    let (lo, hi) = union(order, |l| p.boxes[l as usize]);
    if let [l] = order {
        let power = p.power[*l as usize];
        nodes[at] = LightNode {
            lo,
            hi,
            power: power as f32,
            child: LIGHT_TREE_LEAF | *l,
        };
        return power;
    }
    // Directional lights apart from the others, in the first child: their boxes are the
    // scene's, which would swallow the point lights' and triangles'.
    let far = order.iter().filter(|&&l| p.directional[l as usize]).count();
    let mid = match far > 0 && far < order.len() {
        true => {
            order.sort_by_key(|&l| !p.directional[l as usize]);
            far
        }
        false => {
            median_order(p, order);
            order.len() / 2
        }
    };
    let child = *next;
    *next += 2;
    let (left, right) = order.split_at_mut(mid);
    let power = fill(p, left, child, nodes, next) + fill(p, right, child + 1, nodes, next);
    nodes[at] = LightNode {
        lo,
        hi,
        power: power as f32,
        child: child as u32,
    };
    power
}

/// Sorts `order` along the widest axis of its lights' centres' box.
fn median_order(p: &Parts, order: &mut [u32]) {
    let (clo, chi) = union(order, |l| (p.centres[l as usize], p.centres[l as usize]));
    let axis = (0..3)
        .max_by(|&a, &b| (chi[a] - clo[a]).total_cmp(&(chi[b] - clo[b])))
        .expect("three axes");
    // Ties broken by index: the same tree on every machine.
    let key = |l: &u32| p.centres[*l as usize][axis];
    order.sort_unstable_by(|a, b| key(a).total_cmp(&key(b)).then(a.cmp(b)));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every light is in one leaf; each node's box holds its children's and its power is
    /// theirs; the depth is the balanced one.
    #[test]
    fn the_tree_holds_every_light_once_in_boxes_that_nest() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        for file in [
            "many_emitters.toml",
            "cornell_box.toml",
            "seed_checker.toml",
        ] {
            let s = crate::load_scene(&root.join(file)).unwrap();
            let t = build(&s.lights, &s.emitter_textures);
            assert_eq!(t.len(), 2 * s.lights.len() - 1, "{file}");
            let mut seen = vec![0; s.lights.len()];
            let mut todo = vec![(0usize, 0u32)];
            let mut deepest = 0;
            while let Some((at, depth)) = todo.pop() {
                let n = &t[at];
                deepest = deepest.max(depth);
                if n.child & LIGHT_TREE_LEAF != 0 {
                    seen[(n.child & !LIGHT_TREE_LEAF) as usize] += 1;
                    continue;
                }
                let (a, b) = (&t[n.child as usize], &t[n.child as usize + 1]);
                for k in 0..3 {
                    assert!(n.lo[k] <= a.lo[k].min(b.lo[k]) && n.hi[k] >= a.hi[k].max(b.hi[k]));
                }
                let sum = a.power + b.power;
                assert!(
                    (n.power - sum).abs() <= 1e-5 * sum,
                    "{file}: power {} of {sum}",
                    n.power
                );
                todo.extend([
                    (n.child as usize, depth + 1),
                    (n.child as usize + 1, depth + 1),
                ]);
            }
            assert!(
                seen.iter().all(|&c| c == 1),
                "{file}: a light is not in one leaf"
            );
            let balanced = (s.lights.len() as f64).log2().ceil() as u32;
            assert_eq!(deepest, balanced, "{file}");
        }
    }
}
