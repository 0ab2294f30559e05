// Combining reservoirs (docs/design.md section 3; Bitterli et al. 2020, sec. 4, Alg. 4-6),
// written once for temporal and spatial reuse. Twin: crates/cpu/src/reuse.rs.

// Streaming combination of reservoirs at pixel q (docs/design.md section 3, step 1).
struct Combine {
    w_sum: f32,
    m_sum: f32,
    light: u32,
    source: u32,
    p_sel: f32,
    // The receiver's random key: draw i of it decides candidate i's selection.
    key: u32,
}

fn combine_new(key: u32) -> Combine {
    return Combine(0.0, 0.0, NO_LIGHT, 0u, 0.0, key);
}

// Adds reservoir `index` (0: the pixel's own). With reuse visibility the weight uses the
// shadowed target; the pixel's own reservoir needs no ray, since every reservoir with
// W > 0 then holds a sample its own surface sees.
fn combine_add(c: ptr<function, Combine>, gq: GBufferEntry, r: Reservoir, index: u32, draw: u32) {
    (*c).m_sum += r.m;
    if r.light == NO_LIGHT {
        return;
    }
    let ph = target_fn(gq, r.light);
    var w = ph * r.w * r.m;
    if REUSE_VISIBILITY && index != 0u && w > 0.0 && occluded(gq, r.light) {
        w = 0.0;
    }
    combine_stream(c, r.light, w, ph, index, draw);
}

// Streaming weighted reservoir sampling of one candidate, kept with probability
// w / w_sum exactly.
fn combine_stream(c: ptr<function, Combine>, light: u32, w: f32, p: f32, index: u32, draw: u32) {
    let before = (*c).w_sum;
    (*c).w_sum += w;
    if w > 0.0 && replaces(w, before, (*c).w_sum, (*c).key, draw) {
        (*c).light = light;
        (*c).source = index;
        (*c).p_sel = p;
    }
}

// Biased 1/M weight (step 2); `visible`: the pixel is known to see the selected sample.
fn combine_biased(c: Combine, visible: bool) -> Reservoir {
    var w = 0.0;
    if c.light != NO_LIGHT {
        w = c.w_sum / (c.m_sum * c.p_sel);
    }
    return Reservoir(c.light, w, c.m_sum, select(0u, 1u, visible));
}

// Whether reservoir r is known to see `light` from its surface, so that a pixel sharing
// that surface, or holding that same light, needs no shadow ray for it.
fn sees(r: Reservoir, light: u32) -> bool {
    return r.visible == 1u && holds(r, light);
}

// The visibility-aware MIS sums of step 3.
struct Mis {
    z: f32,
    denom: f32,
    p_from: f32,
    canonical_sees: bool,
}

// In unbiased mode every reservoir with W > 0 holds a sample its own surface sees (the
// visibility pass, this combination and shading keep that invariant), so a source that
// holds the selected light (the one it came from, at least) needs no shadow ray.
fn mis_add(acc: ptr<function, Mis>, src: GBufferEntry, r: Reservoir, index: u32, c: Combine,
           has_twin: bool, twin: Reservoir) {
    let m = r.m;
    // With reuse visibility the selected sample is also known to be visible at the pixel
    // itself (index 0). `twin` is the reservoir of a source with a bitwise identical
    // surface (temporal reuse under a still camera): what it holds, this surface sees too,
    // where nothing that moved is in the way (`visibility_unchanged`, a hook of the pass).
    let known = holds(r, c.light) || (REUSE_VISIBILITY && index == 0u)
        || (has_twin && holds(twin, c.light) && visibility_unchanged(src.position, c.light));
    let p = visible_target_if(src, index, c.light, !known);
    if p > 0.0 {
        (*acc).z += m;
        (*acc).denom += m * p;
    }
    if index == c.source {
        (*acc).p_from = p;
    }
    if index == 0u {
        (*acc).canonical_sees = p > 0.0;
    }
}

fn mis_finish(acc: Mis, c: Combine) -> Reservoir {
    var w = 0.0;
    if c.light != NO_LIGHT && acc.canonical_sees {
        if MIS == MIS_BALANCE {
            if acc.denom > 0.0 {
                // Two ratios of like quantities: w_sum * p_from overflowed f32 next to a
                // light touching the floor (touching_light.toml).
                w = (c.w_sum / c.p_sel) * (acc.p_from / acc.denom);
            }
        } else if acc.z > 0.0 {
            w = c.w_sum / (acc.z * c.p_sel);
        }
    }
    // Unbiased: W > 0 only where the pixel sees the sample (canonical_sees).
    return Reservoir(c.light, w, c.m_sum, 1u);
}

// Light `light` (an index into this frame's list) as source n's frame saw it, and whether
// it existed then. The pass that includes this file defines
// `fn source_light(n: u32, light: u32) -> SourceLight` beside `reuse_source`.
struct SourceLight {
    present: bool,
    light: PointLight,
    // The source is the previous frame's: its shadow rays see the previous geometry.
    previous: bool,
}

// p_i(y): source n's target at its surface src, in the source's own frame.
fn source_target(src: GBufferEntry, n: u32, light: u32) -> f32 {
    let sl = source_light(n, light);
    if !sl.present {
        return 0.0;
    }
    return luminance(unshadowed(src, sl.light));
}

