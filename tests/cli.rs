//! The command line: scene-file errors name the file, the field and the value, exit with
//! status 2 and write nothing; a good run writes PNG, EXR and a report.

mod common;
use common::{restir, tmp};
use std::path::Path;

/// One frame of `file` on the CPU twin into `out`, with `extra` arguments.
fn one_cpu_frame(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let (file, out) = (file.to_str().unwrap(), out.to_str().unwrap());
    let mut args = vec![
        "--scene",
        file,
        "--out",
        out,
        "--frames",
        "1",
        "--backend",
        "cpu",
    ];
    args.extend(extra);
    restir(&args)
}

/// Writes a broken copy of the tiny scene, runs it, and checks the error.
fn bad_scene(name: &str, from: &str, to: &str, field: &str, value: &str) {
    let dir = tmp(name);
    let text = common::TINY.replacen(from, to, 1);
    assert_ne!(text, common::TINY, "{name}: the substitution did not apply");
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let o = one_cpu_frame(&file, &out, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{name}: exit status; stderr: {err}"
    );
    for needle in [file.to_str().unwrap(), field, value] {
        assert!(
            err.contains(needle),
            "{name}: message lacks `{needle}`: {err}"
        );
    }
    assert!(!err.contains("panicked"), "{name}: {err}");
    assert!(!out.exists(), "{name}: the output folder was created");
}

#[test]
fn unknown_field() {
    bad_scene(
        "unknown",
        "radius = 1.0",
        "radius = 1.0\nradiuss = 2.0",
        "radiuss",
        "radiuss",
    );
}

#[test]
fn wrong_type() {
    bad_scene("type", "radius = 1.0", "radius = \"big\"", "radius", "big");
}

#[test]
fn not_finite() {
    bad_scene(
        "nan",
        "radius = 1.0",
        "radius = nan",
        "spheres[0].radius",
        "NaN",
    );
    bad_scene(
        "inf",
        "intensity = 10.0",
        "intensity = inf",
        "lights[0].intensity",
        "inf",
    );
    bad_scene(
        "infpos",
        "center = [0.0, 0.0, 0.0]",
        "center = [0.0, -inf, 0.0]",
        "spheres[0].center[1]",
        "-inf",
    );
}

#[test]
fn negative_radius_and_intensity() {
    bad_scene(
        "negr",
        "radius = 1.0",
        "radius = -1.0",
        "spheres[0].radius",
        "-1.0",
    );
    bad_scene(
        "negi",
        "intensity = 10.0",
        "intensity = -3.0",
        "lights[0].intensity",
        "-3.0",
    );
}

#[test]
fn zero_size_image() {
    bad_scene("zero", "width = 16", "width = 0", "film.width", "0");
}

#[test]
fn missing_material() {
    bad_scene(
        "mat",
        "material = \"grey\"",
        "material = \"gray\"",
        "spheres[0].material",
        "gray",
    );
}

#[test]
fn huge_coordinates_are_refused_before_the_bvh() {
    bad_scene(
        "huge",
        "center = [0.0, 0.0, 0.0]",
        "center = [1e20, 0.0, 0.0]",
        "spheres[0].center[0]",
        "1e20",
    );
}

