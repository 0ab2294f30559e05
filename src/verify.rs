//! `restir verify`: a statistical unbiasedness check (docs/design.md section 6).
//!
//! K independent sequences (seeds seed, seed + 1, ...) of F frames each; the per-pixel
//! mean of the last frame's luminance is compared with the exact reference. The verdict
//! applies the rule in [`RULE`]; every number it uses is in the report.

use crate::render::Renderer;
use anyhow::{bail, Result};
use restir_frame::Settings;
use restir_scene::Scene;

/// Side of the square tiles whose means give the tile z-scores.
pub const TILE: u32 = 4;
/// Differences below this fraction of the reference are float rounding (sums in another
/// order, f32 against the reference's f64), not bias: it is added in quadrature to every
/// standard error, so that a noiseless pixel or tile cannot produce a huge z from rounding.
pub const ROUNDING: f64 = 1e-5;
/// Two-sided normal tail probabilities P(|z| > 3) and P(|z| > 4).
pub const NORMAL_ABOVE_3: f64 = 2.6998e-3;
pub const NORMAL_ABOVE_4: f64 = 6.3342e-5;

pub const RULE: &str = "PASS iff (1) no NaN or Inf in any run; (2) |energy ratio - 1| <= 4 standard errors + 1e-3; \
(3) at most 1% of 4x4 tiles (or 2 tiles, if more) have |z| > 4 (a normal distribution predicts 0.006%; the slack covers the \
heavy tails of means over few runs). z = (mean - reference) / hypot(standard error, 1e-5 reference). \
Per-pixel z-scores are reported, not ruled on: with few runs a pixel whose light is a rare event has a \
far-from-normal mean.";

#[derive(Clone, Debug, serde::Serialize)]
pub struct VerifyReport {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub runs: u32,
    pub frames: u32,
    pub settings: Settings,
    pub backend: crate::render::Backend,
    /// Mean over runs of the image energy, over the reference's.
    pub energy_ratio: f64,
    pub energy_ratio_se: f64,
    /// energy_ratio +- 3.29 standard errors (99.9%).
    pub energy_ratio_ci999: [f64; 2],
    pub pixels: usize,
    /// Pixels whose K samples are all equal: equal to the reference (sky, full shadow)...
    pub zero_variance_exact: usize,
    /// ... or not (a rare event no run saw, or a deterministic error).
    pub zero_variance_mismatch: usize,
    /// Pixels with a z-score (non-zero sample variance).
    pub z_pixels: usize,
    pub z_above_3: f64,
    pub z_above_4: f64,
    pub normal_above_3: f64,
    pub normal_above_4: f64,
    pub tiles: usize,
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
    /// Per-pixel z = (mean - reference) / standard error (0 where undefined).
    pub z: Vec<f32>,
    pub zero_variance_mismatch: Vec<bool>,
    pub mean: Vec<[f32; 4]>,
}

