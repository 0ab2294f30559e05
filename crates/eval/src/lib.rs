//! Image output (PNG, EXR), error metrics (relMSE, SSIM), reports and plots.

pub mod plot;

use anyhow::{Context, Result};
use std::path::Path;

use restir_frame::LUMINANCE;

pub fn luminance(p: &[f32; 4]) -> f64 {
    (p[0] * LUMINANCE[0] + p[1] * LUMINANCE[1] + p[2] * LUMINANCE[2]) as f64
}

/// Writes `bytes` through a temporary file in the same folder and a rename, so that a
/// failed or interrupted run never leaves a partial file in place of a good one.
pub fn write_atomic(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    if path.exists() && !path.is_file() {
        anyhow::bail!(
            "refusing to replace {}: it is not a regular file",
            path.display()
        );
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    // The extension stays last: some writers pick the format from it.
    let tmp = dir.join(format!(".tmp-{}-{name}", std::process::id()));
    let result = write(&tmp).and_then(|_| {
        std::fs::rename(&tmp, path)
            .with_context(|| format!("cannot move {} into place", path.display()))
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn srgb_encode(c: f32) -> f32 {
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Exposure, clamp to [0, 1], sRGB transfer: 8-bit RGB.
pub fn tonemap(pixels: &[[f32; 4]], exposure: f32) -> Vec<u8> {
    let mut out = Vec::with_capacity(pixels.len() * 3);
    for p in pixels {
        for c in &p[..3] {
            let v = if c.is_finite() {
                (c * exposure).clamp(0.0, 1.0)
            } else {
                0.0
            };
            out.push((srgb_encode(v) * 255.0 + 0.5) as u8);
        }
    }
    out
}

/// The fraction of pixels with a channel above 1 after exposure.
pub fn clipped_fraction(pixels: &[[f32; 4]], exposure: f32) -> f64 {
    let n = pixels
        .iter()
        .filter(|p| p[..3].iter().any(|c| c * exposure > 1.0))
        .count();
    n as f64 / pixels.len().max(1) as f64
}

pub fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[[f32; 4]],
    exposure: f32,
) -> Result<()> {
    let rgb = tonemap(pixels, exposure);
    write_atomic(path, |tmp| {
        image::save_buffer_with_format(
            tmp,
            &rgb,
            width,
            height,
            image::ColorType::Rgb8,
            image::ImageFormat::Png,
        )
        .with_context(|| format!("cannot write {}", path.display()))
    })
}

/// Linear HDR, 32-bit float RGB.
pub fn write_exr(path: &Path, width: u32, height: u32, pixels: &[[f32; 4]]) -> Result<()> {
    write_atomic(path, |tmp| {
        exr::prelude::write_rgb_file(tmp, width as usize, height as usize, |x, y| {
            let p = pixels[y * width as usize + x];
            (p[0], p[1], p[2])
        })
        .with_context(|| format!("cannot write {}", path.display()))
    })
}

/// Reads an RGB(A) float EXR (as written by [`write_exr`]).
pub fn read_exr(path: &Path) -> Result<(u32, u32, Vec<[f32; 4]>)> {
    use exr::prelude::*;
    let img = read_first_rgba_layer_from_file(
        path,
        |res, _| (res.width(), vec![[0.0f32; 4]; res.width() * res.height()]),
        |(w, px), pos, (r, g, b, a): (f32, f32, f32, f32)| {
            px[pos.y() * *w + pos.x()] = [r, g, b, a]
        },
    )
    .with_context(|| format!("cannot read {}", path.display()))?;
    let size = img.layer_data.size;
    Ok((
        size.width() as u32,
        size.height() as u32,
        img.layer_data.channel_data.pixels.1,
    ))
}

/// Error metrics of an image against a reference, on luminance.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct ErrorMetrics {
    /// mean((x - r)^2 / (r^2 + eps)) with eps of [`REL_MSE_EPS`].
    pub rel_mse: f64,
    pub mse: f64,
    /// Image energy (mean luminance) ratio x / r.
    pub energy_ratio: f64,
}

/// The relMSE regulariser: eps = 1e-2 * (mean reference luminance)^2, so that the metric
/// does not depend on the scene's units and dark pixels do not dominate it.
pub const REL_MSE_EPS: f64 = 1e-2;

pub fn error_metrics(image: &[[f32; 4]], reference: &[[f32; 4]]) -> ErrorMetrics {
    assert_eq!(image.len(), reference.len());
    let n = image.len().max(1) as f64;
    let mean_ref = reference.iter().map(luminance).sum::<f64>() / n;
    let mean_img = image.iter().map(luminance).sum::<f64>() / n;
    let eps = REL_MSE_EPS * mean_ref * mean_ref;
    let (mut rel, mut mse) = (0.0, 0.0);
    for (x, r) in image.iter().zip(reference) {
        let (lx, lr) = (luminance(x), luminance(r));
        let d2 = (lx - lr) * (lx - lr);
        mse += d2;
        rel += if lr * lr + eps > 0.0 {
            d2 / (lr * lr + eps)
        } else {
            0.0
        };
    }
    ErrorMetrics {
        rel_mse: rel / n,
        mse: mse / n,
        energy_ratio: if mean_ref > 0.0 {
            mean_img / mean_ref
        } else {
            f64::NAN
        },
    }
}

pub fn all_finite(pixels: &[[f32; 4]]) -> bool {
    pixels.iter().all(|p| p.iter().all(|c| c.is_finite()))
}

pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Writes 8-bit RGB as it is (false-colour images).
pub fn write_rgb8_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    write_atomic(path, |tmp| {
        image::save_buffer_with_format(
            tmp,
            rgb,
            width,
            height,
            image::ColorType::Rgb8,
            image::ImageFormat::Png,
        )
        .with_context(|| format!("cannot write {}", path.display()))
    })
}

/// Mean SSIM (Wang et al. 2004) of two images' tone-mapped luminance in [0, 1]
/// (exposure, clamp, sRGB), over 8x8 windows at a stride of 4, with the usual constants
/// (0.01)^2 and (0.03)^2. 1 for identical images.
pub fn ssim(
    image: &[[f32; 4]],
    reference: &[[f32; 4]],
    width: u32,
    height: u32,
    exposure: f32,
) -> f64 {
    let tone = |p: &[f32; 4]| srgb_encode((luminance(p) as f32 * exposure).clamp(0.0, 1.0)) as f64;
    let a: Vec<f64> = image.iter().map(tone).collect();
    let b: Vec<f64> = reference.iter().map(tone).collect();
    let (w, h) = (width as usize, height as usize);
    let win = 8.min(w).min(h).max(1);
    let (c1, c2) = (1e-4, 9e-4);
    let (mut sum, mut count) = (0.0, 0usize);
    let mut y = 0;
    while y + win <= h {
        let mut x = 0;
        while x + win <= w {
            let (mut ma, mut mb, mut va, mut vb, mut cov) = (0.0, 0.0, 0.0, 0.0, 0.0);
            let n = (win * win) as f64;
            for j in y..y + win {
                for i in x..x + win {
                    ma += a[j * w + i];
                    mb += b[j * w + i];
                }
            }
            ma /= n;
            mb /= n;
            for j in y..y + win {
                for i in x..x + win {
                    let (da, db) = (a[j * w + i] - ma, b[j * w + i] - mb);
                    va += da * da;
                    vb += db * db;
                    cov += da * db;
                }
            }
            let d = (n - 1.0).max(1.0);
            let (va, vb, cov) = (va / d, vb / d, cov / d);
            sum += ((2.0 * ma * mb + c1) * (2.0 * cov + c2))
                / ((ma * ma + mb * mb + c1) * (va + vb + c2));
            count += 1;
            x += 4;
        }
        y += 4;
    }
    if count == 0 {
        1.0
    } else {
        sum / count as f64
    }
}

/// An animated PNG (APNG: plays in browsers and most image viewers; others show its first
/// frame) of RGB8 frames of one size, `delay_ms` each, looping.
pub fn write_apng(
    path: &Path,
    width: u32,
    height: u32,
    frames: &[Vec<u8>],
    delay_ms: u16,
) -> Result<()> {
    write_atomic(path, |tmp| {
        let file = std::io::BufWriter::new(std::fs::File::create(tmp)?);
        let mut enc = png::Encoder::new(file, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_animated(frames.len().max(1) as u32, 0)?;
        enc.set_frame_delay(delay_ms, 1000)?;
        let mut w = enc.write_header()?;
        for f in frames {
            w.write_image_data(f)?;
        }
        w.finish()?;
        Ok(())
    })
    .with_context(|| format!("cannot write {}", path.display()))
}

/// Two RGB8 images of one size side by side.
pub fn side_by_side(width: u32, height: u32, left: &[u8], right: &[u8]) -> Vec<u8> {
    let row = width as usize * 3;
    let mut out = Vec::with_capacity(left.len() * 2);
    for y in 0..height as usize {
        out.extend_from_slice(&left[y * row..(y + 1) * row]);
        out.extend_from_slice(&right[y * row..(y + 1) * row]);
    }
    out
}

#[cfg(test)]
mod tests;
