//! Broken animation keys for tests/fuzz_inputs.rs: (scene text, the field the message
//! must name).

use super::TINY;

pub fn cases() -> Vec<(String, String)> {
    let anim = "\n[animation]\nframes = 8\n";
    let light_keys =
        |keys: &str| TINY.replace("intensity = 10.0", &format!("intensity = 10.0\n{keys}")) + anim;
    let sphere_keys = |keys: &str| {
        TINY.replace(
            "material = \"grey\"",
            &format!("material = \"grey\"\n{keys}"),
        )
    };
    let cases: [(String, &str); 15] = [
        (
            sphere_keys("keys = [{ frame = 0, translation = [1, 0, 0] }]"),
            "keys",
        ),
        (
            sphere_keys("keys = [{ frame = 9, translation = [1, 0, 0] }]") + anim,
            "keys[0].frame",
        ),
        (
            sphere_keys("keys = [{ frame = 1, rotation = [inf, 0, 0] }]") + anim,
            "keys[0].rotation[0]",
        ),
        (
            light_keys("keys = [{ frame = 0, position = [0, 0, 4] }]").replace(anim, ""),
            "lights[0].keys",
        ),
        (
            light_keys("present = [[1, 3]]").replace(anim, ""),
            "lights[0].present",
        ),
        (
            light_keys("keys = [{ frame = 3, intensity = 1 }, { frame = 2, intensity = 2 }]"),
            "lights[0].keys[1].frame",
        ),
        (
            light_keys("keys = [{ frame = 3, intensity = 1 }, { frame = 3, intensity = 2 }]"),
            "lights[0].keys[1].frame",
        ),
        (
            light_keys("keys = [{ frame = 8, intensity = 1 }]"),
            "lights[0].keys[0].frame",
        ),
        (
            light_keys("keys = [{ frame = 1, position = [nan, 0, 4] }]"),
            "lights[0].keys[0].position[0]",
        ),
        (
            light_keys("keys = [{ frame = 1, intensity = -1 }]"),
            "lights[0].keys[0].intensity",
        ),
        (light_keys("present = [[3, 1]]"), "lights[0].present[0]"),
        (light_keys("present = [[1, 2, 3]]"), "lights[0].present[0]"),
        (light_keys("keys = [{ frame = 1, shine = 2 }]"), "shine"),
        (
            TINY.to_string() + "\n[animation]\nframes = 1000000\n",
            "animation.frames",
        ),
        (
            TINY.replace(
                "view_width = 8.0",
                "view_width = 8.0\nkeys = [{ frame = 2, position = [0.0, 0.0, 0.0] }]",
            ) + anim,
            "camera.keys",
        ),
    ];
    cases.into_iter().map(|(t, n)| (t, n.to_string())).collect()
}
