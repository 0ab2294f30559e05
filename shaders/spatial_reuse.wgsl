// Pass `spatial_reuse` (Bitterli et al. 2020, sec. 4.2-4.3, Alg. 4-6): combine with k
// neighbours drawn uniformly in a disk of radius R (shared/reuse.wgsl, every MIS mode).
// Run n times, ping-ponging the reservoir slots. Twin: restir_cpu::spatial_reuse.

fn neighbor_offset(key: u32, k: u32, radius: f32) -> vec2<i32> {
    let r = radius * sqrt(rng_f32(key, 2u * k));
    let theta = 2.0 * PI * rng_f32(key, 2u * k + 1u);
    return vec2<i32>(i32(floor(r * cos(theta) + 0.5)), i32(floor(r * sin(theta) + 0.5)));
}

// Source 0: the pixel's own reservoir; n >= 1: neighbour draw n - 1, valid when it lies
// on screen, is not the pixel itself and passes the similarity test.
// Every source is of this frame.
fn source_light(n: u32, light: u32) -> SourceLight {
    return SourceLight(true, lights_at(light), false, light);
}

// No spatial source is the previous frame's, so this hook is never asked.
fn previous_word(pixel: u32) -> u32 {
    return 0u;
}

// Neighbours read each other's words in this pass: none is written (`receiver_word`).
fn records_words() -> bool {
    return false;
}

// No spatial source is the receiver's unchanged surface, so this hook is never asked.
fn visibility_unchanged(g: GBufferEntry, y: Sample) -> bool {
    return false;
}

// Neighbours are other surfaces, which may need shadow rays.
fn unchanged_sources_only() -> bool {
    return false;
}

// k: the neighbours of a pixel whose reservoir is `own`, more for one without temporal
// history (M at most the candidate count: disoccluded, or the first frame).
fn neighbor_count(own: Reservoir) -> u32 {
    let fresh = own.m <= f32(frame.candidates);
    if fresh && frame.disocclusion_neighbors > frame.spatial_neighbors {
        return frame.disocclusion_neighbors;
    }
    return frame.spatial_neighbors;
}

fn reuse_source(q: Receiver, n: u32) -> Source {
    let i = q.pixel.y * frame.width + q.pixel.x;
    var s = Source(n == 0u, q.g, q.own, 2u * neighbor_count(q.own) + n, false, i, NO_PIXEL);
    if n == 0u {
        return s;
    }
    let off = neighbor_offset(q.key, n - 1u, frame.spatial_radius);
    let p = vec2<i32>(q.pixel) + off;
    if (off.x == 0 && off.y == 0) || p.x < 0 || p.y < 0 || p.x >= i32(frame.width) || p.y >= i32(frame.height) {
        return s;
    }
    let j = u32(p.y) * frame.width + u32(p.x);
    let gj = gbuffer_current_at(j);
    if similar(q.g, gj, q.g.depth) {
        s.valid = true;
        s.g = gj;
        s.r = reservoirs_in[j];
        s.pixel = j;
    }
    return s;
}

@compute @workgroup_size(ACTIVE_WORKGROUP)
fn main(@builtin(global_invocation_id) slot: vec3<u32>, @builtin(workgroup_id) wg: vec3<u32>) {
    load_frame();
    let p = active_pixel(slot);
    if p.valid {
        let own = reservoirs_in[p.id.y * frame.width + p.id.x];
        reuse_pixel(p.id, PASS_ID_SPATIAL + pass_params.iteration, neighbor_count(own) + 1u);
    }
    count_rays(wg);
}
