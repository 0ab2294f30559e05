//! Spot lights: a point light whose intensity falls off with the angle from its axis as
//! KHR_lights_punctual recommends (full inside `inner_angle`, zero past `outer_angle`,
//! the square of a ramp in the cosine between). The exact reference on a floor under a
//! spot is checked against that formula computed here; glTF's spot lights arrive with
//! their node's axis; bad cones are refused by name. GPU = CPU and verify:
//! scenes/textured_box.toml (tests/gpu_vs_cpu.rs, tests/verify.rs).

mod common;
use common::*;
use glam::DVec3;
use restir_frame::*;

/// `FLOOR_32` under a spot 2 units up pointing straight down.
fn floor_scene(spot: &str) -> String {
    format!(
        "{FLOOR_32}[[lights]]\nposition = [0.0, 0.0, 2.0]\ncolor = [1.0, 1.0, 1.0]\nintensity = 2.0\n{spot}"
    )
}

/// KHR_lights_punctual's recommended falloff at angle cosine `cd`.
fn falloff(cd: f64, inner_deg: f64, outer_deg: f64) -> f64 {
    let (ci, co) = (inner_deg.to_radians().cos(), outer_deg.to_radians().cos());
    let scale = 1.0 / (ci - co).max(1e-3);
    (cd * scale - co * scale).clamp(0.0, 1.0).powi(2)
}

#[test]
fn the_reference_under_a_spot_is_the_point_light_times_the_falloff() {
    let spot = "spot = { direction = [0.0, 0.0, -1.0], outer_angle = 45.0, inner_angle = 20.0 }\n";
    let s = scene_from(&floor_scene(spot));
    let u = s.frame_uniforms(&Settings::default(), 32, 32, 0);
    let img = restir_cpu::reference(&s, &u);
    let (mut full, mut dark, mut ramp) = (0, 0, 0);
    for y in 0..32 {
        for x in 0..32 {
            let p = DVec3::new(
                -2.0 + (x as f64 + 0.5) / 8.0,
                2.0 - (y as f64 + 0.5) / 8.0,
                0.0,
            );
            let to = DVec3::Z * 2.0 - p;
            let d = to.length();
            let cd = to.z / d; // the angle from the axis (down) is the angle from the normal
            let f = falloff(cd, 20.0, 45.0);
            let want = 0.5 / std::f64::consts::PI * 2.0 * cd / (d * d) * f;
            let got = img[(y * 32 + x) as usize][1] as f64;
            assert!(
                (got - want).abs() <= 1e-5 * want.max(1e-3),
                "pixel ({x}, {y}): {got} against {want}"
            );
            match f {
                f if f == 1.0 => full += 1,
                f if f == 0.0 => dark += 1,
                _ => ramp += 1,
            }
        }
    }
    assert!(full > 50 && dark > 50 && ramp > 50, "{full} {dark} {ramp}");
}

#[test]
fn bad_cones_are_refused_by_name() {
    let cases = [
        (
            "direction = [0.0, 0.0, 0.0], outer_angle = 45.0",
            "lights[0].spot.direction",
        ),
        (
            "direction = [0.0, 0.0, -1.0], outer_angle = 0.0",
            "lights[0].spot.outer_angle",
        ),
        (
            "direction = [0.0, 0.0, -1.0], outer_angle = 95.0",
            "lights[0].spot.outer_angle",
        ),
        (
            "direction = [0.0, 0.0, -1.0], outer_angle = 30.0, inner_angle = 30.0",
            "lights[0].spot.inner_angle",
        ),
    ];
    for (spot, field) in cases {
        let text = floor_scene(&format!("spot = {{ {spot} }}\n"));
        let e = match restir_scene::parse_scene(std::path::Path::new("s.toml"), &text) {
            Ok(_) => panic!("loaded: {spot}"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(field), "{field}: {e}");
    }
}

/// KHR_lights_punctual's spot: its node's -z axis, its angles in radians (the defaults,
/// 0 and pi/4); rendered by itself with no warning of it.
#[test]
fn a_gltf_spot_light_arrives_along_its_nodes_axis() {
    let dir = tmp("gltf-spot");
    let bin: Vec<u8> = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        .iter()
        .flatten()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    std::fs::write(dir.join("t.bin"), &bin).unwrap();
    // The light's node turns -z a quarter turn about x, to +y.
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "spot", "intensity": 3.0, "spot": {{"innerConeAngle": 0.2}}}}]}}}},
  "scene": 0, "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [{{"mesh": 0}}, {{"translation": [0.2, 0.2, 2.0], "rotation": [{h}, 0.0, 0.0, {h}], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
  "buffers": [{{"uri": "t.bin", "byteLength": 36}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}}]}}"#
    );
    std::fs::write(dir.join("t.gltf"), json).unwrap();
    let s = restir_scene::load_scene(&dir.join("t.gltf")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.lights.len(), 1, "{:?}", s.notes);
    let l = s.lights[0];
    let axis = DVec3::from(l.edge1.map(f64::from));
    assert!((axis - DVec3::Y).length() < 1e-6, "{axis}");
    let (ci, co) = (0.2f64.cos(), std::f64::consts::FRAC_PI_4.cos());
    assert!(
        (l.edge2[0] as f64 - 1.0 / (ci - co)).abs() < 1e-3,
        "{:?}",
        l.edge2
    );
    let warned = s
        .notes
        .iter()
        .any(|n| n.starts_with("warning") && n.contains("spot"));
    assert!(!warned, "{:?}", s.notes);
    std::fs::remove_dir_all(&dir).unwrap();
}
