// Combining reservoirs (docs/design.md section 3; Bitterli et al. 2020, sec. 4, Alg. 4-6),
// written once for temporal and spatial reuse. Twin: crates/cpu/src/reuse.rs.

// Streaming combination of reservoirs at pixel q (docs/design.md section 3, step 1).
struct Combine {
    w_sum: f32,
    m_sum: f32,
    y: Sample,
    source: u32,
    p_sel: f32,
    // The receiver's random key: draw i of it decides candidate i's selection.
    key: u32,
}

fn combine_new(key: u32) -> Combine {
    return Combine(0.0, 0.0, Sample(NO_LIGHT, 0u), 0u, 0.0, key);
}

// Adds reservoir `index` (0: the pixel's own). With reuse visibility the weight uses the
// shadowed target; the pixel's own reservoir needs no ray, since every reservoir with
// W > 0 then holds a sample its own surface sees.
fn combine_add(c: ptr<function, Combine>, gq: GBufferEntry, r: Reservoir, index: u32, draw: u32) {
    (*c).m_sum += r.m;
    if r.light == NO_LIGHT {
        return;
    }
    let ph = target_fn(gq, sample_of(r));
    var w = ph * r.w * r.m;
    if REUSE_VISIBILITY && index != 0u && w > 0.0 && occluded(gq, sample_of(r)) {
        w = 0.0;
    }
    combine_stream(c, sample_of(r), w, ph, index, draw);
}

// Streaming weighted reservoir sampling of one candidate, kept with probability
// w / w_sum exactly.
fn combine_stream(c: ptr<function, Combine>, y: Sample, w: f32, p: f32, index: u32, draw: u32) {
    let before = (*c).w_sum;
    (*c).w_sum += w;
    if w > 0.0 && replaces(w, before, (*c).w_sum, (*c).key, draw) {
        (*c).y = y;
        (*c).source = index;
        (*c).p_sel = p;
    }
}

// Biased 1/M weight (step 2); `visible`: the pixel is known to see the selected sample.
fn combine_biased(c: Combine, visible: bool) -> Reservoir {
    var w = 0.0;
    if c.y.light != NO_LIGHT {
        w = c.w_sum / (c.m_sum * c.p_sel);
    }
    return Reservoir(c.y.light, c.y.uv, w, c.m_sum, select(0u, 1u, visible));
}

// Whether reservoir r is known to see sample y from its surface, so that a pixel sharing
// that surface, or holding that same sample, needs no shadow ray for it.
fn sees(r: Reservoir, y: Sample) -> bool {
    return r.visible == 1u && holds(r, y);
}

// The visibility-aware MIS sums of step 3.
struct MisSum {
    z: f32,
    denom: f32,
    p_from: f32,
    canonical_sees: bool,
}

