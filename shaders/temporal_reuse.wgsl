// Pass `temporal_reuse` (Bitterli et al. 2020, sec. 4.2, Alg. 4-6; the M cap of sec. 6):
// combine the pixel's reservoir with the previous frame's at the reprojected pixel
// (shared/reuse.wgsl, every MIS mode). Twin: restir_cpu::temporal_reuse.

// Source 0: the pixel's own reservoir; 1: the stored one at the reprojected pixel, its
// confidence capped at `temporal_cap` times the pixel's own.
fn reuse_source(q: Receiver, n: u32) -> Source {
    var s = Source(true, q.g, q.own, 0u, false);
    if n == 0u {
        return s;
    }
    s.valid = false;
    s.draw = 1u;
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
    reuse_pixel(id, PASS_ID_TEMPORAL, 2u);
}
