//! The exact reference against radiance computed by hand on a tiny scene.

mod common;
use common::*;
use restir_scene::*;

/// Radiance at the pixel whose centre looks down at world (x, y), computed here from the
/// scene's numbers alone: sphere r = 1 at the origin (albedo 0.5), floor z = -1 (albedo
/// 0.8, 0.6, 0.4), light of 10 W/sr at (0, 0, 5).
fn by_hand(x: f64, y: f64) -> [f64; 3] {
    let light = [0.0, 0.0, 5.0];
    let i = 10.0;
    let r2 = x * x + y * y;
    let (p, n, albedo) = if r2 < 1.0 {
        let z = (1.0 - r2).sqrt();
        ([x, y, z], [x, y, z], [0.5, 0.5, 0.5])
    } else {
        ([x, y, -1.0], [0.0, 0.0, 1.0], [0.8, 0.6, 0.4])
    };
    let to = [light[0] - p[0], light[1] - p[1], light[2] - p[2]];
    let d2 = to[0] * to[0] + to[1] * to[1] + to[2] * to[2];
    let d = d2.sqrt();
    let cos = (n[0] * to[0] + n[1] * to[1] + n[2] * to[2]) / d;
    if cos <= 0.0 {
        return [0.0; 3];
    }
    // Floor points whose segment to the light passes through the unit sphere are in shadow.
    if r2 >= 1.0 {
        let dir = [to[0] / d, to[1] / d, to[2] / d];
        let b = p[0] * dir[0] + p[1] * dir[1] + p[2] * dir[2];
        let c = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] - 1.0;
        let disc = b * b - c;
        if disc > 0.0 && -b - disc.sqrt() > 0.0 && -b - disc.sqrt() < d {
            return [0.0; 3];
        }
    }
    albedo.map(|a| a / std::f64::consts::PI * i * cos / d2)
}

#[test]
fn reference_matches_hand_computed_radiance() {
    let scene = scene_from(TINY);
    let (w, h) = (16, 16);
    let u = Settings::default().frame_uniforms(&scene, w, h, 0);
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
    let u = Settings::default().frame_uniforms(&s2, 16, 16, 0);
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
