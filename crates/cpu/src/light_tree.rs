//! Light-tree sampling (`LightSamplerKind::Tree`), for `presample_lights`' per-block
//! tiles. Twin of `shaders/shared/light_tree.wgsl`; the tree is `restir_scene::light_tree`.

use glam::Vec3;
use restir_frame::rng::rng_u32;
use restir_frame::*;

/// Node n's weight near point p (see the shader): power over the squared distance to
/// its centre, or with `near` false its power; within [1e-35, 1e30] where positive.
pub fn tree_weight(n: &LightNode, p: Vec3, near: bool) -> f32 {
    if !(n.power > 0.0) {
        return 0.0;
    }
    let mut w = n.power;
    if near {
        let (lo, hi) = (Vec3::from(n.lo), Vec3::from(n.hi));
        let c = 0.5 * (lo + hi) - p;
        let e = hi - lo;
        w = n.power / c.dot(c).max((0.25 * e.dot(e)).max(1e-12));
    }
    w.clamp(1e-35, 1e30)
}

/// 2^24 times the probability of taking the first child (see the shader).
pub fn tree_threshold(wa: f32, wb: f32) -> u32 {
    if !(wa > 0.0) && !(wb > 0.0) {
        return 8_388_608;
    }
    if !(wb > 0.0) {
        return 16_777_216;
    }
    if !(wa > 0.0) {
        return 0;
    }
    ((wa / (wa + wb) * 16_777_216.0) as u32).clamp(1, 16_777_215)
}

/// The threshold of inner node n's step near p.
fn step(tree: &[LightNode], n: &LightNode, p: Vec3, near: bool) -> u32 {
    let c = n.child as usize;
    tree_threshold(
        tree_weight(&tree[c], p, near),
        tree_weight(&tree[c + 1], p, near),
    )
}

/// A light drawn down `tree` near p with the draws of `key`, and its pmf.
pub fn sample_tree(tree: &[LightNode], p: Vec3, near: bool, key: u32) -> (u32, f32) {
    let (mut at, mut pmf, mut level) = (0usize, 1.0f32, 0u32);
    loop {
        let n = &tree[at];
        if n.child & LIGHT_TREE_LEAF != 0 {
            return (n.child & !LIGHT_TREE_LEAF, pmf);
        }
        let t = step(tree, n, p, near);
        if rng_u32(key, level) >> 8 < t {
            at = n.child as usize;
            pmf *= t as f32 * (1.0 / 16_777_216.0);
        } else {
            at = n.child as usize + 1;
            pmf *= (16_777_216 - t) as f32 * (1.0 / 16_777_216.0);
        }
        level += 1;
    }
}

