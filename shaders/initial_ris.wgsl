// Pass `initial_ris` (Bitterli et al. 2020, sec. 2-3, Alg. 1-3): streaming RIS over
// `candidates` lights drawn by the light sampler (a uniform point on a triangle); target
// p_hat = unshadowed luminance.
// Presampled lights (Wyman and Panteleev 2021, sec. 4.1): each 8 x 8 block of pixels
// draws uniformly from one light tile, whose entries are drawn by power.
// Twin: restir_cpu::initial_ris.

// With at most POINT_TARGET_TABLE lights, all of them points (the `POINT_TARGETS`
// override), a candidate's weight depends only on its light (`point_ris`). Module scope:
// zeroed once per invocation, not per use.
var<private> point_counts: array<u32, POINT_TARGET_TABLE>;

// Streaming RIS over M point-light candidates, grouped by light: the candidates are
// counted per light, then RIS selects among the lights with weights
// n_l p_hat_l / (M p_src(l)). The same estimator, each light exactly as likely as among
// the candidates (n_l w_l / w_sum), with one trial per light (draw 3 l + 2) instead of one
// per candidate (the seed scene draws 32 candidates from 7 lights; a trial is a division
// and a hash or more) and every light's target computed once. Candidate c's light is
// drawn as in the general loop.
// With `POINT_TARGETS_EXACT` no candidates are drawn: light l's weight is p_hat_l, so that it is
// selected with probability p_hat_l / sum p_hat and W = sum p_hat / p_hat_y is 1 / that,
// the limit of infinitely many candidates (M stays the confidence). Every target is
// computed already; the counted draw's error was 12-15% higher on the seed scene.
fn point_ris(g: GBufferEntry, key: u32) -> Reservoir {
    let m = f32(frame.candidates);
    if POINT_TARGETS == POINT_TARGETS_COUNTED {
        for (var c = 0u; c < frame.candidates; c++) {
            point_counts[sample_light(rng_u32(key, 3u * c), rng_u32(key, 3u * c + 1u))] += 1u;
        }
    }
    var w_sum = 0.0;
    var y = NO_LIGHT;
    var p_sel = 0.0;
    for (var l = 0u; l < frame.light_count; l++) {
        let ph = luminance(unshadowed(g, lights_at(l), 0u));
        var w = ph;
        if POINT_TARGETS == POINT_TARGETS_COUNTED {
            w = f32(point_counts[l]) * (ph / (m * light_pmf(l)));
        }
        let before = w_sum;
        w_sum += w;
        if w > 0.0 && replaces(w, before, w_sum, key, 3u * l + 2u) {
            y = l;
            p_sel = ph;
        }
    }
    var big_w = 0.0;
    if y != NO_LIGHT {
        big_w = w_sum / p_sel;
    }
    return Reservoir(y, 0u, big_w, m, 0u);
}

// Lights 0 to FEW_LIGHTS - 1, read once a pixel where the frame has at most
// FEW_LIGHTS_MAX lights (the `FEW_LIGHTS` override, their count; 0: more): lavapipe
// loads a texel a lane at a time, and 32 candidates' four texels each were 31% of the
// Cornell box's pass. A candidate takes its light from these by selection.
struct FewLights {
    l0: Light,
    l1: Light,
    l2: Light,
}

fn few_lights() -> FewLights {
    var f: FewLights;
    if FEW_LIGHTS > 0u {
        f.l0 = lights_at(0u);
    }
    if FEW_LIGHTS > 1u {
        f.l1 = lights_at(1u);
    }
    if FEW_LIGHTS > 2u {
        f.l2 = lights_at(2u);
    }
    return f;
}

// Light l, from `few` where the frame has few lights, else from the list.
fn candidate_light(few: FewLights, l: u32) -> Light {
    if FEW_LIGHTS == 0u {
        return lights_at(l);
    }
    var light = few.l0;
    if FEW_LIGHTS > 1u && l == 1u {
        light = few.l1;
    }
    if FEW_LIGHTS > 2u && l == 2u {
        light = few.l2;
    }
    return light;
}

@compute @workgroup_size(ACTIVE_WORKGROUP)
fn main(@builtin(global_invocation_id) slot: vec3<u32>) {
    load_frame();
    let p = active_pixel(slot);
    if p.valid {
        initial_ris_pixel(p.id);
    }
}

