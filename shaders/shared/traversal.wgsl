// BVH traversal and shadow rays. Twin: crates/cpu/src/traversal.rs, which calls obvhs's
// own traversal: the WGSL below is a port of it.

const FLT_EPSILON: f32 = 1.1920929e-7;
const NO_PRIM: u32 = 0xffffffffu;

// obvhs's safe_inverse (its signum looks at the sign bit, so -0 gives -1).
fn safe_inverse(x: f32) -> f32 {
    let tiny = select(1.0, -1.0, (bitcast<u32>(x) & 0x80000000u) != 0u) / FLT_EPSILON;
    return select(1.0 / x, tiny, abs(x) <= FLT_EPSILON);
}

fn aabb_t(n: BvhNode, o: vec3<f32>, inv: vec3<f32>) -> f32 {
    let t1 = (n.min - o) * inv;
    let t2 = (n.max - o) * inv;
    let tn = min(t1, t2);
    let tf = max(t1, t2);
    let near = max(max(tn.x, tn.y), tn.z);
    let far = min(min(tf.x, tf.y), tf.z);
    if far >= near && far >= 0.0 {
        return near;
    }
    return T_INF;
}

struct Hit {
    t: f32,
    prim: u32,
}

// A BVH in `nodes` and `primitives`: this frame's at 0, the previous frame's (moving
// objects) after it; child and primitive indices are relative to `node_base`, `prim_base`.
struct Tree {
    node_base: u32,
    prim_base: u32,
    node_count: u32,
}

fn tree_of(previous: bool) -> Tree {
    if previous {
        return Tree(frame.prev_node_offset, frame.prev_prim_offset, frame.prev_node_count);
    }
    return Tree(0u, 0u, frame.node_count);
}

// Tests one leaf's primitives, shrinking `tmax`; true when an any-hit query is answered.
fn intersect_leaf(tree: Tree, first: u32, count: u32, o: vec3<f32>, d: vec3<f32>,
                  tmax: ptr<function, f32>, hit: ptr<function, Hit>, any: bool) -> bool {
    for (var id = first; id < first + count; id++) {
        let t = hit_primitive(primitives[tree.prim_base + id], o, d, 0.0);
        if t < *tmax {
            *tmax = t;
            *hit = Hit(t, id);
            if any {
                return true;
            }
        }
    }
    return false;
}

// The traversal stack. A module-scope private array is zero-initialised once per
// invocation; a function-local one would be zeroed on every ray (WGSL initialises every
// variable), which costs lavapipe about a third of a shadow ray.
var<private> stack: array<u32, BVH_STACK>;

// A port of obvhs's Bvh2::ray_traverse_dynamic in `tree`: closest hit, or with `any` the
// first hit closer than `tmax_in` (early exit).
fn trace(tree: Tree, o: vec3<f32>, d: vec3<f32>, tmax_in: f32, any: bool) -> Hit {
    var hit = Hit(T_INF, NO_PRIM);
    if tree.node_count == 0u {
        return hit;
    }
    let inv = vec3<f32>(safe_inverse(d.x), safe_inverse(d.y), safe_inverse(d.z));
    var tmax = tmax_in;
    let root = nodes[tree.node_base];
    if !(aabb_t(root, o, inv) < tmax) {
        return hit;
    }
    if root.prim_count > 0u {
        _ = intersect_leaf(tree, root.first_index, root.prim_count, o, d, &tmax, &hit, any);
        return hit;
    }
    var sp = 0u;
    var cur = root.first_index;
    loop {
        let a = nodes[tree.node_base + cur];
        let b = nodes[tree.node_base + cur + 1u];
        let ta = aabb_t(a, o, inv);
        let tb = aabb_t(b, o, inv);
        // Nearer child first, as obvhs orders them (selects, not branches, for SIMD).
        let swap = ta > tb;
        let lt = select(ta, tb, swap);
        let rt = select(tb, ta, swap);
        let left_first = select(a.first_index, b.first_index, swap);
        let left_count = select(a.prim_count, b.prim_count, swap);
        let right_first = select(b.first_index, a.first_index, swap);
        let right_count = select(b.prim_count, a.prim_count, swap);
        var go_left = lt < tmax;
        if go_left && left_count > 0u {
            if intersect_leaf(tree, left_first, left_count, o, d, &tmax, &hit, any) {
                return hit;
            }
            go_left = false;
        }
        var go_right = rt < tmax;
        if go_right && right_count > 0u {
            if intersect_leaf(tree, right_first, right_count, o, d, &tmax, &hit, any) {
                return hit;
            }
            go_right = false;
        }
        if go_left && go_right {
            cur = left_first;
            stack[sp] = right_first;
            sp += 1u;
        } else if go_left {
            cur = left_first;
        } else if go_right {
            cur = right_first;
        } else {
            if sp == 0u {
                break;
            }
            sp -= 1u;
            cur = stack[sp];
        }
    }
    return hit;
}

fn occluded(g: GBufferEntry, y: Sample) -> bool {
    return occluded_from(g, light_point(lights[y.light], y.uv), false);
}

// Whether geometry blocks the segment from surface g to a light at `light_position`, in
// this frame's geometry or (`previous`) the previous frame's. The segment stops the
// offset short of its end, so that an emitter does not block a point on itself.
fn occluded_from(g: GBufferEntry, light_position: vec3<f32>, previous: bool) -> bool {
    let o = g.position + g.normal * frame.ray_offset;
    let to = light_position - o;
    let dist = length(to);
    let tmax = dist - frame.ray_offset;
    if !(tmax > 0.0) {
        return false;
    }
    return trace(tree_of(previous), o, to / dist, tmax, true).prim != NO_PRIM;
}
