// Shared by every pass: bindings, the counter-based RNG, rays, intersections, the BVH
// traversal and the shading terms. Each function mirrors the Rust function of the same
// name in crates/cpu/src/geom.rs or crates/scene/src/rng.rs, so that the CPU twin sees
// the same numbers. The struct declarations and constants are prepended from Rust
// (crates/scene/src/shared.rs) when the shaders are assembled.

// Bind group 0: the scene, uploaded once.
@group(0) @binding(0) var<storage, read_write> nodes: array<BvhNode>;
@group(0) @binding(1) var<storage, read_write> primitives: array<Primitive>;
@group(0) @binding(2) var<storage, read_write> materials: array<Material>;
@group(0) @binding(3) var<storage, read_write> lights: array<PointLight>;
@group(0) @binding(4) var<storage, read_write> light_table: array<AliasEntry>;
// Bind group 1: the frame. `gbuffer_current` and `gbuffer_previous` swap every frame.
@group(1) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(1) var<storage, read_write> gbuffer_current: array<GBufferEntry>;
@group(1) @binding(2) var<storage, read_write> gbuffer_previous: array<GBufferEntry>;
@group(1) @binding(3) var<storage, read_write> stored: array<Reservoir>;
@group(1) @binding(4) var<storage, read_write> image: array<vec4<f32>>;
@group(1) @binding(5) var<storage, read_write> light_tiles: array<PointLight>;
// Bind group 2: one dispatch; the reservoir slots ping-pong here.
@group(2) @binding(0) var<uniform> pass_params: PassUniforms;
@group(2) @binding(1) var<storage, read_write> reservoirs_in: array<Reservoir>;
@group(2) @binding(2) var<storage, read_write> reservoirs_out: array<Reservoir>;

// Mode switches, specialised per pipeline from the FrameUniforms fields of the same names
// (restir_gpu::Mode), so that a SIMD back end such as lavapipe compiles only the branches
// a mode uses: an untaken branch that holds a shadow ray still costs it time.
override UNBIASED: bool = false;
override MIS: u32 = 0u;
override REUSE_VISIBILITY: bool = false;
override SHADE_RAY: bool = true;
override LIGHT_SAMPLER: u32 = 0u;

const PI: f32 = 3.14159265358979;
const INV_PI: f32 = 0.318309886183791;
const T_INF: f32 = 3.0e38;
const FLT_EPSILON: f32 = 1.1920929e-7;
const EDGE_EPS: f32 = 1e-5;
const NO_PRIM: u32 = 0xffffffffu;
const COS_NORMAL_THRESHOLD: f32 = 0.9063078;
const DEPTH_THRESHOLD: f32 = 0.1;

fn pcg_hash(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

fn rng_key(px: u32, py: u32, frame_index: u32, pass_id: u32, seed: u32) -> u32 {
    var h = pcg_hash(seed);
    h = pcg_hash(h ^ px);
    h = pcg_hash(h ^ py);
    h = pcg_hash(h ^ frame_index);
    return pcg_hash(h ^ pass_id);
}

fn rng_u32(key: u32, i: u32) -> u32 {
    return pcg_hash(key ^ (i * 0x9E3779B9u));
}

fn rng_f32(key: u32, i: u32) -> f32 {
    return f32(rng_u32(key, i) >> 8u) * (1.0 / 16777216.0);
}

// The light samplers of restir_scene::lights: uniform, or by power through the alias
// table (each light holds its pmf); presampled tiles are drawn by power too. A bucket is
// r mod N of a 32-bit random number.
fn sample_light(r: u32, u: f32) -> u32 {
    let i = r % frame.light_count;
    if LIGHT_SAMPLER != LIGHT_SAMPLER_UNIFORM {
        let e = light_table[i];
        return select(e.other, i, u < e.threshold);
    }
    return i;
}

fn light_pmf(l: u32) -> f32 {
    if LIGHT_SAMPLER != LIGHT_SAMPLER_UNIFORM {
        return lights[l].pmf;
    }
    return 1.0 / f32(frame.light_count);
}

fn luminance(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.2126, 0.7152, 0.0722));
}

fn hit_sphere(c: vec3<f32>, r: f32, o: vec3<f32>, d: vec3<f32>, tmin: f32) -> f32 {
    let oc = o - c;
    let b = dot(oc, d);
    let qc = oc - d * b;
    let h = r * r - dot(qc, qc);
    if h < 0.0 {
        return T_INF;
    }
    let s = sqrt(h);
    let t0 = -b - s;
    if t0 > tmin {
        return t0;
    }
    let t1 = -b + s;
    if t1 > tmin {
        return t1;
    }
    return T_INF;
}

