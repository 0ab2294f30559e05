// Pairwise MIS, the part of reuse.wgsl that its 400 lines could not hold. Twin:
// crates/cpu/src/reuse_pairwise.rs.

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

fn pairwise_new(k: u32, key: u32) -> Pairwise {
    return Pairwise(combine_new(key), f32(k), 0.0);
}

// Which of neighbour `index`'s two shadow rays are needed: bit 2 index (the receiver gq to
// the neighbour's light) and bit 2 index + 1 (the neighbour gi to the receiver's light).
fn pairwise_needs_rays(need: ptr<function, vec4<u32>>, gq: GBufferEntry, own: Reservoir,
                       gi: GBufferEntry, ri: Reservoir, index: u32, same_surface: bool) {
    // On a bitwise identical surface each side sees what the other holds, where nothing
    // that moved is in the way.
    if ri.light != NO_LIGHT && ri.w > 0.0 && !holds(own, ri.light)
        && !(same_surface && visibility_unchanged(gq.position, ri.light))
        && source_target(gq, 0u, ri.light) > 0.0 {
        bits_set(need, 2u * index);
    }
    if own.light != NO_LIGHT && own.w > 0.0 && !holds(ri, own.light)
        && !(same_surface && visibility_unchanged(gq.position, own.light))
        && source_target(gi, index, own.light) > 0.0 {
        bits_set(need, 2u * index + 1u);
    }
}

// Traces the rays `need` names (`pairwise_needs_rays`) and returns those that hit. (Sharing
// one answer between neighbours that hold the same light saved 16% of these rays and cost
// lavapipe 25% more time in finding them: not done.)
fn trace_pairs(q: Receiver, need: vec4<u32>, own: Reservoir) -> vec4<u32> {
    var left = need;
    var blocked = vec4<u32>(0u);
    loop {
        let b = bits_first(left);
        if b == 128u {
            break;
        }
        bits_clear(&left, b);
        let s = reuse_source(q, b >> 1u);
        var g = q.g;
        var sl = source_light(0u, s.r.light);
        if (b & 1u) == 1u {
            g = s.g;
            sl = source_light(b >> 1u, own.light);
        }
        if occluded_from(g, sl.light.position, sl.previous) {
            bits_set(&blocked, b);
        }
    }
    return blocked;
}

// Adds neighbour `index`; `blocked` holds its rays that hit (bits as `pairwise_needs_rays`).
fn pairwise_neighbor(pw: ptr<function, Pairwise>, gq: GBufferEntry, own: Reservoir, gi: GBufferEntry,
                     ri: Reservoir, index: u32, draw: u32, blocked: vec4<u32>) {
    (*pw).c.m_sum += ri.m;
    let b_scale = own.m / (*pw).k;
    if ri.light != NO_LIGHT && ri.w > 0.0 {
        let t = select(source_target(gq, 0u, ri.light), 0.0, bits_get(blocked, 2u * index));
        let a = ri.m * source_target(gi, index, ri.light);
        let w = pair_share(a, b_scale * t) / (*pw).k * t * ri.w;
        var c = (*pw).c;
        combine_stream(&c, ri.light, w, t, index, draw);
        (*pw).c = c;
    }
    if own.light != NO_LIGHT && own.w > 0.0 {
        let seen = select(source_target(gi, index, own.light), 0.0, bits_get(blocked, 2u * index + 1u));
        let a = ri.m * seen;
        let b = b_scale * target_fn(gq, own.light);
        (*pw).m_canonical += pair_share(b, a) / (*pw).k;
    }
}

fn pairwise_finish(pw: Pairwise, gq: GBufferEntry, own: Reservoir, draw: u32) -> Reservoir {
    var c = pw.c;
    var m_c = 1.0;
    if pw.k > 0.0 {
        m_c = pw.m_canonical;
    }
    c.m_sum += own.m;
    if own.light != NO_LIGHT && own.w > 0.0 {
        let t = target_fn(gq, own.light);
        combine_stream(&c, own.light, m_c * t * own.w, t, 0u, draw);
    }
    var w = 0.0;
    if c.light != NO_LIGHT {
        w = c.w_sum / c.p_sel;
    }
    // Selected with the shadowed target: W > 0 only where the pixel sees the sample.
    return Reservoir(c.light, w, c.m_sum, 1u);
}
