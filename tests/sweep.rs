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
    let methods = restir::sweep::methods(&restir_frame::Settings::default(), 4);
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
    // The RIS family draws its M candidates (`PointRis::Counted`): selected exactly, the
    // seed scene's 7 lights would give every M >= 7 the same image (measured: counted M=10
    // 1.69x the error of M=1024).
    assert!(rel("RIS M=10", "1") > 1.3 * rel("RIS M=1024", "1"));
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
    let key = restir_frame::rng::rng_key(1, 1, 1, 1, 1);
    let noisy: Vec<[f32; 4]> = img
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let n = restir_frame::rng::rng_f32(key, i as u32) - 0.5;
            [p[0] + 0.3 * n, p[1] + 0.3 * n, p[2] + 0.3 * n, 1.0]
        })
        .collect();
    let sn = restir_eval::ssim(&noisy, &img, 64, 48, 1.0);
    assert!(sn < 0.9, "SSIM of a noisy image {sn}");
}

/// The equal-error and equal-time arithmetic on made-up curves whose answers are known:
/// MC with relMSE = 10 / ms, RIS from (10 ms, 0.8) to (100 ms, 0.2), and a ReSTIR run at
/// 30 ms reaching 0.1 at its last frame; RIS with M = 1 averaged over 1, 4, 16 frames.
#[test]
fn equal_error_and_equal_time_tables_compute_the_known_ratios() {
    let row = |method: &str, family: &str, param: u32, frame: u32, ms: f64, rel_mse: f64| {
        restir::sweep::Row {
            method: method.into(),
            family: family.into(),
            param,
            candidates: param,
            spp: 1,
            unbiased: true,
            temporal: family.starts_with("ReSTIR"),
            spatial: false,
            mis: "OneOverZ".into(),
            frame,
            ms,
            cumulative_ms: ms * frame as f64,
            rel_mse,
            mse: rel_mse,
            ssim: 0.5,
        }
    };
    let rows = vec![
        row("MC 1 spp", "MC", 1, 1, 10.0, 1.0),
        row("MC 4 spp", "MC", 4, 1, 40.0, 0.25),
        row("RIS M=1", "RIS", 1, 1, 10.0, 0.8),
        row("RIS M=10", "RIS", 10, 1, 100.0, 0.2),
        row("RIS M=1 x1 averaged", "RIS M=1 averaged", 1, 1, 10.0, 0.8),
        row("RIS M=1 x4 averaged", "RIS M=1 averaged", 4, 1, 40.0, 0.2),
        row(
            "RIS M=1 x16 averaged",
            "RIS M=1 averaged",
            16,
            1,
            160.0,
            0.05,
        ),
        row(
            "ReSTIR unbiased temporal C=1",
            "ReSTIR unbiased temporal",
            1,
            1,
            30.0,
            0.5,
        ),
        row(
            "ReSTIR unbiased temporal C=1",
            "ReSTIR unbiased temporal",
            1,
            2,
            30.0,
            0.1,
        ),
    ];
    let t = restir::sweep::tables(&rows, 2);
    // Targets 1, 0.5, 0.3, 0.2, 0.1: MC needs 10, 20, 33.3 ms and never reaches 0.2
    // (0.25 at its slowest, 40 ms); RIS 10, 21.8, 51.0, 100 ms and never 0.1.
    let restir_row = "| ReSTIR unbiased temporal | 30.0 | 0.3x | 0.3x | 30.0 | 0.7x | 0.7x | 30.0 | 1.1x | 1.7x \
                      | 30.0 | >1.3x | 3.3x | 30.0 | >1.3x | >3.3x |";
    assert!(t.contains(restir_row), "{t}");
    // At 30 ms RIS reaches 0.8 * 0.25^log10(3) = 0.4129 and MC 1/3.
    let equal_time =
        "| ReSTIR unbiased temporal | 1 | 30.0 | 0.1000 | 0.4129 | 4.1x | 0.3333 | 3.3x |";
    assert!(t.contains(equal_time), "{t}");
    // RIS with M = 1, averaged: relMSE 0.1 halfway (in logs) from 4 frames (40 ms, 0.2) to
    // 16 (160 ms, 0.05), at 80 ms.
    let same_c = "| ReSTIR unbiased temporal | 1 | 30.0 | 0.1000 | 80.0 | 2.7x |";
    assert!(t.contains(same_c), "{t}");
}

