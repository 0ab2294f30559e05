//! Pass `initial_ris` (Bitterli et al. 2020, sec. 2-3, Alg. 1-3). Twin of
//! `shaders/initial_ris.wgsl`.

use crate::geometry::*;
use crate::lights::{light_pmf, sample_point, source_pdf, LightDraw};
use crate::pixel;
use rayon::prelude::*;
use restir_frame::rng::*;
use restir_frame::*;
use restir_scene::Scene;

/// Bitterli et al. 2020, sec. 2-3 (Alg. 1-3): streaming RIS over `candidates` lights
/// drawn by the light sampler (a uniform point on a triangle), target p_hat = unshadowed
/// luminance.
pub fn initial_ris(
    scene: &Scene,
    u: &FrameUniforms,
    gbuf: &[GBufferEntry],
    tiles: &[Light],
    out: &mut [Reservoir],
) {
    let draw = LightDraw::new(scene, u);
    let points = (u.point_targets != 0)
        .then(|| PointLights::new(scene))
        .flatten();
    // The point lights' source pmfs (`point_ris`), 1 past the lights.
    let n = u.light_count.min(POINT_TARGET_TABLE);
    let pmf = std::array::from_fn(|l| {
        let l = l as u32;
        if l < n {
            light_pmf(scene, u, l)
        } else {
            1.0
        }
    });
    let pl = (&draw, points.as_ref(), &pmf);
    // The shader runs over the pixels that see geometry alone (`active_pixels`).
    let active = |&(i, _): &(usize, &mut Reservoir)| gbuf[i].hit != 0;
    out.par_iter_mut()
        .enumerate()
        .filter(active)
        .for_each(|(i, r)| {
            let (x, y) = pixel(u, i);
            *r = initial_ris_pixel(scene, u, pl, &gbuf[i], tiles, x, y);
        });
}

use crate::point_lights::PointLights;

mod select;

/// The light draw, and where RIS runs over point lights grouped by light (`point_ris`)
/// their wide targets and their pmfs.
type PointRis<'a> = (&'a LightDraw<'a>, Option<&'a PointLights>, &'a [f32; 16]);

fn initial_ris_pixel(
    scene: &Scene,
    u: &FrameUniforms,
    (draw, points, pmf): PointRis,
    g: &GBufferEntry,
    tiles: &[Light],
    x: u32,
    y: u32,
) -> Reservoir {
    if g.hit == 0 || u.light_count == 0 {
        return Reservoir::EMPTY;
    }
    let key = rng_key(x, y, u.frame, PASS_ID_INITIAL_RIS, u.seed);
    if u.point_targets != 0 {
        return point_ris(scene, u, (draw, points, pmf), g, key);
    }
    // The light tile of this pixel's 8 x 8 block, when lights are presampled.
    let tile = light_tile(u, tiles, x, y);
    ris_stream(scene, u, draw, g, tile, key)
}

/// The candidate loop of `initial_ris_pixel`: each candidate from the tile or the light
/// sampler, streamed through one reservoir.
fn ris_stream(
    scene: &Scene,
    u: &FrameUniforms,
    draw: &LightDraw,
    g: &GBufferEntry,
    tile: Option<&[Light]>,
    key: u32,
) -> Reservoir {
    let m = u.candidates as f32;
    // Weights summed in blocks of RIS_BLOCK, each block sum added to a total: one f32
    // running sum would swallow the weights of later candidates at large M.
    let (mut w_total, mut w_block, mut w_sum) = (0.0f32, 0.0f32, 0.0f32);
    let mut y = Sample::NONE;
    let mut p_sel = 0.0f32;
    let mut target_cache = [(NO_LIGHT, 0.0f32); POINT_TARGET_TABLE as usize];
    let few = few_lights(scene, u);
    for c in 0..u.candidates {
        let (x, pdf, ph) = if let Some(tile) = tile {
            // The entry's light and point; the light itself from the list, as the shader
            // reads it (not the entry's copy); presampled entries are drawn by power, the
            // pmf the light carries, a tree entry's pmf is its own.
            let r = rng_u32(key, 3 * c);
            let e = &tile[match u.light_sampler {
                LIGHT_SAMPLER_TREE => remainder_by(r, u.tile_entries, u.tile_magic, u.tile_shift),
                _ => r % tile.len() as u32,
            } as usize];
            let light = &scene.lights[e.index as usize];
            let x = Sample {
                light: e.index,
                uv: e.uv,
            };
            let pmf = if u.light_sampler == LIGHT_SAMPLER_TREE {
                e.pmf
            } else {
                light.pmf
            };
            (
                x,
                source_pdf(light, pmf),
                luminance(unshadowed(scene, g, light, e.uv)),
            )
        } else {
            candidate(scene, (u, few), draw, g, (key, c), &mut target_cache)
        };
        // w_i = p_hat / (M p_src), kept with probability w_i / w_sum exactly.
        let w = ph / (m * pdf);
        let before = w_sum;
        w_block += w;
        w_sum = w_total + w_block;
        if w > 0.0 && replaces(w, before, w_sum, key, 3 * c + 2) {
            y = x;
            p_sel = ph;
        }
        if c & (RIS_BLOCK - 1) == RIS_BLOCK - 1 {
            w_total = w_sum;
            w_block = 0.0;
        }
    }
    let w = if y.light != NO_LIGHT {
        w_sum / p_sel
    } else {
        0.0
    };
    Reservoir {
        light: y.light,
        uv: y.uv,
        w,
        m: u.candidates as f32,
        visible: 0,
    }
}