// (t, a, b): distance to a parallelogram (or with `triangle` the triangle p, p + u, p + v)
// and the coordinates along the two edges. Zero-area shapes are never hit.
fn hit_quad(p: vec3<f32>, u: vec3<f32>, v: vec3<f32>, o: vec3<f32>, d: vec3<f32>, tmin: f32, triangle: bool) -> vec3<f32> {
    let miss = vec3<f32>(T_INF, 0.0, 0.0);
    let n = cross(u, v);
    let denom = dot(n, d);
    if denom == 0.0 {
        return miss;
    }
    let t = dot(n, p - o) / denom;
    if !(t > tmin) {
        return miss;
    }
    let h = o + d * t - p;
    let nn = dot(n, n);
    let a = dot(n, cross(h, v)) / nn;
    let b = dot(n, cross(u, h)) / nn;
    // Edges widened by EDGE_EPS of the shape's own size (restir_cpu::geom::hit_quad).
    let lo = -EDGE_EPS;
    let hi = 1.0 + EDGE_EPS;
    if !(a >= lo && a <= hi && b >= lo && b <= hi) || (triangle && a + b > hi) {
        return miss;
    }
    return vec3<f32>(t, a, b);
}

fn hit_primitive(p: Primitive, o: vec3<f32>, d: vec3<f32>, tmin: f32) -> f32 {
    if p.kind == PRIM_SPHERE {
        return hit_sphere(p.p, p.radius, o, d, tmin);
    }
    return hit_quad(p.p, p.u, p.v, o, d, tmin, p.kind == PRIM_TRIANGLE).x;
}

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

