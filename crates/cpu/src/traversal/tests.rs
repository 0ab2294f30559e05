//! Unit tests of `traversal`: the AVX2 build against the baseline one.

use super::*;

/// The AVX2 build of the traversal finds the same primitive at the same t, to the bit,
/// as the baseline one, for closest and any hits, on triangles (the bunny), spheres and
/// parallelograms (the seed scene); and its eight-wide node test the same children.
#[test]
#[cfg(target_arch = "x86_64")]
fn avx2_traversal_is_the_baseline_one() {
    assert!(
        crate::fast::has_avx2(),
        "this CPU has no AVX2: there is only the baseline traversal to test"
    );
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let (mut traced, mut hits, mut children) = (0, 0, 0);
    for file in ["bunny.toml", "seed_checker.toml"] {
        let scene = restir_scene::load_scene(&root.join(file)).unwrap();
        let bvh = scene.bvh.wide.as_ref().unwrap();
        let (lo, hi) = scene.bvh.bounds;
        let f = |k: u32| restir_frame::rng::rng_f32(0x5eed, k);
        for i in 0..20_000u32 {
            let at = |k| Vec3::from(lo.lerp(hi, f(8 * i + k).into()));
            let o = Vec3::new(at(0).x, at(1).y, at(2).z) * 1.2;
            let d =
                (Vec3::new(f(8 * i + 3), f(8 * i + 4), f(8 * i + 5)) - 0.5).normalize_or(Vec3::Z);
            let tmax = if i % 2 == 0 {
                f32::INFINITY
            } else {
                10.0 * f(8 * i + 6)
            };
            let any = i % 3 == 0;
            let base = trace_in::<false>(bvh, &scene.primitives, Masks(None), o, d, (tmax, any));
            // SAFETY: asserted above.
            let avx2 =
                unsafe { trace_avx2(bvh, &scene.primitives, Masks(None), o, d, (tmax, any)) };
            let bits = |h: Option<(u32, f32)>| h.map(|(p, t)| (p, t.to_bits()));
            assert_eq!(bits(base), bits(avx2), "{file} ray {i}: {o} {d} {tmax}");
            traced += 1;
            hits += base.is_some() as u32;
            // And node by node, from a point inside a node's box (where children are met).
            let n = &bvh.nodes[i as usize % bvh.nodes.len()];
            let o = Vec3A::from(n.p) + n.compute_extent() * 255.0 * Vec3A::new(f(i), 0.5, 0.3);
            let (inv, oct) = (ray_inverse(d.into()), bvh.new_traversal(d.into()).oct_inv4);
            // SAFETY: asserted above.
            let wide = unsafe { node_hits8(n, o, inv, &Planes::new(inv), tmax, oct) };
            assert_eq!(node_hits(n, o, inv, tmax, oct), wide, "{file} node {i}");
            children += wide.count_ones();
        }
    }
    assert!(
        hits > traced / 10 && hits < traced,
        "{hits} hits of {traced}"
    );
    assert!(
        children > traced,
        "{children} children hit in {traced} nodes"
    );
}

/// obvhs's own `traverse!` loop around the same node and primitive tests: what `trace_in`
/// ports step for step.
fn obvhs_loop(bvh: &CwBvh, prims: &[Primitive], o: Vec3, d: Vec3, any: bool) -> Option<(u32, f32)> {
    let (oa, inv) = (Vec3A::from(o), ray_inverse(Vec3A::from(d)));
    let (mut tmax, mut best) = (f32::INFINITY, None);
    let mut state = bvh.new_traversal(Vec3A::from(d));
    let mut node: &CwBvhNode;
    'found: {
        obvhs::traverse!(
            bvh,
            node,
            state,
            node_hits(node, oa, inv, tmax, state.oct_inv4),
            {
                let t = hit_primitive(&prims[state.primitive_id as usize], o, d, 0.0);
                if t < tmax {
                    tmax = t;
                    best = Some((state.primitive_id, t));
                    if any {
                        break 'found;
                    }
                }
            }
        );
    }
    best
}

/// The traversal meets primitives in obvhs's order: each ray's first hit (`any`, which
/// depends on the order; it differs with the primitives of a group taken lowest first)
/// and closest hit are obvhs's loop's, on the bunny, the seed scene and a mesh large
/// enough to be prefetched (the only one of the three).
#[test]
fn traversal_takes_obvhs_steps() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mesh = restir_scene::generate::mesh_scene(20_000);
    let scenes = [
        restir_scene::load_scene(&root.join("bunny.toml")).unwrap(),
        restir_scene::load_scene(&root.join("seed_checker.toml")).unwrap(),
        restir_scene::parse_scene(std::path::Path::new("mesh.toml"), &mesh).unwrap(),
    ];
    let mut firsts = 0;
    for (k, scene) in scenes.iter().enumerate() {
        let bvh = scene.bvh.wide.as_ref().unwrap();
        let bytes =
            std::mem::size_of_val(&bvh.nodes[..]) + std::mem::size_of_val(&scene.primitives[..]);
        assert_eq!(
            bytes > NEAR_BYTES,
            k == 2,
            "scene {k}: {bytes} bytes of tree"
        );
        let (lo, hi) = scene.bvh.bounds;
        let f = |i: u32| restir_frame::rng::rng_f32(0xfee7, i);
        for i in 0..20_000u32 {
            let o = Vec3::from(lo + (hi - lo) * Vec3A::new(f(6 * i), f(6 * i + 1), f(6 * i + 2)));
            let d =
                (Vec3::new(f(6 * i + 3), f(6 * i + 4), f(6 * i + 5)) - 0.5).normalize_or(Vec3::Z);
            let closest = obvhs_loop(bvh, &scene.primitives, o, d, false);
            for any in [true, false] {
                let ours = trace(
                    bvh,
                    &scene.primitives,
                    Masks(None),
                    o,
                    d,
                    (f32::INFINITY, any),
                );
                let bits = |h: Option<(u32, f32)>| h.map(|(p, t)| (p, t.to_bits()));
                let theirs = obvhs_loop(bvh, &scene.primitives, o, d, any);
                assert_eq!(bits(ours), bits(theirs), "scene {k} ray {i} any {any}");
                firsts += (any && ours.is_some() && ours != closest) as u32;
            }
        }
    }
    // Rays whose first hit is not their closest: the check of order has cases to check.
    assert!(firsts > 1000, "{firsts} rays met another primitive first");
}