fn initial_ris_pixel(id: vec3<u32>) {
    if id.x >= frame.width || id.y >= frame.height {
        return;
    }
    let i = id.y * frame.width + id.x;
    let g = gbuffer_current_at(i);
    if g.hit == 0u || frame.light_count == 0u {
        reservoirs_out[i] = Reservoir(NO_LIGHT, 0u, 0.0, 0.0, 0u);
        return;
    }
    let key = rng_key(id.x, id.y, frame.frame, PASS_ID_INITIAL_RIS, frame.seed);
    if POINT_TARGETS != 0u {
        reservoirs_out[i] = point_ris(g, key);
        return;
    }
    // The first entry of this block's light tile, when lights are presampled.
    var tile = 0u;
    if LIGHT_SAMPLER == LIGHT_SAMPLER_PRESAMPLED {
        let block = rng_key(id.x / LIGHT_TILE_BLOCK, id.y / LIGHT_TILE_BLOCK, frame.frame, PASS_ID_LIGHT_TILE, frame.seed);
        tile = (rng_u32(block, 0u) % LIGHT_TILE_COUNT) * LIGHT_TILE_SIZE;
    }
    // The light tree's tiles: this pixel's block's own.
    if LIGHT_SAMPLER == LIGHT_SAMPLER_TREE {
        let b = (id.y / frame.tile_block) * frame.tile_blocks_x + id.x / frame.tile_block;
        tile = b * frame.tile_entries;
    }
    let m = f32(frame.candidates);
    // Weights are summed in blocks of RIS_BLOCK, each block sum added to a total: one f32
    // running sum would swallow the weights of later candidates at large M.
    var w_total = 0.0;
    var w_block = 0.0;
    var w_sum = 0.0;
    var y = Sample(NO_LIGHT, 0u);
    var p_sel = 0.0;
    let few = few_lights();
    for (var c = 0u; c < frame.candidates; c++) {
        var x: Sample;
        // w_i = p_hat / (M p_src), kept with probability w_i / w_sum exactly.
        var w: f32;
        var ph: f32;
        if LIGHT_SAMPLER == LIGHT_SAMPLER_PRESAMPLED || LIGHT_SAMPLER == LIGHT_SAMPLER_TREE {
            // The entry's light, point and pmf, and the light itself from the light list
            // (texels, as the other samplers read it), not the entry's copy: lavapipe
            // loads a storage buffer at divergent indices lane by lane, a word at a time,
            // so the whole 16-word entry cost presampled RIS 3-4x the power sampler's.
            // Presampled entries are drawn by power, the pmf the light carries; a tree
            // entry's pmf is its own. A tree tile's entry is picked without an integer
            // division (lavapipe divides lane by lane: a tenth of many_emitters' pass).
            var j = tile + rng_u32(key, 3u * c) % LIGHT_TILE_SIZE;
            if LIGHT_SAMPLER == LIGHT_SAMPLER_TREE {
                let r = rng_u32(key, 3u * c);
                j = tile + remainder_by(r, frame.tile_entries, frame.tile_magic, frame.tile_shift);
            }
            let light = lights_at(light_tiles[j].index);
            x = Sample(light_tiles[j].index, light_tiles[j].uv);
            var pmf = light.pmf;
            if LIGHT_SAMPLER == LIGHT_SAMPLER_TREE {
                pmf = light_tiles[j].pmf;
            }
            ph = luminance(unshadowed(g, light, x.uv));
            w = ph / (m * source_pdf(light, pmf));
        } else {
            let l = sample_light(rng_u32(key, 3u * c), rng_u32(key, 3u * c + 1u));
            let light = candidate_light(few, l);
            // A triangle's point from draws past the candidates' (point lights draw none).
            x = Sample(l, sample_point(light, rng_u32(key, 3u * frame.candidates + c)));
            ph = luminance(unshadowed(g, light, x.uv));
            w = ph / (m * source_pdf(light, light_pmf(l)));
        }
        let before = w_sum;
        w_block += w;
        w_sum = w_total + w_block;
        if w > 0.0 && replaces(w, before, w_sum, key, 3u * c + 2u) {
            y = x;
            p_sel = ph;
        }
        if (c & (RIS_BLOCK - 1u)) == RIS_BLOCK - 1u {
            w_total = w_sum;
            w_block = 0.0;
        }
    }
    var big_w = 0.0;
    if y.light != NO_LIGHT {
        big_w = w_sum / p_sel;
    }
    reservoirs_out[i] = Reservoir(y.light, y.uv, big_w, f32(frame.candidates), 0u);
}
