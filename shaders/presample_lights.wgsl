// Pass `presample_lights` (Wyman and Panteleev 2021, "Rearchitecting spatiotemporal
// resampling for production", sec. 4.1): once per frame, LIGHT_TILE_COUNT tiles of
// LIGHT_TILE_SIZE lights, each entry an independent draw by power (a uniform point on a
// triangle), copied whole with its point. RIS then reads a 64 KiB tile per 8 x 8 block instead of the scene's light list at random, which
// at a million lights misses every cache. Every candidate is still distributed by power.
// Twin: restir_cpu::presample_lights.

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let k = id.x;
    if k >= LIGHT_TILE_COUNT * LIGHT_TILE_SIZE || frame.light_count == 0u {
        return;
    }
    let key = rng_key(k, 0u, frame.frame, PASS_ID_PRESAMPLE_LIGHTS, frame.seed);
    let l = sample_light(rng_u32(key, 0u), rng_u32(key, 1u));
    var e = lights_at(l);
    e.index = l;
    e.uv = sample_point(e, rng_u32(key, 2u));
    light_tiles[k] = e;
}
