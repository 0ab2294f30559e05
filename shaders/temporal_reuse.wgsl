// Pass `temporal_reuse` (Bitterli et al. 2020, sec. 4.2, Alg. 4-6; the M cap of sec. 6):
// combine the pixel's reservoir with the previous frame's at the reprojected pixel
// (shared/reuse.wgsl, every MIS mode). Twin: restir_cpu::temporal_reuse.

// The previous frame's reservoir with its light index translated into this frame's list;
// a reservoir whose light is gone keeps its confidence M and holds nothing.
fn translated(r: Reservoir) -> Reservoir {
    var t = r;
    if t.light != NO_LIGHT {
        t.light = light_links[t.light].to_current;
        if t.light == NO_LIGHT {
            t.w = 0.0;
        }
    }
    return t;
}

// Source 1's targets are the previous frame's: its lights, through the translation.
fn source_light(n: u32, light: u32) -> SourceLight {
    if n == 0u {
        return SourceLight(true, lights_at(light), false, light);
    }
    let k = light_links[light].to_previous;
    if k == NO_LIGHT {
        return SourceLight(false, lights_previous_at(0), true, NO_LIGHT);
    }
    return SourceLight(true, lights_previous_at(k), true, k);
}

// Pixel `pixel`'s point-light visibility word in the previous frame (`source_occluded`).
fn previous_word(pixel: u32) -> u32 {
    return point_visibility_previous[pixel];
}

// The receiver's rays from its own surface add to its word (`receiver_word`), where it has
// rays at all (a still frame's pipeline has none).
fn records_words() -> bool {
    return !unchanged_sources_only();
}

// Where point x of an object with motion m was in the previous frame.
fn object_motion_apply(m: ObjectMotion, x: vec3<f32>) -> vec3<f32> {
    let h = vec4<f32>(x, 1.0);
    return vec3<f32>(dot(m.row0, h), dot(m.row1, h), dot(m.row2, h));
}

// Whether segment a-b meets box m widened by `margin` (slab test; a zero direction
// component is replaced by a tiny one so that no 0 * inf arises): it must never answer
// "misses" for a segment that meets the box.
fn segment_meets_box(a: vec3<f32>, b: vec3<f32>, m: MovedBox, margin: f32) -> bool {
    let d0 = b - a;
    let d = select(d0, vec3<f32>(1e-30), d0 == vec3<f32>(0.0));
    let inv = vec3<f32>(1.0) / d;
    let ta = (m.min - margin - a) * inv;
    let tb = (m.max + margin - a) * inv;
    let lo = min(ta, tb);
    let hi = max(ta, tb);
    let near = max(max(lo.x, lo.y), lo.z);
    let far = min(min(hi.x, hi.y), hi.z);
    return near <= far && far >= 0.0 && near <= 1.0;
}

// Whether this frame's visibility of sample y from surface g is the previous frame's: its
// light is where it was (corner and edges bitwise, so the point is too) and the segment,
// widened by twice the ray's offset, meets no object that moved. Then a reservoir of a
// surface unchanged (bitwise last frame's) that holds the sample tells this surface sees it.
// In a still frame (`STILL`: every light bitwise where it was, in the same place in the
// list, nothing moved) the answer is always yes, and said so: lavapipe would run the light
// reads and the loop over moved boxes below, masked, at every call.
fn visibility_unchanged(g: GBufferEntry, y: Sample) -> bool {
    if STILL {
        return true;
    }
    let k = light_links[y.light].to_previous;
    if k == NO_LIGHT {
        return false;
    }
    let l = lights_at(y.light);
    let was = lights_previous_at(k);
    if any(l.position != was.position) || any(l.edge1 != was.edge1) || any(l.edge2 != was.edge2) {
        return false;
    }
    let p = light_point(l, y.uv);
    let margin = 2.0 * ray_eps(g, p);
    for (var i = 0u; i < frame.moved_count; i++) {
        if segment_meets_box(g.position, p, moved[i], margin) {
            return false;
        }
    }
    return true;
}

// In a still frame (`STILL`: nothing moved, no permutation) the reprojected pixel's surface
// is the receiver's, bitwise; a source that is not (never seen) is rejected, so that every
// valid source is unchanged and no combination needs a shadow ray: the pipeline is built
// without them (lavapipe runs an untaken branch's rays, masked: 35% of this pass).
fn unchanged_sources_only() -> bool {
    return STILL;
}