/// The light tile pixel (x, y) draws its candidates from: under presampling its 8 x 8
/// block's random one, under the light tree its block's own; None otherwise.
fn light_tile<'a>(u: &FrameUniforms, tiles: &'a [Light], x: u32, y: u32) -> Option<&'a [Light]> {
    if u.light_sampler == LIGHT_SAMPLER_TREE {
        let b = (y / u.tile_block) * u.tile_blocks_x + x / u.tile_block;
        let first = (b * u.tile_entries) as usize;
        return Some(&tiles[first..first + u.tile_entries as usize]);
    }
    (u.light_sampler == LIGHT_SAMPLER_PRESAMPLED).then(|| {
        let (bx, by) = (x / LIGHT_TILE_BLOCK, y / LIGHT_TILE_BLOCK);
        let block = rng_key(bx, by, u.frame, PASS_ID_LIGHT_TILE, u.seed);
        let first = (rng_u32(block, 0) % LIGHT_TILE_COUNT) * LIGHT_TILE_SIZE;
        &tiles[first as usize..(first + LIGHT_TILE_SIZE) as usize]
    })
}

/// The lights `initial_ris` reads once a pixel: all of them where the frame has at most
/// `FEW_LIGHTS_MAX` (`u.few_lights`), else none (the shader reads them before its
/// candidates, since lavapipe loads texels a lane at a time).
fn few_lights<'a>(scene: &'a Scene, u: &FrameUniforms) -> &'a [Light] {
    &scene.lights[..u.few_lights as usize]
}

/// Light l, from `few` where the frame has few lights, else from the list.
fn candidate_light<'a>(scene: &'a Scene, few: &'a [Light], l: u32) -> &'a Light {
    few.get(l as usize).unwrap_or(&scene.lights[l as usize])
}

/// Candidate c of the pixel of `key` from the light sampler: the sample, its source pdf
/// and its target (a point light's once per light: `target_cache`, direct-mapped by light
/// index, since scenes with many lights repeat some).
fn candidate(
    scene: &Scene,
    (u, few): (&FrameUniforms, &[Light]),
    draw: &LightDraw,
    g: &GBufferEntry,
    (key, c): (u32, u32),
    target_cache: &mut [(u32, f32); POINT_TARGET_TABLE as usize],
) -> (Sample, f32, f32) {
    let l = draw.sample(rng_u32(key, 3 * c), rng_u32(key, 3 * c + 1));
    let light = candidate_light(scene, few, l);
    // A triangle's point from draws past the candidates' (point lights draw none).
    let uv = sample_point(light, rng_u32(key, 3 * u.candidates + c));
    let x = Sample { light: l, uv };
    let ph = if light.area == 0.0 {
        let known = &mut target_cache[(l % POINT_TARGET_TABLE) as usize];
        if known.0 != l {
            *known = (l, target_fn(scene, g, x));
        }
        known.1
    } else {
        target_fn(scene, g, x)
    };
    (x, source_pdf(light, light_pmf(scene, u, l)), ph)
}

/// Streaming RIS over M point-light candidates, grouped by light (`point_targets`: at most
/// `POINT_TARGET_TABLE` lights, all points): the candidates are counted per light, then
/// RIS selects among the lights with weights n_l p_hat_l / (M p_src(l)). The same
/// estimator, each light exactly as likely as among the candidates (n_l w_l / w_sum),
/// with one trial per light (draw 3 l + 2) instead of one per candidate, and every
/// light's target computed once. Candidate c's light is drawn as in the general loop.
/// `POINT_TARGETS_EXACT`: no candidates drawn, light l's weight p_hat_l (selected with
/// probability p_hat_l / sum p_hat, W its inverse).
fn point_ris(
    scene: &Scene,
    u: &FrameUniforms,
    (draw, points, pmf): PointRis,
    g: &GBufferEntry,
    key: u32,
) -> Reservoir {
    let m = u.candidates as f32;
    let n = u.light_count as usize;
    // Exact: unit counts, pmfs and M make `select`'s weight 1 (p_hat / (1 1)), the
    // shader's w = p_hat to the bit.
    let exact = u.point_targets == POINT_TARGETS_EXACT;
    let (counts, pmf, m_w) = match exact {
        true => ([1; 16], &[1.0; 16], 1.0),
        false => (draw.counts(key, u.candidates), pmf, m),
    };
    // Every light's target at once where the CPU has AVX2 (the same bits).
    let ph = match points {
        Some(p) => p.targets(g),
        None => std::array::from_fn(|l| {
            let y = Sample {
                light: l as u32,
                uv: 0,
            };
            if l < n {
                target_fn(scene, g, y)
            } else {
                0.0
            }
        }),
    };
    let (ph, counts) = (&ph, &counts);
    let (y, p_sel, w_sum) = select::select(
        &select::Lights {
            ph,
            counts,
            pmf,
            m: m_w,
            n,
        },
        key,
    );
    Reservoir {
        light: y,
        uv: 0,
        w: if y != NO_LIGHT { w_sum / p_sel } else { 0.0 },
        m,
        visible: 0,
    }
}

