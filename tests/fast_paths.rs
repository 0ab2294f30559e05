//! The twin's CPU-only speed paths (`restir_cpu::fast`) change no bit: whole frames of every
//! mode, on scenes that take each path, rendered with them and with `RESTIR_TWIN_PLAIN=all`
//! (the plain port of every shader), give the same image.

mod common;

fn render(scene: &str, mode: &[&str], plain: bool, out: &std::path::Path) -> Vec<u8> {
    let scene = common::repo().join(scene);
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_restir"));
    cmd.args([
        "--scene",
        scene.to_str().unwrap(),
        "--size",
        "64x48",
        "--frames",
        "3",
    ])
    .args(["--backend", "cpu", "--out", out.to_str().unwrap()])
    .args(mode);
    if plain {
        cmd.env("RESTIR_TWIN_PLAIN", "all");
    } else {
        cmd.env_remove("RESTIR_TWIN_PLAIN");
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The switch took: the plain run took no speed path, the other every one.
    let report = std::fs::read_to_string(out.join("report.json")).unwrap();
    let r: serde_json::Value = serde_json::from_str(&report).unwrap();
    let took = r["twin_speed_paths"].as_array().unwrap().len();
    let all = restir_cpu::fast::PATHS.len();
    assert_eq!(
        took,
        if plain { 0 } else { all },
        "{}: speed paths taken: {took}",
        scene.display()
    );
    std::fs::read(out.join("final.exr")).unwrap()
}

#[test]
fn the_speed_paths_give_the_plain_twin_s_images() {
    assert!(
        restir_cpu::fast::has_avx2(),
        "this CPU has no AVX2: the lane paths never run here, so there is nothing to compare"
    );
    let dir = common::tmp("fast-paths");
    let modes: [&[&str]; 5] = [
        &[],
        &["--spatial"],
        &["--biased", "--spatial"],
        &["--mis", "one-over-z", "--spatial", "--reuse-visibility"],
        &["--mis", "balance", "--spatial", "--light-sampler", "power"],
    ];
    // Point lights (lane targets, counts and selection), a mesh (the AVX2 traversal), many
    // lights, emissive triangles, moving objects (two trees).
    let scenes = [
        "scenes/seed_checker.toml",
        "scenes/bunny.toml",
        "scenes/many_lights.toml",
        "scenes/cornell_box.toml",
        "scenes/moving_objects.toml",
    ];
    for scene in scenes {
        for mode in modes {
            let fast = render(scene, mode, false, &dir.join("fast"));
            let plain = render(scene, mode, true, &dir.join("plain"));
            assert!(
                fast == plain,
                "{scene} {mode:?}: the speed paths changed the image"
            );
        }
    }
}
