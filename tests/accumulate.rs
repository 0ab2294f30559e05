//! `--accumulate`: on a still view the image is a mean of the frames so far, and its error
//! goes on falling where temporal reuse alone stops; where every frame changes (a moving
//! camera) each mean holds one frame and the image is bitwise the one without it.

mod common;
use common::repo;
use std::path::Path;
use std::process::Command;

/// A CPU-twin run's report; `extra` flags after the common ones.
fn run(scene: &str, size: &str, frames: &str, out: &Path, extra: &[&str]) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_restir"))
        .args([
            "--backend",
            "cpu",
            "--reference",
            "--size",
            size,
            "--frames",
            frames,
            "--scene",
        ])
        .arg(repo().join(scene))
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("restir-accumulate-{}-{name}", std::process::id()))
}

#[test]
fn a_still_view_converges() {
    let (a, b) = (tmp("still-acc"), tmp("still"));
    let seed = "scenes/seed_checker.toml";
    let acc = run(seed, "64x48", "128", &a, &["--accumulate"]);
    let one = run(seed, "64x48", "128", &b, &[]);
    let err = |r: &serde_json::Value, f: usize| r["per_frame"][f]["rel_mse"].as_f64().unwrap();
    // The mean of frames 64 to 128.
    assert_eq!(acc["per_frame"][127]["accumulated"], 65);
    // The first frame is the same image. Temporal reuse alone stops gaining by about
    // frame 40 (relMSE 0.0104 at 64, 0.0111 at 128); the mean goes on (0.0047 at 128).
    assert_eq!(err(&acc, 0), err(&one, 0));
    assert!(
        err(&acc, 127) < 0.6 * err(&one, 127),
        "relMSE at frame 128: {} accumulated, {} not",
        err(&acc, 127),
        err(&one, 127)
    );
    let energy = acc["per_frame"][127]["energy_ratio"].as_f64().unwrap();
    assert!((energy - 1.0).abs() < 0.01, "energy {energy}");
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_moving_camera_starts_the_mean_at_every_frame() {
    let (a, b) = (tmp("moving-acc"), tmp("moving"));
    let acc = run(
        "scenes/moving_camera.toml",
        "32x24",
        "4",
        &a,
        &["--accumulate"],
    );
    run("scenes/moving_camera.toml", "32x24", "4", &b, &[]);
    for f in 0..4 {
        assert_eq!(acc["per_frame"][f]["accumulated"], 1, "frame {f}");
    }
    let read = |d: &Path| std::fs::read(d.join("final.exr")).unwrap();
    assert!(read(&a) == read(&b), "the image changed");
    for d in [a, b] {
        let _ = std::fs::remove_dir_all(d);
    }
}
