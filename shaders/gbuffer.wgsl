// Pass `gbuffer` (docs/design.md section 2): primary rays through the BVH, closest hit,
// surface attributes for the resampling passes. Twin: restir_cpu::gbuffer. Its rays are
// not counted here: one a pixel, wherever the scene has geometry (`restir_gpu::rays`).

// Adds pixel i to the list of pixels that see geometry, and at each ACTIVE_WORKGROUP-th
// entry a workgroup k to the dispatch of the passes that run over it: rows of ACTIVE_ROW
// (x, at most that many), as many rows as it takes (y). Maxima, not sums, so that the
// order of the threads' adds does not matter.
fn list_active(i: u32) {
    let slot = atomicAdd(&active_pixels[3], 1u);
    if slot % ACTIVE_WORKGROUP == 0u {
        let k = slot / ACTIVE_WORKGROUP;
        atomicMax(&active_pixels[0], min(k + 1u, ACTIVE_ROW));
        atomicMax(&active_pixels[1], k / ACTIVE_ROW + 1u);
    }
    atomicStore(&active_pixels[ACTIVE_HEADER + slot], i + 1u);
}

// The strip of workgroup `wg` (64 x 1 pixels, `.x` in strips, `.y` in rows): lavapipe's
// threads take workgroups in dispatch order, x first; mapped down the columns of bands
// SWIZZLE_BAND rows tall, so that the list of pixels that see geometry goes so too, and
// the passes after this one, taking its entries in order, read overlapping
// neighbourhoods one after another, which stay in cache (rows of whole strips swept them
// past it: spatial reuse 1.03-1.12x the time at 800x600; the twin walks its pixels alike,
// restir_cpu::par_pixels_tiled). Strips, not the 8 x 8 tiles before: the list of a tile's
// rows, two threads' adds interleaved, cost every later pass of the default mode (seed
// at 800x600: the frame's passes 0.94x the time, shading 0.79x). A bijection on the grid,
// the last band's rows included.
const SWIZZLE_BAND: u32 = 64u;

fn swizzled(wg: vec3<u32>, groups: vec3<u32>) -> vec2<u32> {
    let linear = wg.y * groups.x + wg.x;
    let band = linear / (groups.x * SWIZZLE_BAND);
    let rows = min(SWIZZLE_BAND, groups.y - band * SWIZZLE_BAND);
    let r = linear - band * groups.x * SWIZZLE_BAND;
    return vec2<u32>(r / rows, band * SWIZZLE_BAND + r % rows);
}

@compute @workgroup_size(64, 1)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
        @builtin(local_invocation_id) local: vec3<u32>) {
    load_frame();
    let s = swizzled(wg, groups);
    gbuffer_pixel(vec3<u32>(s.x * 64u + local.x, s.y, 0u));
}

fn gbuffer_pixel(id: vec3<u32>) {
    if id.x >= frame.width || id.y >= frame.height {
        return;
    }
    let i = id.y * frame.width + id.x;
    let ray = primary_ray(frame.camera, frame.width, frame.height, id.x, id.y);
    let h = trace(tree_of(false), ray.o, ray.d, T_INF, false);
    var g: GBufferEntry;
    if h.prim == NO_PRIM {
        gbuffer_out[i] = g;
        // The passes after this one see only the pixels it lists: this one's image is
        // black (what `shade` wrote where no geometry is).
        image[i] = vec4<f32>(0.0, 0.0, 0.0, 1.0);
        return;
    }
    list_active(i);
    let p = primitives_at(h.prim);
    let pos = ray.o + ray.d * h.t;
    var n: vec3<f32>;
    var coord: vec3<f32>;
    var ab = vec2<f32>(0.0);
    if p.kind == PRIM_SPHERE {
        n = (pos - p.p) / p.radius;
        coord = pos - p.p;
    } else {
        let q = hit_quad(p.p, p.u, p.v, ray.o, ray.d, 0.0, p.kind == PRIM_TRIANGLE);
        n = cross(p.u, p.v);
        coord = vec3<f32>(q.y * length(p.u), q.z * length(p.v), 0.0);
        ab = q.yz;
    }
    n = normalize(n);
    if dot(n, ray.d) > 0.0 {
        n = -n;
    }
    if VERTEX_NORMALS && p.kind == PRIM_TRIANGLE {
        n = shading_normal(prim_normals_at(h.prim), ab, n);
    }
    g.position = pos;
    g.depth = dot(pos - frame.camera.position, frame.camera.forward);
    g.normal = n;
    g.hit = h.prim + 1u;
    g.albedo = albedo_at(p, h.prim, coord, ab);
    g.object = prim_objects[h.prim].object;
    g.view = -ray.d;
    g.gloss = gloss_of(materials[p.material], h.prim, ab);
    gbuffer_out[i] = g;
}

