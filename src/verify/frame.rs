//! One checked frame of `restir verify`: the runs' images of that frame accumulated
//! against its exact reference, then the rule applied.

use super::regions::{channels, channels_se, Regions, CHANNELS};
use super::rule::*;
use super::sums::Sums;
use super::*;

#[cfg(test)]
mod tests;

pub struct FrameCheck {
    w: u32,
    h: u32,
    reference: Vec<[f32; 4]>,
    std_error: Vec<[f32; 4]>,
    ref_ch: Vec<[f64; CHANNELS]>,
    ref_se: Vec<[f64; CHANNELS]>,
    lum_ref: Vec<f64>,
    image: Regions,
    blocks: Regions,
    tiles: Regions,
}

impl FrameCheck {
    pub fn new(r: restir_cpu::reference::Reference, w: u32, h: u32) -> Self {
        let n = (w * h) as usize;
        let (reference, std_error) = (r.image, r.std_error);
        let ref_ch: Vec<[f64; CHANNELS]> = reference.iter().map(channels).collect();
        let ref_se: Vec<[f64; CHANNELS]> = std_error.iter().map(channels_se).collect();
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
        let image = Regions::new(vec![0; n], 1, &ref_ch, &ref_se);
        let blocks = Regions::new(
            region(&|x, y| y / bh * BLOCKS + x / bw),
            (BLOCKS * BLOCKS) as usize,
            &ref_ch,
            &ref_se,
        );
        let tiles = Regions::new(
            region(&|x, y| y / TILE * tw + x / TILE),
            (tw * th) as usize,
            &ref_ch,
            &ref_se,
        );
        FrameCheck {
            w,
            h,
            reference,
            std_error,
            ref_ch,
            ref_se,
            lum_ref,
            image,
            blocks,
            tiles,
        }
    }

    /// The reference the runs are checked against: image and standard errors.
    pub fn reference(&self) -> [&[[f32; 4]]; 2] {
        [&self.reference, &self.std_error]
    }

    /// Empty sums for this frame's runs.
    pub fn sums(&self) -> Sums {
        Sums::new(self.lum_ref.len(), [&self.image, &self.blocks, &self.tiles])
    }

    pub fn add_run(&self, s: &mut Sums, img: &[[f32; 4]]) {
        let values = s.add_pixels(img);
        self.image.add_run(&mut s.image, &values);
        self.blocks.add_run(&mut s.blocks, &values);
        self.tiles.add_run(&mut s.tiles, &values);
    }

