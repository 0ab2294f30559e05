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

// With point lights alone (`POINT_TARGETS`: at most 16), a pixel's shadow ray to light l is
// one segment while nothing changes, so its answer is kept in the pixel's `point_visibility`
// word (bit l: known, bit 16 + l: visible) and not traced again: a still view of the seed
// scene traces a ray for a light the first time a pixel's sample is it. The word is added
// to where the renderer says it answers for this frame's surfaces (`keep_words`: this frame
// still, its lights the previous frame's, and the words that frame's), else started
// afresh, so that no answer outlives its surface. (The renderer copied them first into
// `point_visibility_previous` where temporal reuse reads them: `previous_words`.)
fn visibility_pixel(id: vec3<u32>) {
    if id.x >= frame.width || id.y >= frame.height {
        return;
    }
    let i = id.y * frame.width + id.x;
    let g = gbuffer_current_at(i);
    let r = reservoirs_out[i];
    let keep = frame.keep_words == 1u;
    var word = 0u;
    if keep {
        word = point_visibility[i];
    }
    let before = word;
    if g.hit != 0u && r.light != NO_LIGHT {
        if r.w > 0.0 && point_blocked(&word, g, sample_of(r)) {
            reservoirs_out[i].w = 0.0;
        }
        reservoirs_out[i].visible = 1u;
    }
    if POINT_TARGETS != 0u && (!keep || word != before) {
        point_visibility[i] = word;
    }
}

// Whether geometry blocks surface g from sample y: from `word` where it knows (point
// lights alone), else traced (and, with point lights alone, added to `word`).
fn point_blocked(word: ptr<function, u32>, g: GBufferEntry, y: Sample) -> bool {
    if POINT_TARGETS == 0u {
        return occluded(g, y);
    }
    let bit = 1u << y.light;
    if (*word & bit) == 0u {
        *word |= bit | select(bit << 16u, 0u, occluded(g, y));
    }
    return (*word & (bit << 16u)) == 0u;
}