/// `sweep --animated` compares every frame with its own reference: a RIS row of the sweep
/// equals the error of the same frame rendered alone against that frame's reference, and
/// a still scene is refused.
#[test]
fn animated_sweep_measures_each_frame_against_its_own_reference() {
    use restir_frame::Settings;
    let scene = common::scene("scenes/moving_lights.toml");
    let (w, h) = (24, 18);
    let methods: Vec<restir::sweep::Method> =
        restir::sweep::animated::methods(&Settings::default(), 16)
            .into_iter()
            .filter(|m| m.name == "RIS M=4" || m.name == "ReSTIR pairwise both C=10")
            .collect();
    assert_eq!(methods.len(), 2);
    let mut r = restir::render::Renderer::new(None, &scene, w, h).unwrap();
    let rows = restir::sweep::run(&mut r, &scene, &methods, (w, h), |_| {}).unwrap();
    assert_eq!(rows.len(), 32, "16 frames of each method");
    for f in [0u32, 7, 15] {
        let mut st = restir_frame::FrameState::new(w, h);
        restir_cpu::render_frame(&scene, &methods[0].settings, f, &mut st);
        let at = scene.at(f);
        let reference =
            restir_cpu::reference(&at, &at.frame_uniforms(&methods[0].settings, w, h, f));
        let want = restir_eval::error_metrics(&st.image, &reference).rel_mse;
        let got = rows
            .iter()
            .find(|r| r.method == "RIS M=4" && r.frame == f + 1)
            .unwrap()
            .rel_mse;
        assert!(
            (got - want).abs() <= 1e-9 * want,
            "frame {}: {got} against {want}",
            f + 1
        );
    }
    let t = restir::sweep::animated::table(&rows);
    assert!(t.contains("| ReSTIR pairwise both C=10 |"), "{t}");
    let o = Command::new(env!("CARGO_BIN_EXE_restir"))
        .current_dir(common::repo())
        .args([
            "sweep",
            "--animated",
            "--backend",
            "cpu",
            "--out",
            std::env::temp_dir()
                .join("restir-sweep-still")
                .to_str()
                .unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--animated needs an animated scene"));
}

/// Every ReSTIR family of both grids sets the reuse and MIS its name says, whatever mode
/// the command line gives (its default mode has no spatial reuse and pairwise MIS: the
/// still grid's "unbiased" families once inherited pairwise MIS from it and its "pairwise
/// both" family was temporal reuse alone).
#[test]
fn sweep_families_set_what_their_names_say() {
    use restir_frame::{Mis, Settings};
    for base in [Settings::default_mode(), Settings::default()] {
        let mut grids = [
            restir::sweep::methods(&base, 4),
            restir::sweep::animated::methods(&base, 4),
        ];
        for g in &mut grids {
            restir::sweep::own_caps(g);
        }
        let mut checked = 0;
        for m in grids
            .iter()
            .flatten()
            .filter(|m| m.family.starts_with("ReSTIR"))
        {
            let words: Vec<&str> = m.family.split(' ').collect();
            let s = &m.settings;
            let (mode, reuse) = (words[1], words[2]);
            assert_eq!(s.temporal, reuse != "spatial", "{}", m.name);
            assert_eq!(s.spatial, reuse != "temporal", "{}", m.name);
            assert_eq!(s.unbiased, mode != "biased", "{}", m.name);
            if s.unbiased {
                let mis = if mode == "pairwise" {
                    Mis::Pairwise
                } else {
                    Mis::OneOverZ
                };
                assert_eq!(s.mis, mis, "{}", m.name);
            }
            assert_eq!(m.name, format!("{} C={}", m.family, s.candidates));
            // A spatial family's still history stays at 20 (docs/results.md, "A still
            // view's history").
            let cap = if s.spatial { 20.0 } else { 10_000.0 };
            assert_eq!(s.temporal_cap, cap, "{}", m.name);
            checked += 1;
        }
        assert_eq!(checked, 8 * 4 + 4 * 3, "families x candidate counts");
    }
}