    /// The check at the runs of `s`, of a verify that may take up to `most` (rule 5's
    /// allowance is that of `most` runs, the count whose verdict a correct estimator's
    /// failure needs).
    pub fn finish(&self, s: &Sums, most: u32) -> VerifyOutput {
        let runs = s.runs;
        let k = runs as f64;
        let pixels = self.pixel_stats(s, k, most.max(runs) as f64);
        let tile_columns = self.w.div_ceil(TILE) as usize;
        let regions = region_stats([&self.image, &self.blocks, &self.tiles], s, k, tile_columns);
        let mean_img: Vec<[f32; 4]> = s
            .rgb_sum
            .iter()
            .map(|c| [(c[0] / k) as f32, (c[1] / k) as f32, (c[2] / k) as f32, 1.0])
            .collect();
        let rel_mse = restir_eval::error_metrics(&mean_img, &self.reference).rel_mse;
        let non_finite_pixels = s.non_finite.iter().filter(|&&b| b).count();
        let reasons = reasons(&pixels, &regions, non_finite_pixels);
        let verdict = if reasons.is_empty() { "PASS" } else { "FAIL" };
        let (ratios, ratio_se) = (regions.ratios, regions.ratio_se);
        let z_pixels = pixels.z_pixels;
        let report = VerifyReport {
            scene: String::new(),
            width: self.w,
            height: self.h,
            runs,
            frames: 0,
            settings: Settings::default(),
            backend: crate::render::Backend::Cpu,
            energy_ratio: ratios[0],
            energy_ratio_se: ratio_se[0],
            energy_ratio_rgb: [ratios[1], ratios[2], ratios[3]],
            energy_ratio_se_rgb: [ratio_se[1], ratio_se[2], ratio_se[3]],
            energy_ratio_ci999: [
                ratios[0] - 3.29 * ratio_se[0],
                ratios[0] + 3.29 * ratio_se[0],
            ],
            block_z_max_abs: regions.block_z_max,
            detectable_uniform_bias: uniform_power(&ratio_se),
            detectable_block_bias: region_power(BLOCK_Z, &regions.block_rel_se()),
            detectable_tile_bias: region_power(regions.tile_z_limit, &regions.tile_rel_se),
            unlit_pixels: pixels.unlit,
            unlit_energy_share: pixels.unlit_energy_share,
            pixels: s.sum.len(),
            zero_variance_exact: pixels.zv_exact,
            zero_variance_mismatch: pixels.zv_mismatch,
            z_pixels,
            z_above_3: pixels.above3 as f64 / z_pixels.max(1) as f64,
            z_above_4: pixels.above4 as f64 / z_pixels.max(1) as f64,
            normal_above_3: NORMAL_ABOVE_3,
            normal_above_4: NORMAL_ABOVE_4,
            tiles: regions.ntiles,
            tile_z_above_4: regions.tile_frac,
            tile_z_mean: regions.tile_z_mean,
            tile_z_max_abs: regions.tile_z_max,
            tile_z_limit: regions.tile_z_limit,
            rel_mse_of_mean: rel_mse,
            non_finite_pixels,
            verdict: verdict.into(),
            rule: RULE,
            reasons,
            failed_at_runs: Vec::new(),
        };
        VerifyOutput {
            report,
            reference: self.lum_ref.clone(),
            z: pixels.z,
            zero_variance_mismatch: pixels.mismatch,
            mean: mean_img,
        }
    }

    /// Every pixel's z-score, or, where every run gave it one value, whether that can be
    /// the reference's (`constant_pixel`). One value in every channel: not a luminance
    /// alone without variance, as point lights selected exactly give a pixel whose lights
    /// are all visible the reference's luminance in every run, in the colour of the light
    /// each run selected (its z then only measures rounding).
    fn pixel_stats(&self, s: &Sums, k: f64, most: f64) -> PixelStats {
        let n = s.sum.len();
        let mut p = PixelStats {
            z: vec![0.0f32; n],
            mismatch: vec![false; n],
            ..PixelStats::default()
        };
        let constant = |i: usize| !s.non_finite[i] && s.all_equal[i];
        // Over the pixels that could fail (a reference of 0 is exact: nothing unseen can
        // explain a difference from it), a count fixed before the runs.
        let lit = self
            .ref_ch
            .iter()
            .filter(|r| r.iter().any(|&v| v != 0.0))
            .count();
        let q = unseen_probability(lit, most);
        let mut missing = 0.0f64;
        for i in 0..n {
            if s.non_finite[i] {
                continue;
            }
            if constant(i) {
                missing += self.constant_pixel(&mut p, i, s.first[i], q);
                continue;
            }
            let (mean, se) = stats(s.sum[i], s.sum2[i], k);
            let zi = z_score(mean, se, self.lum_ref[i], self.ref_se[i][0]);
            p.z[i] = zi as f32;
            p.z_pixels += 1;
            p.above3 += (zi.abs() > 3.0) as usize;
            p.above4 += (zi.abs() > 4.0) as usize;
        }
        let e_ref: f64 = self.lum_ref.iter().sum();
        p.unlit_energy_share = if e_ref > 0.0 { missing / e_ref } else { 0.0 };
        p
    }

