//! `restir sweep` on a small image: every method of the grid gets a row per frame, the
//! errors behave as they must (Monte Carlo error falls with samples, ReSTIR's with
//! frames), and the CSV, tables and plots are written.

mod common;
use std::process::Command;

#[test]
fn sweep_writes_csv_tables_and_plots() {
    let _ = common::gpu();
    let out = std::env::temp_dir().join(format!("restir-sweep-{}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_restir"))
        .current_dir(common::repo())
        .args([
            "sweep",
            "--size",
            "48x36",
            "--frames",
            "4",
            "--spatial-radius",
            "2",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("Equal error")
            && stdout.contains("Equal time")
            && stdout.contains("command: ")
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let methods = restir::sweep::methods(&restir_scene::Settings::default(), 4);
    let expected: usize = methods.iter().map(|m| m.frames as usize).sum();
    assert_eq!(rows.len(), expected, "one row per method and frame");
    let rel = |method: &str, frame: &str| -> f64 {
        rows.iter()
            .find(|r| r[0] == method && r[9] == frame)
            .unwrap_or_else(|| panic!("no row {method} {frame}"))[12]
            .parse()
            .unwrap()
    };
    // Monte Carlo: relMSE ~ 1 / spp, so 256 spp is far below 1 spp.
    assert!(rel("MC 256 spp", "1") < rel("MC 1 spp", "1") / 20.0);
    // Temporal reuse improves over frames.
    assert!(rel("ReSTIR unbiased temporal C=10", "4") < rel("ReSTIR unbiased temporal C=10", "1"));
    for r in &rows {
        let (ms, ssim): (f64, f64) = (r[10].parse().unwrap(), r[14].parse().unwrap());
        assert!(ms > 0.0 && ssim.is_finite() && ssim <= 1.0 + 1e-9, "{r:?}");
    }
    for f in [
        "sweep.md",
        "sweep_relmse_vs_ms.png",
        "sweep_relmse_vs_candidates.png",
        "sweep_ssim_vs_candidates.png",
        "sweep_relmse_vs_frame.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let png = image::open(out.join("sweep_relmse_vs_ms.png")).unwrap();
    assert!(png.width() > 100 && png.height() > 100);
}

#[test]
fn ssim_is_one_for_identical_images_and_falls_with_noise() {
    let img: Vec<[f32; 4]> = (0..64 * 48)
        .map(|i| [(i % 64) as f32 / 64.0, 0.5, 0.2, 1.0])
        .collect();
    let s = restir_eval::ssim(&img, &img, 64, 48, 1.0);
    assert!((s - 1.0).abs() < 1e-9, "{s}");
    let key = restir_scene::rng::rng_key(1, 1, 1, 1, 1);
    let noisy: Vec<[f32; 4]> = img
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let n = restir_scene::rng::rng_f32(key, i as u32) - 0.5;
            [p[0] + 0.3 * n, p[1] + 0.3 * n, p[2] + 0.3 * n, 1.0]
        })
        .collect();
    let sn = restir_eval::ssim(&noisy, &img, 64, 48, 1.0);
    assert!(sn < 0.9, "SSIM of a noisy image {sn}");
}
