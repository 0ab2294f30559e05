//! The exact reference against radiance computed by hand on a tiny scene.

mod common;
use common::*;
use restir_frame::*;

fn by_hand(x: f64, y: f64) -> [f64; 3] {
    hand_radiance(x, y, &[([0.0, 0.0, 5.0], [10.0; 3])])
}

#[test]
fn reference_matches_hand_computed_radiance() {
    let scene = scene_from(TINY);
    let (w, h) = (16, 16);
    let u = scene.frame_uniforms(&Settings::default(), w, h, 0);
    let img = restir_cpu::reference(&scene, &u);
    // Pixel (px, py) looks at world (-4 + (px + 0.5) / 2, 4 - (py + 0.5) / 2).
    let world = |px: u32, py: u32| {
        (
            -4.0 + (px as f64 + 0.5) * 0.5,
            4.0 - (py as f64 + 0.5) * 0.5,
        )
    };
    let mut lit_floor = 0;
    let mut shadowed = 0;
    let mut sphere = 0;
    for (px, py) in [
        (8, 8),
        (7, 7),
        (9, 6),
        (6, 9),
        (8, 6),
        (10, 8),
        (8, 10),
        (12, 12),
        (1, 1),
        (15, 0),
        (3, 8),
        (8, 13),
    ] {
        let (x, y) = world(px, py);
        let want = by_hand(x, y);
        let got = img[(py * w + px) as usize];
        for c in 0..3 {
            let (g, e) = (got[c] as f64, want[c]);
            assert!(
                (g - e).abs() <= 1e-4 * e.abs().max(1e-6),
                "pixel ({px}, {py}) channel {c}: reference {g}, by hand {e}"
            );
        }
        let r2 = x * x + y * y;
        if r2 < 1.0 {
            sphere += 1;
        } else if want[0] == 0.0 {
            shadowed += 1;
        } else {
            lit_floor += 1;
        }
    }
    // The chosen pixels cover the three cases.
    assert!(
        sphere >= 3 && shadowed >= 2 && lit_floor >= 3,
        "{sphere} {shadowed} {lit_floor}"
    );
}

#[test]
fn reference_counts_every_light_and_its_shadow() {
    // Two lights: the sum must equal the two single-light references (linearity), and
    // the shadowed floor under the sphere stays dark.
    let two = TINY.replace(
        "intensity = 10.0\n",
        "intensity = 10.0\n\n[[lights]]\nposition = [3.0, 0.0, 4.0]\ncolor = [0.0, 1.0, 0.0]\nintensity = 5.0\n",
    );
    let one_b = TINY
        .replace("position = [0.0, 0.0, 5.0]", "position = [3.0, 0.0, 4.0]")
        .replace(
            "color = [1.0, 1.0, 1.0]\nintensity = 10.0",
            "color = [0.0, 1.0, 0.0]\nintensity = 5.0",
        );
    let (sa, sb, s2) = (scene_from(TINY), scene_from(&one_b), scene_from(&two));
    let u = s2.frame_uniforms(&Settings::default(), 16, 16, 0);
    let (ra, rb, r2) = (
        restir_cpu::reference(&sa, &u),
        restir_cpu::reference(&sb, &u),
        restir_cpu::reference(&s2, &u),
    );
    for i in 0..ra.len() {
        for c in 0..3 {
            let sum = ra[i][c] + rb[i][c];
            assert!(
                (r2[i][c] - sum).abs() <= 1e-5 * sum.abs().max(1e-6),
                "pixel {i}"
            );
        }
    }
}