/// The dispatch on the CPU state (`restir_cpu::run_dispatch` finds it by pass name).
pub fn run(scene: &Scene, u: &FrameUniforms, d: &Dispatch, state: &mut FrameState) {
    let mut out = std::mem::take(state.slot_mut(d.output));
    initial_ris(
        scene,
        u,
        &state.gbuffer_current,
        &state.light_tiles,
        &mut out,
    );
    *state.slot_mut(d.output) = out;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traversal::occluded;

    /// The probability that `rng::replaces` replaces (exact, by `bernoulli`'s test).
    fn exact(w: f32, before: f32, sum: f32) -> f64 {
        if w <= before {
            (w / sum) as f64
        } else {
            1.0 - (before / sum) as f64
        }
    }
    /// A trial of w / sum alone, exact, whose complement cannot hold 1 - 1e-8.
    fn w_over_sum(w: f32, _before: f32, sum: f32) -> f64 {
        (w / sum) as f64
    }
    /// The rule it replaced: u sum < w for u = k 2^-24, k = 0 .. 2^24.
    fn old_24_bit(w: f32, _before: f32, sum: f32) -> f64 {
        let (mut lo, mut hi) = (0u32, 1u32 << 24);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if (mid as f32 * (1.0 / 16777216.0)) * sum < w {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo as f64 / 16777216.0
    }

    /// The expected estimate of RIS with two candidates at the hard case's pixel, over
    /// the four ordered pairs of lights and the selection probabilities of `rule`, with
    /// the sums and weights in the f32 arithmetic of `initial_ris`; relative to the exact
    /// reference.
    fn expected_over_reference(rule: fn(f32, f32, f32) -> f64) -> f64 {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenes/hard/tiny_weight.toml");
        let scene = restir_scene::load_scene(&path).unwrap();
        let s = Settings {
            candidates: 2,
            temporal: false,
            spatial: false,
            ..Settings::default()
        };
        let u = scene.frame_uniforms(&s, 1, 1, 0);
        let g = crate::gbuffer_pixel(&scene, &u, 0, 0);
        let y = |l: u32| Sample { light: l, uv: 0 };
        let p = |l: u32| target_fn(&scene, &g, y(l));
        let v = |l: u32| if occluded(&scene, &g, y(l)) { 0.0 } else { 1.0 };
        assert_eq!(
            (v(0), v(1)),
            (0.0, 1.0),
            "the bright light is blocked, the faint one not"
        );
        assert!(
            (p(1) / p(0) - 1e-8).abs() < 1e-12,
            "target ratio {}",
            p(1) / p(0)
        );
        let mut e = 0.0;
        for (l0, l1) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            let w = |l: u32| p(l) / (2.0 * light_pmf(&scene, &u, l));
            let (w0, w1) = (w(l0), w(l1));
            let sum = w0 + w1;
            let r = rule(w1, w0, sum);
            let prob = (light_pmf(&scene, &u, l0) * light_pmf(&scene, &u, l1)) as f64;
            // The estimate is f(y) V(y) W = p_hat(y) V(y) sum / p_hat(y) for white light.
            e += prob * (r * v(l1) + (1.0 - r) * v(l0)) * sum as f64;
        }
        e / p(1) as f64
    }

    #[test]
    fn two_candidates_1e8_apart_are_selected_without_bias() {
        let e = expected_over_reference(exact);
        assert!(
            (e - 1.0).abs() < 1e-6,
            "expected estimate / reference = {e}"
        );
        // Each half of the fix matters: the rules before it give 1.99 and 0.75.
        let old = expected_over_reference(old_24_bit);
        assert!((old - 1.99).abs() < 0.01, "the 24-bit rule: {old}");
        let half = expected_over_reference(w_over_sum);
        assert!((half - 0.75).abs() < 0.01, "w / sum alone: {half}");
    }
}
