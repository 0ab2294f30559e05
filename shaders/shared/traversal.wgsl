// BVH traversal and shadow rays. Twin: crates/cpu/src/traversal.rs. Both are obvhs's
// CWBVH traversal (Ylitie et al. 2017, eight quantised child boxes a node) with our node
// test: boxes count from t = 0 (obvhs: 1e-4), the inverse direction is exact down to
// 1e-20 (obvhs: 2^-23) and orders each axis's planes by its own sign (obvhs: the
// direction's, which a -0 component contradicts). docs/numerics.md has why.

const NO_PRIM: u32 = 0xffffffffu;

// 1 / x, with |x| held at 1e-20 or more (sign kept, -0 as negative): exact where it
// matters and finite, so that the node test forms neither 0 * inf nor an infinity.
fn ray_inverse(d: vec3<f32>) -> vec3<f32> {
    let negative = (bitcast<vec3<u32>>(d) & vec3<u32>(0x80000000u)) != vec3<u32>(0u);
    let tiny = select(vec3<f32>(1e-20), vec3<f32>(-1e-20), negative);
    return vec3<f32>(1.0) / select(d, tiny, abs(d) < vec3<f32>(1e-20));
}

// The rays this thread traced (twin: `count_ray`), added as it ends to one of its pass's
// `ray_counts` (twin: `take_ray_count`), a 64-byte line apiece chosen by the workgroup, so
// that a GPU's threads rarely wait on one address. On lavapipe an atomic add is a loop
// over the lanes, as a storage read is: an add a thread cost the bunny's G-buffer pass
// 1.07x its time (why `gbuffer` counts none), a workgroup's sum after a barrier 1.3-1.5x,
// an add a thread to a workgroup counter 1.15x the shading pass, which traces no ray.
var<private> rays_traced: u32;