// Adds source `index` (its reservoir's M is `m`) at target p = p'_index(y): 0 where its
// shadow ray to the selected sample hit.
fn mis_sum_add(acc: ptr<function, MisSum>, m: f32, p: f32, index: u32, c: Combine) {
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

// Adds source `index` (surface src, reservoir r) unless it must first trace a shadow ray
// to the selected sample: then returns true, and `trace_sources` adds it after the ray. In
// unbiased mode every reservoir with W > 0 holds a sample its own surface sees (the
// visibility pass, this combination and shading keep that invariant), so a source that
// holds the selected sample (the one it came from, at least) needs no ray. The target is
// computed once either way.
fn mis_sum_add_unless_ray(acc: ptr<function, MisSum>, src: GBufferEntry, r: Reservoir, index: u32,
                      c: Combine, has_unchanged: bool, unchanged_res: Reservoir) -> bool {
    // With reuse visibility the selected sample is also known to be visible at the pixel
    // itself (index 0). `unchanged_res` is the reservoir of a source with a bitwise identical
    // surface (temporal reuse under a still camera): what it holds, this surface sees too,
    // where nothing that moved is in the way (`visibility_unchanged`, a hook of the pass).
    let known = holds(r, c.y) || (REUSE_VISIBILITY && index == 0u)
        || (has_unchanged && holds(unchanged_res, c.y) && visibility_unchanged(src, c.y));
    let p = source_target(src, index, c.y);
    if !known && p > 0.0 {
        return true;
    }
    mis_sum_add(acc, r.m, p, index, c);
    return false;
}

fn mis_sum_finish(acc: MisSum, c: Combine) -> Reservoir {
    var w = 0.0;
    if c.y.light != NO_LIGHT && acc.canonical_sees {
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
    return Reservoir(c.y.light, c.y.uv, w, c.m_sum, 1u);
}

// Light `light` (an index into this frame's list) as source n's frame saw it, and whether
// it existed then. The pass that includes this file defines
// `fn source_light(n: u32, light: u32) -> SourceLight` beside `reuse_source`.
struct SourceLight {
    present: bool,
    light: Light,
    // The source is the previous frame's: its shadow rays see the previous geometry.
    previous: bool,
    // The light's index in the source's frame's list (the previous frame's: translated).
    index: u32,
}

// p_i(y): source n's target at its surface src, in the source's own frame (a sample is a
// light and a point of it, which moves with it: no Jacobian, docs/estimators.md).
fn source_target(src: GBufferEntry, n: u32, y: Sample) -> f32 {
    let sl = source_light(n, y.light);
    if !sl.present {
        return 0.0;
    }
    return luminance(unshadowed(src, sl.light, y.uv));
}

// A set of up to 128 bits: which of a combination's shadow rays are needed, and which hit.
fn bits_set(b: ptr<function, vec4<u32>>, i: u32) {
    (*b)[i >> 5u] |= 1u << (i & 31u);
}

fn bits_clear(b: ptr<function, vec4<u32>>, i: u32) {
    (*b)[i >> 5u] &= ~(1u << (i & 31u));
}

fn bits_get(b: vec4<u32>, i: u32) -> bool {
    return (b[i >> 5u] & (1u << (i & 31u))) != 0u;
}

// The lowest set bit, or 128 for none.
fn bits_first(b: vec4<u32>) -> u32 {
    for (var w = 0u; w < 4u; w++) {
        if b[w] != 0u {
            return 32u * w + firstTrailingBit(b[w]);
        }
    }
    return 128u;
}

// The shadow rays of a combination are listed first and traced afterwards, one after
// another per thread: lavapipe runs 8 threads in lockstep, and with the ray inside the
// loop over sources the group traced at every source where any thread needed one (the
// spatial pass is 3-10% faster so; docs/design.md section 3). Traces the rays `need`
// names (bit n: from source n's surface to sample y as source n's frame saw it) and adds
// each of those sources to the MIS sums, at target 0 where its ray hit, in the order of
// n: adding it right after its ray lists the source once for both.
fn trace_sources(acc: ptr<function, MisSum>, q: Receiver, need: vec4<u32>, c: Combine) {
    var left = need;
    loop {
        let n = bits_first(left);
        // Source 0 (the pixel) joins first: where it does not see y, W is 0 whatever the
        // other sources add, so their rays would change nothing.
        if n == 128u || (n > 0u && !(*acc).canonical_sees) {
            break;
        }
        bits_clear(&left, n);
        let s = source_of(q, n);
        let sl = source_light(n, c.y.light);
        var p = 0.0;
        if !source_occluded(s.pixel, s.prev_pixel, s.g, sl, c.y) {
            p = source_target(s.g, n, c.y);
        }
        mis_sum_add(acc, s.r.m, p, n, c);
    }
}

// Bitwise equal position and normal: every shadow ray from one is the other's too.
fn same_surface(a: GBufferEntry, b: GBufferEntry) -> bool {
    return all(bitcast<vec3<u32>>(a.position) == bitcast<vec3<u32>>(b.position))
        && all(bitcast<vec3<u32>>(a.normal) == bitcast<vec3<u32>>(b.normal));
}

// Every field bitwise equal (the entry's words): every target at one is the other's.
fn same_entry(a: GBufferEntry, b: GBufferEntry) -> bool {
    return same_surface(a, b) && all(bitcast<vec3<u32>>(a.albedo) == bitcast<vec3<u32>>(b.albedo))
        && all(bitcast<vec3<u32>>(a.view) == bitcast<vec3<u32>>(b.view))
        && bitcast<u32>(a.depth) == bitcast<u32>(b.depth) && a.hit == b.hit && a.object == b.object
        && a.gloss == b.gloss;
}

// Whether reservoir r holds sample y (the same light and point) with W > 0, so that its
// surface sees it (the unbiased invariant).
fn holds(r: Reservoir, y: Sample) -> bool {
    return same_sample(sample_of(r), y) && r.w > 0.0;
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
    unchanged: bool,
    // The pixel whose surface this frame's `g` is, or NO_PIXEL (the previous frame's).
    pixel: u32,
    // The previous frame's pixel whose surface `g` is (temporal reuse's source), or NO_PIXEL.
    prev_pixel: u32,
}

// `occluded_at` from source surface g (this frame's pixel `pixel`, or the previous frame's
// `prev_pixel`) to sample y of light `sl`: a ray from the receiver's surface from its word
// (`receiver_word`, added to where traced) in a pass that records them; a ray from the
// previous frame's surface from that frame's `point_visibility` word where it holds the
// answer (`previous_words`). That frame's
// pass `visibility` (or, with `keep_words`, an earlier still frame's, of the same surface)
// traced the same segment in the same geometry (the surface's G-buffer entry, the light
// where it was then, that frame's tree), so the answer is the ray's.
fn source_occluded(pixel: u32, prev_pixel: u32, g: GBufferEntry, sl: SourceLight, y: Sample) -> bool {
    let w = word_known(pixel, prev_pixel, sl, y);
    if w.x != 0u {
        return w.x == 2u;
    }
    let blocked = occluded_from(g, light_point(sl.light, y.uv), sl.previous);
    if w.y != 0u {
        receiver_word |= w.y | select(w.y << 16u, 0u, blocked);
    }
    return blocked;
}

// `source_occluded`'s answer from a word (x: 1 visible, 2 blocked), or x = 0: the ray is
// traced, at one call for every path (lavapipe runs a call's traversal wherever one of 8
// lockstep threads takes it), and y, where not 0, is the receiver's word's bit for it.
fn word_known(pixel: u32, prev_pixel: u32, sl: SourceLight, y: Sample) -> vec2<u32> {
    if POINT_TARGETS != 0u && sl.previous && prev_pixel != NO_PIXEL && frame.previous_words == 1u
        && sl.index < POINT_TARGET_TABLE {
        let known = word_answer(previous_word(prev_pixel), 1u << sl.index);
        if known != 0u {
            return vec2<u32>(known, 0u);
        }
    }
    if POINT_TARGETS != 0u && records_words() && pixel == receiver_pixel && !sl.previous
        && sl.index < POINT_TARGET_TABLE {
        let record = 1u << sl.index;
        return vec2<u32>(word_answer(receiver_word, record), record);
    }
    if POINT_TARGETS != 0u && !sl.previous && pixel != NO_PIXEL && y.light < POINT_TARGET_TABLE {
        // `occluded_at`'s word.
        return vec2<u32>(word_answer(point_visibility[pixel], 1u << y.light), 0u);
    }
    return vec2<u32>(0u);
}

// The receiver's `point_visibility` word while a pass that records its rays' answers
// (`records_words`: temporal reuse, whose `main` reads it before and writes it after where
// a ray from the receiver's surface to a point light added to it) combines its sources,
// so that the passes after it and the next frame (`previous_words`) read the answer. A
// thread writes its own pixel's word alone, and temporal reuse reads no other pixel's this
// frame: no thread order matters. (Spatial reuse reads its neighbours' words, so it
// records none.) The unbiased modes' rays go through `source_occluded`; the biased modes'
// (`combine_add` with reuse visibility) neither read nor add to it.
var<private> receiver_pixel: u32;
var<private> receiver_word: u32;

// The pixel that receives the combination.
struct Receiver {
    pixel: vec2<u32>,
    g: GBufferEntry,
    key: u32,
    own: Reservoir,
    // Source 1, listed once by `reuse` (`source_of`).
    first: Source,
}

// Source n of the combination: the first reused one as `reuse` listed it, the others
// listed again at each use. The first is the temporal pass's only one, whose listing
// reads an object's motion, a G-buffer entry, a stored reservoir and a light link, and
// lavapipe reads a storage buffer a lane and a word at a time.
fn source_of(q: Receiver, n: u32) -> Source {
    if n == 1u {
        return q.first;
    }
    return reuse_source(q, n);
}

// Combines sources 0..count at receiver q, for every MIS mode. The pass that includes
// this file lists its sources with `fn reuse_source(q: Receiver, n: u32) -> Source`:
// n = 0 is the pixel's own (canonical) reservoir, 1..count the reused ones. Past the
// first (kept in `q.first`) it is called again rather than kept in a per-thread array
// (which lavapipe zeroes per invocation).
// The pass's `fn unchanged_sources_only() -> bool` says that every valid source is unchanged and whose
// visibility is unchanged: then no source needs a ray, and the tracing is compiled out.
fn reuse(receiver: Receiver, count: u32) -> Reservoir {
    var q = receiver;
    let own = reuse_source(q, 0u);
    if count > 1u {
        q.first = reuse_source(q, 1u);
    }
    if UNBIASED && MIS == MIS_PAIRWISE {
        // The valid neighbours are counted in the loop that lists their rays.
        var k = 0u;
        var need = vec4<u32>(0u);
        for (var n = 1u; n < count; n++) {
            let s = source_of(q, n);
            if s.valid {
                k += 1u;
                pairwise_needs_rays(&need, q.g, own.r, s.g, s.r, n, s.unchanged);
            }
        }
        var blocked = vec4<u32>(0u);
        if !unchanged_sources_only() {
            blocked = trace_pairs(q, need, own.r);
        }
        var pw = pairwise_new(k, q.key, q.g, own.r);
        for (var n = 1u; n < count; n++) {
            let s = source_of(q, n);
            if s.valid {
                pairwise_neighbor(&pw, q.g, own.r, s.g, s.r, n, s.draw, blocked);
            }
        }
        return pairwise_finish(pw, own.r, own.draw);
    }
    var c = combine_new(q.key);
    combine_add(&c, q.g, own.r, 0u, own.draw);
    // A source on the receiver's own surface (temporal reuse under a still camera).
    var has_unchanged = false;
    var unchanged_res = own.r;
    for (var n = 1u; n < count; n++) {
        let s = source_of(q, n);
        if s.valid {
            combine_add(&c, q.g, s.r, n, s.draw);
            if s.unchanged {
                has_unchanged = true;
                unchanged_res = s.r;
            }
        }
    }
    if !UNBIASED {
        // Known where the sample is the pixel's own light, or comes from its unchanged surface
        // that saw it.
        let known = REUSE_VISIBILITY || sees(own.r, c.y)
            || (has_unchanged && sees(unchanged_res, c.y) && visibility_unchanged(q.g, c.y));
        return combine_biased(c, known);
    }
    var mis = MisSum(0.0, 0.0, 0.0, false);
    if c.y.light != NO_LIGHT {
        // Sources that need no shadow ray join the sums now; those that need one after
        // the trace, at target 0 where it hit.
        var need = vec4<u32>(0u);
        if mis_sum_add_unless_ray(&mis, q.g, own.r, 0u, c, has_unchanged, unchanged_res) {
            bits_set(&need, 0u);
        }
        for (var n = 1u; n < count; n++) {
            let s = source_of(q, n);
            if s.valid && mis_sum_add_unless_ray(&mis, s.g, s.r, n, c, s.unchanged, own.r) {
                bits_set(&need, n);
            }
        }
        if !unchanged_sources_only() {
            trace_sources(&mis, q, need, c);
        }
    }
    return mis_sum_finish(mis, c);
}

// The whole of a reuse pass at one thread: the pixel (one that sees geometry: the passes
// run over `gbuffer`'s list) combines `count` sources with the random numbers of `pass_id`.
fn reuse_pixel(id: vec3<u32>, pass_id: u32, count: u32) {
    if id.x >= frame.width || id.y >= frame.height {
        return;
    }
    let i = id.y * frame.width + id.x;
    let g = gbuffer_current_at(i);
    let own = reservoirs_in[i];
    let key = rng_key(id.x, id.y, frame.frame, pass_id, frame.seed);
    let none = Source(false, g, own, 0u, false, i, NO_PIXEL);
    reservoirs_out[i] = reuse(Receiver(id.xy, g, key, own, none), count);
}
