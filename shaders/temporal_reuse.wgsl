// Pass `temporal_reuse` (Bitterli et al. 2020, sec. 4.2, Alg. 4-6; the M cap of sec. 6):
// combine the pixel's reservoir with the previous frame's at the reprojected pixel
// (shared/reuse.wgsl, every MIS mode). Twin: restir_cpu::temporal_reuse.

// Source 0: the pixel's own reservoir; 1: the stored one at the reprojected pixel, its
// confidence capped at `temporal_cap` times the pixel's own.
fn reuse_source(q: Receiver, n: u32) -> Source {
    var s = Source(true, q.g, q.own, rng_f32(q.key, 0u), false);
    if n == 0u {
        return s;
    }
    s.valid = false;
    s.rand = rng_f32(q.key, 1u);
    let pr = project(frame.prev_camera, frame.width, frame.height, q.g.position);
    if pr.w > 0.0 {
        let j = u32(pr.y) * frame.width + u32(pr.x);
        let gp = gbuffer_previous[j];
        if similar(q.g, gp, pr.z) {
            s.valid = true;
            s.g = gp;
            s.r = stored[j];
            s.r.m = min(s.r.m, frame.temporal_cap * q.own.m);
            s.twin = same_surface(q.g, gp);
        }
    }
    return s;
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= frame.width || id.y >= frame.height {
        return;
    }
    let i = id.y * frame.width + id.x;
    let g = gbuffer_current[i];
    let cur = reservoirs_in[i];
    if g.hit == 0u {
        reservoirs_out[i] = cur;
        return;
    }
    let key = rng_key(id.x, id.y, frame.frame, PASS_ID_TEMPORAL, frame.seed);
    reservoirs_out[i] = reuse(Receiver(id.xy, g, key, cur), 2u);
}
