//! Moving objects' BVHs (`restir_scene::bvh::two_level`): the objects' trees built once,
//! refitted and joined under a top-level tree each frame, find in every frame what a tree
//! built afresh from that frame's primitives finds: the same closest hit for each camera
//! ray and the same answer for each shadow ray from it to each light. On
//! scenes/moving_objects.toml (spheres, a panel and a tetrahedron among still ones) and
//! scenes/many_objects_moving.toml (100 moving bunnies), whose files are the generator's.

mod common;
use common::*;
use glam::Vec3;
use restir_frame::Settings;
use restir_scene::bvh::Bvh;
use restir_scene::Scene;

/// Compares frame `f` of `scene` with the same frame through a tree built afresh; returns
/// how many pixels hit the same primitive, counting in `ties` those that hit another at
/// the same point.
fn same_hits_as_a_fresh_tree(scene: &Scene, f: u32, (w, h): (u32, u32), ties: &mut u32) -> u32 {
    let joined = scene.at(f).into_owned();
    let g = &scene.animation.as_ref().unwrap().geometry[f as usize];
    let mut fresh = joined.clone();
    (fresh.bvh, fresh.primitives) = Bvh::build(g.primitives.clone()).unwrap();
    fresh.prev_tree = None;
    // The fresh tree's leaf k is the joined tree's leaf order[k]: its lists follow.
    let order = &fresh.bvh.wide.as_ref().unwrap().primitive_indices;
    fn reorder<T: Copy>(order: &[u32], list: &[T]) -> Vec<T> {
        order
            .iter()
            .filter_map(|&i| list.get(i as usize))
            .copied()
            .collect()
    }
    fresh.prim_objects = reorder(order, &g.objects);
    fresh.prim_uvs = reorder(order, &g.uvs);
    fresh.prim_normals = reorder(order, &g.normals);
    fresh.prim_colors = reorder(order, &g.colors);
    let u = joined.frame_uniforms(&Settings::default(), w, h, f);
    let mut hits = 0;
    for y in 0..h {
        for x in 0..w {
            let a = restir_cpu::gbuffer_pixel(&joined, &u, x, y);
            let mut b = restir_cpu::gbuffer_pixel(&fresh, &u, x, y);
            // Leaf order differs between the trees: compare the primitive itself. Where two
            // primitives meet the ray at the same point (an edge they share), which one
            // is hit depends on the order the tree gives them: a tie, the same position.
            if a.hit != 0 && b.hit != 0 {
                let (pa, pb) = (
                    joined.primitives[a.hit as usize - 1],
                    fresh.primitives[b.hit as usize - 1],
                );
                if bytemuck::bytes_of(&pa) != bytemuck::bytes_of(&pb) {
                    assert_eq!(a.position, b.position, "frame {f} pixel {x},{y}");
                    *ties += 1;
                    continue;
                }
                b.hit = a.hit;
            }
            hits += (a.hit != 0) as u32;
            assert_eq!(
                bytemuck::bytes_of(&a),
                bytemuck::bytes_of(&b),
                "frame {f} pixel {x},{y}"
            );
            if a.hit == 0 {
                continue;
            }
            let o = Vec3::from(a.position) + Vec3::from(a.normal) * 1e-3;
            for l in &joined.lights {
                let to = Vec3::from(l.position) - o;
                let (d, t) = (to.normalize(), to.length());
                assert_eq!(
                    restir_cpu::traversal::any_hit(&joined, o, d, t),
                    restir_cpu::traversal::any_hit(&fresh, o, d, t),
                    "frame {f} pixel {x},{y}: a shadow ray"
                );
            }
        }
    }
    hits
}

#[test]
fn joined_trees_hit_what_fresh_trees_hit() {
    let mut ties = 0;
    let seed = scene("scenes/moving_objects.toml");
    for f in 0..seed.frames().unwrap() {
        let hits = same_hits_as_a_fresh_tree(&seed, f, (100, 75), &mut ties);
        assert!(hits > 7000, "frame {f}: {hits} hits");
    }
    let many = scene("scenes/many_objects_moving.toml");
    for f in [0, 3, 7] {
        let hits = same_hits_as_a_fresh_tree(&many, f, (80, 60), &mut ties);
        assert!(hits > 1200, "frame {f}: {hits} hits");
    }
    eprintln!("{ties} ties between primitives that meet the ray at the same point");
    assert!(ties < 20, "{ties} ties");
}

#[test]
fn the_hundred_object_scenes_are_the_generators() {
    for (file, moving) in [
        ("scenes/many_objects_moving.toml", true),
        ("scenes/many_objects_still.toml", false),
    ] {
        let text = std::fs::read_to_string(repo().join(file)).unwrap();
        assert!(
            text == restir_scene::generate::many_objects(moving),
            "{file}: regenerate it with `restir gen-many-objects{} --out {file}`",
            if moving { "" } else { " --still" }
        );
    }
}
