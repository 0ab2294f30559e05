// Rays, intersections, reprojection and the shading terms. Twin: crates/cpu/src/geometry.rs.

const PI: f32 = 3.14159265358979;
const INV_PI: f32 = 0.318309886183791;
const T_INF: f32 = 3.0e38;

fn luminance(c: vec3<f32>) -> f32 {
    return dot(c, LUMINANCE);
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
    // Edges widened by EDGE_EPS of the shape's own size (restir_cpu::geometry::hit_quad).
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

// The point of sample uv on light l: a point light's position, or the lattice point.
fn light_point(l: Light, uv: u32) -> vec3<f32> {
    if l.area <= 0.0 {
        return l.position;
    }
    let a = (f32(uv & 0xffffu) + 0.5) * (1.0 / 65536.0);
    let b = (f32(uv >> 16u) + 0.5) * (1.0 / 65536.0);
    return l.position + l.edge1 * a + l.edge2 * b;
}

fn same_sample(a: Sample, b: Sample) -> bool {
    return a.light == b.light && a.uv == b.uv;
}

fn sample_of(r: Reservoir) -> Sample {
    return Sample(r.light, r.uv);
}

// The largest coordinate magnitude of p.
fn max_abs(p: vec3<f32>) -> f32 {
    return max(max(abs(p.x), abs(p.y)), abs(p.z));
}

// How far shadow rays from surface g start off it: RAY_EPS of the scale of the hit's
// rounding error, its largest coordinate and its view depth. Local to the hit, so that no
// far object changes it (docs/numerics.md).
fn hit_eps(g: GBufferEntry) -> f32 {
    return RAY_EPS * max(max_abs(g.position), g.depth);
}

// The offset of a shadow ray from surface g to light point y: the hit's, or RAY_EPS of
// y's largest coordinate where that is more (the ray stops this short of y).
fn ray_eps(g: GBufferEntry, y: vec3<f32>) -> f32 {
    return max(hit_eps(g), RAY_EPS * max_abs(y));
}

// f_q(y) without visibility for sample uv of light l: f_r I cos / d^2 for a point light,
// f_r Le cos cos_l / d^2 for a point on an emissive triangle (area measure; zero behind
// it: one-sided), f_r E cos for a directional light (restir_scene's directional.rs), f_r
// the surface's `brdf`.
fn unshadowed(g: GBufferEntry, l: Light, uv: u32) -> vec3<f32> {
    let y = light_point(l, uv);
    let to = y - g.position;
    let d2 = dot(to, to);
    if !(d2 > 0.0) {
        return vec3<f32>(0.0);
    }
    let d = sqrt(d2);
    let cos_theta = dot(g.normal, to) / d;
    if !(cos_theta > 0.0) {
        return vec3<f32>(0.0);
    }
    var e = l.emission;
    if l.area > 0.0 {
        // |edge1 x edge2| = 2 area.
        let cos_l = -dot(cross(l.edge1, l.edge2), to) / (d * (2.0 * l.area));
        if !(cos_l > 0.0) {
            return vec3<f32>(0.0);
        }
        e *= cos_l;
        if EMISSIVE_TEXTURES && l.uv != 0u {
            e *= emitter_colour(l.uv - 1u, uv);
        }
    } else if l.area == 0.0 && any(l.edge1 != vec3<f32>(0.0)) {
        // A spot light: edge1 its axis, edge2 its falloff's scale and offset (KHR_lights_
        // punctual's recommended curve; restir_scene's spot.rs).
        let ramp = clamp(-dot(l.edge1, to) / d * l.edge2.x + l.edge2.y, 0.0, 1.0);
        e *= ramp * ramp;
    }
    // Within the ray's offset of a light the falloff is held at 1 / eps^2
    // (docs/numerics.md): it bounds every weight. A directional light (area < 0) has none.
    let eps = ray_eps(g, y);
    let falls = select(cos_theta / max(d2, eps * eps), cos_theta, l.area < 0.0);
    return brdf(g, to / d, cos_theta) * e * falls;
}

// The BRDF at surface g toward unit wi (cos_i = n . wi > 0), to its `view`: albedo / pi,
// or glTF 2.0's metallic-roughness BRDF (its Appendix B: GGX distribution, height-
// correlated Smith visibility, Schlick Fresnel; the dielectric's diffuse weighted by
// 1 - its Fresnel) for a glossy hit (`gloss` != 0).
fn brdf(g: GBufferEntry, wi: vec3<f32>, cos_i: f32) -> vec3<f32> {
    if !GLOSSY || g.gloss == 0u {
        return g.albedo * INV_PI;
    }
    let rm = unpack_gloss(g.gloss);
    let a2 = rm.x * rm.x * rm.x * rm.x;
    let cos_o = max(dot(g.normal, g.view), 0.0);
    var h = wi + g.view;
    let hl = length(h);
    h = select(g.normal, h / hl, hl > 0.0);
    // The distribution's cos_h^2 (a2 - 1) + 1 as a2 cos_h^2 + sin_h^2, sin_h from a cross
    // product: near the highlight's centre of a smooth surface 1 - cos_h^2 cancels, and
    // rounding in cos_h alone moved the twins' W apart by 1e-4 (docs/numerics.md).
    // No microfacet faces away from n (GGX's chi+): zero where h is below it, as where
    // wi and the view cancel (the view below a bent shading normal).
    let cos_h = dot(g.normal, h);
    var dist = 0.0;
    if hl > 0.0 && cos_h > 0.0 {
        let c = cross(g.normal, h);
        let q = a2 * cos_h * cos_h + dot(c, c);
        dist = a2 / (PI * q * q);
    }
    let vis = 1.0 / ((cos_i + sqrt(a2 + (1.0 - a2) * cos_i * cos_i))
        * (cos_o + sqrt(a2 + (1.0 - a2) * cos_o * cos_o)));
    let s = 1.0 - max(dot(g.view, h), 0.0);
    let s5 = s * s * s * s * s;
    let f0 = vec3<f32>(DIELECTRIC_F0 * (1.0 - rm.y)) + g.albedo * rm.y;
    let fresnel = f0 + (1.0 - f0) * s5;
    let diffuse = (1.0 - rm.y) * (1.0 - (DIELECTRIC_F0 + (1.0 - DIELECTRIC_F0) * s5)) * INV_PI;
    return g.albedo * diffuse + fresnel * (dist * vis);
}

// (roughness, metallic) of a G-buffer's `gloss`: 16 bits each, roughness low.
fn unpack_gloss(gloss: u32) -> vec2<f32> {
    return vec2<f32>(f32(gloss & 0xffffu), f32(gloss >> 16u)) * (1.0 / 65535.0);
}

// A G-buffer's `gloss` of a glossy material's roughness and metallic (each in [0, 1]).
fn pack_gloss(roughness: f32, metallic: f32) -> u32 {
    return u32(roughness * 65535.0 + 0.5) | (u32(metallic * 65535.0 + 0.5) << 16u);
}

fn target_fn(g: GBufferEntry, y: Sample) -> f32 {
    if y.light == NO_LIGHT || g.hit == 0u {
        return 0.0;
    }
    return luminance(unshadowed(g, lights_at(y.light), y.uv));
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

// The pixel (x, y) that the thread with global id `gid` of a pass over the pixels that see
// geometry takes, from the list `gbuffer` writes (`active_pixels`, each pixel + 1; rows of
// ACTIVE_ROW workgroups), or none (`valid` false) past the list's end.
struct ActivePixel {
    id: vec3<u32>,
    valid: bool,
}

fn active_pixel(gid: vec3<u32>) -> ActivePixel {
    // The last row's workgroups run past the list: its entries end at the pixel count.
    let slot = min(gid.y * (ACTIVE_ROW * ACTIVE_WORKGROUP) + gid.x, frame.width * frame.height);
    let e = atomicLoad(&active_pixels[ACTIVE_HEADER + slot]);
    let i = max(e, 1u) - 1u;
    return ActivePixel(vec3<u32>(i % frame.width, i / frame.width, 0u), e != 0u);
}