// The temporal neighbour's offset: with `temporal_permutation` -1..1 in x and y from draw 2
// of the receiver's key, else none.
fn permutation(key: u32) -> vec2<i32> {
    if frame.temporal_permutation == 0u {
        return vec2<i32>(0);
    }
    let r = rng_u32(key, 2u);
    return vec2<i32>(i32(r % 3u) - 1, i32((r / 3u) % 3u) - 1);
}

// Source 0: the pixel's own reservoir; 1: the stored one at the reprojected pixel, its
// confidence capped at `temporal_cap` times the pixel's own.
fn reuse_source(q: Receiver, n: u32) -> Source {
    var s = Source(true, q.g, q.own, 0u, false, q.pixel.y * frame.width + q.pixel.x, NO_PIXEL);
    if n == 0u {
        return s;
    }
    s.valid = false;
    s.pixel = NO_PIXEL;
    s.draw = 1u;
    // Where the surface point was: moved back with its object (where one moved: lavapipe
    // reads the 12 words a lane at a time), seen by the previous camera.
    var was = q.g.position;
    if frame.objects_still == 0u {
        was = object_motion_apply(objects[q.g.object], q.g.position);
    }
    let pr = project(frame.prev_camera, frame.width, frame.height, was);
    let at = vec2<i32>(pr.xy) + permutation(q.key);
    let inside = all(at >= vec2<i32>(0)) && all(at < vec2<i32>(i32(frame.width), i32(frame.height)));
    if pr.w > 0.0 && inside {
        let j = u32(at.y) * frame.width + u32(at.x);
        let gp = gbuffer_previous_at(j);
        // A surface bitwise last frame's sees what it saw where nothing moved
        // (`visibility_unchanged`, asked per light).
        s.unchanged = same_surface(q.g, gp);
        if similar(q.g, gp, pr.z) && gp.object == q.g.object && (s.unchanged || !unchanged_sources_only()) {
            s.valid = true;
            s.g = gp;
            s.prev_pixel = j;
            s.r = translated(stored[j]);
            s.r.m = min(s.r.m, frame.temporal_cap * q.own.m);
        }
    }
    return s;
}

// Pairwise temporal reuse under motion traces its rays as one list a workgroup: each thread
// lists its (at most two) rays, and the workgroup's threads then trace the list side by
// side. Lavapipe runs eight threads in lockstep: traced where they were asked, a group
// traced whenever one of its threads needed a ray (0.5 a pixel on moving_camera). The
// answers, and so the images and ray counts, are the same (the twin traces in place).
fn queued_rays() -> bool {
    return UNBIASED && MIS == MIS_PAIRWISE && !STILL;
}

struct QueuedRay {
    o: vec3<f32>,
    tmax: f32,
    d: vec3<f32>,
    previous: u32,
}

var<workgroup> queue: array<QueuedRay, 2u * ACTIVE_WORKGROUP>;
var<workgroup> queue_blocked: array<u32, 2u * ACTIVE_WORKGROUP>;
var<workgroup> queue_length: atomic<u32>;

// A thread's combination between listing its rays and reading their answers: `reuse`'s
// pairwise part, its rays in `queue` (slot per ray bit 2 and 3, NO_SLOT: answered).
struct Listed {
    q: Receiver,
    own: Source,
    k: u32,
    blocked: vec4<u32>,
    slots: vec2<u32>,
    record: u32,
}
const NO_SLOT: u32 = 0xffffffffu;
var<private> listed: Listed;

// `reuse` and `trace_pairs` for one pixel up to the rays, which are queued.
fn list_rays(id: vec3<u32>) {
    let i = id.y * frame.width + id.x;
    let g = gbuffer_current_at(i);
    let own_r = reservoirs_in[i];
    let key = rng_key(id.x, id.y, frame.frame, PASS_ID_TEMPORAL, frame.seed);
    var q = Receiver(id.xy, g, key, own_r, Source(false, g, own_r, 0u, false, i, NO_PIXEL));
    let own = reuse_source(q, 0u);
    q.first = reuse_source(q, 1u);
    var need = vec4<u32>(0u);
    var k = 0u;
    if q.first.valid {
        k = 1u;
        pairwise_needs_rays(&need, q.g, own.r, q.first.g, q.first.r, 1u, q.first.unchanged);
    }
    listed = Listed(q, own, k, vec4<u32>(0u), vec2<u32>(NO_SLOT), 0u);
    for (var b = 2u; b < 4u; b++) {
        if bits_get(need, b) {
            queue_ray(b);
        }
    }
}