// p'_i(y): source n's target with its own visibility, both in its own frame, where
// `trace` says that it is not known already.
fn visible_target_if(src: GBufferEntry, n: u32, light: u32, trace: bool) -> f32 {
    let sl = source_light(n, light);
    if !sl.present {
        return 0.0;
    }
    let p = luminance(unshadowed(src, sl.light));
    if p > 0.0 && trace && occluded_from(src, sl.light.position, sl.previous) {
        return 0.0;
    }
    return p;
}

// Bitwise equal position and normal: every shadow ray from one is the other's too.
fn same_surface(a: GBufferEntry, b: GBufferEntry) -> bool {
    return all(bitcast<vec3<u32>>(a.position) == bitcast<vec3<u32>>(b.position))
        && all(bitcast<vec3<u32>>(a.normal) == bitcast<vec3<u32>>(b.normal));
}

// Whether reservoir r holds `light` with W > 0, so that its surface sees it (the unbiased
// invariant; for point lights a sample is its light).
fn holds(r: Reservoir, light: u32) -> bool {
    return r.light == light && r.w > 0.0;
}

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

fn pairwise_neighbor(pw: ptr<function, Pairwise>, gq: GBufferEntry, own: Reservoir, gi: GBufferEntry,
                     ri: Reservoir, index: u32, draw: u32, same_surface: bool) {
    (*pw).c.m_sum += ri.m;
    let b_scale = own.m / (*pw).k;
    // On a bitwise identical surface each side sees what the other holds, where nothing
    // that moved is in the way.
    if ri.light != NO_LIGHT && ri.w > 0.0 {
        let twin_sees = same_surface && visibility_unchanged(gq.position, ri.light);
        let t = visible_target_if(gq, 0u, ri.light, !holds(own, ri.light) && !twin_sees);
        let a = ri.m * source_target(gi, index, ri.light);
        let w = pair_share(a, b_scale * t) / (*pw).k * t * ri.w;
        var c = (*pw).c;
        combine_stream(&c, ri.light, w, t, index, draw);
        (*pw).c = c;
    }
    if own.light != NO_LIGHT && own.w > 0.0 {
        let twin_sees = same_surface && visibility_unchanged(gq.position, own.light);
        let a = ri.m * visible_target_if(gi, index, own.light, !holds(ri, own.light) && !twin_sees);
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

// One reservoir offered to a combination, with the surface it was made at.
struct Source {
    // False for a rejected neighbour (off screen, dissimilar surface): not combined.
    valid: bool,
    g: GBufferEntry,
    r: Reservoir,
    // The draw of the receiver's key that decides whether its sample is selected.
    draw: u32,
    // Its surface is bitwise the receiver's: each sees what the other holds.
    twin: bool,
}

// The pixel that receives the combination.
struct Receiver {
    pixel: vec2<u32>,
    g: GBufferEntry,
    key: u32,
    own: Reservoir,
}

// Combines sources 0..count at receiver q, for every MIS mode. The pass that includes
// this file lists its sources with `fn reuse_source(q: Receiver, n: u32) -> Source`:
// n = 0 is the pixel's own (canonical) reservoir, 1..count the reused ones. It is called
// again rather than kept in a per-thread array (which lavapipe zeroes per invocation).
fn reuse(q: Receiver, count: u32) -> Reservoir {
    let own = reuse_source(q, 0u);
    if UNBIASED && MIS == MIS_PAIRWISE {
        var k = 0u;
        for (var n = 1u; n < count; n++) {
            if reuse_source(q, n).valid {
                k += 1u;
            }
        }
        var pw = pairwise_new(k, q.key);
        for (var n = 1u; n < count; n++) {
            let s = reuse_source(q, n);
            if s.valid {
                pairwise_neighbor(&pw, q.g, own.r, s.g, s.r, n, s.draw, s.twin);
            }
        }
        return pairwise_finish(pw, q.g, own.r, own.draw);
    }
    var c = combine_new(q.key);
    combine_add(&c, q.g, own.r, 0u, own.draw);
    // A source on the receiver's own surface (temporal reuse under a still camera).
    var has_twin = false;
    var twin = own.r;
    for (var n = 1u; n < count; n++) {
        let s = reuse_source(q, n);
        if s.valid {
            combine_add(&c, q.g, s.r, n, s.draw);
            if s.twin {
                has_twin = true;
                twin = s.r;
            }
        }
    }
    if !UNBIASED {
        // Known where the sample is the pixel's own light, or comes from its twin surface
        // that saw it.
        let known = REUSE_VISIBILITY || sees(own.r, c.light)
            || (has_twin && sees(twin, c.light) && visibility_unchanged(q.g.position, c.light));
        return combine_biased(c, known);
    }
    var mis = Mis(0.0, 0.0, 0.0, false);
    if c.light != NO_LIGHT {
        mis_add(&mis, q.g, own.r, 0u, c, has_twin, twin);
        for (var n = 1u; n < count; n++) {
            let s = reuse_source(q, n);
            if s.valid {
                mis_add(&mis, s.g, s.r, n, c, s.twin, own.r);
            }
        }
    }
    return mis_finish(mis, c);
}

// The whole of a reuse pass at one thread: a sky pixel keeps its reservoir, any other
// combines `count` sources with the random numbers of `pass_id`.
fn reuse_pixel(id: vec3<u32>, pass_id: u32, count: u32) {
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
    let key = rng_key(id.x, id.y, frame.frame, pass_id, frame.seed);
    reservoirs_out[i] = reuse(Receiver(id.xy, g, key, own), count);
}