    /// Pixel `i`, whose every run gave `x`: equal to the reference within rounding and the
    /// reference's own error, or not. Values no run drew (at most `q` likely together)
    /// may explain the difference: pixels are never negative, so they can lower the mean
    /// by at most q x, and a channel may exceed the reference by that much; where x is
    /// below it (larger values never drawn: a light no run selected; every run black, the
    /// most of it) the luminance it lacks is returned, for `UNLIT_SHARE` of the energy.
    fn constant_pixel(&self, p: &mut PixelStats, i: usize, x: [f64; CHANNELS], q: f64) -> f64 {
        let (r, e) = (self.ref_ch[i], self.ref_se[i]);
        let slack = |c: usize| ROUNDING * r[c].abs().max(1e-30) + BLOCK_Z * e[c] + 1e-30;
        if (0..CHANNELS).all(|c| (x[c] - r[c]).abs() <= slack(c)) {
            p.zv_exact += 1;
            return 0.0;
        }
        p.zv_mismatch += 1;
        p.mismatch[i] = true;
        if (0..CHANNELS).any(|c| x[c] - r[c] > q * x[c] + slack(c)) {
            p.constant_wrong += 1;
            return 0.0;
        }
        p.unlit += x.iter().all(|&v| v == 0.0) as usize;
        (r[0] - x[0] - slack(0)).max(0.0)
    }
}

/// The largest probability the values other than x can have together where all of `k`
/// runs gave x, at level `CONSTANT_ALPHA` over `pixels`: (1 - q)^k = alpha / pixels.
fn unseen_probability(pixels: usize, k: f64) -> f64 {
    1.0 - (CONSTANT_ALPHA / pixels.max(1) as f64).powf(1.0 / k)
}

/// The per-pixel side of the check, gathered in one pass over the pixels.
#[derive(Default)]
struct PixelStats {
    z: Vec<f32>,
    mismatch: Vec<bool>,
    zv_exact: usize,
    zv_mismatch: usize,
    z_pixels: usize,
    above3: usize,
    above4: usize,
    unlit: usize,
    unlit_energy_share: f64,
    constant_wrong: usize,
}

/// The whole image's, the blocks' and the tiles' side of the check.
struct RegionStats {
    /// The image region's sums and reference, per channel.
    image_sum: [f64; CHANNELS],
    image_reference: [f64; CHANNELS],
    ratios: [f64; CHANNELS],
    ratio_se: [f64; CHANNELS],
    block_z: Vec<[(f64, f64); CHANNELS]>,
    block_z_max: f64,
    ntiles: usize,
    tile_above: [usize; CHANNELS],
    tile_frac: f64,
    tile_z_mean: f64,
    tile_z_max: f64,
    /// The |z| no tile may pass in luminance, and the worst tile there: (index, z).
    tile_z_limit: f64,
    worst_tile: (usize, f64),
    tile_columns: usize,
    /// Luminance relative standard errors of the tiles.
    tile_rel_se: Vec<f64>,
}

impl RegionStats {
    fn block_rel_se(&self) -> Vec<f64> {
        self.block_z
            .iter()
            .flat_map(|b| b.iter().map(|(_, s)| *s))
            .collect()
    }
}

