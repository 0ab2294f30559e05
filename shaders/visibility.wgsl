// Pass `visibility` (Bitterli et al. 2020, sec. 4.3 and sec. 6): W := 0 where the selected
// light is occluded, so that a reservoir only holds samples its own surface sees.
// Twin: restir_cpu::visibility.

@compute @workgroup_size(ACTIVE_WORKGROUP)
fn main(@builtin(global_invocation_id) slot: vec3<u32>, @builtin(workgroup_id) wg: vec3<u32>) {
    load_frame();
    let p = active_pixel(slot);
    if p.valid {
        visibility_pixel(p.id);
    }
    count_rays(wg);
}

fn visibility_pixel(id: vec3<u32>) {
    if id.x >= frame.width || id.y >= frame.height {
        return;
    }
    let i = id.y * frame.width + id.x;
    let g = gbuffer_current_at(i);
    let r = reservoirs_out[i];
    if g.hit != 0u && r.light != NO_LIGHT {
        if r.w > 0.0 && occluded(g, sample_of(r)) {
            reservoirs_out[i].w = 0.0;
        }
        reservoirs_out[i].visible = 1u;
    }
}