#[test]
fn missing_scene_file() {
    let o = restir(&[
        "--scene",
        "/nonexistent/scene.toml",
        "--backend",
        "cpu",
        "--out",
        "/nonexistent/out",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/scene.toml"));
}

#[test]
fn a_failed_run_leaves_earlier_output_alone() {
    let dir = tmp("keep");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("final.png"), b"good").unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(&file, common::TINY.replace("radius = 1.0", "radius = -1.0")).unwrap();
    let o = restir(&[
        "--scene",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--backend",
        "cpu",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(out.join("final.png")).unwrap(), b"good");
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1);
}

#[test]
fn bad_options_exit_2() {
    for args in [
        &["--size", "0x10"][..],
        &["--size", "12"],
        &["--frames", "0"],
        &["--candidates", "0", "--backend", "cpu"],
        &["--biased", "--unbiased"],
        &[
            "--spatial",
            "--spatial-iterations",
            "17",
            "--backend",
            "cpu",
        ],
        &["--spatial-neighbors", "33", "--backend", "cpu"],
        &["--candidates", "16777217", "--backend", "cpu"],
        &[
            "verify",
            "--runs",
            "32",
            "--max-runs",
            "16",
            "--backend",
            "cpu",
        ],
        &[
            "verify",
            "--max-runs",
            "64",
            "--shard",
            "0/2",
            "--backend",
            "cpu",
        ],
    ] {
        let o = restir(args);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// --disocclusion-neighbors without --spatial (the default mode has none) would change
/// nothing: the run says so, and says nothing once spatial reuse is on.
#[test]
fn a_boost_without_spatial_reuse_is_noticed() {
    let dir = tmp("boost_notice");
    let file = dir.join("tiny.toml");
    std::fs::write(&file, common::TINY).unwrap();
    let notice = "--disocclusion-neighbors acts in spatial reuse only";
    for (spatial, expected) in [(&[][..], true), (&["--spatial"][..], false)] {
        let args = [&["--disocclusion-neighbors", "8"][..], spatial].concat();
        let o = one_cpu_frame(&file, &dir.join("out"), &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{args:?}: {err}");
        assert_eq!(err.contains(notice), expected, "{args:?}: {err}");
    }
}

fn check_outputs(out: &Path, w: u32, h: u32) -> serde_json::Value {
    let png = image::open(out.join("final.png")).expect("final.png opens");
    assert_eq!((png.width(), png.height()), (w, h));
    let (ew, eh, px) = restir_eval::read_exr(&out.join("final.exr")).expect("final.exr opens");
    assert_eq!((ew, eh), (w, h));
    assert!(restir_eval::all_finite(&px));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["width"], w);
    assert_eq!(report["height"], h);
    report
}

#[test]
fn cpu_run_writes_png_exr_and_report_with_reference_error() {
    let dir = tmp("run");
    let out = dir.join("out");
    let o = restir(&[
        "--backend",
        "cpu",
        "--size",
        "40x30",
        "--frames",
        "3",
        "--unbiased",
        "--reference",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("frame")).count(),
        3,
        "{stdout}"
    );
    let report = check_outputs(&out, 40, 30);
    assert!(out.join("reference.exr").exists());
    let frames = report["per_frame"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    assert!(frames[2]["rel_mse"].as_f64().unwrap() > 0.0);
    assert_eq!(report["settings"]["unbiased"], true);
    assert_eq!(report["memory"]["reservoir_bytes"], 20);
    assert_eq!(report["memory"]["gbuffer_entry_bytes"], 64);
}

/// A run on `backend` reports a time above 0 for every pass of the table.
fn reports_per_pass_times(backend: &str) {
    let out = tmp(&format!("passes_{backend}")).join("out");
    // Presampled lights and spatial reuse, so that every pass of the table runs.
    let args =
        format!("--light-sampler presampled --spatial --backend {backend} --size 40x30 --frames 2");
    let mut args: Vec<&str> = args.split(' ').collect();
    args.extend(["--out", out.to_str().unwrap()]);
    let o = restir(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = check_outputs(&out, 40, 30);
    assert_eq!(report["backend"], backend);
    let passes = report["median_pass_ms"].as_object().unwrap();
    for p in restir_frame::Pass::ALL {
        let ms = passes.get(p.name()).and_then(|v| v.as_f64());
        assert!(
            ms.is_some_and(|ms| ms > 0.0),
            "{backend}: no time for {}",
            p.name()
        );
    }
}

#[test]
fn gpu_run_reports_per_pass_times() {
    let _ = common::gpu();
    reports_per_pass_times("gpu");
}

#[test]
fn cpu_run_reports_per_pass_times() {
    reports_per_pass_times("cpu");
}

#[test]
fn verify_exits_0_on_pass_and_3_on_fail_and_writes_its_files() {
    let dir = tmp("verify");
    for (args, code) in [
        (&["--mis", "one-over-z", "--spatial"][..], 0),
        (
            &[
                "--mis",
                "one-over-z",
                "--spatial",
                "--defect",
                "no-neighbor-w",
            ],
            3,
        ),
    ] {
        let out = dir.join(format!("out{code}"));
        let mut all = vec![
            "verify",
            "--scene",
            "scenes/bias_edges.toml",
            "--backend",
            "cpu",
            "--runs",
            "16",
            "--frames",
            "2",
            "--spatial-radius",
            "4",
            "--out",
            out.to_str().unwrap(),
        ];
        all.extend_from_slice(args);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_restir"))
            .current_dir(common::repo())
            .args(&all)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert_eq!(
            o.status.code(),
            Some(code),
            "{args:?}: {stdout}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            stdout.contains(if code == 0 {
                "verdict: PASS"
            } else {
                "verdict: FAIL"
            }),
            "{stdout}"
        );
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("verify.json")).unwrap())
                .unwrap();
        // A failing check adds runs, doubling them, up to 16 x --runs.
        let (runs, failed_at) = match code {
            0 => (16, serde_json::json!([])),
            _ => (256, serde_json::json!([16, 32, 64, 128])),
        };
        assert_eq!(report["runs"], runs);
        assert_eq!(report["failed_at_runs"], failed_at);
        assert_eq!(stdout.contains("FAIL at 16 runs"), code != 0, "{stdout}");
        assert!(report["rule"].as_str().unwrap().starts_with("PASS iff"));
        for f in ["verify_error.png", "verify_z.png", "verify_mean.exr"] {
            assert!(out.join(f).exists(), "{f} missing");
        }
    }
}
