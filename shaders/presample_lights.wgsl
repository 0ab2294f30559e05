// Pass `presample_lights` (Wyman and Panteleev 2021, "Rearchitecting spatiotemporal
// resampling for production", sec. 4.1): once per frame, LIGHT_TILE_COUNT tiles of
// LIGHT_TILE_SIZE lights, each entry an independent draw by power (a uniform point on a
// triangle), copied whole with its point. RIS then reads a 64 KiB tile per 8 x 8 block instead of the scene's light list at random, which
// at a million lights misses every cache. Every candidate is still distributed by power.
// Twin: restir_cpu::presample_lights.

// The light tree's tiles (LIGHT_SAMPLER_TREE; ReGIR's idea, Boksansky et al. 2021, on
// screen blocks): block b's entries are independent draws down the light tree near the
// surface at the block's centre pixel, each with its pmf there; every pixel of the block
// draws its candidates from them, so each candidate has that pmf exactly. The weights
// never leave a light out (`tree_weight`), so RIS stays unbiased at every pixel.
fn tree_entry(k: u32, key: u32) -> LightPick {
    let b = k / frame.tile_entries;
    let half = frame.tile_block / 2u;
    let x = min((b % frame.tile_blocks_x) * frame.tile_block + half, frame.width - 1u);
    let y = min((b / frame.tile_blocks_x) * frame.tile_block + half, frame.height - 1u);
    let g = gbuffer_current_at(y * frame.width + x);
    return sample_tree(g.position, g.hit != 0u, rng_u32(key, 0u));
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    load_frame();
    let k = id.x;
    if k >= LIGHT_TILE_COUNT * LIGHT_TILE_SIZE || frame.light_count == 0u {
        return;
    }
    let key = rng_key(k, 0u, frame.frame, PASS_ID_PRESAMPLE_LIGHTS, frame.seed);
    if LIGHT_SAMPLER == LIGHT_SAMPLER_TREE {
        let blocks = frame.tile_blocks_x * ((frame.height + frame.tile_block - 1u) / frame.tile_block);
        if k >= blocks * frame.tile_entries {
            return;
        }
        let pick = tree_entry(k, key);
        var e = lights_at(pick.light);
        e.index = pick.light;
        e.pmf = pick.pmf;
        e.uv = sample_point(e, rng_u32(key, 2u));
        light_tiles[k] = e;
        return;
    }
    let l = sample_light(rng_u32(key, 0u), rng_u32(key, 1u));
    var e = lights_at(l);
    e.index = l;
    e.uv = sample_point(e, rng_u32(key, 2u));
    light_tiles[k] = e;
}
