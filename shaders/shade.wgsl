// Pass `shade` (docs/design.md section 3, shading; Bitterli et al. 2020, sec. 3 eq. 6):
// radiance f_q(y) * W with a final shadow ray; the reservoir kept for the next frame gets
// W = 0 where its sample is occluded. Twin: restir_cpu::shade.

// The radiance the surface itself emits toward the camera: its material's emission where
// the camera sees the front of an emitter (the side u x v faces), else 0; times its
// emission texture at the hit (pixel `id`'s camera ray met the primitive where `gbuffer`
// found it).
fn emitted(g: GBufferEntry, id: vec3<u32>) -> vec3<f32> {
    if g.hit == 0u {
        return vec3<f32>(0.0);
    }
    let p = primitives_at(g.hit - 1u);
    if p.kind == PRIM_SPHERE || !(dot(cross(p.u, p.v), g.normal) > 0.0) {
        return vec3<f32>(0.0);
    }
    let m = materials[p.material];
    if EMISSIVE_TEXTURES && m.emission_texture != 0u {
        let ray = primary_ray(frame.camera, frame.width, frame.height, id.x, id.y);
        let q = hit_quad(p.p, p.u, p.v, ray.o, ray.d, 0.0, p.kind == PRIM_TRIANGLE);
        return m.emission * texture_rgba(m.emission_texture - 1u, prim_uv(g.hit - 1u, q.yz)).rgb;
    }
    return m.emission;
}

@compute @workgroup_size(ACTIVE_WORKGROUP)
fn main(@builtin(global_invocation_id) slot: vec3<u32>, @builtin(workgroup_id) wg: vec3<u32>) {
    load_frame();
    let p = active_pixel(slot);
    if p.valid {
        shade_pixel(p.id);
    }
    count_rays(wg);
}

fn shade_pixel(id: vec3<u32>) {
    if id.x >= frame.width || id.y >= frame.height {
        return;
    }
    let i = id.y * frame.width + id.x;
    let g = gbuffer_current_at(i);
    var r = reservoirs_in[i];
    var color = vec3<f32>(0.0);
    if g.hit != 0u && r.light != NO_LIGHT {
        let f = unshadowed(g, lights_at(r.light), r.uv);
        // Without biased unshadowed reuse, W > 0 implies visible (see mis_sum_add_unless_ray); with it,
        // a ray where the combination could not tell.
        let y = sample_of(r);
        if luminance(f) > 0.0 && r.w > 0.0 && (!SHADE_RAY || r.visible == 1u || !occluded_at(i, g, lights_at(r.light), y, false)) {
            color = f * r.w;
        } else {
            r.w = 0.0;
        }
        r.visible = 1u;
    }
    image[i] = vec4<f32>(color + emitted(g, id), 1.0);
    stored[i] = r;
}