fn stats(sum: f64, sum2: f64, k: f64) -> (f64, f64) {
    let mean = sum / k;
    let var = ((sum2 - k * mean * mean) / (k - 1.0)).max(0.0);
    (mean, (var / k).sqrt())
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
    let u = scene.frame_uniforms(&settings, w, h, 0);
    let reference = restir_cpu::reference(scene, &u);
    let lum_ref: Vec<f64> = reference.iter().map(restir_eval::luminance).collect();
    let (tw, th) = (w.div_ceil(TILE), h.div_ceil(TILE));
    let tiles = (tw * th) as usize;
    let tile_of = |i: usize| ((i as u32 / w) / TILE * tw + (i as u32 % w) / TILE) as usize;
    let mut tile_count = vec![0.0f64; tiles];
    for i in 0..n {
        tile_count[tile_of(i)] += 1.0;
    }
    let (mut sum, mut sum2) = (vec![0.0f64; n], vec![0.0f64; n]);
    let (mut first, mut all_equal) = (vec![0.0f64; n], vec![true; n]);
    let (mut tsum, mut tsum2) = (vec![0.0f64; tiles], vec![0.0f64; tiles]);
    let mut energies = Vec::new();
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
        let mut tile_run = vec![0.0f64; tiles];
        let mut energy = 0.0;
        for (i, p) in img.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                non_finite[i] = true;
                continue;
            }
            let l = restir_eval::luminance(p);
            sum[i] += l;
            sum2[i] += l * l;
            if r == 0 {
                first[i] = l;
            } else if l != first[i] {
                all_equal[i] = false;
            }
            for c in 0..3 {
                rgb_sum[i][c] += p[c] as f64;
            }
            tile_run[tile_of(i)] += l;
            energy += l;
        }
        for t in 0..tiles {
            let m = tile_run[t] / tile_count[t];
            tsum[t] += m;
            tsum2[t] += m * m;
        }
        energies.push(energy / n as f64);
        progress(r + 1);
    }
    let k = runs as f64;
    let mut z = vec![0.0f32; n];
    let mut mismatch = vec![false; n];
    let (mut zv_exact, mut zv_mismatch, mut z_pixels, mut above3, mut above4) = (0, 0, 0, 0, 0);
    for i in 0..n {
        if non_finite[i] {
            continue;
        }
        let (mean, se) = stats(sum[i], sum2[i], k);
        if all_equal[i] || se == 0.0 {
            // No variance to scale by: equal to the reference within float rounding, or not.
            if (mean - lum_ref[i]).abs() <= 1e-5 * lum_ref[i].abs().max(1e-30) + 1e-30 {
                zv_exact += 1;
            } else {
                zv_mismatch += 1;
                mismatch[i] = true;
            }
            continue;
        }
        let zi = (mean - lum_ref[i]) / se.hypot(ROUNDING * lum_ref[i].abs());
        z[i] = zi as f32;
        z_pixels += 1;
        above3 += (zi.abs() > 3.0) as usize;
        above4 += (zi.abs() > 4.0) as usize;
    }
    let mut tile_ref = vec![0.0f64; tiles];
    for i in 0..n {
        tile_ref[tile_of(i)] += lum_ref[i];
    }
    let (mut t_above4, mut t_sum_z, mut t_max, mut t_tested) = (0, 0.0, 0.0f64, 0);
    for t in 0..tiles {
        let (mean, se) = stats(tsum[t], tsum2[t], k);
        let r = tile_ref[t] / tile_count[t];
        if se == 0.0 {
            if (mean - r).abs() > 1e-5 * r.abs().max(1e-30) + 1e-30 {
                t_above4 += 1;
                t_max = f64::INFINITY;
            }
            continue;
        }
        let zt = (mean - r) / se.hypot(ROUNDING * r.abs());
        t_tested += 1;
        t_sum_z += zt;
        t_max = t_max.max(zt.abs());
        t_above4 += (zt.abs() > 4.0) as usize;
    }
    let e_ref = lum_ref.iter().sum::<f64>() / n as f64;
    let (e_mean, e_se) = stats(
        energies.iter().sum(),
        energies.iter().map(|e| e * e).sum(),
        k,
    );
    let (ratio, ratio_se) = if e_ref > 0.0 {
        (e_mean / e_ref, e_se / e_ref)
    } else {
        (f64::NAN, f64::NAN)
    };
    let mean_img: Vec<[f32; 4]> = rgb_sum
        .iter()
        .map(|c| [(c[0] / k) as f32, (c[1] / k) as f32, (c[2] / k) as f32, 1.0])
        .collect();
    let rel_mse = restir_eval::error_metrics(&mean_img, &reference).rel_mse;
    let non_finite_pixels = non_finite.iter().filter(|&&b| b).count();

    let mut reasons = Vec::new();
    if non_finite_pixels > 0 {
        reasons.push(format!("{non_finite_pixels} pixels hold NaN or Inf"));
    }
    if e_ref > 0.0 && !((ratio - 1.0).abs() <= 4.0 * ratio_se + 1e-3) {
        reasons.push(format!(
            "energy ratio {ratio:.5} is {:.1} standard errors from 1",
            (ratio - 1.0) / ratio_se
        ));
    }
    if e_ref == 0.0 && e_mean != 0.0 {
        reasons.push(format!(
            "the reference is black but the mean energy is {e_mean:e}"
        ));
    }
    let tile_frac = t_above4 as f64 / tiles.max(1) as f64;
    if t_above4 > 2 && tile_frac > 0.01 {
        reasons.push(format!("{:.2}% of tiles have |z| > 4", 100.0 * tile_frac));
    }
    let verdict = if reasons.is_empty() { "PASS" } else { "FAIL" };
    let report = VerifyReport {
        scene: scene.path.display().to_string(),
        width: w,
        height: h,
        runs,
        frames,
        settings: settings.clone(),
        backend: renderer.backend(),
        energy_ratio: ratio,
        energy_ratio_se: ratio_se,
        energy_ratio_ci999: [ratio - 3.29 * ratio_se, ratio + 3.29 * ratio_se],
        pixels: n,
        zero_variance_exact: zv_exact,
        zero_variance_mismatch: zv_mismatch,
        z_pixels,
        z_above_3: above3 as f64 / z_pixels.max(1) as f64,
        z_above_4: above4 as f64 / z_pixels.max(1) as f64,
        normal_above_3: NORMAL_ABOVE_3,
        normal_above_4: NORMAL_ABOVE_4,
        tiles,
        tile_z_above_4: tile_frac,
        tile_z_mean: t_sum_z / t_tested.max(1) as f64,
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

/// Relative error at which [`error_image`] saturates.
pub const ERROR_SCALE: f64 = 0.25;

/// False colour of the signed error mean - reference: red where the mean is above the
/// reference, blue below, brightness |mean - reference| / (0.25 max(reference, mean
/// reference luminance / 10)), so full brightness is a 25% error.
pub fn error_image(out: &VerifyOutput) -> Vec<u8> {
    let n = out.reference.len().max(1) as f64;
    let floor = out.reference.iter().sum::<f64>() / n / 10.0;
    let mut rgb = Vec::with_capacity(out.z.len() * 3);
    for (m, &r) in out.mean.iter().zip(&out.reference) {
        let d = restir_eval::luminance(m) - r;
        let t = (d / (ERROR_SCALE * r.max(floor).max(1e-30))).clamp(-1.0, 1.0);
        rgb.extend_from_slice(&[(t.max(0.0) * 255.0) as u8, 0, ((-t).max(0.0) * 255.0) as u8]);
    }
    rgb
}

/// False colour of the z-scores: red where the mean is above the reference, blue below,
/// brightness |z| / 5 (saturating at 5 standard errors); yellow where a pixel had no
/// variance and still differs from the reference.
pub fn z_image(out: &VerifyOutput) -> Vec<u8> {
    let mut rgb = Vec::with_capacity(out.z.len() * 3);
    for (z, &m) in out.z.iter().zip(&out.zero_variance_mismatch) {
        let px = if m {
            [255, 220, 0]
        } else {
            let t = (z / 5.0).clamp(-1.0, 1.0);
            [(t.max(0.0) * 255.0) as u8, 0, ((-t).max(0.0) * 255.0) as u8]
        };
        rgb.extend_from_slice(&px);
    }
    rgb
}