fn region_stats(
    [image, blocks, tiles]: [&Regions; 3],
    s: &Sums,
    k: f64,
    tile_columns: usize,
) -> RegionStats {
    // Energy ratios per channel: the image region's mean over the reference's.
    let whole = image.z(&s.image, k)[0];
    let ratio = |c: usize| {
        let (mean, _) = stats(s.image.sum[0][c], s.image.sum2[0][c], k);
        mean / image.reference[0][c]
    };
    let block_z = blocks.z(&s.blocks, k);
    let block_z_max = block_z
        .iter()
        .flatten()
        .map(|(z, _)| z.abs())
        .fold(0.0, f64::max);
    let tile_z = tiles.z(&s.tiles, k);
    let ntiles = tile_z.len();
    let tile_above: [usize; CHANNELS] =
        std::array::from_fn(|c| tile_z.iter().filter(|t| t[c].0.abs() > TILE_Z).count());
    let tile_frac = tile_above
        .iter()
        .map(|&a| a as f64 / ntiles.max(1) as f64)
        .fold(0.0, f64::max);
    // In luminance: a tile's R, G or B alone, lit by one coloured light, has the longest
    // tails (every correct estimator's tile past the limit measured was in one of them).
    let mut worst_tile = (0, 0.0f64);
    for (i, t) in tile_z.iter().enumerate() {
        if t[0].0.abs() > worst_tile.1.abs() {
            worst_tile = (i, t[0].0);
        }
    }
    let finite_tiles: Vec<f64> = tile_z
        .iter()
        .map(|t| t[0].0)
        .filter(|z| z.is_finite())
        .collect();
    RegionStats {
        image_sum: s.image.sum[0],
        image_reference: image.reference[0],
        ratios: std::array::from_fn(ratio),
        ratio_se: std::array::from_fn(|c| whole[c].1),
        block_z,
        block_z_max,
        ntiles,
        tile_above,
        tile_frac,
        tile_z_mean: finite_tiles.iter().sum::<f64>() / finite_tiles.len().max(1) as f64,
        tile_z_max: tile_z.iter().map(|t| t[0].0.abs()).fold(0.0, f64::max),
        tile_z_limit: tile_z_max(ntiles),
        worst_tile,
        tile_columns,
        tile_rel_se: tile_z.iter().map(|t| t[0].1).collect(),
    }
}

/// The rule applied: one line per condition that fails, none for a pass.
fn reasons(p: &PixelStats, g: &RegionStats, non_finite_pixels: usize) -> Vec<String> {
    let names = ["luminance", "R", "G", "B"];
    let (ratios, ratio_se, ntiles) = (&g.ratios, &g.ratio_se, g.ntiles);
    let mut reasons = Vec::new();
    if non_finite_pixels > 0 {
        reasons.push(format!("{non_finite_pixels} pixels hold NaN or Inf"));
    }
    for c in 0..CHANNELS {
        let r = g.image_reference[c];
        if r > 0.0 && !((ratios[c] - 1.0).abs() <= 4.0 * ratio_se[c] + ENERGY_SLACK) {
            reasons.push(format!(
                "{} energy ratio {:.5} is {:.1} standard errors from 1",
                names[c],
                ratios[c],
                (ratios[c] - 1.0) / ratio_se[c]
            ));
        }
        if r == 0.0 && g.image_sum[c] != 0.0 {
            reasons.push(format!(
                "the reference's {} is black but the mean is not",
                names[c]
            ));
        }
        let above = g.tile_above[c];
        if above > TILE_COUNT && above as f64 > TILE_SHARE * ntiles as f64 {
            reasons.push(format!(
                "{above} tiles of {ntiles} have |z| > {TILE_Z} in {}",
                names[c]
            ));
        }
    }
    let (tile, z) = g.worst_tile;
    if !(z.abs() <= g.tile_z_limit) {
        reasons.push(format!(
            "tile ({}, {}) has z = {z:.1} in luminance (no tile may pass {:.2})",
            tile % g.tile_columns,
            tile / g.tile_columns,
            g.tile_z_limit
        ));
    }
    for (b, zb) in g.block_z.iter().enumerate() {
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
    if p.constant_wrong > 0 {
        reasons.push(format!(
            "{} pixels render one value in every run above the reference by more than outcomes no run drew could take away",
            p.constant_wrong
        ));
    }
    if p.unlit_energy_share > UNLIT_SHARE {
        reasons.push(format!(
            "pixels that render one value in every run below the reference ({} of them black) lack {:.2}% of the energy",
            p.unlit,
            100.0 * p.unlit_energy_share
        ));
    }
    reasons
}
