//! `restir verify`: a statistical unbiasedness check (docs/design.md section 6).
//!
//! K independent sequences (seeds seed, seed + 1, ...) of F frames each; the per-pixel
//! mean of the last frame's luminance is compared with the exact reference. The verdict
//! applies the rule in [`RULE`]; every number it uses is in the report.

use crate::render::Renderer;
use anyhow::{bail, Result};
use restir_frame::Settings;
use restir_scene::Scene;

mod images;
mod regions;
pub mod rule;
pub use images::{error_image, z_image, ERROR_SCALE};
use regions::{channels, Regions, CHANNELS};
pub use rule::RULE;
use rule::*;

/// Side of the square tiles whose means give the tile z-scores.
pub const TILE: u32 = 4;
/// The image is also cut into BLOCKS x BLOCKS blocks, for biases over larger regions.
pub const BLOCKS: u32 = 4;
/// Two-sided normal tail probabilities P(|z| > 3) and P(|z| > 4).
pub const NORMAL_ABOVE_3: f64 = 2.6998e-3;
pub const NORMAL_ABOVE_4: f64 = 6.3342e-5;

#[derive(Clone, Debug, serde::Serialize)]
pub struct VerifyReport {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub runs: u32,
    pub frames: u32,
    pub settings: Settings,
    pub backend: crate::render::Backend,
    /// Mean over runs of the image energy (luminance), over the reference's.
    pub energy_ratio: f64,
    pub energy_ratio_se: f64,
    /// The same per channel R, G, B.
    pub energy_ratio_rgb: [f64; 3],
    pub energy_ratio_se_rgb: [f64; 3],
    /// Largest |z| of the 4x4 grid of blocks, over every channel.
    pub block_z_max_abs: f64,
    /// The smallest bias of the whole image, and of one block (the median block), that
    /// the rule detects with 99% probability at this run's standard errors (relative).
    pub detectable_uniform_bias: f64,
    pub detectable_block_bias: f64,
    /// Pixels every run left black while the reference is not, and their energy share.
    pub unlit_pixels: usize,
    pub unlit_energy_share: f64,
    /// energy_ratio +- 3.29 standard errors (99.9%).
    pub energy_ratio_ci999: [f64; 2],
    pub pixels: usize,
    /// Pixels whose K samples are all equal: equal to the reference (sky, full shadow)...
    pub zero_variance_exact: usize,
    /// ... or not: unlit (counted in `unlit_pixels`) or a deterministic error.
    pub zero_variance_mismatch: usize,
    /// Pixels with a z-score (non-zero sample variance).
    pub z_pixels: usize,
    pub z_above_3: f64,
    pub z_above_4: f64,
    pub normal_above_3: f64,
    pub normal_above_4: f64,
    pub tiles: usize,
    /// The largest share over channels of tiles with |z| > 4.
    pub tile_z_above_4: f64,
    pub tile_z_mean: f64,
    pub tile_z_max_abs: f64,
    pub rel_mse_of_mean: f64,
    pub non_finite_pixels: usize,
    pub verdict: String,
    pub rule: &'static str,
    pub reasons: Vec<String>,
}

pub struct VerifyOutput {
    pub report: VerifyReport,
    /// Per-pixel reference luminance.
    pub reference: Vec<f64>,
    /// Per-pixel luminance z = (mean - reference) / standard error (0 where undefined).
    pub z: Vec<f32>,
    pub zero_variance_mismatch: Vec<bool>,
    pub mean: Vec<[f32; 4]>,
}

