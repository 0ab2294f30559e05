// Light-tree sampling (LIGHT_SAMPLER_TREE; Conty Estevez and Kulla 2018 without the
// orientation cones), for `presample_lights`' per-block tiles: from the root, each step
// takes one of a node's two children in proportion to `tree_weight` at the block's
// surface point, down to a leaf, its light; the pmf is the product of the steps'
// probabilities, each exactly t / 2^24 for the step's integer threshold t. Twin:
// crates/cpu/src/light_tree.rs; the tree: restir_scene::light_tree.

struct LightPick {
    light: u32,
    pmf: f32,
}

// Node n's weight near point p: its power over the squared distance from p to its centre
// (at least its half-diagonal's square, and 1e-12); without a point (`near` false), its
// power. Held within [1e-35, 1e30] where the power is positive, so that no node of a
// light that gives any light is ever left out and two weights add finitely.
fn tree_weight(n: LightNode, p: vec3<f32>, near: bool) -> f32 {
    if !(n.power > 0.0) {
        return 0.0;
    }
    var w = n.power;
    if near {
        let c = 0.5 * (n.lo + n.hi) - p;
        let e = n.hi - n.lo;
        w = n.power / max(dot(c, c), max(0.25 * dot(e, e), 1e-12));
    }
    return clamp(w, 1e-35, 1e30);
}

// 2^24 times the probability of taking the first child: in [1, 2^24 - 1] where both
// weights are positive, 0 or 2^24 where one is 0, one half where both are.
fn tree_threshold(wa: f32, wb: f32) -> u32 {
    if !(wa > 0.0) && !(wb > 0.0) {
        return 8388608u;
    }
    if !(wb > 0.0) {
        return 16777216u;
    }
    if !(wa > 0.0) {
        return 0u;
    }
    return clamp(u32(wa / (wa + wb) * 16777216.0), 1u, 16777215u);
}

// A light drawn down the tree near p with the draws of `key` (one a level).
fn sample_tree(p: vec3<f32>, near: bool, key: u32) -> LightPick {
    var at = 0u;
    var pmf = 1.0;
    var level = 0u;
    loop {
        let n = light_tree_at(at);
        if (n.child & LIGHT_TREE_LEAF) != 0u {
            return LightPick(n.child & ~LIGHT_TREE_LEAF, pmf);
        }
        let t = tree_threshold(tree_weight(light_tree_at(n.child), p, near),
                               tree_weight(light_tree_at(n.child + 1u), p, near));
        if (rng_u32(key, level) >> 8u) < t {
            at = n.child;
            pmf *= f32(t) * (1.0 / 16777216.0);
        } else {
            at = n.child + 1u;
            pmf *= f32(16777216u - t) * (1.0 / 16777216.0);
        }
        level += 1u;
    }
    return LightPick(NO_LIGHT, 0.0);
}
