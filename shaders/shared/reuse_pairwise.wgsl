// Pairwise MIS, the part of reuse.wgsl that its 400 lines could not hold. Twin:
// crates/cpu/src/reuse/pairwise.rs.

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
    // The receiver's target of its own sample, computed once for every neighbour and the
    // canonical sample (0 where it holds none).
    t_own: f32,
}

fn pairwise_new(k: u32, key: u32, gq: GBufferEntry, own: Reservoir) -> Pairwise {
    var t_own = 0.0;
    if own.light != NO_LIGHT && own.w > 0.0 {
        t_own = target_fn(gq, sample_of(own));
    }
    return Pairwise(combine_new(key), f32(k), 0.0, t_own);
}

// Whether source `index`'s targets are the receiver's: in a still frame whose lights are
// bitwise the previous frame's but for their pmf (`same_lights`), at a G-buffer entry
// bitwise the receiver's, p_index(y) = p_q(y) for every y, and is not computed again (the
// temporal pass in a still view: two target evaluations of five).
fn mirrors_receiver(gq: GBufferEntry, gi: GBufferEntry) -> bool {
    return frame.same_lights == 1u && same_entry(gq, gi);
}

// Which of neighbour `index`'s two shadow rays are needed: bit 2 index (the receiver gq to
// the neighbour's sample) and bit 2 index + 1 (the neighbour gi to the receiver's sample).
fn pairwise_needs_rays(need: ptr<function, vec4<u32>>, gq: GBufferEntry, own: Reservoir,
                       gi: GBufferEntry, ri: Reservoir, index: u32, same_surface: bool) {
    // On a bitwise identical surface each side sees what the other holds, where nothing
    // that moved is in the way.
    if ri.light != NO_LIGHT && ri.w > 0.0 && !holds(own, sample_of(ri))
        && !(same_surface && visibility_unchanged(gq, sample_of(ri)))
        && source_target(gq, 0u, sample_of(ri)) > 0.0 {
        bits_set(need, 2u * index);
    }
    if own.light != NO_LIGHT && own.w > 0.0 && !holds(ri, sample_of(own))
        && !(same_surface && visibility_unchanged(gq, sample_of(own)))
        && source_target(gi, index, sample_of(own)) > 0.0 {
        bits_set(need, 2u * index + 1u);
    }
}

// Traces the rays `need` names (`pairwise_needs_rays`) and returns those that hit. From the
// pixel to a point light the ray is the same whichever neighbour holds the light: traced
// once a light (a bit for each of lights 0-31 asked and hit).
fn trace_pairs(q: Receiver, need: vec4<u32>, own: Reservoir) -> vec4<u32> {
    var left = need;
    var blocked = vec4<u32>(0u);
    var asked = 0u;
    var hit = 0u;
    loop {
        let b = bits_first(left);
        if b == 128u {
            break;
        }
        bits_clear(&left, b);
        let s = source_of(q, b >> 1u);
        var g = q.g;
        var pixel = q.pixel.y * frame.width + q.pixel.x;
        var prev_pixel = NO_PIXEL;
        var y = sample_of(s.r);
        var sl = source_light(0u, y.light);
        if (b & 1u) == 1u {
            g = s.g;
            pixel = s.pixel;
            prev_pixel = s.prev_pixel;
            y = sample_of(own);
            sl = source_light(b >> 1u, y.light);
        }
        var bit = 0u;
        if (b & 1u) == 0u && sl.light.area == 0.0 && y.light < 32u {
            bit = 1u << y.light;
        }
        var occluded = (hit & bit) != 0u;
        if (asked & bit) == 0u {
            occluded = source_occluded(pixel, prev_pixel, g, sl, y);
        }
        asked |= bit;
        if occluded {
            hit |= bit;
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
    let mirror = mirrors_receiver(gq, gi);
    if ri.light != NO_LIGHT && ri.w > 0.0 {
        let t_q = source_target(gq, 0u, sample_of(ri));
        let t = select(t_q, 0.0, bits_get(blocked, 2u * index));
        var p_i = t_q;
        if !mirror {
            p_i = source_target(gi, index, sample_of(ri));
        }
        let a = ri.m * p_i;
        let w = pair_share(a, b_scale * t) / (*pw).k * t * ri.w;
        var c = (*pw).c;
        combine_stream(&c, sample_of(ri), w, t, index, draw);
        (*pw).c = c;
    }
    if own.light != NO_LIGHT && own.w > 0.0 {
        var p_i = (*pw).t_own;
        if !mirror {
            p_i = source_target(gi, index, sample_of(own));
        }
        let seen = select(p_i, 0.0, bits_get(blocked, 2u * index + 1u));
        let a = ri.m * seen;
        let b = b_scale * (*pw).t_own;
        (*pw).m_canonical += pair_share(b, a) / (*pw).k;
    }
}

fn pairwise_finish(pw: Pairwise, own: Reservoir, draw: u32) -> Reservoir {
    var c = pw.c;
    var m_c = 1.0;
    if pw.k > 0.0 {
        m_c = pw.m_canonical;
    }
    c.m_sum += own.m;
    if own.light != NO_LIGHT && own.w > 0.0 {
        let t = pw.t_own;
        combine_stream(&c, sample_of(own), m_c * t * own.w, t, 0u, draw);
    }
    var w = 0.0;
    if c.y.light != NO_LIGHT {
        w = c.w_sum / c.p_sel;
    }
    // Selected with the shadowed target: W > 0 only where the pixel sees the sample.
    return Reservoir(c.y.light, c.y.uv, w, c.m_sum, 1u);
}