/// Runs the check; `progress` is called after every run.
pub fn verify(
    renderer: &mut Renderer,
    scene: &Scene,
    settings: &Settings,
    runs: u32,
    frames: u32,
    (w, h): (u32, u32),
    mut progress: impl FnMut(u32),
) -> Result<VerifyOutput> {
    if runs < 2 {
        bail!("--runs must be at least 2 to estimate a variance");
    }
    let n = (w * h) as usize;
    let u = scene.frame_uniforms(settings, w, h, 0);
    let reference = restir_cpu::reference(scene, &u);
    let ref_ch: Vec<[f64; CHANNELS]> = reference.iter().map(channels).collect();
    let lum_ref: Vec<f64> = ref_ch.iter().map(|c| c[0]).collect();
    let (tw, th) = (w.div_ceil(TILE), h.div_ceil(TILE));
    let (bw, bh) = (w.div_ceil(BLOCKS), h.div_ceil(BLOCKS));
    let pixel = |i: usize| (i as u32 % w, i as u32 / w);
    let region = |f: &dyn Fn(u32, u32) -> u32| {
        (0..n)
            .map(|i| {
                let (x, y) = pixel(i);
                f(x, y) as usize
            })
            .collect()
    };
    let mut image = Regions::new(vec![0; n], 1, &ref_ch);
    let mut blocks = Regions::new(
        region(&|x, y| y / bh * BLOCKS + x / bw),
        (BLOCKS * BLOCKS) as usize,
        &ref_ch,
    );
    let mut tiles = Regions::new(
        region(&|x, y| y / TILE * tw + x / TILE),
        (tw * th) as usize,
        &ref_ch,
    );
    let (mut sum, mut sum2) = (vec![0.0f64; n], vec![0.0f64; n]);
    let mut first = vec![[0.0f64; CHANNELS]; n];
    let mut all_equal = vec![true; n];
    let mut rgb_sum = vec![[0.0f64; 3]; n];
    let mut non_finite = vec![false; n];
    for r in 0..runs {
        let s = Settings {
            seed: settings.seed.wrapping_add(r),
            ..settings.clone()
        };
        renderer.reset()?;
        for f in 0..frames {
            renderer.frame(scene, &s, f)?;
        }
        let img = renderer.image()?;
        let mut values = vec![[0.0f64; CHANNELS]; n];
        for (i, p) in img.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                non_finite[i] = true;
                continue;
            }
            let v = channels(p);
            sum[i] += v[0];
            sum2[i] += v[0] * v[0];
            if r == 0 {
                first[i] = v;
            } else if v != first[i] {
                all_equal[i] = false;
            }
            for c in 0..3 {
                rgb_sum[i][c] += p[c] as f64;
            }
            values[i] = v;
        }
        image.add_run(&values);
        blocks.add_run(&values);
        tiles.add_run(&values);
        progress(r + 1);
    }
    let k = runs as f64;
    let mut z = vec![0.0f32; n];
    let mut mismatch = vec![false; n];
    let (mut zv_exact, mut zv_mismatch, mut z_pixels, mut above3, mut above4) = (0, 0, 0, 0, 0);
    let (mut unlit, mut unlit_energy, mut constant_wrong) = (0usize, 0.0f64, 0usize);
    let close = |a: f64, b: f64| (a - b).abs() <= ROUNDING * b.abs().max(1e-30) + 1e-30;
    for i in 0..n {
        if non_finite[i] {
            continue;
        }
        let (mean, se) = stats(sum[i], sum2[i], k);
        if all_equal[i] || se == 0.0 {
            // No variance to scale by: equal to the reference within float rounding, or not.
            if (0..CHANNELS).all(|c| close(first[i][c], ref_ch[i][c])) {
                zv_exact += 1;
            } else {
                zv_mismatch += 1;
                mismatch[i] = true;
                if first[i].iter().all(|&v| v == 0.0) {
                    unlit += 1;
                    unlit_energy += lum_ref[i];
                } else {
                    constant_wrong += 1;
                }
            }
            continue;
        }
        let zi = z_score(mean, se, lum_ref[i]);
        z[i] = zi as f32;
        z_pixels += 1;
        above3 += (zi.abs() > 3.0) as usize;
        above4 += (zi.abs() > 4.0) as usize;
    }
    let e_ref: f64 = lum_ref.iter().sum();
    let unlit_energy_share = if e_ref > 0.0 {
        unlit_energy / e_ref
    } else {
        0.0
    };
    // Energy ratios per channel: the image region's mean over the reference's.
    let whole = image.z(k)[0];
    let ratio = |c: usize| {
        let (mean, _) = stats(image.sum[0][c], image.sum2[0][c], k);
        mean / image.reference[0][c]
    };
    let ratios: [f64; CHANNELS] = std::array::from_fn(ratio);
    let ratio_se: [f64; CHANNELS] = std::array::from_fn(|c| whole[c].1);
    let block_z = blocks.z(k);
    let block_z_max = block_z
        .iter()
        .flatten()
        .map(|(z, _)| z.abs())
        .fold(0.0, f64::max);
    let tile_z = tiles.z(k);
    let ntiles = tile_z.len();
    let tile_above: [usize; CHANNELS] =
        std::array::from_fn(|c| tile_z.iter().filter(|t| t[c].0.abs() > TILE_Z).count());
    let tile_frac = tile_above
        .iter()
        .map(|&a| a as f64 / ntiles.max(1) as f64)
        .fold(0.0, f64::max);
    let finite_tiles: Vec<f64> = tile_z
        .iter()
        .map(|t| t[0].0)
        .filter(|z| z.is_finite())
        .collect();
    let t_max = tile_z.iter().map(|t| t[0].0.abs()).fold(0.0, f64::max);
    let mean_img: Vec<[f32; 4]> = rgb_sum
        .iter()
        .map(|c| [(c[0] / k) as f32, (c[1] / k) as f32, (c[2] / k) as f32, 1.0])
        .collect();
    let rel_mse = restir_eval::error_metrics(&mean_img, &reference).rel_mse;
    let non_finite_pixels = non_finite.iter().filter(|&&b| b).count();

    let names = ["luminance", "R", "G", "B"];
    let mut reasons = Vec::new();
    if non_finite_pixels > 0 {
        reasons.push(format!("{non_finite_pixels} pixels hold NaN or Inf"));
    }
    for c in 0..CHANNELS {
        let r = image.reference[0][c];
        if r > 0.0 && !((ratios[c] - 1.0).abs() <= 4.0 * ratio_se[c] + ENERGY_SLACK) {
            reasons.push(format!(
                "{} energy ratio {:.5} is {:.1} standard errors from 1",
                names[c],
                ratios[c],
                (ratios[c] - 1.0) / ratio_se[c]
            ));
        }
        if r == 0.0 && image.sum[0][c] != 0.0 {
            reasons.push(format!(
                "the reference's {} is black but the mean is not",
                names[c]
            ));
        }
        if tile_above[c] > TILE_COUNT && tile_above[c] as f64 > TILE_SHARE * ntiles as f64 {
            reasons.push(format!(
                "{} tiles of {ntiles} have |z| > {TILE_Z} in {}",
                tile_above[c], names[c]
            ));
        }
    }
    for (b, zb) in block_z.iter().enumerate() {
        if let Some(c) = (0..CHANNELS).find(|&c| zb[c].0.abs() > BLOCK_Z) {
            reasons.push(format!(
                "block ({}, {}) has z = {:.1} in {}",
                b as u32 % BLOCKS,
                b as u32 / BLOCKS,
                zb[c].0,
                names[c]
            ));
        }
    }
    if constant_wrong > 0 {
        reasons.push(format!(
            "{constant_wrong} pixels render one value in every run that differs from the reference"
        ));
    }
    if unlit_energy_share > UNLIT_SHARE {
        reasons.push(format!(
            "{unlit} pixels ({:.2}% of the energy) stay black in every run",
            100.0 * unlit_energy_share
        ));
    }
    let block_rel_se: Vec<f64> = block_z
        .iter()
        .flat_map(|b| b.iter().map(|(_, s)| *s))
        .collect();
    let verdict = if reasons.is_empty() { "PASS" } else { "FAIL" };
    let report = VerifyReport {
        scene: scene.path.display().to_string(),
        width: w,
        height: h,
        runs,
        frames,
        settings: settings.clone(),
        backend: renderer.backend(),
        energy_ratio: ratios[0],
        energy_ratio_se: ratio_se[0],
        energy_ratio_rgb: [ratios[1], ratios[2], ratios[3]],
        energy_ratio_se_rgb: [ratio_se[1], ratio_se[2], ratio_se[3]],
        energy_ratio_ci999: [
            ratios[0] - 3.29 * ratio_se[0],
            ratios[0] + 3.29 * ratio_se[0],
        ],
        block_z_max_abs: block_z_max,
        detectable_uniform_bias: uniform_power(&ratio_se),
        detectable_block_bias: block_power(&block_rel_se),
        unlit_pixels: unlit,
        unlit_energy_share,
        pixels: n,
        zero_variance_exact: zv_exact,
        zero_variance_mismatch: zv_mismatch,
        z_pixels,
        z_above_3: above3 as f64 / z_pixels.max(1) as f64,
        z_above_4: above4 as f64 / z_pixels.max(1) as f64,
        normal_above_3: NORMAL_ABOVE_3,
        normal_above_4: NORMAL_ABOVE_4,
        tiles: ntiles,
        tile_z_above_4: tile_frac,
        tile_z_mean: finite_tiles.iter().sum::<f64>() / finite_tiles.len().max(1) as f64,
        tile_z_max_abs: t_max,
        rel_mse_of_mean: rel_mse,
        non_finite_pixels,
        verdict: verdict.into(),
        rule: RULE,
        reasons,
    };
    Ok(VerifyOutput {
        report,
        reference: lum_ref,
        z,
        zero_variance_mismatch: mismatch,
        mean: mean_img,
    })
}
