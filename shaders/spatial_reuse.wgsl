// Pass `spatial_reuse` (Bitterli et al. 2020, sec. 4.2-4.3, Alg. 4-6): combine with k
// neighbours drawn uniformly in a disk of radius R, biased 1/M or visibility-aware
// unbiased (DESIGN.md section 3). Run n times, ping-ponging the reservoir slots.
// Twin: restir_cpu::passes::spatial_reuse.

fn neighbor_offset(key: u32, k: u32, radius: f32) -> vec2<i32> {
    let r = radius * sqrt(rng_f32(key, 2u * k));
    let theta = 2.0 * PI * rng_f32(key, 2u * k + 1u);
    return vec2<i32>(i32(floor(r * cos(theta) + 0.5)), i32(floor(r * sin(theta) + 0.5)));
}

const NO_PIXEL: u32 = 0xffffffffu;

// Neighbour n of pixel p if it is accepted, else NO_PIXEL. Called twice with the same
// draws (selection, then MIS) rather than keeping a per-thread array.
fn neighbor(p: vec2<u32>, g: GBufferEntry, key: u32, n: u32) -> u32 {
    let off = neighbor_offset(key, n, frame.spatial_radius);
    let q = vec2<i32>(p) + off;
    if (off.x == 0 && off.y == 0) || q.x < 0 || q.y < 0 || q.x >= i32(frame.width) || q.y >= i32(frame.height) {
        return NO_PIXEL;
    }
    let j = u32(q.y) * frame.width + u32(q.x);
    if !similar(g, gbuffer_current[j], g.depth) {
        return NO_PIXEL;
    }
    return j;
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= frame.width || id.y >= frame.height {
        return;
    }
    let i = id.y * frame.width + id.x;
    let g = gbuffer_current[i];
    let own = reservoirs_in[i];
    if g.hit == 0u {
        reservoirs_out[i] = own;
        return;
    }
    let key = rng_key(id.x, id.y, frame.frame, PASS_ID_SPATIAL + pass_params.iteration, frame.seed);
    let k = frame.spatial_neighbors;
    if UNBIASED && MIS == MIS_PAIRWISE {
        var accepted = 0u;
        for (var n = 0u; n < k; n++) {
            if neighbor(id.xy, g, key, n) != NO_PIXEL {
                accepted += 1u;
            }
        }
        var pw = pairwise_new(accepted);
        for (var n = 0u; n < k; n++) {
            let j = neighbor(id.xy, g, key, n);
            if j != NO_PIXEL {
                pairwise_neighbor(&pw, g, own, gbuffer_current[j], reservoirs_in[j], n + 1u, rng_f32(key, 2u * k + 1u + n), false);
            }
        }
        reservoirs_out[i] = pairwise_finish(pw, g, own, rng_f32(key, 2u * k));
        return;
    }
    var c = combine_new();
    combine_add(&c, g, own, 0u, rng_f32(key, 2u * k));
    for (var n = 0u; n < k; n++) {
        let j = neighbor(id.xy, g, key, n);
        if j != NO_PIXEL {
            combine_add(&c, g, reservoirs_in[j], n + 1u, rng_f32(key, 2u * k + 1u + n));
        }
    }
    if !UNBIASED {
        // Known only where the sample is the pixel's own light.
        reservoirs_out[i] = combine_biased(c, REUSE_VISIBILITY || sees(own, c.light));
        return;
    }
    var mis = Mis(0.0, 0.0, 0.0, false);
    if c.light != NO_LIGHT {
        mis_add(&mis, g, own, 0u, c, false, own);
        for (var n = 0u; n < k; n++) {
            let j = neighbor(id.xy, g, key, n);
            if j != NO_PIXEL {
                mis_add(&mis, gbuffer_current[j], reservoirs_in[j], n + 1u, c, false, own);
            }
        }
    }
    reservoirs_out[i] = mis_finish(mis, c);
}
