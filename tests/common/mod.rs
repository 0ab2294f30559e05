//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod broken_animation;
pub mod gltf;
pub mod hard;
pub mod textures;
pub mod twin_compare;

use restir_frame::*;
use restir_scene::*;
use std::path::{Path, PathBuf};

pub fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

pub fn scene(rel: &str) -> Scene {
    let p: PathBuf = repo().join(rel);
    load_scene(&p).unwrap_or_else(|e| panic!("{e}"))
}

pub fn scene_from(text: &str) -> Scene {
    parse_scene(Path::new("inline.toml"), text).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs the program with `args`.
pub fn restir(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_restir"))
        .args(args)
        .output()
        .expect("run restir")
}

/// A fresh folder under the system's temporary one.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("restir-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The GPU context. A GPU test never passes silently without an adapter: it fails and
/// says how to get one.
pub fn gpu() -> restir_gpu::GpuContext {
    restir_gpu::GpuContext::new().unwrap_or_else(|e| {
        panic!(
            "this test needs a Vulkan adapter and found none: {e:#}\n{}",
            restir_gpu::INSTALL_HINT
        )
    })
}

/// The seed scene's settings scaled to a smaller image: the spatial radius keeps its size
/// in world units (30 pixels at 800 wide).
pub fn scaled_settings(width: u32, unbiased: bool) -> Settings {
    Settings {
        unbiased,
        spatial_radius: (30.0 * width as f32 / 800.0).max(1.0),
        ..Settings::default()
    }
}

pub fn rel_diff(a: f32, b: f32) -> f32 {
    let m = a.abs().max(b.abs());
    if m == 0.0 {
        0.0
    } else {
        (a - b).abs() / m
    }
}

pub fn mean_luminance(img: &[[f32; 4]]) -> f64 {
    img.iter().map(restir_eval::luminance).sum::<f64>() / img.len() as f64
}

/// Runs `frames` frames on the CPU twin.
pub fn cpu_frames(scene: &Scene, s: &Settings, w: u32, h: u32, frames: u32) -> FrameState {
    let mut st = FrameState::new(w, h);
    for f in 0..frames {
        restir_cpu::render_frame(scene, s, f, &mut st);
    }
    st
}

/// A one-sphere, one-light scene over a plane, small enough to compute by hand.
pub const TINY: &str = r#"
[film]
width = 16
height = 16
exposure = 1.0

[camera]
projection = "orthographic"
position = [0.0, 0.0, 10.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
view_width = 8.0

[materials.grey]
albedo = [0.5, 0.5, 0.5]

[materials.floor]
albedo = [0.8, 0.6, 0.4]

[[spheres]]
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "grey"

[[quads]]
origin = [-4.0, -4.0, -1.0]
edge_u = [8.0, 0.0, 0.0]
edge_v = [0.0, 8.0, 0.0]
material = "floor"

[[lights]]
position = [0.0, 0.0, 5.0]
color = [1.0, 1.0, 1.0]
intensity = 10.0
"#;

/// Radiance at the pixel of TINY whose centre looks down at world (x, y), computed from
/// the scene's numbers alone: sphere r = 1 at the origin (albedo 0.5), floor z = -1
/// (albedo 0.8, 0.6, 0.4), and point lights (position, RGB intensity in W/sr).
pub fn hand_radiance(x: f64, y: f64, lights: &[([f64; 3], [f64; 3])]) -> [f64; 3] {
    let r2 = x * x + y * y;
    let (p, n, albedo) = if r2 < 1.0 {
        let z = (1.0 - r2).sqrt();
        ([x, y, z], [x, y, z], [0.5, 0.5, 0.5])
    } else {
        ([x, y, -1.0], [0.0, 0.0, 1.0], [0.8, 0.6, 0.4])
    };
    let mut sum = [0.0; 3];
    for (light, i) in lights {
        let to = [light[0] - p[0], light[1] - p[1], light[2] - p[2]];
        let d2 = to[0] * to[0] + to[1] * to[1] + to[2] * to[2];
        let d = d2.sqrt();
        let cos = (n[0] * to[0] + n[1] * to[1] + n[2] * to[2]) / d;
        if cos <= 0.0 {
            continue;
        }
        // Floor points whose segment to the light passes through the unit sphere are in shadow.
        if r2 >= 1.0 {
            let dir = [to[0] / d, to[1] / d, to[2] / d];
            let b = p[0] * dir[0] + p[1] * dir[1] + p[2] * dir[2];
            let c = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] - 1.0;
            let disc = b * b - c;
            if disc > 0.0 && -b - disc.sqrt() > 0.0 && -b - disc.sqrt() < d {
                continue;
            }
        }
        for k in 0..3 {
            sum[k] += albedo[k] / std::f64::consts::PI * i[k] * cos / d2;
        }
    }
    sum
}

/// A floor (z = 0, albedo 0.5, 4 x 4 units, material `m`) seen from above by an
/// orthographic camera in 32 x 32 pixels, without lights (tests/spot_lights.rs,
/// tests/directional_lights.rs).
pub const FLOOR_32: &str = "[film]\nwidth = 32\nheight = 32\nexposure = 1.0
[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]\nview_width = 4.0
[materials.m]\nalbedo = [0.5, 0.5, 0.5]
[[quads]]\norigin = [-2.0, -2.0, 0.0]\nedge_u = [4.0, 0.0, 0.0]\nedge_v = [0.0, 4.0, 0.0]\nmaterial = \"m\"
";
