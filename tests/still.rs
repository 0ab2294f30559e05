//! `--still`: an animated scene held at its first frame. Its first frame is the
//! animation's own, bit for bit; later frames stay there while the animation moves on, and
//! no per-frame output of an animation is written.

mod common;
use common::{restir, tmp};

fn run(scene: &str, frames: &str, still: bool, out: &std::path::Path) -> Vec<u8> {
    let scene = common::repo().join(scene);
    let mut a = vec!["--scene", scene.to_str().unwrap(), "--size", "48x36"];
    a.extend([
        "--frames",
        frames,
        "--backend",
        "cpu",
        "--out",
        out.to_str().unwrap(),
    ]);
    if still {
        a.push("--still");
    }
    let o = restir(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read(out.join("final.exr")).unwrap()
}

#[test]
fn still_holds_an_animation_at_its_first_frame() {
    let dir = tmp("still");
    for scene in ["scenes/moving_objects.toml", "scenes/moving_camera.toml"] {
        let (a, b) = (dir.join("moving"), dir.join("still"));
        assert!(
            run(scene, "1", false, &a) == run(scene, "1", true, &b),
            "{scene}: frame 1"
        );
        let (moving, still) = (run(scene, "6", false, &a), run(scene, "6", true, &b));
        assert!(moving != still, "{scene}: --still moved with the animation");
        assert!(
            a.join("frames").exists() && !b.join("frames").exists(),
            "{scene}"
        );
    }
}