// Tests one leaf's primitives, shrinking `tmax`; true when an any-hit query is answered.
fn intersect_leaf(first: u32, count: u32, o: vec3<f32>, d: vec3<f32>, tmax: ptr<function, f32>,
                  hit: ptr<function, Hit>, any: bool) -> bool {
    for (var id = first; id < first + count; id++) {
        let t = hit_primitive(primitives[id], o, d, 0.0);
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

// A port of obvhs's Bvh2::ray_traverse_dynamic: closest hit, or with `any` the first hit
// closer than `tmax_in` (early exit).
fn trace(o: vec3<f32>, d: vec3<f32>, tmax_in: f32, any: bool) -> Hit {
    var hit = Hit(T_INF, NO_PRIM);
    if frame.node_count == 0u {
        return hit;
    }
    let inv = vec3<f32>(safe_inverse(d.x), safe_inverse(d.y), safe_inverse(d.z));
    var tmax = tmax_in;
    let root = nodes[0];
    if !(aabb_t(root, o, inv) < tmax) {
        return hit;
    }
    if root.prim_count > 0u {
        _ = intersect_leaf(root.first_index, root.prim_count, o, d, &tmax, &hit, any);
        return hit;
    }
    var sp = 0u;
    var cur = root.first_index;
    loop {
        let a = nodes[cur];
        let b = nodes[cur + 1u];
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
            if intersect_leaf(left_first, left_count, o, d, &tmax, &hit, any) {
                return hit;
            }
            go_left = false;
        }
        var go_right = rt < tmax;
        if go_right && right_count > 0u {
            if intersect_leaf(right_first, right_count, o, d, &tmax, &hit, any) {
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

fn unshadowed(g: GBufferEntry, l: PointLight) -> vec3<f32> {
    let to = l.position - g.position;
    let d2 = dot(to, to);
    if !(d2 > 0.0) {
        return vec3<f32>(0.0);
    }
    let cos_theta = dot(g.normal, to) / sqrt(d2);
    if !(cos_theta > 0.0) {
        return vec3<f32>(0.0);
    }
    return g.albedo * INV_PI * l.intensity * (cos_theta / d2);
}

fn target_fn(g: GBufferEntry, light: u32) -> f32 {
    if light == NO_LIGHT || g.hit == 0u {
        return 0.0;
    }
    return luminance(unshadowed(g, lights[light]));
}

fn occluded(g: GBufferEntry, light: u32) -> bool {
    let o = g.position + g.normal * frame.ray_offset;
    let to = lights[light].position - o;
    let dist = length(to);
    let tmax = dist - frame.ray_offset;
    if !(tmax > 0.0) {
        return false;
    }
    return trace(o, to / dist, tmax, true).prim != NO_PRIM;
}

struct Ray {
    o: vec3<f32>,
    d: vec3<f32>,
}

fn primary_ray(c: Camera, w: u32, h: u32, x: u32, y: u32) -> Ray {
    let sx = ((f32(x) + 0.5) / f32(w)) * 2.0 - 1.0;
    let sy = 1.0 - ((f32(y) + 0.5) / f32(h)) * 2.0;
    let offset = c.right * (sx * c.half_w) + c.up * (sy * c.half_h);
    if c.kind == CAMERA_PERSPECTIVE {
        return Ray(c.position, normalize(c.forward + offset));
    }
    return Ray(c.position + offset, c.forward);
}

// (pixel x, pixel y, depth, valid).
fn project(c: Camera, w: u32, h: u32, p: vec3<f32>) -> vec4<f32> {
    let l = p - c.position;
    let lx = dot(l, c.right);
    let ly = dot(l, c.up);
    let lz = dot(l, c.forward);
    var sx = lx / c.half_w;
    var sy = ly / c.half_h;
    if c.kind == CAMERA_PERSPECTIVE {
        if !(lz > 0.0) {
            return vec4<f32>(0.0);
        }
        sx = lx / (lz * c.half_w);
        sy = ly / (lz * c.half_h);
    }
    let fx = (sx + 1.0) * 0.5 * f32(w);
    let fy = (1.0 - sy) * 0.5 * f32(h);
    if !(fx >= 0.0 && fx < f32(w) && fy >= 0.0 && fy < f32(h)) {
        return vec4<f32>(0.0);
    }
    return vec4<f32>(floor(fx), floor(fy), lz, 1.0);
}

fn similar(g: GBufferEntry, other: GBufferEntry, depth: f32) -> bool {
    return other.hit != 0u && dot(g.normal, other.normal) >= COS_NORMAL_THRESHOLD
        && abs(other.depth - depth) <= DEPTH_THRESHOLD * abs(depth);
}

// Streaming combination of reservoirs at pixel q (DESIGN.md section 3, step 1).
struct Combine {
    w_sum: f32,
    m_sum: f32,
    light: u32,
    source: u32,
    p_sel: f32,
}

fn combine_new() -> Combine {
    return Combine(0.0, 0.0, NO_LIGHT, 0u, 0.0);
}

// Adds reservoir `index` (0: the pixel's own). With reuse visibility the weight uses the
// shadowed target; the pixel's own reservoir needs no ray, since every reservoir with
// W > 0 then holds a sample its own surface sees.
fn combine_add(c: ptr<function, Combine>, gq: GBufferEntry, r: Reservoir, index: u32, rand: f32) {
    (*c).m_sum += r.m;
    if r.light == NO_LIGHT {
        return;
    }
    let ph = target_fn(gq, r.light);
    var w = ph * r.w * r.m;
    if REUSE_VISIBILITY && index != 0u && w > 0.0 && occluded(gq, r.light) {
        w = 0.0;
    }
    combine_stream(c, r.light, w, ph, index, rand);
}

// Streaming weighted reservoir sampling of one candidate.
fn combine_stream(c: ptr<function, Combine>, light: u32, w: f32, p: f32, index: u32, rand: f32) {
    (*c).w_sum += w;
    if w > 0.0 && rand * (*c).w_sum < w {
        (*c).light = light;
        (*c).source = index;
        (*c).p_sel = p;
    }
}

// Biased 1/M weight (step 2); `visible`: the pixel is known to see the selected sample.
fn combine_biased(c: Combine, visible: bool) -> Reservoir {
    var w = 0.0;
    if c.light != NO_LIGHT {
        w = c.w_sum / (c.m_sum * c.p_sel);
    }
    return Reservoir(c.light, w, c.m_sum, select(0u, 1u, visible));
}

// Whether reservoir r is known to see `light` from its surface, so that a pixel sharing
// that surface, or holding that same light, needs no shadow ray for it.
fn sees(r: Reservoir, light: u32) -> bool {
    return r.visible == 1u && holds(r, light);
}

// The visibility-aware MIS sums of step 3.
struct Mis {
    z: f32,
    denom: f32,
    p_from: f32,
    canonical_sees: bool,
}

// In unbiased mode every reservoir with W > 0 holds a sample its own surface sees (the
// visibility pass, this combination and shading keep that invariant), so a source that
// holds the selected light (the one it came from, at least) needs no shadow ray.
fn mis_add(acc: ptr<function, Mis>, src: GBufferEntry, r: Reservoir, index: u32, c: Combine,
           has_twin: bool, twin: Reservoir) {
    let m = r.m;
    // With reuse visibility the selected sample is also known to be visible at the pixel
    // itself (index 0). `twin` is the reservoir of a source with a bitwise identical
    // surface (temporal reuse under a still camera): what it holds, this surface sees too.
    let known = holds(r, c.light) || (REUSE_VISIBILITY && index == 0u) || (has_twin && holds(twin, c.light));
    let p = visible_target_if(src, c.light, !known);
    if p > 0.0 {
        (*acc).z += m;
        (*acc).denom += m * p;
    }
    if index == c.source {
        (*acc).p_from = p;
    }
    if index == 0u {
        (*acc).canonical_sees = p > 0.0;
    }
}

fn mis_finish(acc: Mis, c: Combine) -> Reservoir {
    var w = 0.0;
    if c.light != NO_LIGHT && acc.canonical_sees {
        if MIS == MIS_BALANCE {
            if acc.denom > 0.0 {
                w = c.w_sum * acc.p_from / (c.p_sel * acc.denom);
            }
        } else if acc.z > 0.0 {
            w = c.w_sum / (acc.z * c.p_sel);
        }
    }
    // Unbiased: W > 0 only where the pixel sees the sample (canonical_sees).
    return Reservoir(c.light, w, c.m_sum, 1u);
}

// p'_i(y): a source surface's target with its own visibility, where `trace` says that it
// is not known already.
fn visible_target_if(src: GBufferEntry, light: u32, trace: bool) -> f32 {
    let p = target_fn(src, light);
    if p > 0.0 && trace && occluded(src, light) {
        return 0.0;
    }
    return p;
}

// Bitwise equal position and normal: every shadow ray from one is the other's too.
fn same_surface(a: GBufferEntry, b: GBufferEntry) -> bool {
    return all(bitcast<vec3<u32>>(a.position) == bitcast<vec3<u32>>(b.position))
        && all(bitcast<vec3<u32>>(a.normal) == bitcast<vec3<u32>>(b.normal));
}

// Whether reservoir r holds `light` with W > 0, so that its surface sees it (the unbiased
// invariant; for point lights a sample is its light).
fn holds(r: Reservoir, light: u32) -> bool {
    return r.light == light && r.w > 0.0;
}

// a / (a + b), 0 when both are 0.
fn pair_share(a: f32, b: f32) -> f32 {
    if a + b > 0.0 {
        return a / (a + b);
    }
    return 0.0;
}

// Pairwise MIS (Bitterli 2022, dissertation sec. 9.1; Lin et al. 2022); see the CPU twin's
// `Pairwise` for the weights. `k` is the number of reused reservoirs.
struct Pairwise {
    c: Combine,
    k: f32,
    m_canonical: f32,
}

fn pairwise_new(k: u32) -> Pairwise {
    return Pairwise(combine_new(), f32(k), 0.0);
}

fn pairwise_neighbor(pw: ptr<function, Pairwise>, gq: GBufferEntry, own: Reservoir, gi: GBufferEntry,
                     ri: Reservoir, index: u32, rand: f32, same_surface: bool) {
    (*pw).c.m_sum += ri.m;
    let b_scale = own.m / (*pw).k;
    // On a bitwise identical surface each side sees what the other holds.
    if ri.light != NO_LIGHT && ri.w > 0.0 {
        let t = visible_target_if(gq, ri.light, !holds(own, ri.light) && !same_surface);
        let a = ri.m * target_fn(gi, ri.light);
        let w = pair_share(a, b_scale * t) / (*pw).k * t * ri.w;
        var c = (*pw).c;
        combine_stream(&c, ri.light, w, t, index, rand);
        (*pw).c = c;
    }
    if own.light != NO_LIGHT && own.w > 0.0 {
        let a = ri.m * visible_target_if(gi, own.light, !holds(ri, own.light) && !same_surface);
        let b = b_scale * target_fn(gq, own.light);
        (*pw).m_canonical += pair_share(b, a) / (*pw).k;
    }
}

fn pairwise_finish(pw: Pairwise, gq: GBufferEntry, own: Reservoir, rand: f32) -> Reservoir {
    var c = pw.c;
    var m_c = 1.0;
    if pw.k > 0.0 {
        m_c = pw.m_canonical;
    }
    c.m_sum += own.m;
    if own.light != NO_LIGHT && own.w > 0.0 {
        let t = target_fn(gq, own.light);
        combine_stream(&c, own.light, m_c * t * own.w, t, 0u, rand);
    }
    var w = 0.0;
    if c.light != NO_LIGHT {
        w = c.w_sum / c.p_sel;
    }
    // Selected with the shadowed target: W > 0 only where the pixel sees the sample.
    return Reservoir(c.light, w, c.m_sum, 1u);
}