// Ray bit b of the listed combination (`trace_pairs`' order): answered from a word, or
// queued.
fn queue_ray(b: u32) {
    let s = listed.q.first;
    var g = listed.q.g;
    var pixel = listed.q.pixel.y * frame.width + listed.q.pixel.x;
    var prev_pixel = NO_PIXEL;
    var y = sample_of(s.r);
    var sl = source_light(0u, y.light);
    if b == 3u {
        g = s.g;
        pixel = s.pixel;
        prev_pixel = s.prev_pixel;
        y = sample_of(listed.own.r);
        sl = source_light(1u, y.light);
    }
    let w = word_known(pixel, prev_pixel, sl, y);
    if w.x == 2u {
        var blocked = listed.blocked;
        bits_set(&blocked, b);
        listed.blocked = blocked;
    }
    // `occluded_from`'s segment.
    let light_position = light_point(sl.light, y.uv);
    let o = g.position + g.normal * hit_eps(g);
    let to = light_position - o;
    let dist = length(to);
    let tmax = dist - ray_eps(g, light_position);
    if w.x != 0u {
        return;
    }
    if !(tmax > 0.0) {
        // Nothing to trace: visible, as `occluded_from` answers (and records it).
        if b == 2u && w.y != 0u {
            receiver_word |= w.y | (w.y << 16u);
        }
        return;
    }
    let at = atomicAdd(&queue_length, 1u);
    queue[at] = QueuedRay(o, tmax, to / dist, select(0u, 1u, sl.previous));
    if b == 2u {
        listed.slots.x = at;
        listed.record = w.y;
    } else {
        listed.slots.y = at;
    }
}

// The workgroup's queued rays, side by side.
fn trace_queue(local: u32) {
    let n = atomicLoad(&queue_length);
    for (var r = local; r < n; r += ACTIVE_WORKGROUP) {
        let ray = queue[r];
        let hit = trace(tree_of(ray.previous == 1u), ray.o, ray.d, ray.tmax, true);
        queue_blocked[r] = u32(hit.prim != NO_PRIM);
    }
}

// The listed combination finished with its rays' answers (`reuse`'s pairwise part).
fn finish_listed(i: u32) {
    let l = listed;
    var blocked = l.blocked;
    if l.slots.x != NO_SLOT {
        let hit = queue_blocked[l.slots.x] != 0u;
        if hit {
            bits_set(&blocked, 2u);
        }
        if l.record != 0u {
            receiver_word |= l.record | select(l.record << 16u, 0u, hit);
        }
    }
    if l.slots.y != NO_SLOT && queue_blocked[l.slots.y] != 0u {
        bits_set(&blocked, 3u);
    }
    var pw = pairwise_new(l.k, l.q.key, l.q.g, l.own.r);
    let s = l.q.first;
    if s.valid {
        pairwise_neighbor(&pw, l.q.g, l.own.r, s.g, s.r, 1u, s.draw, blocked);
    }
    reservoirs_out[i] = pairwise_finish(pw, l.own.r, l.own.draw);
}

@compute @workgroup_size(ACTIVE_WORKGROUP)
fn main(@builtin(global_invocation_id) slot: vec3<u32>, @builtin(workgroup_id) wg: vec3<u32>,
        @builtin(local_invocation_index) local: u32) {
    load_frame();
    let p = active_pixel(slot);
    let i = p.id.y * frame.width + p.id.x;
    // The receiver's word (`receiver_word`), where its rays may add to it.
    let records = POINT_TARGETS != 0u && records_words();
    var before = 0u;
    if p.valid {
        receiver_pixel = i;
        if records {
            receiver_word = point_visibility[i];
        }
        before = receiver_word;
    }
    if queued_rays() {
        if local == 0u {
            atomicStore(&queue_length, 0u);
        }
        workgroupBarrier();
        if p.valid {
            list_rays(p.id);
        }
        workgroupBarrier();
        trace_queue(local);
        workgroupBarrier();
        if p.valid {
            finish_listed(i);
        }
    } else if p.valid {
        reuse_pixel(p.id, PASS_ID_TEMPORAL, 2u);
    }
    if p.valid && records && receiver_word != before {
        point_visibility[i] = receiver_word;
    }
    count_rays(wg);
}