/// Every light's probability near p (the product of the steps to its leaf, in f64): what
/// `sample_tree` draws each with; the tests compare the two.
pub fn tree_pmfs(tree: &[LightNode], p: Vec3, near: bool, lights: usize) -> Vec<f64> {
    let mut out = vec![0.0; lights];
    let mut todo = vec![(0usize, 1.0f64)];
    while let Some((at, q)) = todo.pop() {
        let n = &tree[at];
        if n.child & LIGHT_TREE_LEAF != 0 {
            out[(n.child & !LIGHT_TREE_LEAF) as usize] = q;
            continue;
        }
        let t = step(tree, n, p, near) as f64 / 16_777_216.0;
        todo.push((n.child as usize, q * t));
        todo.push((n.child as usize + 1, q * (1.0 - t)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(file: &str) -> restir_scene::Scene {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        restir_scene::load_scene(&root.join(file)).unwrap()
    }

    /// Points spread over (and a little past) the scene's box.
    fn points(s: &restir_scene::Scene, n: u32) -> Vec<Vec3> {
        let (lo, hi) = (Vec3::from(s.bvh.bounds.0), Vec3::from(s.bvh.bounds.1));
        (0..n)
            .map(|i| {
                let f = |k| (rng_u32(i, k) >> 8) as f32 / 16_777_216.0 * 1.2 - 0.1;
                lo + (hi - lo) * Vec3::new(f(0), f(1), f(2))
            })
            .collect()
    }

    /// The pmfs at any point sum to 1 and leave no light with power out (what keeps RIS
    /// over the tiles unbiased), on 4,096 emissive triangles and on 4,096 point lights.
    #[test]
    fn tree_pmfs_sum_to_one_and_leave_no_light_out() {
        for file in ["many_emitters.toml", "many_lights.toml"] {
            let s = scene(file);
            let power = restir_scene::emitters::light_power(&s.lights, &s.emitter_textures);
            for (i, p) in points(&s, 40).into_iter().enumerate() {
                let near = i % 8 != 0;
                let pmf = tree_pmfs(&s.light_tree, p, near, s.lights.len());
                let sum: f64 = pmf.iter().sum();
                assert!((sum - 1.0).abs() < 1e-9, "{file} at {p}: pmfs sum to {sum}");
                let left_out = (0..pmf.len()).filter(|&l| power[l] > 0.0 && !(pmf[l] > 0.0));
                assert_eq!(left_out.count(), 0, "{file} at {p}: a light is never drawn");
            }
        }
    }

    /// `sample_tree` draws each light as often as its pmf says (chi-square over 200,000
    /// draws at three points of the Cornell box and the seed scene) and returns that pmf.
    #[test]
    fn sample_tree_draws_each_light_with_its_pmf() {
        for file in [
            "cornell_box.toml",
            "seed_checker.toml",
            "many_emitters.toml",
        ] {
            let s = scene(file);
            for p in points(&s, 3) {
                let pmf = tree_pmfs(&s.light_tree, p, true, s.lights.len());
                let n = 200_000u32;
                let mut counts = vec![0u32; s.lights.len()];
                for k in 0..n {
                    let (l, q) = sample_tree(&s.light_tree, p, true, rng_u32(k, 99));
                    counts[l as usize] += 1;
                    let exact = pmf[l as usize];
                    assert!(
                        ((q as f64 - exact) / exact).abs() < 1e-5,
                        "{file}: pmf {q} for {exact}"
                    );
                }
                // Lights expected at least 5 times enter the statistic, the rest pooled.
                let (mut chi2, mut dof, mut rest) = (0.0, 0usize, (0.0, 0.0));
                for (c, q) in counts.iter().zip(&pmf) {
                    let e = q * n as f64;
                    if e >= 5.0 {
                        chi2 += (*c as f64 - e).powi(2) / e;
                        dof += 1;
                    } else {
                        rest = (rest.0 + *c as f64, rest.1 + e);
                    }
                }
                if rest.1 > 0.0 {
                    chi2 += (rest.0 - rest.1).powi(2) / rest.1.max(1.0);
                    dof += 1;
                }
                // The 99.99% point of chi-square with dof - 1 degrees of freedom, roughly.
                let k = (dof.max(2) - 1) as f64;
                let limit = k + 3.72 * (2.0 * k).sqrt() + 10.0;
                assert!(
                    chi2 < limit,
                    "{file} at {p}: chi2 {chi2:.1} over {dof} bins (limit {limit:.1})"
                );
            }
        }
    }

    /// A draw by power alone (the distances ignored) is caught by the same statistic: the
    /// test above can fail.
    #[test]
    fn a_draw_by_power_alone_is_caught() {
        let s = scene("seed_checker.toml");
        let p = points(&s, 1)[0];
        let pmf = tree_pmfs(&s.light_tree, p, true, s.lights.len());
        let uniform = tree_pmfs(&s.light_tree, p, false, s.lights.len());
        let differ = pmf
            .iter()
            .zip(&uniform)
            .any(|(a, b)| (a / b - 1.0).abs() > 0.2);
        assert!(
            differ,
            "the point's weights are its lights' powers: the check is void"
        );
        let n = 200_000u32;
        let mut counts = vec![0u32; s.lights.len()];
        for k in 0..n {
            counts[sample_tree(&s.light_tree, p, false, rng_u32(k, 99)).0 as usize] += 1;
        }
        let chi2: f64 = counts
            .iter()
            .zip(&pmf)
            .map(|(c, q)| (*c as f64 - q * n as f64).powi(2) / (q * n as f64))
            .sum();
        assert!(chi2 > 1000.0, "chi2 {chi2}: a wrong draw went unseen");
    }
}
