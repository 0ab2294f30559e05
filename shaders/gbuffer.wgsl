// Pass `gbuffer` (docs/design.md section 2): primary rays through the BVH, closest hit,
// surface attributes for the resampling passes. Twin: restir_cpu::gbuffer. Its rays are
// not counted here: one a pixel, wherever the scene has geometry (`restir_gpu::rays`).

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= frame.width || id.y >= frame.height {
        return;
    }
    let i = id.y * frame.width + id.x;
    let ray = primary_ray(frame.camera, frame.width, frame.height, id.x, id.y);
    let h = trace(tree_of(false), ray.o, ray.d, T_INF, false);
    var g: GBufferEntry;
    if h.prim == NO_PRIM {
        gbuffer_out[i] = g;
        return;
    }
    let p = primitives_at(h.prim);
    let pos = ray.o + ray.d * h.t;
    var n: vec3<f32>;
    var coord: vec3<f32>;
    if p.kind == PRIM_SPHERE {
        n = (pos - p.p) / p.radius;
        coord = pos - p.p;
    } else {
        let q = hit_quad(p.p, p.u, p.v, ray.o, ray.d, 0.0, p.kind == PRIM_TRIANGLE);
        n = cross(p.u, p.v);
        coord = vec3<f32>(q.y * length(p.u), q.z * length(p.v), 0.0);
    }
    n = normalize(n);
    if dot(n, ray.d) > 0.0 {
        n = -n;
    }
    let m = materials[p.material];
    var albedo = m.albedo;
    if m.checker_size > 0.0 {
        let c = floor(coord / m.checker_size);
        if ((i32(c.x) + i32(c.y) + i32(c.z)) & 1) != 0 {
            albedo = m.albedo2;
        }
    }
    g.position = pos;
    g.depth = dot(pos - frame.camera.position, frame.camera.forward);
    g.normal = n;
    g.hit = h.prim + 1u;
    g.albedo = albedo;
    g.object = prim_objects[h.prim].object;
    gbuffer_out[i] = g;
}