fn count_rays(wg: vec3<u32>) {
    if rays_traced != 0u {
        let line = PASS_INDEX * RAY_COUNT_SPREAD + (wg.x + 3u * wg.y) % RAY_COUNT_SPREAD;
        atomicAdd(&ray_counts[16u * line], rays_traced);
    }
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

// Four bytes of a word as floats (byte k in component k).
fn bytes4(w: u32) -> vec4<f32> {
    return vec4<f32>((vec4<u32>(w) >> vec4<u32>(0u, 8u, 16u, 24u)) & vec4<u32>(0xffu));
}

// The children of `n` whose boxes the ray meets within 0 <= t <= tmax, as obvhs's hit mask
// (inner children in the high byte by traversal order, leaf primitives in the low 24 bits);
// four children at a time, as obvhs's SSE test does, the planes' order from the inverse's
// sign.
fn node_hits(n: BvhNode, o: vec3<f32>, inv: vec3<f32>, tmax: f32, oct_inv4: u32) -> u32 {
    let e = (vec3<u32>(n.e_imask) >> vec3<u32>(0u, 8u, 16u)) & vec3<u32>(0xffu);
    let scale = bitcast<vec3<f32>>(e << vec3<u32>(23u)) * inv;
    let origin = (n.p - o) * inv;
    let neg = inv < vec3<f32>(0.0);
    var mask = 0u;
    for (var h = 0u; h < 2u; h++) {
        // obvhs's get_child_and_index_bits, a word (four children) at a time.
        let m = n.child_meta[h];
        let inner = (m & (m << 1u)) & 0x10101010u;
        let bit_index = (m ^ (oct_inv4 & ((inner >> 4u) * 0xffu))) & 0x1f1f1f1fu;
        let child_bits = (m >> 5u) & 0x07070707u;
        let lx = bytes4(n.min_x[h]);
        let hx = bytes4(n.max_x[h]);
        let ly = bytes4(n.min_y[h]);
        let hy = bytes4(n.max_y[h]);
        let lz = bytes4(n.min_z[h]);
        let hz = bytes4(n.max_z[h]);
        let nx = select(lx, hx, neg.x) * scale.x + origin.x;
        let fx = select(hx, lx, neg.x) * scale.x + origin.x;
        let ny = select(ly, hy, neg.y) * scale.y + origin.y;
        let fy = select(hy, ly, neg.y) * scale.y + origin.y;
        let nz = select(lz, hz, neg.z) * scale.z + origin.z;
        let fz = select(hz, lz, neg.z) * scale.z + origin.z;
        let t0 = max(max(max(nx, ny), nz), vec4<f32>(0.0));
        let t1 = min(min(min(fx, fy), fz), vec4<f32>(tmax));
        let shifts = vec4<u32>(0u, 8u, 16u, 24u);
        let bits = ((vec4<u32>(child_bits) >> shifts) & vec4<u32>(0xffu))
            << ((vec4<u32>(bit_index) >> shifts) & vec4<u32>(0xffu));
        let hit = select(vec4<u32>(0u), bits, t0 <= t1);
        mask |= hit.x | hit.y | hit.z | hit.w;
    }
    return mask;
}

// The traversal stack: node groups (first child, hit mask), at most one a level. A
// module-scope private array is zero-initialised once per invocation; a function-local
// one would be zeroed on every ray (WGSL initialises every variable), which cost lavapipe
// about a third of a shadow ray with the binary BVH.
var<private> stack: array<vec2<u32>, BVH_STACK>;

// obvhs's traverse! loop in `tree`: closest hit, or with `any` the first hit closer than
// `tmax_in` (early exit). Primitive indices are relative to `tree.prim_base`.
// Rounds of nodes, then of primitives: lavapipe runs eight threads in lockstep and a loop
// until its last thread leaves it, so threads are best kept together in the costly
// primitive tests (Aila and Laine 2009, "while-while"). A closest hit takes one node a
// round, obvhs's steps in obvhs's order (ties at shared edges go the twin's way); a
// shadow ray takes nodes until it holds two leaves' primitives, postponing the first
// (their speculative traversal: whether anything blocks the ray does not depend on the
// order). Lavapipe, alternating with the loop that took one node and its primitives a
// round: the bunny's visibility pass 0.84x, the seed's 0.87x, its gbuffer 0.9x.
fn trace(tree: Tree, o: vec3<f32>, d: vec3<f32>, tmax_in: f32, any: bool) -> Hit {
    var hit = Hit(T_INF, NO_PRIM);
    if tree.node_count == 0u {
        return hit;
    }
    rays_traced += 1u;
    let inv = ray_inverse(d);
    let oct_inv4 = select(0x04040404u, 0u, d.x < 0.0) | select(0x02020202u, 0u, d.y < 0.0)
        | select(0x01010101u, 0u, d.z < 0.0);
    var tmax = tmax_in;
    var sp = 0u;
    // The root as a group of one inner child.
    var nodes_left = vec2<u32>(0u, 0x80000000u);
    var prims_left = vec2<u32>(0u, 0u);
    var done = false;
    var postponed = vec2<u32>(0u);
    loop {
        loop {
            if prims_left.y != 0u || done {
                break;
            }
            // Every group here has an inner child: the stack holds only such groups.
            let hits_imask = nodes_left.y;
            let k = firstLeadingBit(hits_imask);
            nodes_left.y &= ~(1u << k);
            if (nodes_left.y & 0xff000000u) != 0u {
                stack[sp] = nodes_left;
                sp += 1u;
            }
            let slot = (k - 24u) ^ (oct_inv4 & 0xffu);
            let child = nodes_left.x + countOneBits(hits_imask & ~(0xffffffffu << slot));
            let n = nodes_at(tree.node_base + child);
            let mask = node_hits(n, o, inv, tmax, oct_inv4);
            nodes_left = vec2<u32>(n.child_base, (mask & 0xff000000u) | (n.e_imask >> 24u));
            prims_left = vec2<u32>(n.prim_base, mask & 0x00ffffffu);
            if any && prims_left.y != 0u && postponed.y == 0u
                && ((nodes_left.y & 0xff000000u) != 0u || sp != 0u) {
                postponed = prims_left;
                prims_left = vec2<u32>(0u);
            }
            if prims_left.y == 0u && (nodes_left.y & 0xff000000u) == 0u {
                if sp == 0u {
                    done = true;
                } else {
                    sp -= 1u;
                    nodes_left = stack[sp];
                }
            }
            if !any {
                break;
            }
        }
        if done && postponed.y == 0u {
            break;
        }
        // Leaf primitives, highest bit first.
        loop {
            if prims_left.y == 0u {
                if postponed.y == 0u {
                    break;
                }
                prims_left = postponed;
                postponed = vec2<u32>(0u);
            }
            let k = firstLeadingBit(prims_left.y);
            prims_left.y &= ~(1u << k);
            let id = prims_left.x + k;
            let t = hit_primitive(primitives_at(tree.prim_base + id), o, d, 0.0);
            // Alpha-masked materials' holes are not hit (pipelines specialise on it).
            if t < tmax && (!ALPHA_MASK || surface_at(tree.prim_base + id, o, d)) {
                tmax = t;
                hit = Hit(t, id);
                if any {
                    return hit;
                }
            }
        }
        if (nodes_left.y & 0xff000000u) == 0u {
            if sp == 0u {
                break;
            }
            sp -= 1u;
            nodes_left = stack[sp];
        }
    }
    return hit;
}

fn occluded(g: GBufferEntry, y: Sample) -> bool {
    return occluded_from(g, light_point(lights_at(y.light), y.uv), false);
}

// Whether geometry blocks the segment from surface g to a light at `light_position`, in
// this frame's geometry or (`previous`) the previous frame's. The segment starts the hit's
// offset off the surface and stops the ray's short of its end, so that an emitter does not
// block a point on itself (`ray_eps`).
fn occluded_from(g: GBufferEntry, light_position: vec3<f32>, previous: bool) -> bool {
    let o = g.position + g.normal * hit_eps(g);
    let to = light_position - o;
    let dist = length(to);
    let tmax = dist - ray_eps(g, light_position);
    if !(tmax > 0.0) {
        return false;
    }
    return trace(tree_of(previous), o, to / dist, tmax, true).prim != NO_PRIM;
}

// `occluded_from` from surface g, pixel `pixel`'s (NO_PIXEL: the previous frame's), to a
// point of `light` (sample y): with point lights alone, from the pixel's `point_visibility`
// word where it holds the answer (pass `visibility` keeps them, each pixel's its own, and
// temporal reuse adds its receiver's rays to its own: `receiver_word`), else traced.
fn occluded_at(pixel: u32, g: GBufferEntry, light: Light, y: Sample, previous: bool) -> bool {
    if POINT_TARGETS != 0u && !previous && pixel != NO_PIXEL && y.light < POINT_TARGET_TABLE {
        let word = point_visibility[pixel];
        let bit = 1u << y.light;
        if (word & bit) != 0u {
            return (word & (bit << 16u)) == 0u;
        }
    }
    return occluded_from(g, light_point(light, y.uv), previous);
}

// What a `point_visibility` word says of the light at `bit`: 0 nothing, 1 visible, 2 blocked.
fn word_answer(word: u32, bit: u32) -> u32 {
    if (word & bit) == 0u {
        return 0u;
    }
    return select(2u, 1u, (word & (bit << 16u)) != 0u);
}

// Whether ray (o, d)'s hit on primitive `k` (of the list, either tree) is a surface:
// always, unless its material is alpha-masked (`alpha_cutoff` > 0), where the texture's
// alpha at the hit must reach the cutoff; without a texture the material's own alpha
// decided it at load (a cutoff above 1: never a surface).
fn surface_at(k: u32, o: vec3<f32>, d: vec3<f32>) -> bool {
    let p = primitives_at(k);
    let m = materials[p.material];
    if m.alpha_cutoff == 0.0 {
        return true;
    }
    if m.texture == 0u {
        return m.alpha_cutoff <= 1.0;
    }
    let q = hit_quad(p.p, p.u, p.v, o, d, 0.0, p.kind == PRIM_TRIANGLE);
    return texture_rgba(m.texture - 1u, prim_uv(k, q.yz)).w >= m.alpha_cutoff;
}
