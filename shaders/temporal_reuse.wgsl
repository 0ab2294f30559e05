// Pass `temporal_reuse` (Bitterli et al. 2020, sec. 4.2, Alg. 4-6; the M cap of sec. 6):
// combine the pixel's reservoir with the previous frame's at the reprojected pixel, biased
// 1/M or visibility-aware unbiased (DESIGN.md section 3). Twin: restir_cpu::passes::temporal_reuse.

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
    var have_prev = false;
    var j = 0u;
    var prev: Reservoir;
    let pr = project(frame.prev_camera, frame.width, frame.height, g.position);
    if pr.w > 0.0 {
        j = u32(pr.y) * frame.width + u32(pr.x);
        if similar(g, gbuffer_previous[j], pr.z) {
            prev = stored[j];
            prev.m = min(prev.m, frame.temporal_cap * cur.m);
            have_prev = true;
        }
    }
    if UNBIASED && MIS == MIS_PAIRWISE {
        var pw = pairwise_new(select(0u, 1u, have_prev));
        if have_prev {
            let gp = gbuffer_previous[j];
            pairwise_neighbor(&pw, g, cur, gp, prev, 1u, rng_f32(key, 1u), same_surface(g, gp));
        }
        reservoirs_out[i] = pairwise_finish(pw, g, cur, rng_f32(key, 0u));
        return;
    }
    var c = combine_new();
    combine_add(&c, g, cur, 0u, rng_f32(key, 0u));
    if have_prev {
        combine_add(&c, g, prev, 1u, rng_f32(key, 1u));
    }
    let gp = gbuffer_previous[j];
    let same = have_prev && same_surface(g, gp);
    if !UNBIASED {
        // The sample is its own (or the same light), or comes from a bitwise identical
        // previous surface that saw it: either way this surface sees it.
        let known = REUSE_VISIBILITY || sees(cur, c.light) || (same && sees(prev, c.light));
        reservoirs_out[i] = combine_biased(c, known);
        return;
    }
    var mis = Mis(0.0, 0.0, 0.0, false);
    if c.light != NO_LIGHT {
        mis_add(&mis, g, cur, 0u, c, same, prev);
        if have_prev {
            mis_add(&mis, gp, prev, 1u, c, same, cur);
        }
    }
    reservoirs_out[i] = mis_finish(mis, c);
}
