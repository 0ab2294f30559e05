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

@compute @workgroup_size(ACTIVE_WORKGROUP)
fn main(@builtin(global_invocation_id) slot: vec3<u32>, @builtin(workgroup_id) wg: vec3<u32>) {
    load_frame();
    let p = active_pixel(slot);
    if p.valid {
        // The receiver's word (`receiver_word`), where its rays may add to it.
        let i = p.id.y * frame.width + p.id.x;
        receiver_pixel = i;
        let records = POINT_TARGETS != 0u && records_words();
        if records {
            receiver_word = point_visibility[i];
        }
        let before = receiver_word;
        reuse_pixel(p.id, PASS_ID_TEMPORAL, 2u);
        if records && receiver_word != before {
            point_visibility[i] = receiver_word;
        }
    }
    count_rays(wg);
}