// The G-buffer's `gloss` of material m on primitive `k` at (a, b) = `ab`: 0 for a
// Lambertian one; else its roughness and metallic, times its metallicRoughnessTexture's
// green and blue there (glTF 2.0 section 3.9.2; the roughness held at MIN_ROUGHNESS).
fn gloss_of(m: Material, k: u32, ab: vec2<f32>) -> u32 {
    if !GLOSSY || m.roughness == 0.0 {
        return 0u;
    }
    var rm = vec2<f32>(m.roughness, m.metallic);
    if m.gloss_texture != 0u {
        let t = texture_rgba(m.gloss_texture - 1u, prim_uv(k, ab));
        rm = vec2<f32>(max(rm.x * t.y, MIN_ROUGHNESS), rm.y * t.z);
    }
    return pack_gloss(rm.x, rm.y);
}

// The albedo of primitive `p` (index `k`) at the hit: its material's, or its checker's at
// `coord`, times its texture at its texture coordinates and its vertex colours, both
// interpolated at (a, b) = `ab`.
fn albedo_at(p: Primitive, k: u32, coord: vec3<f32>, ab: vec2<f32>) -> vec3<f32> {
    let m = materials[p.material];
    var albedo = m.albedo;
    if m.checker_size > 0.0 {
        let c = floor(coord / m.checker_size);
        if ((i32(c.x) + i32(c.y) + i32(c.z)) & 1) != 0 {
            albedo = m.albedo2;
        }
    }
    if BASE_TEXTURES && m.texture != 0u {
        albedo = albedo * texture_rgba(m.texture - 1u, prim_uv(k, ab)).rgb;
    }
    if VERTEX_COLORS && p.kind == PRIM_TRIANGLE {
        let c = prim_colors_at(k);
        albedo = albedo * (c.c0 * (1.0 - ab.x - ab.y) + c.c1 * ab.x + c.c2 * ab.y);
    }
    return albedo;
}

// The shading normal at (a, b) = `ab` of a triangle with vertex normals `s`, interpolated,
// on the side of its own normal `n` (which faces the camera), and turned toward `n` where
// it leans further than MIN_SHADING_COS from it: the G-buffer's normal, so that shading's
// cosine is the smooth one while the sides (which face an emitter shows, shade's
// `emitted`) and a shadow ray's offset stay on the triangle's. `n` itself where the
// triangle has no vertex normals.
fn shading_normal(s: PrimNormals, ab: vec2<f32>, n: vec3<f32>) -> vec3<f32> {
    var m = s.n0 * (1.0 - ab.x - ab.y) + s.n1 * ab.x + s.n2 * ab.y;
    let len = length(m);
    if all(s.n0 == vec3<f32>(0.0)) || !(len > 0.0) {
        return n;
    }
    m = m / len;
    var t = dot(m, n);
    if t < 0.0 {
        m = -m;
        t = -t;
    }
    if t < MIN_SHADING_COS {
        let tangent = normalize(m - n * t);
        m = n * MIN_SHADING_COS + tangent * sqrt(1.0 - MIN_SHADING_COS * MIN_SHADING_COS);
    }
    return m;
}
