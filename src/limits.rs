//! Memory needed by a run, estimated before anything is allocated and refused above
//! `--max-memory` (exit 2) instead of aborting in the allocator.

use crate::report::UsageError;
use anyhow::Result;
use restir_frame::resources::{frame_memory, RESOURCES};
use restir_scene::Scene;

/// A byte count such as `512M`, `8G` or `1000000` (suffixes K, M, G, T: powers of 1024).
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let (num, mul) = match t.chars().last().map(|c| c.to_ascii_uppercase()) {
        Some('K') => (&t[..t.len() - 1], 1u64 << 10),
        Some('M') => (&t[..t.len() - 1], 1 << 20),
        Some('G') => (&t[..t.len() - 1], 1 << 30),
        Some('T') => (&t[..t.len() - 1], 1 << 40),
        _ => (t, 1),
    };
    let n: f64 = num
        .parse()
        .map_err(|_| format!("`{s}` is not a size such as 512M or 8G"))?;
    if !(n.is_finite() && n > 0.0) {
        return Err(format!("`{s}` must be a positive size"));
    }
    Ok((n * mul as f64) as u64)
}

/// Host bytes a pixel for the images `restir` (render, sweep) keeps beside the frame
/// buffers: the reference and the read-back image, f32 RGBA, and the error metrics' f64s.
pub const RENDER_IMAGE_BYTES: u64 = 64;
/// ... and `restir verify`: per-pixel sums and squares, first values, RGB sums and the
/// reference in four channels (f64), a run's values and the region indices.
pub const VERIFY_IMAGE_BYTES: u64 = 224;

/// This machine's RAM (MemTotal of /proc/meminfo), if known.
pub fn machine_ram() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// The default limit: three quarters of the RAM (8 GiB where it is unknown).
pub fn default_max_memory() -> u64 {
    machine_ram().map(|r| r / 4 * 3).unwrap_or(8 << 30)
}

/// Host bytes a run needs: the frame buffers of the resource table (the CPU twin holds
/// them all, the GPU backend reads them back), the scene's buffers, and
/// `images_per_pixel` bytes a pixel for the images the command keeps (reference, mean,
/// error images).
pub fn estimate(scene: &Scene, width: u32, height: u32, images_per_pixel: u64) -> u64 {
    let s = scene.sizes(width, height);
    let frame: u64 = frame_memory(&s).iter().map(|(_, b)| b).sum();
    let scene_bytes: u64 = RESOURCES
        .iter()
        .filter(|r| r.is_scene())
        .map(|r| r.bytes(&s))
        .sum();
    frame + scene_bytes + s.pixels * images_per_pixel
}

/// Refuses a run whose estimate exceeds `max` (or the default limit).
pub fn check(
    scene: &Scene,
    size: (u32, u32),
    images_per_pixel: u64,
    max: Option<u64>,
) -> Result<()> {
    let need = estimate(scene, size.0, size.1, images_per_pixel);
    let limit = max.unwrap_or_else(default_max_memory);
    if need > limit {
        let gib = |b: u64| {
            if b >= 1 << 30 {
                format!("{:.1} GiB", b as f64 / (1u64 << 30) as f64)
            } else {
                format!("{:.1} MiB", b as f64 / (1u64 << 20) as f64)
            }
        };
        return Err(UsageError(format!(
            "a {}x{} run of {} needs about {}; --max-memory is {}{} (try a smaller --size)",
            size.0,
            size.1,
            scene.path.display(),
            gib(need),
            gib(limit),
            if max.is_none() {
                " (3/4 of this machine's RAM)"
            } else {
                ""
            }
        ))
        .into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_binary_suffixes_and_bad_ones_are_refused() {
        assert_eq!(parse_bytes("512M"), Ok(512 << 20));
        assert_eq!(parse_bytes("8g"), Ok(8 << 30));
        assert_eq!(parse_bytes("1.5K"), Ok(1536));
        assert_eq!(parse_bytes("1000"), Ok(1000));
        for bad in ["", "G", "-1G", "0", "nanM", "12X"] {
            assert!(parse_bytes(bad).is_err(), "{bad}");
        }
        assert!(machine_ram().is_some_and(|r| r > 1 << 28));
    }
}
