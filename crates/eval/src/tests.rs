//! The metrics, the tone map and the image files against values computed by hand.

use super::*;

#[test]
fn error_metrics_by_hand() {
    // Luminance of grey g is g (the weights sum to 1).
    let grey = |g: f32| [g, g, g, 1.0];
    let reference = [grey(1.0), grey(3.0)];
    let image = [grey(2.0), grey(3.0)];
    let m = error_metrics(&image, &reference);
    // Mean reference luminance 2, eps = 1e-2 * 4 = 0.04: relMSE = (1 / (1 + 0.04) + 0) / 2.
    assert!((m.rel_mse - 0.5 / 1.04).abs() < 1e-12, "{}", m.rel_mse);
    assert!((m.mse - 0.5).abs() < 1e-12);
    assert!((m.energy_ratio - 2.5 / 2.0).abs() < 1e-12);
    let dark = error_metrics(&image, &[grey(0.0), grey(0.0)]);
    assert!(dark.energy_ratio.is_nan(), "no reference energy: no ratio");
}

#[test]
fn tonemap_clamps_and_encodes_srgb() {
    let px = [[0.0, 0.5, 2.0, 1.0], [f32::NAN, f32::INFINITY, -1.0, 1.0]];
    let t = tonemap(&px, 1.0);
    // sRGB(0.5) = 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354, so 188 of 255.
    assert_eq!(t, [0, 188, 255, 0, 0, 0]);
    assert_eq!(
        tonemap(&[[0.25, 0.0, 0.0, 1.0]], 2.0)[0],
        188,
        "exposure scales first"
    );
    // 2.0 clips, and so does an infinite channel.
    assert_eq!(clipped_fraction(&px, 1.0), 1.0);
    assert_eq!(clipped_fraction(&px[..1], 0.25), 0.0);
}

#[test]
fn median_of_odd_even_and_none() {
    assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
    assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
    assert!(median(&mut []).is_nan());
}

#[test]
fn exr_files_read_back_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("restir-eval-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("x.exr");
    let px: Vec<[f32; 4]> = (0..12)
        .map(|i| [i as f32 * 0.1, 1e-30, 3e38, 1.0])
        .collect();
    write_exr(&path, 4, 3, &px).unwrap();
    let (w, h, back) = read_exr(&path).unwrap();
    assert_eq!((w, h), (4, 3));
    for (a, b) in px.iter().zip(&back) {
        assert_eq!(a.map(f32::to_bits)[..3], b.map(f32::to_bits)[..3]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
